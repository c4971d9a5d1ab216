"""The simulator (argos-sim) through the Python bindings: section 2.6, free fall, determinism,
pushes, terrain, the state round trip and the errors."""

import math
from typing import Any, Mapping

import numpy as np
import pytest

import argos

# Table 2-7, simulation (forward dynamics) column: (abad, hip, knee) [N m].
TABLE_2_7_SIM = {"front": (-9.4, -9.9, -34.1), "rear": (-20.7, -10.6, -50.0)}
TORQUE_TOL = 0.5  # N m
TOTAL_MASS = 52.96  # kg, Table 2-1

OBS_KEYS = {
    "t": (),
    "q": (12,),
    "qd": (12,),
    "tau": (12,),
    "base_position": (3,),
    "base_orientation": (4,),
    "base_euler": (3,),
    "base_linear_velocity": (3,),
    "base_angular_velocity": (3,),
    "foot_forces": (4, 3),
    "contact": (4,),
}


def hold(sim: argos.Sim, steps: int, kp: float = 1e6, kd: float = 1e4) -> Mapping[str, Any]:
    q = argos.thesis_stance()
    obs = sim.observe()
    for _ in range(steps):
        obs = sim.step(q, kp=kp, kd=kd)
    return obs


@pytest.fixture(scope="module")
def stand():
    """Section 2.6: the thesis stance held under Table 2-6's PD on the stiff ground, 1.5 s."""
    sim = argos.Sim(argos.RobotModel.argos(), argos.SimConfig.statics_experiment())
    return sim, hold(sim, 1500)


# ---------------------------------------------------------------------------------------------
# Section 2.6
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("leg", argos.LEGS)
def test_section_2_6_torques_match_table_2_7_simulation_column(stand, leg):
    _, obs = stand
    want = TABLE_2_7_SIM["front" if leg.startswith("F") else "rear"]
    i = argos.LEGS.index(leg)
    got = obs["tau"][3 * i : 3 * i + 3]
    np.testing.assert_allclose(got, want, atol=TORQUE_TOL, err_msg=f"{leg} (abad, hip, knee)")


def test_section_2_6_feet_carry_the_weight(stand):
    sim, obs = stand
    assert sim.total_mass == pytest.approx(TOTAL_MASS, abs=1e-9)
    weight = TOTAL_MASS * 9.81
    assert obs["foot_forces"][:, 2].sum() == pytest.approx(weight, rel=1e-3)
    assert obs["contact"].dtype == np.bool_
    assert obs["contact"].tolist() == [True] * 4
    # At rest: the trunk stays level and still.
    assert np.abs(obs["base_euler"]).max() < 1e-3
    assert np.abs(obs["base_linear_velocity"]).max() < 1e-6


def test_observation_layout(stand):
    sim, obs = stand
    assert set(obs) == set(OBS_KEYS) | {"imu"}
    assert isinstance(obs["t"], float)
    # The IMU sample of the period: trunk-frame gyro and specific force (about +g up standing).
    assert obs["imu"]["gyro"].shape == obs["imu"]["accel"].shape == (3,)
    assert obs["imu"]["accel"][2] == pytest.approx(9.81, abs=0.1)
    for key, shape in OBS_KEYS.items():
        if shape:
            assert obs[key].shape == shape, key
    assert obs["t"] == pytest.approx(1.5) and sim.time == obs["t"]
    # The quaternion is (w, x, y, z) and agrees with the Euler angles.
    w, x, y, z = obs["base_orientation"]
    assert w > 0.99 and np.linalg.norm(obs["base_orientation"]) == pytest.approx(1.0)
    assert math.atan2(2 * (w * y - z * x), 1) == pytest.approx(obs["base_euler"][1], abs=1e-9)
    # observe() without noise repeats the last step's observation.
    again = sim.observe()
    for key in OBS_KEYS:
        np.testing.assert_array_equal(again[key], obs[key], err_msg=key)
    assert sim.time == obs["t"]


