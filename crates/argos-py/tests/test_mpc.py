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


def test_ocp_qp_is_the_dense_kkt_solution_and_replays_the_mpc():
    # A double integrator over 8 steps with a force bound: argos's Riccati interior point
    # against numpy's dense KKT solve of the same problem in its stacked form.
    n, dt = 8, 0.1
    a = np.array([[1.0, dt], [0.0, 1.0]])
    b = np.array([[0.5 * dt * dt], [dt]])
    stage = {"Q": np.diag([10.0, 1.0]), "R": np.array([[0.1]]), "A": a, "B": b,
             "D": np.array([[1.0], [-1.0]]), "d": np.array([100.0, 100.0])}
    qp = argos.OcpQp([stage] * n + [{"Q": np.diag([50.0, 5.0])}], np.array([1.0, 0.0]))
    sol = qp.solve()
    assert sol["status"] == "solved" and qp.horizon == n
    s = qp.stacked()
    k = np.block([[s["P"], s["A"].T], [s["A"], np.zeros((len(s["b"]),) * 2)]])
    z = np.linalg.solve(k, np.concatenate([-s["q"], s["b"]]))[: len(s["q"])]
    np.testing.assert_allclose(np.concatenate(sol["u"]), z[2 * n:], atol=1e-7)
    np.testing.assert_allclose(np.concatenate(sol["x"][1:]), z[: 2 * n], atol=1e-7)
    # With the bound active, the optimum moves onto it.
    tight = dict(stage, d=np.array([2.0, 2.0]))
    sol = argos.OcpQp([tight] * n + [{"Q": np.diag([50.0, 5.0])}], np.array([1.0, 0.0])).solve()
    assert abs(np.concatenate(sol["u"])).max() == pytest.approx(2.0, abs=1e-6)
    # The MPC's own problem, solved again from Python, gives the forces it planned.
    ctrl = argos.MpcController(vx=0.5)
    sim = argos.Sim()
    sim.reset_standing(ctrl.initial_joint_angles())
    sim.run(ctrl, 0.5)
    weight = argos.RobotModel.argos().total_mass * argos.GRAVITY
    again = ctrl.qp.solve()
    np.testing.assert_allclose(again["u"][0].reshape(4, 3) * weight, ctrl.plan["forces"][0], atol=0.05)
    with pytest.raises(argos.InvalidInputError, match="stage 0 needs `Q`"):
        argos.OcpQp([{"R": np.eye(1)}, {"Q": np.eye(1)}], np.zeros(1))
    with pytest.raises(argos.InvalidInputError, match="not finite"):
        argos.OcpQp([dict(stage, A=np.full((2, 2), np.nan)), {"Q": np.eye(2)}], np.zeros(2))
