"""TrotPlan.track: a plan made for the robot (argos.optimize(robot=...)) tracked in the simulator
from Python, recorded and reported; final_x_min as a hard target; bad arguments."""

import numpy as np
import pytest

import argos


@pytest.fixture(scope="module")
def robot_plan():
    return argos.optimize(0.4, robot=argos.RobotModel.argos())


def test_track_the_robot_plan(robot_plan, tmp_path):
    plan = robot_plan
    assert plan.status == "optimal"
    # The robot's numbers and the swing shaping: Table 4-7's 0.39 within its 0.02.
    assert abs(plan.mean_vx - 0.39) < 0.02
    mcap = tmp_path / "track.mcap"
    r = plan.track(hold=1.0, record=mcap)
    assert not r["fell"]
    assert r["final_position_error"] < 0.05
    assert r["hold_position_error"] < 0.05
    assert r["faults"]["qp_failures"] == 0
    n = len(r["t"])
    assert r["planned"].shape == (n, 12) and r["com"].shape == (n, 3)
    assert r["feet"].shape == (n, 4, 3) and r["tau"].shape == (n, 12)
    # The trace is the run beside the plan: its last CoM is the reported final one.
    assert np.allclose(r["com"][-1][:2], r["final_actual"][:2], atol=0.01)
    # Mean forward velocity of the run against the plan's.
    assert abs(r["mean_vx"] - plan.mean_vx) < 0.03
    rep = argos.report(mcap, tmp_path / "report")
    assert "tracking_error.png" in [f["file"] for f in rep["figures"]]


def test_final_x_min_is_a_hard_target():
    m = argos.RobotModel.argos()
    free = argos.optimize(0.4, robot=m)
    x_end = free.state(free.duration)[0]
    target = x_end + 0.1
    pushed = argos.optimize(0.4, robot=m, final_x_min=target)
    assert pushed.state(pushed.duration)[0] >= target - 1e-6
    # A binding constraint costs objective.
    assert pushed.objective > free.objective
    with pytest.raises(argos.OptimizeError, match="LocallyInfeasible|infeasib"):
        argos.optimize(0.4, robot=m, final_x_min=10.0)


def test_bad_track_arguments(robot_plan):
    with pytest.raises(ValueError, match="hold"):
        robot_plan.track(hold=float("nan"))
    with pytest.raises(ValueError, match="final_x_min"):
        argos.optimize(0.4, final_x_min=float("inf"))


def test_free_phase_durations():
    fixed = argos.optimize(0.4)
    free = argos.optimize(0.4, phase_bounds=(0.5, 1.5))
    assert free.status == "optimal"
    # The fixed plan is feasible for the free problem, so the free optimum is no worse.
    assert free.objective <= fixed.objective + 1e-6
    d, d0 = free.phase_durations, fixed.phase_durations
    assert len(d) == len(d0) == 16
    # (bounds relaxed by 1e-8 x max(1, |bound|), as IPOPT's)
    assert np.all(d >= 0.5 * d0 - 2e-8) and np.all(d <= 1.5 * d0 + 2e-8)
    assert abs(d.sum() - 7.2) < 1e-9 and abs(free.duration - 7.2) < 1e-9
    # The points' times follow the unequal segments, and the interpolant passes through them.
    t = free.t
    assert abs(t[-1] - 7.2) < 1e-9 and not np.allclose(np.diff(t), np.diff(t)[0])
    # (at the midpoints the cubic (4-72) misses the point by the residual of (4-59), at most
    # the solver's tol: 4e-9 measured)
    assert np.allclose(free.state(t), free.states, atol=1e-8)
    with pytest.raises(ValueError, match="min_factor"):
        argos.optimize(0.4, phase_bounds=(1.2, 1.5))
