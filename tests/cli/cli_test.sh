#!/usr/bin/env bash
# End-to-end checks of the flinq tool: exit codes 0/1/2, help, list, and result files.
set -u
flinq="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

expect_exit() {  # expect_exit CODE DESCRIPTION COMMAND...
  local want="$1" what="$2"
  shift 2
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: $what: exit $got, expected $want"; cat "$work/out" "$work/err"
    failures=$((failures + 1))
  fi
}
expect_output() {  # expect_output PATTERN DESCRIPTION: the last command's stdout+stderr
  if ! grep -q -- "$1" "$work/out" "$work/err"; then
    echo "FAIL: $2: no '$1' in the output"; cat "$work/out" "$work/err"
    failures=$((failures + 1))
  fi
}

expect_exit 0 "--help" "$flinq" --help
expect_output "solve" "--help lists the commands"
expect_exit 0 "--version" "$flinq" --version
expect_output "flinq 0." "--version"
expect_exit 0 "list" "$flinq" list
expect_output "intersection" "list names the paper's games"
expect_exit 0 "solve --help" "$flinq" solve --help
expect_output "--eta0" "solve --help documents its options"

expect_exit 0 "a converged solve" "$flinq" solve two_unicycles --solver flat -o "$work/r.json"
expect_output "converged" "the summary states the status"
[ -s "$work/r.json" ] || { echo "FAIL: no result file"; failures=$((failures + 1)); }
expect_exit 1 "a solve stopped by --max-iters" "$flinq" solve two_unicycles --max-iters 1
expect_output "max_iterations" "the summary says why it stopped"

expect_exit 1 "a solve stopped by --max-time" "$flinq" solve roundabout --max-time 1e-6 -o "$work/t.json"
expect_output "time_limit" "the summary says the budget ran out"
grep -q '"phase_times_s"' "$work/t.json" || { echo "FAIL: the result JSON lacks phase_times_s"; exit 1; }
expect_exit 2 "a non-positive --max-time" "$flinq" solve two_unicycles --max-time 0
expect_output "max_time_s" "the bad budget is named"

expect_exit 0 "a certified solve" "$flinq" solve two_unicycles --solver flat --certify -o "$work/c.json"
expect_output "certificate (certified)" "the summary states the certificate"
grep -q '"relative_nash_gap"' "$work/c.json" || { echo "FAIL: no certificate in the result file"; failures=$((failures + 1)); }
# The default stationarity test certifies whatever the step tolerance; the paper's test with a
# loose tolerance calls a point "converged" after one step, far from an equilibrium.
expect_exit 0 "the stationarity test certifies" "$flinq" solve two_unicycles --tol 1 --certify
expect_exit 1 "an uncertified solve" "$flinq" solve two_unicycles --paper-protocol --tol 1 --certify
expect_output "converged after" "the paper's test calls it converged"
expect_output "not certified" "the failed certificate is explained"
expect_output "could lower its cost" "the failed certificate names the gain"

expect_exit 2 "a missing file" "$flinq" solve "$work/none.json"
expect_output "no such file" "a missing file is named"
expect_exit 2 "an unknown solver" "$flinq" solve two_unicycles --solver fast
expect_exit 2 "eta0 out of range" "$flinq" solve two_unicycles --eta0 3
expect_output "eta0" "the bad option is named"
expect_exit 2 "an unknown option" "$flinq" solve two_unicycles --speed 3

# Malformed scenario files: each is refused with exit code 2 and a message, never a crash.
base=$(cat "$(dirname "$0")/../../scenarios/two_unicycles.json")
i=0
while IFS='|' read -r from to needle; do
  i=$((i + 1))
  bad=${base/"$from"/"$to"}
  if [ "$bad" = "$base" ]; then
    echo "FAIL: malformed file $i: '$from' is not in the base file"; failures=$((failures + 1))
  fi
  printf '%s' "$bad" >"$work/bad$i.json"
  expect_exit 2 "malformed file $i ($needle)" "$flinq" solve "$work/bad$i.json"
  expect_output "$needle" "malformed file $i"
