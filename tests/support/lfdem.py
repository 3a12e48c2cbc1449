"""Where the LF_DEM sample run lives: $FORCESPACE_LFDEM_SAMPLE, else shared/ beside the checkout
(as CI lays it out), else the developers' /work/shared. A missing sample fails loudly."""

import os
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
_CANDIDATES = [
    os.environ.get("FORCESPACE_LFDEM_SAMPLE"),
    _ROOT.parent / "shared" / "samples" / "lfdem",
    "/work/shared/samples/lfdem",
]


def lfdem_sample() -> Path:
    for candidate in _CANDIDATES:
        if candidate and any(Path(candidate).glob("data_*")):
            return Path(candidate)
    raise FileNotFoundError(f"LF_DEM sample not found in any of {[str(c) for c in _CANDIDATES if c]}")


LFDEM_SAMPLE = lfdem_sample()
