#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Renders the report of the fixture sweeps (one with Monte Carlo runs only) and checks it in
# headless Chromium: the script draws the SVG plots, logs nothing to the console, the time slider moves the players, and a
# screenshot is taken.
#
# Usage: report_browser_test.sh [FLINQ_BINARY]
#   With FLINQ_BINARY, the page is made by `FLINQ_BINARY report DIR... -o report.html`.
#   Without it (standalone), a small driver of src/report/html_report.cpp is compiled with g++.
# Environment: FLINQ_REPORT_SCREENSHOT=PATH keeps the screenshot there (default: a temp dir,
#   removed on exit); CHROMIUM=PATH picks the browser.
#
# Console errors: Chromium run with --enable-logging=stderr writes each console message of the
# page as a line `...:INFO:CONSOLE:<line>] "<message>", source: file://...`. The page itself
# logs nothing, so every such line from the report counts as an error (console.error carries
# no level marker there; uncaught exceptions read "Uncaught ...").
set -u
flinq="${1:-}"
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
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
  echo "SKIP: chromium is not installed (apt-get install chromium); the report is not checked"
  echo "0 passed, 0 failed, 1 skipped"
  exit 0
fi

# ---- the page ---------------------------------------------------------------------------------
html="$work/report.html"
if [ -n "$flinq" ]; then
  "$flinq" report "$fixtures/toy" "$fixtures/toy_baseline_only" "$fixtures/toy_monte_carlo" \
    -o "$html" >"$work/gen.log" 2>&1
else
  cat >"$work/driver.cpp" <<'EOF'
