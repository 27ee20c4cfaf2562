"""Fixtures of the flinq package's tests: the flinq CLI and the source tree, as ctest gives
them (python/CMakeLists.txt); run by hand with the same variables set:
    PYTHONPATH=build/python FLINQ_CLI=build/flinq python3 -m pytest python/tests
"""

import json
import os
import pathlib
import subprocess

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
