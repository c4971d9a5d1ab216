"""Framework 2 of the thesis (section 4.3) from Python: ``argos.walk`` (the CLI's ``argos walk``),
``ForceDistributionController`` under ``Sim.run`` and stepped from Python, the force QP
``ForceDistribution`` on its own, and the errors of all three."""

import _thread
import math
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import argos

COMMAND_KEYS = {"q_des", "qd_des", "kp", "kd", "tau_ff"}
RUN_KEYS_N = {
    "t": (),
    "q": (12,),
    "qd": (12,),
    "tau": (12,),
    "q_des": (12,),
    "qd_des": (12,),
    "kp": (12,),
    "kd": (12,),
    "tau_ff": (12,),
    "base_position": (3,),
    "base_euler": (3,),
    "base_linear_velocity": (3,),
    "base_angular_velocity": (3,),
    "base_orientation": (4,),
    "foot_forces": (4, 3),
    "foot_positions": (4, 3),
    "contact": (4,),
}
CONTROLLER_KEYS = {
    "controller_t": (),
    "stride_phase": (4,),
    "leg_mode": (4,),
    "desired_com": (3,),
    "com": (3,),
    "wrench": (6,),
    "qp_forces": (4, 3),
    "footholds": (4, 3),
    "qp_solve_time": (),
}
WALK_DURATION = 3.0
GAIT_PERIOD = 0.8  # s (4.3.10)


@pytest.fixture(scope="module")
def vmc_run() -> dict[str, Any]:
    """3 s of framework 2 at 0.4 m/s on flat ground (the settle time, then ~3.5 strides)."""
    return argos.walk(controller="vmc", vx=0.4, duration=WALK_DURATION)


# ---------------------------------------------------------------------------------------------
# argos.walk
# ---------------------------------------------------------------------------------------------


def test_vmc_walk_tracks_the_commanded_velocity(vmc_run: dict[str, Any]) -> None:
    s = vmc_run["summary"]
    assert s["stop"] == {"kind": "completed"}
    assert s["controller"] == "force_distribution"
    assert s["steps"] == 3000 and s["simulated_time"] == pytest.approx(WALK_DURATION)
    assert not s["fell"] and s["min_base_height"] > 0.7
    # Mean forward velocity over the last two strides (whole strides: no bias from the phase).
    t, v = vmc_run["t"], vmc_run["base_linear_velocity"]
    last = t > t[-1] - 2 * GAIT_PERIOD
    assert v[last, 0].mean() == pytest.approx(0.4, rel=0.1)
    assert abs(v[last, 1].mean()) < 0.05
    assert 0.3 < s["steady_mean_base_velocity"][0] < 0.5
    assert abs(s["steady_mean_yaw_rate"]) < 0.05
    roll, pitch = s["steady_max_roll_pitch"]
    assert roll < math.radians(5.0) and pitch < math.radians(5.0)
    qp = s["qp"]
    assert qp["solves"] == 3000 and qp["failures"] == 0
    assert 0.0 < qp["median_us"] <= qp["p99_us"] and qp["max_iterations"] > 0
    assert vmc_run["faults"] == {"ik": 0, "contact_recoveries": 0, "qp_failures": 0}
    assert vmc_run["command"] == {"vx": 0.4, "vy": 0.0, "yaw_rate": 0.0}


def test_walk_arrays_have_consistent_shapes(vmc_run: dict[str, Any]) -> None:
    n = round(WALK_DURATION * 250.0)
    for key, shape in {**RUN_KEYS_N, **CONTROLLER_KEYS}.items():
        assert vmc_run[key].shape == (n, *shape), key
    assert vmc_run["contact"].dtype == np.bool_
    assert vmc_run["leg_mode"].dtype == np.uint8
    # The controller's rows carry the time of the tick, one control period before the time
    # after the step of the robot's rows.
    np.testing.assert_allclose(vmc_run["controller_t"], vmc_run["t"] - 1e-3, atol=1e-9)
    assert np.all(np.diff(vmc_run["t"]) > 0)
    assert "[contact]" in vmc_run["config_toml"]


