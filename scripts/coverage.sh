#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Line and branch coverage of the whole test suite (docs/testing.md): a gcc build with
# --coverage in its own build directory, ctest, then gcovr (Debian: gcovr).
#
# Usage: bash scripts/coverage.sh [build dir, default build-cov] [jobs, default 2]
# Prints gcovr's per-file table, its summary and one line per top-level folder (src/, include/,
# apps/, python/); writes BUILD/coverage/index.html (one page per file) and summary.json.
# Exits with ctest's status after writing the report, so failing tests are not hidden.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-cov}
jobs=${2:-2}
command -v gcovr >/dev/null || { echo "coverage.sh: gcovr missing (apt-get install -y gcovr)" >&2; exit 2; }

# -O1: near the shipped code's inlining yet line-accurate counts; Debug keeps the assertions on.
# The package tests are left out: they build examples/cpp against the installed libraries with
# that project's own flags, which cannot link objects compiled with --coverage.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_CXX_FLAGS=--coverage -DCMAKE_EXE_LINKER_FLAGS=--coverage \
  -DCMAKE_SHARED_LINKER_FLAGS=--coverage -DCMAKE_MODULE_LINKER_FLAGS=--coverage \
  -DFLINQ_BUILD_TESTS=ON -DFLINQ_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j"$jobs"
find "$build" -name '*.gcda' -delete  # counts of this run only
status=0
ctest --test-dir "$build" -j"$jobs" -E '^package_' --output-on-failure || status=$?

# Exception branches (every call that may throw adds two) would drown the decisions made in
# flinq's own code, so they are not counted.
report=$build/coverage
mkdir -p "$report"
gcovr --root . --object-directory "$build" -j "$jobs" \
  --filter 'src/' --filter 'include/' --filter 'apps/' --filter 'python/src/' \
  --exclude-throw-branches --exclude-unreachable-branches \
  --txt --print-summary --html-details "$report/index.html" --json-summary "$report/summary.json"
python3 - "$report/summary.json" <<'PY'
import collections, json, sys
totals = collections.defaultdict(lambda: [0, 0, 0, 0])
for f in json.load(open(sys.argv[1]))["files"]:
    folder = f["filename"].split("/")[0] + "/"
    t = totals[folder]
    t[0] += f["line_covered"]; t[1] += f["line_total"]
    t[2] += f["branch_covered"]; t[3] += f["branch_total"]
print("| folder | lines | branches |\n|---|---|---|")
for folder, (lc, lt, bc, bt) in sorted(totals.items()):
    print(f"| `{folder}` | {100 * lc / lt:.1f} % ({lc}/{lt}) | {100 * bc / max(bt, 1):.1f} % ({bc}/{bt}) |")
PY
echo "coverage.sh: report in $report/index.html; ctest exited with $status"
exit "$status"
