#!/usr/bin/env bash
# Installs umbra's build dependencies from Debian 12 packages. Idempotent: packages that are
# already installed are skipped, and nothing runs apt when all are present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config clang-format
  libeigen3-dev
  # libopencv-dev carries OpenCVConfig.cmake; umbra links only core, imgproc, imgcodecs,
  # videoio, calib3d and video.
  libopencv-dev
  libtbb-dev libcli11-dev libspdlog-dev libfmt-dev libtomlplusplus-dev nlohmann-json3-dev
  libceres-dev libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # header-only k-d tree (the motion graph's spatial index, src/umbra/learn)
  libnanoflann-dev
)
# `make fuzz` (scripts/install-deps.sh --fuzz): clang and its libFuzzer runtime.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
