#!/usr/bin/env bash
# Fuzz the text parsers (BVH, ASF, AMC) with libFuzzer + AddressSanitizer.
#   scripts/fuzz.sh [PARSER...] [-t SECONDS]     PARSER: bvh asf amc (default: all), 60 s each
# Builds build-fuzz/ with clang (-DSYNERGY_FUZZ=ON), seeds each run from fuzz/corpus/<parser> and
# tests/io/data/<parser>, keeps the grown corpus in build-fuzz/corpus/<parser>, and writes crashing
# inputs to build-fuzz/artifacts/<parser>/. Keep each crash (after fixing it) as a regression input:
#   cp build-fuzz/artifacts/bvh/crash-* tests/io/data/bvh/
# tests/io/malformed_test.cpp (RegressionInputsAreRejected) then expects IoError for every file there.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60
parsers=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -t) seconds="$2"; shift 2 ;;
    bvh|asf|amc) parsers+=("$1"); shift ;;
    *) echo "usage: $0 [bvh] [asf] [amc] [-t SECONDS]" >&2; exit 2 ;;
  esac
done
[[ ${#parsers[@]} -eq 0 ]] && parsers=(bvh asf amc)
build=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$build" -DSYNERGY_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSYNERGY_BUILD_TESTS=OFF -DSYNERGY_BUILD_BENCHMARKS=OFF -DSYNERGY_WERROR=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${parsers[@]/#/fuzz_}"
status=0
for p in "${parsers[@]}"; do
  mkdir -p "$build/corpus/$p" "$build/artifacts/$p"
  seeds=(fuzz/corpus/"$p")
  [[ -d tests/io/data/$p ]] && seeds+=(tests/io/data/"$p")
  echo "== fuzz_$p for ${seconds}s"
  "$build/fuzz/fuzz_$p" "$build/corpus/$p" "${seeds[@]}" -max_total_time="$seconds" -max_len=65536 \
    -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$build/artifacts/$p/" -print_final_stats=1 || status=1
done
exit $status
