"""flinq: Nash equilibria of N-player general-sum differential games (docs/python.md).

A game is a scenario (docs/scenarios.md): a bundled one, a file, or a dict in the file's
format, which `player` and the cost-term functions of flinq.builder, exported here, help to
write. Every game goes through the C++ loader, so a game built here is checked, and reported
on, as a file is.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

from . import _flinq
from ._flinq import ScenarioError
from .builder import (CAR_6D, DOUBLE_INTEGRATOR, LINEAR, POINT_MASS, UNICYCLE_4D, goal,
                      lane_boundary, lane_center, linear_player, player, proximity, quadratic,
                      quadratic_norm, route_progress, semiquadratic, semiquadratic_norm)

__all__ = [
    "Certificate", "ClosedLoop", "Game", "IterationLog", "Plan", "PlanPlayer", "Planner",
    "PlayerCertificate", "PlayerInfo", "PlayerResult", "ReplanLog", "Result", "ScenarioError",
    "bundled", "bundled_names", "certify", "closed_loop", "load", "solve",
    "player", "linear_player", "quadratic", "semiquadratic", "quadratic_norm",
    "semiquadratic_norm", "goal", "lane_center", "lane_boundary", "route_progress", "proximity",
    "CAR_6D", "UNICYCLE_4D", "POINT_MASS", "DOUBLE_INTEGRATOR", "LINEAR",
]


#: Keyword options of `solve`: the scenario file's solver keys that `flinq solve` overrides.
SOLVE_OPTIONS = ("eta0", "epsilon", "tolerance", "stationarity_tolerance", "max_iterations",
                 "max_time_s", "paper_protocol")
#: Solver options of `Planner`: those of `solve` but max_time_s, which the budget sets.
PLANNER_OPTIONS = tuple(option for option in SOLVE_OPTIONS if option != "max_time_s")
#: Keyword options of `certify` (docs/certificate.md).
CERTIFY_OPTIONS = ("max_iterations", "tolerance", "relative_gap_threshold")


def _plain(value: Any) -> Any:
    """`value` as JSON-ready Python: NumPy arrays and scalars become lists and numbers, and a
    non-finite number becomes null, which the loader reports with its JSON path."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _frozen(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


def _check_options(function: str, options: Mapping[str, Any], known: Sequence[str]) -> None:
    for key in options:
        if key not in known:
            raise TypeError(f"{function}() got an unknown option {key!r}; "
                            f"its options are {', '.join(known)}")


@dataclass(frozen=True)
class PlayerInfo:
    """One player of a game: names and where its state and inputs sit in the joint x and u."""
    name: str
    model: str
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    flat_state_names: tuple[str, ...]
    flat_input_names: tuple[str, ...]
    states: slice  #: its rows of x: x[states]
    inputs: slice  #: its rows of u: u[inputs]


