#!/usr/bin/env bash
# Instructions per LQ solve (callgrind, deterministic) of the BM_LqSolve_* benchmarks at K = 100.
#   bash scripts/lq_instructions.sh BENCH_BINARY [FILTER...]
# Counts the instructions inside LqGameSolver::Run (inclusive) and divides by its calls;
# with SOLVER=DenseLqGameSolver and FILTERs like DenseLqSolve_IntersectionDims, the textbook one's.
set -euo pipefail
bench=$1
shift
filters=("$@")
[ ${#filters[@]} -gt 0 ] || filters=(LqSolve_PointMass2Players/100 LqSolve_IntersectionDims/100 LqSolve_RoundaboutDims/100
                                 LqSolve_FlatIntersection/100)
solver=${SOLVER:-LqGameSolver}
for filter in "${filters[@]}"; do
  out=$(mktemp)
  valgrind --tool=callgrind --compress-strings=no --toggle-collect="flinq::$solver::Run*" \
    --callgrind-out-file="$out" "$bench" --benchmark_filter="BM_$filter\$" \
    --benchmark_min_time=0.01 >/dev/null 2>&1
  ir=$(awk '/^summary:/{print $2}' "$out")
  calls=$(awk -v pat="^cfn=.*[^a-zA-Z]$solver::Run[(]" '$0 ~ pat {getline; split($1, c, "="); n += c[2]} END{print n}' "$out")
  printf '%-36s %10d instructions per solve (%d solves)\n' "$filter" $((ir / calls)) "$calls"
  rm -f "$out"
done
