"""Every bundled game solved in Python gives what `flinq solve -o` writes, to the last bit:
both run the same library code, and the result file's numbers round-trip exactly."""

import numpy as np
import pytest

import flinq


def rows(values) -> np.ndarray:
    """A JSON list of rows (null for a non-finite number) as a float array."""
    return np.array([[np.nan if v is None else v for v in row] for row in values], dtype=float)


@pytest.mark.parametrize("solver", ["baseline", "flat"])
@pytest.mark.parametrize("name", flinq.bundled_names())
def test_bundled_game_matches_cli(name, solver, cli_result):
    expected = cli_result(name, solver)
    result = flinq.solve(flinq.bundled(name), solver=solver)

    assert result.status == expected["status"]
    assert result.message == expected["message"]
    assert result.iterations == expected["iterations"]
    assert result.returned_iteration == expected["returned_iteration"]
    assert result.saddle_escapes == expected["saddle_escapes"]
    assert result.failed_iteration == expected.get("failed_iteration")
    assert result.minimum_distance == expected["minimum_distance"]
    assert result.options["eta0"] == expected["options"]["eta0"]
    assert result.options["epsilon"] == expected["options"]["epsilon"]
    assert len(result.players) == len(expected["players"])
    for mine, theirs in zip(result.players, expected["players"]):
        assert mine.name == theirs["name"]
        assert mine.model == theirs["model"]
        assert list(mine.state_names) == theirs["state_names"]
        assert list(mine.input_names) == theirs["input_names"]
        np.testing.assert_array_equal(mine.states, rows(theirs["states"]))
        np.testing.assert_array_equal(mine.controls, rows(theirs["controls"]))
        assert mine.cost == theirs["cost"]  # J_i of the original game, for both solvers
        assert mine.solver_cost == theirs.get("flat_game_cost", theirs["cost"])
        assert mine_stationarity(result, mine) == theirs["stationarity"]
        if solver == "flat":
            np.testing.assert_array_equal(mine.solver_states, rows(theirs["flat_states"]))
            np.testing.assert_array_equal(mine.solver_controls, rows(theirs["flat_controls"]))
    log_costs = rows([entry["costs"] for entry in expected["log"]])
    np.testing.assert_array_equal(result.log.stationarity,
                                  rows([entry["stationarity"] for entry in expected["log"]]))
    np.testing.assert_array_equal(result.log.costs, log_costs)
    np.testing.assert_array_equal(result.log.iteration, [e["iteration"] for e in expected["log"]])
    np.testing.assert_array_equal(result.log.step, [e["step"] for e in expected["log"]])
    np.testing.assert_array_equal(result.log.backtracks, [e["backtracks"] for e in expected["log"]])


def mine_stationarity(result, player):
    """The player's σ_i at the returned iterate as the result file writes it (NaN: null)."""
    value = float(result.stationarity[result.players.index(player)])
    return None if np.isnan(value) else value


def test_certificate_matches_cli(cli_result):
    expected = cli_result("two_unicycles", "baseline", "--certify")["certificate"]
    certificate = flinq.certify(flinq.solve("two_unicycles", solver="baseline"))
    assert certificate.certified == expected["certified"]
    assert certificate.max_relative_gap == expected["max_relative_gap"]
    assert certificate.relative_gap_threshold == expected["relative_gap_threshold"]
    for mine, theirs in zip(certificate.players, expected["players"], strict=True):
        assert mine.name == theirs["name"]
        assert mine.nash_gap == theirs["nash_gap"]
        assert mine.best_response_cost == theirs["best_response_cost"]
        assert mine.residual == theirs["residual"]
        assert mine.status == theirs["status"]


def test_with_options_are_the_clis_flags(cli_result):
    flags = {"solver.step_growth": 1, "solver.convexify_steps": True,
             "flat.drop_control_state_terms": True}
    expected = cli_result("two_unicycles", "flat", "--step-growth", "1", "--convexify-steps",
                          "--drop-control-state-terms")
    game = flinq.bundled("two_unicycles").with_options(flags)
    result = flinq.solve(game, solver="flat")
    default = flinq.solve("two_unicycles", solver="flat")
    assert result.iterations == expected["iterations"] != default.iterations
    assert expected["options"]["step_growth"] == 1 and expected["options"]["convexify_steps"]
    for mine, theirs in zip(result.players, expected["players"], strict=True):
        np.testing.assert_array_equal(mine.states, rows(theirs["states"]))
    assert game.to_dict()["solver"]["convexify_steps"] is True
