"""The native controllers (argos-ctrl) through the Python bindings: framework 1 of the thesis
(section 4.2) walking under ``Sim.run``, the same controller stepped from Python, the stand of
section 2.6, recording, and the errors."""

import _thread
import math
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import argos

# Table 2-7, simulation (forward dynamics) column: (abad, hip, knee) [N m].
TABLE_2_7_SIM = {"front": (-9.4, -9.9, -34.1), "rear": (-20.7, -10.6, -50.0)}
TORQUE_TOL = 0.5  # N m
COMMAND_KEYS = {"q_des", "qd_des", "kp", "kd", "tau_ff"}


def walking_sim(ctrl: argos.ToeTrajectoryController) -> argos.Sim:
    """The ground of thesis 4.2.3 (contact damping 1e3 N s/m), the robot standing in the
    controller's initial joint angles."""
    config = argos.SimConfig()
    config.contact_damping = 1e3
    sim = argos.Sim(config=config)
    sim.reset_standing(ctrl.initial_joint_angles())
    return sim


@pytest.fixture(scope="module")
def walk() -> tuple[argos.Sim, argos.ToeTrajectoryController, Any]:
    """Framework 1 for 12 s from Python through Sim.run."""
    ctrl = argos.ToeTrajectoryController()
    sim = walking_sim(ctrl)
    return sim, ctrl, sim.run(ctrl, 12.0)


# ---------------------------------------------------------------------------------------------
# Framework 1 (section 4.2)
# ---------------------------------------------------------------------------------------------


def test_framework_1_trots_forward_at_the_thesis_speed(walk: Any) -> None:
    sim, ctrl, summary = walk
    assert summary["stop"]["kind"] == "completed"
    assert summary["controller"] == ctrl.name == "toe_trajectory"
    assert summary["steps"] == 12000 and summary["simulated_time"] == pytest.approx(12.0)
    assert sim.time == pytest.approx(12.0)
    # Step length / half the period: 0.2 m / 0.375 s ~ 0.53 m/s with no slip; the feet slip.
    vx = summary["steady_mean_base_velocity"][0]
    assert 0.3 <= vx <= 0.5, vx
    assert abs(summary["steady_mean_base_velocity"][1]) < 0.05
    roll, pitch = summary["steady_max_roll_pitch"]
    assert roll < math.radians(2.0), roll
    assert pitch < math.radians(5.0), pitch
    assert summary["min_base_height"] > 0.8
    assert summary["controller_faults"] == 0 and ctrl.ik_faults == 0
    assert len(summary["final_torques"]) == 12 and len(summary["final_foot_forces"]) == 4


def test_python_loop_reproduces_sim_run_exactly() -> None:
    # What src/scenario.rs does: obs = sim.observe(); reset(obs); then update(obs.t, obs) with
    # the observation of the previous step.
    ctrl = argos.ToeTrajectoryController()
    sim = walking_sim(ctrl)
    obs = sim.observe()
    ctrl.reset(obs)
    for _ in range(1500):
        cmd = ctrl.update(obs["t"], obs)
        obs = sim.step(**cmd)
    assert set(cmd) == COMMAND_KEYS and all(cmd[k].shape == (12,) for k in ("q_des", "qd_des", "kp", "kd", "tau_ff"))

    ctrl_native = argos.ToeTrajectoryController()
    sim_native = walking_sim(ctrl_native)
    summary = sim_native.run(ctrl_native, 1.5)
    assert summary["steps"] == 1500
    assert summary["final_base_position"][0] == pytest.approx(obs["base_position"][0], abs=1e-9)
    assert sim_native.state()["base_position"][0] == pytest.approx(obs["base_position"][0], abs=1e-9)
    assert obs["base_position"][0] > 0.3  # it did walk
    np.testing.assert_allclose(sim_native.state()["q"], sim.state()["q"], atol=1e-9)


def test_the_controller_keeps_its_state_across_runs() -> None:
    ctrl = argos.ToeTrajectoryController()
    sim = walking_sim(ctrl)
    first = sim.run(ctrl, 0.5)
    second = sim.run(ctrl, 0.5)
    assert sim.time == pytest.approx(1.0)
    assert second["final_base_position"][0] > first["final_base_position"][0]
    # One 1 s run equals two chained 0.5 s runs (same controller object, same simulator).
    ctrl_once = argos.ToeTrajectoryController()
    sim_once = walking_sim(ctrl_once)
    once = sim_once.run(ctrl_once, 1.0)
    assert once["final_base_position"] == pytest.approx(second["final_base_position"], abs=1e-12)


