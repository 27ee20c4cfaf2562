#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Checks the report in headless Chromium: a page of the fixture sweeps (one with Monte Carlo
# runs only) and a page of single solves (real `flinq solve -o` results of the intersection
# by both solvers, and the toy results with a stationarity log). The scripts draw the SVG plots and log nothing to
# the console; browser_checks.js, injected into test copies of the pages, drives the time
# slider, play/pause, a scatter point and "clear run" by DOM events and checks the drawn
# positions against the data at each step; screenshots are taken.
#
# Usage: report_browser_test.sh FLINQ_BINARY
# Environment: FLINQ_REPORT_SCREENSHOTS=DIR keeps the screenshots there (default: a temp dir,
#   removed on exit); CHROMIUM=PATH picks the browser. Without Chromium the test fails when
#   CI=true (CI must not pass without it) and is skipped otherwise (exit 77, CTest's
#   SKIP_RETURN_CODE).
#
# Console errors: Chromium run with --enable-logging=stderr writes each console message of the
# page as a line `...:INFO:CONSOLE:<line>] "<message>", source: file://...`. The pages log
# nothing, so every such line from them counts as an error (console.error carries no level
# marker there; uncaught exceptions read "Uncaught ..."). That this catches errors is checked
# on a copy of the page that logs one.
set -u
flinq="${1:?usage: report_browser_test.sh FLINQ_BINARY}"
here=$(cd "$(dirname "$0")" && pwd)
fixtures="$here/fixtures"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $1"; }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; }
check() {  # check DESCRIPTION COMMAND...: passes when the command succeeds
  local what="$1"
  shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}

browser="${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
if [ -z "$browser" ] || [ ! -x "$browser" ]; then
  if [ "${CI:-}" = "true" ]; then
    fail "chromium is not installed (apt-get install chromium), and CI=true: the report must be checked"
    finish
  fi
  echo "SKIP: chromium is not installed (apt-get install chromium); the report is not checked"
  exit 77
fi

# ---- the pages --------------------------------------------------------------------------------
# solved FILE ARGS...: the intersection solved into FILE (exit 1, not converged, is a result too).
solved() {
  local file="$1"
  shift
  "$flinq" solve intersection "$@" -o "$file" >>"$work/gen.log" 2>&1
  [ $? -le 1 ] && [ -s "$file" ]
}
sweep="$work/sweep.html"
solve="$work/solve.html"
"$flinq" report "$fixtures/toy" "$fixtures/toy_baseline_only" "$fixtures/toy_monte_carlo" \
  -o "$sweep" >"$work/gen.log" 2>&1 &&
  solved "$work/flat.json" --solver flat && solved "$work/baseline.json" --solver baseline &&
  "$flinq" report "$work/flat.json" "$work/baseline.json" "$fixtures/toy_solve/flat.json" \
    "$fixtures/toy_solve/baseline.json" -o "$solve" >>"$work/gen.log" 2>&1
if [ $? -ne 0 ] || [ ! -s "$sweep" ] || [ ! -s "$solve" ]; then
  fail "the pages are generated"
  cat "$work/gen.log"
  finish
fi
pass "the pages are generated"

# Self-contained: nothing is fetched, so the pages name no URL at all.
for page in "$sweep" "$solve"; do
  check "$(basename "$page"): no URL ('http', 'src=')" \
    bash -c "! grep -q -e 'http' -e 'src=' '$page'"
done

# ---- the browser ------------------------------------------------------------------------------
source "$here/chromium_lib.sh"

# extract FILE PERL_REGEX: prints every match (across lines), one per line.
extract() { perl -0777 -ne 'while (/'"$2"'/sg) { print "$&\n" }' "$1"; }
count() { extract "$1" "$2" | wc -l; }

for page in "$sweep" "$solve"; do
  name=$(basename "$page" .html)
  run_chromium "$work/$name.log" --dump-dom "file://$page#t=5" >"$work/$name.dom"
  check "$name: the script finished (data-flinq-ready)" grep -q 'data-flinq-ready="1"' "$work/$name.dom"
  check "$name: no error box" bash -c "! grep -q '<pre class=\"flinq-error' '$work/$name.dom'"
  console=$(console_lines "$work/$name.log" "$page")
  if [ -z "$console" ]; then pass "$name: no console messages"; else
    fail "$name: console messages:"
    echo "$console"
  fi
  # The events: slider, play, pause, clicks, checked against the data.
  inject "$page" "$work/$name.test.html" "$here/browser_checks.js"
  run_chromium "$work/$name.test.log" --dump-dom "file://$work/$name.test.html" >"$work/$name.test.dom"
  check "$name: the checks ran to their end" grep -q 'data-test-done="1"' "$work/$name.test.dom"
  results=$(perl -0777 -ne 'print $1 if /<pre id="flinq-test-results">(.*?)<\/pre>/s' "$work/$name.test.dom")
  while IFS= read -r line; do
    case "$line" in
      PASS:*) pass "$name: ${line#PASS: }" ;;
      FAIL:*) fail "$name: ${line#FAIL: }" ;;
    esac
  done <<<"$results"
  check "$name: the checks logged nothing to the console either" \
    test -z "$(console_lines "$work/$name.test.log" "$work/$name.test.html")"
