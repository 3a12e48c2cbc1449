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


#: the sample run: N = 500, phi = 0.78, sigma = 2 (data, par, int and st files)
RUN_TAG = "D2N500VF0.78Bidi1.4_0.5Square_1_dst2dsnap_stress2r_shear.dat.gz"
RUN_FILES = {kind: LFDEM_SAMPLE / f"{kind}_{RUN_TAG}" for kind in ("data", "par", "int", "st")}
