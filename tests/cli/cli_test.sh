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
expect_exit 1 "a solve stopped by --max-iterations" "$flinq" solve two_unicycles --max-iterations 1
expect_output "max_iterations" "the summary says why it stopped"

expect_exit 1 "a solve stopped by --max-time-s" "$flinq" solve roundabout --max-time-s 1e-6 -o "$work/t.json"
expect_output "time_limit" "the summary says the budget ran out"
grep -q '"phase_times_s"' "$work/t.json" || { echo "FAIL: the result JSON lacks phase_times_s"; exit 1; }
expect_exit 2 "a non-positive --max-time-s" "$flinq" solve two_unicycles --max-time-s 0
expect_output "error: <bundled>/two_unicycles: --max-time-s: max_time_s must be positive" "the bad budget is named"

expect_exit 0 "a certified solve" "$flinq" solve two_unicycles --solver flat --certify -o "$work/c.json"
expect_output "certificate (certified)" "the summary states the certificate"
grep -q '"relative_nash_gap"' "$work/c.json" || { echo "FAIL: no certificate in the result file"; failures=$((failures + 1)); }
# The default stationarity test certifies whatever the step tolerance; the paper's test with a
# loose tolerance calls a point "converged" after one step, far from an equilibrium.
expect_exit 0 "the stationarity test certifies" "$flinq" solve two_unicycles --tolerance 1 --certify
expect_exit 1 "an uncertified solve" "$flinq" solve two_unicycles --paper-protocol --tolerance 1 --certify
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
"kind": "semiquadratic"|"kind": "magnet"|magnet
"name": "left"|"name": "right"|duplicate
"side": "below"|"side": "behind"|side
{|[|invalid JSON
"dims": ["py"]|"dims": ["altitude"]|altitude
CASES

# Monte Carlo over initial states: bad spreads and counts are refused, a small run writes its
# rows and percentiles, and the report shows them.
expect_exit 2 "a negative --perturb" "$flinq" sweep two_unicycles --perturb -1 -o "$work/mc"
expect_output "--perturb: must be a finite number >= 0" "the bad spread is named"
expect_exit 2 "a non-finite --perturb" "$flinq" sweep two_unicycles --perturb nan -o "$work/mc"
expect_exit 2 "--perturb with no samples" "$flinq" sweep two_unicycles --perturb 1 --samples 0
expect_output "--samples: must be at least 1" "the bad count is named"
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

# One vocabulary: every option of a scenario file's `solver` and `flat` sections is a flag of
# solve, sweep and mpc under the file's own name, and a given flag replaces the file's value.
expect_exit 2 "flinq alone" "$flinq"
[ -s "$work/out" ] && { echo "FAIL: flinq alone wrote to stdout"; failures=$((failures + 1)); }
grep -q "^Usage:" "$work/err" || { echo "FAIL: flinq alone printed no usage on stderr"; failures=$((failures + 1)); }
python3 -c '
import json, sys
schema = json.load(open(sys.argv[1]))["$defs"]
print(" ".join(k for k in list(schema["solver"]["properties"]) + list(schema["flat"]["properties"]) if k != "solver"))
' "$(dirname "$0")/../../scenarios/schema.json" >"$work/keys"
for command in solve sweep mpc; do
  "$flinq" "$command" --help >"$work/help"
  for key in $(cat "$work/keys"); do
    case "$command.$key" in sweep.eta0 | sweep.epsilon) continue ;; esac  # the sweep's are ranges
    grep -q -- "--${key//_/-} " "$work/help" ||
      { echo "FAIL: flinq $command has no flag for the file's $key"; failures=$((failures + 1)); }
  done
done
for old in --tol --max-iters --max-time --stationarity-tol --solvers; do
  expect_exit 2 "the old spelling $old" "$flinq" solve two_unicycles "$old" 1
done

json_check() {  # json_check DESCRIPTION EXPRESSION FILE...: a Python expression over f[0], f[1], …
  local what="$1" expression="$2"
  shift 2
  python3 -c '
import json, sys
f = [json.load(open(name)) for name in sys.argv[2:]]
sys.exit(0 if eval(sys.argv[1]) else 1)' "$expression" "$@" ||
    { echo "FAIL: $what: not $expression"; failures=$((failures + 1)); }
}
# The flags recorded in the result file's options reach the solver with their values.
expect_exit 1 "solver flags" "$flinq" solve two_unicycles --eta0 0.4 --epsilon 5 --tolerance 0.2 \
  --convergence-test trajectory_change --stationarity-tolerance 1e-3 --step-growth 1.5 \
  --stall-window 30 --stall-damping 2 --saddle-escapes 4 --control-regularization 0.5 \
  --adaptive-damping=false --convexify-steps --damp-overlong-steps=false --max-iterations 2 \
  --max-time-s 100 -o "$work/o.json"
json_check "the options written" 'f[0]["options"] == {"eta0": 0.4, "epsilon": 5, "tolerance": 0.2,
  "convergence_test": "trajectory_change", "stationarity_tolerance": 1e-3, "step_growth": 1.5,
  "stall_window": 30, "stall_damping": 2, "saddle_escapes": 4, "control_regularization": 0.5,
  "adaptive_damping": False, "convexify_steps": True, "damp_overlong_steps": False,
  "max_iterations": 2, "max_time_s": 100} and f[0]["status"] == "max_iterations"' "$work/o.json"
