"""claims.nc, claims.md and the HTML table of the Snakemake report, from the claims' rows."""

from __future__ import annotations

import dataclasses
import html
import math
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.claims.paper import statements
from forcespace.claims.settings import STATISTICS_COMMIT, STATISTICS_VERSION, Settings
from forcespace.claims.verdict import VERDICTS, Row, combine, format_value
from forcespace.io import check_writable, global_attrs, write_dataset, write_text


def claim_verdicts(rows: list[Row]) -> dict:
    """{claim: verdict} combined from its parts, in the order the claims come."""
    out = {}
    for row in rows:
        out.setdefault(row.claim, []).append(row.verdict)
    return {claim: combine(v) for claim, v in out.items()}


def build_dataset(
    rows: list[Row], cfg: Settings, sources: dict, history: str, summary: str = "", table=None
) -> xr.Dataset:
    """The claims.nc dataset of `rows` (docs/contracts.md "claims.nc"): dimension row, one per part, with
    each value, error and threshold in its value_units."""

    def text(name):
        return ("row", np.array([str(getattr(r, name)) for r in rows], dtype=object), {"units": "1"})

    def number(name, units="see value_units"):
        return ("row", np.array([getattr(r, name) for r in rows], dtype=float), {"units": units})

    flags = {
        "units": "1",
        "flag_values": np.array(list(VERDICTS), dtype=np.int8),
        "flag_meanings": " ".join(v.replace(" ", "_") for v in VERDICTS.values()),
    }
    verdicts = claim_verdicts(rows)
    said = statements(cfg)
    data = {name: text(name) for name in ("claim", "part", "statement", "statistic", "test", "cause", "note")}
    data["value_units"] = text("units")
    for name in ("value", "error", "threshold", "lower", "upper"):
        data[name] = number(name)
    data["value"][2]["long_name"] = "the claim statistic"
    data["lower"][2]["long_name"] = (
        "lower end of the interval the verdict used (value - k error: k = n_sigmas, or on the failing "
        "side of a part decided at m stresses the Sidak-widened k_m)"
    )
    data["upper"][2]["long_name"] = "upper end of the verdict's interval (value + k error; k as for lower)"
    data["cause"][2]["long_name"] = "why a part is not resolved: error too large, input missing, fit not ok"
    data["verdict"] = ("row", np.array([r.verdict for r in rows], dtype=np.int8), flags)
    data["claim_verdict"] = ("claim_id", np.array(list(verdicts.values()), dtype=np.int8), flags)
    data["claim_statement"] = (
        "claim_id",
        np.array([said[c] for c in verdicts], dtype=object),
        {"units": "1"},
    )
    ds = xr.Dataset(data, coords={"claim_id": ("claim_id", list(verdicts), {"units": "1"})})
    # what each part's verdict tested (one entry, or one per state point), for claims-seeds
    comps = [(r.part, str(lab), v, e) for r in rows for lab, v, e in r.components]
    if comps:
        ds["component_part"] = ("component", np.array([c[0] for c in comps], dtype=object), {"units": "1"})
        ds["component_label"] = ("component", np.array([c[1] for c in comps], dtype=object), {"units": "1"})
        for k, name in ((2, "value"), (3, "error")):
            ds[f"component_{name}"] = (
                "component",
                np.array([c[k] for c in comps], float),
                {"units": "see value_units of the part"},
            )
    flat = [(lb, r) for lb, part_rows in (table or {}).items() for r in part_rows]
    if flat:
        ds["lbin_l_bin"] = (
            "lbin_row",
            np.array([lb for lb, _ in flat], float),
            {"units": "F0*sigma_xy/sigma0"},
        )
        ds["lbin_part"] = ("lbin_row", np.array([r.part for _, r in flat], dtype=object), {"units": "1"})
        for name in ("value", "error"):
            ds[f"lbin_{name}"] = (
                "lbin_row",
                np.array([getattr(r, name) for _, r in flat], float),
                {"units": "1"},
            )
        ds["lbin_verdict"] = ("lbin_row", np.array([r.verdict for _, r in flat], dtype=np.int8), flags)
        ds["lbin_cause"] = ("lbin_row", np.array([r.cause for _, r in flat], dtype=object), {"units": "1"})
    parameters = {**dataclasses.asdict(cfg), "inputs": sources}
    ds.attrs.update(global_attrs("forcespace claims of the paper with verdicts", parameters, None, history))
    ds.attrs.update(
        tier=cfg.tier,
        statistics_version=STATISTICS_VERSION,
        statistics_commit=STATISTICS_COMMIT,
        n_sigmas=cfg.n_sigmas,
        statistics=summary,
    )
    return ds


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _part_line(r: Row) -> tuple[str, ...]:
    verdict = r.verdict_name + (f" ({r.cause})" if r.cause else "")
    units = "" if r.units == "1" or not math.isfinite(r.value) else f" {r.units}"
    return (
        r.part,
        r.statement,
        r.statistic,
        format_value(r) + units,
        f"{r.test} {r.threshold:g}",
        verdict,
        r.note,
    )


HEADER = ("part", "claim", "statistic", "value", "test", "verdict", "note")


def _lbin_cell(r: Row) -> str:
    return f"{format_value(r)}: {r.verdict_name}" + (f" ({r.cause})" if r.cause else "")


