"""LF_DEM importer on the sample run in shared/samples/lfdem (N = 500, phi = 0.78, sigma/sigma0 = 2).

Tolerances come from the files' print precision: LF_DEM writes %g with 6 significant digits, so a
printed value v is exact to half a unit of its last digit, 0.5 * 10**(floor(log10|v|) - 5) (a
printed 0 is exact). Every bound below propagates those half-units linearly through the formula it
checks, so a wrong sign, axis or factor fails while rounding alone cannot.

Stress convention of the checks: the pair (dipole) stress is sigma = (6 pi / (Lx Ly)) sum over
pairs of separation (i to j) outer f_ij (force on i from j), in sigma0; repulsion gives negative
normal components, as in LF_DEM's st_ file.
"""

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.simulate.dataset import n_snapshots, read_sim, snapshot
from forcespace.simulate.lfdem.importer import import_lfdem
from tests.support.lfdem import LFDEM_SAMPLE, RUN_FILES, requires_sample, skip_without_sample

SAMPLE = LFDEM_SAMPLE
FILES = RUN_FILES


def halfulp(v):
    """Half a unit of the 6th significant digit of printed values (0 for printed zeros)."""
    v = np.abs(np.asarray(v, dtype=float))
    out = np.zeros_like(v)
    nz = v > 0
    out[nz] = 0.5 * 10.0 ** (np.floor(np.log10(v[nz])) - 5)
    return out


def raw_blocks(path):
    """Independent minimal reader: list of (meta, rows) per snapshot of a gzipped LF_DEM file."""
    out, meta, rows = [], {}, []
    with gzip.open(path, "rt") as handle:
        for line in handle:
            if line.startswith("# cumulated strain") and rows:
                out.append((meta, np.array(rows)))
                meta, rows = {}, []
            if line.startswith("# ") and " : " in line:
                key, value = line[2:].split(" : ")
                meta[key.strip()] = float(value)
            elif not line.startswith("#") and line.strip():
                rows.append([float(x) for x in line.split()])
    out.append((meta, np.array(rows)))
    return out


@pytest.fixture(scope="module")
def ds(lfdem_sim):
    """The sample run as the workflow's import-lfdem wrote it (conftest), read back."""
    return read_sim(lfdem_sim)


@pytest.fixture(scope="module")
def raw():
    skip_without_sample()
    return {kind: raw_blocks(FILES[kind]) for kind in ("par", "int")}


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    skip_without_sample()
    folder = tmp_path_factory.mktemp("plain")
    out = {}
    for kind, path in FILES.items():
        out[kind] = folder / path.name.removesuffix(".gz")
        with gzip.open(path, "rb") as src, open(out[kind], "wb") as dst:
            shutil.copyfileobj(src, dst)
    return out


# --------------------------------------------------------------------------- file level


def test_cli_plain_files_match_gzipped(ds, plain, tmp_path):
    out = tmp_path / "sim.nc"
    args = ["import-lfdem", "--data", plain["data"], "--par", plain["par"], "--int", plain["int"]]
    assert main([str(a) for a in args] + ["--st", str(plain["st"]), "--out", str(out)]) == 0
    back = read_sim(out)
    assert back.attrs["N"] == 500 and back.attrs["phi"] == 0.78 and back.attrs["sigma"] == 2.0
    assert back.attrs["jammed"] == 0 and back.attrs["lfdem_version"] == "00fa7cc0"
    assert n_snapshots(back) == 6 and back.sizes["sample"] == 255
    for name in ds.data_vars:
        np.testing.assert_array_equal(back[name].values, ds[name].values, err_msg=name)
    # what a restart needs: radii (both species), positions inside the box, box, shift, strain
    assert set(np.unique(back["radius"].values)) == {1.0, 1.4}
    pos, box = back["position"].values, back["box"].values
    assert np.all(pos >= 0) and np.all(pos < box[:, None, :])
    np.testing.assert_allclose(back["snapshot_strain"].values, [0, 0.5, 1, 1.5, 2, 2.5])
    assert back.attrs["kn"] == pytest.approx(400.009) and back.attrs["repulsion_length"] == pytest.approx(
        0.02, 1e-4
    )


