"""Building a game in Python (docs/python.md): each function returns a part of the scenario
dict (docs/scenarios.md), so that Game(name=..., dt=..., horizon=..., players=[player(...), ...])
is a scenario file, which the C++ loader checks as it checks a file."""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

CAR_6D = "Car6D"
UNICYCLE_4D = "Unicycle4D"
POINT_MASS = "PointMass"  #: px, py, vx, vy; ax, ay: p̈ = a in the plane
DOUBLE_INTEGRATOR = "DoubleIntegrator"  #: p, v; a: p̈ = a on a line
LINEAR = "Linear"  #: x0 … x{n−1}; u0 … u{m−1}: given A and B (`linear_player`)


def player(name: str, model: str, initial_state: Mapping[str, float],
           costs: Sequence[Mapping[str, Any]], **keys: Any) -> dict[str, Any]:
    """A player: its model ("Unicycle4D", "Car6D", "PointMass", "DoubleIntegrator", "Linear"),
    initial state by state name, cost terms, and any other player key of the file format
    (inter_axle_length, min_speed, flat_costs; A, B and time for "Linear")."""
    return {"name": name, "model": model, "initial_state": dict(initial_state),
            "costs": list(costs), **keys}


def linear_player(name: str, A: Any, B: Any,
                  initial_state: Union[Mapping[str, float], Sequence[float]],
                  costs: Sequence[Mapping[str, Any]], time: Optional[str] = None) -> dict[str, Any]:
    """A "Linear" player: ẋ = Ax + Bu (time="continuous", the loader's default) or
    x_{k+1} = A x_k + B u_k at the game's dt (time="discrete"), with A (n × n) and B (n × m)
    as arrays or nested lists. Its states are x0 … x{n−1} and its inputs u0 … u{m−1}; the
    initial state is by name, or a vector of the n values."""
    if not isinstance(initial_state, Mapping):
        values = np.asarray(initial_state, dtype=float).tolist()
        initial_state = {f"x{i}": value for i, value in enumerate(values)}
    keys = {"A": A, "B": B, "time": time}
    return player(name, LINEAR, initial_state, costs,
                  **{key: value for key, value in keys.items() if value is not None})


def _term(kind: str, weight: float, name: Optional[str], start_time: Optional[float],
          **keys: Any) -> dict[str, Any]:
    term = {"kind": kind, "weight": weight, "name": name, "start_time": start_time, **keys}
    return {key: value for key, value in term.items() if value is not None}


def quadratic(weight: float, dims: Sequence[str],
              nominal: Union[float, Sequence[float], None] = None, on: Optional[str] = None,
              other: Optional[str] = None, *, name: Optional[str] = None,
              start_time: Optional[float] = None) -> dict[str, Any]:
    """½w Σ (v_d − n_d)² over state (or, with on="input", input) dims; with `other`, a
    player's name, ½w Σ (v_d − v^other_d − n_d)² on the same-named states of both."""
    return _term("quadratic", weight, name, start_time, dims=list(dims), nominal=nominal, on=on,
                 other=other)


def semiquadratic(weight: float, dim: str, threshold: float, side: str, on: Optional[str] = None,
                  *, name: Optional[str] = None,
                  start_time: Optional[float] = None) -> dict[str, Any]:
    """½w (v_d − τ)² beyond τ on `side` ("above" or "below")."""
    return _term("semiquadratic", weight, name, start_time, dim=dim, threshold=threshold,
                 side=side, on=on)


def quadratic_norm(weight: float, dims: Sequence[str], nominal: Optional[float] = None, *,
                   name: Optional[str] = None,
                   start_time: Optional[float] = None) -> dict[str, Any]:
    """½w (‖(v_a, v_b)‖ − n)² over two state dims."""
    return _term("quadratic_norm", weight, name, start_time, dims=list(dims), nominal=nominal)


def semiquadratic_norm(weight: float, dims: Sequence[str], threshold: float, side: str, *,
                       name: Optional[str] = None,
                       start_time: Optional[float] = None) -> dict[str, Any]:
    """½w (‖(v_a, v_b)‖ − τ)² beyond τ on `side`."""
    return _term("semiquadratic_norm", weight, name, start_time, dims=list(dims),
                 threshold=threshold, side=side)


def goal(weight: float, position: Sequence[float], *, name: Optional[str] = None,
         start_time: Optional[float] = None) -> dict[str, Any]:
    """½w ‖p − g‖²; usually with start_time, as a final-time goal."""
    return _term("goal", weight, name, start_time, position=list(position))


def lane_center(weight: float, polyline: str, *, name: Optional[str] = None,
                start_time: Optional[float] = None) -> dict[str, Any]:
    """½w d² to the polyline named `polyline`."""
    return _term("lane_center", weight, name, start_time, polyline=polyline)


def lane_boundary(weight: float, polyline: str, offset: float, side: str, *,
                  name: Optional[str] = None,
                  start_time: Optional[float] = None) -> dict[str, Any]:
    """½w (s − offset)² beyond the signed offset (right of travel positive) from a polyline."""
    return _term("lane_boundary", weight, name, start_time, polyline=polyline, offset=offset,
                 side=side)


def route_progress(weight: float, polyline: str, speed: float,
                   initial_arc_length: Optional[float] = None,
                   initial_time: Optional[float] = None, *, name: Optional[str] = None,
                   start_time: Optional[float] = None) -> dict[str, Any]:
    """½w ‖p − γ(s0 + v̄(t − t0))‖²: keep up with a point moving along the route."""
    return _term("route_progress", weight, name, start_time, polyline=polyline, speed=speed,
                 initial_arc_length=initial_arc_length, initial_time=initial_time)


def proximity(weight: float, other: str, threshold: float, *, name: Optional[str] = None,
              start_time: Optional[float] = None) -> dict[str, Any]:
    """½w (d0 − ‖p − p_other‖)² while closer than d0 = `threshold` to player `other`."""
    return _term("proximity", weight, name, start_time, other=other, threshold=threshold)
