"""The state estimator from Python: ``argos.walk(estimator=...)`` and the IMU in observations
(docs/estimation.md)."""

import math

import numpy as np
import pytest

import argos


def test_walk_on_the_estimate_tracks_the_command():
    run = argos.walk(vx=0.4, duration=8.0, estimator=True)
    s = run["summary"]
    assert not s["fell"]
    # On the estimate the steady speed is within 5 % of the command (the Rust test holds
    # 20 s runs to 3 %); the arrays returned are the truth.
    assert abs(s["steady_mean_base_velocity"][0] - 0.4) < 0.05 * 0.4
    # The estimate as arrays, a row per recorded period beside the truth's (its time is the
    # control tick's, one period before the row's).
    k = len(run["estimate_t"])
    assert k == len(run["t"]) and run["estimate_velocity_sd"].shape == (k, 3)
    np.testing.assert_allclose(run["estimate_t"] + 1e-3, run["t"], atol=1e-9)
    dv = run["estimate_linear_velocity"] - run["base_linear_velocity"]
    assert np.sqrt(np.mean(np.sum(dv**2, axis=1))) < 0.06
    assert np.abs(np.degrees(run["estimate_euler"][:, :2] - run["base_euler"][:, :2])).max() < 1.0
    faults = run["estimator_faults"]
    assert faults["imu_rejected"] == 0 and faults["covariance_repairs"] == 0
    truth = argos.walk(vx=0.4, duration=0.2)
    assert "estimator_faults" not in truth and len(truth["estimate_t"]) == 0


def test_estimator_parameters_are_checked():
    with pytest.raises(argos.ControllerError, match="no_such"):
        argos.walk(duration=0.1, estimator={"no_such": 1.0})
    with pytest.raises(argos.ControllerError, match="foot_velocity_sd"):
        argos.walk(duration=0.1, estimator={"foot_velocity_sd": -1.0})


def test_observations_carry_the_imu_sample():
    sim = argos.Sim()
    obs = sim.observe()
    imu = obs["imu"]
    # At rest the accelerometer reads gravity upwards (specific force) in the trunk frame.
    assert np.linalg.norm(imu["accel"] - [0.0, 0.0, 9.81]) < 0.05
    assert np.linalg.norm(imu["gyro"]) < 0.01
    falling = sim.step(q_des=np.zeros(12), kp=0.0, kd=0.0)["imu"]
    assert all(math.isfinite(v) for v in falling["gyro"])
