# Type stubs of the extension flinq._flinq (python/src/module.cpp). Use the package flinq,
# whose functions wrap these; tests/test_api.py checks that the names here are the module's.
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

class ScenarioError(ValueError): ...

class NativeGame:
    def info(self) -> dict[str, Any]: ...

class NativeSolution: ...

def bundled_names() -> list[str]: ...
def load_bundled(name: str) -> NativeGame: ...
def load(name_or_path: str) -> NativeGame: ...
def parse(text: str, source: str) -> NativeGame: ...
def with_options(game: NativeGame, options: dict[str, Any]) -> NativeGame: ...
def solve(
    game: NativeGame,
    solver: str,
    x0: Optional[npt.NDArray[np.float64]] = None,
    warm_start: Optional[NativeSolution] = None,
    *,
    eta0: Optional[float] = None,
    epsilon: Optional[float] = None,
    tolerance: Optional[float] = None,
    stationarity_tolerance: Optional[float] = None,
    max_iterations: Optional[int] = None,
    max_time_s: Optional[float] = None,
    paper_protocol: bool = False,
) -> tuple[NativeSolution, dict[str, Any]]: ...
def certify(
    solution: NativeSolution,
    *,
    max_iterations: Optional[int] = None,
    tolerance: Optional[float] = None,
    relative_gap_threshold: Optional[float] = None,
) -> dict[str, Any]: ...

class NativePlanner:
    def __init__(
        self,
        game: NativeGame,
        solver: str,
        horizon: str,
        time_reference: str,
        budget_s: float,
        first_budget_s: float,
        *,
        eta0: Optional[float] = None,
        epsilon: Optional[float] = None,
        tolerance: Optional[float] = None,
        stationarity_tolerance: Optional[float] = None,
        max_iterations: Optional[int] = None,
        paper_protocol: bool = False,
    ) -> None: ...
    def plan(self, t: float, x_measured: npt.NDArray[np.float64]) -> dict[str, Any]: ...
    def control(self, t: float, x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def options(self) -> dict[str, Any]: ...
    def budget_margin_s(self) -> float: ...

def closed_loop(
    game: NativeGame,
    solver: str,
    horizon: str,
    time_reference: str,
    budget_s: float,
    first_budget_s: float,
    x0: Optional[npt.NDArray[np.float64]],
    duration_s: float,
    replan_every: int,
    disturbance: float,
    seed: int,
    *,
    eta0: Optional[float] = None,
    epsilon: Optional[float] = None,
    tolerance: Optional[float] = None,
    stationarity_tolerance: Optional[float] = None,
    max_iterations: Optional[int] = None,
    paper_protocol: bool = False,
) -> dict[str, Any]: ...
