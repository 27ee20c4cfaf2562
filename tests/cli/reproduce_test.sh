#!/usr/bin/env bash
# `flinq reproduce` end to end on a few samples of one game: exit 0, one sweep folder per
# protocol whose sweep.csv has the samples of both solvers and whose summary.json counts and
# times are those of its rows, RESULTS.md's table the same numbers (and no other game's), and
# report.html every sweep's runs; a bad --samples refused before anything is written.
# Usage: reproduce_test.sh <flinq binary>
set -u
flinq="$1"
# Two pairs of the fastest game: a solver with two successes has a sample sd, and the test
# takes 10 s under ASan + UBSan (all three games: 100 s).
samples=2
games=intersection
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# A bad count is refused (exit 2, naming the option) before anything is written.
"$flinq" reproduce --samples 0 -o "$work/bad" >"$work/log" 2>&1
status=$?
if [ $status -ne 2 ] || ! grep -q -- "--samples" "$work/log" || [ -e "$work/bad" ]; then
  echo "FAIL: reproduce --samples 0: exit $status, expected 2 naming --samples, no $work/bad"
  cat "$work/log"; exit 1
fi

if ! "$flinq" reproduce --games "$games" --samples "$samples" --jobs 2 -o "$work/out" \
    >"$work/log" 2>&1; then
  echo "FAIL: flinq reproduce --games $games --samples $samples exited with $?"; cat "$work/log"
  exit 1
fi

python3 - "$work/out" "$samples" "$games" <<'PY'
import csv, json, math, os, re, sys

out, samples, games = sys.argv[1], int(sys.argv[2]), sys.argv[3].split()
failures = []
def check(condition, what):
    if not condition:
        failures.append(what)

def mean_sd(times):
    mean = sum(times) / len(times)
    sd = math.sqrt(sum((t - mean) ** 2 for t in times) / (len(times) - 1)) if len(times) > 1 else 0.0
    return mean, sd

solvers = ["baseline", "flat"]
expected = {}  # (protocol, game, solver) -> (successes, mean, sd) from the rows
for protocol in ["paper", "stationarity"]:
    for game in games:
        folder = os.path.join(out, game + ("_paper" if protocol == "paper" else ""))
        where = os.path.relpath(folder, out)
        missing = [name for name in ["sweep.csv", "summary.json", "scene.json"] + [
                   f"{kind}_{s}.json" for kind in ["reference", "trajectories"] for s in solvers]
                   if not os.path.isfile(os.path.join(folder, name))]
        check(not missing, f"{where}: missing {missing}")
        if missing:
            continue
        with open(os.path.join(folder, "sweep.csv")) as f:
            rows = list(csv.DictReader(f))
        summary = json.load(open(os.path.join(folder, "summary.json")))
        check(summary["game"] == game and summary["samples"] == samples,
              f"{where}/summary.json: game {summary['game']}, samples {summary['samples']}")
        check(summary["protocol"] == protocol, f"{where}/summary.json: protocol {summary['protocol']}")
        for solver in solvers:
            mine = [r for r in rows if r["solver"] == solver]
            check(sorted(int(r["index"]) for r in mine) == list(range(samples)),
                  f"{where}/sweep.csv: {solver} has indices {[r['index'] for r in mine]}")
            times = [float(r["solve_time_s"]) for r in mine if r["success"] == "1"]
            s = summary["solvers"][solver]
            check(s["completed"] == len(mine) and s["successes"] == len(times),
                  f"{where}/summary.json: {solver} {s['completed']} completed, {s['successes']} "
                  f"successes; sweep.csv has {len(mine)} rows, {len(times)} successes")
            check(all(r["status"] == "converged" for r in mine if r["success"] == "1"),
                  f"{where}/sweep.csv: a {solver} success that did not converge")
            if times:
                mean, sd = mean_sd(times)
                check(math.isclose(s["time_mean_s"], mean, rel_tol=1e-8) and
                      abs(s["time_std_s"] - sd) <= 1e-8 * max(times),
                      f"{where}/summary.json: {solver} {s['time_mean_s']} ± {s['time_std_s']} s, "
                      f"the rows give {mean} ± {sd}")
            else:
                check(s["time_mean_s"] is None and s["time_std_s"] is None,
                      f"{where}/summary.json: {solver} has times without successes")
            expected[(protocol, game, solver)] = (len(times), *(mean_sd(times) if times else (None, None)))

# RESULTS.md: one table row per protocol, game and solver with the rows' numbers.
table = {}
for line in open(os.path.join(out, "RESULTS.md")):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) == 9 and cells[0] in ("paper", "stationarity"):
        table[tuple(cells[:3])] = cells
check(set(table) == set(expected), f"RESULTS.md: rows {sorted(table)}")
for key, (successes, mean, sd) in expected.items():
    if key not in table:
        continue
    cells = table[key]
    check(cells[3].startswith(f"{successes}/{samples} "), f"RESULTS.md {key}: successes {cells[3]}")
    if mean is None:
        check(cells[6] == "—", f"RESULTS.md {key}: a time without successes: {cells[6]}")
    else:
        # Printed to 4 decimals; the rows' 10 digits may fall either side of a rounding.
        shown = re.fullmatch(r"(\S+) ± (\S+) s", cells[6])
        check(shown is not None and all(abs(float(v) - x) <= 0.5e-4 + 1e-9
                                        for v, x in zip(shown.groups(), (mean, sd))),
              f"RESULTS.md {key}: {cells[6]}, the rows give {mean:.4f} ± {sd:.4f} s")

# report.html: a section per sweep, each solver with all its runs.
html = open(os.path.join(out, "report.html")).read()
blob = re.search(r'<script type="application/json" id="flinq-data">(.*?)</script>', html, re.S)
check(blob is not None, "report.html has no data blob")
if blob:
    data = json.loads(blob.group(1))
    check(sorted(g["name"] for g in data["games"]) == sorted(games * 2),
          f"report.html: games {[g['name'] for g in data['games']]}")
    for g in data["games"]:
        for s in g["solvers"]:
            check(len(s["runs"]) == samples, f"report.html: {g['name']} {s['name']} has "
                                             f"{len(s['runs'])} runs")

for failure in failures:
    print("FAIL:", failure)
sys.exit(1 if failures else 0)
PY
status=$?
[ $status -eq 0 ] || cat "$work/log"
exit $status