def test_area_fraction_from_radii_and_box(ds):
    """phi = sum pi a^2 / (Lx Ly) to the precision of the printed box edge."""
    box = ds["box"].values[0]
    phi = np.pi * np.sum(ds["radius"].values ** 2) / box.prod()
    assert abs(phi - ds.attrs["phi"]) <= phi * 2 * halfulp(box[0]) / box[0] + halfulp(0.78)


# --------------------------------------------------------------------------- forces


def test_force_balance_holds_by_construction(ds):
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        scale = np.abs(s.pair_force).max()
        assert np.abs(s.force_balance_residual()).max() <= 1e-13 * scale * 10


def test_pair_forces_are_on_i_from_j(ds):
    """Repulsion pushes i away from j: f_rep . separation < 0 for every pair, and it equals the
    model |F_R| = a_i a_j / (a_i + a_j) exp(-h / lambda) at positive gaps."""
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        a = ds["radius"].values
        dot = np.sum(s.force_repulsive * s.separation, axis=1)
        assert np.all(dot <= 0) and np.mean(dot < 0) > 0.99
        amp = a[s.pair_i] * a[s.pair_j] / (a[s.pair_i] + a[s.pair_j])
        model = amp * np.exp(-np.maximum(s.gap, 0) / ds.attrs["repulsion_length"])
        norm = np.linalg.norm(s.force_repulsive, axis=1)
        ok = norm > 1e-3  # relative print precision 1e-5 of the gap, times h/lambda up to 7
        np.testing.assert_allclose(norm[ok], model[ok], rtol=1e-3)


def _rounding_bound(s, meta, p, q):
    """Largest |drag - body| per particle (N, 2) that the printed digits of the inputs allow."""
    gd, z, a = meta["shear rate"], p[:, 4], p[:, 1]
    bound = a[:, None] * np.stack(
        [halfulp(p[:, 5]) + np.abs(z) * halfulp(gd) + gd * halfulp(z), halfulp(p[:, 7])], axis=1
    )
    # each pair force: normal norms times the (renormalised) normal, plus the tangential parts
    n = q[:, [3, 5]]
    dn = halfulp(n)
    dn_unit = dn + np.abs(n) * dn.sum(axis=1, keepdims=True)
    fn = q[:, 7] + q[:, 11] + q[:, 15]
    dfn = halfulp(q[:, 7]) + halfulp(q[:, 11]) + halfulp(q[:, 15])
    df = dfn[:, None] * np.abs(n) + np.abs(fn)[:, None] * dn_unit
    df += halfulp(q[:, [8, 10]]) + halfulp(q[:, [12, 14]])
    np.add.at(bound, s.pair_i, df)
    np.add.at(bound, s.pair_j, df)
    return bound


def test_drag_balances_pair_forces_away_from_contacts(ds, raw):
    """Minus the sum of pair forces is LF_DEM's one-body drag -a_i (U_i - U_inf(r_i)) exactly (to
    print precision) on every particle without a contact; the exceptions all touch a contact
    (LF_DEM's int file lacks part of the forces there). The regression slope over all particles is
    1 within 4 of its standard errors; the correlation is reported."""
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        bound = _rounding_bound(s, raw["par"][k][0], raw["par"][k][1], raw["int"][k][1])
        off = np.any(np.abs(ds["lfdem_drag"].values[k] - s.body_force) > bound, axis=1)
        touching = np.zeros(len(bound), bool)
        contact = s.contact_state > 0
        touching[s.pair_i[contact]] = touching[s.pair_j[contact]] = True
        assert not np.any(off & ~touching), f"snapshot {k}: unbalanced particles without contact"
        if k == 0:  # a random start without contacts: every particle balances
            assert not off.any()
        else:  # the sample does have such particles (8 to 25 of 500)
            assert off.any()
        slope = ds.attrs["drag_check_slope"][k]
        assert abs(slope - 1) <= 4 * ds.attrs["drag_check_slope_err"][k] + 1e-4


