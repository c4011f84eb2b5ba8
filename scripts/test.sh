#!/usr/bin/env bash
# The README's test command: set up, build in Release and run the whole test suite with CTest.
# Tests that need ../shared/mocap skip cleanly when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh "$@"
BUILD_DIR="${SYNERGY_BUILD_DIR:-build}"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" --timeout 600
