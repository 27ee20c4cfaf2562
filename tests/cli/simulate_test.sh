#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# `flinq simulate` end to end: a solve's result re-executed (σ = 0 reproduces the saved
# trajectory), perturbed runs, the output against schemas/simulation.schema.json (which refuses
# a broken file), and bad input refused with exit 2 and the field named.
set -u
flinq="${1:?usage: simulate_test.sh FLINQ_BINARY}"
schema="$(dirname "$0")/../../schemas/simulation.schema.json"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
pass() { passed=$((passed + 1)); }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; cat "$work/out" "$work/err" 2>/dev/null; }
expect() {  # expect CODE PATTERN DESCRIPTION COMMAND...: exit code and a pattern in the output
  local want="$1" pattern="$2" what="$3"
  shift 3
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [ "$got" -ne "$want" ]; then fail "$what: exit $got, expected $want"; return; fi
  if ! grep -q -- "$pattern" "$work/out" "$work/err"; then fail "$what: no '$pattern'"; return; fi
  pass
}
"$flinq" solve two_unicycles --solver baseline -o "$work/baseline.json" >/dev/null
"$flinq" solve two_unicycles --solver flat -o "$work/flat.json" >/dev/null
expect 0 "re-execution of the saved strategies" "the σ = 0 run" \
  "$flinq" simulate "$work/baseline.json" -o "$work/sim0.json"
expect 0 "(mean over runs) *feedback *open loop" "perturbed runs of the flat solve" \
  "$flinq" simulate "$work/flat.json" --perturb 0.5 --disturbance 0.1 --runs 3 --seed 2 -o "$work/sim.json"
expect 0 "\"format\": \"flinq-simulation\"" "-o - writes the JSON to stdout" \
  "$flinq" simulate "$work/baseline.json" -o -

# Bad input: exit 2, the field named.
expect 2 "error: .*none.json" "a missing file" "$flinq" simulate "$work/none.json"
expect 2 "error: .*format: expected \"flinq-result\"" "not a solve result" \
  "$flinq" simulate "$work/sim.json"
python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
d["players"][0]["strategy"]["alpha"][2].append(1.0)
json.dump(d, open(sys.argv[2], "w"))
' "$work/baseline.json" "$work/dims.json"
expect 2 "error: .*players\[0\].strategy.alpha\[2\]: expected 2 numbers, got 3" "wrong dims" \
  "$flinq" simulate "$work/dims.json"
expect 2 "error: --perturb: must be a finite number >= 0, got -1" "a negative --perturb" \
  "$flinq" simulate "$work/baseline.json" --perturb -1
expect 2 "error: --disturbance: must be" "a negative --disturbance" \
  "$flinq" simulate "$work/baseline.json" --disturbance -0.5
expect 2 "error: --runs: must be >= 1, got 0" "--runs 0" \
  "$flinq" simulate "$work/baseline.json" --runs 0
expect 2 "error: .*scenario: \"two_unicycles\"" "--game of another game" \
  "$flinq" simulate "$work/baseline.json" --game overtaking

# The files' contents, in one Python (importing jsonschema is slow): σ = 0, no noise gives the
# saved trajectory and costs for both policies; both files match the schema, which refuses a
# broken copy.
python3 - "$schema" "$work" >"$work/out" 2>"$work/err" <<'PY'
import json, sys
import jsonschema
schema, work = json.load(open(sys.argv[1])), sys.argv[2]
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
def check(ok, what):
    print(("PASS: " if ok else "FAIL: ") + what)
result, sim0 = json.load(open(work + "/baseline.json")), json.load(open(work + "/sim0.json"))
saved = [sum((p["states"][k] for p in result["players"]), []) for k in range(result["horizon"] + 1)]
for policy in ("feedback", "open_loop"):
    states = sim0["runs"][0][policy]["states"]
    worst = max(abs(a - b) for s, t in zip(states, saved) for a, b in zip(s, t))
    check(len(states) == len(saved) and worst <= 1e-9,
          "sigma = 0: the %s run is the saved trajectory (max error %g)" % (policy, worst))
check(sim0["reexecution_error"] <= 1e-9, "the re-execution error is at most 1e-9")
check(all(abs(sim0["summary"]["feedback"]["mean_costs"][p["name"]] - p["cost"]) <= 1e-9 * abs(p["cost"])
          for p in result["players"]), "sigma = 0: the realized costs are the saved costs")
sim = json.load(open(work + "/sim.json"))
check(len(sim["runs"]) == 3 and sim["summary"]["runs"] == 3 and sim["solver"] == "flat",
      "three runs of the flat solve")
for name, data in (("sim0.json", sim0), ("sim.json", sim)):
    errors = list(validator.iter_errors(data))
    check(not errors, name + " matches the schema " + "; ".join(e.message for e in errors[:3]))
del sim["runs"][0]["feedback"]["costs"]
sim["summary"]["feedbak"] = sim["summary"].pop("feedback")
check(len(list(validator.iter_errors(sim))) >= 2, "the schema refuses a broken file")
PY
grep -q . "$work/err" && fail "the checks of the files ran"
while IFS= read -r line; do
  case "$line" in
    PASS:*) pass ;;
    FAIL:*) failed=$((failed + 1)); echo "$line" ;;
  esac
done <"$work/out"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