@requires_sample
def test_inferred_normal_forces_complete_the_balance(raw):
    """What the int file lacks is a normal force on a few contact pairs: with those inferred
    (--infer-missing), every particle balances LF_DEM's drag within twice the rounding bound (one
    bound for the data, one for the inferred forces dropped as rounding), four orders of magnitude
    below the imbalance without them; the invariant stays exact and the time series unchanged."""
    ds = import_lfdem(FILES["data"], FILES["par"], FILES["int"], infer_missing=True)
    assert ds.attrs["inferred_missing_normal_forces"] == 1
    lam = ds["lfdem_inferred_normal_force"].values
    assert np.all(lam[ds["contact_state"].values == 0] == 0) and np.count_nonzero(lam) > 0
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        bound = _rounding_bound(s, raw["par"][k][0], raw["par"][k][1], raw["int"][k][1])
        resid = np.abs(ds["lfdem_drag"].values[k] - s.body_force)
        assert resid.max() <= 2 * bound.max(), f"snapshot {k}"
        assert np.abs(s.force_balance_residual()).max() <= 1e-12
        # the inferred part of the lubrication force is along the normal
        offsets = np.concatenate([[0], np.cumsum(ds["interaction_count"].values)])
        lam_k = lam[offsets[k] : offsets[k + 1], None]
        nrm = s.separation / np.linalg.norm(s.separation, axis=1)[:, None]
        expected = _raw_lubrication(raw["int"][k][1]) - lam_k * nrm
        np.testing.assert_allclose(s.force_lubrication, expected, atol=1e-12)


def _raw_lubrication(q):
    n = q[:, [3, 5]] / np.linalg.norm(q[:, [3, 5]], axis=1)[:, None]
    return -q[:, 7, None] * n + q[:, [8, 10]]


# --------------------------------------------------------------------------- geometry


def test_lees_edwards_shift_from_strain(ds):
    """Header shift = strain * Ly modulo Lx (to the printed digits of the header and box)."""
    box = ds["box"].values
    strain = ds["snapshot_strain"].values
    shift = ds["lees_edwards_shift"].values
    expected = np.mod(strain * box[:, 1], box[:, 0])
    d = np.abs(shift - expected)
    d = np.minimum(d, box[:, 0] - d)  # periodic in Lx
    assert np.all(d <= halfulp(shift) + halfulp(box[:, 0]) * (strain + 2))


def test_separation_and_gap_reconstructions_agree(ds, raw):
    """The minimum image of the imported positions equals n (2 + gap) (a_i + a_j) / 2 of the int
    file, and |separation| - a_i - a_j equals the imported gap, within the rounding of positions,
    box, shift, normal and gap."""
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        (meta, p), (_, q) = raw["par"][k], raw["int"][k]
        a = ds["radius"].values
        abar = 0.5 * (a[s.pair_i] + a[s.pair_j])
        n, xi = q[:, [3, 5]], q[:, 6]
        from_normal = n * ((2 + xi) * abar)[:, None]
        dpos = halfulp(p[:, [2, 4]])
        wrap = halfulp(s.box[0]) * 3 + halfulp(meta["shear disp"])  # box and shift images
        bound = dpos[s.pair_i] + dpos[s.pair_j] + wrap
        bound += (2 + xi)[:, None] * abar[:, None] * halfulp(n) + abar[:, None] * halfulp(xi)[
            :, None
        ] * np.abs(n)
        bound += np.abs(from_normal) * np.sum(halfulp(n), axis=1, keepdims=True)  # unit-norm rounding
        assert np.all(np.abs(s.separation - from_normal) <= bound), f"snapshot {k}"
        gap_pos = np.linalg.norm(s.separation, axis=1) - 2 * abar
        assert np.all(np.abs(gap_pos - s.gap) <= bound.sum(axis=1)), f"snapshot {k}"
        assert np.all(np.abs(s.separation) < s.box / 2)