#include <iostream>
#include "flinq/core/check.hpp"
#include "flinq/report/html_report.hpp"
int main(int argc, char** argv) {
  std::vector<std::string> dirs(argv + 2, argv + argc);
  try {
    flinq::WriteHtmlReport(dirs, argv[1]);
  } catch (const flinq::InvalidArgument& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
EOF
  g++ -std=c++17 -O1 -I "$root/include" "$root/src/report/html_report.cpp" "$work/driver.cpp" \
      -o "$work/driver" >"$work/gen.log" 2>&1 &&
    "$work/driver" "$html" "$fixtures/toy" "$fixtures/toy_baseline_only" \
      "$fixtures/toy_monte_carlo" >>"$work/gen.log" 2>&1
fi
if [ $? -ne 0 ] || [ ! -s "$html" ]; then
  fail "the report is generated"
  cat "$work/gen.log"
  finish
fi
pass "the report is generated"

# Self-contained: nothing is fetched, so the page names no URL at all.
check "the page references no URL (no 'http', no 'src=')" \
  bash -c "! grep -q -e 'http' -e 'src=' '$html'"

# ---- the browser ------------------------------------------------------------------------------
run_chromium() {  # run_chromium LOG ARGS... URL: headless, offline, fresh profile
  local log="$1"
  shift
  timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-extensions --host-resolver-rules="MAP * ~NOTFOUND" \
    --user-data-dir="$(mktemp -d "$work/profile.XXXX")" \
    --enable-logging=stderr --v=0 --virtual-time-budget=2000 "$@" 2>"$log"
}

url="file://$html"
run_chromium "$work/t0.log" --dump-dom "$url#t=0" >"$work/t0.html"
run_chromium "$work/t5.log" --dump-dom "$url#t=5&run=flat:1" >"$work/t5.html"

# extract FILE PERL_REGEX: prints every match (across lines), one per line.
extract() { perl -0777 -ne 'while (/'"$2"'/sg) { print "$&\n" }' "$1"; }
count() { extract "$1" "$2" | wc -l; }
section() {  # section FILE ID: the <section> of one game
  perl -0777 -ne 'print $1 if /(<section class="game" id="'"$2"'".*?<\/section>)/s' "$1"
}
section "$work/t0.html" game-toy >"$work/toy0.html"
section "$work/t5.html" game-toy >"$work/toy5.html"
section "$work/t0.html" game-toy-solo >"$work/solo0.html"

# (a) the script ran to its end and drew the plots.
check "the script finished (data-flinq-ready)" grep -q 'data-flinq-ready="1"' "$work/t0.html"
check "no error box on the page" bash -c "! grep -q '<pre class=\"flinq-error' '$work/t0.html'"
check "three game sections" test "$(count "$work/t0.html" '<section class="game"')" -eq 3
extract "$work/toy0.html" '<svg class="topdown".*?<\/svg>' >"$work/topdown.svg"
check "top-down view: a marker circle for each player and solver (4)" \
  test "$(count "$work/topdown.svg" '<circle class="marker"')" -eq 4
check "top-down view: reference paths of both solvers (4)" \
  test "$(count "$work/topdown.svg" '<path [^>]*class="reference"')" -eq 4
check "top-down view: lanes drawn" grep -q 'lane road' "$work/topdown.svg"
check "top-down view: axes labelled x (m), y (m)" \
  bash -c "grep -q '>x (m)<' '$work/topdown.svg' && grep -q '>y (m)<' '$work/topdown.svg'"
check "top-down view: player names beside the markers" \
  bash -c "grep -q 'class=\"marker-label halo\"[^>]*>car<' '$work/topdown.svg'"
extract "$work/toy0.html" '<svg class="scatter".*?<\/svg>' >"$work/scatter.svg"
check "scatter: two plots" test "$(count "$work/scatter.svg" '<svg class="scatter"')" -eq 2
check "scatter: 12 points (8 successes, 4 failures)" bash -c \
  "[ \$(grep -o 'class=\"point success\"' '$work/scatter.svg' | wc -l) -eq 8 ] &&
   [ \$(grep -o 'class=\"point failure\"' '$work/scatter.svg' | wc -l) -eq 4 ]"
check "scatter: axis labels and colour bar" bash -c \
  "grep -q 'initial step size η0' '$work/scatter.svg' && grep -q 'trust region ε (m)' \
   '$work/scatter.svg' && grep -q '>q (m)<' '$work/scatter.svg'"
extract "$work/toy0.html" '<svg class="histogram".*?<\/svg>' >"$work/hist.svg"
check "histograms: two plots with bars" bash -c \
  "[ \$(grep -o '<svg class=\"histogram\"' '$work/hist.svg' | wc -l) -eq 2 ] &&
   [ \$(grep -o 'class=\"bar' '$work/hist.svg' | wc -l) -ge 4 ]"
check "histograms: q* line labelled 'q* = 1.0 m' and an n/a bar" bash -c \
  "grep -q 'q\\* = 1.0 m' '$work/hist.svg' && grep -q 'class=\"bar na\"' '$work/hist.svg'"
check "time label reads t = 0.0 s" grep -q 't = 0.0 s' "$work/toy0.html"
check "one-solver game: one scatter, one histogram, 2 markers" bash -c \
  "[ \$(grep -o '<svg class=\"scatter\"' '$work/solo0.html' | wc -l) -eq 1 ] &&
   [ \$(grep -o '<svg class=\"histogram\"' '$work/solo0.html' | wc -l) -eq 1 ] &&
   [ \$(grep -o '<circle class=\"marker\"' '$work/solo0.html' | wc -l) -eq 2 ]"
section "$work/t0.html" game-toy-2 >"$work/mc0.html"
check "Monte Carlo section: two solve-time histograms with bars and p50/p90/p99 lines" bash -c \
  "[ \$(grep -o '<svg class=\"time-histogram\"' '$work/mc0.html' | wc -l) -eq 2 ] &&
   [ \$(grep -o 'class=\"bar\"' '$work/mc0.html' | wc -l) -ge 6 ] &&
   [ \$(grep -o 'class=\"percentile\"' '$work/mc0.html' | wc -l) -eq 6 ]"
check "escaped names are shown as text, not markup" bash -c \
  "grep -q '&lt;b&gt;car&lt;/b&gt;' '$work/solo0.html' && ! grep -q '<b>car</b>' '$work/solo0.html'"

# (b) nothing on the console.
console=$(grep -h -E ':CONSOLE[:(]' "$work/t0.log" "$work/t5.log" | grep -F "$html" || true)
if [ -z "$console" ]; then
  pass "no console messages (errors, uncaught exceptions)"
else
  fail "console messages from the page:"
  echo "$console"
fi

# (c) #t=5 moves the markers; #run=flat:1 overlays that run.
first_marker() { extract "$1" '<circle class="marker"[^>]*>' | head -n 1 |
  sed -E 's/.* cx="([^"]*)" cy="([^"]*)".*/\1 \2/'; }
at0=$(first_marker "$work/toy0.html")
at5=$(first_marker "$work/toy5.html")
if [ -n "$at0" ] && [ -n "$at5" ] && [ "$at0" != "$at5" ]; then
  pass "the first marker moved from ($at0) at step 0 to ($at5) at step 5"
else
  fail "the first marker did not move: '$at0' at step 0, '$at5' at step 5"
fi
check "time label reads t = 2.5 s at step 5" grep -q 't = 2.5 s' "$work/toy5.html"
check "#run=flat:1 overlays the run (2 squares) and describes it" bash -c \
  "[ \$(grep -o 'class=\"run-marker\"' '$work/toy5.html' | wc -l) -eq 2 ] &&
   grep -q 'flat run 1: η0 = 0.18' '$work/toy5.html'"

# (d) a screenshot.
shot="${FLINQ_REPORT_SCREENSHOT:-$work/report.png}"
mkdir -p "$(dirname "$shot")"
rm -f "$shot"
run_chromium "$work/shot.log" --screenshot="$shot" --window-size=1280,2400 \
  "$url#t=5&run=baseline:3" >/dev/null
check "screenshot $shot is a non-empty PNG" bash -c \
  "[ -s '$shot' ] && [ \"\$(head -c 8 '$shot' | od -An -tx1 | tr -d ' \n')\" = 89504e470d0a1a0a ]"

finish