# A flag is for both solvers: it replaces the roundabout's flat.solver epsilon too.
"$flinq" solve roundabout --epsilon 7 --max-iterations 1 -o "$work/e.json" >/dev/null
json_check "--epsilon over flat.solver.epsilon" 'f[0]["options"]["epsilon"] == 7 and f[0]["solver"] == "flat"' "$work/e.json"
json_check "the game's own options differ" 'f[0]["options"]["tolerance"] != 0.2' "$work/r.json"
# The others by what they change: a backtrack shrinks the step by --step-decay, one backtrack
# allowed fails the line search, a stall test that asks for a factor of 100 stops the solve
# undamped and unescaped, escaped (a restart from the certificate's deviation) or damped not.
expect_exit 0 "--step-decay" "$flinq" solve two_unicycles --epsilon 0.5 --step-decay 0.3 -o "$work/d.json"
json_check "--step-decay shrinks the step" 'f[0]["log"][1]["backtracks"] >= 1 and abs(f[0]["log"][1]["step"]
  - f[0]["options"]["eta0"] * 0.3 ** f[0]["log"][1]["backtracks"]) < 1e-12' "$work/d.json"
expect_exit 1 "--max-backtracks" "$flinq" solve two_unicycles --epsilon 0.3 --max-backtracks 1
expect_output "line_search_failed" "one backtrack is not enough"
expect_exit 1 "--stall-decrease" "$flinq" solve two_unicycles --stall-window 2 --stall-decrease 0.01 \
  --stall-damping 0 --saddle-escapes 0
expect_output "stalled" "the stall test stops the solve"
expect_exit 0 "--saddle-escapes" "$flinq" solve two_unicycles --stall-window 2 --stall-decrease 0.01 \
  --stall-damping 0
expect_output "from a stall" "a restart escapes the stall"
expect_exit 0 "--stall-damping" "$flinq" solve two_unicycles --stall-window 2 --stall-decrease 0.01 \
  -o "$work/sd.json"
json_check "a stall raises the damping" 'max(e["damping"] for e in f[0]["log"]) == 0.1' "$work/sd.json"
expect_exit 0 "--control-regularization" "$flinq" solve two_unicycles --control-regularization 100 -o "$work/g.json"
json_check "damped steps take more iterations" 'f[0]["iterations"] > 2 * f[1]["iterations"]' "$work/g.json" "$work/r.json"
for flags in "" "--trust-region-dims positions"; do
  "$flinq" solve two_unicycles --epsilon 0.5 --max-iterations 8 $flags -o "$work/tr${flags:+p}.json" >/dev/null
