#!/usr/bin/env bash
# The inner loop's check: the Release build (ccache makes a rebuild cost only what changed) and
# the CTest labels of the layers a change touches, in seconds to minutes instead of .ci/run's
# half hour. .ci/run stays the check before a stop; this one is for every step in between.
#   scripts/quick_check.sh               labels from the files changed since main (and uncommitted)
#   scripts/quick_check.sh study cli     these labels (core io archive prep search study cli mpi viewer python)
#   SYNERGY_BUILD_DIR=build-x scripts/quick_check.sh   another build folder
# A file maps to its layer's label: core/ core, io/ io, archive/ archive, prep/ prep, search/ search, study/ study,
# cluster/ mpi, apps/ cli, python/ python, viewer/ viewer, tests/LAYER/ LAYER; anything else
# (CMake, scripts, docs) runs nothing but the build, unless labels are given.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${SYNERGY_BUILD_DIR:-build}"
labels=("$@")
if [ ${#labels[@]} -eq 0 ]; then
  base=$(git merge-base HEAD main 2>/dev/null || git rev-parse HEAD)
  mapfile -t changed < <({ git diff --name-only "$base"; git ls-files --others --exclude-standard; } | sort -u)
  declare -A seen=()
  for f in "${changed[@]}"; do
    top=${f%%/*}
    [[ $top == tests ]] && { rest=${f#tests/}; top=${rest%%/*}; }
    case $top in
      core | io | archive | prep | search | study | python | viewer) label=$top ;;
      cluster | mpi) label=mpi ;;
      apps | cli) label=cli ;;
      *) continue ;;
    esac
    seen[$label]=1
  done
  labels=("${!seen[@]}")
fi
SYNERGY_BUILD_DIR="$build" scripts/build.sh
if [ ${#labels[@]} -eq 0 ]; then
  echo "quick_check: built; no layer changed since main (name labels to run tests: core io archive prep search study cli mpi viewer python)"
  exit 0
fi
regex="^($(IFS='|'; echo "${labels[*]}"))\$"
echo "quick_check: labels ${labels[*]}"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 600 -L "$regex"
