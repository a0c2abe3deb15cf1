#!/usr/bin/env bash
# Merges several cross-view datasets written by `pidloc simulate` (or real ones in the same
# layout) into one folder of symbolic links, so that one training run sees several areas.
# Split files are concatenated; a dataset's split may be renamed with SRC_SPLIT:DST_SPLIT.
# Dates (raw_data/<date>) must differ between the datasets: give each `date:` in its config.
#
# Usage: scripts/merge_cross_view.sh OUT DATASET[=SRC:DST,...] ...
#   scripts/merge_cross_view.sh merged parts/area2 parts/area3 parts/val=test2:val
set -euo pipefail
out=$1
shift
mkdir -p "$out/raw_data" "$out/satmap" "$out/satellite"
for spec in "$@"; do
  src=${spec%%=*}
  renames=""
  [[ "$spec" == *=* ]] && renames=${spec#*=}
  src=$(realpath "$src")
  for d in "$src"/raw_data/*/; do
    date=$(basename "$d")
    if [[ -e "$out/raw_data/$date" ]]; then
      echo "merge_cross_view: $src: date $date is already in $out (give each dataset its own date)" >&2
      exit 1
    fi
    ln -s "$src/raw_data/$date" "$out/raw_data/$date"
    ln -s "$src/satmap/$date" "$out/satmap/$date"
  done
  for tif in "$src"/satellite/*.tif; do ln -sf "$tif" "$out/satellite/"; done
  for list in "$src"/*_files.txt; do
    split=$(basename "$list" _files.txt)
    for r in ${renames//,/ }; do
      [[ "${r%%:*}" == "$split" ]] && split=${r#*:}
    done
    cat "$list" >> "$out/${split}_files.txt"
  done
done
wc -l "$out"/*_files.txt