done
json_check "--trust-region-dims positions measures less" \
  '[r["backtracks"] for r in f[0]["log"]] != [r["backtracks"] for r in f[1]["log"]]' "$work/tr.json" "$work/trp.json"
# --trust-region-in-x: the positions are the same in x and xi, so only a trust region on the
# other dims can tell; the roundabout's cars (headings, steering, speeds, accelerations in x)
# with --trust-region-dims all take another path (undamped: the damping of overlong steps,
# which fires here, takes both onto one path).
for flags in "" "--trust-region-in-x"; do
  "$flinq" solve roundabout --solver flat --epsilon 10 --trust-region-dims all $flags \
    --damp-overlong-steps=false -o "$work/tx${flags:+x}.json" >/dev/null
done
json_check "--trust-region-in-x measures the trust region in x" \
  '[r["backtracks"] for r in f[0]["log"]] != [r["backtracks"] for r in f[1]["log"]]' "$work/tx.json" "$work/txx.json"
for flags in "--drop-control-state-terms" "--drop-control-state-terms=false"; do
  "$flinq" solve two_unicycles $flags -o "$work/drop${flags#*=}.json" >/dev/null
done
json_check "--drop-control-state-terms changes the flat game, =false does not" \
  '([p["cost"] for p in f[0]["players"]] != [p["cost"] for p in f[2]["players"]] ==
    [p["cost"] for p in f[1]["players"]])' "$work/drop--drop-control-state-terms.json" "$work/dropfalse.json" "$work/r.json"
# --formulation transform: the flat solver solves the game of `costs` (its own cost is J_i),
# the file's flat_costs dropped; without it, the overtaking's flat_costs are another game.
for flags in "" "--formulation transform"; do
  "$flinq" solve overtaking --max-iterations 3 $flags -o "$work/ov${flags:+t}.json" >/dev/null
done
same_costs='all(abs(p["cost"] - p["flat_game_cost"]) <= 1e-9 * abs(p["cost"]) for p in f[0]["players"])'
json_check "--formulation transform: the flat game's own cost is J_i" "$same_costs" "$work/ovt.json"
json_check "the overtaking's flat_costs: another game" "not $same_costs" "$work/ov.json"
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); [p.pop("flat_costs") for p in d["players"]]
d["flat"]["formulation"]="transform"; json.dump(d,open(sys.argv[2],"w"))' "$(dirname "$0")/../../scenarios/overtaking.json" "$work/ot.json"
"$flinq" solve "$work/ot.json" --max-iterations 3 -o "$work/ovf.json" >/dev/null
json_check "--formulation transform is the file edited to the transform" \
  'f[0]["log"] and [p["flat_states"] for p in f[0]["players"]] == [p["flat_states"] for p in f[1]["players"]]' "$work/ovt.json" "$work/ovf.json"
expect_exit 0 "sweep --formulation transform" "$flinq" sweep overtaking --formulation transform \
  --solver flat --samples 1 --jobs 1 -o "$work/swt"
json_check "sweep --formulation transform: the reference's own cost is J_i" "$same_costs" "$work/swt/reference_flat.json"
[ -e "$work/swt/reference_baseline.json" ] && { echo "FAIL: sweep --solver flat ran the baseline"; failures=$((failures + 1)); }
expect_exit 0 "sweep --perturb --tolerance" "$flinq" sweep two_unicycles --perturb 0.5 --samples 1 \
  --solver baseline --tolerance 0.3 -o "$work/mct"
json_check "the Monte Carlo runs use --tolerance" \
  'f[0]["solvers"]["baseline"]["nominal"]["tolerance"] == 0.3 and list(f[0]["solvers"]) == ["baseline"]' "$work/mct/monte_carlo.json"
