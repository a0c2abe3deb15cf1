#!/usr/bin/env bash
# Installs pidloc from BUILD_DIR into a scratch prefix, then configures, builds and runs a
# consumer project that uses only find_package(pidloc COMPONENTS factors) and <pidloc/...>
# headers, with docs/factors.md's Ceres example compiled in.
set -euo pipefail
build=$1
source_dir=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$source_dir/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/pidloc/pidlocConfig.cmake"
test -f "$work/prefix/include/pidloc/factors/absolute_pose_factor.h"
# The network's headers pull LibTorch in: they are not installed.
if [ -e "$work/prefix/include/pidloc/frontend/pidloc/internal" ]; then
  echo "install_test: frontend/pidloc/internal was installed" >&2
  exit 1
fi

# The first C++ block of docs/factors.md is a whole translation unit (its includes and
# fuseOdometryAndFix); the consumer compiles it as it stands, against the installed headers.
first_cpp_block() { awk '/^```cpp$/ { inside = 1; next } /^```$/ { if (inside) exit } inside' "$1"; }
cp -r "$source_dir/consumer" "$work/consumer_src"
first_cpp_block "$repo/docs/factors.md" > "$work/consumer_src/snippet.cpp"
test -s "$work/consumer_src/snippet.cpp"
cmake -S "$work/consumer_src" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/consumer" -j 2 > "$work/build.log" || { cat "$work/build.log" >&2; exit 1; }
"$work/consumer/consumer"
# An unknown component is a clear failure, not a silent success.
mkdir -p "$work/bad"
printf 'cmake_minimum_required(VERSION 3.18)\nproject(bad CXX)\nfind_package(pidloc REQUIRED COMPONENTS warp_drive)\n' > "$work/bad/CMakeLists.txt"
if cmake -S "$work/bad" -B "$work/bad/build" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/bad.log" 2>&1; then
  echo "install_test: an unknown component was accepted" >&2
  exit 1
fi
grep -q "warp_drive" "$work/bad.log"
echo "install_test: installed package works for a factors-only consumer"
