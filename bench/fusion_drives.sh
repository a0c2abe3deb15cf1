#!/usr/bin/env bash
# The drives behind the README's fusion tables (bench/run_report.sh), in one command:
# calibration drives, on which every fusion parameter is chosen, and held-out drives, which are
# only reported. Each drive is one simulated area of its own (its seed is its style) along a
# stretch of a real KITTI trajectory, at a heading of its own.
#
#   calibration  c06, c06b (KITTI 06, 1101 frames, two headings) and c04 (04): the trajectories
#                the networks were calibrated on and never trained on (scripts/cross_view_data.sh),
#                so their fixes are as new to the networks as the held-out drives' are; and
#                c06c, c06d (06), c04b, c04c (04), seeds 1101-1104: other styles and headings on
#                the same two trajectories, so the fusion's one fitted number
#                (localization.covariance_inflation) rests on seven drives, not three.
#   reference    c05 (05 from frame 1000), c08 (08 from 1000, 3000 frames): training
#                trajectories of the networks, in areas of their own. Their fixes are better than
#                on unseen roads (c08: fused 0.43 m, online NEES 0.88), so they are not used to
#                choose the fusion's parameters; they show what the fusion does with good fixes.
#   held out     trajectories 02, 07, 09 and 10, which neither the networks nor the fusion's
#                parameters were fitted on, in five sets, each with starts, headings and seeds
#                no training or tuning used (k02 and h02: all 4661 frames of KITTI 02):
#                  k07, k10, k09, k09b, k10b, k02   seeds 401-406
#                  h07, h10, h09, h09b, h10b, h02   seeds 701-706
#                  t07, t10, t09, t02, t09b         seeds 801-805
#                  u07, u10, u09, u02               seeds 901-904
#                  v07, v10, v09, v02               seeds 1001-1004
#                A drive whose failure prompted a design choice is not held out for that
#                choice: the k set for the confirm rule and the look-alike test (and, with the
#                calibration drives, k10 and k07 for the grid's overrule gate), h07 for the
#                hypothesis grid (pipeline/hypothesis_grid.h), t07 and t09 for the re-anchoring
#                rule (pipeline/relocalization.h, which has no parameter of its own to choose).
#
# A finished drive is kept, so an interrupted run continues. About 4 minutes per 1,000 frames
# on 2 cores.
#
# Usage: [BUILD=build] [POSES=../shared/data/kitti_odometry_gt/poses] \
#          bash bench/fusion_drives.sh OUT [NAME...]     (all drives when no NAME is given)
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: [BUILD=build] $0 OUT [NAME...]" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
pidloc=${BUILD:-$root/build}/bin/pidloc
[ -x "$pidloc" ] || { echo "fusion_drives: $pidloc not found; build first" >&2; exit 1; }
poses=${POSES:-$root/../shared/data/kitti_odometry_gt/poses}
out=$1
shift
mkdir -p "$out"

# name KITTI_SEQ SEED START_FRAME HEADING_DEG FRAMES
drives="c05 05 501 1000 0 1000
c06 06 502 0 0 1000
c06b 06 504 0 90 1101
c04 04 505 0 -45 271
c08 08 503 1000 45 3000
c06c 06 1101 0 180 1101
c06d 06 1102 300 -150 800
c04b 04 1103 0 135 271
c04c 04 1104 0 -120 271
k07 07 401 0 30 1101
k10 10 403 0 -60 1201
k09 09 402 0 120 1591
k09b 09 405 500 -150 1000
k10b 10 406 100 90 1100
k02 02 404 0 0 4661
h07 07 701 0 60 1101
h10 10 702 0 150 1201
h09 09 703 100 45 1400
h09b 09 704 300 -100 1200
h10b 10 706 200 -150 1000
h02 02 705 0 -135 4661
t07 07 801 100 -120 1000
t10 10 802 150 30 1000
t09 09 803 400 -45 1000
t02 02 804 1200 100 1200
t09b 09 805 200 -170 1100
u07 07 901 300 150 800
u10 10 902 400 -90 800
u09 09 903 700 60 800
u02 02 904 2500 -30 900
v07 07 1001 200 -60 800
v10 10 1002 300 120 800
v09 09 1003 600 -135 900
v02 02 1004 3500 75 1000"

while read -r name seq seed start heading frames; do
  if [ $# -gt 0 ] && [[ " $* " != *" $name "* ]]; then continue; fi
  # pidloc simulate writes its folder atomically (<out>.partial<pid>, renamed when complete), so
  # a folder that is there is a whole drive.
  if [ -d "$out/$name" ]; then
    echo "fusion_drives: $out/$name is complete, kept"
    continue
  fi
  "$pidloc" simulate --out "$out/$name" --frames "$frames" --seed "$seed" \
    --trajectory "$poses/$seq.txt" --start "$start" --heading "$heading" \
    --same-area-drives 1 --cross-area-drives 0
done <<< "$drives"
