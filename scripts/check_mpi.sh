#!/usr/bin/env bash
# Distributed sweeps against single-process ones (docs/cluster.md): every check compares
# `synergy report --csv` character for character.
#   1. the synthetic study on 2 ranks × 1 thread equals the single-process run;
#   2. the synthetic generalisation study (two phases) on 2 ranks;
#   3. local-disk mode (--runs-dir): the same report, and the ranks' folders end empty;
#      a --runs-dir that is the archive's own runs folder is refused, nothing deleted (in 4);
#   4. a rank SIGKILLed mid-study (OpenMPI ends the job), resumed on 3 ranks: the same report;
#   5. SIGTERM to mpirun: the ranks stop, exit non-zero, and --resume finishes to the same report;
#   6. under mpirun without --mpi, the sweep refuses;
#   7. a source no rank can read: one line naming the rank, its host and the file, exit 2;
#   8. (--hugmp) a small HuG-MP study on 2 ranks, when ../shared/mocap is there.
#
#   scripts/check_mpi.sh [--hugmp] [BUILD_DIR]      (default $SYNERGY_BUILD_DIR or build/)
# Skips (exit 0) where mpirun is missing, except under CI (CI=true), where that fails.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
hugmp=0
if [[ "${1:-}" == --hugmp ]]; then hugmp=1; shift; fi
build=$(realpath "${1:-${SYNERGY_BUILD_DIR:-build}}")
synergy=$build/apps/synergy
start=$(date +%s)
fail() {
  echo "check_mpi: $*" >&2
  exit 1
}
if ! command -v mpirun >/dev/null; then
  [[ "${CI:-}" == true ]] && fail "mpirun not found (Debian: openmpi-bin libopenmpi-dev; scripts/setup-debian.sh)"
  echo "check_mpi: skipped: mpirun not found (Debian: openmpi-bin libopenmpi-dev)"
  exit 0
fi
"$synergy" sweep --help | grep -q -- "--mpi" || fail "$synergy has no --mpi"
if "$synergy" sweep "$root/datasets/studies/synthetic_quick.toml" --mpi --dry-run 2>&1 | grep -q "built without MPI"; then
  [[ "${CI:-}" == true ]] && fail "$synergy was built without MPI"
  echo "check_mpi: skipped: $synergy was built without MPI"
  exit 0
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/synergy_check_mpi.XXXXXX")
trap 'rm -rf "$work"' EXIT
# Containers: OpenMPI runs as root only when told to; 2 cores take 3 ranks only oversubscribed;
# the shared-memory transport's single-copy mechanism (CMA) needs ptrace rights a container
# usually lacks, so it is turned off (docs/cluster.md).
export OMPI_MCA_btl_vader_single_copy_mechanism=none
# -q: mpirun's own notice about a rank's non-zero exit would follow synergy's one-line message.
mpi=(mpirun -q --oversubscribe --bind-to none)
[[ $(id -u) -eq 0 ]] && mpi+=(--allow-run-as-root)

report() { "$synergy" report "$1" --csv; }
same() {  # same A B WHAT
  if ! diff <(report "$1") <(report "$2") >"$work/diff.txt"; then
    cat "$work/diff.txt" >&2
    fail "$3: the reports differ"
  fi
  echo "check_mpi: same report: $3"
}

quick=$root/datasets/studies/synthetic_quick.toml
"$synergy" sweep "$quick" --out "$work/single.h5" --quiet --budget 600 >/dev/null

echo "== 1. synthetic study, 2 ranks × 1 thread"
"${mpi[@]}" -np 2 "$synergy" sweep "$quick" --mpi --threads 1 --out "$work/mpi.h5" --quiet --budget 600 >/dev/null
same "$work/single.h5" "$work/mpi.h5" "2 ranks"
# The provenance names the rank count and the host; every run its rank and CPU.
/usr/bin/python3 - "$work/mpi.h5" <<'PY' || fail "the archive does not record the ranks"
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["mpi_ranks"] == 2, f.attrs["mpi_ranks"]
    assert f.attrs["mpi_hosts"], "no hosts"
    ranks = {int(g.attrs["rank"]) for g in f["runs"].values()}
    assert ranks <= {0, 1} and len(ranks) >= 1, ranks
    assert all(g.attrs["cpu"] for g in f["runs"].values())
PY

echo "== 2. the generalisation study (fits, then transfers), 2 ranks"
gen=$root/datasets/studies/synthetic_generalisation.toml
"$synergy" sweep "$gen" --out "$work/gen1.h5" --quiet >/dev/null
"${mpi[@]}" -np 2 "$synergy" sweep "$gen" --mpi --threads 1 --out "$work/gen2.h5" --quiet >/dev/null
same "$work/gen1.h5" "$work/gen2.h5" "generalisation on 2 ranks"

echo "== 3. local-disk mode (--runs-dir, one folder per rank)"
"${mpi[@]}" -np 2 "$synergy" sweep "$quick" --mpi --threads 1 --out "$work/local.h5" --quiet --budget 600 \
  --runs-dir "$work/local_rank%r" >/dev/null
same "$work/single.h5" "$work/local.h5" "local-disk mode"
for d in "$work"/local_rank*; do
  [[ -z "$(ls -A "$d")" ]] || fail "$d still holds run files after rank 0 committed them"
done

echo "== 4. a rank killed mid-study, resumed on 3 ranks"
rc=0
SYNERGY_ARCHIVE_KILL_AT=run:committed:2 "${mpi[@]}" -np 2 "$synergy" sweep "$quick" --mpi --threads 1 \
  --out "$work/killed.h5" --quiet --budget 600 >/dev/null 2>"$work/killed.log" || rc=$?
