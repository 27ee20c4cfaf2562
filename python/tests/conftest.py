"""Fixtures of the flinq package's tests: the flinq CLI and the source tree, as ctest gives
them (python/CMakeLists.txt); run by hand with the same variables set:
    PYTHONPATH=build/python FLINQ_CLI=build/flinq python3 -m pytest python/tests
"""

import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np

import pytest


@pytest.fixture(scope="session")
def source_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("FLINQ_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


@pytest.fixture(scope="session")
def cli():
    """Runs `flinq ARGS...` and returns the completed process."""
    path = os.environ.get("FLINQ_CLI")
    if not path:
        pytest.skip("FLINQ_CLI (the flinq executable) is not set")

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([path, *args], capture_output=True, text=True, timeout=300)

    return run


@pytest.fixture(scope="session")
def cli_result(cli, tmp_path_factory):
    """The result file of `flinq solve GAME --solver SOLVER [more]` as a dict."""
    directory = tmp_path_factory.mktemp("cli")

    def solve(game: str, solver: str, *more: str) -> dict:
        out = directory / f"{pathlib.Path(game).stem}_{solver}.json"
        done = cli("solve", game, "--solver", solver, *more, "-o", str(out))
        assert done.returncode in (0, 1), done.stderr
        return json.loads(out.read_text())

    return solve


@pytest.fixture(scope="session")
def assert_lets_other_threads_run():
    """Runs `work` on another thread while this one ticks every millisecond: were the GIL held
    through `work`, this thread would pause for all of it."""

    def check(work) -> None:
        window, ticks = [], []

        def timed():
            window.append(time.perf_counter())
            work()
            window.append(time.perf_counter())

        worker = threading.Thread(target=timed)
        worker.start()
        while worker.is_alive():
            ticks.append(time.perf_counter())
            time.sleep(1e-3)
        worker.join()
        start, end = window
        inside = [start, *(t for t in ticks if start < t < end), end]
        longest_pause = max(np.diff(inside))
        assert longest_pause < 0.5 * (end - start), \
            f"paused {longest_pause:.3f} of {end - start:.3f} s"

    return check