class Game:
    """A game ready for both solvers. `Game(spec)` or `Game(**keys)` takes a dict in the
    scenario file's format; `load` and `bundled` read files and the bundled games."""

    def __init__(self, spec: Optional[Mapping[str, Any]] = None, /, *,
                 source: str = "<dict>", **keys: Any) -> None:
        merged = {**(spec or {}), **keys}
        self._set(_flinq.parse(json.dumps(_plain(merged)), source))

    @classmethod
    def _wrap(cls, native: _flinq.NativeGame) -> Game:
        game = cls.__new__(cls)
        game._set(native)
        return game

    def with_options(self, options: Mapping[str, Any]) -> Game:
        """This game with options of its file replaced, as the flinq tool's flags replace them:
        keys "solver.KEY" (both solvers), "flat.solver.KEY" or "flat.KEY" (docs/scenarios.md),
        e.g. {"solver.convexify_steps": True, "flat.formulation": "direct"}. Checked as the
        file's own values; a ScenarioError names the key at fault."""
        if not isinstance(options, Mapping):
            raise TypeError(f"with_options() needs a mapping, got {type(options).__name__}")
        return Game._wrap(_flinq.with_options(self._native, dict(options)))

    def _set(self, native: _flinq.NativeGame) -> None:
        self._native = native
        self._info = native.info()
        _frozen(self._info["initial_state"])
        self._players = tuple(
            PlayerInfo(p["name"], p["model"], tuple(p["state_names"]), tuple(p["input_names"]),
                       tuple(p["flat_state_names"]), tuple(p["flat_input_names"]),
                       slice(p["state_offset"], p["state_offset"] + p["state_dim"]),
                       slice(p["input_offset"], p["input_offset"] + p["input_dim"]))
            for p in self._info["players"])

    @property
    def name(self) -> str:
        return self._info["name"]

    @property
    def description(self) -> str:
        return self._info["description"]

    @property
    def source(self) -> str:
        """The file's path, "<bundled>/NAME", or the `source` given with a dict."""
        return self._info["source"]

    @property
    def dt(self) -> float:
        return self._info["dt"]

    @property
    def horizon(self) -> int:
        """K, the number of steps."""
        return self._info["horizon"]

    @property
    def initial_time(self) -> float:
        """t0, the time of step 0: a planner's first plan is usually at t0."""
        return self._info["initial_time"]

    @property
    def initial_state(self) -> np.ndarray:
        """x0, shape (n,), read-only."""
        return self._info["initial_state"]

    @property
    def flat_unavailable(self) -> Optional[str]:
        """Why the flat solver cannot solve this game, or None when it can."""
        return self._info["flat_unavailable"]

    @property
    def players(self) -> tuple[PlayerInfo, ...]:
        return self._players

    @property
    def state_dim(self) -> int:
        """n, the size of the joint state."""
        return self.initial_state.shape[0]

    @property
    def input_dim(self) -> int:
        """m, the size of the joint input."""
        return self.players[-1].inputs.stop

    def to_dict(self) -> dict[str, Any]:
        """The scenario as a dict in the file's format."""
        return json.loads(self._info["text"])

    def __repr__(self) -> str:
        names = ", ".join(p.name for p in self.players)
        return f"<flinq.Game {self.name!r} ({names}), K={self.horizon}, dt={self.dt}>"


def bundled_names() -> list[str]:
    """The games compiled into flinq (`flinq list`)."""
    return _flinq.bundled_names()


def bundled(name: str) -> Game:
    """A bundled game by name, e.g. "intersection"."""
    return Game._wrap(_flinq.load_bundled(name))


def load(game: Union[str, os.PathLike, Mapping[str, Any]]) -> Game:
    """A scenario file by path (or a bundled game by name, as `flinq solve` resolves it), or
    a dict in the file's format."""
    if isinstance(game, Mapping):
        return Game(game)
    return Game._wrap(_flinq.load(os.fspath(game)))


def _state_vector(argument: str, value: Sequence[float], game: Game) -> np.ndarray:
    vector = np.asarray(value, dtype=float)
    if vector.ndim != 1:
        raise ValueError(f"{argument} must be a vector of {game.state_dim} numbers, "
                         f"got an array of shape {vector.shape}")
    return vector


def _as_game(game: Union[Game, str, os.PathLike, Mapping[str, Any]]) -> Game:
    return game if isinstance(game, Game) else load(game)


@dataclass(frozen=True, eq=False, repr=False)
class IterationLog:
    """One entry per iteration p (entry 0 is the initial rollout), as arrays of length P."""
    iteration: np.ndarray
    costs: np.ndarray  #: (P, N): every player's cost after iteration p
    stationarity: np.ndarray  #: (P, N): every player's σ_i at iterate p (NaN: not evaluated)
    step: np.ndarray  #: accepted step size η (0 for the initial rollout)
    backtracks: np.ndarray
    change: np.ndarray  #: max_k ‖x_k − x̂_k‖∞ of the accepted step
    time_s: np.ndarray  #: wall time since the solve started

    def __repr__(self) -> str:
        return f"<flinq.IterationLog of {len(self.iteration)} entries>"


