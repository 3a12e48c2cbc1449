"""The paper's claims (a)-(g), each tested on the workflow's files (docs/claims.md).

Every claim is one or more `Row`s: a statistic from the files, its error, a test against a threshold
fixed in `Settings` (the config's `claims` section) and a verdict. A state point a claim needs but the
grid lacks, a run without a usable result, or a fit that is not ok gives a "not resolved" row that
names it; nothing falls back silently to another state point.
"""

from __future__ import annotations

import dataclasses

from forcespace.claims.claim_clusters import claim_c, claim_d
from forcespace.claims.claim_md import claim_g
from forcespace.claims.claim_potential import claim_e, claim_f
from forcespace.claims.claim_rheology import claim_a, claim_b
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import Row

CLAIMS = {"a": claim_a, "b": claim_b, "c": claim_c, "d": claim_d, "e": claim_e, "f": claim_f, "g": claim_g}


def statements(cfg: Settings) -> dict:
    """Each claim in a line, with the configured packing fractions."""
    c, d, p = f"{cfg.phi_cst:g}", f"{cfg.phi_dst:g}", f"{cfg.phi_pdf_cst:g}"
    return {
        "a": "thickening steepens with phi; DST between flowing states sets in where beta = 1, at "
        f"phi = {cfg.paper_phi_c:g}, consistent with the envelope's phi_C",
        "b": f"strain-rate PDFs deviate from the Gaussian much more at phi = {d} than at {p}",
        "c": f"real-space N_c(s) virtually identical at phi = {c} and {d}, force-space N_c(s*) not",
        "d": f"a hump after the plateau of N_c(s*) at {d} in the DST range, moving to smaller s* with the "
        f"stress; none at {c}",
        "e": f"a repulsive shoulder of V* near h* = 2 at {c}, beyond its null model, suppressed at {d}",
        "f": f"the q^2 coefficient is lower at {d} and falls with the stress there, flat at {c}",
        "g": f"the clustering transitions of the phi = {d} and {c} potentials happen at different "
        "temperatures",
    }


#: the claims whose statistics rest on the potentials, and so on l_bin (the l_bin table)
L_BIN_CLAIMS = {"e": claim_e, "f": claim_f}


def evaluate(inp: Inputs, cfg: Settings) -> list[Row]:
    """Every claim's rows, in order; the rows of e and f say whether their verdict depends on l_bin. The
    rows of claims.nc (docs/contracts.md "claims.nc"), each value in its value_units."""
    rows = [row for claim in CLAIMS.values() for row in claim(inp, cfg)]
    table = lbin_table(inp, cfg)
    if len(table) > 1:
        for row in rows:
            verdicts = {
                lb: r.verdict_name for lb, part_rows in table.items() for r in part_rows if r.part == row.part
            }
            if not verdicts:
                continue
            depends = len(set(verdicts.values())) > 1
            text = ", ".join(f"{lb:g}: {v}" for lb, v in verdicts.items())
            row.note = f"{'depends on l_bin' if depends else 'same at every l_bin'} ({text}). {row.note}"
    return rows


def lbin_table(inp: Inputs, cfg: Settings) -> dict:
    """{l_bin: rows of claims e and f on the potentials at that l_bin}, every l_bin given. l_bin in h*; the
    rows as docs/contracts.md "claims.nc" gives them."""
    out = {}
    for l_bin, group in inp.potentials_by_lbin.items():
        at = dataclasses.replace(inp, potentials=group)
        fixed = dataclasses.replace(cfg, l_bin=l_bin)  # this column's l_bin, not the rule's pick
        out[l_bin] = [row for claim in L_BIN_CLAIMS.values() for row in claim(at, fixed)]
    return out
