"""Shared fixtures of the argos Python tests."""

import signal
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import argos

# crates/argos-py/tests -> ../../.. is the repository root.
REPO_ROOT = Path(__file__).resolve().parent.parent.parent.parent
URDF_PATH = REPO_ROOT / "assets" / "argos.urdf"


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