@dataclass(frozen=True, eq=False, repr=False)
class PlayerResult:
    """One player's share of a result: views of the joint arrays."""
    name: str
    model: str
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    states: np.ndarray  #: (K+1, n_i)
    controls: np.ndarray  #: (K, m_i)
    solver_states: np.ndarray
    solver_controls: np.ndarray
    feedback_gains: np.ndarray  #: (K, m_i, n): P_i,k, in the solver's coordinates
    alpha: np.ndarray  #: (K, m_i)
    solver_cost: float
    cost: float  #: J_i of the original (x, u) game

    def __repr__(self) -> str:
        return f"<flinq.PlayerResult {self.name!r} ({self.model}), cost {self.solver_cost:.6g}>"


@dataclass(frozen=True, eq=False)
class Result:
    """What `solve` returns. Arrays are read-only; rows are steps k."""
    game: Game
    solver: str  #: "flat" or "baseline"
    #: "converged", "max_iterations", "stalled", "saddle_point", "time_limit", …
    status: str
    message: str
    iterations: int
    returned_iteration: int
    #: restarts from a saddle or a stall (docs/algorithm.md); the log is the last run's
    saddle_escapes: int
    failed_iteration: Optional[int]
    solve_time_s: float
    phase_times_s: dict[str, float]
    options: dict[str, Any]  #: the solver options used
    initial_state: np.ndarray  #: x0, (n,)
    states: np.ndarray  #: x_k, (K+1, n), for both solvers
    controls: np.ndarray  #: u_k, (K, m), for both solvers
    solver_states: np.ndarray  #: the solver's own states: ξ for "flat", x for "baseline"
    solver_controls: np.ndarray  #: the solver's own inputs: z for "flat", u for "baseline"
    #: P_k, (K, m, n): the strategies u_k = û_k − P_k (x_k − x̂_k) − α_k in the solver's
    #: coordinates (ξ, z for "flat").
    feedback_gains: np.ndarray
    alpha: np.ndarray  #: α_k, (K, m): zero, the strategies being about the returned trajectory
    solver_costs: np.ndarray  #: J_i of the game the solver solved, (N,)
    costs: np.ndarray  #: J_i of the original (x, u) game, (N,), for both solvers
    #: σ_i at the returned iterate, (N,): docs/algorithm.md, "When a solve is converged"
    stationarity: np.ndarray
    gradient_norms: np.ndarray  #: ‖∇_{u_i} J_i‖₂ with the others' strategies held, (N,)
    minimum_distance: float  #: closest approach of any two players, m
    log: IterationLog
    players: tuple[PlayerResult, ...]
    _native: Any

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    def player(self, name: str) -> PlayerResult:
        """A player's result by name."""
        for p in self.players:
            if p.name == name:
                return p
        raise KeyError(f"no player {name!r} (players: {', '.join(p.name for p in self.players)})")

    @classmethod
    def _build(cls, game: Game, native: Any, fields: dict[str, Any]) -> Result:
        arrays = {key: _frozen(fields[key]) for key in (
            "initial_state", "states", "controls", "solver_states", "solver_controls",
            "feedback_gains", "solver_costs", "costs", "stationarity", "gradient_norms")}
        alpha = _frozen(np.zeros_like(arrays["controls"]))
        costs = arrays["costs"]
        players = tuple(
            PlayerResult(info.name, info.model, info.state_names, info.input_names,
                         arrays["states"][:, info.states], arrays["controls"][:, info.inputs],
                         arrays["solver_states"][:, info.states],
                         arrays["solver_controls"][:, info.inputs],
                         arrays["feedback_gains"][:, info.inputs, :], alpha[:, info.inputs],
                         float(arrays["solver_costs"][i]), float(costs[i]))
            for i, info in enumerate(game.players))
        log = IterationLog(**{key: _frozen(value) for key, value in fields["log"].items()})
        scalars = {key: fields[key] for key in (
            "solver", "status", "message", "iterations", "returned_iteration",
            "saddle_escapes", "failed_iteration", "solve_time_s", "phase_times_s", "options", "minimum_distance")}
        return cls(game=game, alpha=alpha, log=log, players=players, _native=native,
                   **arrays, **scalars)

    def __repr__(self) -> str:
        return (f"<flinq.Result {self.game.name!r} {self.solver}: {self.status} after "
                f"{self.iterations} iterations, {1e3 * self.solve_time_s:.1f} ms>")


