"""The product tells what it does and why, not when or in which ticket it was built: no "issue NN", no
machine's absolute folder, no date of work and no work slot in the README, docs/, the code, the
workflow, the configs, the tests, the sweeps, the studies and the benchmarks (history goes to the
CHANGELOG, the one file left out)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("src", "benchmarks", "sweeps", "tests", "docs", "workflow", "profiles", "studies", "envs")
#: the checkout's own files outside those folders (CHANGELOG.md alone is history)
TOP_FILES = ("README.md", "config.yaml", "Snakefile", "Makefile", "pyproject.toml")
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".sh", ".smk", ".rst", ".toml", ".txt"}
NOT_CHECKED: set = set()
TICKET = re.compile(r"\bissues? ?#?\d+", re.IGNORECASE)
#: a developer machine's folders (temporary folders are anyone's and allowed)
#: a date of work (the day a run started or a record was made: history, the CHANGELOG's)
WORK_DATE = re.compile(r"\b20\d\d-[01]\d-[0-3]\d\b")
MACHINE_PATH = re.compile(r"(?<![\w.])/(?:work|home|Users|root|scratch)/\w")
#: the work slot a thing was done in (a cost is said in CPU-hours and a machine note by its load)
WORK_SLOT = re.compile(
    r"\bwork(?:ing)? slots?\b|\bthis session\b|\b(?:\d+|one|two|three)-hour session|\bcommit day\b",
    re.IGNORECASE,
)


def checked_files():
    for name in TOP_FILES:
        yield ROOT / name
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*")):
            skipped = {"__pycache__", "out", ".ruff_cache"} & set(path.relative_to(ROOT).parts)
            text = path.suffix in SUFFIXES or path.name == "Snakefile"
            if path.is_file() and text and not skipped and path not in NOT_CHECKED:
                yield path


def findings(pattern, paths) -> list[str]:
    return [
        f"{path.relative_to(ROOT)}:{n}: {line.strip()[:100]}"
        for path in paths
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1)
        if pattern.search(line) and path != Path(__file__).resolve()
    ]


@pytest.mark.parametrize(
    "line, found",
    [
        ("the step before issue 21", True),
        ("see Issue #7", True),
        ("--root /work/study18", True),
        ("/home/alice/x", True),
        ("default /tmp/forcespace-same-outputs", False),
        ("the issue's bound", False),
        ("results/work/x", False),
        ("Started on 2026-12-22 (groups at", True),
        ("phi 0.76-0.80 at sigma 2-10", False),
        ("sized by a 3-hour working slot of one machine", True),
        ("cut to what one 3-hour session carries", True),
        ("runs that outlived this session", True),
        ("load 2 to 12 (23:00-23:20 of the commit day)", True),
        ("over the last jam_window slots", False),
        ("imported once per session-scoped fixture", False),
        ("about 3 CPU-hours on a 2-core machine", False),
    ],
)
def test_the_patterns_find_what_they_mean(line, found):
    patterns = (TICKET, MACHINE_PATH, WORK_DATE, WORK_SLOT)
    assert any(p.search(line) for p in patterns) is found


def test_every_part_of_the_product_is_read():
    """The check covers what a user reads: README, docs, config, workflow (rules, scripts, profiles)."""
    read = {str(p.relative_to(ROOT)) for p in checked_files()}
    for name in ("README.md", "config.yaml", "Snakefile", "docs/design.md", "workflow/rules/common.smk"):
        assert name in read, f"{name} is not checked"
    for folder in ("workflow/scripts/", "docs/reproduction/", "studies/"):
        assert any(n.startswith(folder) for n in read), f"{folder} is not checked"
    assert "CHANGELOG.md" not in read


def test_no_ticket_numbers_in_the_code():
    assert findings(TICKET, checked_files()) == []


def test_no_machine_folders_in_the_code():
    assert findings(MACHINE_PATH, checked_files()) == []


def test_no_dates_of_work():
    assert findings(WORK_DATE, checked_files()) == []


def test_no_work_slots():
    assert findings(WORK_SLOT, checked_files()) == []
