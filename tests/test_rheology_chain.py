"""The rheology chain on files: synthetic sim.nc runs drawn from the mean-field model with AR(1) noise
-> flowcurve -> meanfield -> shear-rate-pdf -> Figs. 1-3, through the command line the rules use.
Jammed, too-short and NaN runs are kept, flagged, left out of the fit and listed."""

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from forcespace import schema
from forcespace.cli import main
from forcespace.io import open_dataset, write_dataset
from forcespace.plotstyle import save
from forcespace.rheology import meanfield as mf
from forcespace.rheology.dataset import read_flowcurve
from forcespace.rheology.pdf import resolve_phi
from forcespace.rheology.plot import (
    figure_shear_rate_pdf,
    plot_flow_curve,
    plot_flow_state_diagram,
    plot_shear_rate_pdf,
)
from forcespace.rheology.synthetic import synthetic_sim

ROOT = Path(__file__).resolve().parents[1]
TRUE = np.array([0.78, 0.102, 0.173, 0.84, 0.79])
PHI, SIGMA = [0.74, 0.76, 0.78, 0.8], [0.5, 1, 2, 5, 10]
RHO, NOISE, TRANSIENT = 0.8, 0.05, 1.0


@pytest.fixture(scope="module")
def sims(tmp_path_factory):
    root = tmp_path_factory.mktemp("rheology")
    paths = {}
    for i, phi in enumerate(PHI):
        for j, sigma in enumerate(SIGMA):
            eta = float(mf.viscosity(phi, sigma, TRUE))
            jam = not math.isfinite(eta)
            ds = synthetic_sim(
                phi, sigma, 1e7 if jam else eta, rho=RHO, rel_noise=NOISE, jammed=jam, seed=10 * i + j
            )
            paths[(phi, sigma)] = write_dataset(ds, root / "sim" / f"phi{phi:g}_sigma{sigma:g}.nc")
    eta = float(mf.viscosity(0.72, 1.0, TRUE))
    short = synthetic_sim(0.72, 1.0, eta, n_samples=106, seed=99)  # ~6 samples after the transient
    paths[(0.72, 1.0)] = write_dataset(short, root / "sim" / "phi0.72_sigma1.nc")
    broken = synthetic_sim(0.72, 2.0, float(mf.viscosity(0.72, 2.0, TRUE)), seed=98)
    broken["shear_rate"].values[500] = np.nan
    paths[(0.72, 2.0)] = write_dataset(broken, root / "sim" / "phi0.72_sigma2.nc")
    return root, paths


@pytest.fixture(scope="module")
def chain(sims):
    root, paths = sims
    files = [str(p) for p in paths.values()]
    out = {name: root / f"{name}.nc" for name in ("flowcurve", "meanfield", "pdf")}
    assert (
        main(["flowcurve", *files, "--transient-strain", str(TRANSIENT), "--out", str(out["flowcurve"])]) == 0
    )
    assert main(["meanfield", str(out["flowcurve"]), "--out", str(out["meanfield"])]) == 0
    argv = ["shear-rate-pdf", *files, "--transient-strain", str(TRANSIENT), "--bootstrap", "200"]
    assert main([*argv, "--out", str(out["pdf"])]) == 0
    return root, out


def test_flowcurve_averages_and_flags(chain, sims):
    _, out = chain
    fc = read_flowcurve(out["flowcurve"])
    assert fc.sizes["state"] == len(PHI) * len(SIGMA) + 2  # every run is kept
    status = fc["status"].values
    ok = status == 0
    eta_true = mf.viscosity(fc["phi"].values, fc["sigma"].values, TRUE)
    z = (fc["viscosity"].values[ok] - eta_true[ok]) / fc["viscosity_err"].values[ok]
    # block errors calibrated: the mean square pull is 1 within its sampling error
    assert abs(np.mean(z**2) - 1) < 3 * math.sqrt(2 / z.size)
    # the autocorrelation time of the AR(1) series is found, and the block length follows from it
    tau = (1 + RHO) / (2 * (1 - RHO))
    assert np.all(fc["tau_int"].values[ok] > 0.7 * tau)
    assert np.all(fc["block_length"].values[ok] == np.ceil(5 * fc["tau_int"].values[ok]))
    assert "tau_int" in fc.attrs["block_length_rule"]

    def at(phi, sigma):
        return int(np.flatnonzero((fc["phi"].values == phi) & (fc["sigma"].values == sigma))[0])

    assert status[at(0.8, 10)] & 1 and fc["jammed"].values[at(0.8, 10)] == 1
    assert status[at(0.72, 1.0)] == 2  # too few blocks after the transient
    assert status[at(0.72, 2.0)] == 4 and math.isnan(fc["viscosity"].values[at(0.72, 2.0)])
    # only samples after the transient strain are averaged
    sim = open_dataset(sims[1][(0.74, 0.5)])
    assert fc["n_samples"].values[at(0.74, 0.5)] == int(np.sum(sim["strain"].values > TRANSIENT))