def test_contact_states_and_counts_match_time_series(ds, raw):
    """At each snapshot the data file's interaction count, frictional fraction and min gap
    follow from the imported interactions (the st_ / data line at the snapshot's strain)."""
    strain = ds["strain"].values
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        line = np.argmin(np.abs(strain - s.strain))
        assert abs(strain[line] - s.strain) < 1e-9
        # LF_DEM states 2 (non-sliding) and 3 (sliding) -> 1 and 2; no frictionless ones here
        lf = raw["int"][k][1][:, 2].astype(int)
        np.testing.assert_array_equal(s.contact_state, np.array([0, 2, 1, 2])[lf])
        n_int = len(s.pair_i)
        frac = np.count_nonzero(s.contact_state) / n_int
        # the data file prints 2 Nc / N to 6 digits
        assert (
            abs(ds["frictional_fraction"].values[line] - frac)
            <= halfulp(frac * n_int * 2 / 500) * 250 / n_int
        )
        reduced = raw["int"][k][1][:, 6]
        assert ds["max_overlap"].values[line] == max(0.0, -reduced.min())


# --------------------------------------------------------------------------- stresses


def _dipole(separation, force, box):
    """(xx, xy, yy) of (6 pi / (Lx Ly)) sum separation outer force, symmetrised, in sigma0."""
    t = np.einsum("ma,mb->ab", separation, force) * 6 * np.pi / np.prod(box)
    return np.array([t[0, 0], 0.5 * (t[0, 1] + t[1, 0]), t[1, 1]])


def _pair_stress(s, force):
    return _dipole(s.separation, force, s.box)


def test_time_series_stresses_match_st_file(ds):
    """viscosity parts times the shear rate (data_) equal the st_ tensors' xz components, and N1
    and the pressure follow from the st_ total tensor, to print precision."""
    gd = ds["shear_rate"].values
    total = ds["lfdem_stress_total"].values
    tol = lambda *vals: sum(halfulp(v) for v in vals)  # noqa: E731
    visc = ds["viscosity"].values
    np.testing.assert_array_less(
        np.abs(ds["stress_xy"].values - total[:, 1]), tol(visc) * gd + visc * tol(gd) + tol(2.0)
    )
    np.testing.assert_allclose(total[:, 1], ds.attrs["sigma"], atol=halfulp(2.0))
    for name, parts in (
        ("stress_xy_repulsive", ["repulsion"]),
        ("stress_xy_contact", ["contact"]),
        ("stress_xy_hydro", ["hydro", "dashpot"]),
    ):
        st = sum(ds[f"lfdem_stress_{p}"].values[:, 1] for p in parts)
        eta = ds[name].values / np.where(gd > 0, gd, 1)
        bound = (
            (len(parts) * halfulp(eta)) * gd
            + np.abs(eta) * halfulp(gd)
            + sum(halfulp(ds[f"lfdem_stress_{p}"].values[:, 1]) for p in parts)
        )
        assert np.all(np.abs(ds[name].values - st) <= bound * 1.0001), name
    n1 = total[:, 0] - total[:, 2]
    n1_bound = (
        halfulp(total[:, 0])
        + halfulp(total[:, 2])
        + halfulp(ds["normal_stress_difference_1"].values / gd) * gd
    )
    n1_bound += np.abs(ds["normal_stress_difference_1"].values / gd) * halfulp(gd)
    assert np.all(np.abs(ds["normal_stress_difference_1"].values - n1) <= n1_bound * 1.0001)
    p = -(total[:, 0] + total[:, 2]) / 2
    p_bound = (halfulp(total[:, 0]) + halfulp(total[:, 2])) / 2 + 1.5 * halfulp(ds["pressure"].values / 1.5)
    assert np.all(np.abs(ds["pressure"].values - p) <= p_bound * 1.0001)


