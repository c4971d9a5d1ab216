"""Leg kinematics through the Python bindings: FK/IK, Jacobians, frames, and typed errors."""

import math
import re

import numpy as np
import pytest

import argos
from conftest import random_leg_q, random_q12


# --------------------------------------------------------------------------------------------
# Model loading
# --------------------------------------------------------------------------------------------


def test_embedded_model_equals_the_repository_urdf(model):
    embedded = argos.RobotModel.argos()
    assert embedded.name == model.name == "argos"
    assert embedded.total_mass == pytest.approx(52.96, abs=1e-9)
    assert model.total_mass == pytest.approx(embedded.total_mass, abs=1e-12)
    assert 0 < model.trunk_mass < model.total_mass
    for a, b in zip(embedded.legs, model.legs):
        assert a.name == b.name
        np.testing.assert_array_equal(a.hip_position, b.hip_position)
        np.testing.assert_array_equal(a.joint_limits, b.joint_limits)
        assert (a.l1, a.l2, a.l3, a.knee_offset) == (b.l1, b.l2, b.l3, b.knee_offset)


def test_leg_properties(model):
    assert argos.LEGS == ("FL", "FR", "RL", "RR")
    assert argos.JOINTS == ("abad", "hip", "knee")
    assert argos.GRAVITY == 9.81
    assert tuple(leg.name for leg in model.legs) == argos.LEGS
    for i, name in enumerate(argos.LEGS):
        leg = model.leg(name)
        assert leg.name == leg.id == name and leg.index == i
        assert model.leg(name.lower()).name == name
        assert leg.hip_position.shape == (3,)
        assert leg.joint_limits.shape == (3, 2)
        assert np.all(leg.joint_limits[:, 0] < leg.joint_limits[:, 1])
        assert leg.efforts.shape == (3,) and np.all(leg.efforts > 0)
        assert leg.velocities.shape == (3,) and np.all(leg.velocities > 0)
        assert leg.l1 > 0 and leg.l2 > 0 and leg.l3 > 0 and leg.foot_radius > 0
        # Front legs ahead of the trunk origin, left legs' feet on the left.
        assert (leg.hip_position[0] > 0) == name.startswith("F")
    np.testing.assert_array_equal(model.joint_limits[3:6], model.leg("FR").joint_limits)


def test_thesis_stance_and_fk_shapes(model):
    q12 = argos.thesis_stance()
    assert q12.shape == (12,)
    np.testing.assert_allclose(q12[:3], [0.0, -math.pi / 4, math.pi / 2])
    feet = model.foot_positions_body(q12)
    assert feet.shape == (4, 3)
    hip = model.foot_positions_hip(q12)
    for i, leg in enumerate(model.legs):
        q = q12[3 * i : 3 * i + 3]
        np.testing.assert_allclose(feet[i], leg.foot_position_body(q), atol=1e-15)
        np.testing.assert_allclose(hip[i], leg.foot_position(q), atol=1e-15)
        np.testing.assert_allclose(feet[i], leg.hip_position + leg.foot_position(q), atol=1e-15)
    # Left/right mirror images.
    np.testing.assert_allclose(feet[0] * [1, -1, 1], feet[1], atol=1e-15)
    # Lists, tuples and integer arrays are accepted as well as float arrays.
    leg = model.leg("FL")
    np.testing.assert_allclose(leg.foot_position([0, 0, 1]), leg.foot_position(np.array([0.0, 0.0, 1.0])))
    np.testing.assert_allclose(leg.foot_position((0, 0, 1)), leg.foot_position(np.array([0, 0, 1])))


def test_world_feet_follow_the_base_pose(model):
    rng = np.random.default_rng(11)
    for _ in range(20):
        q12 = random_q12(model, rng)
        pos = rng.uniform(-1, 1, 3)
        euler = rng.uniform(-0.5, 0.5, 3)
        r = argos.rotation_from_euler(euler)
        world = model.foot_positions_world(pos, euler, q12)
        np.testing.assert_allclose(world, pos + model.foot_positions_body(q12) @ r.T, atol=1e-14)


