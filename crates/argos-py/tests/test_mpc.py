"""The MPC controller from Python: ``argos.walk(controller="mpc", gait=...)`` and
``argos.MpcController`` (the Rust tests in tests/mpc.rs hold 20 s runs to the issue's
numbers; these check that the binding reaches them)."""

import numpy as np
import pytest

import argos


def together(swing, a, b):
    """The fraction of rows in which legs a and b are both in the air or both not."""
    return float(np.mean(swing[:, a] == swing[:, b]))


def test_walk_with_the_mpc_bounds_and_changes_gait():
    run = argos.walk(controller="mpc", vx=1.1, duration=4.0, gait="bound")
    s = run["summary"]
    assert s["controller"] == "mpc" and not s["fell"]
    assert s["steady_mean_base_velocity"][0] > 1.0
    assert s["qp"]["failures"] == 0 and s["qp"]["solves"] == 400  # 100 Hz
    # Bounding: the front feet swing together, the rear feet together (but for the ticks
    # where one foot of a pair lands early).
    swing = run["leg_mode"][run["t"] > 1.0] == 0
    assert together(swing, 0, 1) > 0.95 and together(swing, 2, 3) > 0.95
    assert together(swing, 0, 2) < 0.25  # early touch-downs: brief four-foot support
    # A change to the pace at 2 s: from the next stride on, the left feet swing together.
    run = argos.walk(controller="mpc", vx=0.5, duration=4.0, gaits=[("pace", 2.0)])
    t, swing = run["t"], run["leg_mode"] == 0
    before, after = swing[(t > 0.5) & (t < 2.0)], swing[t > 2.6]
    assert together(before, 0, 3) > 0.95 and together(before, 0, 2) < 0.25  # trot: FL with RR
    assert together(after, 0, 2) > 0.95 and together(after, 0, 3) < 0.25  # pace: FL with RL
    assert not run["summary"]["fell"]


def test_mpc_controller_plans_the_weight_on_the_stance_feet():
    ctrl = argos.MpcController(vx=0.0, gait="stand")
    sim = argos.Sim()
    sim.reset_standing(ctrl.initial_joint_angles())
    summary = sim.run(ctrl, 1.0)
    assert not summary["fell"] and ctrl.name == "mpc"
    plan = ctrl.plan
    n = ctrl.params["mpc"]["horizon"]
    assert plan["states"].shape == (n + 1, 12) and plan["forces"].shape == (n, 4, 3)
    weight = argos.RobotModel.argos().total_mass * argos.GRAVITY
    # Standing: every step of the plan carries the weight, on all four feet.
    np.testing.assert_allclose(plan["forces"][:, :, 2].sum(axis=1), weight, rtol=0.02)
    assert (plan["forces"][:, :, 2] > 0.15 * weight).all()
    # A gait change waits for the next stride boundary: the stand is still the gait now.
    ctrl.set_gait("trot")
    assert ctrl.gait["swing_duration"] == 0.0
    fresh = argos.MpcController(gait="walk")
    assert fresh.gait["offsets"] == [0.25, 0.75, 0.0, 0.5]


def test_mpc_inputs_are_checked():
    with pytest.raises(argos.ControllerError, match="unknown gait `gallop`"):
        argos.MpcController(gait="gallop")
    with pytest.raises(argos.ControllerError, match="controller=\"mpc\""):
        argos.walk(controller="vmc", gait="bound", duration=0.1)
    with pytest.raises(argos.ControllerError, match="not a time"):
        argos.walk(controller="mpc", gaits="bound:soon", duration=0.1)
    with pytest.raises(argos.ControllerError, match="horizon"):
        argos.MpcController(params={"mpc": {"horizon": 0}})
    with pytest.raises(TypeError, match="gaits must be"):
        argos.walk(controller="mpc", gaits=3, duration=0.1)