def test_queries(stand):
    sim, obs = stand
    feet = sim.foot_positions()
    assert feet.shape == (4, 3)
    radius = argos.RobotModel.argos().leg("FL").foot_radius
    # Feet pressed slightly into the stiff ground (k = 1e5 N/m: ~1-1.5 mm under 106-154 N).
    assert np.all(feet[:, 2] < radius) and np.all(feet[:, 2] > radius - 3e-3)
    p, ang = sim.momentum()
    assert p.shape == ang.shape == (3,)
    assert np.abs(p).max() < 1e-4
    com = sim.center_of_mass()
    model = argos.RobotModel.argos()
    np.testing.assert_allclose(com - obs["base_position"], model.com_body(obs["q"]), atol=2e-3)
    poses = sim.link_poses()
    assert len(poses) == 13
    names = [name for name, _, _ in poses]
    assert names[0] == "trunk"
    assert names[1:4] == ["FL_abad", "FL_thigh", "FL_calf"]
    for name, pos, quat in poses:
        assert pos.shape == (3,) and quat.shape == (4,), name
        assert np.linalg.norm(quat) == pytest.approx(1.0)
    np.testing.assert_allclose(poses[0][1], obs["base_position"], atol=1e-12)
    np.testing.assert_allclose(poses[0][2], obs["base_orientation"], atol=1e-12)
    assert isinstance(sim.config, argos.SimConfig) and sim.config.contact_stiffness == 1e5
    assert sim.model.total_mass == pytest.approx(TOTAL_MASS)


# ---------------------------------------------------------------------------------------------
# Free fall, pushes, determinism
# ---------------------------------------------------------------------------------------------


def test_free_fall_matches_g():
    sim = argos.Sim()
    sim.reset(base_position=[0.0, 0.0, 10.0])
    assert sim.time == 0.0
    c0 = sim.center_of_mass()
    for _ in range(500):
        obs = sim.step(argos.thesis_stance(), kp=0.0, kd=0.0)
    assert obs["contact"].tolist() == [False] * 4
    assert np.abs(obs["foot_forces"]).max() == 0.0
    p, _ = sim.momentum()
    v = p / sim.total_mass
    assert abs(v[2] + 9.81 * 0.5) < 1e-9
    assert np.abs(v[:2]).max() < 1e-9
    # Semi-implicit Euler: z = z0 - g t^2/2 - g h t/2.
    dz = sim.center_of_mass()[2] - c0[2]
    assert dz == pytest.approx(-0.5 * 9.81 * 0.25 - 0.5 * 9.81 * 1e-3 * 0.5, abs=1e-9)


def test_a_push_changes_momentum_by_its_impulse():
    cfg = argos.SimConfig()
    cfg.gravity = [0.0, 0.0, 0.0]
    # 100 N for 100 physics steps of 1 ms (the window ends between two steps).
    cfg.add_push(0.0, 0.0995, [100.0, 0.0, 0.0], torque=[0.0, 0.0, 5.0], point=[0.1, 0.0, 0.0])
    sim = argos.Sim(config=cfg)
    sim.reset(base_position=[0, 0, 10])
    p0, l0 = sim.momentum()
    np.testing.assert_allclose(p0, 0.0, atol=1e-12)
    for _ in range(150):
        sim.step(argos.thesis_stance(), kp=200.0, kd=5.0)
    p, _ = sim.momentum()
    np.testing.assert_allclose(p, [10.0, 0.0, 0.0], atol=1e-9)
    cfg.clear_pushes()
    assert "pushes = []" in cfg.to_toml()


def noisy_run(seed: int, steps: int = 50) -> list[Mapping[str, Any]]:
    cfg = argos.SimConfig()
    cfg.set_noise(
        seed,
        joint_position=1e-3,
        joint_velocity=1e-2,
        base_position=1e-3,
        base_orientation=1e-3,
        base_linear_velocity=1e-2,
        base_angular_velocity=1e-2,
        foot_force=1.0,
    )
    sim = argos.Sim(config=cfg)
    q = argos.thesis_stance()
    return [sim.step(q, kp=2000.0, kd=50.0) for _ in range(steps)]


