#!/usr/bin/env bash
# Value-for-value check of a refactoring: run the smoke sweep and one default state point
# (phi 0.78, sigma 2: sim, tiles, clusters, coarse, potential) at commit BEFORE and at AFTER (default
# HEAD; the working tree is not used), each in its own git worktree, and compare every netCDF file
# with `python -m forcespace compare` (only history, version and wall-time attributes may differ).
#   benchmarks/same_outputs.sh BEFORE [AFTER]      (about 4 minutes on 2 cores)
# Exit code 0: identical. The trees stay in $OUT (default /tmp/forcespace-same-outputs).
set -euo pipefail
before=${1:?usage: benchmarks/same_outputs.sh BEFORE [AFTER]}
after=${2:-HEAD}
repo=$(cd "$(dirname "$0")/.." && pwd)
out=${OUT:-/tmp/forcespace-same-outputs}
venv=$repo/.venv
export OMP_THREAD_LIMIT=1 OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 MPLBACKEND=Agg
export LD_LIBRARY_PATH=$venv/lib:${LD_LIBRARY_PATH:-}
key=phi0.78_sigma2
mkdir -p "$out"
# the LF_DEM sample is looked for as ../shared beside the checkout
[ -e "$out/shared" ] || ln -s "$(cd "$repo/.." && pwd)/shared" "$out/shared"
for side in before after; do
  rev=${!side}
  tree=$out/tree-$side
  git -C "$repo" worktree remove --force "$tree" 2>/dev/null || rm -rf "$tree"
  git -C "$repo" worktree add --detach "$tree" "$rev" >/dev/null
  ln -sfn "$venv" "$tree/.venv"
  rm -rf "$out/$side"
  (
    cd "$tree"
    export PYTHONPATH=$tree/src NUMBA_CACHE_DIR=$tree/.cache/numba
    echo "$side ($rev): smoke sweep"
    "$venv/bin/snakemake" --cores 2 --configfile sweeps/smoke.yaml >"$out/$side.smoke.log" 2>&1
    mkdir -p "$out/$side" && mv results "$out/$side/smoke"
    echo "$side ($rev): default state point $key"
    "$venv/bin/snakemake" --cores 2 results/{sim,tiles,clusters,coarse,potential}/$key.nc \
      >"$out/$side.default.log" 2>&1
    mv results "$out/$side/default"
  )
done
status=0
for part in smoke default; do
  "$venv/bin/python" -m forcespace compare "$out/before/$part" "$out/after/$part" || status=1
done
exit $status