def test_references_and_parameters() -> None:
    ctrl = argos.ToeTrajectoryController()
    p = ctrl.params
    assert p["period"] == 0.75 and p["step_length"] == 0.2 and p["swing_height"] == 0.07
    np.testing.assert_array_equal(p["kp"], [2000.0, 1000.0, 2000.0])  # Table 4-1
    np.testing.assert_array_equal(p["kd"], [100.0, 300.0, 300.0])
    assert p["nominal_hip"] == math.radians(-36.0) and p["nominal_knee"] == math.radians(72.0)
    gait = ctrl.gait
    assert gait["period"] == 0.75 and gait["swing_duration"] == 0.375
    np.testing.assert_array_equal(gait["offsets"], [0.0, 0.5, 0.5, 0.0])
    # The same controller from its own parameters.
    other = argos.ToeTrajectoryController(argos.RobotModel.argos(), **p)
    np.testing.assert_array_equal(other.initial_joint_angles(), ctrl.initial_joint_angles())

    model = argos.RobotModel.argos()
    q0 = ctrl.initial_joint_angles()
    assert q0.shape == (12,)
    for i, leg in enumerate(argos.LEGS):
        pos, vel = ctrl.foot_reference(leg, 0.0)
        assert pos.shape == vel.shape == (3,)
        # The initial angles put every foot at its t = 0 reference (IK of the hip-frame point).
        np.testing.assert_allclose(model.leg(leg).foot_position(q0[3 * i : 3 * i + 3]), pos, atol=1e-9)
    # Swing apex 0.07 m above the stance height; a 0.2 m stride (section 4.2.3).
    apex, _ = ctrl.foot_reference("FL", 0.75 / 4)
    stance, v_stance = ctrl.foot_reference("FL", 0.5)
    assert apex[2] - stance[2] == pytest.approx(0.07, abs=1e-12)
    assert v_stance[0] == pytest.approx(-0.2 / 0.375)
    start, _ = ctrl.foot_reference("fl", 0.0)
    end, _ = ctrl.foot_reference("FL", 0.375 - 1e-9)
    assert end[0] - start[0] == pytest.approx(0.2, abs=1e-6)
    # Scalar gains broadcast to the three joints.
    assert argos.ToeTrajectoryController(kp=500.0).params["kp"].tolist() == [500.0] * 3


# ---------------------------------------------------------------------------------------------
# JointPdStand (section 2.6)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def stand_summary() -> Any:
    """Section 2.6: the thesis stance held by Table 2-6's PD on the stiff ground for 1.5 s."""
    sim = argos.Sim(config=argos.SimConfig.statics_experiment())
    return sim.run(argos.JointPdStand(), 1.5)


@pytest.mark.parametrize("leg", argos.LEGS)
def test_stand_via_run_matches_table_2_7_simulation_column(stand_summary: Any, leg: str) -> None:
    summary = stand_summary
    assert summary["stop"]["kind"] == "completed" and summary["controller"] == "joint_pd_stand"
    want = TABLE_2_7_SIM["front" if leg.startswith("F") else "rear"]
    i = argos.LEGS.index(leg)
    np.testing.assert_allclose(summary["final_torques"][3 * i : 3 * i + 3], want, atol=TORQUE_TOL)


def test_stand_parameters_and_update() -> None:
    stand = argos.JointPdStand()
    np.testing.assert_array_equal(stand.q_des, argos.thesis_stance())
    np.testing.assert_array_equal(stand.kp, [1e6] * 3)
    np.testing.assert_array_equal(stand.kd, [1e4] * 3)
    sim = argos.Sim()
    cmd = stand.update(0.0, sim.observe())
    assert set(cmd) == COMMAND_KEYS
    np.testing.assert_array_equal(cmd["q_des"], argos.thesis_stance())
    np.testing.assert_array_equal(cmd["kp"], 1e6)
    np.testing.assert_array_equal(cmd["qd_des"], 0.0)
    obs = sim.step(**cmd)
    assert obs["t"] == pytest.approx(1e-3)
    custom = argos.JointPdStand(np.zeros(12), kp=[1.0, 2.0, 3.0], kd=0.5)
    np.testing.assert_array_equal(custom.update(0.0, obs)["kp"], [1.0, 2.0, 3.0] * 4)
    np.testing.assert_array_equal(custom.kd, [0.5] * 3)


# ---------------------------------------------------------------------------------------------
# Recording
# ---------------------------------------------------------------------------------------------


def test_run_records_to_mcap(tmp_path: Path) -> None:
    path = tmp_path / "walk.mcap"
    ctrl = argos.ToeTrajectoryController()
    sim = walking_sim(ctrl)
    summary = sim.run(ctrl, 1.0, record=path, rate_hz=100.0)
    run = argos.read_run(path)
    assert run["summary"]["stop"]["kind"] == "completed"
    assert run["summary"]["controller"] == "toe_trajectory"
    assert run["summary"]["steps"] == summary["steps"] == 1000
    assert len(run["t"]) == 100
    np.testing.assert_allclose(run["kp"][-1], [2000.0, 1000.0, 2000.0] * 4)
    assert run["base_position"][-1][0] > 0.1


def test_run_records_into_a_running_recording(tmp_path: Path) -> None:
    path = tmp_path / "mixed.mcap"
    sim = argos.Sim()
    stand = argos.JointPdStand(kp=1e4, kd=1e2)
    sim.start_recording(path, rate_hz=1000.0)
    sim.step(**stand.update(0.0, sim.observe()))
    sim.run(stand, 0.1)
    with pytest.raises(argos.RecordError, match="already running"):
        sim.run(stand, 0.1, record=tmp_path / "other.mcap")
    sim.stop_recording()
    run = argos.read_run(path)
    assert len(run["t"]) == 101
    assert run["summary"]["steps"] == 101


