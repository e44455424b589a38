#!/usr/bin/env bash
# A `paper` container run on a GPU in pieces of at most STOP seconds (resumable):
#   . .gpu/c/gpu-install.sh && bash bench/gpu_paper.sh hopper 400
set -u
scene=$1; stop=${2:-400}; OUT=${OUT:-/tmp/out}; mkdir -p "$OUT"
export WARP_CACHE_PATH=/tmp/warp-cache
dir=runs/$scene-paper
args=(--device cuda --set frame_every_s=0.25 --set stop_after_s=$stop -q)
if [ -f "$dir/checkpoint.json" ]; then
  python3 -m warptribo.cli run "$scene" -p paper --resume "$dir" "${args[@]}"
else
  python3 -m warptribo.cli run "$scene" -p paper --out "$dir" "${args[@]}"
fi
cp "$dir/summary.json" "$OUT/${scene}_paper_summary.json"
cp "$dir"/*.png "$OUT/" 2>/dev/null
ls -la "$dir" | head