# --------------------------------------------------------------------------------------------
# FK / IK / Jacobians
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", argos.LEGS)
def test_fk_ik_round_trip(model, name):
    leg = model.leg(name)
    rng = np.random.default_rng(1)
    for _ in range(300):
        q = random_leg_q(leg, rng)
        p = leg.foot_position(q)
        q_ik = leg.inverse_kinematics(p)
        np.testing.assert_allclose(leg.foot_position(q_ik), p, atol=1e-9)
        leg.check_limits(q_ik)
        pb = leg.foot_position_body(q)
        q_b = leg.inverse_kinematics(pb, frame="body")
        np.testing.assert_allclose(leg.foot_position_body(q_b), pb, atol=1e-9)


def test_ik_recovers_the_thesis_stance(model):
    q = argos.thesis_stance()[:3]
    for leg in model.legs:
        np.testing.assert_allclose(leg.inverse_kinematics(leg.foot_position(q)), q, atol=1e-10)


def _fd_jacobian(f, q, h=1e-6):
    cols = []
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("name", argos.LEGS)
def test_jacobian_matches_finite_differences(model, name):
    leg = model.leg(name)
    rng = np.random.default_rng(2)
    for _ in range(100):
        q = random_leg_q(leg, rng)
        j = leg.jacobian(q)
        assert j.shape == (3, 3)
        j_fd = _fd_jacobian(leg.foot_position, q)
        np.testing.assert_allclose(j, j_fd, atol=1e-8)
        # Body-frame positions differ by a constant: same Jacobian.
        np.testing.assert_allclose(j, _fd_jacobian(leg.foot_position_body, q), atol=1e-8)
        qd = rng.uniform(-5, 5, 3)
        np.testing.assert_allclose(leg.foot_velocity(q, qd), j @ qd, atol=1e-12)


