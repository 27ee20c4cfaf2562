#!/usr/bin/env python3
"""Robustness over initial states: `flinq sweep GAME --perturb 1 --samples N --jobs 2` (seed 0)
for every car game, and the markdown table of docs/RESULTS.md from each monte_carlo.json,
under a line naming the commit it was measured at.

Usage: python3 scripts/monte_carlo_table.py ./build/flinq [SAMPLES]
"""
import json
import os
import subprocess
import sys
import tempfile
import time

from certificate_table import measured_at

GAMES = ["intersection", "overtaking", "roundabout"]
SOLVERS = ["baseline", "flat"]


def ms(seconds):
    return f"{1e3 * seconds:.0f} ms"


def main():
    flinq = os.path.abspath(sys.argv[1])
    samples = sys.argv[2] if len(sys.argv) > 2 else "1000"
    rows, walls = [], []
    with tempfile.TemporaryDirectory() as work:
        for game in GAMES:
            out = os.path.join(work, game)
            start = time.monotonic()
            subprocess.run([flinq, "sweep", game, "--perturb", "1", "--samples", samples,
                            "--jobs", "2", "-o", out], check=True, capture_output=True)
            walls.append(time.monotonic() - start)
            summary = json.load(open(os.path.join(out, "monte_carlo.json")))
            for solver in SOLVERS:
                m = summary["solvers"][solver]
                failures = sorted(((count, status) for status, count in m["statuses"].items()
                                   if status != "converged"), reverse=True)
                nominal = m["nominal"]
                rows.append(
                    f"| {game} | {solver} | {100 * m['success_rate']:.1f} % | "
                    f"{', '.join(f'{c} {s}' for c, s in failures) or 'none'} | "
                    f"{ms(m['time_p50_s'])} | {ms(m['time_p90_s'])} | {ms(m['time_p99_s'])} | "
                    f"{nominal['status']}, {nominal['iterations']} it. |")
    print(f"Measured at commit {measured_at()} by `python3 scripts/monte_carlo_table.py "
          f"./build/flinq` ({samples} samples per game; wall time of the three sweeps "
          f"{', '.join(f'{w:.0f} s' for w in walls)}):")
    print()
    print("| game | solver | success | failures | p50 | p90 | p99 | from the nominal start |")
    print("|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
