#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan) and runs each for a bounded
# time, seeded with the real KITTI files of ../shared/data and the shipped configurations.
# Usage: scripts/fuzz.sh [SECONDS_EACH]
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
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -I"$out/include" -I/usr/include/eigen3)

build() {  # name, extra sources...
  local name=$1; shift
  if [ ! -x "$out/$name" ] || [ -n "$(find "$root/fuzz" "$io" "$root/geometry" -newer "$out/$name" -name '*.[ch]*' | head -1)" ]; then
    echo "fuzz: building $name"
    clang++ "${flags[@]}" "$root/fuzz/$name.cpp" "${common_sources[@]}" "$@" -lfmt -o "$out/$name"
  fi
}
build fuzz_calibration "$io/key_value_file.cpp" "$io/kitti_calibration.cpp"
build fuzz_poses "$io/trajectory.cpp" "$io/oxts.cpp" "$io/timestamps.cpp" "$io/cross_view.cpp"
build fuzz_scan "$io/point_cloud.cpp"
build fuzz_config "$io/config_reader.cpp" -lyaml-cpp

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

status=0
for target in calibration poses scan config; do
  log="$out/fuzz_$target.log"
  set +e
  (cd "$out" && ASAN_OPTIONS=detect_leaks=1 "./fuzz_$target" -max_total_time="$seconds" -max_len=65536 \
    -rss_limit_mb=2048 -print_final_stats=1 "corpus_$target" > "$log" 2>&1)
  rc=$?
  set -e
  runs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}')
  cov=$(grep -oE "cov: [0-9]+" "$log" | tail -1 | awk '{print $2}')
  if [ $rc -eq 0 ]; then verdict="no crash"; else verdict="CRASH (see $log)"; status=1; fi
  echo "fuzz_$target: ${seconds}s, ${runs:-?} executions, coverage ${cov:-?} edges: $verdict"
done
exit $status
