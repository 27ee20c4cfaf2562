"""The package's results: shapes, dtypes, player slices, x0 and warm starts, and the stubs."""

import ast
import pathlib

import numpy as np
import pytest

import flinq
from flinq import _flinq


@pytest.fixture(scope="module", params=["baseline", "flat"])
def intersection(request):
    return flinq.solve(flinq.bundled("intersection"), solver=request.param)


def test_shapes_and_dtypes(intersection):
    r = intersection
    game = r.game
    K, n, m, N = game.horizon, game.state_dim, game.input_dim, len(game.players)
    expected = {"states": (K + 1, n), "controls": (K, m), "solver_states": (K + 1, n),
                "solver_controls": (K, m), "feedback_gains": (K, m, n), "alpha": (K, m),
                "solver_costs": (N,), "initial_state": (n,)}
    for field, shape in expected.items():
        array = getattr(r, field)
        assert array.shape == shape, field
        assert array.dtype == np.float64, field
        assert not array.flags.writeable, field
    entries = r.log.iteration.shape[0]
    assert entries >= 1
    assert r.log.costs.shape == (entries, N)
    for field in ("step", "change", "time_s"):
        assert getattr(r.log, field).shape == (entries,)
        assert getattr(r.log, field).dtype == np.float64
    assert r.log.iteration.dtype == np.int64 and r.log.backtracks.dtype == np.int64
    np.testing.assert_array_equal(r.log.costs[-1], r.solver_costs)
    assert set(r.phase_times_s) == {"linearize", "quadraticize", "lq_solve", "line_search", "costs"}
    assert r.converged and r.status == "converged"


def test_player_slices_are_the_joint_arrays(intersection):
    r = intersection
    assert sum(p.states.shape[1] for p in r.players) == r.game.state_dim
    for info, p in zip(r.game.players, r.players, strict=True):
        assert p.name == info.name
        np.testing.assert_array_equal(p.states, r.states[:, info.states])
        np.testing.assert_array_equal(p.controls, r.controls[:, info.inputs])
        assert p.feedback_gains.shape == (r.game.horizon, len(info.input_names), r.game.state_dim)
        np.testing.assert_array_equal(p.feedback_gains, r.feedback_gains[:, info.inputs, :])
        assert np.shares_memory(p.states, r.states)
        assert r.player(info.name) is p
    with pytest.raises(KeyError, match="no player"):
        r.player("nobody")


def test_costs_of_the_original_game(intersection):
    r = intersection
    assert np.all(np.isfinite(r.costs))
    if r.solver == "baseline":
        np.testing.assert_array_equal(r.costs, r.solver_costs)
    else:  # the flat game's own cost is another function of the same trajectory
        assert not np.array_equal(r.costs, r.solver_costs)
    assert r.converged and np.all(r.stationarity <= r.options["stationarity_tolerance"])


def test_states_start_at_x0_and_roll_out_for_the_baseline():
    game = flinq.bundled("two_unicycles")
    x0 = game.initial_state + np.array([0.3, -0.2, 0.05, 0.4, -0.1, 0.2, -0.05, 0.3])
    r = flinq.solve(game, solver="baseline", x0=x0)
    np.testing.assert_array_equal(r.initial_state, x0)
    np.testing.assert_array_equal(r.states[0], x0)  # x0 goes through JSON text exactly
    assert not np.array_equal(r.states, flinq.solve(game, solver="baseline").states)


@pytest.mark.parametrize("solver", ["baseline", "flat"])
def test_gains_are_the_sensitivity_of_the_equilibrium(solver):
    """Re-solving from x0 + δ moves u_0 (z_0) by about −P_0 δ in the solver's coordinates.
    Only about: the LQ game the gains solve freezes the other players' strategies at their
    linearization (measured: 5–18 % off for a few δ; with the players' gain rows swapped,
    ≥ 46 %)."""
    game = flinq.bundled("two_unicycles")
    # A fixed point to 1e-9: the paper's fixed-η iteration contracts to it.
    tight = dict(tolerance=1e-9, max_iterations=2000, paper_protocol=True)
    nominal = flinq.solve(game, solver=solver, **tight)
    assert nominal.converged
    delta = 1e-4 * np.random.default_rng(7).standard_normal(game.state_dim)
    moved = flinq.solve(game, solver=solver, x0=game.initial_state + delta, **tight)
    assert moved.converged
    dx = moved.solver_states[0] - nominal.solver_states[0]
    du = moved.solver_controls[0] - nominal.solver_controls[0]
    predicted = -nominal.feedback_gains[0] @ dx
    assert np.linalg.norm(du - predicted) <= 0.3 * np.linalg.norm(du)


def test_warm_start_from_a_converged_result_stops_at_once():
    game = flinq.bundled("two_unicycles")
    cold = flinq.solve(game, solver="flat")
    warm = flinq.solve(game, solver="flat", warm_start=cold)
    assert warm.converged
    assert warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.states, cold.states, atol=0.1)


def test_solve_accepts_names_paths_and_dicts(source_dir):
    by_name = flinq.solve("two_unicycles", solver="baseline")
    path = source_dir / "scenarios" / "two_unicycles.json"
    by_path = flinq.solve(path, solver="baseline")
    by_dict = flinq.solve(flinq.load(path).to_dict(), solver="baseline")
    np.testing.assert_array_equal(by_name.states, by_path.states)
    np.testing.assert_array_equal(by_name.states, by_dict.states)
    assert by_path.game.source == str(path)
    assert by_dict.game.source == "<dict>"


def test_options_override_the_game():
    r = flinq.solve("two_unicycles", solver="flat", max_iterations=2, eta0=0.3)
    assert r.status == "max_iterations" and r.iterations == 2
    assert r.options["eta0"] == 0.3 and r.options["max_iterations"] == 2


def test_stubs_name_the_extension():
    stub = pathlib.Path(flinq.__file__).with_name("_flinq.pyi")
    tree = ast.parse(stub.read_text())
    stubbed = {node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
    public = {name for name in dir(_flinq) if not name.startswith("_")}
    assert stubbed == public
