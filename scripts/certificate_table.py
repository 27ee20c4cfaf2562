#!/usr/bin/env python3
"""Certifies every bundled game with both solvers, under flinq's default stationarity test
and under the paper's protocol (--paper-protocol), and prints the markdown table of
docs/certificate.md (with --residuals) and docs/RESULTS.md, under a line naming the commit it
was measured at.

Usage: python3 scripts/certificate_table.py [--residuals] ./build/flinq
"""
import argparse
import json
import os
import subprocess
import tempfile

GAMES = ["two_unicycles", "intersection", "overtaking", "roundabout"]
# Long enough that no bundled game's certificate is cut short: the table shows verdicts.
CERTIFY_TIME_S = 600


def certify(flinq, game, solver, paper_protocol):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        command = [flinq, "solve", game, "--solver", solver, "--certify",
                   "--certify-time", str(CERTIFY_TIME_S), "-o", out.name]
        if paper_protocol:
            command.append("--paper-protocol")
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        return json.load(open(out.name))


def measured_at():
    """The source revision, marked when files other than docs/ differ from it."""
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    git = ["git", "-C", root]
    revision = subprocess.run(git + ["rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True).stdout.strip() or "unknown"
    changed = subprocess.run(git + ["status", "--porcelain", "--", ".", ":!docs"],
                             capture_output=True, text=True).stdout.strip()
    return revision + (" plus uncommitted changes" if changed else "")


def number_list(players, key):
    return ", ".join("n/a" if p[key] is None else f"{p[key]:.2g}" for p in players)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--residuals", action="store_true", help="add the residual column")
    parser.add_argument("flinq", nargs="?", default="./build/flinq")
    args = parser.parse_args()
    residual_header = " residual per player |" if args.residuals else ""
    print(f"Measured at commit {measured_at()} by "
          f"`python3 scripts/certificate_table.py{' --residuals' if args.residuals else ''} "
          f"./build/flinq`.\n")
    print("| game | solver | protocol | status | iterations | solve time | "
          "relative Nash gap per player |"
          f"{residual_header} certified |")
    print("|---|---|---|---|---|---|---|" + ("---|" if args.residuals else "") + "---|")
    verdict = {"certified": "yes", "not_certified": "**no**", "inconclusive": "inconclusive"}
    for game in GAMES:
        for solver in ["baseline", "flat"]:
            for paper_protocol in [False, True]:
                result = certify(args.flinq, game, solver, paper_protocol)
                certificate = result["certificate"]
                players = certificate["players"]
                label = "paper" if paper_protocol else "stationarity (default)"
                residuals = f" {number_list(players, 'residual')} |" if args.residuals else ""
                print(f"| {game} | {solver} | {label} | {result['status']} | {result['iterations']} "
                      f"| {1e3 * result['solve_time_s']:.1f} ms "
                      f"| {number_list(players, 'relative_nash_gap')} |{residuals} "
                      f"{verdict[certificate['status']]} |")


if __name__ == "__main__":
    main()
