"""Claims over seeds (docs/claims.md "Seeds"): a planted effect in every seed is reproduced, a null
one is not, and seeds that disagree beyond their within-run errors leave it not resolved; files
judged by other thresholds are refused, naming the file."""

import dataclasses

import numpy as np
import pytest
import xarray as xr

from forcespace.claims import verdict as vd
from forcespace.claims.report import write_all
from forcespace.claims.seeds import combine_seeds, combined_component, side_by_side, write_seeds
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED, Row
from forcespace.cli import main
from forcespace.errors import ContractError

CFG = Settings()  # n_sigmas 2


def _rows(a1, per_state, count=(3, 3, 5), threshold=0.1):
    """A seed's rows: a1 (one value, test > threshold), a2 (must hold at each state, > 0.1) from
    {label: (value, error)}, g2 (a count >= 2 with bounds)."""
    a1_row = vd.tested(Row("a", "a1", "s", "stat", "1", ">", threshold), *a1, CFG.n_sigmas)
    labels = list(per_state)
    a2_row = vd.tested_all(
        Row("a", "a2", "s", "stat", "1", ">", 0.1),
        labels,
        [per_state[k][0] for k in labels],
        [per_state[k][1] for k in labels],
        CFG.n_sigmas,
    )
    g2_row = vd.bounded(Row("g", "g2", "s", "count", "1", ">=", 2.0), *count)
    return [a1_row, a2_row, g2_row]


def _files(tmp_path, seeds, cfg=CFG):
    paths = []
    for k, rows in enumerate(seeds):
        nc, md = tmp_path / f"claims{k}.nc", tmp_path / f"claims{k}.md"
        write_all(rows, cfg, {}, nc, md)
        paths.append(nc)
    return paths


def test_combined_error_is_the_larger_of_within_and_between():
    mean, err, within, between, k = combined_component([0.6, -0.2], [0.05, 0.05])
    assert (mean, k) == (pytest.approx(0.2), 2)
    assert within == pytest.approx(np.hypot(0.05, 0.05) / 2)
    assert between == pytest.approx(0.4) and err == between
    mean, err, within, between, k = combined_component([0.5, 0.52, np.nan], [0.05, 0.05, 0.05])
    assert k == 2 and err == pytest.approx(within)  # seeds agree: the within-run error decides
    _, err, _, between, k = combined_component([0.5], [0.05])
    assert k == 1 and np.isnan(between) and err == 0.05


def test_planted_null_and_disagreeing_seeds(tmp_path):
    """Planted: a1 0.5 and 0.52 (+-0.05) in both seeds > 0.1: reproduced. Null: 0.0 and 0.02:
    not reproduced, though neither seed alone resolves it (0 +- 2 x 0.05 reaches 0.1; the mean's
    error is 0.035). Seeds 0.6 and -0.2 (+-0.05): each seed alone is decided, but the mean 0.2 has
    a between-seed error of 0.4: not resolved (with the within-run error alone it would pass)."""
    state = {"sigma=2": (0.5, 0.05), "sigma=5": (0.6, 0.05)}
    cases = {
        REPRODUCED: [(0.5, 0.05), (0.52, 0.05)],
        NOT_REPRODUCED: [(0.0, 0.05), (0.02, 0.05)],
        NOT_RESOLVED: [(0.6, 0.05), (-0.2, 0.05)],
    }
    for want, a1 in cases.items():
        paths = _files(tmp_path, [_rows(v, state) for v in a1])
        combined, per_seed, _, _ = combine_seeds(paths)
        assert combined[0].part == "a1" and combined[0].verdict == want, (want, combined[0])
        if want == NOT_REPRODUCED:
            assert [r[0].verdict for r in per_seed] == [NOT_RESOLVED, NOT_RESOLVED]
    assert [r[0].verdict for r in per_seed] == [REPRODUCED, NOT_REPRODUCED]


def test_each_state_of_a_part_is_combined_over_the_seeds_that_have_it(tmp_path):
    """a2 must hold at every state: sigma=5 fails in seed 1 only (0.05 against 0.6): the mean 0.325
    has a between-seed error of 0.275, so a2 is not resolved; a state only seed 2 has (sigma=10)
    is combined from that seed and named."""
    seeds = [
        _rows((0.5, 0.05), {"sigma=2": (0.5, 0.02), "sigma=5": (0.05, 0.02)}),
        _rows((0.5, 0.05), {"sigma=2": (0.52, 0.02), "sigma=5": (0.6, 0.02), "sigma=10": (0.9, 0.02)}),
    ]
    combined, _, _, _ = combine_seeds(_files(tmp_path, seeds))
    a2 = combined[1]
    assert a2.verdict == NOT_RESOLVED and "decided by sigma=5" in a2.note
    assert [c[0] for c in a2.components] == ["sigma=2", "sigma=5", "sigma=10"]
    assert "sigma=10: 0.9 (within 0.02, between nan, 1 seeds)" in a2.note


