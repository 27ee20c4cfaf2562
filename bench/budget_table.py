#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The budget table of docs/mpc.md: `bench/bench_mpc.cpp`'s BudgetedReplan, warm replans of a
noise-free closed loop under a budget, with how far their latencies overran it on the wall
clock (it depends on the machine's load, which the caption states); and BudgetedWarmSolve, the
same replans' solves on the thread's CPU clock, which the load does not stretch.

Usage, from the repository root after building with -DFLINQ_BUILD_BENCHMARKS=ON:
  python3 bench/budget_table.py BUILD_DIR"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from certificate_table import measured_at  # noqa: E402

build = sys.argv[1]
with tempfile.NamedTemporaryFile(suffix=".json") as out:
    subprocess.run([os.path.join(build, "bench", "flinq_bench"),
                    "--benchmark_filter=BudgetedReplan|BudgetedWarmSolve",
                    "--benchmark_min_time=2",
                    f"--benchmark_out={out.name}", "--benchmark_out_format=json"],
                   stdout=subprocess.DEVNULL, check=True)
    rows = json.load(open(out.name))["benchmarks"]
load = os.getloadavg()[0]
print(f"Measured at commit {measured_at()} by `python3 bench/budget_table.py build` "
      f"(load average {load:.1f} at the end; the replans on the wall clock, their solves on "
      "the thread's CPU clock):")
print()
print("| what | clock | game | solver | budget (ms) | replans | missed | overrun p99 / max (ms) "
      "| budget used (mean) |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    kind, name = r["run_name"].split("/")
    game_solver, budget = name.rsplit("_", 1)
    game, solver = game_solver.rsplit("_", 1)
    what, clock = ("replan", "wall") if kind == "BudgetedReplan" else ("solve", "thread CPU")
    print(f"| {what} | {clock} | {game} | {solver} | {budget.removesuffix('ms')} "
          f"| {r['iterations']} | {100 * r['missed']:.1f}% "
          f"| {r['overrun_p99_ms']:.2f} / {r['overrun_max_ms']:.2f} "
          f"| {100 * r['budget_used']:.0f}% |")