def test_meanfield_fit_from_files(chain):
    _, out = chain
    ds = open_dataset(out["meanfield"])
    assert ds.attrs["fit_status"] == "ok"
    pulls = (ds["fit_parameters"].values - TRUE) / ds["fit_parameters_err"].values
    assert np.all(np.abs(pulls) < 3), pulls
    excluded = ds.attrs["excluded_points"]
    for text in ("phi=0.8 sigma=5: jammed", "phi=0.8 sigma=10: jammed", "phi=0.72 sigma=1: too few samples"):
        assert text in excluded
    assert "phi=0.72 sigma=2: non-finite samples" in excluded
    level = list(ds["phi_level"].values)
    verdict = ds["dst_verdict"].values
    assert verdict[level.index(0.8)] == 2  # flowing, then jammed at higher stress
    assert verdict[level.index(0.74)] == 0 and ds["beta"].values[level.index(0.74)] < 1
    phi_c_true = mf.critical_point(TRUE)[0]
    assert abs(float(ds["phi_C"]) - phi_c_true) < 3 * float(ds["phi_C_err"])
    # the paper's constants with the two jamming fractions fitted: the data were drawn from them
    paper = ds["paper_parameters"].values
    assert np.all(np.abs(paper[3:] - TRUE[3:]) < 3 * ds["paper_parameters_err"].values[3:])
    for name in ds.variables:
        assert "units" in ds[name].attrs or name in ds.dims


def test_shear_rate_pdf_from_files(chain):
    _, out = chain
    pdf = open_dataset(out["pdf"])
    ok = pdf["status"].values == 0
    z = np.concatenate(
        [
            pdf["skewness"].values[ok] / pdf["skewness_err"].values[ok],
            pdf["excess_kurtosis"].values[ok] / pdf["excess_kurtosis_err"].values[ok],
        ]
    )
    # Gaussian AR(1) shear rates: moments consistent with 0 (block-bootstrap errors measured ~10 % low
    # on AR(1) series, hence the 1.2 ** 2 allowance on the mean square pull)
    assert np.mean(z**2) < 1.2**2 + 3 * math.sqrt(2 / z.size)
    width = np.diff(pdf["bin_edges"].values)
    np.testing.assert_allclose(
        (pdf["pdf"].values[ok] * width).sum(axis=1), 1 - pdf["fraction_outside"].values[ok], rtol=1e-10
    )
    broken = np.flatnonzero(pdf["status"].values & 4)
    assert broken.size == 1 and np.all(np.isnan(pdf["pdf"].values[broken[0]]))


def test_figures_from_files(chain):
    root, out = chain
    fc, mfit, pdf = read_flowcurve(out["flowcurve"]), open_dataset(out["meanfield"]), open_dataset(out["pdf"])
    stems = {}
    for stem, plot in (
        ("fig01_flow_curve", plot_flow_curve(fc, mfit).figure),
        ("fig02_state_diagram", plot_flow_state_diagram(mfit).figure),
    ):
        stems[stem] = save(plot, [root / f"{stem}.png", root / f"{stem}.pdf"])
    phis, notes = resolve_phi([0.77, 0.8], pdf["phi"].values)
    assert phis == [0.76, 0.8] and notes
    stems["fig03"] = save(figure_shear_rate_pdf(pdf, phis, notes), [root / "fig03.png", root / "fig03.pdf"])
    for paths in stems.values():
        assert all(p.stat().st_size > 1000 for p in paths)
        assert paths[0].read_bytes()[:4] == b"\x89PNG" and paths[1].read_bytes()[:4] == b"%PDF"


