#!/usr/bin/env python3
"""The intersection game solved by both algorithms: the players' paths on the road and
their speeds over time, in one PNG (docs/python.md).

    PYTHONPATH=build/python python3 examples/python/plot_intersection.py -o intersection.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flinq  # noqa: E402

SOLVERS = {"flat": "-", "baseline": "--"}  # line style per solver
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
MARK_EVERY_S = 1.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="intersection.png", help="PNG to write")
    parser.add_argument("--game", default="intersection", help="a bundled game or a file")
    args = parser.parse_args()

    game = flinq.load(args.game)
    results = {solver: flinq.solve(game, solver=solver) for solver in SOLVERS}

    fig, (road, speeds) = plt.subplots(1, 2, figsize=(11, 5.5),
                                       gridspec_kw={"width_ratios": [1, 1.6]})
    for points in game.to_dict().get("polylines", {}).values():
        points = np.asarray(points)
        road.plot(points[:, 0], points[:, 1], color="0.85", lw=8, solid_capstyle="butt",
                  zorder=0)
    time = game.dt * np.arange(game.horizon + 1)
    for solver, style in SOLVERS.items():
        r = results[solver]
        for player, color in zip(r.players, COLORS):
            px, py = (player.states[:, player.state_names.index(s)] for s in ("px", "py"))
            label = f"{player.name}, {solver}"
            road.plot(px, py, style, color=color, label=label)
            every = slice(0, None, round(MARK_EVERY_S / game.dt))
            road.plot(px[every], py[every], "o" if solver == "flat" else "s", ms=3.5,
                      color=color, mfc=color if solver == "flat" else "white")
            # Speed: v for both models (the state both have in common).
            speeds.plot(time, player.states[:, player.state_names.index("v")], style,
                        color=color, label=label)
    # The lanes run far beyond the players: frame the paths.
    positions = np.concatenate([r.states[:, p.states][:, :2] for r in results.values()
                                for p in game.players])
    low, high = positions.min(axis=0) - 5.0, positions.max(axis=0) + 5.0
    road.set(xlabel="x (m)", ylabel="y (m)", xlim=(low[0], high[0]), ylim=(low[1], high[1]),
             aspect="equal",
             title=f"paths on the lanes (grey),\na mark every {MARK_EVERY_S:g} s")
    speeds.set(xlabel="time (s)", ylabel="speed v (m/s)", title="speeds")
    speeds.legend(fontsize=8, loc="upper left")
    speeds.grid(alpha=0.3)
    summary = "; ".join(f"{s}: {r.status}, {r.iterations} iterations, "
                        f"{1e3 * r.solve_time_s:.0f} ms" for s, r in results.items())
    fig.suptitle(f"{game.name}: feedback Nash equilibrium by both solvers\n{summary}",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output} ({summary})")


if __name__ == "__main__":
    main()
