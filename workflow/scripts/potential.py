"""Rule `potential`: g*(h), V*(h), the LJ + Gaussian fit and its Fourier analysis for one state point."""

from _common import logged, run_stage

from forcespace.potential.model import MODEL

pot = snakemake.params.potential


def five(values):
    """One value per model parameter (eps, s, A, h0, w), comma-separated; None is 'auto'."""
    return ",".join("auto" if v is None else str(v) for v in values)


fit = pot["fit"]
with logged(snakemake):
    run_stage(
        [
            "potential", snakemake.input.coarse,
            "--tiles", snakemake.input.tiles,
            "--dh", pot["dh"],
            "--h-max", pot["h_max"],
            "--bootstrap", pot["bootstrap_samples"],
            "--bootstrap-seed", pot["bootstrap_seed"],
            "--null-seed", pot["null_seed"],
            *(["--fit-h-min", fit["h_min"]] if fit["h_min"] is not None else []),
            "--fit-h-max", fit["h_max"],
            "--p0", five(fit["initial"][k] for k in MODEL.names),
            "--lower", five(fit["lower"][k] for k in MODEL.names),
            "--upper", five(fit["upper"][k] for k in MODEL.names),
            "--max-evaluations", fit["max_evaluations"],
            "--h0-starts", fit["h0_starts"],
            "--bump-delta-chi2-min", fit["bump_delta_chi2_min"],
            "--on-fit-failure", fit["on_failure"],
            "--q-max", pot["q_max"],
            "--n-q", pot["n_q"],
            *(["--cut", pot["fourier_cut"]] if pot["fourier_cut"] is not None else []),
            "--q-fit-max", pot["lowq_q_max"],
            "--q-fit-stability", ",".join(str(q) for q in pot["lowq_stability_q_max"]),
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