def _lbin_lines(table) -> list[str]:
    if not table or len(table) < 2:
        return []
    parts = [r.part for r in next(iter(table.values()))]
    out = [
        "",
        "l_bin table of claims (e) and (f): each part's statistic and verdict on the potentials "
        "coarse-grained at each l_bin (h*); the rows above use `claims.l_bin`.",
        "",
        "| part | " + " | ".join(f"l_bin = {lb:g}" for lb in table) + " |",
        "|---|" + "---|" * len(table),
    ]
    for k, part in enumerate(parts):
        cells = []
        for part_rows in table.values():
            cells.append(_lbin_cell(part_rows[k]))
        out.append(f"| {part} | " + " | ".join(_cell(c) for c in cells) + " |")
    return out


def markdown(rows: list[Row], cfg: Settings, sources: dict, summary: str = "", table=None) -> str:
    """claims.md: the claims' verdicts, then one line a part (value ± error, test, threshold, verdict,
    note), then the l_bin table."""
    verdicts = claim_verdicts(rows)
    said = statements(cfg)
    out = [
        "# Claims of the paper, tested on this workflow's files",
        "",
        f"Statistics of the **{cfg.tier}** tier (config `claims.tier`), statistics version "
        f'{STATISTICS_VERSION}, frozen at commit {STATISTICS_COMMIT} (docs/claims.md "Tiers"). Each part '
        "tests its statistic's "
        f"interval (value ± {cfg.n_sigmas:g} standard errors) against a threshold fixed in the config "
        "before the study ran (docs/claims.md). Not resolved: the interval straddles the threshold "
        "(error too large), or an input is missing, or a fit is not ok; the note says which.",
        "",
        f"The {cfg.tier} tier's statistics: {summary}.",
        "",
        "| claim | statement | verdict |",
        "|---|---|---|",
        *(f"| ({c}) | {_cell(said[c])} | **{VERDICTS[v]}** |" for c, v in verdicts.items()),
        "",
        "| " + " | ".join(HEADER) + " |",
        "|" + "---|" * len(HEADER),
        *("| " + " | ".join(_cell(x) for x in _part_line(r)) + " |" for r in rows),
        *_lbin_lines(table),
        "",
        "Inputs: " + "; ".join(f"{k}: {len(v)} file(s)" for k, v in sources.items()) + ".",
        "",
    ]
    return "\n".join(out)


def _lbin_html(table) -> str:
    """The l_bin table of claims e and f as an HTML table ('' with one l_bin)."""
    if not table or len(table) < 2:
        return ""
    parts = [r.part for r in next(iter(table.values()))]
    head = "".join(f"<th>l_bin = {lb:g}</th>" for lb in table)
    body = "\n".join(
        f"<tr><td>{html.escape(part)}</td>"
        + "".join(f"<td>{html.escape(_lbin_cell(rs[k]))}</td>" for rs in table.values())
        + "</tr>"
        for k, part in enumerate(parts)
    )
    return (
        f"<br><p>l_bin table of claims (e) and (f)</p>\n<table><tr><th>part</th>{head}</tr>\n{body}</table>\n"
    )


def html_table(rows: list[Row], cfg: Settings, summary: str = "", table=None) -> str:
    """claims.html: the tables of claims.md in HTML, each row coloured by its verdict."""
    colour = {0: "#d4edda", 1: "#f8d7da", 2: "#fff3cd"}
    body = "\n".join(
        f'<tr style="background:{colour[r.verdict]}">'
        + "".join(f"<td>{html.escape(str(x))}</td>" for x in _part_line(r))
        + "</tr>"
        for r in rows
    )
    verdicts = claim_verdicts(rows)
    said = statements(cfg)
    claim_rows = "\n".join(
        f'<tr style="background:{colour[v]}"><td>({c})</td><td>{html.escape(said[c])}</td>'
        f"<td><b>{VERDICTS[v]}</b></td></tr>"
        for c, v in verdicts.items()
    )
    head = "".join(f"<th>{h}</th>" for h in HEADER)
    return (
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>claims</title>"
        "<style>table{border-collapse:collapse;font:13px sans-serif}td,th{border:1px solid #999;"
        "padding:3px 6px;vertical-align:top;text-align:left}</style></head><body>\n"
        f"<p>Statistics of the <b>{html.escape(cfg.tier)}</b> tier; intervals of value ± "
        f"{cfg.n_sigmas:g} standard errors against thresholds fixed in the config (docs/claims.md). "
        f"The statistics: {html.escape(summary)}.</p>\n"
        f"<table><tr><th>claim</th><th>statement</th><th>verdict</th></tr>\n{claim_rows}</table><br>\n"
        f"<table><tr>{head}</tr>\n{body}</table>\n{_lbin_html(table)}</body></html>\n"
    )


def write_all(
    rows, cfg, sources, out_nc, out_md, out_html=None, history="forcespace claims", summary="", table=None
) -> list[Path]:
    """Write claims.nc, claims.md (and the HTML table), each atomically, all checked writable first;
    `summary` says what the statistics rest on (`Inputs.summary`). claims.nc as docs/contracts.md
    "claims.nc" gives it."""
    paths = [check_writable(p) for p in (out_nc, out_md, out_html) if p is not None]
    ds = build_dataset(rows, cfg, sources, history, summary, table)
    texts = [markdown(rows, cfg, sources, summary, table)]
    if out_html is not None:
        texts.append(html_table(rows, cfg, summary, table))
    write_dataset(ds, paths[0])
    for text, path in zip(texts, paths[1:], strict=True):
        write_text(text, path)
    return paths
