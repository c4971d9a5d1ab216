"""Table 2-7 of the thesis (analytic column) through the Python bindings."""

import numpy as np
import pytest

import argos

# Table 2-7, analytic column: joint torques [N m] and normal foot forces [N], front / rear legs.
TABLE_2_7 = {
    "front": {"hip": -9.8, "knee": -34.2, "abad": -9.7, "force": 106.2},
    "rear": {"hip": -10.5, "knee": -50.0, "abad": -20.9, "force": 153.6},
}
TORQUE_TOL = 0.3  # N m
FORCE_TOL = 0.5  # N


@pytest.fixture(scope="module")
def statics(model):
    return model.statics()


@pytest.mark.parametrize("name", argos.LEGS)
def test_table_2_7(statics, name):
    row = TABLE_2_7["front" if name.startswith("F") else "rear"]
    leg = statics["legs"][name]
    assert leg["in_stance"] is True
    for joint in argos.JOINTS:
        assert leg["torques_Nm"][joint] == pytest.approx(row[joint], abs=TORQUE_TOL), joint
    force = leg["force_N"]
    assert force.shape == (3,)
    assert force[2] == pytest.approx(row["force"], abs=FORCE_TOL)
    assert force[0] == force[1] == 0.0


def test_statics_balance(model, statics):
    assert set(statics) == {"weight_N", "com_body_m", "trunk_height_m", "com_height_m", "legs"}
    assert tuple(statics["legs"]) == argos.LEGS
    assert statics["weight_N"] == pytest.approx(model.total_mass * argos.GRAVITY)
    total = sum(statics["legs"][n]["force_N"][2] for n in argos.LEGS)
    assert total == pytest.approx(statics["weight_N"], abs=1e-9)
    com = statics["com_body_m"]
    np.testing.assert_allclose(com, model.com_body(argos.thesis_stance()))
    # Moments about the CoM vanish.
    for axis in (0, 1):
        m = sum(
            statics["legs"][n]["force_N"][2] * (statics["legs"][n]["contact_point_m"][axis] - com[axis])
            for n in argos.LEGS
        )
        assert abs(m) < 1e-9
    assert statics["com_height_m"] == pytest.approx(com[2] + statics["trunk_height_m"])
    # Contact points are the bottom of the foot spheres.
    feet = model.foot_positions_body(argos.thesis_stance())
    for i, n in enumerate(argos.LEGS):
        r = model.leg(n).foot_radius
        np.testing.assert_allclose(statics["legs"][n]["contact_point_m"], feet[i] - [0, 0, r])
    # The torques are (4-44) of the leg.
    q = argos.thesis_stance()[:3]
    fl = statics["legs"]["FL"]
    tau = model.leg("FL").stance_torques(q, fl["force_N"])
    np.testing.assert_allclose([fl["torques_Nm"][j] for j in argos.JOINTS], tau, atol=1e-12)


def test_explicit_arguments_equal_the_defaults(model, statics):
    s = model.statics(list(argos.thesis_stance()), (True, True, True, True))
    for n in argos.LEGS:
        np.testing.assert_array_equal(s["legs"][n]["force_N"], statics["legs"][n]["force_N"])


def test_three_legs_and_impossible_stances(model):
    s = model.statics(stance=[True, False, True, True])
    assert s["legs"]["FR"]["in_stance"] is False
    assert s["legs"]["FR"]["force_N"][2] == 0.0
    assert all(s["legs"][n]["force_N"][2] >= 0 for n in argos.LEGS)
    with pytest.raises(argos.StaticsError, match="^no static equilibrium: .*support polygon"):
        model.statics(stance=[True, True, True, False])
    with pytest.raises(argos.StaticsError):
        model.statics(stance=[True, True, False, False])
    with pytest.raises(argos.StaticsError, match="at least two"):
        model.statics(stance=[True, False, False, False])
    uneven = argos.thesis_stance()
    uneven[5] += 0.3
    with pytest.raises(argos.StaticsError, match="not on one level ground"):
        model.statics(uneven)
