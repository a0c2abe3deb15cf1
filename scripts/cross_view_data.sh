#!/usr/bin/env bash
# The simulated cross-view layout that the shipped PIDLoc models are trained, calibrated and
# tested on (models/README.md), in one command. Test and calibration drives are unseen in style
# (each area its own seed) AND in road geometry: they follow KITTI trajectories that no training
# drive follows.
#
#   train  KITTI 00, 01, 03, 05, 08    20 areas (area1: 6 drives; areas 2-20: 2 each)
#   test1                              the same-area frames held out of those areas
#   calib  KITTI 04, 06                8 unseen areas for the covariance scale (val + cal)
#   test2  KITTI 02, 07, 09, 10        10 unseen areas, 1,500 frames at FRAMES=150
#   test3  KITTI 02, 07, 09, 10        10 more unseen areas on other stretches of those
#                                      trajectories (1,500 frames), for a figure chosen on nothing
#   test4  KITTI 02, 07, 09, 10        10 more again (1,500 frames), other stretches still
#   test5  KITTI 02, 09, 10            10 more (1,500 frames) on stretches none of the above drive
#   test6  KITTI 02                    10 more (1,500 frames) on the last stretches of 02 none of
#                                      the above drive (07, 09 and 10 have none a drive long)
#
# It writes one simulation per area group under OUT/parts and merges them into OUT/merged. Every
# group gets its own raw_data date and seed; within a group, drive d starts d*FRAMES frames later
# along the trajectory and (after the first) at a heading of its own. FRAMES (default 150)
# frames per drive; full-size camera, LiDAR thinned to 520 firings per revolution. A simulation
# already complete is kept, so an interrupted run continues where it stopped.
#
# Usage: [BUILD=build] [FRAMES=150] [POSES=../shared/data/kitti_odometry_gt/poses] \
#          bash scripts/cross_view_data.sh OUT
#   then: build/bin/pidloc train --config configs/pidloc_cpu.yaml --data OUT/merged ...
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: [BUILD=build] [FRAMES=150] $0 OUT" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
pidloc=${BUILD:-$root/build}/bin/pidloc
[ -x "$pidloc" ] || { echo "cross_view_data: $pidloc not found; build first" >&2; exit 1; }
poses=${POSES:-$root/../shared/data/kitti_odometry_gt/poses}
[ -f "$poses/00.txt" ] || { echo "cross_view_data: no KITTI poses in $poses (set POSES)" >&2; exit 1; }
out=$1
frames=${FRAMES:-150}
parts=$out/parts
mkdir -p "$parts"

# simulate NAME SEED KITTI_SEQ START SAME_AREA_DRIVES CROSS_AREA_DRIVES DATE HEADING
simulate() {
  local name=$1 seed=$2 seq=$3 start=$4 same=$5 cross=$6 date=$7 heading=$8
  local config=$parts/$name.yaml
  printf 'date: %s\nlidar:\n  azimuth_steps: 520\n' "$date" > "$config"
  if [ -f "$parts/$name/simulation.json" ]; then
    echo "cross_view_data: $parts/$name is complete, kept"
    return
  fi
  rm -rf "$parts/$name"
  "$pidloc" simulate --out "$parts/$name" --frames "$frames" --seed "$seed" \
    --trajectory "$poses/$seq.txt" --start "$start" --heading "$heading" \
    --same-area-drives "$same" --cross-area-drives "$cross" --config "$config"
}

