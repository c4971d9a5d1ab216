"""Other robots from Python: the quadrupeds argos knows by name, a robot given as a URDF, the
standing simulator and framework 2 for them, and the typed errors for what argos cannot model.
(Pinocchio checks their kinematics and dynamics in test_pinocchio.py; the Rust tests stand and
trot every one of them.)"""

import numpy as np
import pytest

import argos
from conftest import REPO_ROOT

OTHERS = ["a1", "anymal_c", "go1", "go2", "hyq", "solo12"]


def test_known_robots_are_argos_and_the_vendored_quadrupeds():
    names = argos.known_robots()
    assert names[0] == "argos"
    assert sorted(names[1:]) == OTHERS


@pytest.mark.parametrize("name", OTHERS)
def test_each_robot_loads_by_name_and_from_its_file(name):
    by_name = argos.RobotModel.named(name)
    path = REPO_ROOT / "assets" / "robots" / name / f"{name}.urdf"
    by_file = argos.RobotModel.from_urdf(path)
    assert by_name.total_mass == by_file.total_mass > 1.0
    feet = by_name.foot_positions_body(by_name.stance)
    # Legs named by where their hips sit: front legs ahead of rear ones, left legs on the left.
    assert feet[0][0] > feet[2][0] and feet[1][0] > feet[3][0]
    assert feet[0][1] > 0 > feet[1][1] and feet[2][1] > 0 > feet[3][1]
    for leg in by_name.legs:
        assert len(leg.joint_names) == 3
        q = by_name.stance[3 * argos.LEGS.index(leg.name) :][:3]
        np.testing.assert_allclose(leg.inverse_kinematics(leg.foot_position(q)), q, atol=1e-9)


def test_a_robot_stands_in_the_simulator_and_walks_with_framework_2():
    model = argos.RobotModel.named("go1")
    stand = argos.JointPdStand(model=model)
    np.testing.assert_array_equal(stand.q_des, model.stance)
    sim = argos.Sim(model=model)
    summary = sim.run(stand, 1.0)
    assert not summary["fell"]
    run = argos.walk(robot="go1", vx=0.3, duration=3.0, record_rate=50.0)
    assert not run["summary"]["fell"]
    # Its parameters are carried over from Argos: a shorter gait for shorter legs.
    ctrl = argos.ForceDistributionController(model=model)
    assert ctrl.params["gait"]["period"] < argos.ForceDistributionController().params["gait"]["period"]


ARM = """<robot name="arm"><link name="base"><inertial><mass value="1"/>
<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<link name="l1"><inertial><mass value="1"/>
<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


def test_what_argos_cannot_model_is_a_typed_error():
    with pytest.raises(argos.NotAQuadrupedError, match="four chains of three revolute joints"):
        argos.RobotModel.from_urdf_string(ARM)
    # NotAQuadrupedError is a UrdfError.
    with pytest.raises(argos.UrdfError):
        argos.RobotModel.from_urdf_string(ARM)
    with pytest.raises(argos.InvalidInputError, match="unknown robot `nosuch`"):
        argos.RobotModel.named("nosuch")
    with pytest.raises(argos.InvalidInputError, match="unknown robot"):
        argos.walk(robot="nosuch", duration=1.0)
    with pytest.raises(TypeError, match="robot must be a name"):
        argos.walk(robot=3, duration=1.0)
    with pytest.raises(argos.ControllerError, match="framework 1 .* only"):
        argos.ToeTrajectoryController(model=argos.RobotModel.named("go1"))
