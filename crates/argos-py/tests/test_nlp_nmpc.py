"""argos.nlp.nmpc: the closed-loop NMPC of the two-link swing-up (thesis 3.6.4, Setup 4:
multiple shooting, horizon 20, dt 0.05 s, weights (3-55)) with the interior point, SQP and the
real-time iteration, its arrays and timings, and its errors."""

import math

import numpy as np
import pytest

import argos
from argos import nlp

GOAL = np.array([math.pi, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def rti() -> nlp.NmpcResult:
    return nlp.nmpc("rti")


def test_rti_reaches_the_goal_and_stays(rti: nlp.NmpcResult) -> None:
    r = rti
    assert r["solver"] == "rti" and r["method"] == "multiple-shooting"
    assert r["horizon"] == 20 and r["dt"] == 0.05 and r["duration"] == 6.0
    assert r["steps"] == 120 and r["not_optimal"] == 0
    assert r["t"].shape == (121,) and r["x"].shape == (121, 4) and r["u"].shape == (120, 2)
    np.testing.assert_allclose(r["t"], np.arange(121) * 0.05, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(r["x"][0], np.zeros(4))
    assert r["goal_time"] is not None and 0.5 < r["goal_time"] <= 2.0
    # From the goal time on every state stays within the tolerance of (pi, 0, 0, 0).
    k = round(r["goal_time"] / 0.05)
    assert np.all(np.abs(r["x"][k:] - GOAL) < r["goal_tolerance"])
    assert np.any(np.abs(r["x"][k - 1] - GOAL) >= r["goal_tolerance"])
    assert np.all(np.abs(r["u"]) <= 20.0 + 1e-8)


def test_rti_arrays_and_timings(rti: nlp.NmpcResult) -> None:
    r = rti
    for key in ("solve_times", "transcription_times", "feedback_times"):
        assert r[key].shape == (120,) and r[key].dtype == np.float64
        assert np.all(np.isfinite(r[key])) and np.all(r[key] >= 0)
    assert np.all(r["transcription_times"] <= r["solve_times"])
    assert np.all(r["feedback_times"] <= r["solve_times"])
    assert r["iterations"].dtype == np.int64 and r["qp_iterations"].shape == (120,)
    # One QP per real-time iteration after the first step (solved to convergence by SQP).
    np.testing.assert_array_equal(r["iterations"][1:], np.ones(119))
    assert r["iterations"][0] > 1
    assert np.all(r["qp_iterations"] >= 1)
    assert r["solve_time_median"] == pytest.approx(float(np.median(r["solve_times"])))
    assert r["solve_time_median"] <= r["solve_time_p99"] <= float(np.max(r["solve_times"]))


def test_the_plant_is_rk4_of_the_applied_controls(rti: nlp.NmpcResult) -> None:
    # One RK4 step of (3-35) per interval with the applied control: x_{k+1} from x_k and u_k.
    r = rti
    for k in (0, 10, 50, 119):
        x_next = _rk4_step(r["x"][k], r["u"][k], 0.05)
        np.testing.assert_allclose(r["x"][k + 1], x_next, rtol=0, atol=1e-12)


def _rk4_step(x0: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """(3-35) with the rods of two_link.rs (1 kg, 0.5 m), one RK4 step with u held."""
    m, l, c, g = 1.0, 0.5, 0.25, 9.81
    inertia = m * l * l / 12.0

    def f(x: np.ndarray) -> np.ndarray:
        q1, q2, w1, w2 = x
        s2, c2 = math.sin(q2), math.cos(q2)
        b11 = 2 * m * l * c * c2 + (2 * inertia + m * c * c + m * (l * l + c * c))
        b12 = m * l * c * c2 + (inertia + m * c * c)
        b22 = inertia + m * c * c
        h = m * l * c
        n1 = -2 * h * s2 * w1 * w2 - h * s2 * w2**2 + g * (
            (m * c + m * l) * math.sin(q1) + m * c * math.sin(q1 + q2)
        )
        n2 = h * s2 * w1**2 + g * m * c * math.sin(q1 + q2)
        det = b11 * b22 - b12**2
        r1, r2 = u[0] - n1, u[1] - n2
        return np.array([w1, w2, (b22 * r1 - b12 * r2) / det, (b11 * r2 - b12 * r1) / det])

    k1 = f(x0)
    k2 = f(x0 + dt / 2 * k1)
    k3 = f(x0 + dt / 2 * k2)
    k4 = f(x0 + dt * k3)
    return x0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def test_full_solves_agree_and_reach_the_goal() -> None:
    # IPM and SQP to convergence solve the same problems: the same controls.
    ipm = nlp.nmpc("ipm", duration=2.5)
    sqp = nlp.nmpc("sqp", duration=2.5)
    for r in (ipm, sqp):
        assert r["steps"] == 50 and r["not_optimal"] == 0
        assert r["goal_time"] is not None and r["goal_time"] <= 2.0
    np.testing.assert_allclose(ipm["u"], sqp["u"], rtol=0, atol=1e-5)
    assert ipm["qp_iterations"].sum() == 0 and sqp["qp_iterations"].sum() > 0


def test_from_another_state_and_without_converging_first() -> None:
    # Started near the goal the controller settles there; RTI from the linear guess (no
    # converged first step) still reaches it.
    near = nlp.nmpc("rti", duration=1.0, x0=[math.pi - 0.02, 0.01, 0.0, 0.0])
    np.testing.assert_array_equal(near["x"][0], [math.pi - 0.02, 0.01, 0.0, 0.0])
    assert near["goal_time"] is not None and near["goal_time"] <= 0.5
    k = round(near["goal_time"] / 0.05)
    assert np.all(np.abs(near["x"][k:] - GOAL) < 0.05)
    assert np.all(np.abs(near["x"][-1] - GOAL) < 1e-2)
    cold = nlp.nmpc("rti", duration=6.0, rti_converge_first=False)
    assert cold["iterations"][0] == 1 and cold["not_optimal"] == 0
    assert cold["goal_time"] is not None and cold["goal_time"] <= 4.0
    empty = nlp.nmpc("rti", duration=0.0)
    assert empty["steps"] == 0 and empty["u"].shape == (0, 2) and empty["x"].shape == (1, 4)


def test_errors() -> None:
    with pytest.raises(argos.InvalidInputError, match='unknown solver "newton"; expected one of'):
        nlp.nmpc("newton")
    with pytest.raises(argos.InvalidInputError, match="horizon must be at least 1, got 0"):
        nlp.nmpc(horizon=0)
    for dt in (0.0, -0.1, math.nan, math.inf):
        with pytest.raises(argos.InvalidInputError, match="dt must be positive and finite"):
            nlp.nmpc(dt=dt)
    with pytest.raises(argos.InvalidInputError, match="duration must be non-negative"):
        nlp.nmpc(duration=-1.0)
    with pytest.raises(argos.InvalidInputError, match="goal_tolerance must be positive"):
        nlp.nmpc(goal_tolerance=0.0)
    with pytest.raises(argos.InvalidInputError, match="x0 must have 4 elements, got 3"):
        nlp.nmpc(x0=[0.0, 0.0, 0.0])
    with pytest.raises(argos.InvalidInputError, match="x0 must be finite"):
        nlp.nmpc(x0=[0.0, math.nan, 0.0, 0.0])
    with pytest.raises(TypeError):
        nlp.nmpc("rti", 2.0)  # type: ignore[misc]  # duration is keyword-only
