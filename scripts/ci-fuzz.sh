#!/usr/bin/env bash
# Runs every libFuzzer target of a FLINQ_BUILD_FUZZERS build, both at once (one per core), for
# a fixed number of inputs from a fixed seed: the same inputs on every run, so CI cannot fail
# on a finding today that it missed yesterday. Explore with other seeds and longer runs by hand
# (FLINQ_FUZZ_SEED=0 draws one; FLINQ_FUZZ_SCALE multiplies the input counts). Fails on any
# crash, hang (-timeout), memory blow-up, sanitizer report, or violated property. A finding is
# written to <build>/fuzz-findings/<target>/ to be kept, once fixed, in
# fuzz/corpus-regressions/<target>/.
# Usage: bash scripts/ci-fuzz.sh <build dir> [seconds per fuzzer at most, default 90]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1
seconds=${2:-90}
seed=${FLINQ_FUZZ_SEED:-1}
scale=${FLINQ_FUZZ_SCALE:-1}
targets=(scenario_loader random_game)
# About 30 s each on this machine (a random game is a solve, a scenario only a parse).
declare -A runs=([scenario_loader]=60000 [random_game]=2000)

# One input takes well under a second; a wall-clock timeout of 15 s still flags any hang without
# false alarms on a machine shared with other jobs. The time cap only bounds a slow machine.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
pids=()
for target in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$target"  # what this run learns (from scratch); the seeds stay untouched
  findings="$build/fuzz-findings/$target"
  rm -rf "$corpus" && mkdir -p "$corpus" "$findings"
  seeds=("fuzz/seeds/$target" "fuzz/corpus-regressions/$target")
  max_len=1024  # a random game reads a few hundred bytes at most
  if [ "$target" = scenario_loader ]; then
    seeds+=(scenarios)
    max_len=16384  # the bundled scenario files reach 10 kB
  fi
  existing=()
  for folder in "${seeds[@]}"; do [ -d "$folder" ] && existing+=("$folder"); done
  "$build/fuzz/fuzz_$target" "$corpus" "${existing[@]}" -seed="$seed" \
    -runs=$((runs[$target] * scale)) -max_total_time="$seconds" -timeout=15 \
    -rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$findings/" \
    >"$build/fuzz-$target.log" 2>&1 &
  pids+=($!)
done

status=0
for i in "${!targets[@]}"; do
  if wait "${pids[$i]}"; then
    echo "fuzz_${targets[$i]}: no finding ($(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' \
      "$build/fuzz-${targets[$i]}.log" | grep -o '[0-9]*$') inputs, seed $seed)"
  else
    echo "fuzz_${targets[$i]}: FINDING, log $build/fuzz-${targets[$i]}.log:" >&2
    tail -n 60 "$build/fuzz-${targets[$i]}.log" >&2
    ls -l "$build/fuzz-findings/${targets[$i]}" >&2
    status=1
  fi
done
exit $status