def solve(game: Union[Game, str, os.PathLike, Mapping[str, Any]], solver: str = "flat",
          x0: Optional[Sequence[float]] = None, warm_start: Optional[Result] = None,
          **options: Any) -> Result:
    """Solves a game (a Game, a bundled name, a path or a dict) with the "flat" or the
    "baseline" solver, from x0 (default: the game's) and zero inputs, or warm-started from an
    earlier result of the same solver. `options` override the game's: eta0, epsilon,
    tolerance, stationarity_tolerance, max_iterations, max_time_s, and paper_protocol=True
    for the paper's convergence test. Releases the GIL while it solves."""
    _check_options("solve", options, SOLVE_OPTIONS)
    game = _as_game(game)
    if x0 is not None:
        x0 = _state_vector("x0", x0, game)
    if warm_start is not None and not isinstance(warm_start, Result):
        raise TypeError(f"warm_start must be a flinq.Result, got {type(warm_start).__name__}")
    native, fields = _flinq.solve(game._native, solver, x0,
                                  None if warm_start is None else warm_start._native, **options)
    return Result._build(game, native, fields)


@dataclass(frozen=True)
class PlayerCertificate:
    """Player i's best unilateral deviation with the others' strategies held fixed."""
    name: str
    cost: float
    best_response_cost: float
    nash_gap: float
    relative_nash_gap: float
    residual: float  #: ‖∇_{u_i} J_i‖₂ at the solution
    iterations: int
    status: str
    message: str
    certified: bool


@dataclass(frozen=True)
class Certificate:
    """The feedback-Nash certificate of a result (docs/certificate.md)."""
    certified: bool
    max_relative_gap: float
    relative_gap_threshold: float
    time_s: float
    players: tuple[PlayerCertificate, ...]


def certify(result: Result, **options: Any) -> Certificate:
    """Certifies a result, as `flinq solve --certify`, for the game its solver solved.
    `options`: max_iterations, tolerance, relative_gap_threshold. Releases the GIL."""
    _check_options("certify", options, CERTIFY_OPTIONS)
    if not isinstance(result, Result):
        raise TypeError(f"certify() needs a flinq.Result, got {type(result).__name__}")
    fields = _flinq.certify(result._native, **options)
    players = tuple(PlayerCertificate(**p) for p in fields.pop("players"))
    return Certificate(players=players, **fields)


@dataclass(frozen=True, eq=False, repr=False)
class PlanPlayer:
    """One player's share of a plan: views of the joint arrays."""
    name: str
    states: np.ndarray  #: (H+1, n_i)
    controls: np.ndarray  #: (H, m_i)
    solver_states: np.ndarray
    solver_controls: np.ndarray
    feedback_gains: np.ndarray  #: (H, m_i, n): P_i,k, in the solver's coordinates

    def __repr__(self) -> str:
        return f"<flinq.PlanPlayer {self.name!r}>"


