import os

import pytest

# single-core numerics in tests (CHOLMOD's OpenMP threads spin otherwise), headless plots
os.environ.setdefault("OMP_THREAD_LIMIT", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def lfdem_sim(tmp_path_factory):
    """The LF_DEM sample run (N = 500, phi = 0.78, sigma = 2) imported to sim.nc once per session,
    by the stage the workflow uses: `forcespace import-lfdem --data --par --int --st`."""
    from forcespace.cli import main
    from tests.support.lfdem import RUN_FILES, skip_without_sample

    skip_without_sample()
    sim = tmp_path_factory.mktemp("lfdem") / "sim.nc"
    argv = ["import-lfdem", *(x for kind, path in RUN_FILES.items() for x in (f"--{kind}", path))]
    assert main([str(a) for a in [*argv, "--out", sim]]) == 0
    return sim


@pytest.fixture(scope="session")
def lfdem_tiles(lfdem_sim):
    """tiles.nc of the LF_DEM sample run (the stage's default --max-unplaced-force-fraction)."""
    from forcespace.cli import main

    tiles = lfdem_sim.with_name("tiles.nc")
    assert main(["tile", str(lfdem_sim), "--out", str(tiles)]) == 0
    return tiles
