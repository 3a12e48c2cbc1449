"""Tests and thresholds of the claims (the config's `claims` section, docs/claims.md)."""

from __future__ import annotations

import dataclasses
import math

from forcespace import fitstatus

#: fit statuses (forcespace.fitstatus) whose values a claim does not use: no fit, or a fit set by a
#: bound of its optimiser. An `unresolved` fit (an error larger than its value) is used with that
#: error, which then decides whether the claim is resolved.
UNUSABLE = (fitstatus.FAILED, fitstatus.AT_BOUND)

#: the version of the statistics (docs/claims.md "Tiers"): a tier's table is read with the
#: statistics it was made with; 1 is the earlier record (docs/reproduction/claims.md), 2 the
#: paper-size record's (docs/reproduction/paper), 3 frozen before the paper's full protocol ran
STATISTICS_VERSION = 3

#: claims.l_bin that picks the l_bin from the clusters files (`potential.lbin`, claims e and f)
L_BIN_RULE = "rule"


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
    paper_phi_c: float = _f(0.785, "the paper's DST onset phi(beta = 1) (claim a3)")
    phi_tolerance: float = _f(
        0.01, "largest |phi(beta = 1) - paper_phi_c| and |phi(beta = 1) - phi_C| that agree"
    )
    beta_slope_min: float = _f(1.0, "thickening steepens: d beta / d phi above this (1/phi)")
    dst_sigma_min: float = _f(
        2.0, "lowest stress sigma/sigma0 (our axis) of the DST range at phi_dst (claims b-e)"
    )
    pdf_min_difference: float = _f(
        0.5, "more pronounced: d(phi_dst) - d(phi_pdf_cst), d = sqrt(S^2 + K^2/4), above this"
    )
    real_space_max_dilation: float = _f(
        1.0,
        "virtually identical: integral of |Delta N_c/N| ds minus its noise floor, in units of the D "
        "of a uniform dilation from phi_cst to phi_dst, below this (1)",
    )
    force_space_min_excess: float = _f(
        0.02, "force-space curves differ: their distance minus its noise floor above this (h*)"
    )
    bootstrap_samples: int = _f(200, "bootstrap replicates of the resampled statistics (claims c-e)")
    bootstrap_block: int = _f(2, "snapshots per block of the block bootstrap over snapshots (claims c, d)")
    bootstrap_seed: int = _f(1, "seed of the bootstraps")
    hump_s_min: float = _f(0.05, "lower end of the s* window of the hump search (h*)")
    hump_s_max: float = _f(2.5, "upper end of the s* window of the hump search (h*)")
    hump_tail_fraction: float = _f(
        0.01, "the hump search ends where <N_c> falls to this fraction of the vertices (or to 2)"
    )
    hump_min_depth: float = _f(
        0.5, "d1: a plateau is present when -d ln N_c/ds* dips by more than this fraction before its hump"
    )
    hump_min_contrast: float = _f(
        0.1,
        "a dip depth beyond what structureless points make: d3's depth(phi_dst) - depth(phi_cst) above "
        "this; d2 places a hump after a dip above it",
    )
    hump_min_shift: float = _f(
        0.05, "the hump moves down: d s_h / d ln sigma below minus this (h* per e-fold of stress)"
    )
    shoulder_x_min: float = _f(1.55, "lower end of the shoulder window in h*/l_bin (1.7 h* at l_bin 1.1)")
    shoulder_x_max: float = _f(2.1, "upper end of the shoulder window in h*/l_bin (2.3 h* at l_bin 1.1)")
    shoulder_min_excess: float = _f(0.1, "a shoulder is present when V* - V*_null exceeds this in the window")
    l_bin: float | str = _f(
        L_BIN_RULE,
        "l_bin (h*) of the potentials claims e and f decide on: 'rule' (the plateau of N_c(s*), "
        "potential.lbin) or a number (1.1, the paper's); every l_bin forms the l_bin table",
    )
    c2_relative_change: float = _f(
        0.1, "relative change of c2 that counts (f1 lower, f2 falling by more; f3 flat below it)"
    )
    md_min_shift: float = _f(0.05, "the clustering temperatures differ when |Delta T_cl| exceeds this (T)")
    min_snapshots: int = _f(5, "force-space statistics (claims c-f) need at least this many snapshots")

    def __post_init__(self):
        from forcespace.errors import UserError

        positive = (
            "n_sigmas",
            "phi_tolerance",
            "pdf_min_difference",
            "real_space_max_dilation",
            "hump_min_depth",
            "hump_min_contrast",
            "shoulder_min_excess",
            "c2_relative_change",
            "beta_slope_min",
            "force_space_min_excess",
            "hump_min_shift",
            "md_min_shift",
        )
        if self.l_bin != L_BIN_RULE:  # a number, also as the command line's text
            given = self.l_bin
            try:
                self.l_bin = float(given)
            except (TypeError, ValueError):
                self.l_bin = math.nan
            if not self.l_bin > 0:
                raise UserError(f"claims.l_bin must be {L_BIN_RULE!r} or a number > 0, got {given!r}")
        for name in positive:
            if not getattr(self, name) > 0:
                raise UserError(f"claims.{name} must be > 0, got {getattr(self, name)}")
        for lo, hi in (("hump_s_min", "hump_s_max"), ("shoulder_x_min", "shoulder_x_max")):
            if not 0 <= getattr(self, lo) < getattr(self, hi):
                raise UserError(
                    f"claims.{lo} = {getattr(self, lo)} must be >= 0 and below claims.{hi} = "
                    f"{getattr(self, hi)}"
                )
        if self.bootstrap_samples < 2 or self.min_snapshots < 2 or self.bootstrap_block < 1:
            raise UserError(
                "claims.bootstrap_samples and claims.min_snapshots must be >= 2, claims.bootstrap_block >= 1"
            )
        if not 0 <= self.hump_tail_fraction < 1:
            raise UserError(f"claims.hump_tail_fraction must be in [0, 1), got {self.hump_tail_fraction}")
        if self.hump_min_depth >= 1:
            raise UserError(f"claims.hump_min_depth must be below 1, got {self.hump_min_depth}")
