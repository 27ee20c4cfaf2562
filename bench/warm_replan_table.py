#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The warm-replan table of docs/mpc.md: `bench/bench_mpc.cpp`'s ColdSolve and WarmReplan of
every bundled game and solver, CPU-time medians of 3 repetitions, one thread.

Usage, from the repository root after building with -DFLINQ_BUILD_BENCHMARKS=ON:
  python3 bench/warm_replan_table.py BUILD_DIR"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from benchmark_json import benchmark_rows  # noqa: E402
from certificate_table import measured_at  # noqa: E402

build = sys.argv[1]
rows = benchmark_rows(os.path.join(build, "bench", "flinq_bench"),
                      "--benchmark_filter=ColdSolve|WarmReplan", "--benchmark_min_time=0.2",
                      "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true")
scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
median = {r["run_name"]: r for r in rows if r.get("aggregate_name") == "median"}
print(f"Measured at commit {measured_at()} by `python3 bench/warm_replan_table.py build` "
      "(CPU time, medians of 3 repetitions, one thread):")
print()
print("| game | baseline cold / warm (ms) | iterations cold / warm | flat cold / warm (ms) "
      "| iterations cold / warm |")
print("|---|---|---|---|---|")
for game in ["intersection", "overtaking", "roundabout", "two_unicycles"]:
    cells = []
    for solver in ["baseline", "flat"]:
        cold, warm = (median[f"{kind}/{game}_{solver}"] for kind in ("ColdSolve", "WarmReplan"))
        t = [r["cpu_time"] * scale[r["time_unit"]] for r in (cold, warm)]
        cells.append(f"{t[0]:.2f} / {t[1]:.2f}")
        cells.append(f"{cold.get('iterations', float('nan')):.0f} / "
                     f"{warm.get('iterations', float('nan')):.1f}")
    print(f"| {game} | " + " | ".join(cells) + " |")