expect_exit 0 "mpc --max-iterations" "$flinq" mpc two_unicycles --duration 0.3 --max-iterations 2 -o "$work/m.json"
expect_output "plans, the first included: 1 converged, 2 not_converged (2 max_iterations)" \
  "the summary counts the plans that did not converge"
json_check "every replan stops at --max-iterations" \
  'all(r["iterations"] <= 2 for r in f[0]["runs"][0]["replans"]) and f[0]["runs"][0]["replans"][0]["solve_status"] == "max_iterations"' "$work/m.json"

# A bad value is refused with exit code 2, on lines that start with "error: " and name the flag.
while IFS='|' read -r command value needle; do
  # shellcheck disable=SC2086  # the value is words
  expect_exit 2 "$command $value" "$flinq" $command two_unicycles $value
  expect_output "$needle" "$command $value"
  if grep -v -q "^error: " "$work/err"; then
    echo "FAIL: $command $value: a line without the prefix"; cat "$work/err"; failures=$((failures + 1))
  fi
done <<'CASES'
solve|--tolerance -1|--tolerance: convergence_tolerance must be positive
solve|--tolerance abc|--tolerance: must be a number, got "abc"
solve|--max-iterations 3.5|--max-iterations: must be an integer, got 3.5
solve|--max-iterations 0|--max-iterations: max_iterations must be at least 1
solve|--eta0 2 --epsilon 0|--epsilon: trust_region (epsilon) must be positive
solve|--formulation fast|--formulation: must be one of "transform", "direct"
solve|--formulation direct|--formulation "direct" needs flat costs
solve|--trust-region-dims some|--trust-region-dims: must be one of "all", "positions"
solve|--convergence-test never|--convergence-test: must be one of
solve|--stationarity-tolerance 0|--stationarity-tolerance: stationarity_tolerance must be positive
solve|--step-growth 0.5|--step-growth: step_growth must be finite and >= 1
solve|--stall-window -1|--stall-window: stall_window must be >= 0
solve|--stall-decrease 1|--stall-decrease: stall_decrease must lie in (0, 1)
solve|--stall-damping 9|--stall-damping: stall_damping must lie in
solve|--saddle-escapes 11|--saddle-escapes: saddle_escapes must lie in
solve|--max-backtracks -1|--max-backtracks: max_backtracks must be >= 0
solve|--step-decay 0|--step-decay: step_decay must lie in (0, 1)
solve|--control-regularization -1|--control-regularization: control_regularization must be non-negative
solve|--solver fast|--solver: must be baseline or flat, got "fast"
solve|--certify --certify-time 0|--certify-time: must be a positive number
solve|--samples 3|not expected
sweep|--solver baseline,fast|--solver: must be baseline or flat, got "fast"
sweep|--solver flat,flat|--solver: names flat twice
sweep|--eta0 0.1|--eta0: must be LO:HI
sweep|--shard 1|--shard: must be I/N
sweep|--tolerance 0|--tolerance: convergence_tolerance must be positive
sweep|--samples abc|--samples
sweep|--metric nearest|--metric: must be one of "time_aligned", "path", got "nearest"
mpc|--horizon fixed|--horizon: must be one of "receding", "shrinking"
mpc|--max-iterations -2|--max-iterations: max_iterations must be at least 1
mpc|--budget-ms 0|--budget-ms: must be a positive number
mpc|--solver fast|--solver: must be baseline or flat
CASES
expect_exit 2 "reproduce --samples 0" "$flinq" reproduce --samples 0 -o "$work/rp"
expect_output "^error: --samples: must be at least 1" "the bad count is named"
[ -e "$work/rp" ] && { echo "FAIL: reproduce wrote before it checked its flags"; failures=$((failures + 1)); }
expect_exit 2 "a game that does not exist" "$flinq" solve nosuchgame
expect_output "^error: nosuchgame: no such file, and not a bundled game" "the missing game is named"

echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