# ---------------------------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------------------------


def test_controller_errors() -> None:
    with pytest.raises(argos.ControllerError, match="workspace"):
        argos.ToeTrajectoryController(step_length=5.0)
    with pytest.raises(argos.ControllerError):
        argos.ToeTrajectoryController(period=float("nan"))
    with pytest.raises(argos.ControllerError):
        argos.ToeTrajectoryController(kd=(-1.0, 0.0, 0.0))
    with pytest.raises(argos.ControllerError):
        argos.JointPdStand(kp=-1.0)
    with pytest.raises(argos.InvalidInputError):
        argos.JointPdStand(q_des=np.zeros(11))
    with pytest.raises(argos.InvalidInputError):
        argos.ToeTrajectoryController(kp=(1.0, 2.0))
    assert issubclass(argos.ControllerError, argos.ArgosError)

    ctrl = argos.ToeTrajectoryController()
    stand = argos.JointPdStand()
    obs = argos.Sim().observe()
    for key, index in [("qd", 3), ("base_position", 2), ("foot_forces", (1, 2)), ("tau", 0)]:
        bad: dict[str, Any] = dict(obs)
        bad[key] = np.array(bad[key])
        bad[key][index] = float("nan")
        for c in (ctrl, stand):
            with pytest.raises(argos.ControllerError, match="bad observation"):
                c.update(bad["t"], bad)
    with pytest.raises(argos.ControllerError, match="time"):
        ctrl.update(float("inf"), obs)
    missing: dict[str, Any] = dict(obs)
    del missing["q"]
    with pytest.raises(argos.InvalidInputError, match="lacks `q`"):
        ctrl.update(0.0, missing)
    short = dict(obs, q=obs["q"][:11])
    with pytest.raises(argos.InvalidInputError):
        stand.update(0.0, short)
    with pytest.raises(argos.InvalidInputError, match="unit quaternion"):
        ctrl.update(0.0, dict(obs, base_orientation=[2.0, 0.0, 0.0, 0.0]))
    with pytest.raises(argos.InvalidInputError):
        ctrl.foot_reference("XX", 0.0)
    # The failed updates left the controller usable.
    assert set(ctrl.update(0.0, obs)) == COMMAND_KEYS


def test_run_errors() -> None:
    sim = argos.Sim()
    with pytest.raises(TypeError, match="native controller"):
        sim.run(object(), 1.0)  # type: ignore[arg-type]
    stand = argos.JointPdStand()
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(argos.InvalidInputError):
            sim.run(stand, bad)
    with pytest.raises(argos.InvalidInputError):
        sim.run(stand, 1.0, rate_hz=0.0)
    with pytest.raises(argos.RecordError):
        sim.run(stand, 1.0, record="/no/such/dir/x.mcap")
    assert sim.time == 0.0
    assert sim.run(stand, 0.0)["steps"] == 0


def test_ctrl_c_stops_the_run_and_finishes_the_recording(tmp_path: Path, sigint_raises: None) -> None:
    # The GIL is released during the run: the timer thread gets to interrupt the main thread.
    path = tmp_path / "interrupted.mcap"
    ctrl = argos.ToeTrajectoryController()
    sim = walking_sim(ctrl)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt) as info:
        sim.run(ctrl, 60.0, record=path)
    timer.join()
    summary = info.value.summary  # type: ignore[attr-defined]
    assert summary["stop"] == {"kind": "stopped", "message": "interrupted"}
    assert 0.0 < summary["simulated_time"] < 60.0 and sim.time == pytest.approx(summary["simulated_time"])
    assert argos.read_run(path)["summary"]["stop"]["kind"] == "stopped"


def test_a_diverging_run_still_finishes_its_recording(tmp_path: Path) -> None:
    # The trot on the stiff ground of the statics experiments (k = 1e5 N/m, b = 1e4 N s/m, too
    # stiff for a 1 ms step under foot impacts) diverges within half a second. argos-sim reports
    # it as SimError, or (a bug in argos-sim at the time of writing) panics while restoring the
    # state; either way the file is complete and says the simulator failed.
    path = tmp_path / "diverged.mcap"
    ctrl = argos.ToeTrajectoryController()
    sim = argos.Sim(config=argos.SimConfig.statics_experiment())
    sim.reset_standing(ctrl.initial_joint_angles())
    try:
        sim.run(ctrl, 1.0, record=path)
    except argos.SimError as e:
        assert e.summary["stop"]["kind"] == "simulator_failed"  # type: ignore[attr-defined]
    except BaseException as e:
        if type(e).__name__ != "PanicException":
            raise
    else:
        pytest.skip("the trot on the statics ground no longer diverges")
    summary = argos.read_run(path)["summary"]
    assert summary["stop"]["kind"] == "simulator_failed"
    assert 0 < summary["steps"] < 1000
