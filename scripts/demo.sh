#!/usr/bin/env bash
# The README's first command: installs, builds, and runs pidloc end to end on an embedded default:
# a drive simulated on the spot along the first frames of the real KITTI 00 trajectory, LiDAR
# odometry on it, and the odometry evaluated against the ground truth (JSON + PNG plots).
# Usage: scripts/demo.sh [OUT_DIR]   (FRAMES=300 by default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=$(realpath -m "${1:-out/demo}")
frames=${FRAMES:-300}
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$(nproc)" --target pidloc
pidloc=build/bin/pidloc

rm -rf "$out"
mkdir -p "$out"
"$pidloc" simulate --out "$out/dataset" --frames "$frames" --seed 1
drive=$(ls -d "$out"/dataset/raw_data/*/*_sync | head -1)
name=$(basename "$drive")
"$pidloc" odometry --sequence "$drive" --out "$out/odometry.txt"
"$pidloc" traj-eval --gt "$out/dataset/ground_truth/$name.txt" --est "$out/odometry.txt" \
  --json "$out/odometry_eval.json" --plot "$out/plots"
echo
echo "pidloc demo: results in $out"
echo "  dataset (KITTI raw layout, satellite GeoTIFF and tiles): $out/dataset"
echo "  pictures of the drive:            $out/dataset/previews/$name/"
echo "  LiDAR odometry trajectory:        $out/odometry.txt"
echo "  its evaluation (JSON, plots):     $out/odometry_eval.json, $out/plots/"
