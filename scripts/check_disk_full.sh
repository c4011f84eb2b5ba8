#!/usr/bin/env bash
# A sweep and a merge on a real filesystem that runs out of space (docs/archive.md, "Files on disk
# and crash safety"): each must end with one "synergy: …" line and exit code 1, leave no temporary
# file, and resume once space is freed to the archive of an uninterrupted sweep.
#
#   scripts/check_disk_full.sh BUILD_DIR
#
# Mounts a 2 MiB tmpfs, so it needs root (or passwordless sudo); exits 77 (skipped) where mount is
# not allowed, which CI=true turns into a failure. About 10 s.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: scripts/check_disk_full.sh BUILD_DIR}
exe=$build/apps/synergy
study=datasets/studies/synthetic_quick.toml
skip() {
  echo "check_disk_full: skipped: $*"
  if [ "${CI:-}" = "true" ]; then echo "check_disk_full: CI=true: a skip is a failure" >&2; exit 1; fi
  exit 77
}
fail() { echo "check_disk_full: FAIL: $*" >&2; exit 1; }
[ -x "$exe" ] || fail "$exe: not built"

sudo=""
[ "$(id -u)" -eq 0 ] || { sudo -n true 2>/dev/null && sudo="sudo -n"; } || skip "not root and no passwordless sudo (mount)"
work=$(mktemp -d)
disk=$work/disk
mkdir "$disk"
$sudo mount -t tmpfs -o size=2m,mode=0777 synergy-full "$disk" 2>/dev/null || { rm -rf "$work"; skip "mount -t tmpfs is not allowed here"; }
trap '$sudo umount "$disk" 2>/dev/null || true; rm -rf "$work"' EXIT

runs() {  # run ids and best distances of an archive, one per line
  "$exe" archive list "$1" --json | /usr/bin/python3 -c \
    'import json, sys; [print(r["run_id"], repr(r["best_distance_m"])) for r in sorted(json.load(sys.stdin)["runs"], key=lambda r: r["run_id"])]'
}
one_line() {  # exit code $1 must be 1, and stderr file $2 must hold exactly one "synergy: " line
  [ "$1" -eq 1 ] || fail "$3: exit code $1, expected 1: $(cat "$2")"
  [ "$(grep -c '^synergy: ' "$2")" -eq 1 ] || fail "$3: expected one error line: $(cat "$2")"
  grep -q "disk full\|No space left on device" "$2" || fail "$3: the error does not say the disk is full: $(cat "$2")"
  ! ls -a "$disk" "$disk"/*.runs 2>/dev/null | grep -q '^\.tmp~' || fail "$3: a temporary file was left behind"
}

"$exe" sweep "$study" --out "$work/reference.h5" --quiet >/dev/null 2>&1
runs "$work/reference.h5" >"$work/reference.txt"

# 12 runs of ~80 KB each, 4 motions and a ~900 KB archive do not fit in 2 MiB with a 1 MiB margin.
set +e
"$exe" sweep "$study" --out "$disk/full.h5" --quiet >/dev/null 2>"$work/sweep.err"
rc=$?
set -e
one_line "$rc" "$work/sweep.err" "sweep on a full disk"
echo "check_disk_full: sweep: $(grep '^synergy: ' "$work/sweep.err")"

$sudo mount -o remount,size=16m "$disk"
"$exe" sweep "$study" --out "$disk/full.h5" --quiet --resume >/dev/null 2>&1
runs "$disk/full.h5" | diff "$work/reference.txt" - >/dev/null || fail "the resumed sweep differs from the uninterrupted one"

# The merge: the runs folder fits, the new archive does not.
rm "$disk/full.h5"
used_kb=$(du -sk "$disk" | cut -f1)
$sudo mount -o remount,size=$((used_kb + 600))k "$disk"
set +e
"$exe" archive merge "$disk/full.h5" >/dev/null 2>"$work/merge.err"
rc=$?
set -e
one_line "$rc" "$work/merge.err" "merge on a full disk"
[ ! -e "$disk/full.h5" ] || fail "the failed merge left an archive"
echo "check_disk_full: merge: $(grep '^synergy: ' "$work/merge.err")"
$sudo mount -o remount,size=16m "$disk"
"$exe" archive merge "$disk/full.h5" >/dev/null
runs "$disk/full.h5" | diff "$work/reference.txt" - >/dev/null || fail "the merged archive differs from the uninterrupted sweep"
echo "check_disk_full: OK (sweep and merge on a full 2 MiB tmpfs: one line, exit 1, resumed identically)"
