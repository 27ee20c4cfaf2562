#!/usr/bin/env python3
"""The paper's (eta0, epsilon) sweep on the identical games: every car game with
`--formulation transform`, so that both solvers solve the game of the same `costs`. Re-runs
every converged run of the sweep with `flinq solve --certify` (sweep.csv keeps every digit of
eta0 and epsilon, so the re-run is the same run: its iteration count is checked) and prints
the markdown table of docs/RESULTS.md under a line naming the commit it was measured at.

Usage: python3 scripts/identical_sweep_table.py ./build/flinq [SAMPLES]
"""
import concurrent.futures
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

from certificate_table import measured_at

GAMES = os.environ.get("GAMES", "intersection overtaking roundabout").split()
SOLVERS = ["baseline", "flat"]


def certify(flinq, game, row):
    """Exit code of the certified re-run (0: converged and certified) and its iterations."""
    done = subprocess.run(
        [flinq, "solve", game, "--formulation", "transform", "--solver", row["solver"],
         "--eta0", row["eta0"], "--epsilon", row["epsilon"], "--certify", "--certify-time", "60"],
        capture_output=True, text=True, check=False)
    match = re.search(r"after (\d+) iterations", done.stdout)
    return done.returncode, int(match.group(1)) if match else -1


def main():
    flinq = os.path.abspath(sys.argv[1])
    samples = sys.argv[2] if len(sys.argv) > 2 else "324"
    print(f"Measured at commit {measured_at()} by "
          f"`python3 scripts/identical_sweep_table.py ./build/flinq` ({samples} pairs, seed 0, "
          "two sweep threads).")
    print()
    print("| game | solver | successes | converged | certified of converged | stalled "
          "| mean iterations | time of successful runs |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as out, \
            concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for game in GAMES:
            directory = os.path.join(out, game)
            subprocess.run([flinq, "sweep", game, "--formulation", "transform", "--solver",
                            ",".join(SOLVERS), "--samples", samples, "--jobs", "2", "-o",
                            directory], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           check=True)
            rows = list(csv.DictReader(open(os.path.join(directory, "sweep.csv"))))
            for solver in SOLVERS:
                mine = [r for r in rows if r["solver"] == solver]
                converged = [r for r in mine if r["status"] == "converged"]
                reruns = list(pool.map(lambda r: certify(flinq, game, r), converged))
                for row, (_, iterations) in zip(converged, reruns):
                    if iterations != int(row["iterations"]):
                        sys.exit(f"{game}/{solver} run {row['index']}: the re-run took "
                                 f"{iterations} iterations, the sweep {row['iterations']}")
                certified = sum(1 for code, _ in reruns if code == 0)
                for row, (code, _) in zip(converged, reruns):
                    if code != 0:
                        print(f"{game}/{solver}: converged run {row['index']} (eta0 "
                              f"{row['eta0']}, epsilon {row['epsilon']}) not certified, exit "
                              f"{code}", file=sys.stderr)
                times = [float(r["solve_time_s"]) for r in mine if r["success"] == "1"]
                successes = len(times)
                time = (f"{statistics.mean(times):.4f} ± {statistics.stdev(times):.4f} s"
                        if successes > 1 else "–")
                iterations = statistics.mean(int(r["iterations"]) for r in mine)
                stalled = sum(1 for r in mine if r["status"] == "stalled")
                print(f"| {game} | {solver} | {successes}/{len(mine)} "
                      f"({100 * successes / len(mine):.0f}%) | {len(converged)} | "
                      f"{certified}/{len(converged)} | {stalled} | {iterations:.1f} | {time} |")


if __name__ == "__main__":
    main()