[[ $rc -ne 0 ]] || fail "the killed study exited 0"
committed=$(find "$work/killed.h5.runs" -name 'run-*.h5' | wc -l)
echo "check_mpi: killed (exit $rc) with $committed runs committed"
# --runs-dir naming the archive's own runs folder (by another spelling) is refused before any
# work: a rank deletes its copies once rank 0 holds them, which would delete committed runs.
rc=0
"${mpi[@]}" -np 2 "$synergy" sweep "$quick" --mpi --threads 1 --out "$work/killed.h5" --quiet --budget 600 \
  --resume --runs-dir "$work/./killed.h5.runs/" >/dev/null 2>"$work/runsdir.log" || rc=$?
[[ $rc -eq 2 ]] && grep -q "archive's own runs folder" "$work/runsdir.log" ||
  { cat "$work/runsdir.log" >&2; fail "--runs-dir ARCHIVE.runs: exit $rc, not refused"; }
[[ $(find "$work/killed.h5.runs" -name 'run-*.h5' | wc -l) -eq $committed ]] || fail "--runs-dir ARCHIVE.runs deleted runs"
"${mpi[@]}" -np 3 "$synergy" sweep "$quick" --mpi --threads 1 --out "$work/killed.h5" --quiet --budget 600 \
  --resume >/dev/null
same "$work/single.h5" "$work/killed.h5" "killed, resumed on 3 ranks"

echo "== 5. SIGTERM (a batch time limit): the ranks stop, --resume finishes"
# The quick study with its fits run to the budget (no stability stop), so the sweep is still
# running when the signal comes.
sed "s|^root = .*|root = \"$root/datasets/synthetic_reaching\"|" "$quick" >"$work/term.toml"
printf '\n[searcher.anneal]\nstable_window = 1000000\n' >>"$work/term.toml"
"${mpi[@]}" -np 2 "$synergy" sweep "$work/term.toml" --mpi --threads 1 --out "$work/term.h5" --quiet --budget 100000 \
  >/dev/null 2>"$work/term.log" &
pid=$!
sleep 1.5
kill -TERM $pid
rc=0
wait $pid || rc=$?
[[ $rc -ne 0 ]] || fail "the terminated study exited 0"
grep -q "finish with --resume" "$work/term.log" || { cat "$work/term.log" >&2; fail "no resume hint after SIGTERM"; }
"$synergy" sweep "$work/term.toml" --out "$work/term_ref.h5" --quiet --budget 100000 >/dev/null
"${mpi[@]}" -np 2 "$synergy" sweep "$work/term.toml" --mpi --threads 1 --out "$work/term.h5" --quiet --budget 100000 \
  --resume >/dev/null
same "$work/term_ref.h5" "$work/term.h5" "stopped by SIGTERM, resumed"

echo "== 6. under mpirun without --mpi: refused"
rc=0
"${mpi[@]}" -np 2 "$synergy" sweep "$quick" --out "$work/refused.h5" --quiet >/dev/null 2>"$work/refused.log" || rc=$?
[[ $rc -ne 0 ]] && grep -q "without --mpi" "$work/refused.log" || { cat "$work/refused.log" >&2; fail "not refused"; }
[[ ! -e "$work/refused.h5" && ! -e "$work/refused.h5.runs" ]] || fail "a refused sweep wrote an archive"

echo "== 7. a source no rank can read: one line naming rank and host, exit 2, no hang"
cat >"$work/missing.toml" <<TOML
[study]
name = "missing"
output = "$work/missing.h5"
[[sources]]
format = "synthetic"
path = "$work/no_such_reaching.csv"
TOML
rc=0
timeout 120 "${mpi[@]}" -np 2 "$synergy" sweep "$work/missing.toml" --mpi --quiet >/dev/null 2>"$work/missing.log" || rc=$?
[[ $rc -eq 2 ]] || { cat "$work/missing.log" >&2; fail "a missing source: exit $rc, not 2"; }
[[ $(grep -c '^synergy: ' "$work/missing.log") -eq 1 ]] && grep -q "^synergy: rank 0 on .*no_such_reaching.csv" "$work/missing.log" ||
  { cat "$work/missing.log" >&2; fail "a missing source is not one line naming the rank, host and file"; }

if [[ $hugmp -eq 1 ]]; then
  echo "== 8. a small HuG-MP study, 2 ranks"
  mocap=${SYNERGY_DATA:-${SYNERGY_MOCAP_DIR:-$root/../shared/mocap}}  # io/data_root.hpp's order
  if [[ ! -d "$mocap/hug_mp" ]]; then
    [[ "${CI:-}" == true ]] && fail "CI needs $mocap/hug_mp"
    echo "check_mpi: skipped the HuG-MP study: $mocap/hug_mp not found"
  else
    study=$root/datasets/studies/hugmp_model_selection.toml
    "$synergy" sweep "$study" --data-root "$mocap" --out "$work/h1.h5" --quiet --limit 2 --budget 400 >/dev/null
    "${mpi[@]}" -np 2 "$synergy" sweep "$study" --mpi --data-root "$mocap" --out "$work/h2.h5" --quiet --limit 2 \
      --budget 400 >/dev/null
    same "$work/h1.h5" "$work/h2.h5" "HuG-MP on 2 ranks"
  fi
fi
echo "== check_mpi: ok in $(($(date +%s) - start)) s"
