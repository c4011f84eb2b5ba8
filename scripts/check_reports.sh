#!/usr/bin/env bash
# Runs study files and compares each one's `synergy report --csv` with the expected report in
# tests/study/expected_reports/NAME.csv, character for character (a refactor must not change a
# number). Studies whose data is missing are skipped, except under CI (CI=true), where that fails.
#
#   scripts/check_reports.sh [--update] [--synergy BIN] [--out DIR] STUDY.toml ...
#
# --update writes the expected reports instead of comparing (after a change that is meant to change
# numbers; say which in the commit). Default BIN: build/apps/synergy; DIR: out/check_reports.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/apps/synergy
out=out/check_reports
update=0
studies=()
while [ $# -gt 0 ]; do
  case "$1" in
    --update) update=1 ;;
    --synergy) bin="$2"; shift ;;
    --out) out="$2"; shift ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) studies+=("$1") ;;
  esac
  shift
done
[ ${#studies[@]} -gt 0 ] || { echo "check_reports: name at least one study file" >&2; exit 2; }
[ -x "$bin" ] || { echo "check_reports: $bin not found (build first, or give --synergy)" >&2; exit 2; }
mkdir -p "$out"
expected_dir=tests/study/expected_reports
failed=0 passed=0 skipped=0
for study in "${studies[@]}"; do
  name=$(basename "$study" .toml)
  archive="$out/$name.h5"
  rm -rf "$archive" "$archive.runs" "$archive.lock"
  start=$(date +%s)
  if ! "$bin" sweep "$study" --out "$archive" --quiet > "$out/$name.log" 2>&1; then
    if grep -q "not found (set \[data\] root or --data-root)" "$out/$name.log" && [ "${CI:-}" != "true" ]; then
      echo "skip  $name: its data is missing ($(tail -1 "$out/$name.log"))"
      skipped=$((skipped + 1))
      continue
    fi
    echo "FAIL  $name: the sweep failed:"; tail -3 "$out/$name.log"
    failed=$((failed + 1))
    continue
  fi
  "$bin" report "$archive" --csv > "$out/$name.csv"
  seconds=$(( $(date +%s) - start ))
  if [ $update -eq 1 ]; then
    cp "$out/$name.csv" "$expected_dir/$name.csv"
    echo "wrote $expected_dir/$name.csv (${seconds} s)"
  elif [ ! -f "$expected_dir/$name.csv" ]; then
    echo "FAIL  $name: no expected report $expected_dir/$name.csv (run with --update)"
    failed=$((failed + 1))
  elif cmp -s "$out/$name.csv" "$expected_dir/$name.csv"; then
    echo "same  $name (${seconds} s)"
    passed=$((passed + 1))
  else
    echo "FAIL  $name: the report differs from $expected_dir/$name.csv:"
    diff "$expected_dir/$name.csv" "$out/$name.csv" | head -20 || true
    failed=$((failed + 1))
  fi
done
echo "check_reports: $passed passed, $failed failed, $skipped skipped"
[ $failed -eq 0 ]
