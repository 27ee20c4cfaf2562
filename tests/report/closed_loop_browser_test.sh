#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Checks the closed-loop report in headless Chromium: a page of a real `flinq mpc -o` run of the
# intersection (two runs, the first with every plan recorded). closed_loop_checks.js, injected
# into a test copy and run after the page's own script in the same load, drives the time slider
# (input events), the run selector and play/pause, and checks the drawn paths, plans, histogram
# and timelines against the data; the load logs nothing to the console; a screenshot is taken.
#
# Usage: closed_loop_browser_test.sh FLINQ_BINARY
# Environment: FLINQ_REPORT_SCREENSHOTS=DIR keeps the screenshot there; CHROMIUM=PATH picks the
#   browser. Without Chromium: fails when CI=true, else skipped (exit 77).
# Console messages: see report_browser_test.sh; every console line of the page is an error.
set -u
flinq="${1:?usage: closed_loop_browser_test.sh FLINQ_BINARY}"
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $1"; }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; }
check() { local what="$1"; shift; if "$@"; then pass "$what"; else fail "$what"; fi; }
finish() { echo "$passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }

browser="${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
if [ -z "$browser" ] || [ ! -x "$browser" ]; then
  if [ "${CI:-}" = "true" ]; then fail "chromium is not installed, and CI=true"; finish; fi
  echo "SKIP: chromium is not installed (apt-get install chromium)"
  exit 77
fi

page="$work/loop.html"
"$flinq" mpc intersection --replan-every 5 --budget-ms 20 --runs 2 --perturb 0.3 --seed 1 \
  -o "$work/loop.json" >"$work/gen.log" 2>&1 &&
  "$flinq" report "$work/loop.json" -o "$page" >>"$work/gen.log" 2>&1
if [ $? -ne 0 ] || [ ! -s "$page" ]; then fail "the page is generated"; cat "$work/gen.log"; finish; fi
pass "the page is generated"
check "no URL ('http', 'src=') in the page" bash -c "! grep -q -e 'http' -e 'src=' '$page'"

source "$here/chromium_lib.sh"

inject "$page" "$work/test.html" "$here/closed_loop_checks.js"
run_chromium "$work/test.log" --dump-dom "file://$work/test.html" >"$work/test.dom"
check "the checks ran to their end" grep -q 'data-test-done="1"' "$work/test.dom"
check "the page's script finished (data-flinq-ready)" grep -q 'data-flinq-ready="1"' "$work/test.dom"
check "no error box" bash -c "! grep -q '<pre class=\"flinq-error' '$work/test.dom'"
check "one closed-loop section with lanes" bash -c \
  "[ \$(grep -o '<section class=\"game closed-loop\"' '$work/test.dom' | wc -l) -eq 1 ] &&
   grep -q 'lane lane_car1' '$work/test.dom' && ! grep -q 'Lanes not shown' '$work/test.dom'"
while IFS= read -r line; do
  case "$line" in
    PASS:*) pass "${line#PASS: }" ;;
    FAIL:*) fail "${line#FAIL: }" ;;
  esac
done <<<"$(perl -0777 -ne 'print $1 if /<pre id="flinq-test-results">(.*?)<\/pre>/s' "$work/test.dom")"
console=$(console_lines "$work/test.log" "$work/test.html")
if [ -z "$console" ]; then pass "no console messages"; else fail "console messages:"; echo "$console"; fi

shots="${FLINQ_REPORT_SCREENSHOTS:-$work/shots}"
mkdir -p "$shots"
rm -f "$shots/closed_loop.png"
run_chromium "$work/shot.log" --screenshot="$shots/closed_loop.png" --window-size=1300,1900 \
  "file://$page#t=42" >/dev/null
check "screenshot $shots/closed_loop.png is a non-empty PNG" bash -c \
  "[ -s '$shots/closed_loop.png' ] && [ \"\$(head -c 8 '$shots/closed_loop.png' | od -An -tx1 | tr -d ' \n')\" = 89504e470d0a1a0a ]"
finish
