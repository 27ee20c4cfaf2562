#!/usr/bin/env python3
"""Certifies every bundled game with both solvers, at its default tolerance and at 0.01,
and prints the markdown table of docs/certificate.md and docs/RESULTS.md.

Usage: python3 scripts/certificate_table.py ./build/flinq
"""
import json
import subprocess
import sys
import tempfile

GAMES = ["two_unicycles", "intersection", "overtaking", "roundabout"]


def certify(flinq, game, solver, tolerance):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        command = [flinq, "solve", game, "--solver", solver, "--certify", "-o", out.name]
        if tolerance is not None:
            command += ["--tol", str(tolerance)]
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        return json.load(open(out.name))


def main():
    flinq = sys.argv[1] if len(sys.argv) > 1 else "./build/flinq"
    print("| game | solver | tolerance | status | iterations | relative Nash gap per player "
          "| certified |")
    print("|---|---|---|---|---|---|---|")
    for game in GAMES:
        for solver in ["baseline", "flat"]:
            for tolerance in [None, 0.01]:
                result = certify(flinq, game, solver, tolerance)
                certificate = result["certificate"]
                gaps = ", ".join(
                    "n/a" if p["relative_nash_gap"] is None else f"{p['relative_nash_gap']:.2g}"
                    for p in certificate["players"])
                label = f"{result['options']['tolerance']:g}" + (" (default)" if tolerance is None else "")
                print(f"| {game} | {solver} | {label} | {result['status']} | {result['iterations']} "
                      f"| {gaps} | {'yes' if certificate['certified'] else '**no**'} |")


if __name__ == "__main__":
    main()
