#!/usr/bin/env bash
# The simulated cross-view layout that the shipped PIDLoc models were trained, calibrated and
# tested on (models/README.md), in one command. It writes 14 simulations under OUT/parts and
# merges them into OUT/merged:
#   train   8 areas: area 1 (seed 7, 6 same-area drives) and areas 2-8 (seeds 102-108, 2 each)
#   test1   the same-area test frames of those areas
#   test2   8 unseen areas: area 1's 2 cross-area drives, 3 each of seeds 111 and 112
#   calib   12 other unseen areas for the covariance scale (seeds 109, 110, 113, 114),
#           also split as val (109) and cal (the rest)
# Every area gets its own raw_data date. FRAMES (default 150) frames per drive; full-size camera,
# LiDAR thinned to 520 firings per revolution. A simulation already complete is kept, so an
# interrupted run continues where it stopped.
#
# Usage: [BUILD=build] [FRAMES=150] bash scripts/cross_view_data.sh OUT
#   then: build/bin/pidloc train --config configs/pidloc_cpu.yaml --data OUT/merged ...
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: [BUILD=build] [FRAMES=150] $0 OUT" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
pidloc=${BUILD:-$root/build}/bin/pidloc
[ -x "$pidloc" ] || { echo "cross_view_data: $pidloc not found; build first" >&2; exit 1; }
out=$1
frames=${FRAMES:-150}
parts=$out/parts
mkdir -p "$parts"

# simulate NAME SEED SAME_AREA_DRIVES CROSS_AREA_DRIVES [DATE]
simulate() {
  local name=$1 seed=$2 same=$3 cross=$4 date=${5:-}
  local config=$parts/$name.yaml
  { [ -n "$date" ] && echo "date: $date"; printf 'lidar:\n  azimuth_steps: 520\n'; } > "$config"
  if [ -f "$parts/$name/simulation.json" ]; then
    echo "cross_view_data: $parts/$name is complete, kept"
    return
  fi
  rm -rf "$parts/$name"
  "$pidloc" simulate --out "$parts/$name" --frames "$frames" --seed "$seed" \
    --same-area-drives "$same" --cross-area-drives "$cross" --config "$config"
}

simulate area1 7 6 2  # the simulator's default date, 2026_01_01
for a in 2 3 4 5 6 7 8; do simulate "area$a" $((100 + a)) 2 0 "2026_01_0$a"; done
simulate val 109 0 2 2026_01_09
simulate cal 110 0 4 2026_01_10
for n in 11 12; do simulate "t$n" "1$n" 0 3 "2026_01_$n"; done
for n in 13 14; do simulate "c$n" "1$n" 0 3 "2026_01_$n"; done

rm -rf "$out/merged"
bash "$root/scripts/merge_cross_view.sh" "$out/merged" "$parts/area1" "$parts"/area{2..8} \
  "$parts/val=test2:val" "$parts/cal=test2:cal" "$parts/t11" "$parts/t12" \
  "$parts/c13=test2:cal" "$parts/c14=test2:cal"
cat "$out/merged/val_files.txt" "$out/merged/cal_files.txt" > "$out/merged/calib_files.txt"
echo "cross_view_data: $out/merged"
