"""flinq.Planner, the receding-horizon planner of docs/mpc.md: a replan from the predicted
state, the plan's shapes, a closed loop against `flinq mpc`, bad arguments, the GIL; and
flinq.closed_loop against `flinq mpc -o -`."""

import json

import numpy as np
import pytest

import flinq

SOLVERS = ("baseline", "flat")


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("name", flinq.bundled_names())
def test_a_shrinking_replan_from_the_predicted_state_converges_within_two_iterations(name, solver):
    """Time consistency (docs/mpc.md): the tail of a converged plan passes the stationarity
    test again from its own predicted state. For a receding horizon the game moves with the
    horizon, and this does not hold."""
    game = flinq.bundled(name)
    planner = flinq.Planner(game, solver, horizon="shrinking")
    t0, dt = game.initial_time, game.dt
    plan = planner.plan(t0, game.initial_state)
    assert plan.status == "converged"
    for s in (1, 3, 10):
        predicted = plan.states[s - plan.start_step]
        plan = planner.plan(t0 + s * dt, predicted)
        assert plan.status == "converged", (s, plan.solve_status)
        assert plan.iterations <= 2, f"{plan.iterations} iterations at step {s}"
        assert plan.start_step == s and plan.horizon == game.horizon - s


@pytest.mark.parametrize("solver", SOLVERS)
def test_the_plan_has_the_documented_shapes(solver):
    game = flinq.bundled("intersection")
    n, m, N, K = game.state_dim, game.input_dim, len(game.players), game.horizon
    planner = flinq.Planner(game, solver, budget_ms=50)
    assert planner.options["max_time_s"] == 1e-3 * 50 and planner.budget_margin_s == 0
    plan = planner.plan(game.initial_time, game.initial_state)
    # The replans keep the cold LQ-solve time per iteration free (docs/mpc.md, "The budget").
    margin = planner.budget_margin_s
    assert 0 < margin < 1e-3 * 50
    assert planner.options["max_time_s"] == 1e-3 * 50 - margin
    # ... the cold solve's longest piece of work, which its plan reports with its message.
    assert margin == min(plan.longest_piece_s, 1e-3 * 50 / 2)
    assert plan.message == "every player is stationary to the tolerance and the step is small"
    shapes = {"states": (K + 1, n), "solver_states": (K + 1, n), "controls": (K, m),
              "solver_controls": (K, m), "feedback_gains": (K, m, n), "stationarity": (N,)}
    for field, shape in shapes.items():
        array = getattr(plan, field)
        assert array.shape == shape and array.dtype == np.float64, field
        assert not array.flags.writeable, field
    assert plan.horizon == K and plan.start_step == 0 and plan.start_time == game.initial_time
    assert np.array_equal(plan.states[0], game.initial_state)
    for info, p in zip(game.players, plan.players, strict=True):
        assert p.name == info.name
        assert np.shares_memory(p.states, plan.states)
        assert np.array_equal(p.states, plan.states[:, info.states])
        assert np.array_equal(p.controls, plan.controls[:, info.inputs])
        assert np.array_equal(p.feedback_gains, plan.feedback_gains[:, info.inputs, :])
    # Each step's input is the plan's strategy at its own nominal state: for the baseline,
    # whose coordinates are x and u, exactly û_k.
    if solver == "baseline":
        assert np.array_equal(plan.controls, plan.solver_controls)
    later = planner.plan(game.initial_time + 2 * game.dt, plan.states[2])
    assert later.horizon == K and later.start_step == 2 and later.states.shape == (K + 1, n)
    # The thread's CPU time is the replan's, a part of its wall time (to the clocks' rounding).
    assert 0 < later.cpu_time_s <= later.latency_s + 1e-3
    assert later.cpu_deadline_met is True
    assert plan.cold_start is True and later.cold_start is False  # a warm replan


@pytest.mark.parametrize("name, solver", [("two_unicycles", "baseline"),
                                          ("two_unicycles", "flat"), ("intersection", "flat")])
def test_a_closed_loop_replays_flinq_mpc(cli, name, solver):
    """`flinq mpc` without budget or noise is deterministic: fed the CLI's realized states, a
    Python planner makes the same replans and applies the same inputs, bit for bit."""
    replan_every, duration = 2, 1.0
    done = cli("mpc", name, "--solver", solver, "--duration", str(duration),
               "--replan-every", str(replan_every), "-o", "-")
    assert done.returncode == 0, done.stderr
    (run,) = json.loads(done.stdout)["runs"]
    game = flinq.bundled(name)
    planner = flinq.Planner(game, solver)
    states, controls = np.array(run["states"]), np.array(run["controls"])
    replans = iter(run["replans"])
    assert len(controls) == round(duration / game.dt)
    for k, (x, u) in enumerate(zip(states, controls)):
        t = game.initial_time + k * game.dt
        if k % replan_every == 0:
            plan, expected = planner.plan(t, x), next(replans)
            assert (plan.start_step, plan.start_time) == (expected["step"], expected["t"])
            assert plan.status == expected["status"]
            assert plan.solve_status == expected["solve_status"]
            assert plan.iterations == expected["iterations"]
            assert plan.stationarity.max() == expected["stationarity"]
        assert np.array_equal(planner.control(t, x), u), f"step {k}"
    assert next(replans, None) is None


