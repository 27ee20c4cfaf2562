#!/usr/bin/env python3
"""Solves the car games nobody tuned for the flat solver with both solvers and certifies each
result: every file of scenarios/untuned/ and the bundled car games with their flat costs
removed and the automatic transform instead (docs/transform.md). Prints the markdown table of
docs/transform.md under a line naming the commit it was measured at.

Usage: python3 scripts/untuned_table.py ./build/flinq
"""
import glob
import json
import os
import sys
import tempfile

from certificate_table import certify, measured_at

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
BUNDLED_CAR_GAMES = ["intersection", "overtaking", "roundabout"]


def transformed(game):
    """The bundled game as `jq 'del(.players[].flat_costs) | .flat.formulation = "transform"'`."""
    scenario = json.load(open(os.path.join(ROOT, "scenarios", game + ".json")))
    for player in scenario["players"]:
        player.pop("flat_costs", None)
    scenario.setdefault("flat", {})["formulation"] = "transform"
    return scenario


def main():
    flinq = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "./build/flinq")
    print(f"Measured at commit {measured_at()} by `python3 scripts/untuned_table.py ./build/flinq`"
          " (`flinq solve FILE --solver S --certify`, the files' defaults).\n")
    print("| game | solver | status | iterations | solve time | closest approach "
          "| largest relative Nash gap | certified |")
    print("|---|---|---|---|---|---|---|---|")
    verdict = {"certified": "yes", "not_certified": "**no**", "inconclusive": "inconclusive"}
    with tempfile.TemporaryDirectory() as directory:
        games = [(os.path.splitext(os.path.basename(path))[0], path)
                 for path in sorted(glob.glob(os.path.join(ROOT, "scenarios", "untuned", "*.json")))]
        for game in BUNDLED_CAR_GAMES:
            path = os.path.join(directory, game + ".json")
            json.dump(transformed(game), open(path, "w"))
            games.append((game + " (transform)", path))
        for name, path in games:
            for solver in ["baseline", "flat"]:
                result = certify(flinq, path, solver, paper_protocol=False)
                certificate = result["certificate"]
                gap = certificate["max_relative_gap"]
                status = result["status"]
                print(f"| {name} | {solver} | {status if status == 'converged' else f'**{status}**'} "
                      f"| {result['iterations']} | {1e3 * result['solve_time_s']:.1f} ms "
                      f"| {result['minimum_distance']:.2f} m | {gap:.2g} "
                      f"| {verdict[certificate['status']]} |")


if __name__ == "__main__":
    main()
