#!/usr/bin/env python3
"""Solve every bundled game with both solvers using two flinq binaries and compare the results:
same status and iteration count, states, controls and strategies within a tolerance.

    python3 scripts/compare_solves.py BEFORE_FLINQ AFTER_FLINQ [--tol 1e-9]

Exit code 0 when every pair agrees, 1 otherwise. Used to check that a speed change to the
LQ solve leaves results unchanged (docs/PERFORMANCE.md)."""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

GAMES = ["two_unicycles", "intersection", "overtaking", "roundabout"]
SOLVERS = ["baseline", "flat"]


def solve(binary, game, solver, out):
    subprocess.run([binary, "solve", game, "--solver", solver, "-o", str(out)],
                   stdout=subprocess.DEVNULL, check=False)
    return json.loads(Path(out).read_text())


def max_difference(a, b):
    """Largest absolute difference between two equally shaped nested lists of numbers."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b)
    if isinstance(a, dict):
        return max((max_difference(a[k], b[k]) for k in a), default=0.0)
    if len(a) != len(b):
        return float("inf")
    return max((max_difference(x, y) for x, y in zip(a, b)), default=0.0)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--tol", type=float, default=1e-9)
    args = parser.parse_args()
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for game in GAMES:
            for solver in SOLVERS:
                r0 = solve(args.before, game, solver, Path(tmp) / "before.json")
                r1 = solve(args.after, game, solver, Path(tmp) / "after.json")
                diff = max(max_difference(p0[key], p1[key])
                           for p0, p1 in zip(r0["players"], r1["players"])
                           for key in ("states", "controls", "strategy"))
                same = (r0["status"], r0["iterations"]) == (r1["status"], r1["iterations"])
                good = same and diff <= args.tol
                ok &= good
                print(f"{game:14s} {solver:8s} {r0['status']:>10s}/{r1['status']:<10s} "
                      f"it. {r0['iterations']:4d}/{r1['iterations']:<4d} max diff {diff:.1e} "
                      f"{'ok' if good else 'DIFFERS'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