def test_robot_foot_jacobians_match_finite_differences(model):
    rng = np.random.default_rng(12)
    for _ in range(20):
        q12 = random_q12(model, rng)
        jac = model.foot_jacobians(q12)
        assert jac.shape == (4, 3, 3)
        h = 1e-6
        for k in range(12):
            dq = np.zeros(12)
            dq[k] = h
            col = (model.foot_positions_body(q12 + dq) - model.foot_positions_body(q12 - dq)) / (2 * h)
            for i in range(4):
                expected = col[i] if k // 3 == i else np.zeros(3)
                np.testing.assert_allclose(jac[i][:, k % 3] if k // 3 == i else np.zeros(3), expected, atol=1e-8)


@pytest.mark.parametrize("name", argos.LEGS)
def test_jdot_qdot_matches_finite_differences(model, name):
    leg = model.leg(name)
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(100):
        q = random_leg_q(leg, rng)
        qd = rng.uniform(-5, 5, 3)
        # Jdot qd = d/dt (J(q(t)) qd) along q(t) = q + t qd.
        fd = (leg.jacobian(q + h * qd) @ qd - leg.jacobian(q - h * qd) @ qd) / (2 * h)
        np.testing.assert_allclose(leg.jdot_qdot(q, qd), fd, atol=1e-6)


@pytest.mark.parametrize("name", argos.LEGS)
def test_gravity_torques_match_the_potential_energy_gradient_and_stance_torques(model, name):
    # G(q) = dU/dq with U(q) = -m g_body . com_body(q), the potential energy of the whole robot
    # with the trunk held fixed (the trunk's share does not depend on q).
    leg = model.leg(name)
    rng = np.random.default_rng(4)
    i = leg.index
    g = np.array([0.3, -1.2, -9.7])
    # Gravity in the trunk frame for a base orientation R: g_body = R^T g_world.
    for _ in range(20):
        q12 = random_q12(model, rng)
        euler = rng.uniform(-0.4, 0.4, 3)
        r = argos.rotation_from_euler(euler)
        g_body = r.T @ np.array([0.0, 0.0, -argos.GRAVITY])
        tau12 = model.gravity_torques(q12, euler)
        q = q12[3 * i : 3 * i + 3]
        np.testing.assert_allclose(tau12[3 * i : 3 * i + 3], leg.gravity_torques(q, g_body), atol=1e-12)

        def energy(qq):
            q2 = q12.copy()
            q2[3 * i : 3 * i + 3] = qq
            mass, com, _ = model.composite_inertia(q2)
            return -mass * g_body @ com

        h = 1e-6
        fd = np.array([(energy(q + h * e) - energy(q - h * e)) / (2 * h) for e in np.eye(3)])
        np.testing.assert_allclose(leg.gravity_torques(q, g_body), fd, atol=1e-6)
        f = rng.uniform(-100, 300, 3)
        np.testing.assert_allclose(
            leg.stance_torques(q, f, g), leg.gravity_torques(q, g) - leg.jacobian(q).T @ f, atol=1e-12
        )
    q = q12[3 * i : 3 * i + 3]
    np.testing.assert_allclose(leg.gravity_torques(q), leg.gravity_torques(q, [0, 0, -9.81]))


def test_com_and_composite_inertia(model):
    q12 = argos.thesis_stance()
    mass, com, inertia = model.composite_inertia(q12)
    assert mass == pytest.approx(model.total_mass)
    np.testing.assert_allclose(com, model.com_body(q12))
    assert inertia.shape == (3, 3)
    np.testing.assert_allclose(inertia, inertia.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(inertia) > 0)
    srbd = argos.Srbd.from_robot(model, q12)
    assert srbd.mass == pytest.approx(mass)
    np.testing.assert_allclose(srbd.inertia, inertia)
    np.testing.assert_allclose(srbd.inertia @ srbd.inertia_inv, np.eye(3), atol=1e-12)


# --------------------------------------------------------------------------------------------
# Frames, SRBD, LIPM
# --------------------------------------------------------------------------------------------


def test_euler_rotation_and_rate_map():
    e = np.array([0.1, -0.4, 2.0])
    r = argos.rotation_from_euler(e)
    c, s = np.cos, np.sin
    rz = np.array([[c(e[2]), -s(e[2]), 0], [s(e[2]), c(e[2]), 0], [0, 0, 1]])
    ry = np.array([[c(e[1]), 0, s(e[1])], [0, 1, 0], [-s(e[1]), 0, c(e[1])]])
    rx = np.array([[1, 0, 0], [0, c(e[0]), -s(e[0])], [0, s(e[0]), c(e[0])]])
    np.testing.assert_allclose(r, rz @ ry @ rx, atol=1e-15)
    np.testing.assert_allclose(argos.euler_from_rotation(r), e, atol=1e-12)
    # E maps the world angular velocity to Euler rates: check against dR/dt R^T = [w]x.
    rates = np.array([0.7, -0.2, 1.3])
    h = 1e-6
    rd = (argos.rotation_from_euler(e + h * rates) - argos.rotation_from_euler(e - h * rates)) / (2 * h)
    wx = rd @ r.T
    w = np.array([wx[2, 1], wx[0, 2], wx[1, 0]])
    np.testing.assert_allclose(argos.euler_rate_map(e) @ w, rates, atol=1e-8)
    with pytest.raises(argos.SingularityError, match="singular at pitch"):
        argos.euler_rate_map([0.0, math.pi / 2, 0.0])


def test_srbd_jacobians_match_finite_differences(model):
    srbd = argos.Srbd.from_robot(model)
    rng = np.random.default_rng(5)
    h = 1e-6
    for _ in range(10):
        x = rng.uniform(-1, 1, 12)
        x[6:9] = rng.uniform(-0.6, 0.6, 3)
        p = rng.uniform(-1, 1, 12)
        f = rng.uniform(-50, 300, 12)
        dx, dp, df = srbd.jacobians(x, p, f)
        for k, (jac, which) in enumerate([(dx, 0), (dp, 1), (df, 2)]):
            assert jac.shape == (12, 12)
            fd = np.zeros((12, 12))
            for c in range(12):
                args_p = [x.copy(), p.copy(), f.copy()]
                args_m = [x.copy(), p.copy(), f.copy()]
                args_p[which][c] += h
                args_m[which][c] -= h
                fd[:, c] = (srbd.rhs(*args_p) - srbd.rhs(*args_m)) / (2 * h)
            np.testing.assert_allclose(jac, fd, atol=1e-6 * max(1.0, np.abs(jac).max()))
    x = np.zeros(12)
    x[7] = math.pi / 2
    with pytest.raises(argos.SingularityError):
        srbd.rhs(x, np.zeros(12), np.zeros(12))
    with pytest.raises(argos.InvalidInputError, match="SRBD mass must be positive"):
        argos.Srbd(-1.0, np.eye(3))
    with pytest.raises(argos.InvalidInputError, match="symmetric positive definite"):
        argos.Srbd(1.0, -np.eye(3))
    s2 = argos.Srbd(50.0, [[1, 0, 0], [0, 2, 0], [0, 0, 3]])
    np.testing.assert_allclose(s2.inertia, np.diag([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(s2.gravity, [0, 0, -9.81])


def test_standing_still_is_an_srbd_equilibrium(model):
    s = model.statics()
    srbd = argos.Srbd.from_robot(model, argos.thesis_stance())
    x = np.zeros(12)
    x[:3] = s["com_body_m"]
    p = np.concatenate([s["legs"][n]["contact_point_m"] for n in argos.LEGS])
    f = np.concatenate([s["legs"][n]["force_N"] for n in argos.LEGS])
    np.testing.assert_allclose(srbd.rhs(x, p, f), np.zeros(12), atol=1e-9)


def test_lipm():
    lipm = argos.Lipm(0.9)
    assert lipm.height == 0.9 and lipm.gravity == 9.81
    assert lipm.omega == pytest.approx(math.sqrt(9.81 / 0.9))
    r0, v0, cop = np.array([0.05, -0.02]), np.array([0.4, 0.1]), np.array([0.1, 0.0])
    np.testing.assert_allclose(lipm.acceleration(r0, cop), (r0 - cop) * 9.81 / 0.9)
    r, v = lipm.propagate(r0, v0, cop, 0.5)
    w = lipm.omega
    np.testing.assert_allclose(r, cop + (r0 - cop) * np.cosh(w * 0.5) + v0 / w * np.sinh(w * 0.5))
    # Velocity is the time derivative of position.
    h = 1e-6
    fd = (lipm.propagate(r0, v0, cop, 0.5 + h)[0] - lipm.propagate(r0, v0, cop, 0.5 - h)[0]) / (2 * h)
    np.testing.assert_allclose(v, fd, atol=1e-7)
    c = argos.Lipm.center_of_pressure([[0.5, 0.2, 0.0], [-0.5, -0.2, 0.0]], [100.0, 300.0])
    np.testing.assert_allclose(c, [-0.25, -0.1])
    with pytest.raises(argos.InvalidInputError, match="LIPM height must be positive"):
        argos.Lipm(0.0)
    with pytest.raises(argos.InvalidInputError, match="vertical forces must have 2 elements, got 1"):
        argos.Lipm.center_of_pressure([[0.5, 0.2, 0.0], [-0.5, -0.2, 0.0]], [1.0])
    with pytest.raises(argos.InvalidInputError, match="non-finite"):
        lipm.propagate(r0, v0, cop, float("nan"))


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


def test_exception_hierarchy():
    for exc in (
        argos.UrdfError,
        argos.UnreachableError,
        argos.JointLimitError,
        argos.InvalidInputError,
        argos.SingularityError,
        argos.StaticsError,
    ):
        assert issubclass(exc, argos.ArgosError)
        assert exc.__module__ == "argos"
    assert issubclass(argos.ArgosError, Exception)


def test_unreachable_ik_target(model):
    leg = model.leg("RR")
    far = [0.0, -leg.l3, -(leg.l1 + leg.l2) - 0.01]
    with pytest.raises(argos.UnreachableError) as info:
        leg.inverse_kinematics(far)
    assert str(info.value) == (
        "foot target [0.0000, -0.2300, -1.0780] m (hip frame) is unreachable for leg RR: "
        "hip-to-foot distance 1.0780 m exceeds the fully stretched leg l1 + l2 = 1.0680 m"
    )
    with pytest.raises(argos.UnreachableError, match="below the leg plane.s offset l3"):
        leg.inverse_kinematics([0.0, -0.05, 0.0])
    with pytest.raises(argos.UnreachableError, match="below the folded leg"):
        leg.inverse_kinematics([0.0, -leg.l3, -0.1])
    with pytest.raises(argos.ArgosError):
        leg.inverse_kinematics(leg.hip_position + far, frame="body")


def test_joint_limit_errors(model):
    leg = model.leg("RR")
    # Reachable in space, but only with the abduction far outside its +-35 deg range.
    with pytest.raises(argos.JointLimitError, match="leg RR abad angle"):
        leg.inverse_kinematics([0.0, -leg.l3 - 0.8, -0.2])
    upper = leg.joint_limits[2, 1]
    with pytest.raises(argos.JointLimitError) as info:
        leg.check_limits([0.0, 0.0, upper + 0.1])
    assert str(info.value) == (
        f"leg RR knee angle {upper + 0.1:.4f} rad ({math.degrees(upper + 0.1):.2f} deg) is outside its "
        f"limits [{leg.joint_limits[2, 0]:.4f}, {upper:.4f}] rad"
    )
    q12 = argos.thesis_stance()
    q12[10] = 3.0
    with pytest.raises(argos.JointLimitError):
        model.statics(q12)


def test_malformed_urdf_string():
    with pytest.raises(argos.UrdfError, match="^malformed URDF: "):
        argos.RobotModel.from_urdf_string('<robot name="x"><link name=')
    with pytest.raises(argos.UrdfError, match="^malformed URDF: "):
        argos.RobotModel.from_urdf_string("not xml at all")


def test_urdf_missing_a_leg(urdf_text):
    # RR's knee welded: that chain has two joints, so this is not a quadruped argos can model.
    text, n = re.subn(
        r'<joint name="RR_knee_joint" type="revolute">', '<joint name="RR_knee_joint" type="fixed">', urdf_text
    )
    assert n == 1
    with pytest.raises(argos.NotAQuadrupedError) as info:
        argos.RobotModel.from_urdf_string(text)
    assert "`RR_abad_joint` (2 joints)" in str(info.value)
    # The knee joint removed: its calf is a second root.
    text, n = re.subn(r'<joint\s+name="RR_knee_joint".*?</joint>', "", urdf_text, flags=re.S)
    assert n == 1
    with pytest.raises(argos.UrdfError, match="2 root links"):
        argos.RobotModel.from_urdf_string(text)


def test_urdf_file_errors(tmp_path, urdf_text):
    with pytest.raises(argos.UrdfError, match="^cannot read URDF file"):
        argos.RobotModel.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text(urdf_text.replace('<mass value="25.0"/>', '<mass value="-25.0"/>'))
    with pytest.raises(argos.UrdfError, match="invalid value"):
        argos.RobotModel.from_urdf(str(bad))
    # A joint without an axis (a flipped axis is another robot, which argos models).
    zero = tmp_path / "zero_axis.urdf"
    zero.write_text(urdf_text.replace('<axis xyz="0 -1 0"/>', '<axis xyz="0 0 0"/>', 1))
    with pytest.raises(argos.UrdfError, match="axis is zero"):
        argos.RobotModel.from_urdf(zero)


def _leg_calls(model):
    leg = model.leg("FL")
    q, qd, p = [0.0, -0.5, 1.2], [0.1, 0.2, 0.3], [0.0, 0.23, -0.9]
    return {
        "foot_position": lambda a: leg.foot_position(a),
        "foot_position_body": lambda a: leg.foot_position_body(a),
        "jacobian": lambda a: leg.jacobian(a),
        "foot_velocity(q)": lambda a: leg.foot_velocity(a, qd),
        "jdot_qdot(qd)": lambda a: leg.jdot_qdot(q, a),
        "inverse_kinematics": lambda a: leg.inverse_kinematics(a),
        "inverse_kinematics(body)": lambda a: leg.inverse_kinematics(a, frame="body"),
        "check_limits": lambda a: leg.check_limits(a),
        "gravity_torques": lambda a: leg.gravity_torques(a),
        "gravity_torques(gravity)": lambda a: leg.gravity_torques(q, a),
        "stance_torques(force)": lambda a: leg.stance_torques(q, a),
        "rotation_from_euler": lambda a: argos.rotation_from_euler(a),
        "euler_rate_map": lambda a: argos.euler_rate_map(a),
        "gravity_torques(euler)": lambda a: model.gravity_torques(argos.thesis_stance(), a),
        "foot_positions_world(pos)": lambda a: model.foot_positions_world(a, [0, 0, 0], argos.thesis_stance()),
    }


def _robot_calls(model):
    srbd = argos.Srbd.from_robot(model)
    z = np.zeros(12)
    return {
        "foot_positions_body": lambda a: model.foot_positions_body(a),
        "foot_positions_hip": lambda a: model.foot_positions_hip(a),
        "foot_positions_world": lambda a: model.foot_positions_world([0, 0, 1], [0, 0, 0], a),
        "com_body": lambda a: model.com_body(a),
        "composite_inertia": lambda a: model.composite_inertia(a),
        "gravity_torques": lambda a: model.gravity_torques(a),
        "statics": lambda a: model.statics(a),
        "Srbd.from_robot": lambda a: argos.Srbd.from_robot(model, a),
        "Srbd.rhs(x)": lambda a: srbd.rhs(a, z, z),
        "Srbd.rhs(p)": lambda a: srbd.rhs(z, a, z),
        "Srbd.jacobians(f)": lambda a: srbd.jacobians(z, z, a),
    }


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs_raise_and_never_return_nan(model, bad):
    for name, call in _leg_calls(model).items():
        a = np.array([0.0, 0.23, -0.9])
        a[1] = bad
        with pytest.raises(argos.InvalidInputError, match="^non-finite input: .* contains NaN or infinity$"):
            call(a)
            pytest.fail(f"{name} accepted {a}")
    for name, call in _robot_calls(model).items():
        a = np.array(argos.thesis_stance())
        a[4] = bad
        with pytest.raises(argos.InvalidInputError, match="^non-finite input"):
            call(a)
            pytest.fail(f"{name} accepted {a}")
    with pytest.raises(argos.InvalidInputError, match="^non-finite input"):
        argos.Srbd(50.0, [[1, 0, 0], [0, bad, 0], [0, 0, 1]])


@pytest.mark.parametrize("length", [0, 2, 4])
def test_wrong_length_inputs(model, length):
    for name, call in _leg_calls(model).items():
        with pytest.raises(argos.InvalidInputError, match=f"must have 3 elements, got {length}$"):
            call(np.zeros(length))
            pytest.fail(name)
    for name, call in _robot_calls(model).items():
        with pytest.raises(argos.InvalidInputError, match=f"must have 12 elements, got {length}$"):
            call(np.zeros(length))
            pytest.fail(name)
    leg = model.leg("FL")
    with pytest.raises(argos.InvalidInputError) as info:
        leg.foot_position([0.0] * length)
    assert str(info.value) == f"joint angles q must have 3 elements, got {length}"
    with pytest.raises(argos.InvalidInputError, match=f"stance flags must have 4 elements, got {length + 1}"):
        model.statics(stance=[True] * (length + 1))


def test_unknown_names_and_type_errors(model):
    with pytest.raises(argos.InvalidInputError) as info:
        model.leg("XX")
    assert str(info.value) == "unknown leg `XX` (expected one of FL, FR, RL, RR)"
    with pytest.raises(argos.InvalidInputError, match="unknown frame `world`"):
        model.leg("FL").inverse_kinematics([0.0, 0.23, -0.9], frame="world")
    with pytest.raises(TypeError):
        model.leg("FL").foot_position("abc")
    with pytest.raises(TypeError):
        model.leg("FL").foot_position(1.0)
    with pytest.raises(TypeError):
        model.foot_positions_body(np.zeros((4, 3)))