def test_pair_stress_two_methods_and_st_file(ds, raw):
    """The dipole stress of the imported (separation, force) pairs equals the one computed
    independently from the raw int file (normal n (2 + gap) abar, forces as printed) within the
    propagated rounding, for repulsion and contacts. LF_DEM's st_ contact and repulsion tensors
    also hold the lubrication stresslet induced by those forces (its "GU" term, needing the
    resistance matrix, see test_st_repulsion_is_dipole_plus_induced_stresslet); the sizes are in
    benchmarks/README.md ("LF_DEM sample")."""
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        q = raw["int"][k][1]
        a = ds["radius"].values
        abar = 0.5 * (a[s.pair_i] + a[s.pair_j])
        n = q[:, [3, 5]]
        r = n * ((2 + q[:, 6]) * abar)[:, None]
        f_rep = -q[:, 15, None] * n
        f_con = -q[:, 11, None] * n + q[:, [12, 14]]
        area = s.box.prod()
        for force, raw_force in ((s.force_repulsive, f_rep), (s.force_contact, f_con)):
            mine = _pair_stress(s, force)
            ref = np.einsum("ma,mb->ab", r, raw_force) * 6 * np.pi / area
            ref = np.array([ref[0, 0], 0.5 * (ref[0, 1] + ref[1, 0]), ref[1, 1]])
            # separation rounding (positions, ~1e-4 a) times |f|, summed over pairs
            fmag = np.linalg.norm(raw_force, axis=1)
            bound = 6 * np.pi / area * np.sum(fmag * (4 * halfulp(20.0) + 3 * halfulp(s.box[0])))
            bound += 6 * np.pi / area * np.sum(np.linalg.norm(r, axis=1) * 3 * halfulp(fmag + 1e-300))
            assert np.all(np.abs(mine - ref) <= bound), f"snapshot {k}"
        # sign convention: repulsion pushes outwards, so its dipole normal stresses are negative
        assert np.all(_pair_stress(s, s.force_repulsive)[[0, 2]] < 0)


# --------------------------------------------------------------------------- bad input


def _edit(src, dst, fn):
    lines = Path(src).read_text().splitlines(keepends=True)
    Path(dst).write_text("".join(fn(lines)))
    return dst


def _run_cli(files, out):
    argv = [
        "import-lfdem",
        "--data",
        files["data"],
        "--par",
        files["par"],
        "--int",
        files["int"],
        "--out",
        out,
    ]
    return main([str(a) for a in argv])


@pytest.mark.parametrize(
    "kind, edit, message",
    [
        # a value that is not a number: file, line and field named
        ("int", lambda ls: [l.replace("0.303337", "0.3x3337", 1) for l in ls], "line 27: value '0.3x3337'"),
        # a missing column description
        (
            "int",
            lambda ls: [l for l in ls if "normal repulsive" not in l],
            "norm of the normal repulsive force",
        ),
        # one particle line dropped from the second snapshot
        ("par", lambda ls: ls[:530] + ls[531:], "has 499 particles, np = 500"),
        # inconsistent particle counts between files
        ("data", lambda ls: [l.replace("# np 500", "# np 400") for l in ls], "'np': is 400"),
        # a truncated line
        (
            "int",
            lambda ls: ls[:30] + [" ".join(ls[30].split()[:9]) + "\n"] + ls[31:],
            "line 31: has 9 columns",
        ),
        # an interaction label outside the particles
        (
            "int",
            lambda ls: ls[:24] + ["0 777" + ls[24][ls[24].index(" ", 2) :]] + ls[25:],
            "label 777 outside",
        ),
        # par and int snapshots out of step
        ("int", lambda ls: ls[:1277], "has 1 snapshots"),
    ],
)
def test_bad_input_names_file_line_and_field(plain, tmp_path, capsys, kind, edit, message):
    files = dict(plain)
    files[kind] = _edit(plain[kind], tmp_path / plain[kind].name, edit)
    with pytest.raises(ContractError, match=None) as err:
        import_lfdem(files["data"], files["par"], files["int"])
    assert message in str(err.value) and plain[kind].name in str(err.value)
    out = tmp_path / "sim.nc"
    assert _run_cli(files, out) == 2 and not out.exists()
    assert message in capsys.readouterr().err
    assert not list(tmp_path.glob(".sim.nc.*"))  # no temporary left behind


