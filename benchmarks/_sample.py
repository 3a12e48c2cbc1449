"""Where the LF_DEM sample run lives, as the tests look for it (tests/support/lfdem.py): the folder
$FORCESPACE_LFDEM_SAMPLE names, else shared/samples/lfdem beside the checkout."""

from __future__ import annotations

import os
from pathlib import Path

SAMPLE = Path(
    os.environ.get(
        "FORCESPACE_LFDEM_SAMPLE", Path(__file__).resolve().parents[2] / "shared" / "samples" / "lfdem"
    )
)
#: the sample run: N = 500, phi = 0.78, sigma = 2 (data, par, int and st files)
RUN_TAG = "D2N500VF0.78Bidi1.4_0.5Square_1_dst2dsnap_stress2r_shear.dat.gz"
RUN_FILES = {kind: SAMPLE / f"{kind}_{RUN_TAG}" for kind in ("data", "par", "int", "st")}
