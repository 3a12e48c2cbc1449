"""Tests and thresholds of the claims (the config's `claims` section, docs/claims.md)."""

from __future__ import annotations

import dataclasses

from forcespace import fitstatus

#: fit statuses (forcespace.fitstatus) whose values a claim does not use: no fit, or a fit set by a
#: bound of its optimiser. An `unresolved` fit (an error larger than its value) is used with that
#: error, which then decides whether the claim is resolved.
UNUSABLE = (fitstatus.FAILED, fitstatus.AT_BOUND)


def _f(default, help_text):
    return dataclasses.field(default=default, metadata={"help": help_text})


@dataclasses.dataclass
class Settings:
    """Tests and thresholds of the claims, fixed before a study runs (the config's `claims`)."""

    tier: str = _f("quick", "label of the statistics tier, printed above the tables")
    n_sigmas: float = _f(2.0, "half-width of a statistic's interval in standard errors")
    phi_cst: float = _f(0.76, "packing fraction of the CST side (claims c-g)")
    phi_dst: float = _f(0.8, "packing fraction of the DST side (claims b-g)")
    phi_pdf_cst: float = _f(0.77, "CST packing fraction of the strain-rate PDFs (claim b)")
    paper_phi_c: float = _f(0.785, "the paper's phi_C")
    phi_tolerance: float = _f(0.01, "largest |phi_C - paper_phi_c| and |phi(beta = 1) - phi_C| that agree")
    dst_sigma_min: float = _f(2.0, "lowest stress sigma/sigma0 of the DST range at phi_dst (claims b, d, e)")
    gaussian_max: float = _f(0.5, "near Gaussian: mean d = sqrt(S^2 + K^2/4) below this")
    non_gaussian_min: float = _f(1.0, "markedly non-Gaussian: mean d above this")
    real_space_max_distance: float = _f(
        0.05, "indistinguishable: max_s |N_c/N (phi_cst) - N_c/N (phi_dst)| below"
    )
    plateau_s_min: float = _f(0.05, "lower end of the s* window of the plateau search (h*)")
    plateau_s_max: float = _f(2.5, "upper end of the s* window of the plateau search (h*)")
    plateau_rate_fraction: float = _f(0.25, "plateau: -d ln N_c/ds* below this fraction of its window mean")
    plateau_min_length: float = _f(0.2, "a plateau is present when longer than this (h*)")
    shoulder_h_min: float = _f(1.7, "lower end of the h* window of the shoulder (h*)")
    shoulder_h_max: float = _f(2.3, "upper end of the h* window of the shoulder (h*)")
    shoulder_min_excess: float = _f(0.1, "a shoulder is present when V* - V_well exceeds this in the window")
    shoulder_bootstrap_samples: int = _f(200, "parametric bootstrap replicates of the shoulder excess")
    shoulder_seed: int = _f(1, "seed of the shoulder bootstrap")
    c2_flat_max: float = _f(0.1, "flat: |d c2 / d ln sigma| / |mean c2| below this at phi_cst")
    md_min_changed: int = _f(1, "the MD state diagrams differ when at least this many labels change")
    min_snapshots: int = _f(5, "force-space statistics (claims c-f) need at least this many snapshots")

    def __post_init__(self):
        from forcespace.errors import UserError

        positive = (
            "n_sigmas",
            "phi_tolerance",
            "gaussian_max",
            "non_gaussian_min",
            "real_space_max_distance",
            "plateau_rate_fraction",
            "plateau_min_length",
            "shoulder_min_excess",
            "c2_flat_max",
        )
        for name in positive:
            if not getattr(self, name) > 0:
                raise UserError(f"claims.{name} must be > 0, got {getattr(self, name)}")
        for lo, hi in (("plateau_s_min", "plateau_s_max"), ("shoulder_h_min", "shoulder_h_max")):
            if not 0 <= getattr(self, lo) < getattr(self, hi):
                raise UserError(
                    f"claims.{lo} = {getattr(self, lo)} must be >= 0 and below claims.{hi} = "
                    f"{getattr(self, hi)}"
                )
        if self.shoulder_bootstrap_samples < 2 or self.md_min_changed < 1 or self.min_snapshots < 2:
            raise UserError(
                "claims.shoulder_bootstrap_samples and claims.min_snapshots must be >= 2, "
                "claims.md_min_changed >= 1"
            )
