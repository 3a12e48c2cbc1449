"""Figures of forcespace: one module per figure family, a shared style and a PNG+PDF writer.

Use `figure(...)` for a styled figure and `save(fig, paths)` to write it: every figure is written as
PNG and PDF with the same stem (docs/design.md "Shared pieces"), atomically (a temporary file, then a
rename), so a failed plot leaves no partial figure. Numbers shown in figures must come from the
workflow's netCDF files.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from forcespace.io import atomic_path  # noqa: E402

STYLE = {
    "figure.dpi": 100,
    "savefig.dpi": 200,
    "font.size": 9,
    "axes.labelsize": 9,
    "axes.titlesize": 9,
    "legend.fontsize": 7,
    "legend.frameon": False,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "lines.linewidth": 1.2,
    "lines.markersize": 4,
    "errorbar.capsize": 2,
    "axes.prop_cycle": matplotlib.cycler(
        color=["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"]
    ),
}

#: one colour per position in a sequence (colour-blind safe)
COLORS = STYLE["axes.prop_cycle"].by_key()["color"]


def apply_style() -> None:
    """Set the forcespace matplotlib style (rcParams) for the current process."""
    plt.rcParams.update(STYLE)


def figure(width: float = 3.4, height: float = 2.8, **kwargs):
    """A styled figure and axes (`plt.subplots` arguments pass through); sizes in inches."""
    apply_style()
    return plt.subplots(figsize=(width, height), constrained_layout=True, **kwargs)


def axes(ax=None, width: float = 3.4, height: float = 2.8):
    """`ax`, or when None the axes of a new styled figure (sizes in inches): a plot function's
    `ax=None` (freud's habit: draw into the Axes given, return it)."""
    return figure(width, height)[1] if ax is None else ax


def save(fig, paths: Sequence) -> list[Path]:
    """Write `fig` to each path (format from the suffix, e.g. .png and .pdf) atomically, then close it."""
    written = []
    try:
        for path in map(Path, paths):
            path.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(path) as tmp:
                fig.savefig(tmp, format=path.suffix.lstrip(".") or "png")
            written.append(path)
    finally:
        plt.close(fig)
    return written


def figure_paths(stem: str, directory="results/figures") -> list[Path]:
    """PNG and PDF paths of a figure stem."""
    return [Path(directory) / f"{stem}.png", Path(directory) / f"{stem}.pdf"]