def test_walk_controller_arrays_describe_the_trot(vmc_run: dict[str, Any]) -> None:
    mode = vmc_run["leg_mode"]
    assert set(np.unique(mode)) <= {0, 1, 2} and {0, 1} <= set(np.unique(mode))
    phase = vmc_run["stride_phase"]
    assert np.all((phase >= 0.0) & (phase < 1.0))
    f = vmc_run["qp_forces"]
    stance = mode == 1
    # Swing feet get no QP force; stance feet at least F_min = 2 N and within the pyramid.
    assert np.all(f[~stance] == 0.0)
    fz = f[..., 2][stance]
    assert np.all(fz >= 2.0 - 1e-6)
    assert np.all(np.abs(f[..., 0][stance]) <= 0.8 * fz + 1e-6)
    assert np.all(np.abs(f[..., 1][stance]) <= 0.8 * fz + 1e-6)
    # The QP forces carry the weight on average (a walk at constant speed).
    weight = argos.RobotModel.argos().total_mass * argos.GRAVITY
    assert f[..., 2].sum(axis=1).mean() == pytest.approx(weight, rel=0.05)
    assert np.all(np.isfinite(vmc_run["qp_solve_time"])) and np.all(vmc_run["qp_solve_time"] > 0)
    # The desired CoM moves forward with the robot.
    assert vmc_run["desired_com"][-1, 0] - vmc_run["desired_com"][0, 0] > 0.5
    np.testing.assert_allclose(vmc_run["wrench"][:, 2].mean(), weight, rtol=0.1)


def test_walk_records_to_a_file(tmp_path: Path) -> None:
    path = tmp_path / "walk.mcap"
    run = argos.walk(vx=0.3, duration=1.0, record=path, record_rate=100.0)
    assert path.is_file()
    back = argos.read_run(path)
    assert len(run["t"]) == len(back["t"]) == 100
    for key in (*RUN_KEYS_N, *CONTROLLER_KEYS):
        np.testing.assert_array_equal(run[key], back[key], err_msg=key)
    assert back["summary"]["steps"] == run["summary"]["steps"] == 1000
    assert back["summary"]["qp"]["solves"] == run["summary"]["qp"]["solves"]


@pytest.mark.parametrize("controller, rate", [("toe", 300.0), ("vmc", 1000.0), ("vmc", 7.0)])
def test_walk_arrays_are_the_rows_of_its_recording(
    tmp_path: Path, controller: str, rate: float
) -> None:
    # walk collects its arrays in memory while it runs: bit for bit the rows read_run reads
    # from the MCAP the same walk records, a row every k-th control period from the first,
    # k = round(1 / (rate * 1 ms)); and the same rows without a file (but the QP's wall-clock
    # solve times).
    path = tmp_path / "walk.mcap"
    run = argos.walk(controller=controller, duration=0.5, record=path, record_rate=rate)
    back = argos.read_run(path)
    every = max(1, round(1.0 / (rate * 1e-3)))
    rows = math.ceil(500 / every)
    assert len(run["t"]) == len(back["t"]) == rows
    np.testing.assert_allclose(run["t"], 1e-3 * (1 + every * np.arange(rows)), rtol=1e-12)
    controller_rows = rows if controller == "vmc" else 0
    assert len(run["controller_t"]) == controller_rows
    for key in (*RUN_KEYS_N, *CONTROLLER_KEYS):
        np.testing.assert_array_equal(run[key], back[key], err_msg=key)
        assert run[key].dtype == back[key].dtype, key
    assert run["config_toml"] == back["config_toml"]
    assert back["summary"]["steps"] == run["summary"]["steps"] == 500
    unrecorded = argos.walk(controller=controller, duration=0.5, record_rate=rate)
    for key in (*RUN_KEYS_N, *CONTROLLER_KEYS):
        if key != "qp_solve_time":
            np.testing.assert_array_equal(unrecorded[key], run[key], err_msg=key)
    assert unrecorded["config_toml"] == run["config_toml"]


def test_toe_walk() -> None:
    run = argos.walk(controller="toe", duration=WALK_DURATION)
    s = run["summary"]
    assert s["controller"] == "toe_trajectory" and s["stop"]["kind"] == "completed"
    assert not s["fell"] and s["qp"] is None
    assert 0.2 < s["steady_mean_base_velocity"][0] < 0.6
    n = round(WALK_DURATION * 250.0)
    for key, shape in RUN_KEYS_N.items():
        assert run[key].shape == (n, *shape), key
    for key, shape in CONTROLLER_KEYS.items():
        assert run[key].shape == (0, *shape), key
    assert run["faults"]["qp_failures"] == 0
    # The ground of 4.2.3 (contact damping 1e3 N s/m).
    assert "damping = 1000.0" in run["config_toml"]