@dataclass(frozen=True, eq=False)
class Plan:
    """What `Planner.plan` returns: the equilibrium of the H steps from `start_time` (H = K
    for a receding horizon, K − start_step for a shrinking one). Arrays are read-only; rows
    are steps k of the plan, at times start_time + k·dt."""
    #: "converged", "best_iterate" (the budget ran out), "not_converged", "fallback" (the
    #: previous plan, shifted) or "failed" (the first plan's solve failed)
    status: str
    solve_status: str  #: the solver's status, as `Result.status`
    iterations: int
    start_step: int  #: steps since the planner's first plan
    start_time: float
    latency_s: float  #: wall time of the replan
    deadline_met: bool  #: latency_s within the budget
    #: the calling thread's CPU time in the replan: latency_s less the time the thread waited
    #: for its core
    cpu_time_s: float
    #: cpu_time_s within the budget: a missed deadline with this set is the machine's
    cpu_deadline_met: bool
    #: solved from zero inputs: the first plan, or a replan whose warm start's rollout left the
    #: model's domain, solved again cold within what was left of its budget (docs/mpc.md)
    cold_start: bool
    #: the solver's message: for a time limit, the piece of work that had no room left
    message: str
    #: the solve's longest piece of work on its clock, s (docs/mpc.md, "The budget")
    longest_piece_s: float
    stationarity: np.ndarray  #: σ_i of the returned iterate, (N,); NaN for a fallback
    states: np.ndarray  #: x̂_k, (H+1, n), for both solvers
    #: u_k, (H, m), that the strategies give at (t_k, x̂_k); NaN for a failed plan
    controls: np.ndarray
    solver_states: np.ndarray  #: ξ̂_k for "flat", x̂_k for "baseline", (H+1, n)
    solver_controls: np.ndarray  #: ẑ_k for "flat", û_k for "baseline", (H, m)
    #: P_k, (H, m, n): u_k = û_k − P_k (x_k − x̂_k), in the solver's coordinates (ξ, z for "flat")
    feedback_gains: np.ndarray
    players: tuple[PlanPlayer, ...]

    @property
    def horizon(self) -> int:
        """H, the plan's number of steps."""
        return self.solver_controls.shape[0]

    @classmethod
    def _build(cls, game: Game, fields: dict[str, Any]) -> Plan:
        arrays = {key: _frozen(fields.pop(key)) for key in (
            "stationarity", "states", "controls", "solver_states", "solver_controls",
            "feedback_gains")}
        players = tuple(
            PlanPlayer(info.name, arrays["states"][:, info.states],
                       arrays["controls"][:, info.inputs],
                       arrays["solver_states"][:, info.states],
                       arrays["solver_controls"][:, info.inputs],
                       arrays["feedback_gains"][:, info.inputs, :])
            for info in game.players)
        return cls(players=players, **arrays, **fields)


def _milliseconds_to_seconds(argument: str, value: Optional[float]) -> float:
    if value is None:
        return math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
            or not value > 0:
        raise ValueError(f"{argument} must be a positive number of milliseconds or None, "
                         f"got {value!r}")
    return 1e-3 * float(value)


