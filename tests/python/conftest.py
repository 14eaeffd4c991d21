"""Fixtures of the hmpc Python bindings' tests (run by ctest's
python_bindings: PYTHONPATH holds the build tree's staged package, HMPC_CLI
the CLI, HMPC_ALLOC_COUNTER the allocation-counting preload library)."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("HMPC_CLI")
    if not path:
        pytest.fail("HMPC_CLI is not set: run through ctest (python_bindings)")
    return path


@pytest.fixture(scope="session")
def robot_d():
    import hmpc

    return hmpc.RobotModel.from_file(str(ROOT / "robots/D.yaml"))


@pytest.fixture(scope="session")
def spiral():
    import hmpc

    return hmpc.load_task(str(ROOT / "tasks/spiral.yaml"))
