#!/usr/bin/env python3
"""The table "The numbers against the targets" of docs/PERFORMANCE.md (issue 15's targets):
Google Benchmark medians of 5 repetitions, CPU time, one thread, each LQ figure beside the
textbook dense LQ solver measured in the same run; the whole `flinq reproduce` timed once.

Usage, from the repository root after building with -DFLINQ_BUILD_BENCHMARKS=ON:
  python3 scripts/performance_table.py BUILD_DIR"""
import os
import subprocess
import sys
import tempfile
import time

from benchmark_json import benchmark_rows
from certificate_table import measured_at


def medians(binary, pattern):
    """{benchmark name: (median CPU time in s, its counters)} of one benchmark binary."""
    rows = benchmark_rows(binary, f"--benchmark_filter={pattern}", "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=true", "--benchmark_min_time=0.2")
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    return {r["run_name"]: (r["cpu_time"] * scale[r["time_unit"]], r)
            for r in rows if r.get("aggregate_name") == "median"}


def ms(seconds):
    return f"{seconds * 1e3:.2f} ms" if seconds >= 1e-3 else f"{seconds * 1e6:.1f} µs"


def main():
    build = sys.argv[1]
    lq = medians(os.path.join(build, "bench", "flinq_bench_lq"), ".")
    solves = medians(os.path.join(build, "bench", "flinq_bench"),
                     "SolveGame/|WarmReplan/intersection_flat|ColdSolve/intersection_flat")
    start = time.monotonic()
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([os.path.join(build, "flinq"), "reproduce", "-o", out],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    reproduce = time.monotonic() - start

    def lq_row(label, fast, dense, target, bound):
        t, d = lq[fast][0], lq[dense][0]
        met = "—" if bound is None else ("yes" if t <= bound else "no")
        return f"| {label} | {ms(t)} | {ms(d)} ({d / t:.1f}×) | {target} | {met} |"

    def solve_row(label, name, target, bound):
        t, row = solves[name]
        its = row.get("iterations")
        detail = f" ({its:.3g} it.)" if its is not None else ""
        met = "—" if bound is None else ("yes" if t <= bound else "no")
        return f"| {label} | {ms(t)}{detail} | — | {target} | {met} |"

    print(f"Measured at commit {measured_at()} by `python3 scripts/performance_table.py build` "
          "(medians of 5 repetitions, CPU time, one thread; `flinq reproduce` wall time, 2 threads):")
    print()
    print("| figure | now | textbook dense LQ solver, same run (× slower) | target | met? |")
    print("|---|---|---|---|---|")
    print(lq_row("LQ solve, intersection sizes (n = 16, 3 × 2 inputs), K = 100",
                 "BM_LqSolve_IntersectionDims/100", "BM_DenseLqSolve_IntersectionDims",
                 "≤ 80 µs", 80e-6))
    print(lq_row("LQ solve, flat intersection's structure, K = 100",
                 "BM_LqSolve_FlatIntersection/100", "BM_DenseLqSolve_FlatIntersection", "—", None))
    print(lq_row("LQ solve, 2-player point mass, K = 100", "BM_LqSolve_PointMass2Players/100",
                 "BM_DenseLqSolve_PointMass2Players", "≤ 3 µs", 3e-6))
    for game in ["intersection", "overtaking", "roundabout"]:
        for solver in ["baseline", "flat"]:
            target, bound = {("intersection", "flat"): ("≤ 4 ms, certified", 4e-3),
                             ("intersection", "baseline"): ("≤ 6 ms, certified", 6e-3),
                             ("roundabout", "flat"): ("≤ 15 ms", 15e-3)}.get((game, solver),
                                                                              ("—", None))
            print(solve_row(f"{game}/{solver}, default solve", f"SolveGame/{game}_{solver}",
                            target, bound))
    print(solve_row("flat intersection, cold solve of the receding game",
                    "ColdSolve/intersection_flat", "—", None))
    print(solve_row("flat intersection, warm replan (mean over replans)",
                    "WarmReplan/intersection_flat", "p50 ≤ 0.5 ms, p99 ≤ 2 ms", 0.5e-3))
    print(f"| `flinq reproduce`, 2 threads | {reproduce:.0f} s wall | — | ≤ 20 s | "
          f"{'yes' if reproduce <= 20 else 'no'} |")


if __name__ == "__main__":
    main()
