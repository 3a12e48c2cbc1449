"""The claims over seeds: one claims.nc per seed of a study, combined part by part
(docs/claims.md "Seeds").

Every seed's claims.nc must come from the same statistics version, thresholds and n_sigmas. A
part's components (what its verdict tested: one value, or one per state point of a test that must
hold at each) are matched by label. A component's combined value is the mean over the seeds that
have it; its error is the larger of

- the within-run error of that mean, sqrt(sum e_i^2) / k (each seed's bootstrap or fit error), and
- the standard error between the seeds, std(v_i) / sqrt(k),

because with two or three seeds the between-seed error is itself uncertain by 50-71 %, and a
within-run error misses correlations longer than its blocks. The combined components are decided
with the part's own test and threshold. A count (test >=) is not averaged: the verdicts of the
seeds that have it combine as a claim's parts do. A part that no seed could decide keeps the first
seed's cause.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.claims.paper import statements
from forcespace.claims.report import _cell, build_dataset, claim_verdicts
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import (
    ERROR_TOO_LARGE,
    INPUT_MISSING,
    NOT_RESOLVED,
    VERDICTS,
    Row,
    combine,
    format_value,
    tested,
    tested_all,
    unresolved,
)
from forcespace.errors import ContractError
from forcespace.io import check_writable, write_dataset, write_text

#: what must agree between the seeds' files (the statistics they were judged by)
SAME = ("statistics_version", "statistics_commit", "n_sigmas")


def statistics_of(attrs) -> str:
    """The statistics a claims.nc was judged by, from its attributes: 'version 3, frozen at commit
    2a512ec' (a file written before the commit was recorded gives the version alone)."""
    commit = attrs.get("statistics_commit")
    return f"version {attrs.get('statistics_version')}" + (f", frozen at commit {commit}" if commit else "")


def read_rows(path) -> tuple[list[Row], dict]:
    """The rows of one claims.nc (components included) and its attributes. The file as docs/contracts.md
    "claims.nc" gives it; each value in its row's value_units."""
    path = str(path)
    if not Path(path).exists():
        raise ContractError(path, None, "claims file does not exist")
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    for name in ("part", "claim", "test", "threshold", "value", "error", "verdict", "component_part"):
        if name not in ds:
            raise ContractError(path, name, "variable is missing (written before claims-seeds existed?)")
    comps: dict = {}
    for part, lab, v, e in zip(
        ds["component_part"].values,
        ds["component_label"].values,
        ds["component_value"].values,
        ds["component_error"].values,
        strict=True,
    ):
        comps.setdefault(str(part), []).append((str(lab), float(v), float(e)))
    rows = []
    for k in range(ds.sizes["row"]):

        def get(name, k=k):
            return ds[name].values[k]

        r = Row(
            str(get("claim")), str(get("part")), str(get("statement")), str(get("statistic")),
            str(get("value_units")), str(get("test")), float(get("threshold")), float(get("value")),
            float(get("error")), float(get("lower")), float(get("upper")), int(get("verdict")),
            str(get("cause")), str(get("note")),
        )  # fmt: skip
        r.components = comps.get(r.part, [])
        rows.append(r)
    return rows, dict(ds.attrs)


def combined_component(values, errors) -> tuple[float, float, float, float, int]:
    """(mean, error, within-run error, between-seed error, seeds) of one component's seed values;
    non-finite values are left out, and with one seed the between-seed error is NaN. `values`, `errors`
    (seed,) in the component's unit (its row's value_units); the count dimensionless."""
    ok = [(v, e) for v, e in zip(values, errors, strict=True) if math.isfinite(v)]
    k = len(ok)
    if k == 0:
        return math.nan, math.nan, math.nan, math.nan, 0
    v = np.array([x[0] for x in ok])
    e = np.array([x[1] for x in ok])
    within = float(np.sqrt(np.sum(e**2)) / k)
    between = float(v.std(ddof=1) / math.sqrt(k)) if k > 1 else math.nan
    error = within if not math.isfinite(between) else max(within, between)
    if not math.isfinite(within):
        error = math.nan
    return float(v.mean()), error, within, between, k


