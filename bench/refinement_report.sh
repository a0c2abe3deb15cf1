#!/usr/bin/env bash
# Whether PIDLoc refines the pose it starts from (frontend/pidloc/refinement.h): for a model on a
# cross-view split (single frame, `pidloc eval`) and for the fixes of finished `pidloc run`
# folders (metrics.json's fix_refinement), the median starting and final position errors, the
# slope and correlation of the final x-y error on the starting one, and the fraction of
# estimates closer to the truth than their start, binned by starting error (0-1, 1-2, 2-5,
# 5-10 m). An independent measurement has slope ~0; an output that echoes its start, ~1.
#
# Usage: bench/refinement_report.sh BUILD_DIR [--model M --data DIR [--split S] [--tiles T]]
#                                   [RUN_DIR ...]
# Example (the tracker on test2 of scripts/cross_view_data.sh's OUT, and two finished runs):
#   bench/refinement_report.sh build --model models/pidloc_cpu_track.pt --data OUT/merged \
#     --split test2 runs/k07 runs/k09
set -euo pipefail
build=$1
shift
pidloc="$build/bin/pidloc"
[ -x "$pidloc" ] || { echo "refinement_report: $pidloc not found; build first" >&2; exit 1; }
model="" data="" split=test2 tiles=""
runs=()
while [ $# -gt 0 ]; do
  case $1 in
    --model) model=$2; shift 2 ;;
    --data) data=$2; shift 2 ;;
    --split) split=$2; shift 2 ;;
    --tiles) tiles=$2; shift 2 ;;
    *) runs+=("$1"); shift ;;
  esac
done

table() {  # LABEL JSON_FILE JQ_PATH
  python3 - "$1" "$2" "$3" <<'PY'
import json, sys
label, path, key = sys.argv[1:4]
j = json.load(open(path))
for k in key.split("."):
    j = j[k]
print(f"{label}: {j['samples']} estimates, median start {j['start_median_m']:.2f} m -> "
      f"{j['final_median_m']:.2f} m, yaw {j['start_yaw_median_deg']:.2f} -> "
      f"{j['final_yaw_median_deg']:.2f} deg; slope {j['slope']:.3f} (corr {j['correlation']:.3f}); "
      f"improved {j['improved_fraction']:.3f} ({j['improved_fraction_above_1m']:.3f} of starts > 1 m)")
print("  start bin (m)   samples  start median  final median  improved")
for b in j["bins"]:
    print(f"  {b['from_m']:4.0f} - {b['to_m']:<4.0f}    {b['samples']:7d}  {b['start_median_m']:12.2f}"
          f"  {b['final_median_m']:12.2f}  {b['improved_fraction']:8.3f}")
PY
}

if [ -n "$model" ]; then
  [ -n "$data" ] || { echo "refinement_report: --model needs --data" >&2; exit 2; }
  json=$(mktemp --suffix .json)
  args=(eval --model "$model" --data "$data" --split "$split" --json "$json")
  [ -n "$tiles" ] && args+=(--tiles "$tiles")
  "$pidloc" "${args[@]}" > /dev/null
  table "single frame: $(basename "$model") on $split ($(jq -r .tiles "$json") tiles)" "$json" refinement
  rm -f "$json"
fi
for run in "${runs[@]}"; do
  table "in the loop: $run" "$run/metrics.json" fix_refinement
done
