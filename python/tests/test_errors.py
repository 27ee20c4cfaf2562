"""Bad input raises a Python exception with the library's message: a scenario error is a
ValueError (flinq.ScenarioError) naming the JSON path, as `flinq solve` prints it."""

import json

import numpy as np
import pytest

import flinq


def two_unicycles(source_dir) -> dict:
    return json.loads((source_dir / "scenarios" / "two_unicycles.json").read_text())


def test_scenario_error_names_the_json_path(source_dir):
    spec = two_unicycles(source_dir)
    spec["players"][1]["costs"][2]["weight"] = -1
    with pytest.raises(flinq.ScenarioError) as error:
        flinq.Game(spec)
    assert isinstance(error.value, ValueError)
    assert str(error.value).startswith("<dict>: players[1].costs[2].weight: ")


def test_messages_are_the_clis(source_dir, tmp_path, cli):
    spec = two_unicycles(source_dir)
    spec["players"][0]["costs"][0]["wieght"] = spec["players"][0]["costs"][0].pop("weight")
    spec["players"][1]["model"] = "Bicycle"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(spec))
    with pytest.raises(ValueError) as error:
        flinq.load(path)
    done = cli("solve", str(path))
    assert done.returncode == 2
    message = str(error.value)
    assert "players[0].costs[0]" in message and "players[1].model" in message
    # The CLI prints each of the message's lines as an error.
    assert all("error: " + line + "\n" in done.stderr for line in message.splitlines())


def test_non_finite_numbers_are_reported_at_their_path(source_dir):
    spec = two_unicycles(source_dir)
    spec["players"][0]["initial_state"]["v"] = float("nan")
    with pytest.raises(ValueError, match=r"players\[0\]\.initial_state\.v"):
        flinq.Game(spec)
    with pytest.raises(ValueError, match=r"players\[0\]\.initial_state\.px"):
        x0 = flinq.bundled("two_unicycles").initial_state.copy()
        x0[0] = np.inf
        flinq.solve("two_unicycles", x0=x0)


def test_missing_files_and_unknown_games():
    with pytest.raises(ValueError, match="no_such_file.json"):
        flinq.load("no_such_file.json")
    with pytest.raises(ValueError, match=r"no bundled game \"nope\" \(bundled: .*intersection"):
        flinq.bundled("nope")


def test_solver_and_options_are_checked():
    game = flinq.bundled("two_unicycles")
    with pytest.raises(ValueError, match='solver must be "baseline" or "flat", got "fast"'):
        flinq.solve(game, solver="fast")
    with pytest.raises(ValueError, match="eta0"):
        flinq.solve(game, eta0=2.0)
    with pytest.raises(TypeError, match="unknown option 'eta'; its options are eta0"):
        flinq.solve(game, eta=0.5)
    with pytest.raises(TypeError, match="unknown option"):
        flinq.certify(flinq.solve(game, max_iterations=1), max_iters=3)


def test_initial_states_are_checked():
    game = flinq.bundled("two_unicycles")
    with pytest.raises(ValueError, match="initial state: expected 8 entries, got 3"):
        flinq.solve(game, x0=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"x0 must be a vector of 8 numbers, got .* \(2, 4\)"):
        flinq.solve(game, x0=np.zeros((2, 4)))
    singular = game.initial_state.copy()
    singular[3] = 0.0  # the left unicycle stands still: the flat model is singular there
    with pytest.raises(ValueError, match=r"x0 is singular for the flat game: player 0 .*speed 0"):
        flinq.solve(game, solver="flat", x0=singular)


def test_warm_start_must_come_from_the_same_solver():
    baseline = flinq.solve("two_unicycles", solver="baseline", max_iterations=1)
    with pytest.raises(ValueError, match="a warm start must come from the same solver"):
        flinq.solve("two_unicycles", solver="flat", warm_start=baseline)
    with pytest.raises(TypeError, match="warm_start must be a flinq.Result"):
        flinq.solve("two_unicycles", warm_start=baseline.states)


def test_with_options_checks_every_key_as_the_file_would():
    game = flinq.bundled("two_unicycles")
    with pytest.raises(flinq.ScenarioError, match=r'solver: unknown key "speed"'):
        game.with_options({"solver.speed": 1})
    with pytest.raises(flinq.ScenarioError, match=r"solver\.eta0: .*\(0, 1\], got 2"):
        game.with_options({"solver.eta0": 2})
    with pytest.raises(TypeError, match=r"solver\.eta0: expected a bool, a number or a string"):
        game.with_options({"solver.eta0": [0.5]})
    with pytest.raises(TypeError, match="needs a mapping"):
        game.with_options("solver.eta0=0.5")
