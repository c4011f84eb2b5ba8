#!/usr/bin/env bash
# Figures of the distributed runner (docs/cluster.md, issue 12), on one machine, in one run:
#   1. strong scaling of the two-subject study: 1 rank × 2 threads against 2 ranks × 1 thread,
#      and the ranks' balance (slowest busy time / mean);
#   2. the MPI runner's overhead per cell against the threaded runner (1 rank × 2 threads against
#      synergy sweep --threads 2 without MPI);
#   3. a simulated 64-rank run (--oversubscribe) of a study of many tiny cells: jobs handed out
#      per second by rank 0.
# Every run checks its report against the single-process one.
#   benchmarks/mpi_scaling.sh [BUILD] [BUDGET]   (default build/, the study's own budget)
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
budget=${2:-}
synergy=$build/apps/synergy
study=datasets/studies/hugmp_two_subjects.toml
work=$(mktemp -d "${TMPDIR:-/tmp}/synergy_mpi_scaling.XXXXXX")
trap 'rm -rf "$work"' EXIT
export OMPI_MCA_btl_vader_single_copy_mechanism=none
mpi=(mpirun -q --oversubscribe --bind-to none)
[[ $(id -u) -eq 0 ]] && mpi+=(--allow-run-as-root)
over=()
[[ -n "$budget" ]] && over=(--budget "$budget")
calc() { awk "BEGIN { printf \"%.4g\", $1 }"; }
t() { local s; s=$(date +%s.%N); "$@" >/dev/null 2>"$work/last.log"; calc "$(date +%s.%N) - $s"; }

echo "== two-subject study ($study${budget:+, budget $budget})"
cells=$("$synergy" sweep "$study" "${over[@]}" --dry-run --out "$work/dry.h5" 2>/dev/null | tail -1)
echo "$cells"
threaded=$(t "$synergy" sweep "$study" "${over[@]}" --threads 2 --quiet --out "$work/threaded.h5")
echo "threaded runner, 2 threads:          ${threaded} s"
one=$(t "${mpi[@]}" -np 1 "$synergy" sweep "$study" "${over[@]}" --mpi --threads 2 --out "$work/r1.h5")
grep "busy" "$work/last.log" || true
echo "MPI, 1 rank  × 2 threads:            ${one} s"
two=$(t "${mpi[@]}" -np 2 "$synergy" sweep "$study" "${over[@]}" --mpi --threads 1 --out "$work/r2.h5")
grep "busy" "$work/last.log" || true
echo "MPI, 2 ranks × 1 thread:             ${two} s"
for a in r1 r2; do
  diff <("$synergy" report "$work/threaded.h5" --csv) <("$synergy" report "$work/$a.h5" --csv) >/dev/null ||
    { echo "the $a report differs from the threaded one"; exit 1; }
done
echo "reports: identical"
runs=$(echo "$cells" | sed -E 's/# ([0-9]+) runs.*/\1/')
echo "2 ranks × 1 thread against 1 rank × 2 threads: $(calc "($two / $one - 1) * 100") %"
echo "MPI runner overhead per cell (1 rank × 2 threads against threaded): $(calc "($one - $threaded) * 1000 / $runs") ms per cell of $(calc "$threaded * 1000 / $runs") ms ($(calc "($one / $threaded - 1) * 100") %)"

echo "== 64 ranks on this machine (oversubscribed), many tiny cells"
many=$work/many.toml
cat >"$many" <<TOML
[study]
name = "many"
seed = 3
output = "$work/many.h5"
[[sources]]
format = "synthetic"
path = "$PWD/datasets/synthetic_reaching/reaching.csv"
[fit]
grouping = "motion"
budget = 8
population = 8
[sweep]
models = ["SA", "SB", "SC", "SD"]
ik = ["JT"]
TOML
"${mpi[@]}" -np 64 "$synergy" sweep "$many" --mpi --threads 1 >/dev/null 2>"$work/many.log"
grep "jobs handed out" "$work/many.log"
diff <("$synergy" report "$work/many.h5" --csv) <("$synergy" sweep "$many" --out "$work/many1.h5" --quiet >/dev/null 2>&1 &&
  "$synergy" report "$work/many1.h5" --csv) >/dev/null || { echo "the 64-rank report differs"; exit 1; }
echo "64-rank report: identical to the single-process one"
