"""A game built with the package's helpers is the scenario file written out by hand."""

import json
import math

import numpy as np

import flinq


def unicycle(name, initial_state, goal_position, other):
    return flinq.player(name, flinq.UNICYCLE_4D, initial_state, [
        flinq.goal(10, goal_position, name="goal", start_time=4),
        flinq.quadratic(1, ["py"], name="lane"),
        flinq.quadratic(1, ["v"], nominal=2, name="speed"),
        flinq.proximity(20, other, threshold=2, name=f"proximity_{other}"),
        flinq.quadratic(10, ["omega"], on="input", name="turn_rate"),
        flinq.quadratic(1, ["accel"], on="input", name="acceleration"),
    ])


def two_unicycles() -> flinq.Game:
    return flinq.Game(
        name="two_unicycles",
        description="Two unicycles swap places on a straight road and pass each other "
                    "(a first game to copy).",
        dt=0.1, horizon=50,
        players=[unicycle("left", {"px": 0, "py": 0.5, "theta": 0, "v": 2}, [10, 0], "right"),
                 unicycle("right", {"px": 10, "py": -0.5, "theta": math.pi, "v": 2}, [0, 0],
                          "left")],
        solver={"eta0": 0.5}, flat={"formulation": "transform"})


def test_built_game_is_the_file(source_dir):
    file_spec = json.loads((source_dir / "scenarios" / "two_unicycles.json").read_text())
    built = two_unicycles()
    assert built.to_dict() == file_spec
    for solver in ("baseline", "flat"):
        mine = flinq.solve(built, solver=solver)
        theirs = flinq.solve(flinq.bundled("two_unicycles"), solver=solver)
        np.testing.assert_array_equal(mine.states, theirs.states)
        np.testing.assert_array_equal(mine.controls, theirs.controls)
        assert mine.status == theirs.status


def test_polylines_and_numpy_values_in_a_built_game(tmp_path):
    road = np.column_stack([np.linspace(-20.0, 60.0, 9), np.zeros(9)])
    built = flinq.Game(
        name="lane_change", dt=0.1, horizon=40, polylines={"road": road, "left": road + [0, 3.5]},
        players=[flinq.player("car", flinq.CAR_6D, {"px": 0, "py": 0, "v": np.float64(8)}, [
            flinq.lane_center(5, "left"),
            flinq.lane_boundary(50, "road", offset=-5, side="below"),
            flinq.route_progress(1, "left", speed=8),
            flinq.semiquadratic(10, "v", threshold=12, side="above"),
            flinq.quadratic(10, ["omega", "jerk"], on="input"),
        ], inter_axle_length=3.0)])
    written = {
        "name": "lane_change", "dt": 0.1, "horizon": 40,
        "polylines": {"road": [[x, 0.0] for x in np.linspace(-20.0, 60.0, 9).tolist()],
                      "left": [[x, 3.5] for x in np.linspace(-20.0, 60.0, 9).tolist()]},
        "players": [{
            "name": "car", "model": "Car6D", "initial_state": {"px": 0, "py": 0, "v": 8.0},
            "inter_axle_length": 3.0,
            "costs": [
                {"kind": "lane_center", "weight": 5, "polyline": "left"},
                {"kind": "lane_boundary", "weight": 50, "polyline": "road", "offset": -5,
                 "side": "below"},
                {"kind": "route_progress", "weight": 1, "polyline": "left", "speed": 8},
                {"kind": "semiquadratic", "weight": 10, "dim": "v", "threshold": 12,
                 "side": "above"},
                {"kind": "quadratic", "weight": 10, "dims": ["omega", "jerk"], "on": "input"},
            ]}]}
    path = tmp_path / "lane_change.json"
    path.write_text(json.dumps(written))
    for solver in ("baseline", "flat"):
        mine = flinq.solve(built, solver=solver)
        theirs = flinq.solve(flinq.load(path), solver=solver)
        assert mine.iterations == theirs.iterations
        np.testing.assert_array_equal(mine.states, theirs.states)
    assert built.players[0].state_names == ("px", "py", "theta", "phi", "v", "accel")
