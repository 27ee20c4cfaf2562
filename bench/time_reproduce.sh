#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Wall time of the whole `flinq reproduce` (3 games x 2 solvers x the sweep's pairs).
#
# Usage: bench/time_reproduce.sh <path to flinq> [reproduce options, e.g. --jobs 2 --samples 324]
# Output goes to a fresh temporary directory (removed afterwards) unless -o/--output is
# given. The last line printed is the wall time in seconds. Uses /usr/bin/time when it
# exists, else hyperfine (one run) if installed, else bash's clock; needs neither.
set -euo pipefail

if [[ $# -lt 1 || "$1" == "-h" || "$1" == "--help" ]]; then
  sed -n '3,8p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
flinq=$1
shift
if [[ ! -x "$flinq" ]]; then
  echo "time_reproduce.sh: '$flinq' is not an executable flinq binary" >&2
  exit 2
fi

output=""
for arg in "$@"; do
  [[ "$arg" == "-o" || "$arg" == --output* ]] && output="given"
done
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
run=("$flinq" reproduce "$@")
[[ -z "$output" ]] && run+=(--output "$scratch/reproduce")

if [[ -x /usr/bin/time ]]; then
  /usr/bin/time -f '%e' -o "$scratch/wall" "${run[@]}" >"$scratch/log" 2>&1 ||
    { cat "$scratch/log" >&2; echo "time_reproduce.sh: flinq reproduce failed" >&2; exit 1; }
  seconds=$(tail -n 1 "$scratch/wall")
elif command -v hyperfine >/dev/null; then
  printf -v quoted '%q ' "${run[@]}"
  hyperfine --runs 1 --show-output --export-json "$scratch/hyperfine.json" "$quoted" \
    >"$scratch/log" 2>&1 ||
    { cat "$scratch/log" >&2; echo "time_reproduce.sh: flinq reproduce failed" >&2; exit 1; }
  seconds=$(python3 -c 'import json,sys; print(f"{json.load(open(sys.argv[1]))["results"][0]["mean"]:.2f}")' \
    "$scratch/hyperfine.json")
else
  start=$(date +%s.%N)
  "${run[@]}" >"$scratch/log" 2>&1 ||
    { cat "$scratch/log" >&2; echo "time_reproduce.sh: flinq reproduce failed" >&2; exit 1; }
  seconds=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.2f", e - s }')
fi
echo "flinq reproduce $*: ${seconds} s wall"
echo "$seconds"
