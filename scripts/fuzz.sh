#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan) and runs each for a bounded
# time, seeded with the real KITTI files of ../shared/data and the shipped configurations.
# Usage: [FUZZ_TARGETS="geotiff image ..."] [FUZZ_RUNS=N] scripts/fuzz.sh [SECONDS_EACH]
# (FUZZ_RUNS also stops each target after N executions, whichever comes first.)
# Prints each target's executions, coverage and whether it found a crash; exits non-zero if any did.
set -euo pipefail
seconds=${1:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
data="$root/../shared/data"
out="$root/fuzz-out"
mkdir -p "$out"

io="$root/io"
common_sources=("$root/geometry/pose.cpp" "$root/geometry/lie.cpp" "$io/data_error.cpp" "$io/text.cpp"
  "$io/atomic_file.cpp")
# Headers are spelled <pidloc/FOLDER/...>, as CMake's build tree links them (CMakeLists.txt).
mkdir -p "$out/include/pidloc"
for dir in geometry io frontend pipeline backend factors; do ln -sfn "$root/$dir" "$out/include/pidloc/$dir"; done
includes=(-I"$root" -I"$out/include" -I/usr/include/eigen3 -I/usr/include/gdal -I/usr/include/opencv4)
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  "${includes[@]}")

stale() {  # binary: missing, or older than a source it may be built from
  [ ! -x "$1" ] || [ -n "$(find "$root/fuzz" "$io" "$root/geometry" "$root/frontend/pidloc" -newer "$1" -name '*.[ch]*' | head -1)" ]
}
build() {  # name, extra sources...
  local name=$1; shift
  if stale "$out/$name"; then
    echo "fuzz: building $name"
    clang++ "${flags[@]}" "$root/fuzz/$name.cpp" "${common_sources[@]}" "$@" -lfmt -o "$out/$name"
  fi
}
maps=("$io/satellite_map.cpp" "$io/elevation_map.cpp" "$io/geotiff.cpp" "$io/geodesy.cpp" -lgdal
  -lGeographicLib -lopencv_imgproc -lopencv_core)
build fuzz_calibration "$io/key_value_file.cpp" "$io/kitti_calibration.cpp"
build fuzz_poses "$io/trajectory.cpp" "$io/oxts.cpp" "$io/timestamps.cpp" "$io/cross_view.cpp"
build fuzz_scan "$io/point_cloud.cpp"
build fuzz_config "$io/config_reader.cpp" -lyaml-cpp
build fuzz_geotiff "${maps[@]}"
build fuzz_image "$io/image.cpp" -lopencv_imgcodecs -lopencv_core
build fuzz_sequence_times "$io/sequence.cpp" "$io/kitti_sequences.cpp" "$io/image.cpp" \
  "$io/kitti_calibration.cpp" "$io/key_value_file.cpp" "$io/oxts.cpp" "$io/timestamps.cpp" \
  "$io/trajectory.cpp" "$io/geodesy.cpp" "$io/point_cloud.cpp" -lGeographicLib -lopencv_imgcodecs \
  -lopencv_core
build fuzz_checkpoint_config "$root/frontend/pidloc/pidloc_config.cpp" "$io/config_reader.cpp" -lyaml-cpp
# Not a target: writes the GeoTIFF and PNG seeds with pidloc's own writers (fuzz/write_fuzz_seeds.cpp).
if stale "$out/write_fuzz_seeds"; then
  echo "fuzz: building write_fuzz_seeds"
  clang++ -std=c++17 -O1 -g "${includes[@]}" "$root/fuzz/write_fuzz_seeds.cpp" "${common_sources[@]}" \
    "$io/image.cpp" "${maps[@]}" -lopencv_imgcodecs -lfmt -o "$out/write_fuzz_seeds"
fi

seed() {  # corpus folder, files...
  local dir=$1; shift
  mkdir -p "$dir"
  for f in "$@"; do [ -f "$f" ] && cp -f "$f" "$dir/"; done
}
raw="$data/kitti_raw_sample/2011_09_26"
seed "$out/corpus_calibration" "$raw"/calib_*.txt
seed "$out/corpus_poses" "$data/kitti_odometry_gt/poses/04.txt" "$data/kitti_odometry_gt/times/04.txt" \
  "$raw/2011_09_26_drive_0001_sync/oxts/data/0000000000.txt" "$raw/2011_09_26_drive_0001_sync/oxts/timestamps.txt"
seed "$out/corpus_config" "$root"/configs/*.yaml
mkdir -p "$out/corpus_scan"
# Real scans are 2 MB; the first 4 KiB of each keep the corpus small and still real.
for f in "$data"/kitti_velodyne_scans/*.bin; do head -c 4096 "$f" > "$out/corpus_scan/$(basename "$f")"; done
# What the simulator wrote, when a build made its test fixture (a simulated raw drive and maps).
sim=""
for d in "$root"/build*/test_data/pipeline_fixture*/data; do [ -d "$d" ] && sim=$d && break; done
simulated=()
if [ -n "$sim" ]; then
  for f in "$sim"/satellite/*.tif "$sim"/raw_data/*/*/image_02/data/000000000[01].png; do
    [ -f "$f" ] && simulated+=("$f")
  done