done <<'CASES'
"dt": 0.1|"dt": -0.1|dt
"dt": 0.1|"dt": "fast"|dt
"horizon": 50|"horizon": 0|horizon
"model": "Unicycle4D"|"model": "Boat"|model
"weight": 10|"weight": -10|weight
"weight": 10|"wieght": 10|wieght
"other": "right"|"other": "nobody"|nobody
"kind": "goal"|"kind": "magnet"|magnet
"name": "left"|"name": "right"|duplicate
"position": [10, 0]|"position": [10]|position
{|[|invalid JSON
"dims": ["py"]|"dims": ["altitude"]|altitude
CASES

# Monte Carlo over initial states: bad spreads and counts are refused, a small run writes its
# rows and percentiles, and the report shows them.
expect_exit 2 "a negative --perturb" "$flinq" sweep two_unicycles --perturb -1 -o "$work/mc"
expect_output "--perturb must be a finite number >= 0" "the bad spread is named"
expect_exit 2 "a non-finite --perturb" "$flinq" sweep two_unicycles --perturb nan -o "$work/mc"
expect_exit 2 "--perturb with no samples" "$flinq" sweep two_unicycles --perturb 1 --samples 0
expect_output "--samples must be at least 1" "the bad count is named"
expect_exit 2 "--perturb with --eta0" "$flinq" sweep two_unicycles --perturb 1 --eta0 0.1:0.2
expect_exit 0 "a Monte Carlo run" "$flinq" sweep two_unicycles --perturb 0.5 --samples 3 \
  --jobs 2 -o "$work/mc"
expect_output "p50" "the summary gives the solve-time percentiles"
rows=$(wc -l <"$work/mc/monte_carlo.csv")
[ "$rows" -eq 7 ] || { echo "FAIL: monte_carlo.csv has $rows lines, not 1 + 3 x 2"; failures=$((failures + 1)); }
expect_exit 0 "a report of Monte Carlo runs" "$flinq" report "$work/mc" -o "$work/mc.html"
grep -q "Robustness over initial states" "$work/mc.html" ||
  { echo "FAIL: the report has no Monte Carlo section"; failures=$((failures + 1)); }

# Result files against schemas/result.schema.json (JSON Schema 2020-12, python3-jsonschema).
schema="$(dirname "$0")/../../schemas/result.schema.json"
expect_valid() {  # expect_valid FILE DESCRIPTION [invalid]: validates, or expects a rejection
  python3 - "$schema" "$1" >"$work/validation" 2>&1 <<'PY'
import json, sys
import jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
errors = list(jsonschema.Draft202012Validator(schema).iter_errors(json.load(open(sys.argv[2]))))
for e in errors[:5]:
    print("/".join(map(str, e.absolute_path)) + ": " + e.message[:300])
sys.exit(1 if errors else 0)
PY
  local got=$?
  if [ "${3:-}" = invalid ]; then
    [ "$got" -eq 1 ] || { echo "FAIL: $2: the schema accepted it (exit $got)"; cat "$work/validation"; failures=$((failures + 1)); }
  elif [ "$got" -ne 0 ]; then
    echo "FAIL: $2 does not match the schema"; cat "$work/validation"; failures=$((failures + 1))
  fi
}
expect_valid "$work/r.json" "a flat result file"
expect_valid "$work/c.json" "a flat result file with a certificate"
expect_valid "$work/t.json" "a result file stopped by the time limit"
expect_exit 0 "a baseline solve" "$flinq" solve overtaking --solver baseline --certify -o "$work/b.json"
expect_output "lane deviation" "the summary gives the lane deviation"
expect_valid "$work/b.json" "a baseline result file with a certificate"
expect_exit 0 "a flat intersection" "$flinq" solve intersection --solver flat -o "$work/i.json"
expect_output "flat game's own cost" "the flat game's own cost is labelled"
expect_valid "$work/i.json" "a flat intersection result file"
# The schema has teeth: a file missing a required field, or with a misspelt one, is refused.
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); del d["players"][0]["cost"]; json.dump(d,open(sys.argv[2],"w"))' "$work/b.json" "$work/bad1.json"
expect_valid "$work/bad1.json" "a result file without a player's cost" invalid
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d["certificate"]["status"]="maybe"; json.dump(d,open(sys.argv[2],"w"))' "$work/b.json" "$work/bad2.json"
expect_valid "$work/bad2.json" "a result file with an unknown certificate status" invalid

# -o - writes the JSON alone to stdout and the summary to stderr.
expect_exit 0 "-o -" "$flinq" solve two_unicycles --solver baseline -o -
cp "$work/out" "$work/stdout.json"
expect_valid "$work/stdout.json" "the result written to stdout"
grep -q "converged after" "$work/err" || { echo "FAIL: -o -: the summary is not on stderr"; failures=$((failures + 1)); }
# An unwritable -o fails at once, before the solve, with the reason.
expect_exit 2 "an unwritable -o" "$flinq" solve roundabout -o "$work/no/such/dir/r.json"
expect_output "No such file or directory" "the reason the file cannot be written"
if grep -q "iterations in" "$work/out" "$work/err"; then
  echo "FAIL: an unwritable -o was found only after the solve"; failures=$((failures + 1))
fi
# A certificate whose budget runs out is inconclusive: exit 4, said so, and in the file.
expect_exit 4 "an exhausted --certify-time" "$flinq" solve two_unicycles --certify --certify-time 1e-9 -o "$work/inc.json"
expect_output "certificate (INCONCLUSIVE)" "the summary says inconclusive"
expect_output "raise --certify-time" "stderr says what to do"
expect_valid "$work/inc.json" "an inconclusive certificate's result file"
grep -q '"status": "inconclusive"' "$work/inc.json" || { echo "FAIL: inconclusive not in the result file"; failures=$((failures + 1)); }
expect_exit 2 "a zero --certify-time" "$flinq" solve two_unicycles --certify --certify-time 0
expect_output "certify-time" "the bad budget is named"

echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
