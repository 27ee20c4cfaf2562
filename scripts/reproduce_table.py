#!/usr/bin/env python3
"""The first table of docs/RESULTS.md: `flinq reproduce` (the README's main job: 3 games x
2 solvers x 2 protocols x 324 pairs, plus the references), timed, its printed table under a
line naming the commit and the wall time.

Usage: python3 scripts/reproduce_table.py ./build/flinq"""
import os
import subprocess
import sys
import tempfile
import time

from certificate_table import measured_at


def main():
    flinq = os.path.abspath(sys.argv[1])
    with tempfile.TemporaryDirectory() as out:
        start = time.monotonic()
        done = subprocess.run([flinq, "reproduce", "-o", out], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True, check=True)
        wall = time.monotonic() - start
    table = [line for line in done.stdout.splitlines() if line.startswith("|")]
    print(f"Measured at commit {measured_at()} by `python3 scripts/reproduce_table.py "
          f"./build/flinq`: the whole `flinq reproduce` took **{wall:.0f} s** wall time "
          "(two sweep threads).")
    print()
    print("\n".join(table))


if __name__ == "__main__":
    main()