def test_walk_on_a_step_with_a_push_and_a_sim_config() -> None:
    config = argos.SimConfig()
    config.contact_damping = 800.0
    run = argos.walk(
        vx=0.4,
        duration=2.5,
        terrain="step",
        step_height=-0.03,
        pushes=[(0.0, 120.0, 1.0, 0.2)],
        sim_config=config,
        record_rate=50.0,
    )
    assert 'type = "steps"' in run["config_toml"] and "-0.03" in run["config_toml"]
    assert "damping = 800.0" in run["config_toml"]
    assert "[[pushes]]" in run["config_toml"]
    assert not run["summary"]["fell"]
    t, v = run["t"], run["base_linear_velocity"]
    # The push to the left shows up as a lateral velocity.
    assert v[(t > 1.0) & (t < 1.6), 1].max() > 0.05
    hill = argos.walk(duration=0.3, terrain="hill", angle_deg=5.0, record_rate=10.0)
    assert 'type = "heightfield"' in hill["config_toml"]


def test_walk_params_dict() -> None:
    ctrl = argos.ForceDistributionController()
    params = ctrl.params
    params["swing_height"] = 0.06
    params["gait"]["offsets"] = np.array([0.0, 0.5, 0.5, 0.0])  # NumPy arrays are accepted
    params["qp"]["mu"] = np.float64(0.7)
    run = argos.walk(duration=0.5, params=params, record_rate=10.0)
    assert not run["summary"]["fell"]
    toe = argos.walk(
        controller="toe", duration=0.2, params={"swing_height": 0.05}, record_rate=10.0
    )
    assert toe["summary"]["stop"]["kind"] == "completed"


def test_walk_errors(tmp_path: Path) -> None:
    with pytest.raises(argos.ControllerError, match=r"walk command must be finite.*vx: NaN"):
        argos.walk(vx=float("nan"), duration=1.0)
    with pytest.raises(argos.ControllerError, match="walk command"):
        argos.walk(vx=4.0, duration=1.0)
    with pytest.raises(argos.ControllerError, match="walk command"):
        argos.walk(controller="toe", yaw_rate=float("inf"), duration=1.0)
    with pytest.raises(
        argos.InvalidInputError,
        match=r"unknown terrain `moon` \(expected one of flat, ramp, hill, step\)",
    ):
        argos.walk(terrain="moon", duration=1.0)  # type: ignore[arg-type]
    with pytest.raises(argos.InvalidInputError, match="unknown controller `pid`"):
        argos.walk(controller="pid", duration=1.0)  # type: ignore[arg-type]
    with pytest.raises(argos.ControllerError, match=r"params: unknown field `foo`, expected"):
        argos.walk(params={"foo": 1.0}, duration=1.0)
    with pytest.raises(argos.ControllerError, match="unknown field `nu`"):
        argos.walk(params={"qp": {"nu": 0.5}}, duration=1.0)
    with pytest.raises(argos.ControllerError, match="unknown field `eta`"):
        argos.walk(controller="toe", params={"eta": 1.2}, duration=1.0)
    with pytest.raises(argos.ControllerError, match="invalid type"):
        argos.walk(params={"eta": "high"}, duration=1.0)
    with pytest.raises(argos.ControllerError, match=r"params\.qp\.mu must be finite"):
        argos.walk(params={"qp": {"mu": float("nan")}}, duration=1.0)
    with pytest.raises(argos.ControllerError, match="framework-2 parameters"):
        argos.walk(params={"recovery_speed": 0.0}, duration=1.0)
    with pytest.raises(TypeError, match="params must be a dict"):
        argos.walk(params=[1.0], duration=1.0)  # type: ignore[arg-type]
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(argos.ControllerError, match="duration must be positive"):
            argos.walk(duration=bad)
    with pytest.raises(argos.InvalidInputError, match="terrain"):
        argos.walk(terrain="ramp", angle_deg=float("nan"), duration=1.0)
    with pytest.raises(argos.InvalidInputError, match="push 0"):
        argos.walk(pushes=[(1.0, 2.0, 3.0)], duration=1.0)
    with pytest.raises(argos.InvalidInputError, match="push 1"):
        argos.walk(pushes=[(1.0, 2.0, 0.5, 0.1), (1.0, 2.0, -1.0, 0.1)], duration=1.0)
    with pytest.raises(argos.InvalidInputError, match="push 0"):
        argos.walk(pushes=[(float("nan"), 0.0, 0.5, 0.1)], duration=1.0)
    with pytest.raises(argos.InvalidInputError, match="recording rate"):
        argos.walk(record_rate=0.0, duration=1.0)
    with pytest.raises(argos.RecordError):
        argos.walk(record="/no/such/dir/walk.mcap", duration=0.1)
    assert issubclass(argos.ControllerError, argos.ArgosError)