class Planner:
    """Receding-horizon game planning (docs/mpc.md), as `flinq mpc` plans: `plan(t, x)` solves
    the equilibrium of the next horizon from a measured state, warm-started from the previous
    plan shifted by the elapsed steps, within `budget_ms`. One planner per vehicle or loop;
    calls from several threads are serialized."""

    def __init__(self, game: Union[Game, str, os.PathLike, Mapping[str, Any]],
                 solver: str = "flat", *, horizon: str = "receding",
                 time_reference: str = "absolute", budget_ms: Optional[float] = None,
                 first_budget_ms: Optional[float] = None, **options: Any) -> None:
        """`horizon`: "receding" (every plan K steps) or "shrinking" (every plan ends at the
        game's final time). `time_reference`: "absolute" or "horizon", how terms that read
        time see a receding plan. `budget_ms`: the wall-clock budget of every plan after the
        first, `first_budget_ms` of the first (None: none). `options`: eta0, epsilon,
        tolerance, stationarity_tolerance, max_iterations, paper_protocol, as for `solve`."""
        _check_options("Planner", options, PLANNER_OPTIONS)
        self.game = _as_game(game)
        budget_s = _milliseconds_to_seconds("budget_ms", budget_ms)
        first_budget_s = _milliseconds_to_seconds("first_budget_ms", first_budget_ms)
        self._native = _flinq.NativePlanner(self.game._native, solver, horizon, time_reference,
                                            budget_s, first_budget_s, **options)
        self.solver, self.horizon_mode, self.time_reference = solver, horizon, time_reference
        self.budget_ms, self.first_budget_ms = budget_ms, first_budget_ms

    @property
    def options(self) -> dict[str, Any]:
        """The replans' solver options; max_time_s is the budget less `budget_margin_s`."""
        return self._native.options()

    @property
    def budget_margin_s(self) -> float:
        """The first plan's longest piece of work (at most half the budget), kept free in
        every replan's budget."""
        return self._native.budget_margin_s()

    def plan(self, t: float, x_measured: Sequence[float]) -> Plan:
        """The plan from absolute time t (on the grid t0 + k·dt of the first plan's t0, not
        before the previous plan) and the measured state x (n,). Releases the GIL."""
        x = _state_vector("x_measured", x_measured, self.game)
        return Plan._build(self.game, self._native.plan(t, x))

    def control(self, t: float, x: Sequence[float]) -> np.ndarray:
        """Every player's input u (m,) at absolute time t within the current plan and state
        x, from the plan's feedback strategies (docs/mpc.md, "The loop")."""
        return self._native.control(t, _state_vector("x", x, self.game))

    def __repr__(self) -> str:
        return (f"<flinq.Planner {self.game.name!r} {self.solver}, {self.horizon_mode} horizon, "
                f"budget {self.budget_ms} ms>")



@dataclass(frozen=True, eq=False, repr=False)
class ReplanLog:
    """One entry per replan of a closed loop (entry 0 is the first, cold plan), as arrays."""
    step: np.ndarray  #: the loop's step k at which it planned
    time_s: np.ndarray  #: its absolute time t0 + k·dt
    latency_s: np.ndarray  #: the replan's wall time
    iterations: np.ndarray
    status: tuple[str, ...]  #: as `Plan.status`
    solve_status: tuple[str, ...]  #: as `Plan.solve_status`
    stationarity: np.ndarray  #: max_i σ_i of the plan's iterate (NaN for a fallback)
    deadline_met: np.ndarray  #: bool: latency_s within the budget
    cpu_time_s: np.ndarray  #: the replan's thread CPU time (`Plan.cpu_time_s`)
    cpu_deadline_met: np.ndarray  #: bool: cpu_time_s within the budget
    cold_start: np.ndarray  #: bool: as `Plan.cold_start`
    longest_piece_s: np.ndarray  #: as `Plan.longest_piece_s`
    message: tuple[str, ...]  #: as `Plan.message`

    @property
    def cold_starts(self) -> int:
        """Replans after the first that solved cold (`flinq mpc`'s summary.cold_starts)."""
        return int(np.count_nonzero(self.cold_start[1:]))

    @property
    def deadline_misses(self) -> int:
        """Replans after the first whose latency exceeded the budget (`flinq mpc`'s
        summary.deadline_misses for this run)."""
        return int(np.count_nonzero(~self.deadline_met[1:]))

    @property
    def preempted_misses(self) -> int:
        """Of `deadline_misses`, those whose CPU time was within the budget: the thread was
        descheduled (summary.preempted_misses)."""
        return int(np.count_nonzero(~self.deadline_met[1:] & self.cpu_deadline_met[1:]))

    def __repr__(self) -> str:
        return f"<flinq.ReplanLog of {len(self.step)} replans>"


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """What `closed_loop` returns: the executed run on the true dynamics. Arrays are read-only;
    rows are the loop's steps k = 0 … M, at times t0 + k·dt."""
    game: Game
    solver: str
    initial_state: np.ndarray  #: x0, (n,)
    times: np.ndarray  #: t_k, (M+1,)
    states: np.ndarray  #: the realized x_k, (M+1, n); a shorter prefix if the run aborted
    controls: np.ndarray  #: the applied u_k, (M, m)
    open_loop_states: np.ndarray  #: the first plan's x̂_k: the path without replans
    replans: ReplanLog
    #: J_i of the (x, u) game along the realized path at absolute times, (N,)
    realized_costs: np.ndarray
    minimum_distance: float  #: closest approach of any two players along it, m
    #: max_k ‖p_k − p̂_k‖ of any player between the realized and the open-loop positions, m
    open_loop_deviation: float
    aborted: bool  #: the first plan failed, or a state left the model's domain
    abort_reason: str
    #: what the replans after the first kept free of their budget, s (docs/mpc.md)
    budget_margin_s: float