def test_bad_input_on_the_command_line(chain, sims, tmp_path, capsys):
    _, out = chain
    _, paths = sims
    jammed = [str(paths[(0.8, 5)]), str(paths[(0.8, 10)])]
    fc = tmp_path / "fc.nc"
    assert main(["flowcurve", *jammed, "--out", str(fc)]) == 0
    target = tmp_path / "mf.nc"
    assert main(["meanfield", str(fc), "--on-failure", "error", "--out", str(target)]) == 2
    assert "all 2 state points are excluded" in capsys.readouterr().err
    assert not target.exists()
    # in note mode the file is written with the reason, and the figures still show the points
    assert main(["meanfield", str(fc), "--out", str(target)]) == 0
    noted = open_dataset(target)
    assert "all 2 state points are excluded" in noted.attrs["fit_note"]
    assert np.all(np.isnan(noted["fit_parameters"].values)) and math.isnan(float(noted["phi_C"]))
    figs = save(plot_flow_curve(read_flowcurve(fc), noted).figure, [tmp_path / "f1.png"])
    figs += save(plot_flow_state_diagram(noted).figure, [tmp_path / "f2.png"])
    assert all(p.stat().st_size > 1000 for p in figs)
    for p in [target, *figs]:
        p.unlink()
    assert main(["flowcurve", str(tmp_path / "missing.nc"), "--out", str(tmp_path / "x.nc")]) == 2
    assert "missing.nc: file does not exist" in capsys.readouterr().err
    one = str(paths[(0.74, 0.5)])
    assert main(["flowcurve", one, one, "--out", str(tmp_path / "dup.nc")]) == 2
    assert "state point phi=0.74, sigma=0.5 also in" in capsys.readouterr().err
    for bad, text in (
        (["flowcurve", one, "--min-blocks", "1"], "--min-blocks must be >= 2"),
        (
            ["flowcurve", one, "--transient-strain", "-1"],
            "--transient-strain must be >= 0 (config rheology.transient_strain: >= 0), got -1.0",
        ),
        (["meanfield", str(fc), "--thickening-sigma-min", "20"], "need 0 < --thickening-sigma-min"),
    ):
        assert main([*bad, "--out", str(tmp_path / "bad.nc")]) == 2
        assert text in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fc.nc"]  # no partial output


