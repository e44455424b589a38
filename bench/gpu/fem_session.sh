#!/usr/bin/env bash
# The FE block (warptribo.fem) on one CUDA GPU: bench/fem.py with the layered LU on the GPU
# (linear_solver="layered", CuPy) against SuperLU on the host (linear_solver="scipy"), same card,
# same call, then a profile and the single-matrix solver comparison.
#   . .gpu/q/install.sh && bash bench/gpu/fem_session.sh 1     # nx 64: layered on the GPU, then SuperLU on the host
#   . .gpu/q/install.sh && bash bench/gpu/fem_session.sh 2     # layered nx 32 128, profile of layered nx 64
#   . .gpu/q/install.sh && bash bench/gpu/fem_session.sh 3     # SuperLU nx 32 128, single-matrix solvers
# Three calls back to back on one warm machine (each returns what it measured even if a later one
# is lost). Writes under $OUT: session.log (card, each step's exit status and seconds) and one .txt
# per step. Every step runs under `timeout`: about 4, 3 and 6 minutes.
set -u
OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
export WARP_CACHE_PATH=/tmp/warp-cache PYTHONUNBUFFERED=1
LOG="$OUT/session.log"
step() {  # step NAME LIMIT COMMAND...
  local name=$1 limit=$2; shift 2
  local t0=$SECONDS
  timeout "$limit" "$@" > "$OUT/$name.txt" 2>&1
  echo "$name: exit $? after $(( SECONDS - t0 )) s" | tee -a "$LOG"
  tail -n 12 "$OUT/$name.txt"
}
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | tee -a "$LOG"
python3 -c "import cupy, warp; print('cupy', cupy.__version__, 'warp', warp.__version__)" 2>&1 | tail -1 | tee -a "$LOG"
case "${1:-1}" in
  1)
    step fem_layered_nx64 130 python3 bench/fem.py --device cuda --solver layered --nx 64 --max-periods 2
    step fem_scipy_nx64 100 python3 bench/fem.py --device cuda --solver scipy --nx 64 --max-periods 2
    ;;
  2)
    step fem_layered_nx32_128 240 python3 bench/fem.py --device cuda --solver layered --nx 32 128 --max-periods 3
    step fem_layered_profile_nx64 100 python3 -m cProfile -s tottime bench/fem.py --device cuda --solver layered \
      --nx 64 --max-periods 2
    sed -i '48,$d' "$OUT/fem_layered_profile_nx64.txt"
    ;;
  3)
    step fem_scipy_nx32_128 300 python3 bench/fem.py --device cuda --solver scipy --nx 32 128 --max-periods 3
    step device_solvers 150 python3 bench/fem_device_solvers.py --nx 64 128
    ;;
esac