def test_missing_file_and_gzip_detection(plain, tmp_path):
    with pytest.raises(ContractError, match="does not exist"):
        import_lfdem(plain["data"], tmp_path / "par_missing.dat", plain["int"])
    # gzip is detected by content, not by the name
    disguised = tmp_path / "par_disguised.dat"
    shutil.copy(FILES["par"], disguised)
    ds = import_lfdem(plain["data"], disguised, plain["int"])
    assert ds.sizes["particle"] == 500
    broken = tmp_path / "par_broken.dat.gz"
    broken.write_bytes(FILES["par"].read_bytes()[:5000])
    with pytest.raises(ContractError, match="par_broken"):
        import_lfdem(plain["data"], broken, plain["int"])


def test_simulate_restarts_from_the_import(ds, tmp_path):
    """`simulate --initial` accepts the imported file: from LF_DEM's first snapshot (no contacts, so
    the missing tangential springs do not matter) its first shear rate is LF_DEM's, within the
    rounding of the printed positions (gaps to 1e-4 a against lambda = 0.02 a: a few 1e-3)."""
    pytest.importorskip("forcespace.simulate.run")
    from forcespace.io import write_dataset

    src = write_dataset(ds, tmp_path / "lfdem.nc")
    out = tmp_path / "restart.nc"
    argv = ["simulate", "--initial", str(src), "--initial-snapshot", "0", "--strain", "0.0005"]
    assert main(argv + ["--sample-interval", "0.0001", "--out", str(out)]) == 0
    back = read_sim(out)
    assert back.attrs["N"] == 500 and back.attrs["phi"] == pytest.approx(ds.attrs["phi"], abs=1e-4)
    np.testing.assert_allclose(back["radius"].values, ds["radius"].values)
    assert back["shear_rate"].values[0] == pytest.approx(ds["shear_rate"].values[0], rel=5e-3)


def _synthetic_run(folder, box, shift, strain, rows, links):
    """LF_DEM-format files (headers of the sample) for a hand-made configuration.

    rows: (radius, x, z) in LF_DEM's centred frame; links: (i, j, nx, nz, reduced gap)."""
    n = len(rows)
    out = {}
    for kind in ("data", "par", "int"):
        with gzip.open(FILES[kind], "rt") as handle:
            header = []
            for line in handle:
                if not line.startswith("#") or line.startswith("# cumulated"):
                    break
                header.append(line)
        header = [
            f"# np {n}\n" if h.startswith("# np")
            else f"# Lx {box:g}\n" if h.startswith("# Lx")
            else f"# Lz {box:g}\n" if h.startswith("# Lz")
            else h
            for h in header
        ]  # fmt: skip
        meta = [f"# cumulated strain : {strain:g}\n", f"# shear disp : {shift:g}\n",
                "# shear rate : 0.01\n", "# target stress : 2\n"]  # fmt: skip
        if kind == "data":
            body = [" ".join(["0"] * 24 + ["400", "200"] + ["0"] * 4) + "\n"]  # kn, kt in columns 25, 26
        elif kind == "par":
            body = [f"{k} {a:g} {x:.9g} 0 {z:.9g}" + " 0" * 10 + "\n" for k, (a, x, z) in enumerate(rows)]
        else:
            zeros = " 0" * 8  # lubrication and contact parts
            body = [f"{i} {j} 0 {nx:.9g} 0 {nz:.9g} {g:g}{zeros} 0.1 0\n" for i, j, nx, nz, g in links]
        out[kind] = folder / f"{kind}_synthetic.dat"
        out[kind].write_text("".join(header + ([] if kind == "data" else meta) + body))
    return out


