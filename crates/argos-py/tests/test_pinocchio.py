"""argos-kin against Pinocchio, an independent rigid-body library reading the same URDF, for
Argos and every quadruped in ``assets/robots/`` (Go1, Go2, A1, Solo12, ANYmal C, HyQ).

Pinocchio's configuration for a free-flyer model is q = [x, y, z, qx, qy, qz, qw, joints...]
(nq = 19) and its velocity v = [v_lin, v_ang, joint rates...] (nv = 18). The joints' slots are
looked up by the names argos detected (``Leg.joint_names``), never assumed; the foot is a frame
added on the knee joint at argos's foot offset (``Leg.foot_offset``, in the calf frame), so the
test checks the chain, and ``test_robots.py`` checks where the foot was found.
"""

import numpy as np
import pinocchio as pin
import pytest

import argos
from conftest import REPO_ROOT, URDF_PATH, random_q12

N_CONFIGS = 120
POS_TOL = 1e-9  # m
JAC_TOL = 1e-9  # m/rad
TAU_TOL = 1e-9  # N m

ROBOT_URDFS = {"argos": URDF_PATH} | {
    p.name: p / f"{p.name}.urdf" for p in sorted((REPO_ROOT / "assets" / "robots").iterdir()) if p.is_dir()
}


class Pin:
    def __init__(self, urdf_path, model):
        self.model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
        m = self.model
        assert m.nq == 19 and m.nv == 18
        root = m.getJointId("root_joint")
        assert m.joints[root].idx_q == 0 and m.joints[root].idx_v == 0 and m.joints[root].nq == 7
        # Slots of argos's 12 joints (index 3*leg + joint) in pinocchio's q and v.
        self.idx_q, self.idx_v = [], []
        self.foot_frames = {}
        for leg in model.legs:
            for name in leg.joint_names:
                assert m.existJointName(name), name
                j = m.joints[m.getJointId(name)]
                assert j.nq == 1 and j.nv == 1, name
                self.idx_q.append(j.idx_q)
                self.idx_v.append(j.idx_v)
            knee = m.getJointId(leg.joint_names[2])
            placement = pin.SE3(np.eye(3), np.asarray(leg.foot_offset))
            frame = pin.Frame(f"argos_{leg.name}_foot", knee, placement, pin.FrameType.OP_FRAME)
            self.foot_frames[leg.name] = m.addFrame(frame)
        assert sorted(self.idx_q) == list(range(7, 19))
        assert sorted(self.idx_v) == list(range(6, 18))
        self.data = m.createData()
        np.testing.assert_allclose(m.gravity.linear, [0.0, 0.0, -argos.GRAVITY])

    def q(self, q12, rotation=None, position=(0.0, 0.0, 0.0)):
        q = pin.neutral(self.model)
        q[0:3] = position
        if rotation is not None:
            q[3:7] = pin.Quaternion(np.asarray(rotation)).coeffs()  # x, y, z, w
        q[self.idx_q] = q12
        return q


@pytest.fixture(scope="module", params=sorted(ROBOT_URDFS))
def robot(request):
    path = ROBOT_URDFS[request.param]
    model = argos.RobotModel.from_urdf(path)
    return model, Pin(path, model)


@pytest.fixture(scope="module")
def model(robot):
    return robot[0]


@pytest.fixture(scope="module")
def ref(robot):
    return robot[1]


@pytest.fixture(scope="module")
def configs(model):
    rng = np.random.default_rng(20240607)
    qs = [random_q12(model, rng) for _ in range(N_CONFIGS)]
    qs.append(model.stance)
    return qs


def test_masses_agree(model, ref):
    assert pin.computeTotalMass(ref.model) == pytest.approx(model.total_mass, abs=1e-12)


def test_foot_positions(model, ref, configs):
    worst = 0.0
    for q12 in configs:
        q = ref.q(q12)
        pin.framesForwardKinematics(ref.model, ref.data, q)
        feet = model.foot_positions_body(q12)
        for i, leg in enumerate(argos.LEGS):
            p_pin = ref.data.oMf[ref.foot_frames[leg]].translation
            err = np.abs(feet[i] - p_pin).max()
            worst = max(worst, err)
            assert err < POS_TOL, f"{model.name} {leg} foot at q12={q12}: argos {feet[i]} vs pinocchio {p_pin}"
            np.testing.assert_allclose(model.leg(leg).foot_position_body(q12[3 * i : 3 * i + 3]), feet[i])
    print(f"worst foot position error {worst:.2e} m")


def test_foot_jacobians(model, ref, configs):
    for q12 in configs:
        q = ref.q(q12)
        for i, leg in enumerate(argos.LEGS):
            j_pin = pin.computeFrameJacobian(
                ref.model, ref.data, q, ref.foot_frames[leg], pin.LOCAL_WORLD_ALIGNED
            )
            cols = ref.idx_v[3 * i : 3 * i + 3]
            j_lin = j_pin[:3, cols]
            j_arg = model.leg(leg).jacobian(q12[3 * i : 3 * i + 3])
            err = np.abs(j_arg - j_lin).max()
            assert err < JAC_TOL, f"{leg} Jacobian at q12={q12}:\nargos\n{j_arg}\npinocchio\n{j_lin}"
            # The foot does not move with the other legs' joints.
            others = [c for c in ref.idx_v if c not in cols]
            assert np.abs(j_pin[:3, others]).max() < JAC_TOL


def test_gravity_torques_level_base(model, ref, configs):
    for q12 in configs:
        g_pin = pin.computeGeneralizedGravity(ref.model, ref.data, ref.q(q12))
        tau_pin = g_pin[ref.idx_v]
        tau = model.gravity_torques(q12)
        err = np.abs(tau - tau_pin).max()
        assert err < TAU_TOL, f"q12={q12}:\nargos     {tau}\npinocchio {tau_pin}"


def test_gravity_torques_rotated_base(model, ref, configs):
    rng = np.random.default_rng(7)
    for q12 in configs:
        euler = rng.uniform([-0.6, -0.6, -np.pi], [0.6, 0.6, np.pi])
        rot = argos.rotation_from_euler(euler)
        q = ref.q(q12, rotation=rot, position=rng.uniform(-1, 1, 3))
        # The quaternion encodes the same rotation.
        np.testing.assert_allclose(pin.Quaternion(q[3:7]).toRotationMatrix(), rot, atol=1e-12)
        tau_pin = pin.computeGeneralizedGravity(ref.model, ref.data, q)[ref.idx_v]
        tau = model.gravity_torques(q12, euler)
        err = np.abs(tau - tau_pin).max()
        assert err < TAU_TOL, f"q12={q12}, euler={euler}:\nargos     {tau}\npinocchio {tau_pin}"


def test_com_and_composite_inertia(model, ref, configs):
    for q12 in configs:
        q = ref.q(q12)
        com_pin = pin.centerOfMass(ref.model, ref.data, q)
        np.testing.assert_allclose(model.com_body(q12), com_pin, atol=1e-12)
        pin.ccrba(ref.model, ref.data, q, np.zeros(ref.model.nv))
        mass, com, inertia = model.composite_inertia(q12)
        assert mass == pytest.approx(ref.data.Ig.mass, abs=1e-12)
        np.testing.assert_allclose(com, com_pin, atol=1e-12)
        # data.Ig: centroidal composite inertia, about the CoM, world (= trunk) axes.
        np.testing.assert_allclose(inertia, ref.data.Ig.inertia, atol=1e-10)
