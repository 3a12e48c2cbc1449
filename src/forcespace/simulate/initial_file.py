"""The state `simulate --initial FILE` starts from: a configuration file (docs/contracts.md
"configuration.nc"), a snapshot of a sim.nc, or a segment's end state (the state at its end; the
workflow's step-up start, docs/design.md "Strain segments").

A sim.nc (and an end state) also carries the model parameters it was made with (the "model"
entry of its `parameters` attribute). The run takes them, so that a continuation is the same model,
except where the command line gives an option explicitly: then the command line wins, and every
such mismatch is printed and recorded in the output's attributes (`initial_model_overridden`; what
came from the file is in `initial_model_from_file`). A configuration file has no model: the command
line's (or the defaults) apply, with the size ratio of its radii.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import fields

import xarray as xr

from forcespace.errors import ContractError, UserError
from forcespace.io import COMMAND
from forcespace.simulate.configuration import Configuration, read_initial, validate
from forcespace.simulate.params import ModelParameters, RunParameters


def explicit_options(parser: argparse.ArgumentParser, argv: list[str]) -> set[str]:
    """Destinations that `argv` sets explicitly (each the name of a parameter field). An option left
    at its default is not explicit even when the default equals a value in the file, so argv is
    parsed again with every default suppressed."""
    saved = [(action, action.default) for action in parser._actions]
    try:
        for action in parser._actions:
            action.default = argparse.SUPPRESS
        given, _ = parser.parse_known_args(argv)
    finally:
        for action, default in saved:
            action.default = default
    return set(vars(given))


def adopt_model(
    model: ModelParameters, file_model: dict, explicit: set[str], path
) -> tuple[dict, dict, list]:
    """Set `model`'s fields to the values of `file_model` (a sim.nc's) except the `explicit` ones.

    Returns (adopted, overridden, ignored): adopted {name: (before, file value)} for the fields the
    file changed, overridden {name: (file value, command-line value)} for the explicit fields that
    differ from the file, ignored the file's names that are no ModelParameters field."""
    adopted, overridden, ignored = {}, {}, []
    names = {f.name for f in fields(ModelParameters)}
    for name, value in sorted(file_model.items()):
        if name not in names:
            ignored.append(name)
            continue
        if isinstance(value, float) and math.isnan(value):  # an LF_DEM import without that datum
            continue
        current = getattr(model, name)
        if current is not None and value is not None:  # None: a key the file's run left unset
            try:
                value = type(current)(value)  # JSON 1 -> True for the booleans
            except (TypeError, ValueError) as err:
                message = f"parameters: model {name} = {value!r} is invalid ({err})"
                raise ContractError(path, None, message) from err
        if value == current:
            continue
        if name in explicit:
            overridden[name] = (value, current)
        else:
            adopted[name] = (current, value)
            setattr(model, name, value)
    return adopted, overridden, ignored


def initial_state(args, params: RunParameters, parser=None, progress=None) -> tuple[tuple, dict]:
    """(initial, attrs) for simulate.run.simulate from `args.initial`: the state (radius, box,
    positions, shift), and the output attributes that say where it came from. Updates `params.model`
    (a sim.nc's model, or a configuration's size ratio); prints every parameter it takes and every
    mismatch the command line overrides.

    The state: radius (N,), box (2,), positions (N, 2) and shift, in a.
    """
    progress = progress or sys.stdout
    path = args.initial
    end_state = is_end_state(path)
    if end_state and args.initial_snapshot != -1:
        raise UserError(
            f"--initial {path}: an end state holds one state, its end (no snapshots): "
            f"--initial-snapshot {args.initial_snapshot} does not apply"
        )
    try:
        conf, file_model = (read_end_state if end_state else read_initial)(path, args.initial_snapshot)
    except ContractError as err:
        raise UserError(f"--initial: {err}") from err
    attrs = {"initial_file": str(path), "initial_strain": conf.strain}
    say = lambda text: print(f"--initial {path}: {text}", file=progress, flush=True)  # noqa: E731
    argv = (COMMAND.get() or [])[1:]
    explicit = explicit_options(parser, argv) if parser is not None and argv else set()
    # the state point's N and phi are the file's (simulate takes them from the state)
    for name, value in (("n", conf.radius.size), ("phi", conf.phi)):
        if name in explicit and getattr(params, name) != value:
            say(f"--{name} {getattr(params, name):g} ignored: the file's state has {name} = {value:.6g}")
    if file_model is None:
        attrs["initial_kind"] = "configuration"
        ratio = float(conf.radius.max() / conf.radius.min())
        if ratio != params.model.size_ratio:
            say(f"size_ratio = {ratio:.6g} from the radii (was {params.model.size_ratio:g})")
            params.model.size_ratio = ratio
    else:
        if end_state:
            attrs["initial_kind"] = "end_state"
        else:
            attrs.update(initial_kind="sim", initial_snapshot=int(args.initial_snapshot))
        try:
            adopted, overridden, ignored = adopt_model(params.model, file_model, explicit, path)
        except ContractError as err:
            raise UserError(f"--initial: {err}") from err
        for name, (before, value) in adopted.items():
            say(f"model {name} = {value!r} from the file (default {before!r})")
        for name, (value, used) in overridden.items():
            say(f"model {name} = {value!r} in the file, OVERRIDDEN by the command line: {used!r}")
        if ignored:
            say(f"model parameters unknown here, ignored: {', '.join(ignored)}")
        attrs["initial_model_from_file"] = json.dumps({k: v for k, (_, v) in adopted.items()})
        attrs["initial_model_overridden"] = json.dumps(
            {k: {"file": f, "command_line": used} for k, (f, used) in overridden.items()}
        )
    params.validate()
    return conf.as_initial(), attrs


