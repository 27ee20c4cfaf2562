#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Runs a Google Benchmark binary and returns its JSON report's `benchmarks` rows: the one way
the doc tables' scripts (scripts/performance_table.py, bench/*_table.py) time flinq."""
import json
import subprocess
import tempfile


def benchmark_rows(binary, *flags):
    """The rows of `binary --benchmark_out=... FLAGS`, its console output dropped."""
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([binary, *flags, f"--benchmark_out={out.name}",
                        "--benchmark_out_format=json"], stdout=subprocess.DEVNULL, check=True)
        with open(out.name, encoding="utf-8") as report:
            return json.load(report)["benchmarks"]
