"""Shared by the rule files and the rule scripts: the one table from config key to command-line flag
of every stage (`STAGES`), the per-job parameters a rule passes (`stage_params`), the argv they give
(`stage_args`), the check that every config key has a place (`check_config`), the rule's log and
running a forcespace stage.

A rule passes as `params` only the config values of its own stage that change its output
(`stage_params`), so adding a state point, a figure choice or a scheduler resource changes no
existing job's params; the rule script turns them into flags with `stage_args`. A flag that changes
no output (a stage's `run_control`: the wall-time safety net, the checkpoint spacing) is not in the
params, so that changing it reruns nothing: the script reads it from the config at run time.
`tests/test_flag_table.py` checks this table and the scripts against the config schema.
"""

from __future__ import annotations

import contextlib
import sys
from dataclasses import dataclass, field

from forcespace import schema


@dataclass(frozen=True)
class Stage:
    """One `python -m forcespace` command as a rule runs it: its config section and, for every key
    of that section it takes (dotted below the section, e.g. `fit.h_min`), its flag. A flag is
    `--name` (the value; a list gives one value per item; None gives no flag), or (`--name`, kind):
    kind `range` (a {min, max, count} grid: three values), `five` (one value per potential model
    parameter, comma-separated, None is 'auto'), `commas` (a list, comma-separated) or a bool (a
    switch given when the value equals it).

    `run_control` names the keys of `flags` that change no output of the stage (how a run is
    driven, not what it computes): they are flags of the command but no rerun trigger, so they are
    left out of the job's params (`stage_params`) and read from the config when the job runs
    (`stage_args`)."""

    command: str
    section: str
    flags: dict = field(default_factory=dict)
    run_control: frozenset = frozenset()

    def __post_init__(self):
        stray = sorted(set(self.run_control) - set(self.flags))
        if stray:
            raise ValueError(f"stage {self.command}: run_control keys {stray} are not among its flags")

    @property
    def triggers(self) -> list:
        """The keys whose change reruns the stage's jobs: every flag but the run control."""
        return [key for key in self.flags if key not in self.run_control]


def _same_names(*keys: str) -> dict:
    """{key: --key-with-dashes} for keys whose flag is their own name."""
    return {k: "--" + k.replace("_", "-").replace(".", "-") for k in keys}


#: every key of the claims section is a threshold or setting of the claims stage, its flag its name
CLAIMS_KEYS = tuple(schema.spec("claims")["properties"])

#: rule script -> the stage it runs, and the flag of every config key that changes that stage's output
STAGES = {
    "simulate": Stage(
        "simulate",
        "simulate",
        {
            "n_particles": "--n",
            **_same_names(
                "strain",
                "transient_strain",
                "sample_interval",
                "snapshot_interval",
                "seed",
                "max_wall_minutes",
                "checkpoint_minutes",
                "method",
                "disp_max",
                "tau_fraction",
                "solver",
                "lubrication_model",
                "jam_viscosity",
                "contact_stiffness",
                "kn_per_sigma",
                "overlap_target",
                "overlap_production_strain",
                "overlap_tolerance",
                "kn",
                "kt_ratio",
                "mu",
                "max_overlap",
            ),
            "repulsion_scaled": ("--no-repulsion-scaled", False),
        },
        # a resumed run continues the same trajectory whatever the checkpoint spacing; the
        # wall-time budget is a safety net (a run that reaches it is flagged truncated; raising it
        # reruns nothing: delete the truncated runs to rerun them)
        run_control=frozenset({"checkpoint_minutes", "max_wall_minutes"}),
    ),
    "flowcurve": Stage(
        "flowcurve",
        "rheology",
        _same_names("transient_strain", "min_blocks", "block_tau_factor", "weighting"),
    ),
    "meanfield": Stage(
        "meanfield",
        "rheology",
        {
            **_same_names("thickening_sigma_min", "thickening_sigma_max", "dst_sigmas"),
            "fit_error_scaling": "--error-scaling",
            "fit_on_failure": "--on-failure",
            **_same_names("paper_sigma_star", "paper_alpha_0", "paper_alpha_mu"),
        },
    ),
    "shear_rate_pdf": Stage(
        "shear-rate-pdf",
        "rheology",
        {
            "transient_strain": "--transient-strain",
            "pdf_bins": "--bins",
            "pdf_range": "--range",
            "bootstrap_samples": "--bootstrap",
            "bootstrap_seed": "--seed",
            "block_tau_factor": "--block-tau-factor",
            "pdf_weighting": "--weighting",
            "pdf_min_samples": "--min-samples",
        },
    ),
    "tile": Stage("tile", "tiling", _same_names("max_unplaced_force_fraction")),
    "clusters": Stage(
        "clusters",
        "clusters",
        {
            "s_real": ("--s-real", "range"),
            "s_force": ("--s-force", "range"),
            **_same_names("smoothing_real", "smoothing_force"),
        },
    ),
    "coarse_grain": Stage("coarse-segment", "coarse", _same_names("seed")),
    "potential": Stage(
        "potential-run",
        "potential",
        {
            **_same_names("dh", "h_max"),
            "bootstrap_samples": "--bootstrap",
            "bootstrap_seed": "--bootstrap-seed",
            "null_seed": "--null-seed",
            "null_realizations": "--null-realizations",
            "fit.h_min": "--fit-h-min",
            "fit.h_max": "--fit-h-max",
            "fit.initial": ("--p0", "five"),
            "fit.lower": ("--lower", "five"),
            "fit.upper": ("--upper", "five"),
            "fit.max_evaluations": "--max-evaluations",
            "fit.h0_starts": "--h0-starts",
            "fit.bump_delta_chi2_min": "--bump-delta-chi2-min",
            "fit.on_failure": "--on-fit-failure",
            **_same_names("q_max", "n_q"),
            "fourier_cut": "--cut",
            "lowq_q_max": "--q-fit-max",
            "lowq_stability_q_max": ("--q-fit-stability", "commas"),
        },
    ),
    "lammps_input": Stage(
        "lammps-input",
        "md",
        _same_names(
            "box",
            "t_start",
            "anneal_rate",
            "production_steps",
            "timestep",
            "tdamp",
            "dump_interval",
            "thermo_interval",
            "cutoff",
            "cutoff_tail",
            "fit_statuses",
            "table_points",
            "table_r_min",
            "table_spacing",
            "skin",
        ),
    ),
    "md_bisect": Stage(
        "md-bisect",
        "md",
        {
            "bisect.coarse": "--coarse",
            **{
                f"bisect.{k}": "--" + k.replace("_", "-")
                for k in (
                    "ladder_step",
                    "resolution",
                    "block_steps",
                    "min_steps",
                    "max_steps",
                    "settle_n_sigmas",
                )
            },
            "classifier.s_q_threshold": "--s-q-threshold",
            "threads": "--threads",
        },
        run_control=frozenset({"threads"}),
    ),  # fmt: skip
    "md_state": Stage(
        "md-state",
        "md",
        {
            f"classifier.{k}": "--" + k.replace("_", "-")
            for k in (
                "cutoff",
                "size_ratio_threshold",
                "s_q_threshold",
                "n_sigmas",
                "null_frames",
                "null_seed",
                "q_max",
                "q_bin",
                "spanning_threshold",
                "n_blocks",
            )
        },
    ),
    "claims": Stage("claims", "claims", _same_names(*CLAIMS_KEYS)),
}

