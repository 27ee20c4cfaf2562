#!/usr/bin/env bash
# Instructions per LQ solve (callgrind, deterministic) of the BM_LqSolve_* benchmarks at K = 100.
#   bash scripts/lq_instructions.sh BENCH_BINARY [FILTER...]
# Counts the instructions inside LqGameSolver::Run (inclusive) and divides by its calls.
set -euo pipefail
bench=$1
shift
filters=("$@")
[ ${#filters[@]} -gt 0 ] || filters=(PointMass2Players/100 IntersectionDims/100 RoundaboutDims/100)
for filter in "${filters[@]}"; do
  out=$(mktemp)
  valgrind --tool=callgrind --compress-strings=no --toggle-collect='flinq::LqGameSolver::Run*' \
    --callgrind-out-file="$out" "$bench" --benchmark_filter="BM_LqSolve_$filter\$" \
    --benchmark_min_time=0.01 >/dev/null 2>&1
  ir=$(awk '/^summary:/{print $2}' "$out")
  calls=$(awk '/^cfn=.*LqGameSolver::Run\(/{getline; split($1, c, "="); n += c[2]} END{print n}' "$out")
  printf '%-28s %10d instructions per solve (%d solves)\n' "$filter" $((ir / calls)) "$calls"
  rm -f "$out"
done
