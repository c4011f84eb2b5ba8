#!/usr/bin/env bash
# Fuzz the text parsers (BVH, ASF, AMC) and the archive reader with libFuzzer + AddressSanitizer.
#   scripts/fuzz.sh [PARSER...] [-t SECONDS]     PARSER: bvh asf amc archive (default: all), 60 s each
# The archive harness (fuzz/fuzz_archive.cpp) seals each input with a fresh integrity record, so
# mutations reach libhdf5 and the validation layer; libhdf5 itself is not instrumented.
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
    bvh|asf|amc|archive) parsers+=("$1"); shift ;;
    *) echo "usage: $0 [bvh] [asf] [amc] [archive] [-t SECONDS]" >&2; exit 2 ;;
  esac
done
[[ ${#parsers[@]} -eq 0 ]] && parsers=(bvh asf amc archive)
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
  max_len=65536
  extra=()
  # Archive seeds are whole run files (~70 KB); libhdf5 keeps free lists that LeakSanitizer reports.
  [[ $p == archive ]] && { max_len=262144; extra=(-detect_leaks=0); }
  "$build/fuzz/fuzz_$p" "$build/corpus/$p" "${seeds[@]}" -max_total_time="$seconds" -max_len="$max_len" \
    -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$build/artifacts/$p/" -print_final_stats=1 "${extra[@]}" || status=1
done
exit $status
