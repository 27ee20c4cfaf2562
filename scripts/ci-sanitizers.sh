#!/usr/bin/env bash
# The second half of CI (README's "# tests" line runs it after the plain gcc build and tests):
# a clang build with AddressSanitizer + UndefinedBehaviorSanitizer that runs the whole test
# suite again, then each libFuzzer target on a fixed, seeded set of inputs. Fails on any test failure,
# sanitizer report, or fuzzer finding.
# Usage: bash scripts/ci-sanitizers.sh [build dir, default build-san] [seconds per fuzzer at most, default 90]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-san}
fuzz_seconds=${2:-90}

phase_start=$SECONDS
phase() {
  echo "== $1: $((SECONDS - phase_start)) s"
  phase_start=$SECONDS
}

# -O1 keeps the sanitized suite fast; line tables (full debug info is slower to build) make
# its reports readable; Debug keeps Eigen's and flinq's assertions on. No benchmarks: they
# measure speed, not correctness.
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DFLINQ_WARNINGS_AS_ERRORS=ON \
  -DFLINQ_SANITIZE=ON -DFLINQ_BUILD_FUZZERS=ON >/dev/null
cmake --build "$build" -j2
phase "sanitizer build (clang-14, ASan + UBSan)"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
# The browser and packaging tests check pages and CMake packaging, not memory: the plain
# build's run covers them, and here they would only repeat Chromium and a CMake build.
ctest --test-dir "$build" --output-on-failure -j2 \
  -E '^(report_browser|report_closed_loop_browser|package_install|package_build_tree)$'
phase "test suite under ASan + UBSan"

bash scripts/ci-fuzz.sh "$build" "$fuzz_seconds"
phase "fuzzers"
