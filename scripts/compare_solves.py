#!/usr/bin/env python3
"""Solve every bundled game with both solvers using two flinq binaries and compare the results:
same status and iteration count, and states and controls within a tolerance; the strategies'
largest difference and that of the first iteration's trajectory change are printed too.

    python3 scripts/compare_solves.py BEFORE_FLINQ AFTER_FLINQ [--tol 1e-9] [--games G ...]

G is a bundled game's name or a scenario file (default: the four bundled games); --solvers
likewise (default: both).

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
    parser.add_argument("--games", nargs="+", default=GAMES)
    parser.add_argument("--solvers", nargs="+", default=SOLVERS)
    args = parser.parse_args()
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for game in args.games:
            for solver in args.solvers:
                r0 = solve(args.before, game, solver, Path(tmp) / "before.json")
                r1 = solve(args.after, game, solver, Path(tmp) / "after.json")
                def diff(keys):
                    return max(max_difference(p0[key], p1[key])
                               for p0, p1 in zip(r0["players"], r1["players"]) for key in keys)
                trajectory, strategy = diff(("states", "controls")), diff(("strategy",))
                # Where rounding differences grow through the iterations: the first iteration's
                # trajectory change, a result of one LQ solve from the same start.
                first = abs(r0["log"][1]["change"] - r1["log"][1]["change"]) if len(r0["log"]) > 1 and len(r1["log"]) > 1 else 0.0
                same = (r0["status"], r0["iterations"]) == (r1["status"], r1["iterations"])
                good = same and trajectory <= args.tol
                ok &= good
                print(f"{Path(game).stem:14s} {solver:8s} {r0['status']:>10s}/{r1['status']:<10s} "
                      f"it. {r0['iterations']:4d}/{r1['iterations']:<4d} trajectory {trajectory:.1e} "
                      f"strategy {strategy:.1e} first step {first:.1e} {'ok' if good else 'DIFFERS'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
