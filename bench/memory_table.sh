#!/usr/bin/env bash
# The run's memory over a whole long drive: simulates the full length of KITTI 08 (4071 frames)
# and KITTI 02 (4661), runs each, and prints the resident memory `pidloc run` recorded every 500
# frames (metrics.json "memory"), at frames 1000, 2000 and 4000, and its peak. The run keeps every
# frame's record for its outputs and nothing else that grows with the drive, so the memory should
# rise by those records alone. About 20 minutes of simulation per drive on 2 cores; a drive that
# is already there is kept.
#
# Usage: [BUILD=build] [POSES=../shared/data/kitti_odometry_gt/poses] bash bench/memory_table.sh OUT
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 OUT" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
pidloc=${BUILD:-$root/build}/bin/pidloc
poses=${POSES:-$root/../shared/data/kitti_odometry_gt/poses}
out=$1
mkdir -p "$out"
for drive in "08 4071 1301" "02 4661 1302"; do
  read -r seq frames seed <<< "$drive"
  [ -d "$out/m$seq" ] || "$pidloc" simulate --out "$out/m$seq" --frames "$frames" --seed "$seed" \
    --trajectory "$poses/$seq.txt" --same-area-drives 1 --cross-area-drives 0
  rm -rf "$out/m${seq}_run"
  "$pidloc" run --sequence "$(ls -d "$out/m$seq"/raw_data/*/*_sync | head -1)" --config "$root/configs/run.yaml" \
    --out "$out/m${seq}_run" --quiet
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
print("| drive | frames | RSS at 1000 | at 2000 | at 4000 | at the end | peak (MiB) |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
for seq in ("08", "02"):
    m = json.load(open(f"{out}/m{seq}_run/metrics.json"))
    at = {s["frame"] + 1: s["mb"] for s in m["memory"]["resident_mb"]}
    cell = lambda f: f"{at[f]:.0f}" if f in at else "-"
    last = max(at)
    print(f"| KITTI {seq} | {m['frames']} | {cell(1000)} | {cell(2000)} | {cell(4000)} | "
          f"{at[last]:.0f} (frame {last}) | {m['memory']['peak_resident_mb']:.0f} |")
PY