def is_end_state(path) -> bool:
    """Whether `path` is a segment's end state (a checkpoint kept at the segment's end).

    An end state is a sim.nc (docs/contracts.md "sim.nc") with ckpt_position (N, 2) in a.
    """
    try:
        with xr.open_dataset(path) as ds:
            return "ckpt_position" in ds.variables
    except (OSError, ValueError):
        return False  # read_initial names what is wrong with it


def read_end_state(path, snapshot: int = -1) -> tuple[Configuration, dict]:
    """(configuration, model) of the state at the end of a segment: its positions, radii, box and
    Lees-Edwards shift at the strain it stopped at, and its run's model parameters (as a sim.nc's).
    `snapshot` is -1 (an end state holds only its end).

    The end state is a sim.nc (docs/contracts.md "sim.nc"); the configuration's radius (N,), position (N, 2)
    and box (2,) in a.
    """
    with xr.open_dataset(path) as ds:
        missing = [k for k in ("radius", "ckpt_position", "ckpt_box") if k not in ds.variables]
        missing += [k for k in ("ckpt_shift", "ckpt_strain", "parameters") if k not in ds.attrs]
        if missing:
            raise ContractError(path, missing[0], "missing: not a segment's end state")
        conf = Configuration(
            radius=ds["radius"].values.astype(float),
            position=ds["ckpt_position"].values.astype(float),
            box=ds["ckpt_box"].values.astype(float),
            lees_edwards_shift=float(ds.attrs["ckpt_shift"]),
            strain=float(ds.attrs["ckpt_strain"]),
        )
        parameters = ds.attrs["parameters"]
    validate(conf, path)
    try:
        model = json.loads(parameters).get("model")
    except (json.JSONDecodeError, AttributeError) as err:
        raise ContractError(
            path, None, f"global attribute 'parameters' is not a JSON object ({err})"
        ) from err
    return conf, model if isinstance(model, dict) else {}


def step_up_source(paths) -> str | None:
    """The step-up start of a run (config simulate.start: step_up): of the end states of the lower
    stresses' first segments at the same phi and seed (the workflow's; any sim.nc is read alike),
    the one at the highest stress that did not jam in it (a flowing state; a truncated segment
    still flowed); None when there is none. The first segment's end does not move when the strain
    is raised, so neither does the start.

    `paths` are sim.nc end states (docs/contracts.md "sim.nc"); returns one of them.
    """
    from forcespace.simulate.dataset import run_flags

    flowing = []
    for path in [paths] if isinstance(paths, str) else list(paths):
        try:
            with xr.open_dataset(path) as ds:
                attrs = dict(ds.attrs)
        except (OSError, ValueError) as err:
            raise UserError(f"step-up start {path}: not a readable end state or sim.nc ({err})") from err
        for key in ("sigma", "jammed"):
            if key not in attrs:
                raise UserError(f"step-up start {path}: attribute {key!r} is missing")
        if not run_flags(attrs)[0]:
            flowing.append((float(attrs["sigma"]), str(path)))
    return max(flowing)[1] if flowing else None


def step_up_kn_per_sigma(path) -> float:
    """kn / sigma (F0/(a sigma0)) of a step-up source (the kn in use at its end: the tuned rule's
    frozen kn once the transient is over): a tuned
    step-up run starts adapting from the stiffness that held the lower stress's overlaps, scaled
    with the stress, rather than from kn_per_sigma. At phi 0.80 that 200 sigma is 1.5-3x stiffer than
    the tuned kn, and a run that jams before the adaptation starts (kn_start_strain) keeps it.

    `path` is a sim.nc end state (docs/contracts.md "sim.nc").
    """
    with xr.open_dataset(path) as ds:
        kn, sigma = (float(ds.attrs.get(key, "nan")) for key in ("kn", "sigma"))
    if not (kn > 0 and sigma > 0):
        raise UserError(f"step-up start {path}: sim.nc attributes kn = {kn!r}, sigma = {sigma!r} must be > 0")
    return kn / sigma
