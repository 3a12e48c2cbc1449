"""Starting from anyone's configuration: the configuration-1 contract, LF_DEM's initial-configuration
format (import-lfdem --conf), and simulate --initial from either file kind, with a sim.nc's model
parameters unless overridden (every override named)."""

import gzip
import json

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.simulate.configuration import (
    Configuration,
    read_configuration,
    read_initial,
    write_configuration,
)
from forcespace.simulate.dataset import read_sim
from forcespace.simulate.initial import random_configuration
from tests.support.lfdem import lfdem_sample, requires_sample

CONF_SAMPLE = lfdem_sample() / "D2N300VF0.77Bidi1.4_0.5Square_7.dat.gz"

# a short run: N = 150 at phi 0.78, every step a sample and a snapshot
SHORT = ["--strain", "0.024", "--transient-strain", "0", "--sample-interval", "1e-9"]
SHORT += ["--snapshot-interval", "1e-9"]


def write_lfdem_conf(path, radius, position, box, disp=0.0, vf=0.78):
    """A configuration in LF_DEM's format (2D: our (x, y) is its (x, z), y = 0), exact to the bit."""
    small = int(np.sum(radius == radius.min()))
    box, disp = [float(v) for v in box], float(disp)  # repr of a Python float round-trips exactly
    lines = [
        "# np1 np2 vf lx ly lz vf1 vf2 disp",
        f"# {small} {radius.size - small} {vf} {box[0]!r} 0 {box[1]!r} {vf / 2} {vf / 2} {disp!r}",
    ]
    lines += [f"{x!r} 0 {y!r} {r!r}" for (x, y), r in zip(position.tolist(), radius.tolist(), strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_lfdem_conf_imports_known_positions_radii_box_and_phi(tmp_path):
    radius, box, position = random_configuration(150, 0.78, seed=3)
    disp = box[0] + 3.25  # LF_DEM's accumulated shift; ours is modulo Lx
    conf = write_lfdem_conf(tmp_path / "D2N150.dat", radius, position, box, disp)
    out = tmp_path / "conf.nc"
    assert main(["import-lfdem", "--conf", str(conf), "--out", str(out)]) == 0
    back = read_configuration(out)
    assert np.array_equal(back.position, position)  # printed with repr: exact
    assert np.array_equal(back.radius, radius) and np.array_equal(back.box, box)
    assert back.lees_edwards_shift == pytest.approx(3.25, abs=1e-12)
    # the area fraction follows from radii and box alone: the generator's target phi
    assert back.phi == pytest.approx(0.78, rel=1e-12)
    with xr.open_dataset(out) as ds:
        assert ds.attrs["contract"] == "configuration-1" and ds.attrs["N"] == 150
        assert ds.attrs["phi"] == pytest.approx(back.phi, rel=1e-15)


@requires_sample
def test_lfdem_sample_conf_gzipped():
    """LF_DEM's own file: 199 small and 101 large particles, phi 0.77 of its header from the radii."""
    from forcespace.simulate.lfdem.conf import read_conf

    conf, header = read_conf(CONF_SAMPLE)
    assert conf.radius.size == 300 and np.sum(conf.radius == 1) == 199 and np.sum(conf.radius == 1.4) == 101
    assert conf.box[0] == conf.box[1] == pytest.approx(40.244167436872374, rel=1e-15)
    assert conf.phi == pytest.approx(header["vf"], rel=1e-9)  # LF_DEM sized the box from vf
    with gzip.open(CONF_SAMPLE, "rt") as handle:
        first = handle.read().splitlines()[2].split()
    assert conf.position[0].tolist() == [float(first[0]), float(first[2])]  # x-z plane -> x-y
    # LF_DEM's generator makes it without overlaps: every surface gap under minimum images >= 0 up
    # to its relaxation tolerance (touching pairs at -1e-9 a); a wrong plane or box would put discs
    # on top of each other (overlaps of order a)
    from forcespace.simulate.lfdem.importer import minimum_image

    i, j = np.triu_indices(conf.radius.size, 1)
    d = minimum_image(conf.position, i, j, conf.box, conf.lees_edwards_shift)
    gap = np.linalg.norm(d, axis=1) - conf.radius[i] - conf.radius[j]
    assert gap.min() > -1e-6


def _last_snapshot_as_conf(sim_path, conf_path):
    ds = read_sim(sim_path)
    shift = float(ds["lees_edwards_shift"].values[-1])
    return write_lfdem_conf(
        conf_path, ds["radius"].values, ds["position"].values[-1], ds["box"].values[-1], shift
    )


def test_first_step_from_conf_equals_first_step_from_sim(tmp_path):
    """The same state given as LF_DEM conf (imported) and as a sim.nc snapshot: identical input, so a
    deterministic step must give bit-identical output (samples, snapshots, forces)."""
    sim = tmp_path / "start.nc"
    args = ["simulate", "--n", "150", "--phi", "0.78", "--strain", "0.016", "--transient-strain", "0"]
    assert main(args + ["--snapshot-interval", "0.008", "--out", str(sim)]) == 0
    conf_nc = tmp_path / "conf.nc"
    text = _last_snapshot_as_conf(sim, tmp_path / "conf.dat")
    assert main(["import-lfdem", "--conf", str(text), "--out", str(conf_nc)]) == 0
    a, b = tmp_path / "from_sim.nc", tmp_path / "from_conf.nc"
    assert main(["simulate", "--initial", str(sim), *SHORT, "--out", str(a)]) == 0
    assert main(["simulate", "--initial", str(conf_nc), *SHORT, "--out", str(b)]) == 0
    da, db = read_sim(a), read_sim(b)
    assert da.sizes["sample"] >= 2 and da.sizes["snapshot"] >= 2
    assert np.array_equal(da["position"].values[0], read_sim(sim)["position"].values[-1])
    for name in da.data_vars:
        assert np.array_equal(da[name].values, db[name].values), name
    assert da.attrs["initial_kind"] == "sim" and db.attrs["initial_kind"] == "configuration"


BAD_CONFS = [
    # (what, lines, where the error must point, word in the message)
    ("no header", ["1 0 1 1"], 1, "header"),
    ("header lacks lz", ["# np1 np2 vf lx ly", "# 1 0 0.1 9 0", "1 0 1 1"], 1, "lz"),
    ("fewer values than names", ["# np1 np2 vf lx ly lz", "# 1 0 0.1 9 0", "1 0 1 1"], 2, "values"),
    ("non-numeric header", ["# np1 np2 vf lx ly lz", "# 1 0 0.1 nine 0 9", "1 0 1 1"], 2, "lx"),
    ("3D", ["# np1 np2 vf lx ly lz", "# 1 0 0.1 9 9 9", "1 0 1 1"], 2, "ly"),
    ("missing column", ["# np1 np2 vf lx ly lz", "# 2 0 0.1 9 0 9", "1 0 1 1", "3 0 3"], 4, "columns"),
    ("non-numeric radius", ["# np1 np2 vf lx ly lz", "# 2 0 0.1 9 0 9", "1 0 1 1", "3 0 3 r"], 4, "radius"),
    ("too few particles", ["# np1 np2 vf lx ly lz", "# 3 0 0.1 9 0 9", "1 0 1 1", "3 0 3 1"], 4, "np1 + np2"),
    ("y out of plane", ["# np1 np2 vf lx ly lz", "# 2 0 0.1 9 0 9", "1 0 1 1", "3 0.5 3 1"], 4, "y"),
]


@pytest.mark.parametrize("what, lines, line, word", BAD_CONFS, ids=[b[0] for b in BAD_CONFS])
def test_bad_lfdem_conf_names_file_and_line_and_writes_nothing(tmp_path, capsys, what, lines, line, word):
    conf = tmp_path / "bad.dat"
    conf.write_text("\n".join(lines) + "\n")
    out = tmp_path / "conf.nc"
    assert main(["import-lfdem", "--conf", str(conf), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{conf}:{line}:" in err and word in err, err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.dat"]


def _configuration(n=40):
    radius, box, position = random_configuration(n, 0.5, seed=1)
    return Configuration(radius=radius, position=position, box=box, lees_edwards_shift=0.0)


@pytest.mark.parametrize(
    "variable, change",
    [
        ("position", lambda ds: ds["position"].values.__setitem__((3, 1), 1e3)),
        ("radius", lambda ds: ds["radius"].values.__imul__(0.5)),  # not in units of the small radius
        ("box", lambda ds: ds["box"].values.__setitem__(0, -1.0)),
        ("box", lambda ds: ds.__delitem__("box")),
        ("lees_edwards_shift", lambda ds: ds.__setitem__("lees_edwards_shift", ((), np.nan, {"units": "a"}))),
    ],
)
def test_configuration_contract_errors_name_file_and_variable(tmp_path, variable, change):
    path = tmp_path / "c.nc"
    write_configuration(_configuration(), path, {}, "test", "test")
    with xr.open_dataset(path) as handle:
        ds = handle.load()
    change(ds)
    ds.attrs.pop("phi")
    bad = tmp_path / "bad.nc"
    ds.to_netcdf(bad)
    with pytest.raises(ContractError, match=rf"{bad}: variable '{variable}'"):
        read_configuration(bad)


def test_initial_sim_without_time_series_is_enough(tmp_path):
    """--initial needs only radius and the snapshot variables of a sim.nc."""
    sim = tmp_path / "start.nc"
    args = ["simulate", "--n", "150", "--phi", "0.78", "--strain", "0.002", "--transient-strain", "0"]
    assert main(args + ["--out", str(sim)]) == 0
    with xr.open_dataset(sim) as handle:
        ds = handle.load()
    slim = tmp_path / "slim.nc"
    keep = ["radius", "position", "box", "lees_edwards_shift", "snapshot_strain"]
    ds = ds[keep]
    ds.attrs = {}  # no parameters either: the model is the command line's
    ds.to_netcdf(slim)
    conf, model = read_initial(slim, -1)
    assert np.array_equal(conf.position, ds["position"].values[-1]) and model == {}
    assert main(["simulate", "--initial", str(slim), *SHORT, "--out", str(tmp_path / "b.nc")]) == 0


def test_initial_sim_takes_its_model_and_names_every_override(tmp_path, capsys):
    sim = tmp_path / "start.nc"
    args = ["simulate", "--n", "150", "--phi", "0.78", "--strain", "0.002", "--transient-strain", "0"]
    assert main(args + ["--mu", "0.3", "--repulsion-length", "0.03", "--out", str(sim)]) == 0
    capsys.readouterr()
    # nothing given: the file's model (mu, repulsion length), said in the log and the attributes
    a = tmp_path / "a.nc"
    assert main(["simulate", "--initial", str(sim), *SHORT, "--out", str(a)]) == 0
    log = capsys.readouterr().out
    da = read_sim(a)
    assert da.attrs["model_mu"] == 0.3 and da.attrs["model_repulsion_length"] == 0.03
    assert json.loads(da.attrs["initial_model_from_file"]) == {"mu": 0.3, "repulsion_length": 0.03}
    assert json.loads(da.attrs["initial_model_overridden"]) == {}
    assert "mu = 0.3 from the file" in log and "OVERRIDDEN" not in log
    # an option given on the command line wins even at its default value, and is named
    b = tmp_path / "b.nc"
    assert main(["simulate", "--initial", str(sim), "--mu", "1", *SHORT, "--out", str(b)]) == 0
    log = capsys.readouterr().out
    db = read_sim(b)
    assert db.attrs["model_mu"] == 1.0 and db.attrs["model_repulsion_length"] == 0.03
    assert json.loads(db.attrs["initial_model_overridden"]) == {"mu": {"file": 0.3, "command_line": 1.0}}
    assert "mu = 0.3 in the file, OVERRIDDEN by the command line: 1.0" in log
    assert "repulsion_length = 0.03 from the file" in log
    # the state point is the file's: a different --phi is named as ignored
    c = tmp_path / "c.nc"
    assert main(["simulate", "--initial", str(sim), "--phi", "0.7", *SHORT, "--out", str(c)]) == 0
    assert "--phi 0.7 ignored: the file's state has phi = 0.78" in capsys.readouterr().out
    assert read_sim(c).attrs["phi"] == pytest.approx(0.78, rel=1e-12)


@pytest.mark.parametrize("name", ["D2N300VF0.77Bidi1.4_0.5Square_7.dat", "conf.dat.gz", "data_run.dat"])
def test_initial_given_an_lfdem_file_points_to_import_lfdem(tmp_path, capsys, name):
    """LF_DEM's text files (a configuration, a run's data_*.dat) are no netCDF start: --initial
    names the conversion, import-lfdem, rather than only refusing the file."""
    radius, box, position = random_configuration(40, 0.5, seed=1)
    conf = tmp_path / name
    write_lfdem_conf(conf.with_suffix("") if name.endswith(".gz") else conf, radius, position, box)
    if name.endswith(".gz"):
        conf.write_bytes(gzip.compress(conf.with_suffix("").read_bytes()))
    with pytest.raises(ContractError, match=r"import-lfdem --conf .*--initial"):
        read_initial(conf)
    assert main(["simulate", "--initial", str(conf), "--out", str(tmp_path / "sim.nc")]) == 2
    err = capsys.readouterr().err
    assert str(conf) in err and "import-lfdem" in err, err
    assert not (tmp_path / "sim.nc").exists()


def test_initial_given_another_unreadable_file_says_only_that(tmp_path):
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"\x00\x01 not a netCDF file")
    with pytest.raises(ContractError, match="not a readable netCDF file") as err:
        read_initial(junk)
    assert "import-lfdem" not in str(err.value)