#: the config keys no stage takes as a flag, by section, and what they are instead: each changes the
#: jobs (grid), the scheduler's request (resource), a figure or a rule's own parameter, never the
#: output of an existing compute job
NOT_FLAGS = {
    "simulate": {
        "phi": "grid",
        "sigma": "grid",
        "mem_mb": "resource",
        "runtime_minutes": "resource",
        "start": "rule simulate (its input and --initial: the step-up start)",
        "segment_strain": "grid (rule simulate's strain segments: --segment-end from the segment index)",
        "near_jamming": "rule simulate (a listed state's --tau-fraction: segment_params)",
    },
    "rheology": {"pdf_phi": "figure", "pdf_phi_fallback": "figure"},
    "tiling": {
        "figure_phi": "figure",
        "figure_sigma": "figure",
        "figure_snapshot": "figure",
        "mem_mb": "resource",
        "runtime_minutes": "resource",
    },
    "clusters": {"figure_phi": "figure", "mem_mb": "resource", "runtime_minutes": "resource"},
    "coarse": {"l_bin": "grid", "mem_mb": "resource", "runtime_minutes": "resource"},
    "potential": {"figures": "figure", "mem_mb": "resource", "runtime_minutes": "resource"},
    "md": {
        "potentials": "grid",
        # the (density, temperature) grid: rule md's jobs (each run's N and T*, checked by md-run),
        # not the input lammps_input writes for them
        "n_particles": "grid",
        "temperatures": "grid",
        "seeds": "grid (rules md and md_slow_anneal: md-run --seed from the output path)",
        "snapshots": "figure",
        "anneal_check": "grid",
        "anneal_check_factor": "rule md_slow_anneal (and md_bisect's --anneal-check-factor)",
        "t_placement": "grid (rules md and md_slow_anneal, or md_bisect)",
        "classifier": "md_bisect: whole, as --classifier JSON (md-state takes its keys)",
        "mem_mb": "resource",
        "runtime_minutes": "resource",
    },
    "claims": {},
}


#: the config keys outside the stage sections, and what they are
TOP_LEVEL = {"workdir": "the run's working directory (the Snakefile's workdir)"}


def _get(node: dict, key: str):
    for part in key.split("."):
        node = node[part]
    return node