def _count(argument: str, value: Any, low: int, high: Optional[int] = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low \
            or (high is not None and value > high):
        bounds = f"{low} … {high}" if high is not None else f">= {low}"
        raise ValueError(f"{argument} must be an integer {bounds}, got {value!r}")
    return int(value)


def _nonnegative(argument: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
            or not math.isfinite(value) or value < 0:
        raise ValueError(f"{argument} must be a finite number >= 0, got {value!r}")
    return float(value)


def closed_loop(game: Union[Game, str, os.PathLike, Mapping[str, Any]], solver: str = "flat", *,
                x0: Optional[Sequence[float]] = None, duration: Optional[float] = None,
                replan_every: int = 1, disturbance: float = 0.0, seed: int = 0,
                horizon: str = "receding", time_reference: str = "absolute",
                budget_ms: Optional[float] = None, first_budget_ms: Optional[float] = None,
                **options: Any) -> ClosedLoop:
    """One closed-loop run, as `flinq mpc` runs it (docs/mpc.md): plan at t0 from x0 (default:
    the game's), then every step apply each player's feedback strategy of the current plan
    to the state, step the true dynamics, add process noise of `disturbance` σ_w (seeded
    with `seed`), and replan every `replan_every` steps from the noisy state, for `duration`
    seconds (default: the game's K·dt). The planner's settings are `Planner`'s. Releases the
    GIL; with no budget the run is `flinq mpc --duration D --replan-every R --disturbance W
    --seed S`'s run 0, bit for bit."""
    _check_options("closed_loop", options, PLANNER_OPTIONS)
    game = _as_game(game)
    if x0 is not None:
        x0 = _state_vector("x0", x0, game)
    replan_every = _count("replan_every", replan_every, 1, game.horizon - 1)
    if duration is not None and not _nonnegative("duration", duration) > 0:
        raise ValueError(f"duration must be a positive number of seconds or None, got {duration!r}")
    if duration is not None:
        steps = math.floor(duration / game.dt + 1e-9)
        if steps < 1:
            raise ValueError(f"duration must cover at least one step of {game.dt} s, got {duration!r}")
        if horizon == "shrinking" and steps > game.horizon:
            raise ValueError(f"duration must not exceed K·dt = {game.horizon * game.dt} s with "
                             f"horizon='shrinking', got {duration!r}")
    fields = _flinq.closed_loop(
        game._native, solver, horizon, time_reference,
        _milliseconds_to_seconds("budget_ms", budget_ms),
        _milliseconds_to_seconds("first_budget_ms", first_budget_ms), x0,
        -1.0 if duration is None else float(duration),
        replan_every, _nonnegative("disturbance", disturbance), _count("seed", seed, 0, 2**32 - 1),
        **options)
    replans = fields.pop("replans")
    log = ReplanLog(**{key: _frozen(value) if isinstance(value, np.ndarray) else value
                       for key, value in replans.items()})
    arrays = {key: _frozen(fields.pop(key)) for key in (
        "initial_state", "states", "controls", "open_loop_states", "realized_costs")}
    times = _frozen(game.initial_time + game.dt * np.arange(arrays["states"].shape[0]))
    return ClosedLoop(game=game, solver=solver, times=times, replans=log, **arrays, **fields)
