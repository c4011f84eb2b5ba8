#!/usr/bin/env bash
# Installs the Debian 12 packages synergy needs to build, test and benchmark, when missing.
# Runs apt-get as root, or through sudo. Idempotent: does nothing when everything is present.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git ccache
  libeigen3-dev libtbb-dev libhdf5-dev hdf5-tools libcli11-dev libtomlplusplus-dev libpagmo-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev
  assimp-utils clang libclang-rt-14-dev
  python3-h5py python3-matplotlib python3-pandas python3-numpy python3-scipy
  pybind11-dev python3-dev python3-pytest python3-hypothesis mypy
  python3-venv python3-wheel python3-build python3-setuptools python3-pybind11
  libopenmpi-dev openmpi-bin
  chromium
)
# The viewer's bundle needs Node.js and npm (scripts/setup-viewer.sh); the machine's own are used
# when present, Debian's otherwise.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then PACKAGES+=(nodejs npm); fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} Debian packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "setup: need root or sudo to install: ${missing[*]}" >&2
    exit 1
  fi
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
