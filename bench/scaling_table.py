#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Markdown N x K tables from `flinq_bench --benchmark_format=json` output.

Every benchmark named <family>/N:<n>/K:<k> (bench/bench_scaling.cpp) becomes a cell of its
family's table: rows N, columns K. Each row ends with the fitted exponent of time in K, each
column with the exponent in N (log-log least squares), and under the table a joint fit
time ~ c * K^p * N^q over all cells.

Usage: flinq_bench --benchmark_filter=Scaling --benchmark_format=json > scaling.json
       python3 bench/scaling_table.py scaling.json [--metric cpu_time|real_time]
The default metric is CPU time: the benchmarks are single-threaded, and on a shared machine
wall time also counts the waits for a core. With --benchmark_repetitions the median is used.
"""

import argparse
import json
import math
import re
import sys

NAME = re.compile(r"^(?P<family>.+)/N:(?P<n>\d+)/K:(?P<k>\d+)$")
TO_SECONDS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def read_cells(report, metric):
    """{family: {(n, k): seconds}}, medians when repetitions were aggregated."""
    runs = report.get("benchmarks")
    if not isinstance(runs, list):
        raise ValueError("no 'benchmarks' list: is this Google Benchmark JSON output?")
    has_medians = any(run.get("aggregate_name") == "median" for run in runs)
    samples = {}
    for run in runs:
        if run.get("error_occurred"):
            continue
        if has_medians:
            if run.get("aggregate_name") != "median":
                continue
            name = run.get("run_name", run["name"])
        else:
            if run.get("run_type", "iteration") != "iteration":
                continue
            name = run["name"]
        match = NAME.match(name)
        if not match:
            continue
        seconds = run[metric] * TO_SECONDS[run.get("time_unit", "ns")]
        key = (int(match["n"]), int(match["k"]))
        samples.setdefault(match["family"], {}).setdefault(key, []).append(seconds)
    return {
        family: {key: sorted(values)[len(values) // 2] for key, values in cells.items()}
        for family, cells in samples.items()
    }


def solve(matrix, rhs):
    """Gaussian elimination with partial pivoting; None if the system is singular."""
    size = len(rhs)
    a = [row[:] + [value] for row, value in zip(matrix, rhs)]
    for col in range(size):
        pivot = max(range(col, size), key=lambda r: abs(a[r][col]))
        if abs(a[pivot][col]) < 1e-12:
            return None
        a[col], a[pivot] = a[pivot], a[col]
        for r in range(col + 1, size):
            factor = a[r][col] / a[col][col]
            for c in range(col, size + 1):
                a[r][c] -= factor * a[col][c]
    x = [0.0] * size
    for r in reversed(range(size)):
        x[r] = (a[r][size] - sum(a[r][c] * x[c] for c in range(r + 1, size))) / a[r][r]
    return x


def fit(points):
    """Least-squares exponents of log t = c + sum_j p_j log x_j; points are (xs, t)."""
    rows = [[1.0] + [math.log(x) for x in xs] for xs, _ in points]
    targets = [math.log(t) for _, t in points]
    size = len(rows[0])
    if len(rows) < size:
        return None
    normal = [[sum(r[i] * r[j] for r in rows) for j in range(size)] for i in range(size)]
    rhs = [sum(r[i] * t for r, t in zip(rows, targets)) for i in range(size)]
    solution = solve(normal, rhs)
    return None if solution is None else solution[1:]


def exponent(points):
    result = fit([((x,), t) for x, t in points])
    return "–" if result is None else f"{result[0]:.2f}"


def number(value):
    """Three significant digits, without exponents."""
    return f"{value:.0f}" if value >= 100 else f"{value:.3g}"


def time_unit(cells):
    """The unit that keeps the table's numbers between about 1 and 10000."""
    smallest = min(cells.values())
    for unit in ("ns", "us", "ms"):
        if smallest < 1e3 * TO_SECONDS[unit]:
            return unit
    return "s"


def table(family, cells, metric):
    ns = sorted({n for n, _ in cells})
    ks = sorted({k for _, k in cells})
    unit = time_unit(cells)
    label = "µs" if unit == "us" else unit
    lines = [f"**{family}** ({metric.replace('_', ' ')}, {label})", ""]
    lines.append("| N \\ K | " + " | ".join(str(k) for k in ks) + " | exponent in K |")
    lines.append("|---:|" + "---:|" * len(ks) + "---:|")
    for n in ns:
        values = [number(cells[(n, k)] / TO_SECONDS[unit]) if (n, k) in cells else "–" for k in ks]
        row_fit = exponent([(k, cells[(n, k)]) for k in ks if (n, k) in cells])
        lines.append(f"| {n} | " + " | ".join(values) + f" | {row_fit} |")
    column_fits = [exponent([(n, cells[(n, k)]) for n in ns if (n, k) in cells]) for k in ks]
    lines.append("| exponent in N | " + " | ".join(column_fits) + " | |")
    joint = fit([((k, n), t) for (n, k), t in cells.items()])
    lines.append("")
    if joint is None:
        lines.append("Joint fit: too few distinct N and K.")
    else:
        lines.append(f"Joint fit: time ∝ K^{joint[0]:.2f} · N^{joint[1]:.2f}.")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="flinq_bench --benchmark_format=json output ('-': stdin)")
    parser.add_argument("--metric", choices=("cpu_time", "real_time"), default="cpu_time")
    args = parser.parse_args()
    try:
        if args.json == "-":
            report = json.load(sys.stdin)
        else:
            with open(args.json, encoding="utf-8") as stream:
                report = json.load(stream)
        families = read_cells(report, args.metric)
    except (OSError, ValueError, KeyError) as error:
        sys.exit(f"scaling_table.py: {args.json}: {error}")
    if not families:
        sys.exit(f"scaling_table.py: {args.json}: no benchmark named <family>/N:<n>/K:<k>")
    print("\n\n".join(table(family, cells, args.metric) for family, cells in families.items()))


if __name__ == "__main__":
    main()
