#!/usr/bin/env bash
# The README's first command: set up, build in Release and run the main job: a sweep of raw IK
# (SA) against the synergy models SB and SC on the bundled SYNTHETIC reaching set, stored in an
# HDF5 archive, then the paper's tables from that archive and its page in the browser viewer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
BUILD_DIR="${SYNERGY_BUILD_DIR:-build}"
mkdir -p out
rm -rf out/synthetic_quick.h5 out/synthetic_quick.h5.runs
echo "== synergy sweep datasets/studies/synthetic_quick.toml"
"$BUILD_DIR"/apps/synergy sweep datasets/studies/synthetic_quick.toml
echo "== synergy report out/synthetic_quick.h5"
"$BUILD_DIR"/apps/synergy report out/synthetic_quick.h5
if [[ -f "$BUILD_DIR/viewer/synergy-viewer.js" ]]; then
  echo "== synergy view out/synthetic_quick.h5 --out out/synthetic_quick.html (open it in a browser)"
  "$BUILD_DIR"/apps/synergy view out/synthetic_quick.h5 --out out/synthetic_quick.html --force  # a rerun replaces the page
fi
