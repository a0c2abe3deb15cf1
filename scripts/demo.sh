#!/usr/bin/env bash
# The README's first command: installs, builds, and runs pidloc end to end on an embedded default:
# a drive simulated on the spot along the first frames of the real KITTI 00 trajectory (in an
# area style the shipped model never saw), then `pidloc run` on it: LiDAR odometry fused with
# PIDLoc satellite fixes, evaluated against the ground truth (JSON + PNG plots).
# Usage: scripts/demo.sh [OUT_DIR]   (FRAMES=500 by default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=$(realpath -m "${1:-out/demo}")
frames=${FRAMES:-500}
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$(nproc)" --target pidloc
pidloc=build/bin/pidloc

rm -rf "$out"
mkdir -p "$out"
"$pidloc" simulate --out "$out/dataset" --frames "$frames" --seed 1
drive=$(ls -d "$out"/dataset/raw_data/*/*_sync | head -1)
name=$(basename "$drive")
# The main job: LiDAR odometry fused with PIDLoc fixes (the shipped model) against the drive's
# satellite GeoTIFF; no GNSS after the coarse fix at the start.
"$pidloc" run --sequence "$drive" --out "$out/run" --config configs/run.yaml
echo
echo "pidloc demo: results in $out"
echo "  dataset (KITTI raw layout, satellite GeoTIFF, terrain model, tiles): $out/dataset"
echo "  pictures of the drive:               $out/dataset/previews/$name/"
echo "  fused / online / odometry-only trajectories:  $out/run/fused.txt, $out/run/online.txt, $out/run/odometry.txt (+ .tum)"
echo "  metrics (ATE fused, online and odometry, fixes and their refinement, gravity, height, gaps, timings): $out/run/metrics.json"
echo "  over the satellite map:              $out/run/plots/trajectory_map.png"
echo "  errors over distance:                $out/run/plots/ape_over_distance.png (horizontal),"
echo "                                       height_over_distance.png, tilt_over_distance.png"
