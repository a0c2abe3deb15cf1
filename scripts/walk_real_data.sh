#!/usr/bin/env bash
# Walks docs/real-data.md's walkthrough on drives that stand in for downloaded ones, and checks
# what each command prints. The stand-ins are the simulator's, in the real layouts:
#   - the cross-view KITTI dataset as it is downloaded: raw drives, satmap/ tiles and splits,
#     no drive-wide orthophoto;
#   - an official orthophoto and DEM: the simulator's, reprojected into ETRS89 / UTM 32N
#     (EPSG:25832) by gdalwarp, pidloc's metadata dropped.
# ctest runs it (real_data_walkthrough); by hand: scripts/walk_real_data.sh build/bin/pidloc OUT
set -euo pipefail
pidloc=$(realpath "$1")
work=$2
repo=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$work"
mkdir -p "$work"
work=$(realpath "$work")
cd "$repo"

step() { echo; echo "== $*"; }
# Runs a command, keeps its output in $work/last.log, and fails unless it prints each pattern.
expect() {  # expect "pattern" ... -- command ...
  local patterns=()
  while [ "$1" != "--" ]; do patterns+=("$1"); shift; done
  shift
  echo "\$ $*"
  "$@" > "$work/last.log" 2>&1 || { cat "$work/last.log"; echo "FAILED: $*"; exit 1; }
  tail -n 4 "$work/last.log"
  for p in "${patterns[@]}"; do
    grep -q -- "$p" "$work/last.log" || { echo "FAILED: '$p' not printed by: $*"; exit 1; }
  done
}

step "stand-in data: a simulated drive in the cross-view layout, small sensors to be quick"
cat > "$work/small_world.yaml" <<'YAML'
camera:
  width: 621
  height: 188
lidar:
  azimuth_steps: 1000
YAML
expect "simulated 40 frames" -- "$pidloc" simulate --out "$work/sim" --frames 40 --seed 4242 --config "$work/small_world.yaml"
drive_dir=$(ls -d "$work"/sim/raw_data/*/*_sync | head -1)
drive=$(basename "$drive_dir")
date=$(basename "$(dirname "$drive_dir")")
# The dataset as downloaded: no satellite/ folder.
root="$work/kitti_cross_view"
mkdir -p "$root"
for f in raw_data satmap train_files.txt test1_files.txt; do cp -r "$work/sim/$f" "$root/"; done
# An official orthophoto and DEM: UTM 32N, no pidloc metadata.
gdalwarp -q -nomd -t_srs EPSG:25832 -tr 0.2 0.2 -r bilinear "$work/sim/satellite/$drive.tif" "$work/orthophoto_utm.tif"
gdalwarp -q -nomd -t_srs EPSG:25832 -tr 1 1 -r bilinear -ot Float32 "$work/sim/satellite/${drive}_dem.tif" "$work/dem_utm.tif"

step "the cross-view dataset: one orthophoto per drive from its satmap/ tiles"
expect "$drive: 40 tiles" "covered" -- "$pidloc" mosaic --data "$root" --quiet
test -f "$root/satellite/$drive.tif"

step "single frame, the honest protocol, on the mosaic"
expect "around-start" -- "$pidloc" eval --model models/pidloc_cpu_track_yaw.pt --data "$root" --split test1 \
  --tiles around-start --max-frames 4 --json "$work/eval.json"

step "training (CPU here; the paper's GPU configuration is configs/pidloc_paper.yaml under torchrun)"
sed -e 's/^  epochs: .*/  epochs: 1/' -e 's/^  max_minutes: .*/  max_minutes: 2/' configs/pidloc_cpu.yaml > "$work/train.yaml"
expect "steps" "checkpoint" -- "$pidloc" train --config "$work/train.yaml" --data "$root" --out "$work/train_run"
test -f "$work/train_run/model.pt"

step "LiDAR odometry alone"
expect "40 frames" -- "$pidloc" odometry --sequence "$root/raw_data/$date/$drive" --out "$work/odometry.txt" --quiet

step "the main job on the official orthophoto and DEM"
expect "warped by GDAL from EPSG:25832" "horizontal ATE RMSE fused" -- \
  "$pidloc" run --sequence "$root/raw_data/$date/$drive" --map "$work/orthophoto_utm.tif" --dem "$work/dem_utm.tif" \
  --out "$work/run" --quiet

step "the fused trajectory against the reference"
expect "fused" -- "$pidloc" traj-eval --gt "$work/run/ground_truth.txt" --est "$work/run/fused.txt" \
  --name fused --json "$work/traj_eval.json"

echo
echo "walked docs/real-data.md: every command ran and printed what the document says"
