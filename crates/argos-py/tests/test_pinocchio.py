"""argos-kin against Pinocchio, an independent rigid-body library reading the same URDF.

Pinocchio's configuration for a free-flyer model is q = [x, y, z, qx, qy, qz, qw, joints...]
(nq = 19) and its velocity v = [v_lin, v_ang, joint rates...] (nv = 18). The joints' slots are
looked up by name (``model.joints[model.getJointId(name)].idx_q / idx_v``), never assumed.
"""

import numpy as np
import pinocchio as pin
import pytest

import argos
from conftest import random_q12

N_CONFIGS = 120
POS_TOL = 1e-9  # m
JAC_TOL = 1e-9  # m/rad
TAU_TOL = 1e-6  # N m


class Pin:
    def __init__(self, urdf_path):
        self.model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        m = self.model
        assert m.nq == 19 and m.nv == 18
        root = m.getJointId("root_joint")
        assert m.joints[root].idx_q == 0 and m.joints[root].idx_v == 0 and m.joints[root].nq == 7
        # Slots of argos's 12 joints (index 3*leg + joint) in pinocchio's q and v.
        self.idx_q, self.idx_v = [], []
        for leg in argos.LEGS:
            for joint in argos.JOINTS:
                name = f"{leg}_{joint}_joint"
                assert m.existJointName(name), name
                j = m.joints[m.getJointId(name)]
                assert j.nq == 1 and j.nv == 1, name
                self.idx_q.append(j.idx_q)
                self.idx_v.append(j.idx_v)
        assert sorted(self.idx_q) == list(range(7, 19))
        assert sorted(self.idx_v) == list(range(6, 18))
        self.foot_frames = {}
        for leg in argos.LEGS:
            name = f"{leg}_foot"
            assert m.existFrame(name), name
            self.foot_frames[leg] = m.getFrameId(name)
        np.testing.assert_allclose(m.gravity.linear, [0.0, 0.0, -argos.GRAVITY])

    def q(self, q12, rotation=None, position=(0.0, 0.0, 0.0)):
        q = pin.neutral(self.model)
        q[0:3] = position
        if rotation is not None:
            q[3:7] = pin.Quaternion(np.asarray(rotation)).coeffs()  # x, y, z, w
        q[self.idx_q] = q12
        return q


@pytest.fixture(scope="module")
def ref(urdf_path):
    return Pin(urdf_path)


@pytest.fixture(scope="module")
def configs(model):
    rng = np.random.default_rng(20240607)
    qs = [random_q12(model, rng) for _ in range(N_CONFIGS)]
    qs.append(argos.thesis_stance())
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
            assert err < POS_TOL, f"{leg} foot at q12={q12}: argos {feet[i]} vs pinocchio {p_pin}"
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
    for q12 in configs[:30]:
        q = ref.q(q12)
        com_pin = pin.centerOfMass(ref.model, ref.data, q)
        np.testing.assert_allclose(model.com_body(q12), com_pin, atol=1e-12)
        pin.ccrba(ref.model, ref.data, q, np.zeros(ref.model.nv))
        mass, com, inertia = model.composite_inertia(q12)
        assert mass == pytest.approx(ref.data.Ig.mass, abs=1e-12)
        np.testing.assert_allclose(com, com_pin, atol=1e-12)
        # data.Ig: centroidal composite inertia, about the CoM, world (= trunk) axes.
        np.testing.assert_allclose(inertia, ref.data.Ig.inertia, atol=1e-10)
