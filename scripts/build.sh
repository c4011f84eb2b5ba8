#!/usr/bin/env bash
# Configures and builds synergy in Release into build/ (or $SYNERGY_BUILD_DIR), after installing
# missing Debian packages and the viewer's npm packages (scripts/setup-viewer.sh). Extra
# arguments go to cmake's configure step.
# SYNERGY_WERROR=ON turns warnings into errors (CI does).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/setup-viewer.sh
BUILD_DIR="${SYNERGY_BUILD_DIR:-build}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DSYNERGY_WERROR="${SYNERGY_WERROR:-OFF}" "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