@pytest.mark.slow
@pytest.mark.workflow
def test_rules_on_synthetic_sims(sims, tmp_path):
    """The rules of workflow/rules/rheology.smk on a private config and the synthetic runs."""
    _, paths = sims
    (tmp_path / "results" / "sim").mkdir(parents=True)
    for (phi, sigma), path in paths.items():
        if phi in PHI:
            shutil.copy(path, tmp_path / "results" / "sim" / f"phi{phi:g}_sigma{sigma:g}.nc")
    config = schema.config(ROOT / "config.yaml")  # config.yaml over the schema's defaults
    config["simulate"].update(phi=PHI, sigma=SIGMA)
    config["rheology"].update(bootstrap_samples=100, transient_strain=TRANSIENT)
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({k: config[k] for k in ("simulate", "rheology")}))
    (tmp_path / "Snakefile").write_text(
        "from snakemake.utils import validate\n"
        'configfile: "config.yaml"\n'
        f'validate(config, "{ROOT}/workflow/schemas/config.schema.yaml")\n'
        f'include: "{ROOT}/workflow/rules/common.smk"\n'
        f'include: "{ROOT}/workflow/rules/rheology.smk"\n'
        "rule all:\n    input: TARGETS\n"
    )
    snakemake = str(Path(sys.executable).with_name("snakemake"))
    result = subprocess.run(
        [snakemake, "--cores", "1", "-q"], cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr[-3000:]
    for stem in ("fig01_flow_curve", "fig02_state_diagram", "fig03_shear_rate_pdf"):
        for suffix in (".png", ".pdf"):
            assert (tmp_path / "results" / "figures" / f"{stem}{suffix}").stat().st_size > 1000
    log = (tmp_path / "results" / "logs" / "figures" / "fig03_shear_rate_pdf.log").read_text()
    assert "phi = 0.77 not simulated, using the nearest, 0.76" in log


def test_a_step_up_runs_round_off_phi_joins_its_packing_fraction(tmp_path):
    """A step-up run's phi comes from the radii and box of the run below: 0.7899999999999999 for
    0.79 (seen at N = 2000). Without rounding it formed a phi level of its own, and the mean-field
    beta of 0.79 was fitted without its random-start point."""
    files = []
    for j, sigma in enumerate(SIGMA):
        phi = 0.79 if j == 0 else 0.7899999999999999
        ds = synthetic_sim(phi, sigma, float(mf.viscosity(0.79, sigma, TRUE)), rho=RHO, seed=j)
        files.append(str(write_dataset(ds, tmp_path / f"phi0.79_sigma{sigma:g}.nc")))
    out = {name: tmp_path / f"{name}.nc" for name in ("flowcurve", "pdf")}
    assert (
        main(["flowcurve", *files, "--transient-strain", str(TRANSIENT), "--out", str(out["flowcurve"])]) == 0
    )
    assert set(read_flowcurve(out["flowcurve"])["phi"].values) == {0.79}
    argv = ["shear-rate-pdf", *files, "--transient-strain", str(TRANSIENT), "--bootstrap", "20"]
    assert main([*argv, "--out", str(out["pdf"])]) == 0
    pdf = open_dataset(out["pdf"], {})
    assert set(pdf["phi"].values) == {0.79} and list(pdf["sigma"].values) == SIGMA


def test_fig1_paper_axis_labels_do_not_overlap(chain):
    """Fig. 1's top axis (the slab hypothesis, c = 2.27) labels at least two stresses, each clear
    of the next, and says it is a hypothesis."""
    _, out = chain
    ax = plot_flow_curve(read_flowcurve(out["flowcurve"]), open_dataset(out["meanfield"]))
    fig = ax.figure
    fig.canvas.draw()
    (top,) = ax.child_axes
    labels = [t for t in top.xaxis.get_ticklabels(which="both") if t.get_visible() and t.get_text()]
    lo, hi = fig.axes[0].get_xlim()
    labels = [
        t for t in labels if lo / mf.slab_thickness() <= t.get_position()[0] <= hi / mf.slab_thickness()
    ]
    boxes = sorted((t.get_window_extent() for t in labels), key=lambda b: b.x0)
    assert len(boxes) >= 2
    assert all(a.x1 < b.x0 for a, b in zip(boxes, boxes[1:], strict=False))
    assert "hypothesis" in top.get_xlabel() and "2.27" in top.get_xlabel()


def test_fig3_leaves_jammed_runs_out_on_the_datas_own_range(chain):
    """Fig. 3 at phi 0.8 (jammed at sigma 5 and 10): three curves, the jammed stresses named, the
    log density axis reaching below the smallest plotted density and the x axis spanning every
    occupied bin."""
    _, out = chain
    pdf = open_dataset(out["pdf"])
    fig = figure_shear_rate_pdf(pdf, [0.76, 0.8])
    fig.canvas.draw()
    ax = fig.axes[1]
    assert len(ax.containers) == 3
    assert any("jammed, left out" in t.get_text() and "5, 10" in t.get_text() for t in ax.texts)
    flowing = (np.isclose(pdf["phi"].values, 0.8)) & ~(pdf["status"].values.astype(int) & 1).astype(bool)
    p = pdf["pdf"].values[flowing]
    occupied = pdf["bin"].values[np.any(np.isfinite(p) & (p > 0), axis=0)]
    assert ax.get_yscale() == "log" and ax.get_ylim()[0] < np.nanmin(np.where(p > 0, p, np.nan))
    assert ax.get_xlim()[0] < occupied.min() and ax.get_xlim()[1] > occupied.max()


def test_figs_1_to_3_draw_into_the_axes_given_and_touch_no_file(chain, tmp_path, monkeypatch):
    """freud's habit: each plot function draws its datasets into the Axes given and returns it (one
    marker per fitted state point of a phi in Fig. 1, one curve per flowing stress in Fig. 3); a
    panel alone spans its own densities, Fig. 3's panels one floor, a third of the smallest density
    of all; no file is read or written."""
    import matplotlib.pyplot as plt

    _, out = chain
    fc, mfit, pdf = read_flowcurve(out["flowcurve"]), open_dataset(out["meanfield"]), open_dataset(out["pdf"])
    monkeypatch.chdir(tmp_path)
    fig, (one, two, three) = plt.subplots(1, 3)
    assert plot_flow_curve(fc, mfit, ax=one) is one
    used = mfit["used_in_fit"].values.astype(bool)
    first = np.isclose(fc["phi"].values, mfit["phi_level"].values[0]) & used
    np.testing.assert_array_equal(one.containers[0].lines[0].get_xdata(), fc["sigma"].values[first])
    assert plot_flow_state_diagram(mfit, ax=two) is two
    assert plot_shear_rate_pdf(pdf, 0.8, ax=three) is three and len(three.containers) == 3
    assert plot_flow_curve(fc, mfit).figure is not fig  # no Axes given: a figure of its own

    def smallest(phi):
        at = np.isclose(pdf["phi"].values, phi) & ~(pdf["status"].values.astype(int) & 1).astype(bool)
        p = pdf["pdf"].values[at]
        return np.nanmin(np.where(p > 0, p, np.nan))

    np.testing.assert_allclose(three.get_ylim()[0], smallest(0.8) / 3, rtol=1e-12)
    stacked = figure_shear_rate_pdf(pdf, [0.76, 0.8])
    floor = min(smallest(0.76), smallest(0.8)) / 3
    np.testing.assert_allclose([ax.get_ylim()[0] for ax in stacked.axes], [floor, floor], rtol=1e-12)
    assert [ax.get_xlabel() != "" for ax in stacked.axes] == [False, True]  # the shared axis, once
    assert list(tmp_path.iterdir()) == []
    plt.close("all")
