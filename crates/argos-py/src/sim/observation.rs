//! The observation and the joint command between Rust and Python: an [`Observation`] as the
//! dict `Sim.step` and `Sim.observe` return and back (as the controllers' `update` takes it), a
//! [`JointCommand`] from `Sim.step`'s arguments and as the dict a controller's `update` returns
//! (`sim.step(**cmd)`).

use argos_kin::{JointCommand, JointTarget, NUM_JOINTS, NUM_LEGS, Observation};
use nalgebra::{UnitQuaternion, Vector3};
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conversions::{arr1, check_len, floats_n, number_or_n, quat_wxyz, rows_to_arr2};
use crate::errors::InvalidInputError;

/// An observation as the dict of `Sim.step` and `Sim.observe` (see the `Sim` docstring).
pub(crate) fn observation_dict<'py>(
    py: Python<'py>,
    o: &Observation,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", o.t)?;
    d.set_item("q", arr1(py, &o.q))?;
    d.set_item("qd", arr1(py, &o.qd))?;
    d.set_item("tau", arr1(py, &o.tau))?;
    d.set_item("base_position", arr1(py, o.base_position.as_slice()))?;
    d.set_item(
        "base_orientation",
        arr1(py, &quat_wxyz(&o.base_orientation)),
    )?;
    d.set_item("base_euler", arr1(py, o.base_euler().as_slice()))?;
    d.set_item(
        "base_linear_velocity",
        arr1(py, o.base_linear_velocity.as_slice()),
    )?;
    d.set_item(
        "base_angular_velocity",
        arr1(py, o.base_angular_velocity.as_slice()),
    )?;
    d.set_item("foot_forces", rows_to_arr2(py, &o.foot_forces))?;
    d.set_item("contact", PyArray1::<bool>::from_slice(py, &o.contact))?;
    match &o.imu {
        Some(s) => {
            let imu = PyDict::new(py);
            imu.set_item("gyro", arr1(py, s.gyro.as_slice()))?;
            imu.set_item("accel", arr1(py, s.accel.as_slice()))?;
            d.set_item("imu", imu)?;
        }
        None => d.set_item("imu", py.None())?,
    }
    Ok(d)
}

/// One per-joint field of a joint command: 12 floats, a number for all joints (if
/// `broadcast`), or zeros for None.
fn command_field(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    broadcast: bool,
) -> PyResult<[f64; NUM_JOINTS]> {
    match obj {
        None => Ok([0.0; NUM_JOINTS]),
        Some(o) if broadcast => number_or_n::<NUM_JOINTS>(o, what),
        Some(o) => floats_n::<NUM_JOINTS>(o, what),
    }
}

/// The joint command of `Sim.step`'s arguments: ``q_des`` [rad], ``qd_des`` [rad/s] and
/// ``tau_ff`` [N m] 12-vectors, ``kp`` [N m/rad] and ``kd`` [N m s/rad] 12-vectors or a number
/// for all joints; None is zeros. Lengths are checked here, values by `Sim::step`.
pub(crate) fn joint_command(
    q_des: &Bound<'_, PyAny>,
    qd_des: Option<&Bound<'_, PyAny>>,
    kp: Option<&Bound<'_, PyAny>>,
    kd: Option<&Bound<'_, PyAny>>,
    tau_ff: Option<&Bound<'_, PyAny>>,
) -> PyResult<JointCommand> {
    let q_des = command_field(Some(q_des), "joint command q_des", false)?;
    let qd_des = command_field(qd_des, "joint command qd_des", false)?;
    let kp = command_field(kp, "joint command kp", true)?;
    let kd = command_field(kd, "joint command kd", true)?;
    let tau_ff = command_field(tau_ff, "joint command tau_ff", false)?;
    Ok(JointCommand {
        joints: std::array::from_fn(|j| JointTarget {
            q_des: q_des[j],
            qd_des: qd_des[j],
            kp: kp[j],
            kd: kd[j],
            tau_ff: tau_ff[j],
        }),
    })
}

/// One entry of an observation dict; a missing key raises InvalidInputError.
fn obs_item<'py>(obs: &Bound<'py, PyAny>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    obs.get_item(key).map_err(|e| {
        if e.is_instance_of::<pyo3::exceptions::PyKeyError>(obs.py()) {
            InvalidInputError::new_err(format!(
                "observation lacks `{key}` (pass the dict that Sim.step or Sim.observe returns)"
            ))
        } else {
            e
        }
    })
}