def check_config(config: dict, stages: dict | None = None, not_flags: dict | None = None) -> None:
    """Every key of every section is a stage's flag or named in NOT_FLAGS, and every key of the table
    is in the config; otherwise a ValueError naming the key (before any job runs)."""
    stages = STAGES if stages is None else stages
    not_flags = NOT_FLAGS if not_flags is None else not_flags
    known: dict[str, set] = {section: set(keys) for section, keys in not_flags.items()}
    for name, stage in stages.items():
        known.setdefault(stage.section, set()).update(stage.flags)
        for key in stage.flags:
            try:
                _get(config[stage.section], key)
            except (KeyError, TypeError):
                raise ValueError(
                    f"config {stage.section}.{key}: the flag table (workflow/scripts/_common.py STAGES) "
                    f"gives it to {name}, but the config has no such key"
                ) from None

    def walk(section, node, prefix):
        for key, value in node.items():
            path = f"{prefix}{key}"
            if path in known[section]:
                continue
            if isinstance(value, dict) and any(k.startswith(path + ".") for k in known[section]):
                walk(section, value, path + ".")
                continue
            raise ValueError(
                f"config {section}.{path}: no stage takes this key (not in the flag table "
                "workflow/scripts/_common.py STAGES, nor in NOT_FLAGS)"
            )

    for section, node in config.items():
        if section in TOP_LEVEL:
            continue
        if section not in known:
            raise ValueError(f"config {section}: no stage reads this section")
        walk(section, node, "")


def stage_params(config: dict, rule: str) -> dict:
    """The config values of the rule's stage that change its output, {key: value}: a rule's params,
    so that its jobs rerun when, and only when, one of them changes (the stage's run control is
    not among them)."""
    stage = STAGES[rule]
    return {key: _get(config[stage.section], key) for key in stage.triggers}


def _flag(spec, value) -> list:
    flag, kind = (spec, None) if isinstance(spec, str) else spec
    if isinstance(kind, bool):
        return [flag] if value is kind else []
    if value is None:
        return []
    if kind == "range":
        return [flag, value["min"], value["max"], value["count"]]
    if kind == "five":
        from forcespace.potential.model import MODEL

        return [flag, ",".join("auto" if value[k] is None else str(value[k]) for k in MODEL.names)]
    if kind == "commas":
        return [flag, ",".join(str(v) for v in value)]
    if kind is not None:
        raise ValueError(f"flag {flag}: unknown kind {kind!r}")
    if isinstance(value, (list, tuple)):
        return [flag, *value]
    return [flag, value]


def stage_args(rule: str, params: dict, config: dict | None = None) -> list:
    """The flags of the rule's stage, in the table's order: those of its params (from
    `stage_params`) and, for its run control, the values of `config` (the job's `snakemake.config`).
    A key the params leave out counts as unset (no flag) when the config leaves it unset too (null):
    a rule may drop an unset key so that it is no rerun trigger of the jobs made before it existed.
    A key the stage does not take, a missing one the config sets, or a run-control key among the
    params (it would rerun every job when changed) is an error naming it."""
    stage = STAGES[rule]
    unknown = sorted(set(params) - set(stage.flags))
    if unknown:
        raise ValueError(f"rule {rule}: {stage.command} takes no config key {', '.join(unknown)}")
    control = sorted(set(params) & stage.run_control)
    if control:
        raise ValueError(
            f"rule {rule}: {', '.join(control)} changes no output of {stage.command} and must not be "
            "in the job's params (changing it would rerun every job); stage_args reads it from the config"
        )
    missing = sorted(set(stage.triggers) - set(params))
    unset = [k for k in missing if config is not None and _get(config[stage.section], k) is None]
    lacking = [k for k in missing if k not in unset]
    if lacking:
        raise ValueError(f"rule {rule}: the params lack {', '.join(lacking)} (use stage_params)")
    if stage.run_control and config is None:
        raise ValueError(f"rule {rule}: {stage.command}'s run control is read from the config: pass it")
    values = {
        **{k: _get(config[stage.section], k) for k in stage.run_control},
        **dict.fromkeys(unset),
        **params,
    }
    argv = []
    for key, spec in stage.flags.items():
        argv += _flag(spec, values[key])
    return argv


def figure_report(paths: list[str], **report_args) -> list:
    """A figure rule's outputs (the PNG, then the PDF) with the PNG alone flagged for Snakemake's
    report (`report_args`: its caption and category), so that the report lists each figure once."""
    from snakemake.io import report

    png, *others = paths
    return [report(png, **report_args), *others]


@contextlib.contextmanager
def logged(snakemake):
    """Redirect stdout and stderr to the rule's log file (line-buffered)."""
    log = snakemake.log[0] if snakemake.log else None
    if log is None:
        yield
        return
    with (
        open(log, "a", buffering=1) as handle,
        contextlib.redirect_stdout(handle),
        contextlib.redirect_stderr(handle),
    ):
        yield


def run_stage(argv: list[str]) -> None:
    """Run `python -m forcespace ARGV` in-process; a non-zero exit fails the rule."""
    from forcespace.cli import main

    argv = [str(a) for a in argv]
    print("forcespace", " ".join(argv), flush=True)
    code = main(argv)
    if code:
        sys.exit(code)