@pytest.mark.parametrize("name, solver, perturb, disturbance, seed",
                         [("two_unicycles", "baseline", 0, 0, 0), ("intersection", "flat", 0.5, 0.3, 5)])
def test_closed_loop_is_flinq_mpc_run_zero(cli, name, solver, perturb, disturbance, seed):
    """flinq.closed_loop from the CLI's start, with its noise and seed and no budget, executes
    the same run: every state, input and replan equal, bit for bit."""
    duration, replan_every = 1.0, 2
    done = cli("mpc", name, "--solver", solver, "--duration", str(duration),
               "--replan-every", str(replan_every), "--perturb", str(perturb),
               "--disturbance", str(disturbance), "--seed", str(seed), "-o", "-")
    assert done.returncode == 0, done.stderr
    (run,) = json.loads(done.stdout)["runs"]
    game = flinq.bundled(name)
    x0 = np.array(run["initial_state"])
    assert np.array_equal(x0, game.initial_state) == (perturb == 0)
    loop = flinq.closed_loop(game, solver, x0=x0, duration=duration, replan_every=replan_every,
                             disturbance=disturbance, seed=seed)
    M, n, m = round(duration / game.dt), game.state_dim, game.input_dim
    assert loop.states.shape == (M + 1, n) and loop.controls.shape == (M, m)
    assert loop.times.shape == (M + 1,) and loop.times[0] == game.initial_time
    for field in ("states", "controls", "times", "open_loop_states", "realized_costs"):
        assert not getattr(loop, field).flags.writeable, field
    np.testing.assert_array_equal(loop.initial_state, x0)
    np.testing.assert_array_equal(loop.states, np.array(run["states"]))
    np.testing.assert_array_equal(loop.controls, np.array(run["controls"]))
    replans = loop.replans
    assert len(replans.step) == len(run["replans"]) == M // replan_every
    for r, expected in enumerate(run["replans"]):
        assert (replans.step[r], replans.time_s[r]) == (expected["step"], expected["t"])
        assert replans.status[r] == expected["status"]
        assert replans.solve_status[r] == expected["solve_status"]
        assert replans.iterations[r] == expected["iterations"]
        assert replans.stationarity[r] == expected["stationarity"]
        assert replans.deadline_met[r] == expected["deadline_met"]
        assert replans.cold_start[r] == expected["cold_start"]
        assert replans.message[r] == expected["message"]
        assert replans.longest_piece_s[r] > 0
        assert replans.latency_s[r] > 0 and replans.cpu_time_s[r] > 0
    assert replans.cpu_deadline_met.all()  # no budget
    assert replans.deadline_misses == replans.preempted_misses == 0
    costs = [run["realized_costs"][p.name] for p in game.players]
    np.testing.assert_array_equal(loop.realized_costs, costs)
    assert loop.minimum_distance == run["minimum_distance_m"]
    assert loop.open_loop_deviation == run["open_loop_deviation_m"]
    assert not loop.aborted and loop.abort_reason == run["abort_reason"] == ""
    # The first plan is a cold solve from x0: its path is the open-loop one.
    np.testing.assert_array_equal(loop.open_loop_states,
                                  flinq.Planner(game, solver).plan(game.initial_time, x0).states)


def test_replan_log_counts_misses_as_the_cli_summary_does():
    """deadline_misses and preempted_misses count the replans after the first (the cold plan
    has its own budget): a miss is preempted when the replan's CPU time met the budget."""
    met = np.array([False, True, False, False, True])
    cpu_met = np.array([False, True, True, False, True])
    five = np.arange(5)
    log = flinq.ReplanLog(step=five, time_s=0.1 * five, latency_s=np.full(5, 0.02),
                          iterations=five, status=("converged",) * 5,
                          solve_status=("converged",) * 5, stationarity=np.zeros(5),
                          deadline_met=met, cpu_time_s=np.full(5, 0.01),
                          cpu_deadline_met=cpu_met, cold_start=~cpu_met,
                          longest_piece_s=np.full(5, 1e-3), message=("converged",) * 5)
    assert log.deadline_misses == 2 and log.preempted_misses == 1
    assert log.cold_starts == 1  # the first, cold plan is not counted