# Training: 6,000 frames at FRAMES=150 (80 % of them; test1 holds the rest out in blocks). KITTI
# 08 starts at frame 300: its ground truth climbs ~9 m over its first ~275 frames, which the
# simulated terrain cannot follow, and the camera would see the ground from below.
simulate area1 7 00 0 6 0 2026_01_01 0
simulate area2 102 00 2000 2 0 2026_01_02 40
simulate area3 103 01 100 2 0 2026_01_03 -70
simulate area4 104 03 0 2 0 2026_01_04 110
simulate area5 105 05 0 2 0 2026_01_05 -150
simulate area6 106 05 1500 2 0 2026_01_06 20
simulate area7 107 08 300 2 0 2026_01_07 -30
simulate area8 108 08 2500 2 0 2026_01_08 160
# Twelve more training areas: eight were too few for the models to carry to unseen areas
# (models/README.md, "What limits the models").
simulate area9 201 00 1000 2 0 2026_02_01 -60
simulate area10 202 00 3000 2 0 2026_02_02 90
simulate area11 203 00 4000 2 0 2026_02_03 -130
simulate area12 204 01 500 2 0 2026_02_04 30
simulate area13 205 03 400 2 0 2026_02_05 -20
simulate area14 206 05 700 2 0 2026_02_06 145
simulate area15 207 05 2200 2 0 2026_02_07 -95
simulate area16 208 08 1000 2 0 2026_02_08 65
simulate area17 209 08 1600 2 0 2026_02_09 -165
simulate area18 210 08 3300 2 0 2026_02_10 10
simulate area19 211 00 1400 2 0 2026_02_11 120
simulate area20 212 05 1100 2 0 2026_02_12 -40
# Calibration (val + cal): trajectories 04 and 06.
simulate val 109 06 0 0 2 2026_01_09 -100
simulate cal 110 06 300 0 4 2026_01_10 60
simulate c13 113 04 0 0 1 2026_01_13 -10
simulate c14 114 06 900 0 1 2026_01_14 135
# Cross-area test: trajectories 02, 07, 09 and 10.
simulate t11 111 02 0 0 3 2026_01_11 75
simulate t12 112 07 0 0 3 2026_01_12 -120
simulate t15 115 09 0 0 2 2026_01_15 10
simulate t16 116 10 0 0 2 2026_01_16 -45
# test3, a second cross-area test, held out for every choice made on calib and test2: its own
# seeds, headings and stretches of the test trajectories (02 from frame 2500, 07 from 550, 09
# from 900, 10 from 600; test2 drives 0-450 of them).
simulate u1 301 02 2500 0 3 2026_03_01 -155
simulate u2 302 07 550 0 2 2026_03_02 35
simulate u3 303 09 900 0 3 2026_03_03 -75
simulate u4 304 10 600 0 2 2026_03_04 150
# test4, held out for the search layout (chosen on calib): 02 from 1200, 07 from 900, 09 from
# 350, 10 from 900.
simulate v1 401 02 1200 0 4 2026_04_01 -20
simulate v2 402 07 900 0 1 2026_04_02 100
simulate v3 403 09 350 0 3 2026_04_03 -135
simulate v4 404 10 900 0 2 2026_04_04 55
# test5, held out for the candidate verification (chosen on calib): 02 from 3200, 500 and
# 1850, 09 from 1350, 10 from 300 (07's free stretches are shorter than a drive).
simulate w1 501 02 3200 0 4 2026_05_01 130
simulate w2 502 02 500 0 2 2026_05_02 -60
simulate w3 503 09 1350 0 1 2026_05_03 -170
simulate w4 504 10 300 0 2 2026_05_04 25
simulate w5 505 02 1850 0 1 2026_05_05 95
# test6, held out for the yaw tracker as the verifier (chosen on calib): 02 from 3800, 2000
# and 800.
simulate x1 601 02 3800 0 5 2026_06_01 -80
simulate x2 602 02 2000 0 3 2026_06_02 165
simulate x3 603 02 800 0 2 2026_06_03 -35

rm -rf "$out/merged"
bash "$root/scripts/merge_cross_view.sh" "$out/merged" "$parts"/area{1..20} \
  "$parts/val=test2:val" "$parts/cal=test2:cal" "$parts/c13=test2:cal" "$parts/c14=test2:cal" \
  "$parts/t11" "$parts/t12" "$parts/t15" "$parts/t16" \
  "$parts/u1=test2:test3" "$parts/u2=test2:test3" "$parts/u3=test2:test3" "$parts/u4=test2:test3" \
  "$parts/v1=test2:test4" "$parts/v2=test2:test4" "$parts/v3=test2:test4" "$parts/v4=test2:test4" \
  "$parts/w1=test2:test5" "$parts/w2=test2:test5" "$parts/w3=test2:test5" "$parts/w4=test2:test5" \
  "$parts/w5=test2:test5" "$parts/x1=test2:test6" "$parts/x2=test2:test6" "$parts/x3=test2:test6"
cat "$out/merged/val_files.txt" "$out/merged/cal_files.txt" > "$out/merged/calib_files.txt"
echo "cross_view_data: $out/merged"