@requires_sample  # the synthetic files take the sample's headers
def test_lees_edwards_pair_across_the_boundary(tmp_path):
    """A pair straddling the gradient boundary at a shift that is neither 0 nor Lx/2 (the sample's
    snapshots only have those): LF_DEM's shear disp grows with positive strain, so the image above
    sits at x + shift; the normal from i to j's image above must match the imported separation."""
    box, shift = 20.0, 7.3
    sep = np.array([np.sqrt(2.02**2 - 1.1**2), 1.1])  # i near the top, j's image above it
    xi, zi = -5.0, 9.5
    xj, zj = xi + sep[0] - shift, zi + sep[1] - box  # j itself, seen below
    xj = (xj + box / 2) % box - box / 2
    files = _synthetic_run(tmp_path, box, shift, shift / box, [(1, xi, zi), (1, xj, zj)],
                           [(0, 1, *(sep / 2.02), 0.02)])  # fmt: skip
    ds = import_lfdem(files["data"], files["par"], files["int"])
    s = snapshot(ds, 0)
    np.testing.assert_allclose(s.separation[0], sep, atol=1e-8)
    np.testing.assert_allclose(s.gap, [0.02], atol=1e-12)
    assert np.all((s.position >= 0) & (s.position < box))
    # repulsion 0.1 F0 along -n on i, and the recomputed body forces balance it
    np.testing.assert_allclose(s.force_repulsive[0], -0.1 * sep / 2.02, atol=1e-9)
    np.testing.assert_allclose(s.body_force, [0.1 * sep / 2.02, -0.1 * sep / 2.02], atol=1e-9)


def test_st_repulsion_is_dipole_plus_induced_stresslet(ds):
    """At strain 0 (no contacts) LF_DEM's st_ repulsion tensor is the dipole of the imported
    repulsive forces plus the lubrication stresslet those forces induce (the "GU" term). The
    simulator, from the imported configuration, computes that induced part as its repulsive stress
    minus its own repulsive dipole; the two agree within the bound that the printed positions put on
    the forces (gaps to 2 sqrt(2) halfulp(x) against lambda, and 6 printed digits), applied to the
    dipole sum. The induced part itself is 20 % of the dipole, far above that bound."""
    suspension = pytest.importorskip("forcespace.simulate")
    s = snapshot(ds, 0)
    r = suspension.evaluate_configuration(ds["radius"].values, s.box, s.position, s.lees_edwards_shift, 2.0)
    ev = r["evaluation"]
    unit = ev.sep / np.linalg.norm(ev.sep, axis=1)[:, None]
    induced_sim = r["stress_repulsive"] - _dipole(ev.sep, -ev.frep[:, None] * unit, s.box)
    dipole = _pair_stress(s, s.force_repulsive)
    induced_lfdem = ds["lfdem_stress_repulsion"].values[0] - dipole
    fmag = np.linalg.norm(s.force_repulsive, axis=1)
    dh = 2 * np.sqrt(2) * halfulp(s.box[0]) + halfulp(0.02)  # position rounding on a gap, and of lambda
    per_pair = fmag * (dh / ds.attrs["repulsion_length"] + 1e-5) * np.linalg.norm(s.separation, axis=1)
    bound = 6 * np.pi / s.box.prod() * per_pair.sum()
    assert np.all(np.abs(induced_sim - induced_lfdem) <= bound)
    assert np.all(np.abs(induced_lfdem[[0, 2]]) > 10 * bound)