fi
# 16x16 GeoTIFFs (orthophotos, DEMs; tiled, stripped, grey, integer) and small PNGs; 16x16 pieces
# of the simulated ones.
"$out/write_fuzz_seeds" "$out/corpus_geotiff" "$out/corpus_image" "${simulated[@]}"
# Timestamps: VELODYNE \0 OXTS [\0 SCAN NAMES] (fuzz/fuzz_sequence_times.cpp), real and simulated.
times="$out/corpus_sequence_times"
mkdir -p "$times"
drive="$raw/2011_09_26_drive_0001_sync"
joined() {  # output, lines, files joined by NUL...
  local to=$1 n=$2 first=1; shift 2
  for f in "$@"; do [ $first = 1 ] || printf '\0'; first=0; head -n "$n" "$f"; done > "$to"
}
joined "$times/velodyne_oxts" 10 "$drive/velodyne_points/timestamps.txt" "$drive/oxts/timestamps.txt"
joined "$times/start_oxts" 3 "$drive/velodyne_points/timestamps_start.txt" "$drive/oxts/timestamps.txt"
joined "$times/end_no_oxts" 5 "$drive/velodyne_points/timestamps_end.txt"
joined "$times/image_as_oxts" 4 "$drive/velodyne_points/timestamps.txt" "$drive/image_02/timestamps.txt"
joined "$times/scan_gap" 3 "$drive/velodyne_points/timestamps.txt" "$drive/oxts/timestamps.txt" \
  <(printf '0000000000\n0000000001\n0000000003\n')
if [ -n "$sim" ]; then
  for d in "$sim"/raw_data/*/*/; do
    [ -f "$d/oxts/timestamps.txt" ] && joined "$times/simulated_velodyne_oxts" 10 \
      "$d/velodyne_points/timestamps.txt" "$d/oxts/timestamps.txt"
  done
fi
# Checkpoint metadata: the configurations, and the text each shipped (and simulated) model stores
# (its data.pkl's string holding `network:`, read with pickletools: nothing is unpickled).
seed "$out/corpus_checkpoint_config" "$root"/configs/pidloc_*.yaml
models=("$root"/models/*.pt)
if [ -n "$sim" ] && [ -f "$sim/../model.pt" ]; then models+=("$(cd "$sim/.." && pwd)/model.pt"); fi
python3 - "$out/corpus_checkpoint_config" "${models[@]}" <<'EOF' || echo "fuzz: no stored configurations (python3)"
import io, pathlib, pickletools, sys, zipfile
for pt in map(pathlib.Path, sys.argv[2:]):
    with zipfile.ZipFile(pt) as z:
        pkl = next(n for n in z.namelist() if n.endswith("/data.pkl"))
        texts = [a for _, a, _ in pickletools.genops(io.BytesIO(z.read(pkl)))
                 if isinstance(a, str) and "network:" in a]
    name = pt.stem if pt.parent.name == "models" else pt.parent.name + "_" + pt.stem
    if texts: (pathlib.Path(sys.argv[1]) / (name + ".stored.yaml")).write_text(max(texts, key=len))
EOF

status=0
export PIDLOC_FUZZ_KITTI_RAW="$raw"  # the real drive fuzz_sequence_times builds its drive from
for target in ${FUZZ_TARGETS:-calibration poses scan config geotiff image sequence_times checkpoint_config}; do
  log="$out/fuzz_$target.log"
  max_len=65536
  [ "$target" = sequence_times ] && max_len=8192  # two files of 64 timestamps and 64 names
  asan=detect_leaks=1
  # ASan keeps the call stack of every allocation GDAL and PROJ make; in the geotiff target that
  # bookkeeping grew to a fifth of the time (perf) as the run slowed from 320 to 145 executions/s.
  # Without allocation stacks (rerun a crash without this option to see them):
  [ "$target" = geotiff ] && asan=$asan:malloc_context_size=0
  set +e
  (cd "$out" && ASAN_OPTIONS=$asan "./fuzz_$target" -max_total_time="$seconds" \
    ${FUZZ_RUNS:+-runs="$FUZZ_RUNS"} -max_len="$max_len" -rss_limit_mb=2048 -print_final_stats=1 \
    "corpus_$target" > "$log" 2>&1)
  rc=$?
  set -e
  runs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}')
  cov=$(grep -oE "cov: [0-9]+" "$log" | tail -1 | awk '{print $2}')
  took=$(grep -oE "^Done [0-9]+ runs in [0-9]+" "$log" | awk '{print $5}' || true)  # not on a crash
  if [ $rc -eq 0 ]; then verdict="no crash"; else verdict="CRASH (see $log)"; status=1; fi
  echo "fuzz_$target: ${took:-$seconds}s, ${runs:-?} executions, coverage ${cov:-?} edges: $verdict"
done
exit $status