done

# The console check catches an error: a copy of the page that logs one.
printf 'console.error("flinq test: a deliberate error");\n' >"$work/error.js"
inject "$sweep" "$work/error.html" "$work/error.js"
run_chromium "$work/error.log" --dump-dom "file://$work/error.html" >/dev/null
check "the console check sees a page's console.error" \
  bash -c "console_lines() { grep -h -E ':CONSOLE[:(]' \"\$1\" | grep -F \"\$2\" || true; };
           console_lines '$work/error.log' '$work/error.html' | grep -q 'a deliberate error'"

# ---- what the static DOM shows ----------------------------------------------------------------
section() {  # section FILE ID: the <section> of one game
  perl -0777 -ne 'print $1 if /(<section class="game[^"]*" id="'"$2"'".*?<\/section>)/s' "$1"
}
section "$work/sweep.dom" game-toy >"$work/toy.html"
section "$work/sweep.dom" game-toy-solo >"$work/solo.html"
section "$work/sweep.dom" game-toy-2 >"$work/mc.html"
check "sweep: three game sections" test "$(count "$work/sweep.dom" '<section class="game"')" -eq 3
check "sweep: lanes, axes x (m), y (m), player names" bash -c \
  "grep -q 'lane road' '$work/toy.html' && grep -q '>x (m)<' '$work/toy.html' &&
   grep -q 'class=\"marker-label halo\"[^>]*>car<' '$work/toy.html'"
check "sweep: 12 scatter points (8 successes, 4 failures)" bash -c \
  "[ \$(grep -o 'class=\"point success\"' '$work/toy.html' | wc -l) -eq 8 ] &&
   [ \$(grep -o 'class=\"point failure\"' '$work/toy.html' | wc -l) -eq 4 ]"
check "sweep: histograms with q* = 1.0 m and an n/a bar" bash -c \
  "grep -q 'q\\* = 1.0 m' '$work/toy.html' && grep -q 'class=\"bar na\"' '$work/toy.html'"
check "sweep: the references' convergence (flat has a log, baseline none)" bash -c \
  "[ \$(grep -o '<svg class=\"convergence-costs\"' '$work/toy.html' | wc -l) -eq 1 ] &&
   grep -q 'No per-iteration log' '$work/solo.html'"
check "sweep: one-solver game: one scatter, one histogram, 2 markers" bash -c \
  "[ \$(grep -o '<svg class=\"scatter\"' '$work/solo.html' | wc -l) -eq 1 ] &&
   [ \$(grep -o '<circle class=\"marker\"' '$work/solo.html' | wc -l) -eq 2 ]"
check "sweep: Monte Carlo histograms with p50/p90/p99 lines" bash -c \
  "[ \$(grep -o '<svg class=\"time-histogram\"' '$work/mc.html' | wc -l) -eq 2 ] &&
   [ \$(grep -o 'class=\"percentile\"' '$work/mc.html' | wc -l) -eq 6 ]"
check "sweep: escaped names are text, not markup" bash -c \
  "grep -q '&lt;b&gt;car&lt;/b&gt;' '$work/solo.html' && ! grep -q '<b>car</b>' '$work/solo.html'"
section "$work/solve.dom" game-intersection >"$work/intersection.html"
check "solve: two sections, the intersection's with its lanes, the toy's without" bash -c \
  "[ \$(grep -o '<section class=\"game solve\"' '$work/solve.dom' | wc -l) -eq 2 ] &&
   [ \$(grep -o 'Lanes not shown' '$work/solve.dom' | wc -l) -eq 1 ] &&
   ! grep -q 'Lanes not shown' '$work/intersection.html' && grep -q 'lane lane_car1' '$work/intersection.html'"
check "solve: the time label reads t = 0.5 s at #t=5 (dt 0.1)" grep -q 't = 0.5 s' "$work/intersection.html"

# ---- screenshots ------------------------------------------------------------------------------
shots="${FLINQ_REPORT_SCREENSHOTS:-$work/shots}"
mkdir -p "$shots"
for page in "$sweep#t=5&run=flat:0" "$solve#t=40"; do
  name=$(basename "${page%%#*}" .html)
  rm -f "$shots/$name.png"
  run_chromium "$work/shot.log" --screenshot="$shots/$name.png" --window-size=1400,3000 \
    "file://$page" >/dev/null
  check "screenshot $shots/$name.png is a non-empty PNG" bash -c \
    "[ -s '$shots/$name.png' ] && [ \"\$(head -c 8 '$shots/$name.png' | od -An -tx1 | tr -d ' \n')\" = 89504e470d0a1a0a ]"
done

finish
