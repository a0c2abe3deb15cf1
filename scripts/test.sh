#!/usr/bin/env bash
# Installs the dependencies, builds pidloc (Release) and runs every test with ctest.
# This is the README's test command and the whole of CI (.ci/run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
build=${PIDLOC_BUILD_DIR:-build}
jobs=${PIDLOC_JOBS:-$(nproc)}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 900