def test_identical_runs_are_identical():
    a, b = noisy_run(7), noisy_run(7)
    for oa, ob in zip(a, b):
        for key in OBS_KEYS:
            np.testing.assert_array_equal(oa[key], ob[key], err_msg=key)
    c = noisy_run(8)
    assert not np.array_equal(a[-1]["q"], c[-1]["q"])
    # Noise applies to observations, not to the state.
    cfg = argos.SimConfig()
    cfg.set_noise(7, joint_position=1e-3)
    sim = argos.Sim(config=cfg)
    obs = sim.observe()
    assert not np.array_equal(obs["q"], sim.state()["q"])
    np.testing.assert_allclose(obs["q"], sim.state()["q"], atol=1e-2)


def test_reset_reseeds_and_restores():
    cfg = argos.SimConfig()
    cfg.set_noise(3, joint_position=1e-3)
    sim = argos.Sim(config=cfg)
    q = argos.thesis_stance()
    first = [sim.step(q, kp=2000.0, kd=50.0)["q"] for _ in range(20)]
    sim.reset()
    second = [sim.step(q, kp=2000.0, kd=50.0)["q"] for _ in range(20)]
    np.testing.assert_array_equal(first, second)


# ---------------------------------------------------------------------------------------------
# State, reset, commands
# ---------------------------------------------------------------------------------------------