/// An observation dict (as `Sim.step` returns) back as an [`Observation`]. Lengths are checked
/// here (InvalidInputError); NaN and infinity are left to the controller (`Observation::validate`,
/// ControllerError), as on the robot, where a faulty sensor is the controller's problem.
/// ``base_euler`` is derived from ``base_orientation`` and ignored.
pub(crate) fn observation_from_py(obs: &Bound<'_, PyAny>) -> PyResult<Observation> {
    let t: f64 = obs_item(obs, "t")?
        .extract()
        .map_err(|e| PyTypeError::new_err(format!("observation `t` must be a number: {e}")))?;
    let v3 = |key: &str, what: &str| -> PyResult<Vector3<f64>> {
        Ok(Vector3::from(floats_n::<3>(&obs_item(obs, key)?, what)?))
    };
    let [w, x, y, z] = floats_n::<4>(
        &obs_item(obs, "base_orientation")?,
        "observation base_orientation",
    )?;
    let quat = nalgebra::Quaternion::new(w, x, y, z);
    if [w, x, y, z].iter().all(|c| c.is_finite()) && (quat.norm() - 1.0).abs() > 1e-6 {
        return Err(InvalidInputError::new_err(format!(
            "observation base_orientation must be a unit quaternion (w, x, y, z), got norm {}",
            quat.norm()
        )));
    }
    let forces: Vec<Bound<'_, PyAny>> = obs_item(obs, "foot_forces")?.extract().map_err(|e| {
        PyTypeError::new_err(format!(
            "observation foot_forces must be a (4, 3) array: {e}"
        ))
    })?;
    check_len("observation foot_forces rows", NUM_LEGS, forces.len())?;
    let mut foot_forces = [Vector3::zeros(); NUM_LEGS];
    for (i, f) in forces.iter().enumerate() {
        foot_forces[i] = Vector3::from(floats_n::<3>(f, "observation foot_forces row")?);
    }
    let contact: Vec<bool> = obs_item(obs, "contact")?.extract().map_err(|e| {
        PyTypeError::new_err(format!(
            "observation contact must be a sequence of 4 booleans: {e}"
        ))
    })?;
    check_len("observation contact flags", NUM_LEGS, contact.len())?;
    Ok(Observation {
        t,
        q: floats_n::<NUM_JOINTS>(&obs_item(obs, "q")?, "observation q")?,
        qd: floats_n::<NUM_JOINTS>(&obs_item(obs, "qd")?, "observation qd")?,
        tau: floats_n::<NUM_JOINTS>(&obs_item(obs, "tau")?, "observation tau")?,
        base_position: v3("base_position", "observation base_position")?,
        // Unchecked: the simulator's quaternion comes back bit for bit (a Python loop then
        // reproduces `Sim.run` exactly); the norm was checked above.
        base_orientation: UnitQuaternion::new_unchecked(quat),
        base_linear_velocity: v3("base_linear_velocity", "observation base_linear_velocity")?,
        base_angular_velocity: v3("base_angular_velocity", "observation base_angular_velocity")?,
        foot_forces,
        contact: std::array::from_fn(|i| contact[i]),
        imu: imu_from_py(obs)?,
    })
}

/// The optional ``imu`` entry of an observation dict: None (or absent) or
/// ``{"gyro": (3,), "accel": (3,)}``.
fn imu_from_py(obs: &Bound<'_, PyAny>) -> PyResult<Option<argos_kin::ImuSample>> {
    let Ok(imu) = obs.get_item("imu") else {
        return Ok(None);
    };
    if imu.is_none() {
        return Ok(None);
    }
    let v3 = |key: &str| -> PyResult<Vector3<f64>> {
        let item = imu
            .get_item(key)
            .map_err(|_| InvalidInputError::new_err(format!("observation imu lacks `{key}`")))?;
        Ok(Vector3::from(floats_n::<3>(
            &item,
            &format!("observation imu {key}"),
        )?))
    };
    Ok(Some(argos_kin::ImuSample {
        gyro: v3("gyro")?,
        accel: v3("accel")?,
    }))
}

/// A joint command as the keyword arguments of `Sim.step`: 12-arrays ``q_des`` [rad],
/// ``qd_des`` [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff`` [N m].
pub(crate) fn command_dict<'py>(
    py: Python<'py>,
    cmd: &JointCommand,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let field = |f: fn(&JointTarget) -> f64| -> Vec<f64> { cmd.joints.iter().map(f).collect() };
    d.set_item("q_des", arr1(py, &field(|j| j.q_des)))?;
    d.set_item("qd_des", arr1(py, &field(|j| j.qd_des)))?;
    d.set_item("kp", arr1(py, &field(|j| j.kp)))?;
    d.set_item("kd", arr1(py, &field(|j| j.kd)))?;
    d.set_item("tau_ff", arr1(py, &field(|j| j.tau_ff)))?;
    Ok(d)
}
