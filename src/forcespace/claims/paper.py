"""The paper's claims (a)-(g), each tested on the workflow's files (docs/claims.md).

Every claim is one or more `Row`s: a statistic from the files, its error, a test against a threshold
fixed in `Settings` (the config's `claims` section) and a verdict. A state point a claim needs but the
grid lacks, a run without a usable result, or a fit that is not ok gives a "not resolved" row that
names it; nothing falls back silently to another state point.
"""

from __future__ import annotations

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
        "a": "thickening steepens with phi; beta >= 1 only above phi_C; "
        f"phi_C against the paper's {cfg.paper_phi_c:g}",
        "b": f"strain-rate PDFs near Gaussian at phi = {p}, markedly non-Gaussian at {d} in the DST range",
        "c": f"real-space N_c(s) indistinguishable between phi = {c} and {d}",
        "d": f"force-space N_c(s*) has a plateau at {d} that grows with the stress, none at {c}",
        "e": f"a repulsive shoulder of V* near h* = 2 at {c}, suppressed at {d}",
        "f": f"the q^2 coefficient is lower at {d} and falls with the stress there, flat at {c}",
        "g": f"the MD state diagrams of the phi = {d} and {c} potentials differ",
    }


def evaluate(inp: Inputs, cfg: Settings) -> list[Row]:
    """Every claim's rows, in order."""
    return [row for claim in CLAIMS.values() for row in claim(inp, cfg)]
