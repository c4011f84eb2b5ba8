#!/usr/bin/env bash
# The README's first command: set up, build in Release and run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
BUILD_DIR="${SYNERGY_BUILD_DIR:-build}"
mkdir -p out
echo "== synthesise one reach with the SC synergy model (datasets/example)"
"$BUILD_DIR"/apps/synergy synthesize --chain datasets/example/arm.chain \
  --start-deg 0,0,10,10,0,80,0 --target 0.45,-0.15,0.05 \
  --ik JT --model SC --params 1.2,0.8,1.5,1,0.6,2,0.4,3,8 --out out/reach.csv --json
echo "== wrote out/reach.csv (joint positions per frame)"
