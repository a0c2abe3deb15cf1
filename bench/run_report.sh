#!/usr/bin/env bash
# The fusion figures of `pidloc run` on simulated drives, as one set of tables:
#  - every drive from the configured start: odometry-only, fused (smoothed) and online (causal)
#    horizontal ATE RMSE, whether fusion is never worse, the online x-y-yaw NEES, losses of lock
#    and relocalizations, frames per second; the median and worst fused ATE and the NEES over
#    all frames;
#  - the first KIDNAPPED drives again from a kidnapped start (15 m and 8 deg off, sigma said
#    20 m / 10 deg): where it was relocalized and when the online error is back below 1.5 m;
#  - the last drive with the satellite map blanked over GAP_LENGTH metres from GAP_START
#    (bench/blank_map_stretch): the error before, at the end of the gap and how far after it
#    the error is back below 1.5 m;
#  - the last drive again with an odometry burst injected (odometry_fault in configs/run.yaml):
#    BURST_FRAMES frames from BURST_FRAME, each BURST_ALONG metres too long (one run per value),
#    as KITTI 02's odometry over-tracked at frames 929-935: how far the online estimate went and
#    how far after the burst it is back below 1.5 m;
#  - per run, the longest PIDLoc stall (the relocalization searches included).
# Each drive's one-line summary (gravity, height, fixes, timings) comes first.
#
# Usage: bench/run_report.sh BUILD_DIR DRIVE... (KITTI raw drives with <root>/satellite/<drive>.tif)
#   MODEL=... (default: the shipped tracker)  CONFIG=... (default: configs/run.yaml)
#   KIDNAPPED=3 (drives run from a kidnapped start; 0 skips)
#   GAP_START=300 GAP_LENGTH=1200 (metres along the last drive; GAP_LENGTH=0 skips the gap run)
#   BURST_FRAME=929 BURST_FRAMES=7 BURST_ALONG="0.3 1.5" (metres per frame; "" skips the bursts)
#   BURST_MAX_FRAMES=0 (stop the burst runs after this many frames; 0: the whole drive)
#   RATE_FRAMES=0: also time the first drive's first RATE_FRAMES frames with PIDLoc at every
#   keyframe (localization.interval_m = smoother.keyframe_distance_m = 1 m), on 1 and on 2
#   LibTorch threads   OUT=... (kept runs)
# Example (the README's table): the held-out drives of README "Held-out drives".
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
gap_start=${GAP_START:-300}
gap_length=${GAP_LENGTH:-1200}
kidnapped=${KIDNAPPED:-3}
tables=$root/bench/run_report.py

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

drive_name() { basename "$(dirname "$(dirname "$(dirname "$1")")")"; }
run_drive() {  # NAME CONFIG DRIVE [pidloc run options]: one run into $out/NAME, its summary
  local name=$1 run_config=$2 drive=$3
  shift 3
  "$pidloc" run --quiet --config "$run_config" "${model_args[@]}" --sequence "$drive" "$@" \
    --out "$out/$name" > "$out/$name.log" 2>&1 || { cat "$out/$name.log"; exit 1; }
  summary "$out/$name/metrics.json"
}
runs=() kidnapped_runs=()
for drive in "$@"; do
  name=$(drive_name "$drive")
  echo "== $drive"
  run_drive "$name" "$config" "$drive"
  runs+=("$out/$name")
done

python3 "$tables" override "$config" "$out/kidnapped.yaml" initial_fix.error_x_m=12 \
  initial_fix.error_y_m=-9 initial_fix.error_yaw_deg=8 initial_fix.sigma_xy_m=20 \
  initial_fix.sigma_yaw_deg=10
i=0
for drive in "$@"; do
  [ "$i" -lt "$kidnapped" ] || break
  i=$((i + 1))
  name=$(drive_name "$drive")_kidnapped
  echo "== $drive from a kidnapped start (15 m and 8 deg off)"
  run_drive "$name" "$out/kidnapped.yaml" "$drive"
  kidnapped_runs+=("$out/$name")
done

gap_args=()
if [ "$gap_length" != 0 ]; then
  drive=${!#}
  data=$(dirname "$(dirname "$(dirname "$drive")")")
  tif="$data/satellite/$(basename "$drive").tif"
  name=$(drive_name "$drive")_gap
  "$build/bench/blank_map_stretch" "$drive" "$tif" "$out/$name.tif" "$gap_start" "$gap_length"
  echo "== $drive with the map blanked from $gap_start m for $gap_length m"
  run_drive "$name" "$config" "$drive" --map "$out/$name.tif"
  gap_args=(--gap "$out/$name" "$gap_start" "$gap_length")
fi

burst_runs=()
burst_max=()
[ "${BURST_MAX_FRAMES:-0}" != 0 ] && burst_max=(--max-frames "$BURST_MAX_FRAMES")
for along in ${BURST_ALONG-0.3 1.5}; do
  drive=${!#}
  name=$(drive_name "$drive")_burst_$along
  python3 "$tables" override "$config" "$out/$name.yaml" \
    odometry_fault.first_frame="${BURST_FRAME:-929}" odometry_fault.frames="${BURST_FRAMES:-7}" \
    odometry_fault.along_m="$along"
  echo "== $drive with its odometry ${BURST_FRAMES:-7} x $along m too long from frame ${BURST_FRAME:-929}"
  run_drive "$name" "$out/$name.yaml" "$drive" "${burst_max[@]}"
  burst_runs+=("$out/$name")
done

echo
python3 "$tables" tables --drives "${runs[@]}" --kidnapped "${kidnapped_runs[@]}" "${gap_args[@]}" \
  --burst "${burst_runs[@]}" --rate "${runs[@]}" "${kidnapped_runs[@]}" ${gap_args[1]:+"${gap_args[1]}"}

rate_frames=${RATE_FRAMES:-0}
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
