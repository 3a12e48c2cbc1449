"""Where the LF_DEM sample run lives: the folder $FORCESPACE_LFDEM_SAMPLE names, else
shared/samples/lfdem beside the checkout (the benchmarks look there too).

Without the sample the tests that read it are skipped, saying where they looked (`requires_sample`,
`skip_without_sample`); a $FORCESPACE_LFDEM_SAMPLE that holds no sample is an error, not a skip:
it was asked for."""

import os
from pathlib import Path

import pytest

ENV = "FORCESPACE_LFDEM_SAMPLE"
#: shared/ beside the checkout (tests/support/lfdem.py -> the checkout's parent)
BESIDE = Path(__file__).resolve().parents[3] / "shared" / "samples" / "lfdem"


def _has_sample(folder: Path) -> bool:
    return any(folder.glob("data_*"))


def lfdem_sample() -> Path:
    """The sample's folder (it may be missing: see `AVAILABLE`)."""
    given = os.environ.get(ENV)
    if given:
        if not _has_sample(Path(given)):
            raise FileNotFoundError(f"${ENV} = {given}: no LF_DEM sample (data_* files) there")
        return Path(given)
    return BESIDE


LFDEM_SAMPLE = lfdem_sample()
AVAILABLE = _has_sample(LFDEM_SAMPLE)
MISSING = f"LF_DEM sample not found in {LFDEM_SAMPLE} (set ${ENV} to its folder)"
#: mark for tests that read the sample
requires_sample = pytest.mark.skipif(not AVAILABLE, reason=MISSING)


def skip_without_sample() -> None:
    """Skip the calling test or fixture when the sample is missing."""
    if not AVAILABLE:
        pytest.skip(MISSING)


#: the sample run: N = 500, phi = 0.78, sigma = 2 (data, par, int and st files)
RUN_TAG = "D2N500VF0.78Bidi1.4_0.5Square_1_dst2dsnap_stress2r_shear.dat.gz"
RUN_FILES = {kind: LFDEM_SAMPLE / f"{kind}_{RUN_TAG}" for kind in ("data", "par", "int", "st")}