def test_closed_loop_bad_arguments_raise_value_errors_naming_them():
    game = flinq.bundled("two_unicycles")
    for keys, named in [({"replan_every": 0}, "replan_every must be an integer 1 … 49"),
                        ({"replan_every": 50}, "replan_every must be"),
                        ({"replan_every": 1.5}, "replan_every must be"),
                        ({"duration": 0}, "duration must be a positive number"),
                        ({"duration": float("inf")}, "duration must be"),
                        ({"duration": 0.01}, "duration must cover at least one step"),
                        ({"duration": 100, "horizon": "shrinking"},
                         "duration must not exceed K·dt = 5.0 s with horizon='shrinking'"),
                        ({"disturbance": -1}, "disturbance must be a finite number >= 0"),
                        ({"seed": -1}, "seed must be an integer"),
                        ({"budget_ms": 0}, "budget_ms must be"),
                        ({"x0": np.zeros(3)}, "x0 must be a finite state of size 8"),
                        ({"horizon": "fixed"}, "horizon must be")]:
        with pytest.raises(ValueError, match=named):
            flinq.closed_loop(game, "baseline", **keys)
    with pytest.raises(TypeError, match="unknown option 'max_time_s'"):
        flinq.closed_loop(game, max_time_s=0.02)


def test_bad_arguments_raise_value_errors_naming_them():
    game = flinq.bundled("two_unicycles")
    for keys, named in [({"solver": "fast"}, "solver must be"),
                        ({"horizon": "fixed"}, "horizon must be"),
                        ({"time_reference": "relative"}, "time_reference must be"),
                        ({"budget_ms": 0}, "budget_ms must be"),
                        ({"budget_ms": -5.0}, "budget_ms must be"),
                        ({"budget_ms": float("nan")}, "budget_ms must be"),
                        ({"budget_ms": "20"}, "budget_ms must be"),
                        ({"first_budget_ms": 0}, "first_budget_ms must be"),
                        ({"eta0": 2.0}, "eta0")]:
        with pytest.raises(ValueError, match=named):
            flinq.Planner(game, **keys)
    with pytest.raises(TypeError, match="unknown option 'max_time_s'; its options are eta0"):
        flinq.Planner(game, max_time_s=0.02)

    planner = flinq.Planner(game, "baseline")
    with pytest.raises(ValueError, match="t = 0 is outside the current plan"):
        planner.control(0.0, game.initial_state)
    with pytest.raises(ValueError, match="x_measured must be a finite state of size 8"):
        planner.plan(0.0, game.initial_state[:3])
    with pytest.raises(ValueError, match="x_measured must be a finite state"):
        planner.plan(0.0, np.full(8, np.nan))
    with pytest.raises(ValueError, match=r"x_measured must be a vector of 8 numbers, .*\(2, 4\)"):
        planner.plan(0.0, np.zeros((2, 4)))
    plan = planner.plan(0.0, game.initial_state)
    with pytest.raises(ValueError, match=r"t = 0\.05 is not on the plan grid"):
        planner.plan(0.05, plan.states[0])
    with pytest.raises(ValueError, match=r"t = -0\.1 is outside the previous plan"):
        planner.plan(-0.1, plan.states[0])
    with pytest.raises(ValueError, match="x must be a finite state of size 8"):
        planner.control(0.0, game.initial_state[:4])
    with pytest.raises(ValueError, match=r"t = 100 is outside the current plan"):
        planner.control(100.0, game.initial_state)


def test_a_plan_lets_other_threads_run(assert_lets_other_threads_run):
    spec = flinq.bundled("two_unicycles").to_dict()
    spec["horizon"] = 2000  # a cold plan of a second or so
    planner = flinq.Planner(flinq.Game(spec), "baseline", max_iterations=20)
    assert_lets_other_threads_run(lambda: planner.plan(0.0, planner.game.initial_state))


def test_the_documented_example_runs(source_dir, capsys):
    """docs/python.md's planner example, as written there."""
    text = (source_dir / "docs" / "python.md").read_text()
    section = text.split("## Planning in a receding horizon", 1)[1]
    example = section.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(example, "docs/python.md", "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    game = flinq.bundled("intersection")
    K, n, m = game.horizon, game.state_dim, game.input_dim
    assert len(lines) == 6 and lines[-1] == f"{(K + 1, n)} {(K, m)} {(K, m, n)} {(m,)}"


def test_the_documented_closed_loop_example_runs(source_dir, capsys):
    """docs/python.md's closed loop, as written there: 20 steps, replanned every other one."""
    text = (source_dir / "docs" / "python.md").read_text()
    example = text.split("`ClosedLoop` holds", 1)[1].split("```python\n", 1)[1]
    exec(compile(example.split("```", 1)[0], "docs/python.md", "exec"), {})
    out = capsys.readouterr().out
    assert out.startswith("(21, 8) 10 ") and out.endswith(" ms\n"), out