def test_state_round_trip():
    sim = argos.Sim()
    sim.reset(
        base_position=[0.1, -0.2, 3.0],
        base_euler=[0.1, -0.2, 0.3],
        base_linear_velocity=[0.3, -0.1, 0.2],
        base_angular_velocity=[0.2, -0.3, 0.5],
        qd=np.linspace(-1, 1, 12),
    )
    s = sim.state()
    assert set(s) == {
        "base_position",
        "base_euler",
        "q",
        "qd",
        "base_linear_velocity",
        "base_angular_velocity",
    }
    np.testing.assert_allclose(s["base_position"], [0.1, -0.2, 3.0], atol=1e-12)
    np.testing.assert_allclose(s["base_euler"], [0.1, -0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(s["base_linear_velocity"], [0.3, -0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(s["base_angular_velocity"], [0.2, -0.3, 0.5], atol=1e-12)
    np.testing.assert_allclose(s["q"], argos.thesis_stance(), atol=1e-12)
    np.testing.assert_allclose(s["qd"], np.linspace(-1, 1, 12), atol=1e-12)
    for _ in range(10):
        sim.step(argos.thesis_stance(), kp=100.0, kd=2.0)
    s = sim.state()
    sim.reset(**s)
    assert sim.time == 0.0
    for key, value in sim.state().items():
        np.testing.assert_allclose(value, s[key], atol=1e-12, err_msg=key)


def test_reset_standing_and_defaults():
    sim = argos.Sim()
    start = sim.state()
    sim.reset_standing(clearance=0.05)
    assert sim.state()["base_position"][2] == pytest.approx(start["base_position"][2] + 0.05)
    radius = argos.RobotModel.argos().leg("FL").foot_radius
    assert sim.foot_positions()[:, 2].min() == pytest.approx(0.05 + radius)
    sim.reset()
    for key, value in sim.state().items():
        np.testing.assert_allclose(value, start[key], atol=1e-12, err_msg=key)
    # The default base height stands the given joint angles on the ground.
    q = argos.thesis_stance()
    q[[1, 4, 7, 10]] = -0.6
    q[[2, 5, 8, 11]] = 1.2
    sim.reset(q=q)
    assert sim.foot_positions()[:, 2].min() == pytest.approx(radius)
    assert not sim.observe()["contact"].any()  # touching, not yet pressed in
    for _ in range(5):
        obs = sim.step(q, kp=2000.0, kd=50.0)
    assert obs["contact"].all()


def test_scalar_and_array_gains_are_the_same_command():
    q = argos.thesis_stance()
    a, b = argos.Sim(), argos.Sim()
    for _ in range(20):
        oa = a.step(q, kp=2000.0, kd=50.0)
        ob = b.step(list(q), qd_des=np.zeros(12), kp=np.full(12, 2000.0), kd=[50.0] * 12, tau_ff=np.zeros(12))
    for key in OBS_KEYS:
        np.testing.assert_array_equal(oa[key], ob[key], err_msg=key)
    # A pure feed-forward torque is what the drivers apply.
    sim = argos.Sim()
    sim.reset(base_position=[0, 0, 10])
    tau = np.linspace(-5, 5, 12)
    obs = sim.step(q, tau_ff=tau)
    np.testing.assert_allclose(obs["tau"], tau, atol=1e-12)


def test_saturation_at_the_torque_limit():
    cfg = argos.SimConfig()
    cfg.torque_limit = 7.0
    sim = argos.Sim(config=cfg)
    sim.reset(base_position=[0, 0, 10])
    obs = sim.step(argos.thesis_stance(), tau_ff=np.full(12, 50.0))
    np.testing.assert_allclose(obs["tau"], 7.0)


# ---------------------------------------------------------------------------------------------
# SimConfig
# ---------------------------------------------------------------------------------------------


def test_config_defaults_properties_and_toml():
    c = argos.SimConfig()
    assert c.control_period == 1e-3 and c.substeps == 1
    np.testing.assert_array_equal(c.gravity, [0.0, 0.0, -9.81])
    assert (c.contact_stiffness, c.contact_damping) == (1e4, 5e2)
    assert (c.mu_static, c.mu_kinetic) == (0.9, 0.88)
    assert c.torque_limit is None and c.momentum_correction is True
    s = argos.SimConfig.statics_experiment()
    assert (s.contact_stiffness, s.contact_damping) == (1e5, 1e4)
    assert s != c and argos.SimConfig.from_toml(s.to_toml()) == s
    c.control_period = 2e-3
    c.substeps = 4
    c.gravity = np.array([0.0, 0.0, -1.62])
    c.contact_stiffness = 2e4
    c.contact_damping = 0.0
    # Each setter validates the whole configuration: lower mu_kinetic before mu_static.
    with pytest.raises(argos.SimError, match="exceeds static friction"):
        c.mu_static = 0.5
    c.mu_kinetic = 0.4
    c.mu_static = 0.5
    c.torque_limit = 30.0
    c.momentum_correction = False
    back = argos.SimConfig.from_toml(c.to_toml())
    assert back == c
    assert (back.control_period, back.substeps, back.torque_limit) == (2e-3, 4, 30.0)
    c.torque_limit = None
    assert c.torque_limit is None
    partial = argos.SimConfig.from_toml("substeps = 2\n[contact]\nstiffness = 1e5\n")
    assert partial.substeps == 2 and partial.contact_stiffness == 1e5 and partial.mu_static == 0.9


@pytest.mark.parametrize(
    "name, value",
    [
        ("control_period", 0.0),
        ("control_period", math.nan),
        ("substeps", 0),
        ("substeps", -1),
        ("substeps", 10_001),
        ("gravity", [0.0, math.inf, 0.0]),
        ("contact_stiffness", -1.0),
        ("contact_damping", math.nan),
        ("mu_static", 0.5),  # below mu_kinetic 0.88
        ("mu_kinetic", 1.0),  # above mu_static 0.9
        ("torque_limit", 0.0),
    ],
)
def test_invalid_setters_raise_and_leave_the_config_unchanged(name, value):
    c = argos.SimConfig()
    before = c.to_toml()
    with pytest.raises(argos.SimError, match="invalid simulator configuration"):
        setattr(c, name, value)
    assert c.to_toml() == before


def test_wrong_lengths_in_the_config_are_invalid_input():
    c = argos.SimConfig()
    with pytest.raises(argos.InvalidInputError):
        c.gravity = [0.0, -9.81]
    with pytest.raises(argos.InvalidInputError):
        c.add_push(0.0, 1.0, [1.0, 2.0])
    with pytest.raises(argos.InvalidInputError):
        c.set_terrain_heightfield([0.0], 0.1, np.zeros((3, 3)))
    assert c == argos.SimConfig()


def test_terrain_and_config_errors():
    with pytest.raises(argos.SimError, match="contact.stiffness"):
        argos.SimConfig.from_toml("[contact]\nstiffness = -1.0\n")
    with pytest.raises(argos.SimError, match="cannot parse"):
        argos.SimConfig.from_toml("no_such_field = 1\n")
    c = argos.SimConfig()
    with pytest.raises(argos.SimError, match="step edges must increase"):
        c.set_terrain_steps(0, [1.0, 0.5], [0, 0, 0])
    with pytest.raises(argos.SimError, match="one more height"):
        c.set_terrain_steps(0, [1.0], [0.0])
    with pytest.raises(argos.SimError):
        c.set_terrain_plane(0.0, 1.6, 0.0)
    with pytest.raises(argos.SimError):
        c.set_terrain_flat(math.nan)
    with pytest.raises(argos.SimError, match="rectangular"):
        c.set_terrain_heightfield([0.0, 0.0], 0.1, [[0.0, 0.0], [0.0]])
    with pytest.raises(argos.SimError):
        c.set_terrain_heightfield([0.0, 0.0], -0.1, np.zeros((2, 2)))
    with pytest.raises(argos.SimError, match="pushes"):
        c.add_push(0.0, -1.0, [1.0, 0.0, 0.0])
    with pytest.raises(argos.SimError, match="noise.foot_force"):
        c.set_noise(1, foot_force=-1.0)
    assert c == argos.SimConfig()
    assert issubclass(argos.SimError, argos.ArgosError)


def test_terrains_set_the_starting_height():
    flat = argos.Sim().state()["base_position"][2]
    cases = []
    c = argos.SimConfig()
    c.set_terrain_flat(0.2)
    cases.append(c)
    c = argos.SimConfig()
    c.set_terrain_plane(0.2, 0.1, 0.5)
    cases.append(c)
    c = argos.SimConfig()
    c.set_terrain_steps(0.0, [-2.0, 2.0], [0.0, 0.2, 0.4])
    cases.append(c)
    c = argos.SimConfig()
    c.set_terrain_heightfield([-2.0, -2.0], 0.5, np.full((9, 9), 0.2))
    cases.append(c)
    for cfg in cases:
        sim = argos.Sim(config=cfg)
        assert sim.state()["base_position"][2] == pytest.approx(flat + 0.2), cfg.to_toml()
    assert 'type = "heightfield"' in cases[-1].to_toml()


# ---------------------------------------------------------------------------------------------
# Errors of the simulator
# ---------------------------------------------------------------------------------------------


def test_rejected_commands_keep_the_state():
    sim = argos.Sim()
    q = argos.thesis_stance()
    for _ in range(5):
        sim.step(q, kp=2000.0, kd=50.0)
    t, state = sim.time, sim.state()
    bad_q = q.copy()
    bad_q[4] = math.nan
    with pytest.raises(argos.SimError, match="FR_hip"):
        sim.step(bad_q, kp=2000.0, kd=50.0)
    assert sim.time == t
    with pytest.raises(argos.SimError, match="NaN or infinity"):
        sim.step(q, tau_ff=[0.0] * 11 + [math.inf])
    with pytest.raises(argos.SimError, match="non-negative"):
        sim.step(q, kp=-1.0)
    assert sim.time == t
    for key, value in sim.state().items():
        np.testing.assert_array_equal(value, state[key], err_msg=key)
    # The simulator carries on.
    assert sim.step(q, kp=2000.0, kd=50.0)["t"] == pytest.approx(t + 1e-3)


def test_wrong_inputs_are_invalid_input():
    sim = argos.Sim()
    q = argos.thesis_stance()
    with pytest.raises(argos.InvalidInputError, match="must have 12 elements, got 11"):
        sim.step(q[:11])
    with pytest.raises(argos.InvalidInputError):
        sim.step(q, kp=[1.0, 2.0])
    with pytest.raises(argos.InvalidInputError):
        sim.step(q, qd_des=np.zeros(13))
    with pytest.raises(TypeError):
        sim.step(q, kd="stiff")
    assert sim.time == 0.0
    with pytest.raises(argos.InvalidInputError):
        sim.reset(base_position=[0.0, 0.0])
    with pytest.raises(argos.InvalidInputError):
        sim.reset(base_euler=[0.0, math.nan, 0.0])
    with pytest.raises(argos.InvalidInputError):
        sim.reset(qd=[0.0] * 12 + [1.0])
    with pytest.raises(argos.InvalidInputError):
        sim.reset_standing(clearance=math.inf)
    with pytest.raises(argos.SimError, match="invalid initial state: .*outside its limits"):
        sim.reset(q=np.full(12, 3.0))
