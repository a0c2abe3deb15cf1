#!/usr/bin/env bash
# Installs every build and test dependency of pidloc from Debian 12's packages.
# Idempotent: when everything is present it only checks (dpkg-query) and returns in a second.
set -euo pipefail

packages=(
  build-essential cmake git clang libclang-rt-14-dev
  libeigen3-dev libceres-dev libsuitesparse-dev
  libopencv-dev libpcl-dev libtorch-dev libgloo-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libtbb-dev libembree-dev libgdal-dev gdal-bin libgeographiclib-dev libnanoflann-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
echo "install_deps: done"
