#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Line and branch coverage of the whole test suite (docs/testing.md): a gcc build with
# --coverage in its own build directory, ctest, then gcovr (Debian: gcovr).
#
# Usage: bash scripts/coverage.sh [--report-only] [build dir, default build-cov] [jobs, default 2]
# Prints gcovr's per-file table, its summary and a Markdown table of line and branch coverage per
# layer (src/LAYER/ with include/flinq/LAYER/, apps/, python/src/; docs/testing.md shows it);
# writes BUILD/coverage/index.html (one page per file) and summary.json. Exits with ctest's
# status after writing the report, so failing tests are not hidden. --report-only skips the
# build and ctest and reports the counts already in BUILD (of the same commit, which the table
# names; "-dirty" marks uncommitted changes).
set -euo pipefail
cd "$(dirname "$0")/.."
report_only=false
if [[ ${1:-} == --report-only ]]; then report_only=true; shift; fi
build=${1:-build-cov}
jobs=${2:-2}
command -v gcovr >/dev/null || { echo "coverage.sh: gcovr missing (apt-get install -y gcovr)" >&2; exit 2; }

# -O1: near the shipped code's inlining yet line-accurate counts; Debug keeps the assertions on.
# The package tests are left out: they build examples/cpp against the installed libraries with
# that project's own flags, which cannot link objects compiled with --coverage.
status=0
if ! $report_only; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
    -DCMAKE_CXX_FLAGS=--coverage -DCMAKE_EXE_LINKER_FLAGS=--coverage \
    -DCMAKE_SHARED_LINKER_FLAGS=--coverage -DCMAKE_MODULE_LINKER_FLAGS=--coverage \
    -DFLINQ_BUILD_TESTS=ON -DFLINQ_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$build" -j"$jobs"
  find "$build" -name '*.gcda' -delete  # counts of this run only
  ctest --test-dir "$build" -j"$jobs" -E '^package_' --output-on-failure || status=$?
fi

# Exception branches (every call that may throw adds two) would drown the decisions made in
# flinq's own code, so they are not counted.
report=$build/coverage
mkdir -p "$report"
gcovr --root . --object-directory "$build" -j "$jobs" \
  --filter 'src/' --filter 'include/' --filter 'apps/' --filter 'python/src/' \
  --exclude-throw-branches --exclude-unreachable-branches \
  --txt --print-summary --html-details "$report/index.html" --json-summary "$report/summary.json"
python3 - "$report/summary.json" "$(git describe --always --dirty --abbrev=7 2>/dev/null || echo unknown)" <<'PY'
import collections, json, sys
# A layer's lines are those of src/LAYER/ and include/flinq/LAYER/, as the layers of
# tests/packaging/check_layers.py; apps/ is "apps", python/src/ "python".
totals = collections.defaultdict(lambda: [0, 0, 0, 0])
for f in json.load(open(sys.argv[1]))["files"]:
    parts = f["filename"].split("/")
    if parts[0] == "src" or parts[:2] == ["include", "flinq"]:
        layer = parts[2] if parts[0] == "include" else parts[1]
    else:
        layer = parts[0]  # apps/ or python/src/
    for t in (totals[layer], totals["all"]):
        t[0] += f["line_covered"]; t[1] += f["line_total"]
        t[2] += f["branch_covered"]; t[3] += f["branch_total"]
print(f"commit {sys.argv[2]}\n\n| layer | lines | branches |\n|---|---|---|")
for layer, (lc, lt, bc, bt) in sorted(totals.items(), key=lambda item: (item[0] == "all", item[0])):
    name = "**all**" if layer == "all" else f"`{layer}`"
    print(f"| {name} | {100 * lc / lt:.1f} % ({lc}/{lt}) | {100 * bc / max(bt, 1):.1f} % ({bc}/{bt}) |")
PY
echo "coverage.sh: report in $report/index.html; ctest exited with $status"
exit "$status"
