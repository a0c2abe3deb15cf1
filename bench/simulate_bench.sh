#!/usr/bin/env bash
# Times `pidloc simulate --frames 200` (full-size 1242x375 images, HDL-64 scans, satellite
# GeoTIFF and tiles: every sensor together) and prints seconds per frame, median of RUNS runs.
# Usage: bench/simulate_bench.sh [BUILD_DIR]   (RUNS=3, FRAMES=200 by default)
set -euo pipefail
build=${1:-build}
runs=${RUNS:-3}
frames=${FRAMES:-200}
pidloc="$build/bin/pidloc"
[ -x "$pidloc" ] || { echo "simulate_bench: $pidloc not found; build first" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
times=()
for run in $(seq 1 "$runs"); do
  start=$(date +%s.%N)
  "$pidloc" simulate --out "$work/run$run" --frames "$frames" --seed "$run" > /dev/null 2> "$work/log"
  end=$(date +%s.%N)
  seconds=$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')
  times+=("$seconds")
  printf 'run %d: %.1f s, %.3f s per frame\n' "$run" "$seconds" "$(awk -v s="$seconds" -v f="$frames" 'BEGIN {print s / f}')"
  rm -rf "$work/run$run"
done
median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
printf 'simulate --frames %d on %d cores: median %.1f s, %.3f s per frame (target <= 0.5)\n' \
  "$frames" "$(nproc)" "$median" "$(awk -v s="$median" -v f="$frames" 'BEGIN {print s / f}')"