def combine_part(seed_rows: list[Row], n_sigmas: float) -> tuple[Row, list[tuple]]:
    """One part combined over its seeds' rows; returns the row and, per component, (label, mean,
    error, within, between, seeds). Values and errors in the part's value_units (docs/contracts.md
    "claims.nc")."""
    first = seed_rows[0]
    row = Row(
        first.claim, first.part, first.statement, first.statistic, first.units, first.test, first.threshold
    )
    if first.test == ">=":  # a count: the verdicts of the seeds that have it combine as parts do
        have = [r for r in seed_rows if r.cause != INPUT_MISSING] or seed_rows
        best = have[0]
        row.value, row.lower, row.upper, row.error = best.value, best.lower, best.upper, best.error
        row.verdict = combine(r.verdict for r in have)
        undecided = ERROR_TOO_LARGE if row.verdict == NOT_RESOLVED else ""
        row.cause = INPUT_MISSING if best.cause == INPUT_MISSING else undecided
        listing = "; ".join(f"{format_value(r)} ({r.verdict_name})" for r in have)
        row.note = f"a count, decided per seed ({len(have)} of {len(seed_rows)} have it): {listing}"
        return row, []
    labels = list(dict.fromkeys(lab for r in seed_rows for lab, _, _ in r.components))
    stats = []
    for lab in labels:
        vals = [dict((x[0], x[1:]) for x in r.components).get(lab, (math.nan, math.nan)) for r in seed_rows]
        stats.append((lab, *combined_component([v for v, _ in vals], [e for _, e in vals])))
    if not stats:  # no seed decided it: the first seed's cause
        return unresolved(row, first.cause or ERROR_TOO_LARGE, first.note), []
    spread = "; ".join(
        f"{lab or 'value'}: {m:.4g} (within {w:.2g}, between {b:.2g}, {k} seeds)"
        for lab, m, _, w, b, k in stats
    )
    if len(stats) == 1 and stats[0][0] == "":
        tested(row, stats[0][1], stats[0][2], n_sigmas, spread)
    else:
        tested_all(row, [s[0] for s in stats], [s[1] for s in stats], [s[2] for s in stats], n_sigmas, spread)
    return row, stats


def combine_seeds(paths, labels=None) -> tuple[list[Row], list[list[Row]], dict, list[str]]:
    """(combined rows, rows per seed, the first file's attributes, labels) of the seeds' claims.nc.
    Files that differ in statistics version, n_sigmas, parts, tests or thresholds are refused. The files
    and rows as docs/contracts.md "claims.nc" gives them."""
    if len(paths) < 1:
        raise ValueError("claims-seeds needs at least one claims.nc")
    labels = list(labels or [f"seed file {k + 1}" for k in range(len(paths))])
    if len(labels) != len(paths):
        raise ValueError(f"{len(labels)} labels for {len(paths)} claims files")
    read = [read_rows(p) for p in paths]
    rows0, attrs0 = read[0]
    for path, (rows, attrs) in zip(paths[1:], read[1:], strict=True):
        for name in SAME:
            if attrs.get(name) != attrs0.get(name):
                raise ContractError(
                    str(path), name, f"{attrs.get(name)!r} differs from {attrs0.get(name)!r} of {paths[0]}"
                )
        have = [(r.part, r.test, r.threshold) for r in rows]
        want = [(r.part, r.test, r.threshold) for r in rows0]
        if have != want:
            diff = next(h for h, w in zip(have + [None], want + [None], strict=False) if h != w)
            raise ContractError(
                str(path), "part", f"parts, tests or thresholds differ from {paths[0]}: {diff}"
            )
    n_sigmas = float(attrs0["n_sigmas"])
    combined = [combine_part([rows[k] for rows, _ in read], n_sigmas)[0] for k in range(len(rows0))]
    return combined, [rows for rows, _ in read], attrs0, labels


def settings_of(attrs) -> Settings:
    """The Settings a claims.nc was judged with (its `parameters` attribute). The thresholds as the
    `parameters` attribute of docs/contracts.md "claims.nc" holds them."""
    params = json.loads(attrs.get("parameters", "{}"))
    names = {f.name for f in dataclasses.fields(Settings)}
    return Settings(**{k: v for k, v in params.items() if k in names})


