"""Shared fixtures of the argos Python tests."""

import importlib.util
import signal
import sys
from collections.abc import Iterator
from types import ModuleType
from pathlib import Path

import numpy as np
import pytest

import argos

# crates/argos-py/tests -> ../../.. is the repository root.
REPO_ROOT = Path(__file__).resolve().parent.parent.parent.parent
URDF_PATH = REPO_ROOT / "assets" / "argos.urdf"


def load_reference_script(name: str) -> ModuleType:
    """Imports ``benches/reference/<name>.py`` (the independent reference scripts the tests run
    with fewer draws)."""
    path = REPO_ROOT / "benches" / "reference" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def urdf_path() -> Path:
    assert URDF_PATH.is_file(), f"no URDF at {URDF_PATH}"
    return URDF_PATH


@pytest.fixture(scope="session")
def urdf_text(urdf_path: Path) -> str:
    return urdf_path.read_text()


@pytest.fixture(scope="session")
def model(urdf_path: Path) -> argos.RobotModel:
    # The file in the repository, not the copy embedded at build time: the tests check the
    # URDF that Pinocchio reads too.
    return argos.RobotModel.from_urdf(urdf_path)


def random_leg_q(leg: argos.Leg, rng: np.random.Generator) -> np.ndarray:
    """Joint angles [abad, hip, knee] uniformly within the leg's joint limits."""
    lim = leg.joint_limits
    return rng.uniform(lim[:, 0], lim[:, 1])


def random_q12(model: argos.RobotModel, rng: np.random.Generator) -> np.ndarray:
    lim = model.joint_limits
    return rng.uniform(lim[:, 0], lim[:, 1])


@pytest.fixture
def sigint_raises() -> Iterator[None]:
    """Ctrl-C (SIGINT) raises KeyboardInterrupt during the test, even where the test runner
    inherited SIGINT as ignored (a shell's background job): the Ctrl-C tests interrupt
    themselves with ``_thread.interrupt_main``, which does nothing for an ignored signal."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