def test_ctrl_c_stops_a_walk_and_finishes_its_recording(tmp_path: Path, sigint_raises: None) -> None:
    # The GIL is released during the walk: the timer thread gets to interrupt the main thread.
    path = tmp_path / "interrupted.mcap"
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt) as info:
        argos.walk(duration=60.0, record=path)
    timer.join()
    summary = info.value.summary  # type: ignore[attr-defined]
    assert summary["stop"] == {"kind": "stopped", "message": "interrupted"}
    assert 0.0 < summary["simulated_time"] < 60.0
    assert argos.read_run(path)["summary"]["stop"]["kind"] == "stopped"


# ---------------------------------------------------------------------------------------------
# ForceDistributionController
# ---------------------------------------------------------------------------------------------


def test_sim_run_with_the_controller_is_argos_walk(vmc_run: dict[str, Any], tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    ctrl = argos.ForceDistributionController(vx=0.4)
    sim = argos.Sim()
    sim.reset_standing(ctrl.initial_joint_angles())
    summary = sim.run(ctrl, WALK_DURATION, record=path)
    assert summary["controller"] == ctrl.name == "force_distribution"
    assert summary["stop"]["kind"] == "completed" and not summary["fell"]
    # The same loop, ground and start as argos.walk: the same run, bit for bit.
    assert summary["final_base_position"] == vmc_run["summary"]["final_base_position"]
    assert summary["qp"] is not None
    assert summary["qp"]["solves"] == vmc_run["summary"]["qp"]["solves"]
    run = argos.read_run(path)
    for key in (*RUN_KEYS_N, *CONTROLLER_KEYS):
        if key != "qp_solve_time":  # wall-clock time
            np.testing.assert_array_equal(run[key], vmc_run[key], err_msg=key)
    faults = ctrl.faults
    assert faults == {"ik": 0, "contact_recoveries": 0, "qp_failures": 0, "qp_solves": 3000}
    tel = ctrl.telemetry
    assert tel["t"] == pytest.approx(WALK_DURATION - 1e-3)
    assert len(tel["leg_mode"]) == 4 and set(tel["leg_mode"]) <= {"swing", "stance", "recovery"}
    assert tel["qp_forces"].shape == tel["footholds"].shape == (4, 3)
    assert tel["wrench"].shape == (6,) and tel["qp"] is not None and tel["qp"]["solved"]
    # The command changes while walking; the next run goes on from the current state.
    ctrl.set_command(0.6, 0.0, 0.0)
    assert ctrl.command == {"vx": 0.6, "vy": 0.0, "yaw_rate": 0.0}
    more = sim.run(ctrl, 1.6)
    assert more["stop"]["kind"] == "completed" and not more["fell"]
    assert sim.time == pytest.approx(WALK_DURATION + 1.6)


def test_python_loop_reproduces_sim_run() -> None:
    a = argos.ForceDistributionController(vx=0.3, yaw_rate=0.2)
    b = argos.ForceDistributionController(vx=0.3, yaw_rate=0.2)
    sim_a, sim_b = argos.Sim(), argos.Sim()
    for sim, ctrl in ((sim_a, a), (sim_b, b)):
        sim.reset_standing(ctrl.initial_joint_angles())
    sim_a.run(a, 0.6)
    obs = sim_b.observe()
    b.reset(obs)
    for _ in range(600):
        cmd = b.update(obs["t"], obs)
        assert set(cmd) == COMMAND_KEYS
        obs = sim_b.step(**cmd)
    state_a: dict[str, Any] = dict(sim_a.state())
    state_b: dict[str, Any] = dict(sim_b.state())
    for key, value in state_a.items():
        np.testing.assert_array_equal(value, state_b[key], err_msg=key)
    assert a.faults == b.faults


def test_controller_parameters_and_errors() -> None:
    ctrl = argos.ForceDistributionController(vx=0.2, vy=-0.1, yaw_rate=0.3)
    assert ctrl.command == {"vx": 0.2, "vy": -0.1, "yaw_rate": 0.3}
    np.testing.assert_allclose(
        ctrl.initial_joint_angles(), [0.0, math.radians(-36.0), math.radians(72.0)] * 4
    )
    assert 0.7 < ctrl.com_height < 1.1
    p = ctrl.params
    assert {"gait", "vmc", "qp", "swing_height", "nominal_stance"} <= set(p)
    assert argos.ForceDistributionController(params=p).params == p
    high = argos.ForceDistributionController(params={"swing_height": 0.1})
    assert high.params["swing_height"] == 0.1
    assert "ForceDistributionController(vx=0.2" in repr(ctrl)

    with pytest.raises(argos.ControllerError, match="walk command"):
        ctrl.set_command(float("nan"))
    with pytest.raises(argos.ControllerError, match="walk command"):
        ctrl.set_command(0.0, 4.0)
    assert ctrl.command == {"vx": 0.2, "vy": -0.1, "yaw_rate": 0.3}
    with pytest.raises(argos.ControllerError, match="walk command"):
        argos.ForceDistributionController(vx=float("nan"))
    with pytest.raises(argos.ControllerError, match="unknown field `foo`"):
        argos.ForceDistributionController(params={"foo": 1})
    with pytest.raises(argos.ControllerError, match="framework-2 parameters"):
        argos.ForceDistributionController(params={"swing_kp": [-1.0, 0.0, 0.0]})
    with pytest.raises(argos.ControllerError, match="force QP parameters"):
        argos.ForceDistributionController(params={"qp": {"mu": -0.5}})

    obs = argos.Sim().observe()
    bad = dict(obs, qd=np.full(12, np.nan))
    with pytest.raises(argos.ControllerError, match="bad observation"):
        ctrl.update(0.0, bad)
    with pytest.raises(argos.ControllerError, match="time"):
        ctrl.update(float("nan"), obs)
    with pytest.raises(argos.InvalidInputError, match="lacks `q`"):
        ctrl.update(0.0, {k: v for k, v in obs.items() if k != "q"})
    assert set(ctrl.update(0.0, obs)) == COMMAND_KEYS


# ---------------------------------------------------------------------------------------------
# ForceDistribution (the QP of 4.3.8)
# ---------------------------------------------------------------------------------------------


def _standing(model: argos.RobotModel) -> tuple[np.ndarray, float]:
    """Contact points relative to the CoM and the weight of the statics of section 2.4."""
    s = model.statics()
    r = np.array([s["legs"][leg]["contact_point_m"] for leg in argos.LEGS]) - s["com_body_m"]
    return r, s["weight_N"]


def test_qp_distributes_the_standing_weight_like_the_statics() -> None:
    model = argos.RobotModel.argos()
    qp = argos.ForceDistribution(model=model)
    r, weight = _standing(model)
    assert qp.f_max == pytest.approx(3.0 * weight)
    forces, solved, iterations = qp.solve([True] * 4, r, [0.0, 0.0, weight, 0.0, 0.0, 0.0])
    assert solved and iterations > 0 and forces.shape == (4, 3)
    # W = 1e-5 shrinks each force by about W F / S ~ 1e-3 N.
    np.testing.assert_allclose(forces.sum(axis=0), [0.0, 0.0, weight], atol=0.05)
    assert forces[0, 2] == pytest.approx(forces[1, 2], abs=1e-3)
    assert forces[2, 2] > forces[0, 2]
    statics = model.statics()
    for i, leg in enumerate(argos.LEGS):
        assert forces[i, 2] == pytest.approx(statics["legs"][leg]["force_N"][2], abs=0.5)
    assert qp.faults == 0


def test_qp_optimum_on_two_legs_with_active_friction() -> None:
    model = argos.RobotModel.argos()
    qp = argos.ForceDistribution(model=model)
    r, weight = _standing(model)
    stance = [True, False, False, True]
    wrench = np.array([500.0, -150.0, weight, 10.0, -20.0, 5.0])
    forces, solved, _ = qp.solve(stance, r, wrench)
    assert solved
    np.testing.assert_array_equal(forces[[1, 2]], 0.0)
    assert qp.feasible(stance, forces)
    # 500 N forward on ~520 N of normal force is beyond mu = 0.8: bounds become active.
    f = forces[[0, 3]]
    slack = np.minimum.reduce(
        [f[:, 2] - 2.0, 0.8 * f[:, 2] - np.abs(f[:, 0]), 0.8 * f[:, 2] - np.abs(f[:, 1])]
    )
    assert slack.min() < 1e-4
    assert forces[:, 0].sum() < 0.8 * forces[:, 2].sum() + 1e-4 < 500.0
    best = qp.objective(stance, r, wrench, forces)
    rng = np.random.default_rng(3)
    probes = 0
    for _ in range(3000):
        f = forces + rng.normal(0.0, rng.choice([1e-2, 1e-1, 1.0]), size=(4, 3))
        f[[1, 2]] = 0.0
        if qp.feasible(stance, f, tol=0.0):
            probes += 1
            assert best <= qp.objective(stance, r, wrench, f) + 1e-6 * best
    assert probes > 20
    none, solved, iterations = qp.solve([False] * 4, r, wrench)
    assert solved and iterations == 0 and np.all(none == 0.0)


def test_qp_parameters_and_input_errors() -> None:
    qp = argos.ForceDistribution(params={"mu": 0.5, "f_max": 1000.0, "f_min": 5.0})
    assert qp.f_max == 1000.0
    assert qp.params == {
        "wrench_weights": [1.0, 1.0, 1.0, 20.0, 20.0, 5.0],
        "force_weight": 1e-5,
        "mu": 0.5,
        "f_min": 5.0,
        "f_max": 1000.0,
    }
    assert argos.ForceDistribution(params=qp.params).params == qp.params
    assert argos.ForceDistribution().params["f_max"] is None
    r, weight = _standing(argos.RobotModel.argos())
    forces, _, _ = qp.solve([True] * 4, r, [300.0, 0.0, weight, 0.0, 0.0, 0.0])
    assert np.all(np.abs(forces[:, 0]) <= 0.5 * forces[:, 2] + 1e-4)
    assert np.all(forces[:, 2] >= 5.0 - 1e-4)

    with pytest.raises(argos.ControllerError, match="unknown field `nu`"):
        argos.ForceDistribution(params={"nu": 0.8})
    with pytest.raises(argos.ControllerError, match="force QP parameters"):
        argos.ForceDistribution(params={"mu": -1.0})
    with pytest.raises(argos.ControllerError, match="force QP parameters"):
        argos.ForceDistribution(params={"f_min": 10.0, "f_max": 5.0})
    with pytest.raises(argos.ControllerError, match="must be finite"):
        argos.ForceDistribution(params={"force_weight": float("inf")})
    wrench = [0.0, 0.0, weight, 0.0, 0.0, 0.0]
    with pytest.raises(argos.InvalidInputError):
        qp.solve([True] * 4, r[:3], wrench)
    with pytest.raises(argos.InvalidInputError):
        qp.solve([True] * 3, r, wrench)
    with pytest.raises(argos.InvalidInputError):
        qp.solve([True] * 4, r, wrench[:5])
    with pytest.raises(argos.InvalidInputError):
        qp.solve([True] * 4, r, [0.0, 0.0, float("nan"), 0.0, 0.0, 0.0])
    bad_r = r.copy()
    bad_r[2, 1] = np.inf
    with pytest.raises(argos.InvalidInputError):
        qp.solve([True] * 4, bad_r, wrench)
    with pytest.raises(argos.InvalidInputError):
        qp.objective([True] * 4, r, wrench, np.zeros((4, 2)))
    assert qp.faults == 0
