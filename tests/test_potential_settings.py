"""The potential stage's knobs: one settings object, the command line's options its only builder."""

import argparse
import dataclasses

import pytest

from forcespace.errors import UserError
from forcespace.potential import cli
from forcespace.potential.pipeline import PotentialSettings


def _options(*argv):
    parser = argparse.ArgumentParser()
    cli.add_g_arguments(parser)
    return parser.parse_args(list(argv))


def test_the_options_defaults_are_the_settings_defaults():
    # two readings of the schema: the options' text parsed, and the fields' values
    assert cli._settings(_options()) == PotentialSettings()


def test_every_option_reaches_its_field():
    given = _options(
        "--dh", "0.1", "--h-max", "6", "--bootstrap", "7", "--bootstrap-seed", "8", "--null-seed", "9",
        "--null-realizations", "3", "--fit-h-min", "0.9", "--fit-h-max", "3.5", "--p0", "1,auto,0,2,auto",
        "--lower", "0.01,0.5,-1,auto,auto", "--upper", "9,4,2,7,2", "--max-evaluations", "50",
        "--h0-starts", "0", "--bump-delta-chi2-min", "5", "--on-fit-failure", "error", "--q-max", "4",
        "--n-q", "9", "--cut", "3", "--q-fit-max", "0.4", "--q-fit-stability", "0.2,0.3",
    )  # fmt: skip
    settings = cli._settings(given)
    defaults = PotentialSettings()
    unchanged = [
        f.name for f in dataclasses.fields(settings) if getattr(settings, f.name) == getattr(defaults, f.name)
    ]
    assert unchanged == []
    assert settings.n_bins == 60
    assert settings.p0 == (1.0, None, 0.0, 2.0, None)
    assert settings.q_fit_stability == (0.2, 0.3)


def test_settings_are_frozen_and_bad_options_are_named():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PotentialSettings().h_max = 1.0
    with pytest.raises(UserError, match=r"--h-max \(5.03\) must be a multiple"):
        cli._settings(_options("--h-max", "5.03"))
    with pytest.raises(UserError, match="only the bounds of s, h0 and w may be 'auto'"):
        cli._settings(_options("--lower", "auto,auto,-20,auto,auto"))
