"""A game built with the package's helpers is the scenario file written out by hand: unicycles,
a car on polylines, and linear models (named double integrators, and A, B given) whose solve is
the LQ equilibrium computed here."""

import json
import math

import numpy as np

import flinq


def unicycle(name, initial_state, finish_x, side, lane_y, other):
    return flinq.player(name, flinq.UNICYCLE_4D, initial_state, [
        flinq.semiquadratic(10, "px", finish_x, side, name="goal", start_time=4),
        flinq.quadratic(5, ["py"], nominal=lane_y, name="lane"),
        flinq.quadratic(1, ["v"], nominal=2, name="speed"),
        flinq.proximity(20, other, threshold=2, name=f"proximity_{other}"),
        flinq.quadratic(10, ["omega"], on="input", name="turn_rate"),
        flinq.quadratic(1, ["accel"], on="input", name="acceleration"),
    ])


def two_unicycles() -> flinq.Game:
    return flinq.Game(
        name="two_unicycles",
        description="Two unicycles drive towards each other in the two lanes of a straight "
                    "road, pass, and each drives past the other's start (a first game to copy).",
        dt=0.1, horizon=50,
        players=[unicycle("left", {"px": 0, "py": 0.5, "theta": 0, "v": 2}, 10, "below", 1,
                          "right"),
                 unicycle("right", {"px": 10, "py": -0.5, "theta": math.pi, "v": 2}, 0, "above",
                          -1, "left")],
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


def double_integrator_game(model) -> flinq.Game:
    """tests/scenarios/data/lq_game_double_integrators.json, each player made by `model`."""
    return flinq.Game(
        name="lq_game_double_integrators",
        description="Two double integrators on a line: the pursuer wants to be where the evader "
                    "is, the evader wants to stay home and match the pursuer's speed.",
        dt=0.1, horizon=40,
        players=[model("pursuer", [0, 1], [
                     flinq.quadratic(1, ["p"], other="evader", name="catch"),
                     flinq.quadratic(0.1, ["v"], name="speed"),
                     flinq.quadratic(1, ["a"], on="input", name="thrust")]),
                 model("evader", [2, 0], [
                     flinq.quadratic(0.5, ["p"], name="home"),
                     flinq.quadratic(0.2, ["v"], other="pursuer", name="match"),
                     flinq.quadratic(2, ["a"], on="input", name="thrust")])],
        solver={"eta0": 1, "epsilon": 1000, "tolerance": 1e-10, "max_iterations": 10})


def named_double_integrator(name, start, costs):
    return flinq.player(name, flinq.DOUBLE_INTEGRATOR, {"p": start[0], "v": start[1]}, costs)


def linear_double_integrator(name, start, costs):
    """ẋ = Ax + Bu with A, B of p̈ = a: RK4 integrates it exactly under a held input. Its
    states and input are x0, x1 and u0, so the terms are renamed."""
    names = {"p": "x0", "v": "x1", "a": "u0"}
    costs = [{**term, "dims": [names[d] for d in term["dims"]]} for term in costs]
    return flinq.linear_player(name, np.array([[0.0, 1.0], [0.0, 0.0]]), [[0], [1]], start,
                               costs)


def coupled_riccati_equilibrium(x0, K=40, dt=0.1):
    """The feedback Nash equilibrium of the two-player game by its coupled Riccati recursion
    (as tests/scenarios/lq_scenario_test.cpp derives it), from the game's numbers alone:
    x = (p1, v1, p2, v2), the exact discretization of p̈ = a, Q_i from the quadratic terms."""
    A = np.eye(4)
    A[0, 1] = A[2, 3] = dt
    B = [np.array([[dt * dt / 2], [dt], [0], [0]]), np.array([[0], [0], [dt * dt / 2], [dt]])]
    Q1 = np.zeros((4, 4))
    Q1[0, 0] = Q1[2, 2] = 1
    Q1[0, 2] = Q1[2, 0] = -1  # ½(p1 − p2)²
    Q1[1, 1] = 0.1
    Q2 = np.zeros((4, 4))
    Q2[2, 2] = 0.5
    Q2[1, 1] = Q2[3, 3] = 0.2
    Q2[1, 3] = Q2[3, 1] = -0.2  # ½·0.2 (v2 − v1)²
    Q, R = [Q1, Q2], [1.0, 2.0]
    Z, gains = [Q1, Q2], [None] * K
    for k in reversed(range(K)):
        lhs = np.block([[R[i] * np.eye(1) * (i == j) + B[i].T @ Z[i] @ B[j] for j in range(2)]
                        for i in range(2)])
        rhs = np.vstack([B[i].T @ Z[i] @ A for i in range(2)])
        P = np.linalg.solve(lhs, rhs)
        gains[k] = P
        F = A - B[0] @ P[:1] - B[1] @ P[1:]
        Z = [Q[i] + R[i] * P[i:i + 1].T @ P[i:i + 1] + F.T @ Z[i] @ F for i in range(2)]
    states, controls = [np.asarray(x0, dtype=float)], []
    for k in range(K):
        u = -gains[k] @ states[-1]
        controls.append(u)
        states.append(A @ states[-1] + B[0] @ u[:1] + B[1] @ u[1:])
    return np.array(states), np.array(controls)


def test_a_built_linear_game_is_the_file_and_its_lq_equilibrium(source_dir):
    data = source_dir / "tests" / "scenarios" / "data"
    file_spec = json.loads((data / "lq_game_double_integrators.json").read_text())
    named = double_integrator_game(named_double_integrator)
    assert named.to_dict() == file_spec
    from_file = flinq.solve(flinq.load(data / "lq_game_double_integrators.json"), "baseline")
    built = flinq.solve(named, "baseline")
    np.testing.assert_array_equal(built.states, from_file.states)
    np.testing.assert_array_equal(built.controls, from_file.controls)
    states, controls = coupled_riccati_equilibrium([0, 1, 2, 0])
    # A, B given: the same game in the Linear model's names.
    linear = double_integrator_game(linear_double_integrator)
    assert [p.state_names for p in linear.players] == [("x0", "x1")] * 2
    assert linear.to_dict()["players"][0]["A"] == [[0.0, 1.0], [0.0, 0.0]]
    for result in (built, flinq.solve(linear, "baseline")):
        assert result.converged, result.message
        np.testing.assert_allclose(result.states, states, rtol=0, atol=1e-8)
        np.testing.assert_allclose(result.controls, controls, rtol=0, atol=1e-8)
    assert linear.flat_unavailable and "pursuer" in linear.flat_unavailable


def test_a_built_discrete_linear_player_is_the_file_and_its_batch_lqr(source_dir):
    path = source_dir / "tests" / "scenarios" / "data" / "lqr_linear.json"
    A, B = np.array([[1, 0.1], [0, 1]]), np.array([[0.005], [0.1]])
    built = flinq.Game(
        name="lqr_linear",
        description="One player, a discrete-time double integrator given by A and B: LQR to a "
                    "set point.",
        dt=0.1, horizon=30,
        players=[flinq.linear_player("cart", A, B, {"x0": -1, "x1": 0.5}, [
            flinq.quadratic(2, ["x0"], nominal=1, name="position"),
            flinq.quadratic(0.5, ["x1"], name="velocity"),
            flinq.quadratic(0.1, ["u0"], on="input", name="force")], time="discrete")],
        solver={"eta0": 1, "epsilon": 1000, "tolerance": 1e-10, "max_iterations": 10})
    assert built.to_dict() == json.loads(path.read_text())
    # The LQR by batch least squares: X = Φ x0 + Γ U, J = ½ Σ_k (X_k − X̄)ᵀ Q (X_k − X̄) + ½ r UᵀU.
    K, x0 = 30, np.array([-1.0, 0.5])
    Phi = np.vstack([np.linalg.matrix_power(A, k) for k in range(K + 1)])
    Gamma = np.zeros((2 * (K + 1), K))
    for k in range(K + 1):
        for j in range(k):
            Gamma[2 * k:2 * k + 2, j:j + 1] = np.linalg.matrix_power(A, k - 1 - j) @ B
    Qbar = np.kron(np.eye(K + 1), np.diag([2.0, 0.5]))
    Xbar = np.tile([1.0, 0.0], K + 1)
    U = -np.linalg.solve(Gamma.T @ Qbar @ Gamma + 0.1 * np.eye(K),
                         Gamma.T @ Qbar @ (Phi @ x0 - Xbar))
    X = (Phi @ x0 + Gamma @ U).reshape(K + 1, 2)
    for game in (built, flinq.load(path)):
        result = flinq.solve(game, "baseline")
        assert result.converged, result.message
        np.testing.assert_allclose(result.controls[:, 0], U, rtol=0, atol=1e-8)
        np.testing.assert_allclose(result.states, X, rtol=0, atol=1e-8)
    # A vector initial state names x0, x1.
    vector_start = flinq.linear_player("cart", A, B, np.array([-1.0, 0.5]), [])
    assert vector_start["initial_state"] == {"x0": -1.0, "x1": 0.5}


def test_the_documented_lq_example_runs(source_dir, capsys):
    """docs/python.md's LQ game, as written there."""
    text = (source_dir / "docs" / "python.md").read_text()
    example = text.split("An LQ game in Python:", 1)[1].split("```python\n", 1)[1]
    exec(compile(example.split("```", 1)[0], "docs/python.md", "exec"), {})
    assert capsys.readouterr().out == "converged\n"
