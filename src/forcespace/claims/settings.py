"""Tests and thresholds of the claims (the config's `claims` section, docs/claims.md)."""

from __future__ import annotations

import dataclasses
import math

from forcespace import fitstatus, schema

#: fit statuses (forcespace.fitstatus) whose values a claim does not use: no fit, or a fit set by a
#: bound of its optimiser. An `unresolved` fit (an error larger than its value) is used with that
#: error, which then decides whether the claim is resolved.
UNUSABLE = (fitstatus.FAILED, fitstatus.AT_BOUND)

#: the version of the statistics (docs/claims.md "Tiers"): a tier's table is read with the
#: statistics it was made with; 1 is the earlier record (docs/reproduction/claims.md), 2 the
#: paper-size record's (docs/reproduction/paper), 3 frozen before the paper's full protocol ran
STATISTICS_VERSION = 3
#: the commit of the last change of that version's statistics, thresholds and planted tests (its
#: freeze: data made before it were seen when it was written; docs/claims.md "Tiers")
STATISTICS_COMMIT = "2a512ec"

#: claims.l_bin that picks the l_bin from the clusters files (`potential.lbin`, claims e and f)
L_BIN_RULE = "rule"


class _help(str):  # lower case: it reads as a field's value, `n_sigmas: float = _help("...")`
    """A setting's help text (the command line's); its default and range are the schema's."""


def _from_schema(cls):
    """`cls` as a dataclass whose every field's default is the schema's claims.<field> (the one
    default of each setting: config, command line and Settings() agree)."""
    differ = set(schema.spec("claims")["properties"]) ^ set(cls.__annotations__)
    if differ:
        raise TypeError(f"Settings and the schema's claims differ in {sorted(differ)}")
    for name in cls.__annotations__:
        help_text = cls.__dict__[name]
        if not isinstance(help_text, _help):
            raise TypeError(f"Settings.{name}: give its help text with _help(), its default is the schema's")
        field = dataclasses.field(default=schema.default(f"claims.{name}"), metadata={"help": str(help_text)})
        setattr(cls, name, field)
    return dataclasses.dataclass(cls)


@_from_schema
class Settings:
    """Tests and thresholds of the claims, fixed before a study runs (the config's `claims`)."""

    tier: str = _help("label of the statistics tier, printed above the tables")
    n_sigmas: float = _help("half-width of a statistic's interval in standard errors")
    phi_cst: float = _help("packing fraction of the CST side (claims c-g)")
    phi_dst: float = _help("packing fraction of the DST side (claims b-g)")
    phi_pdf_cst: float = _help("CST packing fraction of the strain-rate PDFs (claim b)")
    paper_phi_c: float = _help("the paper's DST onset phi(beta = 1) (claim a3)")
    phi_tolerance: float = _help(
        "largest |phi(beta = 1) - paper_phi_c| and |phi(beta = 1) - phi_C| that agree"
    )
    beta_slope_min: float = _help("thickening steepens: d beta / d phi above this (1/phi)")
    dst_sigma_min: float = _help(
        "lowest stress sigma/sigma0 (our axis) of the DST range at phi_dst (claims b-e)"
    )
    pdf_min_difference: float = _help(
        "more pronounced: d(phi_dst) - d(phi_pdf_cst), d = sqrt(S^2 + K^2/4), above this"
    )
    real_space_max_dilation: float = _help(
        "virtually identical: integral of |Delta N_c/N| ds minus its noise floor, in units of the D "
        "of a uniform dilation from phi_cst to phi_dst, below this (1)",
    )
    force_space_min_excess: float = _help(
        "force-space curves differ: their distance minus its noise floor above this (h*)"
    )
    bootstrap_samples: int = _help("bootstrap replicates of the resampled statistics (claims c-e)")
    bootstrap_block: int = _help("snapshots per block of the block bootstrap over snapshots (claims c, d)")
    bootstrap_seed: int = _help("seed of the bootstraps")
    hump_s_min: float = _help("lower end of the s* window of the hump search (h*)")
    hump_s_max: float = _help("upper end of the s* window of the hump search (h*)")
    hump_tail_fraction: float = _help(
        "the hump search ends where <N_c> falls to this fraction of the vertices (or to 2)"
    )
    hump_min_depth: float = _help(
        "d1: a plateau is present when -d ln N_c/ds* dips by more than this fraction before its hump"
    )
    hump_min_contrast: float = _help(
        "a dip depth beyond what structureless points make: d3's depth(phi_dst) - depth(phi_cst) above "
        "this; d2 places a hump after a dip above it",
    )
    hump_min_shift: float = _help(
        "the hump moves down: d s_h / d ln sigma below minus this (h* per e-fold of stress)"
    )
    shoulder_x_min: float = _help("lower end of the shoulder window in h*/l_bin (1.7 h* at l_bin 1.1)")
    shoulder_x_max: float = _help("upper end of the shoulder window in h*/l_bin (2.3 h* at l_bin 1.1)")
    shoulder_min_excess: float = _help("a shoulder is present when V* - V*_null exceeds this in the window")
    l_bin: float | str = _help(
        "l_bin (h*) of the potentials claims e and f decide on: 'rule' (the plateau of N_c(s*), "
        "potential.lbin) or a number (1.1, the paper's); every l_bin forms the l_bin table",
    )
    c2_relative_change: float = _help(
        "relative change of c2 that counts (f1 lower, f2 falling by more; f3 flat below it)"
    )
    md_min_shift: float = _help("the clustering temperatures differ when |Delta T_cl| exceeds this (T)")
    min_snapshots: int = _help("force-space statistics (claims c-f) need at least this many snapshots")

    def __post_init__(self):
        from forcespace.errors import UserError

        if self.l_bin != L_BIN_RULE:  # a number, also as the command line's text
            given = self.l_bin
            try:
                self.l_bin = float(given)
            except (TypeError, ValueError):
                self.l_bin = math.nan
            if not self.l_bin > 0:
                raise UserError(f"claims.l_bin must be {L_BIN_RULE!r} or a number > 0, got {given!r}")
        for f in dataclasses.fields(self):  # each setting's range is the schema's
            if f.name not in ("tier", "l_bin"):
                schema.check(f"claims.{f.name}", getattr(self, f.name))
        # what the schema cannot say: the windows' ends in order
        for lo, hi in (("hump_s_min", "hump_s_max"), ("shoulder_x_min", "shoulder_x_max")):
            if not getattr(self, lo) < getattr(self, hi):
                raise UserError(
                    f"claims.{lo} = {getattr(self, lo)} must be below claims.{hi} = {getattr(self, hi)}"
                )
