#!/usr/bin/env bash
# The figures of issue 7 from `pidloc run` on simulated drives: fused and odometry-only ATE RMSE
# and their ratio, fixes, per-stage timings and frames per second, for each drive given; and,
# on the first drive, the same run with the satellite map blanked over GAP_LENGTH metres from
# GAP_START metres (bench/blank_map_stretch), with the error before, inside and after the gap.
#
# Usage: bench/run_report.sh BUILD_DIR DRIVE... (KITTI raw drives with <root>/satellite/<drive>.tif)
#   MODEL=... (default: the shipped tracker)  CONFIG=... (default: configs/run.yaml)
#   GAP_START=400 GAP_LENGTH=300 (metres; GAP_LENGTH=0 skips the gap run)  OUT=... (kept runs)
#   RATE_FRAMES=500: also time the first drive's first RATE_FRAMES frames with PIDLoc at every
#   keyframe (localization.interval_m = smoother.keyframe_distance_m = 1 m), on 1 and on 2
#   LibTorch threads (RATE_FRAMES=0 skips it)
# Example (the note's figures):
#   build/bin/pidloc simulate --out /tmp/k00 --frames 2000 --seed 21 \
#     --trajectory ../shared/data/kitti_odometry_gt/poses/00.txt
#   bench/run_report.sh build /tmp/k00/raw_data/2026_01_01/2026_01_01_drive_0001_sync
set -euo pipefail
build=$1
shift
root=$(cd "$(dirname "$0")/.." && pwd)
pidloc="$build/bin/pidloc"
[ -x "$pidloc" ] || { echo "run_report: $pidloc not found; build first" >&2; exit 1; }
config=${CONFIG:-$root/configs/run.yaml}
model_args=()
[ -n "${MODEL:-}" ] && model_args=(--model "$MODEL")
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
gap_start=${GAP_START:-400}
gap_length=${GAP_LENGTH:-300}

summary() {  # metrics.json -> one line
  python3 - "$1" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
f, o, t = m["fused"]["ape_horizontal_m"], m["odometry"]["ape_horizontal_m"], m["timings"]
f3, o3 = m["fused"]["ape_trans_m"], m["odometry"]["ape_trans_m"]
x = m["fixes"]
print(f"  frames {m['frames']}: horizontal ATE RMSE fused {f['rmse']:.3f} m (max {f['max']:.2f}), "
      f"odometry only {o['rmse']:.3f} m (max {o['max']:.2f}), ratio {o['rmse'] / f['rmse']:.1f}x")
height_from = "the DEM" if m.get("dem") else "odometry"
print(f"  3-D ATE RMSE (tilt from gravity, height from {height_from}): fused {f3['rmse']:.3f} m, "
      f"odometry {o3['rmse']:.3f} m")
h = m.get("height")
if h and h["attempted"]:
    r = h["residual_m"]
    print(f"  height: {h['accepted']} of {h['attempted']} DEM measurements accepted, "
          f"{h['rejected_by_gate']} rejected by the gate, {h['no_data']} without data; true "
          f"residual rmse {r['rmse']:.3f} m, max {r['max']:.2f}")
g = m.get("gravity")
if g and g["readings"]:
    e = g["tilt_error_deg"]
    print(f"  gravity: {g['accepted']} of {g['readings']} readings accepted, {g['rejected_by_gate']} "
          f"rejected by the gate, {g['discarded']} discarded; tilt error of the accepted: median "
          f"{e['median']:.2f} deg, mean {e['mean']:.2f}, max {e['max']:.2f}")
print(f"  fixes: {x['accepted']} accepted, {x['rejected_by_gate']} rejected by the gate, "
      f"{x['skipped']} skipped, of {x['attempted']}; gaps: {len(m['gaps'])}")
print(f"  per frame (median ms): odometry {t['odometry_ms']['median']:.1f}, "
      f"PIDLoc {t['pidloc_ms']['median'] or 0:.1f} (per fix), back end {t['backend_ms']['median']:.2f}; "
      f"whole run {t['frames_per_second']:.1f} frames/s")
PY
}

for drive in "$@"; do
  name=$(basename "$(dirname "$(dirname "$(dirname "$drive")")")")_$(basename "$drive")
  echo "== $drive"
  "$pidloc" run --quiet --config "$config" "${model_args[@]}" --sequence "$drive" \
    --out "$out/$name" > "$out/$name.log" 2>&1 || { cat "$out/$name.log"; exit 1; }
  summary "$out/$name/metrics.json"
done

if [ "$gap_length" != 0 ]; then
  drive=$1
  data=$(dirname "$(dirname "$(dirname "$drive")")")
  tif="$data/satellite/$(basename "$drive").tif"
  "$build/bench/blank_map_stretch" "$drive" "$tif" "$out/gap.tif" "$gap_start" "$gap_length"
  echo "== $drive with the map blanked from $gap_start m for $gap_length m"
  "$pidloc" run --quiet --config "$config" "${model_args[@]}" --sequence "$drive" \
    --map "$out/gap.tif" --out "$out/gap_run" > "$out/gap_run.log" 2>&1 || { cat "$out/gap_run.log"; exit 1; }
  summary "$out/gap_run/metrics.json"
  python3 - "$out/gap_run" "$gap_start" "$gap_length" <<'PY'
import json, math, sys
run, start, length = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
def positions(path):
    return [(float(l.split()[3]), float(l.split()[7])) for l in open(path) if l.strip()]
truth, fused = positions(f"{run}/ground_truth.txt"), positions(f"{run}/fused.txt")
s, d = [0.0], 0.0
for a, b in zip(truth, truth[1:]):
    d += math.dist(a, b); s.append(d)
err = [math.dist(a, b) for a, b in zip(truth, fused)]  # horizontal (east, north)
def stats(lo, hi):
    e = sorted(x for x, t in zip(err, s) if lo <= t < hi)
    return (f"{e[len(e) // 2]:.2f} m median, {e[-1]:.2f} m max over {len(e)} frames") if e else "no frames"
# Tiles are 100 m wide: fixes stop about 50 m before the blanked path and resume 50 m after.
print(f"  error before the gap (0..{start:.0f} m): {stats(0, start)}")
print(f"  inside the gap ({start:.0f}..{start + length:.0f} m): {stats(start, start + length)}")
print(f"  after it ({start + length:.0f}..{start + length + 100:.0f} m): {stats(start + length, start + length + 100)}")
print(f"  then ({start + length + 100:.0f} m..end): {stats(start + length + 100, 1e12)}")
print("  gaps reported:", json.dumps(json.load(open(f"{run}/metrics.json"))["gaps"]))
PY
fi
rate_frames=${RATE_FRAMES:-500}
if [ "$rate_frames" != 0 ]; then
  for threads in 1 2; do
    printf 'localization:\n  interval_m: 1.0\n  threads: %d\nsmoother:\n  keyframe_distance_m: 1.0\n' \
      "$threads" > "$out/every_keyframe_$threads.yaml"
    echo "== $1: first $rate_frames frames, PIDLoc at every keyframe (1 m), $threads LibTorch thread(s)"
    "$pidloc" run --quiet --config "$out/every_keyframe_$threads.yaml" "${model_args[@]}" \
      --sequence "$1" --max-frames "$rate_frames" --out "$out/every_keyframe_$threads" \
      > "$out/every_keyframe_$threads.log" 2>&1 || { cat "$out/every_keyframe_$threads.log"; exit 1; }
    summary "$out/every_keyframe_$threads/metrics.json"
  done
fi
echo "runs kept in $out"
