#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The closed-loop study of docs/mpc.md (issue 16's targets): for every bundled game and both
solvers, RUNS closed loops of `flinq mpc` from starts perturbed by sigma = 0.5, replanning
every step (the games' dt is 0.1 s: a 100 ms period) under a 20 ms budget, two runs at a time.
Prints the markdown table: deadline misses (and those of them whose replan's CPU time was
within the budget: the thread was descheduled), fallbacks (and the replans that solved cold
because their warm start's rollout was inadmissible), latency percentiles over all replans, collisions
(closest approach under 1 m) and the closest approach over all runs.

Usage, from the repository root after building: python3 bench/closed_loop_study.py [RUNS]"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from certificate_table import measured_at  # noqa: E402

runs = sys.argv[1] if len(sys.argv) > 1 else "100"
print(f"Measured at commit {measured_at()} by `python3 bench/closed_loop_study.py {runs}`: per row "
      f"`./build/flinq mpc GAME --solver S "
      f"--runs {runs} --perturb 0.5 --budget-ms 20 --jobs 2 --seed 1`.")
print()
print("| game | solver | runs | replans | deadline misses (preempted, held up) | fallbacks (cold starts) "
      "| latency p50 / p99 / max (ms) | runs closer than 1 m | closest approach (m) | aborted |")
print("|---|---|---|---|---|---|---|---|---|---|")
with tempfile.TemporaryDirectory() as out:
    for game in ["intersection", "overtaking", "roundabout", "two_unicycles"]:
        for solver in ["baseline", "flat"]:
            path = f"{out}/{game}_{solver}.json"
            subprocess.run(["./build/flinq", "mpc", game, "--solver", solver, "--runs", runs,
                            "--perturb", "0.5", "--budget-ms", "20", "--jobs", "2", "--seed", "1",
                            "--record-plans", "0", "-o", path],
                           stdout=subprocess.DEVNULL, check=False)
            data = json.load(open(path))
            summary = data["summary"]
            latency = summary["latency_ms"]
            close = sum(1 for r in data["runs"] if r["minimum_distance_m"] < 1.0)
            print(f"| {game} | {solver} | {summary['runs']} | {summary['replans']} "
                  f"| {summary['deadline_misses']} ({summary['preempted_misses']}, "
                  f"{summary['held_up_misses']}) "
                  f"| {summary['fallbacks']} ({summary['cold_starts']}) "
                  f"| {latency['p50']:.1f} / {latency['p99']:.1f} / {latency['max']:.1f} "
                  f"| {close} | {summary['minimum_distance_m']:.2f} | {summary['aborted_runs']} |")
