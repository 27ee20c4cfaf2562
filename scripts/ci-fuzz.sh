#!/usr/bin/env bash
# Runs every libFuzzer target of a FLINQ_BUILD_FUZZERS build for a bounded time, both at once
# (one per core). Fails on any crash, hang (-timeout), memory blow-up, sanitizer report, or
# violated property. A finding is written to <build>/fuzz-findings/<target>/ to be kept, once
# fixed, in fuzz/corpus-regressions/<target>/.
# Usage: bash scripts/ci-fuzz.sh <build dir> [seconds per fuzzer, default 45]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1
seconds=${2:-45}
targets=(scenario_loader random_game)

# One input takes well under a second; a wall-clock timeout of 15 s (45 s + 15 s ≤ 60 s per
# fuzzer) still flags any hang without false alarms on a machine shared with other jobs.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
pids=()
for target in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$target"    # what this run learns; the seeds stay untouched
  findings="$build/fuzz-findings/$target"
  mkdir -p "$corpus" "$findings"
  seeds=("fuzz/seeds/$target" "fuzz/corpus-regressions/$target")
  max_len=1024  # a random game reads a few hundred bytes at most
  if [ "$target" = scenario_loader ]; then
    seeds+=(scenarios)
    max_len=16384  # the bundled scenario files reach 10 kB
  fi
  existing=()
  for folder in "${seeds[@]}"; do [ -d "$folder" ] && existing+=("$folder"); done
  "$build/fuzz/fuzz_$target" "$corpus" "${existing[@]}" -max_total_time="$seconds" -timeout=15 \
    -rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$findings/" \
    >"$build/fuzz-$target.log" 2>&1 &
  pids+=($!)
done

status=0
for i in "${!targets[@]}"; do
  if wait "${pids[$i]}"; then
    echo "fuzz_${targets[$i]}: no finding ($(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' \
      "$build/fuzz-${targets[$i]}.log" | grep -o '[0-9]*$') inputs in ${seconds} s)"
  else
    echo "fuzz_${targets[$i]}: FINDING, log $build/fuzz-${targets[$i]}.log:" >&2
    tail -n 60 "$build/fuzz-${targets[$i]}.log" >&2
    ls -l "$build/fuzz-findings/${targets[$i]}" >&2
    status=1
  fi
done
exit $status
