#!/usr/bin/env bash
# Installs pidloc from BUILD_DIR into a scratch prefix, then configures, builds and runs a
# consumer project that uses only find_package(pidloc COMPONENTS factors).
set -euo pipefail
build=$1
source_dir=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/pidloc/pidlocConfig.cmake"
test -f "$work/prefix/include/pidloc/factors/absolute_pose_factor.h"
cmake -S "$source_dir/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/consumer" -j 2 > "$work/build.log"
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