def markdown(combined, per_seed, labels, cfg: Settings, n_sigmas: float, statistics: str) -> str:
    """The seeds' verdict tables: per claim and per part, each seed beside the combination;
    `statistics` the files' version (statistics_of)."""
    said = statements(cfg)
    seed_claims = [claim_verdicts(rows) for rows in per_seed]
    out = [
        "# Claims of the paper over seeds",
        "",
        f"Statistics of the **{cfg.tier}** tier, {statistics}, over {len(labels)} "
        f"seeds ({', '.join(labels)}). Each seed's claims.nc is judged on its own; the combined "
        f"value of a part is the mean over the seeds, its error the larger of the within-run error "
        f"of the mean and the standard error between the seeds, and the verdict tests value ± "
        f'{n_sigmas:g} errors against the same threshold (docs/claims.md "Seeds").',
        "",
        "| claim | statement | " + " | ".join(labels) + " | over the seeds |",
        "|---|---|" + "---|" * (len(labels) + 1),
    ]
    for c, v in claim_verdicts(combined).items():
        cells = [VERDICTS[s.get(c, NOT_RESOLVED)] for s in seed_claims]
        out.append(f"| ({c}) | {_cell(said[c])} | " + " | ".join(cells) + f" | **{VERDICTS[v]}** |")
    out += [
        "",
        "| part | test | " + " | ".join(labels) + " | over the seeds | verdict | note |",
        "|---|---|" + "---|" * (len(labels) + 3),
    ]
    for k, r in enumerate(combined):
        cells = [f"{format_value(rows[k])} ({rows[k].verdict_name})" for rows in per_seed]
        verdict = r.verdict_name + (f" ({r.cause})" if r.cause else "")
        out.append(
            "| "
            + " | ".join(
                _cell(x)
                for x in (r.part, f"{r.test} {r.threshold:g}", *cells, format_value(r), verdict, r.note)
            )
            + " |"
        )
    out.append("")
    return "\n".join(out)


def write_seeds(paths, out_nc, out_md, labels=None, history="forcespace claims-seeds") -> list[Path]:
    """Combine the seeds' claims.nc and write the combined claims.nc (its rows, plus each seed's
    value, error and verdict per row) and the markdown tables, atomically. The combined file as
    docs/contracts.md "claims.nc" gives it (its seed_value, seed_error, seed_verdict on (row, seed_file))."""
    targets = [check_writable(p) for p in (out_nc, out_md)]
    combined, per_seed, attrs, labels = combine_seeds(paths, labels)
    cfg = dataclasses.replace(settings_of(attrs), tier=f"{attrs.get('tier', '')} over {len(labels)} seeds")
    n_sigmas = float(attrs["n_sigmas"])
    ds = build_dataset(
        combined, cfg, {"claims": [str(p) for p in paths]}, history, attrs.get("statistics", "")
    )
    for name in ("statistics_version", "statistics_commit"):  # the seeds' own, not this code's
        if name in attrs:
            ds.attrs[name] = attrs[name]
        else:
            ds.attrs.pop(name, None)
    ds = ds.assign_coords(seed_label=("seed_file", np.array(labels, dtype=object), {"units": "1"}))
    for name in ("value", "error"):
        ds[f"seed_{name}"] = (
            ("row", "seed_file"),
            np.array([[getattr(rows[k], name) for rows in per_seed] for k in range(len(combined))], float),
            {"units": "see value_units"},
        )
    ds["seed_verdict"] = (
        ("row", "seed_file"),
        np.array([[rows[k].verdict for rows in per_seed] for k in range(len(combined))], np.int8),
        dict(ds["verdict"].attrs),
    )
    write_dataset(ds, targets[0])
    write_text(markdown(combined, per_seed, labels, cfg, n_sigmas, statistics_of(attrs)), targets[1])
    return targets


def side_by_side(paths, labels=None) -> str:
    """The claims of several studies (N = 500 and 2000, say) in one table, each part's value and
    verdict per study, without combining them: which conclusions move with the study. Each study's
    claims.nc as docs/contracts.md "claims.nc" gives it."""
    _, per_file, attrs, labels = combine_seeds(paths, labels)
    said = statements(settings_of(attrs))
    tiers = [read_rows(p)[1] for p in paths]
    out = [
        "# Claims of the paper, study beside study",
        "",
        f"Statistics {statistics_of(attrs)}, the same thresholds in every study; each column is "
        "one study's claims.nc, judged on its own.",
        "",
        *(
            f"- **{lab}** ({t.get('tier', '')}): {t.get('statistics', '')}."
            for lab, t in zip(labels, tiers, strict=True)
        ),
        "",
        "| claim | statement | " + " | ".join(labels) + " |",
        "|---|---|" + "---|" * len(labels),
    ]
    verdicts = [claim_verdicts(rows) for rows in per_file]
    for c in verdicts[0]:
        out.append(
            f"| ({c}) | {_cell(said[c])} | "
            + " | ".join(VERDICTS[v.get(c, NOT_RESOLVED)] for v in verdicts)
            + " |"
        )
    out += ["", "| part | test | " + " | ".join(labels) + " |", "|---|---|" + "---|" * len(labels)]
    for k, r in enumerate(per_file[0]):
        cells = []
        for rows in per_file:
            x = rows[k]
            cells.append(f"{format_value(x)} ({x.verdict_name}" + (f", {x.cause})" if x.cause else ")"))
        out.append("| " + " | ".join(_cell(x) for x in (r.part, f"{r.test} {r.threshold:g}", *cells)) + " |")
    out.append("")
    return "\n".join(out)