def test_a_count_is_decided_per_seed(tmp_path):
    """g2 (a count, test >= 2): bounds 3-5 in both seeds: reproduced; 3-5 and 0-1: not
    reproduced; 3-5 and no input: reproduced, from the one seed."""
    state = {"sigma=2": (0.5, 0.05)}
    same = combine_seeds(_files(tmp_path, [_rows((0.5, 0.05), state), _rows((0.5, 0.05), state)]))[0]
    assert same[2].verdict == REPRODUCED
    other = [_rows((0.5, 0.05), state), _rows((0.5, 0.05), state, count=(0, 0, 1))]
    assert combine_seeds(_files(tmp_path, other))[0][2].verdict == NOT_REPRODUCED
    # a seed without the MD (its g2 input missing) leaves the count to the seed that has it
    missing = _rows((0.5, 0.05), state)
    missing[2] = vd.unresolved(Row("g", "g2", "s", "count", "1", ">=", 2.0), vd.INPUT_MISSING, "no MD")
    g2 = combine_seeds(_files(tmp_path, [_rows((0.5, 0.05), state), missing]))[0][2]
    assert g2.verdict == REPRODUCED and "1 of 2 have it" in g2.note


def test_files_judged_by_other_thresholds_are_refused_naming_the_file(tmp_path):
    state = {"sigma=2": (0.5, 0.05)}
    paths = _files(tmp_path, [_rows((0.5, 0.05), state), _rows((0.5, 0.05), state, threshold=0.2)])
    with pytest.raises(ContractError, match="claims1.nc.*thresholds differ"):
        combine_seeds(paths)
    (tmp_path / "other").mkdir()
    other = _files(tmp_path / "other", [_rows((0.5, 0.05), state)], cfg=dataclasses.replace(CFG, n_sigmas=3))
    with pytest.raises(ContractError, match="n_sigmas"):
        combine_seeds([paths[0], other[0]])
    with pytest.raises(ContractError, match="does not exist"):
        combine_seeds([tmp_path / "none.nc"])


def test_claims_seeds_command_writes_the_seed_columns(tmp_path):
    state = {"sigma=2": (0.5, 0.05)}
    paths = _files(tmp_path, [_rows((0.5, 0.05), state), _rows((0.52, 0.05), state)])
    out, md = tmp_path / "seeds.nc", tmp_path / "seeds.md"
    args = ["claims-seeds", "--claims", *map(str, paths), "--labels", "seed 1", "seed 2"]
    assert main([*args, "--out", str(out), "--markdown", str(md)]) == 0
    with xr.open_dataset(out) as ds:
        assert ds["seed_value"].shape == (3, 2)
        assert list(ds["seed_label"].values) == ["seed 1", "seed 2"]
        assert ds["verdict"].values[0] == REPRODUCED
        assert ds.attrs["tier"] == "quick over 2 seeds"
    text = md.read_text()
    assert "| seed 1 | seed 2 | over the seeds |" in text
    assert "| a1 | > 0.1 | 0.5 ± 0.05 (reproduced) | 0.52 ± 0.05 (reproduced) |" in text


def test_compare_puts_studies_side_by_side_without_combining(tmp_path):
    """--compare: an effect at N = 2000 (0.5) and none at N = 500 (0.0) stay two columns, each with
    its own verdict, and no combined column appears; --out is then not needed."""
    state = {"sigma=2": (0.5, 0.05)}
    paths = _files(tmp_path, [_rows((0.0, 0.02), state), _rows((0.5, 0.05), state)])
    md = tmp_path / "n500_n2000.md"
    args = ["claims-seeds", "--compare", "--claims", *map(str, paths), "--labels", "N = 500", "N = 2000"]
    assert main([*args, "--markdown", str(md)]) == 0
    text = md.read_text()
    assert "| a1 | > 0.1 | 0 ± 0.02 (not reproduced) | 0.5 ± 0.05 (reproduced) |" in text
    assert "over the seeds" not in text
    assert main(["claims-seeds", "--claims", str(paths[0]), "--markdown", str(md)]) == 2  # no --out


def test_the_combined_tables_carry_the_files_own_statistics_not_the_current_ones(tmp_path):
    """Seeds judged by an earlier version (2, before the freeze commit was recorded) combine into
    tables and a file that say version 2; a version-2 seed beside a version-3 one is refused by name."""
    state = {"sigma=2": (0.5, 0.05)}
    paths = _files(tmp_path, [_rows((0.5, 0.05), state), _rows((0.52, 0.05), state)])
    with xr.open_dataset(paths[0]) as ds:
        assert (ds.attrs["statistics_version"], ds.attrs["statistics_commit"]) == (3, "2a512ec")
    old = []
    for k, path in enumerate(paths):
        with xr.open_dataset(path) as ds:
            ds = ds.load()
        ds.attrs["statistics_version"] = 2
        del ds.attrs["statistics_commit"]
        old.append(tmp_path / f"v2_{k}.nc")
        ds.to_netcdf(old[-1])
    out, md = tmp_path / "seeds.nc", tmp_path / "seeds.md"
    write_seeds(old, out, md, ["seed 1", "seed 2"])
    assert "tier, version 2, over 2 seeds" in md.read_text()
    with xr.open_dataset(out) as ds:
        assert ds.attrs["statistics_version"] == 2 and "statistics_commit" not in ds.attrs
    assert "Statistics version 2, the same thresholds" in side_by_side(old, ["a", "b"])
    with pytest.raises(ContractError, match="v2_0.nc.*statistics_version"):
        combine_seeds([paths[1], old[0]])
    write_seeds(paths, out, md, ["seed 1", "seed 2"])
    assert "tier, version 3, frozen at commit 2a512ec, over 2 seeds" in md.read_text()
