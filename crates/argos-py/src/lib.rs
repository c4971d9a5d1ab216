//! `argos._argos`: the Python bindings of argos-kin, argos-sim, argos-ctrl and the argos
//! scenario loop and recorder.
//!
//! This file only converts: Python sequences / NumPy arrays in, NumPy arrays and dicts out,
//! [`KinError`], [`argos_sim::SimError`] and [`argos_ctrl::CtrlError`] to the `argos.ArgosError`
//! hierarchy. Every number is computed by argos-kin, argos-sim, argos-ctrl or the root crate
//! (`Sim.run` is `argos::scenario::run` with the recorder as its observer, `walk` is
//! `argos::walk::walk` recording to a file it reads back).
//! Every array that enters is checked for its length ([`KinError::WrongLength`]) and for NaN and
//! infinity ([`argos_kin::check_finite`]) before it reaches the kinematics, so a NaN input raises
//! `argos.InvalidInputError` and never comes back as a NaN output. Two exceptions, both
//! `argos.SimError`: the values of a `SimConfig` are checked by `SimConfig::validate` (as for a
//! TOML file), and the values of a joint command by `Sim::step` (which rejects a NaN command and
//! keeps its state); their lengths are still checked here. Controller parameters and
//! observations handed to a controller are checked by argos-ctrl itself and raise
//! `argos.ControllerError`; so do parameter dicts serde rejects (an unknown key, a wrong type)
//! and NaN or infinity in them, which JSON cannot carry to argos-ctrl. The NLP solver's binding
//! (`argos.nlp`, Python callbacks as an `argos::to::Nlp`) is in the private module `nlp`; its problem checks are
//! the solver's own.

use std::path::PathBuf;

mod nlp;
mod optimize;

use argos::scenario::{self, Flow, RunSummary, StopReason};
use argos::walk::{TerrainKind, WalkController, WalkSetup};
use argos_ctrl::{
    Controller, CtrlError, ForceDistribution, ForceDistributionController, ForceDistributionParams,
    ForceQpParams, JointPdStand, LegMode, Telemetry, ToeTrajectoryController, ToeTrajectoryParams,
    WalkCommand,
};
use argos_kin::frames;
use argos_kin::{
    GRAVITY, JOINTS_PER_LEG, JointCommand, JointTarget, KinError, LegId, LegJoint, LegModel, Lipm,
    NUM_JOINTS, NUM_LEGS, Observation, RobotModel, Srbd, SrbdState, check_finite,
};
use argos_sim::{ContactConfig, NoiseConfig, Push, RobotState, Sim, SimConfig, Terrain};
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, UnitQuaternion, Vector2, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

// ---------------------------------------------------------------------------------------------
// Exceptions
// ---------------------------------------------------------------------------------------------

create_exception!(
    argos,
    ArgosError,
    PyException,
    "Base class of every error raised by argos."
);
create_exception!(
    argos,
    UrdfError,
    ArgosError,
    "The URDF cannot be read, is malformed, lacks a leg, or has a value or structure argos's leg model does not support."
);
create_exception!(
    argos,
    UnreachableError,
    ArgosError,
    "An inverse-kinematics target outside the leg's workspace."
);
create_exception!(
    argos,
    JointLimitError,
    ArgosError,
    "A joint angle outside the URDF joint limits (also: an IK target reachable only outside them)."
);
create_exception!(
    argos,
    InvalidInputError,
    ArgosError,
    "An input of the wrong length, containing NaN or infinity, an unknown name, or an invalid model parameter."
);
create_exception!(
    argos,
    SingularityError,
    ArgosError,
    "The Euler ZYX rate map is singular (pitch = ±90°)."
);
create_exception!(
    argos,
    StaticsError,
    ArgosError,
    "No static equilibrium with non-negative normal foot forces exists."
);
create_exception!(
    argos,
    SimError,
    ArgosError,
    "The simulator rejected a configuration value (or TOML that does not parse), a joint command (NaN, infinity, a negative gain) or an initial state, or a step diverged. The simulator keeps its last valid state."
);

create_exception!(
    argos,
    RecordError,
    ArgosError,
    "An MCAP run file cannot be written or read, or is not an argos run."
);

create_exception!(
    argos,
    ControllerError,
    ArgosError,
    "A controller rejected a parameter or an observation (NaN, infinity), or failed during a run."
);

create_exception!(
    argos,
    NlpError,
    ArgosError,
    "argos.nlp.solve could not start (a callback failed or returned NaN or infinity at the starting point) or a callback failed during the solve: it raised (the exception is chained as __cause__) or returned a value of the wrong type or length. One raised during the iterations (not at the start) carries the result dict of the solve, at its last iterate, as ``result``. An invalid problem description (lengths, bounds, sparsity structures, a Hessian structure without a Hessian) raises InvalidInputError instead."
);

fn record_to_py_err(e: argos::record::RecordError) -> PyErr {
    RecordError::new_err(e.to_string())
}

/// The one mapping from argos-kin errors to Python exceptions; the message is the Rust
/// error's `Display` string.
pub(crate) fn to_py_err(e: KinError) -> PyErr {
    let msg = e.to_string();
    match e {
        KinError::UrdfIo { .. }
        | KinError::UrdfParse(_)
        | KinError::UrdfMissingLeg { .. }
        | KinError::UrdfGeometry { .. }
        | KinError::UrdfValue { .. } => UrdfError::new_err(msg),
        KinError::Unreachable { .. } => UnreachableError::new_err(msg),
        KinError::JointLimit { .. } => JointLimitError::new_err(msg),
        KinError::NonFinite { .. }
        | KinError::WrongLength { .. }
        | KinError::UnknownName { .. }
        | KinError::InvalidParameter(_) => InvalidInputError::new_err(msg),
        KinError::EulerSingularity { .. } => SingularityError::new_err(msg),
        KinError::NoEquilibrium(_) => StaticsError::new_err(msg),
    }
}

/// argos-ctrl errors as `argos.ControllerError` with the Rust error's `Display` string.
fn ctrl_to_py_err(e: CtrlError) -> PyErr {
    ControllerError::new_err(e.to_string())
}

/// Errors of `argos::walk::walk` (the CLI's error type): each through the mapping of the crate
/// it comes from, with the Rust error's `Display` string.
pub(crate) fn cli_to_py_err(e: argos::cli::CliError) -> PyErr {
    use argos::cli::CliError;
    match e {
        CliError::Kin(k) => to_py_err(k),
        CliError::Sim(s) => sim_to_py_err(s),
        CliError::Ctrl(c) => ctrl_to_py_err(c),
        CliError::Record(r) => record_to_py_err(r),
        e @ CliError::Io { .. } => RecordError::new_err(e.to_string()),
        e @ CliError::Json(_) => ArgosError::new_err(e.to_string()),
        e @ CliError::Nlp(_) => NlpError::new_err(e.to_string()),
        CliError::Optimize(t) => optimize::trot_to_py_err(t),
        e @ CliError::Plot(_) => ArgosError::new_err(e.to_string()),
        CliError::Report(r) => report_to_py_err(r),
    }
}

/// `argos report` errors: an unreadable run as `RecordError`, the rest as `ArgosError`.
fn report_to_py_err(e: argos::report::ReportError) -> PyErr {
    match e {
        e @ argos::report::ReportError::Record(_) => RecordError::new_err(e.to_string()),
        e => ArgosError::new_err(e.to_string()),
    }
}

trait IntoPyResult<T> {
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for argos_kin::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py_err)
    }
}

/// argos-sim errors: model errors through [`to_py_err`], the rest as `argos.SimError` with the
/// Rust error's `Display` string.
fn sim_to_py_err(e: argos_sim::SimError) -> PyErr {
    match e {
        argos_sim::SimError::Kin(k) => to_py_err(k),
        e @ (argos_sim::SimError::Config { .. }
        | argos_sim::SimError::ConfigParse(_)
        | argos_sim::SimError::Command(_)
        | argos_sim::SimError::State(_)
        | argos_sim::SimError::Diverged { .. }) => SimError::new_err(e.to_string()),
    }
}

impl<T> IntoPyResult<T> for argos_sim::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(sim_to_py_err)
    }
}

impl<T> IntoPyResult<T> for Result<T, CtrlError> {
    fn py(self) -> PyResult<T> {
        self.map_err(ctrl_to_py_err)
    }
}

// ---------------------------------------------------------------------------------------------
// Conversions in
// ---------------------------------------------------------------------------------------------

/// A flat sequence of floats of any length (TypeError if it is not one).
fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    obj.extract::<Vec<f64>>().map_err(|e| {
        pyo3::exceptions::PyTypeError::new_err(format!("{what} must be a sequence of numbers: {e}"))
    })
}

fn check_len(what: &str, expected: usize, got: usize) -> PyResult<()> {
    if expected == got {
        Ok(())
    } else {
        Err(to_py_err(KinError::WrongLength {
            what: what.to_string(),
            expected,
            got,
        }))
    }
}

/// Exactly `N` finite floats.
fn array_n<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let v = floats(obj, what)?;
    check_len(what, N, v.len())?;
    check_finite(what, &v).py()?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from(array_n::<3>(obj, what)?))
}

fn vec2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector2<f64>> {
    Ok(Vector2::from(array_n::<2>(obj, what)?))
}

fn svec<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SVector<f64, N>> {
    Ok(SVector::<f64, N>::from(array_n::<N>(obj, what)?))
}

fn opt_vec3(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    default: Vector3<f64>,
) -> PyResult<Vector3<f64>> {
    obj.map_or(Ok(default), |o| vec3(o, what))
}

/// Rows of `cols` finite floats each (a 2-D array or a sequence of sequences).
fn rows(obj: &Bound<'_, PyAny>, what: &str, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let rows: Vec<Bound<'_, PyAny>> = obj.extract().map_err(|e| {
        pyo3::exceptions::PyTypeError::new_err(format!("{what} must be a sequence of rows: {e}"))
    })?;
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let name = format!("{what} row {i}");
            let v = floats(r, &name)?;
            check_len(&name, cols, v.len())?;
            check_finite(what, &v).py()?;
            Ok(v)
        })
        .collect()
}

fn mat3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix3<f64>> {
    let r = rows(obj, what, 3)?;
    check_len(what, 3, r.len())?;
    Ok(Matrix3::from_fn(|i, j| r[i][j]))
}

fn joints12(obj: &Bound<'_, PyAny>) -> PyResult<[f64; NUM_JOINTS]> {
    array_n::<NUM_JOINTS>(obj, "joint angles q12")
}

fn opt_q12(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; NUM_JOINTS]> {
    obj.map_or_else(|| Ok(argos_kin::thesis_stance()), joints12)
}

fn stance_flags(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[bool; NUM_LEGS]> {
    let Some(obj) = obj else {
        return Ok([true; NUM_LEGS]);
    };
    let v: Vec<bool> = obj.extract().map_err(|e| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "stance must be a sequence of 4 booleans: {e}"
        ))
    })?;
    check_len("stance flags", NUM_LEGS, v.len())?;
    let mut out = [false; NUM_LEGS];
    out.copy_from_slice(&v);
    Ok(out)
}

fn leg_id(name: &str) -> PyResult<LegId> {
    name.parse::<LegId>().py()
}

/// One finite 3-vector per leg (FL, FR, RL, RR): a (4, 3) array or 4 sequences of 3 numbers.
fn legs_vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[Vector3<f64>; NUM_LEGS]> {
    let r = rows(obj, what, 3)?;
    check_len(what, NUM_LEGS, r.len())?;
    Ok(std::array::from_fn(|i| {
        Vector3::new(r[i][0], r[i][1], r[i][2])
    }))
}

/// A Python value as JSON, for deserialising a parameter struct with serde (argos-ctrl's
/// `deny_unknown_fields` then rejects unknown keys): dicts with str keys, lists and tuples,
/// str, bool, int, float, None, and anything with ``tolist`` (NumPy arrays and scalars). NaN
/// and infinity raise ControllerError naming the entry (`path`), as a controller's own check
/// of a parameter would.
fn py_to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(ctrl_to_py_err(CtrlError::Parameter(format!(
            "{path}: the integer {obj} is out of range"
        ))));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        let v = f.value();
        if !v.is_finite() {
            return Err(ctrl_to_py_err(CtrlError::Parameter(format!(
                "{path} must be finite, got {v}"
            ))));
        }
        return Ok(Value::from(v));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "{path}: keys must be str, got {}",
                    k.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?;
            let value = py_to_json(&v, &format!("{path}.{key}"))?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = obj.extract()?;
        return items
            .iter()
            .enumerate()
            .map(|(i, v)| py_to_json(v, &format!("{path}[{i}]")))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    if obj.hasattr("tolist")? {
        return py_to_json(&obj.call_method0("tolist")?, path);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "{path}: cannot use a {} as a parameter value",
        obj.get_type().name()?
    )))
}

/// A parameter dict as JSON (None: none given); its errors when serde rejects it are
/// ControllerError, as for a parameter file of the CLI.
fn params_json(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<serde_json::Value>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) => {
            if !o.is_instance_of::<PyDict>() {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "params must be a dict, got {}",
                    o.get_type().name()?
                )));
            }
            py_to_json(o, "params").map(Some)
        }
    }
}

/// serde's rejection of a parameter dict as the CLI reports a bad parameter file.
fn bad_params(e: serde_json::Error) -> PyErr {
    ctrl_to_py_err(CtrlError::Parameter(format!("params: {e}")))
}

/// A JSON value (`serde_json::to_value` of a Rust struct) as Python objects (``json.loads``).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: Result<serde_json::Value, serde_json::Error>,
) -> PyResult<Bound<'py, PyAny>> {
    let v = v.map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

// ---------------------------------------------------------------------------------------------
// Conversions out
// ---------------------------------------------------------------------------------------------

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Arr2<'py> = Bound<'py, PyArray2<f64>>;

fn arr1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn arr2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn rows_to_arr2<'py>(py: Python<'py>, rows: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), 3), |(i, j)| rows[i][j]).into_pyarray(py)
}

// ---------------------------------------------------------------------------------------------
// Leg
// ---------------------------------------------------------------------------------------------

/// One leg of the robot: geometry (thesis Table 2-3 / 2-5), limits and the kinematics of
/// thesis section 2.2.
///
/// Joint vectors are ``[abad, hip, knee]`` in radians (thesis ``[th3, th1, th2]``). Positions are
/// in the leg's **hip frame** (origin at the abduction joint, axes parallel to the trunk frame:
/// x forward, y left, z up) unless the method name says ``body`` (trunk frame). Obtain one with
/// ``RobotModel.leg(name)``.
#[pyclass(module = "argos", name = "Leg", frozen)]
struct PyLeg {
    inner: LegModel,
}

#[pymethods]
impl PyLeg {
    /// Leg name: "FL", "FR", "RL" or "RR" (same as ``name``).
    #[getter]
    fn id(&self) -> &'static str {
        self.inner.id.name()
    }

    /// Leg name: "FL", "FR", "RL" or "RR".
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.id.name()
    }

    /// Leg index 0..3 in the order FL, FR, RL, RR; the leg's joints are ``3*index .. 3*index+2``
    /// of every 12-vector.
    #[getter]
    fn index(&self) -> usize {
        self.inner.id.index()
    }

    /// Upper segment (thigh) length l1, hip joint to knee joint [m].
    #[getter]
    fn l1(&self) -> f64 {
        self.inner.l1
    }

    /// Lower segment (calf) length l2, knee joint to foot centre [m].
    #[getter]
    fn l2(&self) -> f64 {
        self.inner.l2
    }

    /// Roll segment length l3, abduction axis to the hip joint, lateral [m].
    #[getter]
    fn l3(&self) -> f64 {
        self.inner.l3
    }

    /// Knee offset theta [rad]: th2eq = knee - theta.
    #[getter]
    fn knee_offset(&self) -> f64 {
        self.inner.knee_offset
    }

    /// Foot sphere radius [m].
    #[getter]
    fn foot_radius(&self) -> f64 {
        self.inner.foot_radius
    }

    /// Mass of the leg's links [kg].
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }

    /// Abduction-joint origin (the hip frame's origin) in the trunk frame [m], shape (3,).
    #[getter]
    fn hip_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.hip_position.as_slice())
    }

    /// Position limits [rad], shape (3, 2): rows abad, hip, knee; columns lower, upper.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l = &self.inner.limits;
        Array2::from_shape_fn((JOINTS_PER_LEG, 2), |(i, j)| {
            if j == 0 { l[i].lower } else { l[i].upper }
        })
        .into_pyarray(py)
    }

    /// Torque limits (symmetric, +-effort) [N m], shape (3,): abad, hip, knee.
    #[getter]
    fn efforts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.inner.limits.iter().map(|l| l.effort).collect();
        arr1(py, &v)
    }

    /// Speed limits [rad/s], shape (3,): abad, hip, knee.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.inner.limits.iter().map(|l| l.velocity).collect();
        arr1(py, &v)
    }

    /// Foot centre in the hip frame [m] at joint angles ``q`` = [abad, hip, knee] [rad],
    /// thesis (2-6)-(2-9). Shape (3,).
    fn foot_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec3(q, "joint angles q")?;
        Ok(arr1(py, self.inner.foot_position(&q).as_slice()))
    }

    /// Foot centre in the trunk (body) frame [m] at joint angles ``q`` [rad]. Shape (3,).
    fn foot_position_body<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec3(q, "joint angles q")?;
        Ok(arr1(py, self.inner.foot_position_body(&q).as_slice()))
    }

    /// Geometric foot Jacobian dp/dq (2-12) [m/rad], shape (3, 3): rows x, y, z of the hip
    /// (= trunk) frame axes, columns abad, hip, knee.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = vec3(q, "joint angles q")?;
        Ok(arr2(py, &self.inner.jacobian(&q)))
    }

    /// Foot velocity J(q) qd [m/s] in the hip frame for joint rates ``qd`` [rad/s]. Shape (3,).
    fn foot_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec3(q, "joint angles q")?;
        let qd = vec3(qd, "joint velocities qd")?;
        Ok(arr1(py, self.inner.foot_velocity(&q, &qd).as_slice()))
    }

    /// Velocity-product term Jdot(q, qd) qd [m/s^2] of the foot acceleration (2-14),
    /// a = J qdd + Jdot qd, in the hip frame. ``q`` [rad], ``qd`` [rad/s]. Shape (3,).
    fn jdot_qdot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec3(q, "joint angles q")?;
        let qd = vec3(qd, "joint velocities qd")?;
        Ok(arr1(py, self.inner.jdot_qdot(&q, &qd).as_slice()))
    }

    /// Inverse kinematics (2-15)-(2-18): joint angles [abad, hip, knee] [rad] that put the foot
    /// centre at ``p`` [m], given in the ``frame`` "hip" (default) or "body" (trunk frame).
    ///
    /// The knee bends backward (th2eq in [0, pi]); of the two abduction branches the one within
    /// the joint limits is returned, preferring the leg below the roll segment.
    /// Raises UnreachableError outside the workspace, JointLimitError if the target is reachable
    /// only outside the joint limits, InvalidInputError for NaN, a wrong length or an unknown
    /// frame name.
    #[pyo3(signature = (p, frame = "hip"))]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = vec3(p, "foot target p")?;
        let q = match frame {
            "hip" => self.inner.inverse_kinematics(&p),
            "body" => self.inner.inverse_kinematics_body(&p),
            other => Err(KinError::UnknownName {
                kind: "frame",
                name: other.to_string(),
                expected: "hip, body",
            }),
        }
        .py()?;
        Ok(arr1(py, q.as_slice()))
    }

    /// Checks joint angles ``q`` [rad] against the URDF limits; raises JointLimitError naming the
    /// first joint outside them.
    fn check_limits(&self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = vec3(q, "joint angles q")?;
        self.inner.check_limits(&q).py()
    }

    /// Gravity torques G(q) = dU/dq (4-45)-(4-48) of the leg's own links [N m], shape (3,):
    /// the torques the motors must supply to hold the leg still. ``gravity`` [m/s^2] is
    /// expressed in the hip (= trunk) frame; default (0, 0, -9.81), a level trunk.
    #[pyo3(signature = (q, gravity = None))]
    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec3(q, "joint angles q")?;
        let g = opt_vec3(gravity, "gravity", argos_kin::gravity_world())?;
        Ok(arr1(py, self.inner.gravity_torques(&q, &g).as_slice()))
    }

    /// Stance joint torques (4-44), tau = G(q) - J^T F [N m], shape (3,), for the ground reaction
    /// force ``force`` [N] acting on the foot, in the hip (= trunk) frame. ``gravity`` [m/s^2] in
    /// the trunk frame, default (0, 0, -9.81).
    #[pyo3(signature = (q, force, gravity = None))]
    fn stance_torques<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec3(q, "joint angles q")?;
        let f = vec3(force, "foot force")?;
        let g = opt_vec3(gravity, "gravity", argos_kin::gravity_world())?;
        Ok(arr1(py, self.inner.stance_torques(&q, &g, &f).as_slice()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Leg('{}', l1={:.5}, l2={:.5}, l3={:.5}, knee_offset={:.5})",
            self.inner.id, self.inner.l1, self.inner.l2, self.inner.l3, self.inner.knee_offset
        )
    }
}

// ---------------------------------------------------------------------------------------------
// RobotModel
// ---------------------------------------------------------------------------------------------

/// The robot: trunk and four legs loaded from a URDF (``assets/argos.urdf`` by default), the
/// single source of every mass, length and limit.
///
/// 12-vectors of joint angles are indexed ``3*leg + joint`` with legs FL, FR, RL, RR and joints
/// abad, hip, knee, in radians. The trunk frame is x forward, y left, z up.
#[pyclass(module = "argos", name = "RobotModel", frozen)]
pub(crate) struct PyRobotModel {
    pub(crate) inner: RobotModel,
}

#[pymethods]
impl PyRobotModel {
    /// The Argos robot of the thesis, from the URDF embedded at build time (assets/argos.urdf).
    #[staticmethod]
    fn argos() -> PyResult<Self> {
        Ok(PyRobotModel {
            inner: RobotModel::argos().py()?,
        })
    }

    /// Loads a robot from a URDF file (str or os.PathLike). Raises UrdfError.
    #[staticmethod]
    fn from_urdf(path: PathBuf) -> PyResult<Self> {
        Ok(PyRobotModel {
            inner: RobotModel::from_urdf_file(path).py()?,
        })
    }

    /// Loads a robot from URDF text. Raises UrdfError.
    #[staticmethod]
    fn from_urdf_string(text: &str) -> PyResult<Self> {
        Ok(PyRobotModel {
            inner: RobotModel::from_urdf_str(text).py()?,
        })
    }

    /// URDF robot name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Total mass [kg] (thesis Table 2-1: 52.96 kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// Trunk mass [kg], fixed children merged in.
    #[getter]
    fn trunk_mass(&self) -> f64 {
        self.inner.trunk.mass
    }

    /// The four legs in the order FL, FR, RL, RR.
    #[getter]
    fn legs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let legs = self
            .inner
            .legs
            .iter()
            .map(|l| Bound::new(py, PyLeg { inner: l.clone() }))
            .collect::<PyResult<Vec<_>>>()?;
        PyTuple::new(py, legs)
    }

    /// The leg named ``name`` ("FL", "FR", "RL", "RR"; case-insensitive). Raises
    /// InvalidInputError for another name.
    fn leg(&self, name: &str) -> PyResult<PyLeg> {
        Ok(PyLeg {
            inner: self.inner.leg(leg_id(name)?).clone(),
        })
    }

    /// Foot centres in the trunk frame [m], shape (4, 3), rows FL, FR, RL, RR, for the joint
    /// angles ``q12`` [rad].
    fn foot_positions_body<'py>(
        &self,
        py: Python<'py>,
        q12: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints12(q12)?;
        Ok(rows_to_arr2(py, &self.inner.foot_positions_body(&q)))
    }

    /// Foot Jacobians ∂p/∂q of all legs, shape (4, 3, 3): ``[leg, xyz, joint]`` with joints
    /// (abad, hip, knee) of that leg, trunk-frame axes [m/rad], at joint angles ``q12`` [rad].
    fn foot_jacobians<'py>(
        &self,
        py: Python<'py>,
        q12: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
        let q = joints12(q12)?;
        let j = self.inner.foot_jacobians(&q);
        Ok(
            numpy::ndarray::Array3::from_shape_fn((NUM_LEGS, 3, 3), |(i, r, c)| j[i][(r, c)])
                .into_pyarray(py),
        )
    }

    /// Foot centres in their legs' hip frames [m], shape (4, 3), for joint angles ``q12`` [rad].
    fn foot_positions_hip<'py>(
        &self,
        py: Python<'py>,
        q12: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints12(q12)?;
        Ok(rows_to_arr2(py, &self.inner.foot_positions_hip(&q)))
    }

    /// Foot centres in the world frame [m], shape (4, 3), for the trunk at ``position`` [m]
    /// with Euler ZYX angles ``euler`` = [roll, pitch, yaw] [rad] and joint angles ``q12`` [rad].
    fn foot_positions_world<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        euler: &Bound<'py, PyAny>,
        q12: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pose = argos_kin::BasePose::new(
            vec3(position, "base position")?,
            vec3(euler, "euler angles")?,
        );
        let q = joints12(q12)?;
        Ok(rows_to_arr2(
            py,
            &self.inner.foot_positions_world(&pose, &q),
        ))
    }

    /// Whole-robot centre of mass in the trunk frame [m], shape (3,), at joint angles ``q12``.
    fn com_body<'py>(
        &self,
        py: Python<'py>,
        q12: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints12(q12)?;
        Ok(arr1(py, self.inner.com_body(&q).as_slice()))
    }

    /// The whole robot as one rigid body at joint angles ``q12``, in the trunk frame:
    /// ``(mass [kg], com [m] shape (3,), inertia about the CoM [kg m^2] shape (3, 3))``.
    fn composite_inertia<'py>(
        &self,
        py: Python<'py>,
        q12: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, Arr1<'py>, Arr2<'py>)> {
        let q = joints12(q12)?;
        let c = self.inner.composite_inertial(&q);
        Ok((c.mass, arr1(py, c.com.as_slice()), arr2(py, &c.inertia)))
    }

    /// Gravity torques G(q) = dU/dq of all 12 joints [N m], shape (12,): the torques the motors
    /// must supply to hold still, for joint angles ``q12`` [rad] and trunk orientation
    /// ``euler`` = [roll, pitch, yaw] [rad] (Euler ZYX, body to world), default level.
    #[pyo3(signature = (q12, euler = None))]
    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q12: &Bound<'py, PyAny>,
        euler: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints12(q12)?;
        let e = opt_vec3(euler, "euler angles", Vector3::zeros())?;
        let rot = frames::rotation_from_euler(&e);
        Ok(arr1(py, &self.inner.gravity_torques(&q, &rot)))
    }

    /// Joint limits of all 12 joints [rad], shape (12, 2): columns lower, upper.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l = self.inner.joint_limits();
        Array2::from_shape_fn((NUM_JOINTS, 2), |(i, j)| {
            if j == 0 { l[i].lower } else { l[i].upper }
        })
        .into_pyarray(py)
    }

    /// Statics of section 2.4 (Table 2-7): foot forces and joint torques of the robot standing
    /// still on level ground with a level trunk, at joint angles ``q12`` [rad] (default: the
    /// thesis stance, ``thesis_stance()``) with the feet flagged in ``stance`` (FL, FR, RL, RR;
    /// default all four) carrying load.
    ///
    /// Returns a dict: ``weight_N``, ``com_body_m`` (3,), ``trunk_height_m``, ``com_height_m``,
    /// and ``legs``: {leg name: {``in_stance``, ``contact_point_m`` (3,) in the trunk frame,
    /// ``force_N`` (3,) ground reaction on the foot, ``torques_Nm``: {``abad``, ``hip``,
    /// ``knee``}}}. Raises StaticsError if no equilibrium with non-negative normal forces exists,
    /// JointLimitError if ``q12`` is outside the joint limits.
    #[pyo3(signature = (q12 = None, stance = None))]
    fn statics<'py>(
        &self,
        py: Python<'py>,
        q12: Option<&Bound<'py, PyAny>>,
        stance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = opt_q12(q12)?;
        let stance = stance_flags(stance)?;
        let s = argos_kin::solve_statics(&self.inner, &q, stance).py()?;
        let out = PyDict::new(py);
        out.set_item("weight_N", s.weight)?;
        out.set_item("com_body_m", arr1(py, s.com.as_slice()))?;
        out.set_item("trunk_height_m", s.trunk_height)?;
        out.set_item("com_height_m", s.com_height)?;
        let legs = PyDict::new(py);
        for l in &s.legs {
            let d = PyDict::new(py);
            d.set_item("in_stance", l.in_stance)?;
            d.set_item("contact_point_m", arr1(py, l.contact_point.as_slice()))?;
            d.set_item("force_N", arr1(py, l.force.as_slice()))?;
            let t = PyDict::new(py);
            for j in LegJoint::ALL {
                t.set_item(j.name(), l.torques[j.index()])?;
            }
            d.set_item("torques_Nm", t)?;
            legs.set_item(l.leg.name(), d)?;
        }
        out.set_item("legs", legs)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "RobotModel('{}', total_mass={:.3} kg)",
            self.inner.name,
            self.inner.total_mass()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// SRBD and LIPM
// ---------------------------------------------------------------------------------------------

/// Single-rigid-body dynamics (2-25)-(2-29) with analytic Jacobians.
///
/// State x = [r, rd, theta, omega] (12,): CoM position [m], CoM velocity [m/s], Euler ZYX
/// angles [roll, pitch, yaw] [rad], angular velocity in the world frame [rad/s]. Inputs: foot
/// contact points p (12,) [m] and ground reaction forces f (12,) [N], world frame, stacked
/// FL, FR, RL, RR. ``Srbd(mass, inertia)``: mass [kg] > 0 and a symmetric positive definite
/// inertia about the CoM with world-parallel axes [kg m^2], shape (3, 3).
#[pyclass(module = "argos", name = "Srbd", frozen)]
struct PySrbd {
    inner: Srbd,
}

#[pymethods]
impl PySrbd {
    #[new]
    fn new(mass: f64, inertia: &Bound<'_, PyAny>) -> PyResult<Self> {
        let inertia = mat3(inertia, "SRBD inertia")?;
        Ok(PySrbd {
            inner: Srbd::new(mass, inertia).py()?,
        })
    }

    /// The robot as one rigid body at the joint angles ``q12`` [rad] (default: the thesis
    /// stance): total mass and composite inertia about the whole-robot CoM (trunk level).
    #[staticmethod]
    #[pyo3(signature = (model, q12 = None))]
    fn from_robot(
        model: PyRef<'_, PyRobotModel>,
        q12: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let q = opt_q12(q12)?;
        Ok(PySrbd {
            inner: Srbd::from_robot(&model.inner, &q).py()?,
        })
    }

    /// Total mass m [kg].
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }

    /// Inertia about the CoM, world-parallel axes [kg m^2], shape (3, 3).
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.inner.inertia)
    }

    /// Inverse of the inertia [1/(kg m^2)], shape (3, 3).
    #[getter]
    fn inertia_inv<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.inner.inertia_inv)
    }

    /// Gravity [m/s^2] in the world frame, shape (3,): (0, 0, -9.81).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.gravity.as_slice())
    }

    /// The right-hand side xdot = F(x, p, f), shape (12,). Raises SingularityError at pitch
    /// +-90 deg.
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        f: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (x, p, f) = srbd_args(x, p, f)?;
        Ok(arr1(py, self.inner.rhs(&x, &p, &f).py()?.as_slice()))
    }

    /// Analytic Jacobians of ``rhs``: ``(dxdot/dx, dxdot/dp, dxdot/df)``, each shape (12, 12).
    /// Raises SingularityError at pitch +-90 deg.
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        f: &Bound<'py, PyAny>,
    ) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
        let (x, p, f) = srbd_args(x, p, f)?;
        let j = self.inner.jacobians(&x, &p, &f).py()?;
        Ok((arr2(py, &j.dx), arr2(py, &j.dp), arr2(py, &j.df)))
    }

    fn __repr__(&self) -> String {
        format!("Srbd(mass={:.3} kg)", self.inner.mass)
    }
}

type Stack12 = SVector<f64, 12>;

fn srbd_args(
    x: &Bound<'_, PyAny>,
    p: &Bound<'_, PyAny>,
    f: &Bound<'_, PyAny>,
) -> PyResult<(SrbdState, Stack12, Stack12)> {
    Ok((
        svec::<12>(x, "SRBD state x")?,
        svec::<12>(p, "foot positions p")?,
        svec::<12>(f, "foot forces f")?,
    ))
}

/// The linear inverted pendulum (2-30): rdd = g/h (r - p_c) in x and y, constant CoM height h
/// [m] > 0, standard gravity. Horizontal vectors are shape (2,) [m], world x and y.
#[pyclass(module = "argos", name = "Lipm", frozen)]
struct PyLipm {
    inner: Lipm,
}

#[pymethods]
impl PyLipm {
    #[new]
    fn new(height: f64) -> PyResult<Self> {
        Ok(PyLipm {
            inner: Lipm::new(height).py()?,
        })
    }

    /// CoM height above the ground h [m].
    #[getter]
    fn height(&self) -> f64 {
        self.inner.height
    }

    /// Gravity g [m/s^2].
    #[getter]
    fn gravity(&self) -> f64 {
        self.inner.gravity
    }

    /// Natural frequency omega0 = sqrt(g/h) [1/s].
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega()
    }

    /// Horizontal CoM acceleration (2-30) [m/s^2], shape (2,), for CoM position ``r`` [m] and
    /// centre of pressure ``cop`` [m].
    fn acceleration<'py>(
        &self,
        py: Python<'py>,
        r: &Bound<'py, PyAny>,
        cop: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = vec2(r, "CoM position r")?;
        let cop = vec2(cop, "centre of pressure")?;
        Ok(arr1(py, self.inner.acceleration(&r, &cop).as_slice()))
    }

    /// Exact solution of (2-30) after time ``t`` [s] with a constant centre of pressure ``cop``
    /// [m], from CoM position ``r0`` [m] and velocity ``v0`` [m/s]: ``(position, velocity)``,
    /// each shape (2,).
    fn propagate<'py>(
        &self,
        py: Python<'py>,
        r0: &Bound<'py, PyAny>,
        v0: &Bound<'py, PyAny>,
        cop: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<(Arr1<'py>, Arr1<'py>)> {
        let r0 = vec2(r0, "CoM position r0")?;
        let v0 = vec2(v0, "CoM velocity v0")?;
        let cop = vec2(cop, "centre of pressure")?;
        check_finite("time t", &[t]).py()?;
        let (r, v) = self.inner.propagate(&r0, &v0, &cop, t);
        Ok((arr1(py, r.as_slice()), arr1(py, v.as_slice())))
    }

    /// Centre of pressure [m], shape (2,), of the vertical forces ``fz`` [N] (>= 0, not all zero)
    /// at the contact points ``points`` [m], shape (n, 3) (x and y used).
    #[staticmethod]
    fn center_of_pressure<'py>(
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        fz: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let pts: Vec<Vector3<f64>> = rows(points, "contact points", 3)?
            .iter()
            .map(|r| Vector3::new(r[0], r[1], r[2]))
            .collect();
        let fz = floats(fz, "vertical forces")?;
        Ok(arr1(
            py,
            Lipm::center_of_pressure(&pts, &fz).py()?.as_slice(),
        ))
    }

    fn __repr__(&self) -> String {
        format!("Lipm(height={} m)", self.inner.height)
    }
}

// ---------------------------------------------------------------------------------------------
// Simulator (argos-sim)
// ---------------------------------------------------------------------------------------------

/// Exactly `N` floats, length checked here; their values are left to argos-sim's own checks
/// (`SimConfig::validate`, `JointCommand::validate`), which raise `argos.SimError`.
fn floats_n<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let v = floats(obj, what)?;
    check_len(what, N, v.len())?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

/// One per-joint field of a joint command: 12 floats, a scalar broadcast to all joints (if
/// `broadcast`), or zeros for None.
fn command_field(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    broadcast: bool,
) -> PyResult<[f64; NUM_JOINTS]> {
    match obj {
        None => Ok([0.0; NUM_JOINTS]),
        // A sized object is a sequence; a Python or NumPy scalar (including a 0-d array) is not.
        Some(o) if broadcast && o.len().is_err() => {
            let v: f64 = o.extract().map_err(|e| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "{what} must be a number or a sequence of 12 numbers: {e}"
                ))
            })?;
            Ok([v; NUM_JOINTS])
        }
        Some(o) => floats_n::<NUM_JOINTS>(o, what),
    }
}

fn quat_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

fn quat_from_euler(e: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        frames::rotation_from_euler(e),
    ))
}

fn euler_of(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    frames::euler_from_rotation(q.to_rotation_matrix().matrix())
}

fn observation_dict<'py>(py: Python<'py>, o: &Observation) -> PyResult<Bound<'py, PyDict>> {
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
    Ok(d)
}

/// Simulator parameters (argos-sim ``SimConfig``); ``SimConfig()`` is the thesis defaults:
/// 1 ms control period, one physics substep, gravity (0, 0, -9.81), the walking ground of
/// section 2.5.2 (k = 1e4 N/m, b = 5e2 N s/m, mu_s = 0.9, mu_k = 0.88), flat terrain at height 0,
/// the URDF torque limits, no pushes, no noise, momentum correction on.
///
/// Every field that has no property here is reachable through TOML (``from_toml`` /
/// ``to_toml``). Every setter validates the whole configuration and raises SimError (leaving it
/// unchanged) for a value outside its domain, NaN and infinity included; an input of the wrong
/// length raises InvalidInputError. A ``Sim`` copies its configuration when it is built.
#[pyclass(module = "argos", name = "SimConfig", eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PySimConfig {
    pub(crate) inner: SimConfig,
}

impl PySimConfig {
    /// Applies `change` to a copy, validates it, and keeps it only if valid.
    fn update(&mut self, change: impl FnOnce(&mut SimConfig)) -> PyResult<()> {
        let mut c = self.inner.clone();
        change(&mut c);
        c.validate().py()?;
        self.inner = c;
        Ok(())
    }
}

#[pymethods]
impl PySimConfig {
    #[new]
    fn new() -> Self {
        PySimConfig {
            inner: SimConfig::default(),
        }
    }

    /// Parses a TOML configuration (the format of argos-sim's config files); missing fields
    /// take their defaults. Raises SimError if it does not parse or a value is invalid.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(PySimConfig {
            inner: SimConfig::from_toml_str(text).py()?,
        })
    }

    /// The defaults with the stiff ground of the statics experiments of section 2.6
    /// (contact stiffness 1e5 N/m, damping 1e4 N s/m).
    #[staticmethod]
    fn statics_experiment() -> Self {
        PySimConfig {
            inner: SimConfig {
                contact: ContactConfig::statics_experiment(),
                ..Default::default()
            },
        }
    }

    /// The configuration as TOML text (every field); ``SimConfig.from_toml`` reads it back.
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// Control period: the time one ``Sim.step`` advances [s] (default 1e-3).
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period
    }

    #[setter]
    fn set_control_period(&mut self, value: f64) -> PyResult<()> {
        self.update(|c| c.control_period = value)
    }

    /// Physics substeps per control period, 1..=10000 (default 1); the motor drivers and the
    /// contact are evaluated at every substep.
    #[getter]
    fn substeps(&self) -> usize {
        self.inner.substeps
    }

    #[setter]
    fn set_substeps(&mut self, value: i64) -> PyResult<()> {
        // A negative count gets the message of validate() instead of an OverflowError.
        let n = usize::try_from(value).map_err(|_| {
            sim_to_py_err(argos_sim::SimError::Config {
                field: "substeps".into(),
                reason: format!("must be in 1..=10000, got {value}"),
            })
        })?;
        self.update(|c| c.substeps = n)
    }

    /// Gravity in the world frame [m/s^2], shape (3,) (default (0, 0, -9.81)).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.gravity)
    }

    #[setter]
    fn set_gravity(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = floats_n::<3>(value, "gravity")?;
        self.update(|c| c.gravity = g)
    }

    /// Normal contact stiffness k of (2-40) [N/m], > 0 (default 1e4; 1e5 for the statics of 2.6).
    #[getter]
    fn contact_stiffness(&self) -> f64 {
        self.inner.contact.stiffness
    }

    #[setter]
    fn set_contact_stiffness(&mut self, value: f64) -> PyResult<()> {
        self.update(|c| c.contact.stiffness = value)
    }

    /// Normal contact damping b of (2-40) [N s/m], >= 0 (default 5e2; 1e4 for the statics of
    /// 2.6).
    #[getter]
    fn contact_damping(&self) -> f64 {
        self.inner.contact.damping
    }

    #[setter]
    fn set_contact_damping(&mut self, value: f64) -> PyResult<()> {
        self.update(|c| c.contact.damping = value)
    }

    /// Static friction coefficient mu_s, >= mu_kinetic (default 0.9).
    #[getter]
    fn mu_static(&self) -> f64 {
        self.inner.contact.mu_static
    }

    #[setter]
    fn set_mu_static(&mut self, value: f64) -> PyResult<()> {
        self.update(|c| c.contact.mu_static = value)
    }

    /// Kinetic friction coefficient mu_k, in [0, mu_static] (default 0.88).
    #[getter]
    fn mu_kinetic(&self) -> f64 {
        self.inner.contact.mu_kinetic
    }

    #[setter]
    fn set_mu_kinetic(&mut self, value: f64) -> PyResult<()> {
        self.update(|c| c.contact.mu_kinetic = value)
    }

    /// Torque limit of every joint [N m], > 0, or None for the URDF efforts (the default).
    #[getter]
    fn torque_limit(&self) -> Option<f64> {
        self.inner.torque_limit
    }

    #[setter]
    fn set_torque_limit(&mut self, value: Option<f64>) -> PyResult<()> {
        self.update(|c| c.torque_limit = value)
    }

    /// Correct the trunk twist after every substep so that the total momentum changes by exactly
    /// the impulse of the external forces (default True).
    #[getter]
    fn momentum_correction(&self) -> bool {
        self.inner.momentum_correction
    }

    #[setter]
    fn set_momentum_correction(&mut self, value: bool) -> PyResult<()> {
        self.update(|c| c.momentum_correction = value)
    }

    /// Flat ground z = ``height`` [m] (the default terrain, at height 0).
    fn set_terrain_flat(&mut self, height: f64) -> PyResult<()> {
        self.update(|c| c.terrain = Terrain::Flat { height })
    }

    /// An inclined plane through (0, 0, ``height``) [m] rising at ``slope`` [rad]
    /// (|slope| < 1.5) towards ``heading`` [rad] (in the x-y plane, from +x towards +y).
    fn set_terrain_plane(&mut self, height: f64, slope: f64, heading: f64) -> PyResult<()> {
        self.update(|c| {
            c.terrain = Terrain::Plane {
                height,
                slope,
                heading,
            }
        })
    }

    /// Steps along ``heading`` [rad]: with s the distance along the heading, the ground height
    /// is ``heights[i]`` [m] for ``edges[i-1] <= s < edges[i]``. ``edges`` [m] increase and there
    /// is one more height than edges.
    fn set_terrain_steps(
        &mut self,
        heading: f64,
        edges: &Bound<'_, PyAny>,
        heights: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let edges = floats(edges, "step edges")?;
        let heights = floats(heights, "step heights")?;
        self.update(|c| {
            c.terrain = Terrain::Steps {
                heading,
                edges,
                heights,
            }
        })
    }

    /// A heightfield: ``heights[iy][ix]`` [m] (a 2-D array, at least 2 x 2) sampled on a grid of
    /// spacing ``cell`` [m] > 0 whose sample (0, 0) is at world ``origin_xy`` = (x, y) [m];
    /// bilinear between samples, the edge value outside.
    fn set_terrain_heightfield(
        &mut self,
        origin_xy: &Bound<'_, PyAny>,
        cell: f64,
        heights: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let origin = floats_n::<2>(origin_xy, "heightfield origin")?;
        let rows: Vec<Bound<'_, PyAny>> = heights.extract().map_err(|e| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "heightfield heights must be a 2-D array or a sequence of rows: {e}"
            ))
        })?;
        let heights = rows
            .iter()
            .enumerate()
            .map(|(i, r)| floats(r, &format!("heightfield heights row {i}")))
            .collect::<PyResult<Vec<_>>>()?;
        self.update(|c| {
            c.terrain = Terrain::Heightfield {
                origin,
                cell,
                heights,
            }
        })
    }

    /// Adds a push: an external ``force`` [N] and ``torque`` [N m] (world frame) on the trunk,
    /// applied at ``point`` [m] (trunk frame, default the trunk origin) while
    /// ``start <= t < start + duration`` [s].
    #[pyo3(signature = (start, duration, force, torque = None, point = None))]
    fn add_push(
        &mut self,
        start: f64,
        duration: f64,
        force: &Bound<'_, PyAny>,
        torque: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let force = floats_n::<3>(force, "push force")?;
        let torque = torque.map_or(Ok([0.0; 3]), |t| floats_n::<3>(t, "push torque"))?;
        let point = point.map_or(Ok([0.0; 3]), |p| floats_n::<3>(p, "push point"))?;
        self.update(|c| {
            c.pushes.push(Push {
                start,
                duration,
                force,
                torque,
                point,
            })
        })
    }

    /// Removes every push.
    fn clear_pushes(&mut self) {
        self.inner.pushes.clear();
    }

    /// Gaussian sensor noise: standard deviations (>= 0; 0 = noiseless) of the joint angles
    /// [rad], joint speeds [rad/s], base position [m], base orientation (a rotation vector)
    /// [rad], base linear [m/s] and angular [rad/s] velocity and foot forces [N], drawn from a
    /// generator seeded with ``seed`` (reseeded at every ``Sim.reset``).
    #[pyo3(signature = (
        seed,
        joint_position = 0.0,
        joint_velocity = 0.0,
        base_position = 0.0,
        base_orientation = 0.0,
        base_linear_velocity = 0.0,
        base_angular_velocity = 0.0,
        foot_force = 0.0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn set_noise(
        &mut self,
        seed: u64,
        joint_position: f64,
        joint_velocity: f64,
        base_position: f64,
        base_orientation: f64,
        base_linear_velocity: f64,
        base_angular_velocity: f64,
        foot_force: f64,
    ) -> PyResult<()> {
        self.update(|c| {
            c.noise = NoiseConfig {
                seed,
                joint_position,
                joint_velocity,
                base_position,
                base_orientation,
                base_linear_velocity,
                base_angular_velocity,
                foot_force,
            }
        })
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "SimConfig(control_period={}, substeps={}, contact_stiffness={}, contact_damping={}, \
             terrain={}, pushes={})",
            c.control_period,
            c.substeps,
            c.contact.stiffness,
            c.contact.damping,
            match c.terrain {
                Terrain::Flat { .. } => "flat",
                Terrain::Plane { .. } => "plane",
                Terrain::Steps { .. } => "steps",
                Terrain::Heightfield { .. } => "heightfield",
            },
            c.pushes.len()
        )
    }
}

/// The Argos simulator (argos-sim): the robot as a Rapier floating-base multibody with
/// motor-driver actuators, compliant foot contact (2-40) with stick-slip friction, terrain,
/// sensor noise and pushes.
///
/// ``Sim(model=None, config=None)``: ``model`` defaults to ``RobotModel.argos()``, ``config``
/// to ``SimConfig()`` (copied). The robot starts at rest in the thesis stance with its feet
/// touching the ground below the world origin. ``step`` advances one control period.
///
/// Observations (``step``, ``observe``) are dicts of: ``t`` [s] (float), ``q`` [rad], ``qd``
/// [rad/s], ``tau`` [N m] (the torques the drivers applied), each shape (12,);
/// ``base_position`` [m] (3,), the trunk-frame origin in the world; ``base_orientation`` (4,),
/// the unit quaternion body -> world in the order **(w, x, y, z)**; ``base_euler`` [rad] (3,),
/// Euler ZYX [roll, pitch, yaw]; ``base_linear_velocity`` [m/s] and ``base_angular_velocity``
/// [rad/s] (3,), world frame; ``foot_forces`` [N] (4, 3), the ground reaction on each foot,
/// world frame, rows FL, FR, RL, RR; ``contact`` (4,) bool. Sensor noise, if configured,
/// applies to observations only, not to ``state()`` and the other queries.
#[pyclass(module = "argos", name = "Sim")]
struct PySim {
    inner: Sim,
    recorder: Option<argos::record::Recorder<std::io::BufWriter<std::fs::File>>>,
    recorded_steps: u64,
    recording_start: f64,
}

impl Drop for PySim {
    fn drop(&mut self) {
        // A simulator dropped while recording still leaves a complete file.
        let _ = self.stop_recording("simulator dropped while recording");
    }
}

#[pymethods]
impl PySim {
    #[new]
    #[pyo3(signature = (model = None, config = None))]
    fn new(
        model: Option<PyRef<'_, PyRobotModel>>,
        config: Option<PyRef<'_, PySimConfig>>,
    ) -> PyResult<Self> {
        let model = match model {
            Some(m) => m.inner.clone(),
            None => RobotModel::argos().py()?,
        };
        let config = config.map_or_else(SimConfig::default, |c| c.inner.clone());
        Ok(PySim {
            inner: Sim::new(model, config).py()?,
            recorder: None,
            recorded_steps: 0,
            recording_start: 0.0,
        })
    }

    /// Advances one control period under the joint command
    /// tau = sat(kp (q_des - q) + kd (qd_des - qd) + tau_ff, +-torque limit) on every joint and
    /// returns the observation at its end (see the class docstring).
    ///
    /// ``q_des`` [rad], ``qd_des`` [rad/s] and ``tau_ff`` [N m] are 12-vectors, ``kp``
    /// [N m/rad] and ``kd`` [N m s/rad] 12-vectors or scalars for all joints; None is zeros.
    /// A wrong length raises InvalidInputError; a NaN or infinite value or a negative gain
    /// raises SimError, as does a step that diverges: the simulator then keeps its state.
    #[pyo3(signature = (q_des, qd_des = None, kp = None, kd = None, tau_ff = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q_des: &Bound<'py, PyAny>,
        qd_des: Option<&Bound<'py, PyAny>>,
        kp: Option<&Bound<'py, PyAny>>,
        kd: Option<&Bound<'py, PyAny>>,
        tau_ff: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q_des = command_field(Some(q_des), "joint command q_des", false)?;
        let qd_des = command_field(qd_des, "joint command qd_des", false)?;
        let kp = command_field(kp, "joint command kp", true)?;
        let kd = command_field(kd, "joint command kd", true)?;
        let tau_ff = command_field(tau_ff, "joint command tau_ff", false)?;
        let cmd = JointCommand {
            joints: std::array::from_fn(|j| JointTarget {
                q_des: q_des[j],
                qd_des: qd_des[j],
                kp: kp[j],
                kd: kd[j],
                tau_ff: tau_ff[j],
            }),
        };
        let obs = self.inner.step(&cmd).py()?;
        if let Some(r) = self.recorder.as_mut() {
            r.record(&self.inner, &obs, &cmd)
                .map_err(record_to_py_err)?;
            self.recorded_steps += 1;
        }
        observation_dict(py, &obs)
    }

    /// Starts recording every following ``step`` to the MCAP file ``path`` (Foxglove schemas:
    /// see the Rust docs of ``argos::record``) at ``rate_hz`` [Hz]; ``controller`` names the
    /// controller in the file's metadata. Raises RecordError if the file cannot be created, or
    /// if a recording is already running.
    #[pyo3(signature = (path, rate_hz = 250.0, controller = "python"))]
    fn start_recording(&mut self, path: PathBuf, rate_hz: f64, controller: &str) -> PyResult<()> {
        if self.recorder.is_some() {
            return Err(RecordError::new_err(
                "a recording is already running; call stop_recording() first",
            ));
        }
        check_finite("recording rate", &[rate_hz]).py()?;
        if rate_hz <= 0.0 {
            return Err(InvalidInputError::new_err(format!(
                "recording rate must be positive, got {rate_hz}"
            )));
        }
        let urdf = argos_kin::ARGOS_URDF;
        self.recorder = Some(
            argos::record::Recorder::create(&path, &self.inner, urdf, controller, rate_hz)
                .map_err(record_to_py_err)?,
        );
        self.recorded_steps = 0;
        self.recording_start = self.inner.time();
        Ok(())
    }

    /// Finishes the recording: writes the summary (``stop`` says why the run ended, e.g.
    /// "completed" or "interrupted") and closes the file. Without a running recording this
    /// does nothing.
    #[pyo3(signature = (stop = "completed"))]
    fn stop_recording(&mut self, stop: &str) -> PyResult<()> {
        if let Some(r) = self.recorder.take() {
            let summary = serde_json::json!({
                "controller": "python",
                "simulated_time": self.inner.time() - self.recording_start,
                "steps": self.recorded_steps,
                "stop": {"kind": if stop == "completed" { "completed" } else { "stopped" }, "message": stop},
            });
            r.finish(&summary).map_err(record_to_py_err)?;
        }
        Ok(())
    }

    /// Runs the native controller ``controller`` (a ``ToeTrajectoryController``, a
    /// ``ForceDistributionController`` or a ``JointPdStand``) for ``duration`` [s] entirely in
    /// Rust (``argos::scenario::run``, no Python per step, the GIL released) and returns the run
    /// summary as a dict.
    ///
    /// The loop is ``obs = sim.observe()``, ``controller.reset(obs)``, then every control
    /// period ``cmd = controller.update(obs["t"], obs)`` and ``obs = sim.step(**cmd)``. A
    /// controller error is survived by repeating the last good command (counted in
    /// ``controller_faults``). The simulator and the controller keep their state afterwards, so
    /// runs can be chained.
    ///
    /// ``record``: an MCAP file (str or os.PathLike) to record the run to at ``rate_hz`` [Hz]
    /// (as ``start_recording``, plus the controller's internals for a
    /// ``ForceDistributionController``), finished with the summary; without it, a recording
    /// started with ``start_recording`` records the run's steps too.
    ///
    /// Summary keys: ``controller``, ``simulated_time`` [s], ``steps``, ``stop`` (``{"kind":
    /// "completed"}``), ``controller_faults``, ``final_base_position`` [m] (3),
    /// ``final_base_euler`` [rad] (3), ``max_foot_slip`` [m], ``base_drift`` [m],
    /// ``final_torques`` [N m] (12), ``final_foot_forces`` (normal, FL, FR, RL, RR) [N] (4),
    /// ``mean_base_velocity`` [m/s] (3), ``steady_mean_base_velocity`` [m/s] (3, over the last
    /// three quarters of the run), ``steady_max_roll_pitch`` [rad] (2, same span),
    /// ``steady_mean_yaw_rate`` [rad/s] (same span), ``min_base_height`` [m], ``fell`` (the
    /// trunk sank below half its starting height or tilted beyond 45 deg), ``qp`` (for a
    /// ``ForceDistributionController``: ``{solves, failures, median_us, p99_us,
    /// max_iterations}``, else None), ``wall_time`` [s], ``real_time_factor``.
    ///
    /// Raises ControllerError if the controller fails 50 times in a row (or its ``reset``
    /// fails), SimError if a step is rejected or diverges, RecordError if the file cannot be
    /// written, KeyboardInterrupt on Ctrl-C; the run stops there, the recording is finished
    /// with the summary, and the exception carries it as ``summary``. InvalidInputError for a
    /// negative or non-finite ``duration`` or a non-positive ``rate_hz``, TypeError for another
    /// controller (a Python controller runs in a loop over ``step``).
    ///
    /// >>> ctrl = argos.ToeTrajectoryController()
    /// >>> sim.reset_standing(ctrl.initial_joint_angles())
    /// >>> summary = sim.run(ctrl, 20.0)  # 20 s of trot in about 1.5 s
    /// >>> summary["steady_mean_base_velocity"][0]  # m/s forward
    /// >>> sim.run(ctrl, 5.0, record="walk.mcap")  # walks on, recorded
    #[pyo3(signature = (controller, duration, record = None, rate_hz = 250.0))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        controller: &Bound<'py, PyAny>,
        duration: f64,
        record: Option<PathBuf>,
        rate_hz: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_finite("run duration", &[duration]).py()?;
        if duration < 0.0 {
            return Err(InvalidInputError::new_err(format!(
                "run duration must be >= 0, got {duration}"
            )));
        }
        check_finite("recording rate", &[rate_hz]).py()?;
        if rate_hz <= 0.0 {
            return Err(InvalidInputError::new_err(format!(
                "recording rate must be positive, got {rate_hz}"
            )));
        }
        let (mut toe, mut stand, mut fd);
        let ctrl: &mut (dyn Controller + Send) =
            if let Ok(c) = controller.cast::<PyToeTrajectoryController>() {
                toe = c.try_borrow_mut()?;
                &mut toe.inner
            } else if let Ok(c) = controller.cast::<PyJointPdStand>() {
                stand = c.try_borrow_mut()?;
                &mut stand.inner
            } else if let Ok(c) = controller.cast::<PyForceDistributionController>() {
                fd = c.try_borrow_mut()?;
                &mut fd.inner
            } else {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "Sim.run needs a native controller (ToeTrajectoryController, \
                     ForceDistributionController or JointPdStand), got {}; step a Python \
                     controller with Sim.step",
                    controller.get_type().name()?
                )));
            };
        if record.is_some() && self.recorder.is_some() {
            return Err(RecordError::new_err(
                "a recording is already running; call stop_recording() first or run without record",
            ));
        }
        let mut own = match &record {
            Some(path) => Some(
                argos::record::Recorder::create(
                    path,
                    &self.inner,
                    argos_kin::ARGOS_URDF,
                    ctrl.name(),
                    rate_hz,
                )
                .map_err(record_to_py_err)?,
            ),
            None => None,
        };
        let PySim {
            inner,
            recorder,
            recorded_steps,
            ..
        } = self;
        let mut rec = own.as_mut().or(recorder.as_mut());
        let mut record_error = None;
        let mut interrupt = None;
        let mut n = 0u64;
        let controller_name = ctrl.name().to_string();
        let outcome = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                scenario::run(inner, ctrl, duration, |sim, obs, cmd, tel| {
                    if let Some(r) = rec.as_mut()
                        && let Err(e) = r
                            .record(sim, obs, cmd)
                            .and_then(|_| tel.map_or(Ok(()), |t| r.record_controller(t)))
                    {
                        record_error = Some(e);
                        return Flow::Stop("recording failed".into());
                    }
                    n += 1;
                    // Ctrl-C: Python's signal handlers run only with the GIL; checked every
                    // 250 control periods (0.25 s simulated at 1 ms, a few ms of wall time).
                    if n.is_multiple_of(250)
                        && let Err(e) = Python::attach(|py| py.check_signals())
                    {
                        interrupt = Some(e);
                        return Flow::Stop("interrupted".into());
                    }
                    Flow::Continue
                })
            }))
        });
        let summary: RunSummary = match outcome {
            Ok(s) => s,
            Err(panic) => {
                // A bug below (a panic in the simulator or a controller): still leave a
                // complete file saying so, then let PyO3 raise it as a PanicException.
                if let Some(r) = own {
                    let message = panic
                        .downcast_ref::<String>()
                        .map(String::as_str)
                        .or_else(|| panic.downcast_ref::<&str>().copied())
                        .unwrap_or("panic");
                    let _ = r.finish(&serde_json::json!({
                        "controller": controller_name,
                        "steps": n,
                        "stop": {"kind": "simulator_failed", "message": format!("panic: {message}")},
                    }));
                }
                std::panic::resume_unwind(panic)
            }
        };
        if own.is_none() && recorder.is_some() {
            *recorded_steps += summary.steps;
        }
        let finished = own.map_or(Ok(()), |r| r.finish(&summary));
        let summary_py = summary_to_py(py, &summary)?;
        let err = if let Some(e) = interrupt {
            Some(e)
        } else if let Some(e) = record_error {
            Some(record_to_py_err(e))
        } else if let Err(e) = finished {
            Some(record_to_py_err(e))
        } else {
            stop_error(&summary, inner.time())
        };
        match err {
            None => Ok(summary_py),
            Some(e) => {
                e.value(py).setattr("summary", summary_py)?;
                Err(e)
            }
        }
    }

    /// The observation of the current state without stepping (same dict as ``step``; with
    /// sensor noise each call draws new noise).
    fn observe<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let obs = self.inner.observe();
        observation_dict(py, &obs)
    }

    /// Puts the robot in a state at time 0, clearing contact memory and applied torques, and
    /// reseeds the sensor noise. Defaults: ``q`` the thesis stance [rad], ``qd`` zeros [rad/s],
    /// ``base_euler`` [roll, pitch, yaw] zeros [rad], ``base_position`` [m] the standing height
    /// for ``q`` (feet just touching level ground at the terrain height under the world origin,
    /// as ``reset_standing``), velocities (world frame) zeros [m/s, rad/s].
    ///
    /// ``state()`` returns these arguments, so ``sim.reset(**sim.state())`` restores a state.
    /// A wrong length, NaN or infinity raises InvalidInputError; joint angles outside the
    /// limits raise SimError.
    #[pyo3(signature = (
        base_position = None,
        base_euler = None,
        q = None,
        qd = None,
        base_linear_velocity = None,
        base_angular_velocity = None
    ))]
    fn reset(
        &mut self,
        base_position: Option<&Bound<'_, PyAny>>,
        base_euler: Option<&Bound<'_, PyAny>>,
        q: Option<&Bound<'_, PyAny>>,
        qd: Option<&Bound<'_, PyAny>>,
        base_linear_velocity: Option<&Bound<'_, PyAny>>,
        base_angular_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let q = opt_q12(q)?;
        let qd = qd.map_or(Ok([0.0; NUM_JOINTS]), |o| {
            array_n::<NUM_JOINTS>(o, "joint velocities qd")
        })?;
        let standing = self.standing(q, 0.0);
        let state = RobotState {
            base_position: opt_vec3(base_position, "base position", standing.base_position)?,
            base_orientation: quat_from_euler(&opt_vec3(
                base_euler,
                "base euler angles",
                Vector3::zeros(),
            )?),
            base_linear_velocity: opt_vec3(
                base_linear_velocity,
                "base linear velocity",
                Vector3::zeros(),
            )?,
            base_angular_velocity: opt_vec3(
                base_angular_velocity,
                "base angular velocity",
                Vector3::zeros(),
            )?,
            q,
            qd,
        };
        self.inner.reset(&state).py()
    }

    /// Resets to rest at joint angles ``q`` [rad] (default the thesis stance) with the trunk
    /// level above the world origin and the lowest foot ``clearance`` [m] above level ground at
    /// the terrain height under the origin (RobotState::standing).
    ///
    /// >>> ctrl = argos.ToeTrajectoryController()
    /// >>> sim.reset_standing(ctrl.initial_joint_angles())  # feet where the trot begins
    /// >>> summary = sim.run(ctrl, 20.0)
    #[pyo3(signature = (q = None, clearance = 0.0))]
    fn reset_standing(&mut self, q: Option<&Bound<'_, PyAny>>, clearance: f64) -> PyResult<()> {
        let q = opt_q12(q)?;
        check_finite("clearance", &[clearance]).py()?;
        let state = self.standing(q, clearance);
        self.inner.reset(&state).py()
    }

    /// Simulated time [s] since the last reset.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Total mass of the simulated robot [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// A copy of the simulator's configuration (changing it does not change the simulator).
    #[getter]
    fn config(&self) -> PySimConfig {
        PySimConfig {
            inner: self.inner.config().clone(),
        }
    }

    /// A copy of the simulated robot model.
    #[getter]
    fn model(&self) -> PyRobotModel {
        PyRobotModel {
            inner: self.inner.model().clone(),
        }
    }

    /// Foot-sphere centres in the world [m], shape (4, 3), rows FL, FR, RL, RR (exact).
    fn foot_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_arr2(py, &self.inner.foot_positions())
    }

    /// ``(p, L)``: linear momentum [kg m/s] and angular momentum about the world origin
    /// [kg m^2/s] of the whole robot, each shape (3,).
    fn momentum<'py>(&self, py: Python<'py>) -> (Arr1<'py>, Arr1<'py>) {
        let (p, l) = self.inner.momentum();
        (arr1(py, p.as_slice()), arr1(py, l.as_slice()))
    }

    /// Whole-robot centre of mass in the world [m], shape (3,).
    fn center_of_mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.center_of_mass().as_slice())
    }

    /// World poses of the trunk frame and of every leg link frame (abad, thigh, calf per leg,
    /// legs FL, FR, RL, RR), for visualisation: a list of ``(name, position [m] shape (3,),
    /// quaternion body -> world (w, x, y, z) shape (4,))`` with the URDF link names.
    fn link_poses<'py>(&self, py: Python<'py>) -> Vec<(String, Arr1<'py>, Arr1<'py>)> {
        self.inner
            .link_poses()
            .into_iter()
            .map(|(name, p, r)| (name, arr1(py, p.as_slice()), arr1(py, &quat_wxyz(&r))))
            .collect()
    }

    /// The exact (noiseless) state as a dict of the arguments of ``reset``: ``base_position``
    /// [m], ``base_euler`` [roll, pitch, yaw] [rad], ``base_linear_velocity`` [m/s],
    /// ``base_angular_velocity`` [rad/s] (world frame), each shape (3,), and ``q`` [rad], ``qd``
    /// [rad/s], shape (12,).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.state();
        let d = PyDict::new(py);
        d.set_item("base_position", arr1(py, s.base_position.as_slice()))?;
        d.set_item(
            "base_euler",
            arr1(py, euler_of(&s.base_orientation).as_slice()),
        )?;
        d.set_item("q", arr1(py, &s.q))?;
        d.set_item("qd", arr1(py, &s.qd))?;
        d.set_item(
            "base_linear_velocity",
            arr1(py, s.base_linear_velocity.as_slice()),
        )?;
        d.set_item(
            "base_angular_velocity",
            arr1(py, s.base_angular_velocity.as_slice()),
        )?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Sim('{}', t={:.4} s, control_period={} s)",
            self.inner.model().name,
            self.inner.time(),
            self.inner.config().control_period
        )
    }
}

impl PySim {
    /// RobotState::standing on the terrain height under the world origin (what Sim::new uses).
    fn standing(&self, q: [f64; NUM_JOINTS], clearance: f64) -> RobotState {
        let ground = self.inner.config().terrain.height(0.0, 0.0);
        RobotState::standing(self.inner.model(), q, ground, clearance)
    }
}

// ---------------------------------------------------------------------------------------------
// Controllers (argos-ctrl)
// ---------------------------------------------------------------------------------------------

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
fn observation_from_py(obs: &Bound<'_, PyAny>) -> PyResult<Observation> {
    let t: f64 = obs_item(obs, "t")?.extract().map_err(|e| {
        pyo3::exceptions::PyTypeError::new_err(format!("observation `t` must be a number: {e}"))
    })?;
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
        pyo3::exceptions::PyTypeError::new_err(format!(
            "observation foot_forces must be a (4, 3) array: {e}"
        ))
    })?;
    check_len("observation foot_forces rows", NUM_LEGS, forces.len())?;
    let mut foot_forces = [Vector3::zeros(); NUM_LEGS];
    for (i, f) in forces.iter().enumerate() {
        foot_forces[i] = Vector3::from(floats_n::<3>(f, "observation foot_forces row")?);
    }
    let contact: Vec<bool> = obs_item(obs, "contact")?.extract().map_err(|e| {
        pyo3::exceptions::PyTypeError::new_err(format!(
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
    })
}

/// A joint command as the keyword arguments of `Sim.step`: 12-arrays ``q_des`` [rad],
/// ``qd_des`` [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff`` [N m].
fn command_dict<'py>(py: Python<'py>, cmd: &JointCommand) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let field = |f: fn(&JointTarget) -> f64| -> Vec<f64> { cmd.joints.iter().map(f).collect() };
    d.set_item("q_des", arr1(py, &field(|j| j.q_des)))?;
    d.set_item("qd_des", arr1(py, &field(|j| j.qd_des)))?;
    d.set_item("kp", arr1(py, &field(|j| j.kp)))?;
    d.set_item("kd", arr1(py, &field(|j| j.kd)))?;
    d.set_item("tau_ff", arr1(py, &field(|j| j.tau_ff)))?;
    Ok(d)
}

/// The exception for a run that did not complete (`t`: the simulated time it stopped at).
fn stop_error(summary: &RunSummary, t: f64) -> Option<PyErr> {
    match &summary.stop {
        StopReason::Completed => None,
        StopReason::ControllerFailed(m) => Some(ControllerError::new_err(format!(
            "controller {} failed at t = {t:.4} s: {m}",
            summary.controller,
        ))),
        StopReason::SimulatorFailed(m) => Some(SimError::new_err(m.clone())),
        StopReason::Stopped(m) => Some(SimError::new_err(format!("run stopped: {m}"))),
    }
}

/// A run summary as Python objects (serde_json, then ``json.loads``).
fn summary_to_py<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(s)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Per-joint-of-a-leg values (abad, hip, knee): a number for all three or 3 numbers; values are
/// checked by the controller.
fn per_leg_joint(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    default: [f64; 3],
) -> PyResult<[f64; 3]> {
    match obj {
        None => Ok(default),
        Some(o) if o.len().is_err() => {
            let v: f64 = o.extract().map_err(|e| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "{what} must be a number or a sequence of 3 numbers: {e}"
                ))
            })?;
            Ok([v; 3])
        }
        Some(o) => floats_n::<3>(o, what),
    }
}

/// Framework 1 of the thesis (section 4.2): toe-level trajectory tracking of a trot.
///
/// Every foot follows, in its hip frame, a sixth-order swing polynomial (4-1)-(4-4) and a
/// linear stance segment (4-3) of a trot schedule (Fig. 4-1: diagonal pairs alternate, FL and
/// RR lift off at t = 0, swing and stance T/2 each); inverse kinematics (2-15)-(2-18) gives the
/// joint angles, the 2-D Jacobian (4-7)-(4-8) the joint speeds, and the motor drivers run the
/// joint PD (4-9)-(4-11).
///
/// The defaults are the thesis's (``ToeTrajectoryParams::default()``): ``period`` T = 0.75 s,
/// ``step_length`` 0.2 m and ``swing_height`` 0.07 m (section 4.2.3), gains ``kp`` =
/// (2000, 1000, 2000) N m/rad and ``kd`` = (100, 300, 300) N m s/rad for (abad, hip, knee)
/// (Table 4-1), nominal stance ``nominal_hip`` = -36 deg and ``nominal_knee`` = 72 deg in rad
/// (Table 4-3). ``model`` defaults to ``RobotModel.argos()``. ``kp`` and ``kd`` are a number
/// for all three joints or 3 numbers. Raises ControllerError for a NaN or infinite parameter, a
/// negative gain or height, a non-positive period, or a foot trajectory that leaves the leg's
/// workspace.
///
/// The controller keeps state (the last reachable joint angles, ``ik_faults``), changed by
/// ``update`` and by ``Sim.run``, which runs it in Rust without Python per step:
///
/// >>> ctrl = argos.ToeTrajectoryController()
/// >>> config = argos.SimConfig()
/// >>> config.contact_damping = 1e3  # the walking ground of section 4.2.3
/// >>> sim = argos.Sim(config=config)
/// >>> sim.reset_standing(ctrl.initial_joint_angles())
/// >>> summary = sim.run(ctrl, 20.0)
/// >>> summary["steady_mean_base_velocity"][0]  # m/s forward
#[pyclass(module = "argos", name = "ToeTrajectoryController")]
struct PyToeTrajectoryController {
    inner: ToeTrajectoryController,
}

#[pymethods]
impl PyToeTrajectoryController {
    #[new]
    #[pyo3(
        signature = (
            model = None,
            period = 0.75,
            step_length = 0.2,
            swing_height = 0.07,
            kp = None,
            kd = None,
            nominal_hip = (-36f64).to_radians(),
            nominal_knee = 72f64.to_radians()
        ),
        text_signature = "(model=None, period=0.75, step_length=0.2, swing_height=0.07, \
                          kp=(2000.0, 1000.0, 2000.0), kd=(100.0, 300.0, 300.0), \
                          nominal_hip=-0.6283185307179586, nominal_knee=1.2566370614359172)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: Option<PyRef<'_, PyRobotModel>>,
        period: f64,
        step_length: f64,
        swing_height: f64,
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        nominal_hip: f64,
        nominal_knee: f64,
    ) -> PyResult<Self> {
        let model = match model {
            Some(m) => m.inner.clone(),
            None => RobotModel::argos().py()?,
        };
        let defaults = ToeTrajectoryParams::default();
        let params = ToeTrajectoryParams {
            period,
            step_length,
            swing_height,
            kp: per_leg_joint(kp, "kp", defaults.kp)?,
            kd: per_leg_joint(kd, "kd", defaults.kd)?,
            nominal_hip,
            nominal_knee,
        };
        Ok(PyToeTrajectoryController {
            inner: ToeTrajectoryController::new(model, params).py()?,
        })
    }

    /// The joint command for time ``t`` [s] given the observation ``obs`` (the dict that
    /// ``Sim.step`` / ``Sim.observe`` returns; ``base_euler`` is ignored): a dict of 12-arrays
    /// ``q_des`` [rad], ``qd_des`` [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff``
    /// [N m], so ``sim.step(**cmd)`` applies it.
    ///
    /// ``Sim.run`` calls ``update(obs["t"], obs)`` with the observation of the previous step,
    /// starting from ``sim.observe()``; a Python loop doing the same reproduces it exactly. A
    /// missing key or a wrong length raises InvalidInputError; NaN or infinity in ``obs`` or
    /// ``t`` raises ControllerError.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let obs = observation_from_py(obs)?;
        let cmd = self.inner.update(t, &obs).py()?;
        command_dict(py, &cmd)
    }

    /// Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it once before
    /// the first ``update``; framework 1 keeps no per-run state, so this only checks ``obs``'s
    /// layout).
    fn reset(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<()> {
        let obs = observation_from_py(obs)?;
        self.inner.reset(&obs).py()
    }

    /// The joint angles at t = 0 [rad], shape (12,): a robot started in them
    /// (``sim.reset_standing(ctrl.initial_joint_angles())``) has its feet where the trot begins.
    fn initial_joint_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.initial_joint_angles())
    }

    /// ``(position [m], velocity [m/s])``, each shape (3,): the desired foot centre of leg
    /// ``leg`` ("FL", "FR", "RL", "RR") at time ``t`` [s], in the leg's hip frame. Raises
    /// InvalidInputError for another name or a non-finite ``t``.
    fn foot_reference<'py>(
        &self,
        py: Python<'py>,
        leg: &str,
        t: f64,
    ) -> PyResult<(Arr1<'py>, Arr1<'py>)> {
        let leg = leg_id(leg)?;
        check_finite("time t", &[t]).py()?;
        let (p, v) = self.inner.foot_reference(leg.index(), t);
        Ok((arr1(py, p.as_slice()), arr1(py, v.as_slice())))
    }

    /// Times an IK target was unreachable and the leg kept its last good angles (since the
    /// controller was built).
    #[getter]
    fn ik_faults(&self) -> u64 {
        self.inner.ik_faults()
    }

    /// The parameters as a dict of the constructor's keyword arguments: ``period`` [s],
    /// ``step_length`` [m], ``swing_height`` [m], ``kp`` [N m/rad] and ``kd`` [N m s/rad]
    /// (shape (3,): abad, hip, knee), ``nominal_hip`` and ``nominal_knee`` [rad]; so
    /// ``ToeTrajectoryController(**ctrl.params)`` builds the same controller for the Argos model.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.params();
        let d = PyDict::new(py);
        d.set_item("period", p.period)?;
        d.set_item("step_length", p.step_length)?;
        d.set_item("swing_height", p.swing_height)?;
        d.set_item("kp", arr1(py, &p.kp))?;
        d.set_item("kd", arr1(py, &p.kd))?;
        d.set_item("nominal_hip", p.nominal_hip)?;
        d.set_item("nominal_knee", p.nominal_knee)?;
        Ok(d)
    }

    /// The gait schedule as a dict: ``period`` T [s], ``swing_duration`` [s] and ``offsets``
    /// (shape (4,), legs FL, FR, RL, RR), each leg's lift-off in the cycle as a fraction of T:
    /// leg i swings while ``(t / T - offsets[i]) % 1 < swing_duration / T``.
    #[getter]
    fn gait<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.inner.gait();
        let d = PyDict::new(py);
        d.set_item("period", g.period)?;
        d.set_item("swing_duration", g.swing_duration)?;
        d.set_item("offsets", arr1(py, &g.offsets))?;
        Ok(d)
    }

    /// The controller's name in recordings and run summaries: "toe_trajectory".
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "ToeTrajectoryController(period={} s, step_length={} m, swing_height={} m, ik_faults={})",
            p.period,
            p.step_length,
            p.swing_height,
            self.inner.ik_faults()
        )
    }
}

/// The joint PD of thesis section 2.6 holding a fixed stance: every joint's driver runs
/// tau = kp (q_des - q) - kd qd (2-47).
///
/// ``q_des`` [rad], shape (12,), defaults to the thesis stance (``thesis_stance()``); ``kp``
/// [N m/rad] and ``kd`` [N m s/rad] default to Table 2-6 (1e6 and 1e4) and are a number for all
/// joints or 3 numbers (abad, hip, knee) for every leg. A wrong length raises
/// InvalidInputError; NaN, infinity or a negative gain raises ControllerError.
#[pyclass(module = "argos", name = "JointPdStand")]
struct PyJointPdStand {
    inner: JointPdStand,
}

#[pymethods]
impl PyJointPdStand {
    #[new]
    #[pyo3(
        signature = (q_des = None, kp = None, kd = None),
        text_signature = "(q_des=None, kp=1e6, kd=1e4)"
    )]
    fn new(
        q_des: Option<&Bound<'_, PyAny>>,
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let defaults = JointPdStand::default();
        let inner = JointPdStand {
            q_des: match q_des {
                Some(q) => floats_n::<NUM_JOINTS>(q, "stand q_des")?,
                None => defaults.q_des,
            },
            kp: per_leg_joint(kp, "kp", defaults.kp)?,
            kd: per_leg_joint(kd, "kd", defaults.kd)?,
        };
        inner.validate().py()?;
        Ok(PyJointPdStand { inner })
    }

    /// The joint command for time ``t`` [s] given the observation ``obs`` (the dict that
    /// ``Sim.step`` / ``Sim.observe`` returns): a dict of 12-arrays ``q_des`` [rad], ``qd_des``
    /// [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff`` [N m] for ``sim.step(**cmd)``.
    /// A missing key or a wrong length raises InvalidInputError; NaN or infinity in ``obs``
    /// raises ControllerError.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let obs = observation_from_py(obs)?;
        let cmd = self.inner.update(t, &obs).py()?;
        command_dict(py, &cmd)
    }

    /// Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it once before
    /// the first ``update``): checks the parameters.
    fn reset(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<()> {
        let obs = observation_from_py(obs)?;
        self.inner.reset(&obs).py()
    }

    /// Desired joint angles [rad], shape (12,).
    #[getter]
    fn q_des<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.q_des)
    }

    /// Position gains [N m/rad] of (abad, hip, knee), shape (3,), the same on every leg.
    #[getter]
    fn kp<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.kp)
    }

    /// Velocity gains [N m s/rad] of (abad, hip, knee), shape (3,), the same on every leg.
    #[getter]
    fn kd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.kd)
    }

    /// The controller's name in recordings and run summaries: "joint_pd_stand".
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn __repr__(&self) -> String {
        format!(
            "JointPdStand(kp={:?} N m/rad, kd={:?} N m s/rad)",
            self.inner.kp, self.inner.kd
        )
    }
}

/// A walk command from Python numbers; checked by argos-ctrl (`WalkCommand::validate`).
fn walk_command(vx: f64, vy: f64, yaw_rate: f64) -> PyResult<WalkCommand> {
    let c = WalkCommand { vx, vy, yaw_rate };
    c.validate().py()?;
    Ok(c)
}

fn command_to_py<'py>(py: Python<'py>, c: &WalkCommand) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("vx", c.vx)?;
    d.set_item("vy", c.vy)?;
    d.set_item("yaw_rate", c.yaw_rate)?;
    Ok(d)
}

fn leg_mode_name(m: LegMode) -> &'static str {
    match m {
        LegMode::Swing => "swing",
        LegMode::Stance => "stance",
        LegMode::Recovery => "recovery",
    }
}

fn telemetry_dict<'py>(py: Python<'py>, t: &Telemetry) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", t.t)?;
    d.set_item("stride_phase", arr1(py, &t.stride_phase))?;
    d.set_item(
        "leg_mode",
        PyTuple::new(py, t.leg_mode.iter().map(|m| leg_mode_name(*m)))?,
    )?;
    d.set_item("desired_com", arr1(py, t.desired_com.as_slice()))?;
    d.set_item("com", arr1(py, t.com.as_slice()))?;
    d.set_item("desired_euler", arr1(py, t.desired_euler.as_slice()))?;
    d.set_item("desired_velocity", arr1(py, t.desired_velocity.as_slice()))?;
    d.set_item("wrench", arr1(py, &t.wrench))?;
    d.set_item("qp_forces", rows_to_arr2(py, &t.qp_forces))?;
    d.set_item("measured_forces", rows_to_arr2(py, &t.measured_forces))?;
    d.set_item("footholds", rows_to_arr2(py, &t.footholds))?;
    d.set_item("desired_feet", rows_to_arr2(py, &t.desired_feet))?;
    match &t.qp {
        Some(q) => {
            let qd = PyDict::new(py);
            qd.set_item("solved", q.solved)?;
            qd.set_item("iterations", q.iterations)?;
            qd.set_item("solve_time", q.solve_time)?;
            d.set_item("qp", qd)?;
        }
        None => d.set_item("qp", py.None())?,
    }
    d.set_item("support_margin", t.support_margin)?;
    Ok(d)
}

/// Framework 2 of the thesis (section 4.3): motion planning and control by optimal force
/// distribution, commanded by the forward velocity ``vx`` [m/s], the lateral velocity ``vy``
/// [m/s] (positive left) and the yaw rate ``yaw_rate`` [rad/s] (positive counter-clockwise),
/// in the heading frame.
///
/// Every control period the gait scheduler (4.3.1: a trot with all-stance phases, T = 0.8 s,
/// T_sw = 0.3 s) picks the swing legs; swing feet go to the footholds of (4-13)-(4-17) along
/// the ellipse (4-18)-(4-33) under a joint PD (4-38); the pose finder (4-34)-(4-37) and the
/// virtual model (4-39) give the wrench the stance feet must apply, the QP (4-40)-(4-43) (see
/// ``ForceDistribution``) distributes it over them and (4-44) turns the forces into joint
/// torques. A foot in stance by the schedule that senses no force moves straight down until it
/// does (4.3.4).
///
/// ``params``: a dict of ``ForceDistributionParams`` fields (the keys of ``ctrl.params``, with
/// nested dicts for ``gait``, ``vmc`` and ``qp``); missing keys keep the defaults (section
/// 4.3.10 and Tables 4-2 to 4-4, with the changes argos measured, documented in the Rust
/// docs). ``model`` defaults to ``RobotModel.argos()``. Raises ControllerError for an unknown
/// key, a value of the wrong type, NaN, infinity or a value outside its domain, and for a
/// command that is not finite or beyond |vx|, |vy| <= 1.5 m/s, |yaw_rate| <= 1.5 rad/s.
///
/// The controller keeps state (gait clock, leg modes, integral terms, fault counts), changed
/// by ``update`` and by ``Sim.run``, which runs it in Rust without Python per step (its
/// ``reset``, called at the start of every run, restarts the gait from standing):
///
/// >>> ctrl = argos.ForceDistributionController(vx=0.4)
/// >>> sim = argos.Sim()
/// >>> sim.reset_standing(ctrl.initial_joint_angles())
/// >>> summary = sim.run(ctrl, 10.0)
/// >>> summary["steady_mean_base_velocity"][0]  # about 0.4 m/s forward
#[pyclass(module = "argos", name = "ForceDistributionController")]
struct PyForceDistributionController {
    inner: ForceDistributionController,
}

#[pymethods]
impl PyForceDistributionController {
    #[new]
    #[pyo3(signature = (vx = 0.4, vy = 0.0, yaw_rate = 0.0, params = None, model = None))]
    fn new(
        vx: f64,
        vy: f64,
        yaw_rate: f64,
        params: Option<&Bound<'_, PyAny>>,
        model: Option<PyRef<'_, PyRobotModel>>,
    ) -> PyResult<Self> {
        let model = match model {
            Some(m) => m.inner.clone(),
            None => RobotModel::argos().py()?,
        };
        let params: ForceDistributionParams = match params_json(params)? {
            Some(v) => serde_json::from_value(v).map_err(bad_params)?,
            None => ForceDistributionParams::default(),
        };
        let command = WalkCommand { vx, vy, yaw_rate };
        Ok(PyForceDistributionController {
            inner: ForceDistributionController::new(model, params, command).py()?,
        })
    }

    /// The joint command for time ``t`` [s] given the observation ``obs`` (the dict that
    /// ``Sim.step`` / ``Sim.observe`` returns; ``base_euler`` is ignored): a dict of 12-arrays
    /// ``q_des`` [rad], ``qd_des`` [rad/s], ``kp`` [N m/rad], ``kd`` [N m s/rad], ``tau_ff``
    /// [N m], so ``sim.step(**cmd)`` applies it (stance legs are torque-controlled: kp = kd = 0).
    ///
    /// The first call after construction calls ``reset(obs)``. A missing key or a wrong length
    /// raises InvalidInputError; NaN or infinity in ``obs`` or ``t`` raises ControllerError.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let obs = observation_from_py(obs)?;
        let cmd = self.inner.update(t, &obs).py()?;
        command_dict(py, &cmd)
    }

    /// Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it once before
    /// the first ``update``): restarts the gait clock (all legs stand for the settle time), takes
    /// the desired yaw and the ground height from ``obs`` and clears the integral terms.
    fn reset(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<()> {
        let obs = observation_from_py(obs)?;
        self.inner.reset(&obs).py()
    }

    /// Changes the command (takes effect at the next tick): forward ``vx`` and lateral ``vy``
    /// [m/s], ``yaw_rate`` [rad/s]. Raises ControllerError (keeping the old command) for a value
    /// that is not finite or beyond 1.5.
    #[pyo3(signature = (vx, vy = 0.0, yaw_rate = 0.0))]
    fn set_command(&mut self, vx: f64, vy: f64, yaw_rate: f64) -> PyResult<()> {
        self.inner
            .set_command(WalkCommand { vx, vy, yaw_rate })
            .py()
    }

    /// The current command as a dict: ``vx``, ``vy`` [m/s], ``yaw_rate`` [rad/s].
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        command_to_py(py, &self.inner.command())
    }

    /// The joint angles of the nominal stance (Table 4-3: hip -36 deg, knee 72 deg) [rad],
    /// shape (12,), for starting a run (``sim.reset_standing(ctrl.initial_joint_angles())``).
    fn initial_joint_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.initial_joint_angles())
    }

    /// Desired CoM height above the ground [m] (the nominal stance's).
    #[getter]
    fn com_height(&self) -> f64 {
        self.inner.com_height()
    }

    /// The parameters as a dict of ``ForceDistributionParams`` fields (nested dicts ``gait``,
    /// ``vmc``, ``qp``), so ``ForceDistributionController(params=ctrl.params)`` builds the same
    /// controller.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, serde_json::to_value(self.inner.params()))
    }

    /// The recoverable faults survived since the controller was built, as a dict: ``ik``
    /// (position targets out of reach), ``contact_recoveries`` (stance feet that lost contact
    /// and were moved down, 4.3.4), ``qp_failures`` (QP solves that fell back), plus
    /// ``qp_solves``.
    #[getter]
    fn faults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.inner.faults();
        let d = PyDict::new(py);
        d.set_item("ik", f.ik)?;
        d.set_item("contact_recoveries", f.contact_recoveries)?;
        d.set_item("qp_failures", f.qp_failures)?;
        d.set_item("qp_solves", self.inner.qp_solves())?;
        Ok(d)
    }

    /// The internals of the last tick as a dict (world frame): ``t`` [s], ``stride_phase`` (4,),
    /// ``leg_mode`` (4 of "swing", "stance", "recovery"), ``desired_com``, ``com`` [m],
    /// ``desired_euler`` [rad], ``desired_velocity`` [m/s] (3,), ``wrench`` (6,) (force [N],
    /// torque about the CoM [N m]), ``qp_forces``, ``measured_forces`` [N], ``footholds``,
    /// ``desired_feet`` [m] (4, 3), ``qp`` (``{solved, iterations, solve_time}`` or None).
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = Controller::telemetry(&self.inner)
            .copied()
            .unwrap_or_default();
        telemetry_dict(py, &t)
    }

    /// The controller's name in recordings and run summaries: "force_distribution".
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn __repr__(&self) -> String {
        let c = self.inner.command();
        format!(
            "ForceDistributionController(vx={} m/s, vy={} m/s, yaw_rate={} rad/s)",
            c.vx, c.vy, c.yaw_rate
        )
    }
}

/// The force-distribution QP of thesis 4.3.8, (4-40)-(4-43), solved with Clarabel:
/// minimise (A x - b)^T S (A x - b) + x^T W x subject to F_min <= F_z,i <= F_max,
/// |F_x,i| <= mu F_z,i and |F_y,i| <= mu F_z,i, over the ground reaction forces x of the stance
/// feet only; A = [I ...; [r_i]x ...] (4-42) maps them to the force and the torque about the
/// CoM, b is the desired wrench. Axes x forward, y left, z up (z the ground normal).
///
/// ``params``: a dict of ``ForceQpParams`` fields: ``wrench_weights`` S of (F_x, F_y, F_z, T_x,
/// T_y, T_z) (default 1, 1, 1, 20, 20, 5: Table 4-4 in argos axes), ``force_weight`` W (1e-5),
/// ``mu`` (0.8), ``f_min`` [N] (2) and ``f_max`` [N] (None: three times the weight of
/// ``model``, which defaults to ``RobotModel.argos()``). Raises ControllerError for an unknown
/// key or a value outside its domain. One solver per stance set is kept and updated in place,
/// as in the controller.
#[pyclass(module = "argos", name = "ForceDistribution")]
struct PyForceDistribution {
    inner: ForceDistribution,
    params: ForceQpParams,
}

#[pymethods]
impl PyForceDistribution {
    #[new]
    #[pyo3(signature = (params = None, model = None))]
    fn new(
        params: Option<&Bound<'_, PyAny>>,
        model: Option<PyRef<'_, PyRobotModel>>,
    ) -> PyResult<Self> {
        let model = match model {
            Some(m) => m.inner.clone(),
            None => RobotModel::argos().py()?,
        };
        let params: ForceQpParams = match params_json(params)? {
            Some(v) => serde_json::from_value(v).map_err(bad_params)?,
            None => ForceQpParams::default(),
        };
        Ok(PyForceDistribution {
            inner: ForceDistribution::new(&model, params).py()?,
            params,
        })
    }

    /// Distributes ``wrench`` = (F_x, F_y, F_z [N], T_x, T_y, T_z [N m]), the force and the
    /// torque about the CoM, over the feet flagged in ``stance`` (4 bools, FL, FR, RL, RR) at
    /// the contact points ``r`` [m], shape (4, 3), relative to the CoM (rows of swing feet are
    /// ignored).
    ///
    /// Returns ``(forces, solved, iterations)``: the ground reaction forces [N], shape (4, 3),
    /// zero for swing feet; whether Clarabel solved the QP; its interior-point iterations. If
    /// it did not solve, the forces are the last good ones of this stance set (or the weight
    /// split evenly) and ``faults`` counts it. A wrong length, NaN or infinity raises
    /// InvalidInputError.
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        stance: &Bound<'py, PyAny>,
        r: &Bound<'py, PyAny>,
        wrench: &Bound<'py, PyAny>,
    ) -> PyResult<(Arr2<'py>, bool, u32)> {
        let stance = stance_flags(Some(stance))?;
        let r = legs_vec3(r, "contact points r")?;
        let w = array_n::<6>(wrench, "wrench")?;
        let sol = self.inner.solve(stance, &r, &w);
        Ok((rows_to_arr2(py, &sol.forces), sol.solved, sol.iterations))
    }

    /// The objective (4-40), (A x - b)^T S (A x - b) + x^T W x, of ``forces`` [N], shape (4, 3),
    /// for ``stance``, ``r`` and ``wrench`` as in ``solve`` (rows of swing feet are ignored).
    fn objective(
        &self,
        stance: &Bound<'_, PyAny>,
        r: &Bound<'_, PyAny>,
        wrench: &Bound<'_, PyAny>,
        forces: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let stance = stance_flags(Some(stance))?;
        let r = legs_vec3(r, "contact points r")?;
        let w = array_n::<6>(wrench, "wrench")?;
        let f = legs_vec3(forces, "forces")?;
        Ok(self.inner.objective(&stance, &r, &w, &f))
    }

    /// Whether ``forces`` [N], shape (4, 3), satisfy the constraints of (4-40) to ``tol`` [N]
    /// for the feet flagged in ``stance`` (swing feet must have exactly zero force).
    #[pyo3(signature = (stance, forces, tol = 1e-6))]
    fn feasible(
        &self,
        stance: &Bound<'_, PyAny>,
        forces: &Bound<'_, PyAny>,
        tol: f64,
    ) -> PyResult<bool> {
        let stance = stance_flags(Some(stance))?;
        let f = legs_vec3(forces, "forces")?;
        check_finite("tolerance", &[tol]).py()?;
        Ok(self.inner.feasible(&stance, &f, tol))
    }

    /// F_max, the upper bound of every normal force [N].
    #[getter]
    fn f_max(&self) -> f64 {
        self.inner.f_max()
    }

    /// Solves that fell back (not solved) since the QP was built.
    #[getter]
    fn faults(&self) -> u64 {
        self.inner.faults()
    }

    /// The parameters as a dict of ``ForceQpParams`` fields (``f_max`` None: three times the
    /// weight), so ``ForceDistribution(params=qp.params)`` builds the same QP.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, serde_json::to_value(self.params))
    }

    fn __repr__(&self) -> String {
        format!(
            "ForceDistribution(mu={}, f_min={} N, f_max={} N)",
            self.params.mu,
            self.params.f_min,
            self.inner.f_max()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Module functions
// ---------------------------------------------------------------------------------------------

/// The joint configuration of the thesis statics (2-44)-(2-46) on all four legs [rad],
/// shape (12,): abad 0, hip -pi/4, knee pi/2.
#[pyfunction]
fn thesis_stance(py: Python<'_>) -> Bound<'_, PyArray1<f64>> {
    arr1(py, &argos_kin::thesis_stance())
}

/// Rotation matrix body -> world, shape (3, 3), of Euler ZYX angles ``euler`` =
/// [roll, pitch, yaw] [rad]: R = Rz(yaw) Ry(pitch) Rx(roll).
#[pyfunction]
fn rotation_from_euler<'py>(
    py: Python<'py>,
    euler: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let e = vec3(euler, "euler angles")?;
    Ok(arr2(py, &frames::rotation_from_euler(&e)))
}

/// Euler ZYX angles [roll, pitch, yaw] [rad], shape (3,), of a rotation matrix body -> world
/// (pitch in [-pi/2, pi/2]).
#[pyfunction]
fn euler_from_rotation<'py>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let r = mat3(rotation, "rotation")?;
    Ok(arr1(py, frames::euler_from_rotation(&r).as_slice()))
}

/// The Euler-rate map E(theta) of (2-29), shape (3, 3): thetadot = E(theta) omega with omega
/// the angular velocity in the world frame [rad/s], for ``euler`` = [roll, pitch, yaw] [rad].
/// Raises SingularityError at pitch = +-90 deg.
#[pyfunction]
fn euler_rate_map<'py>(
    py: Python<'py>,
    euler: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let e = vec3(euler, "euler angles")?;
    Ok(arr2(py, &frames::euler_rate_map(&e).py()?))
}

/// Reads an MCAP run written by argos (the CLI's ``--out`` or ``Sim.start_recording``) into
/// NumPy arrays, one row per recorded control period: ``t`` (N,) [s]; ``q``, ``qd``, ``tau``,
/// ``q_des``, ``qd_des``, ``kp``, ``kd``, ``tau_ff`` (N, 12); ``base_position``,
/// ``base_euler``, ``base_linear_velocity``, ``base_angular_velocity`` (N, 3);
/// ``base_orientation`` (N, 4) as (w, x, y, z); ``foot_forces`` and ``foot_positions``
/// (N, 4, 3); ``contact`` (N, 4) bool; ``config_toml`` (str) and ``summary`` (dict, or None if
/// the file was cut short). Raises RecordError for a missing or foreign file.
///
/// The controller's internals, one row per recorded period of a controller that reports them
/// (``ForceDistributionController``; M = 0 rows otherwise): ``controller_t`` (M,) [s], the
/// time of the control tick (one control period before ``t``, the time after its step);
/// ``stride_phase`` (M, 4); ``leg_mode`` (M, 4) uint8, 0 swing, 1 stance (force control),
/// 2 contact-loss recovery; ``desired_com`` and ``com`` (M, 3) [m]; ``wrench`` (M, 6), the
/// virtual wrench (force [N], torque about the CoM [N m]); ``qp_forces`` (M, 4, 3) [N];
/// ``footholds`` (M, 4, 3) [m]; ``qp_solve_time`` (M,) [s], NaN where no QP ran.
#[pyfunction]
fn read_run<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let run = argos::record::read_run(&path).map_err(record_to_py_err)?;
    run_dict(py, &run)
}

/// Writes the report of a recorded run (``argos report``): the thesis's figures as PNGs into
/// ``out`` (created if missing) and ``index.md`` / ``index.html`` with the run's summary.
/// Figures: ``com_position``, ``com_velocity``, ``orientation`` (simulated, desired, planned),
/// ``joint_angles``, ``joint_velocities`` (desired vs actual), ``joint_torques`` (with the
/// URDF's limits), ``foot_trajectories``, ``foot_forces`` (measured vs QP vs planned),
/// ``body_wrench`` (virtual vs of the measured foot forces), ``top_view`` (support polygons),
/// ``tracking_error`` (tracked plans). Figures without data in the run are listed in
/// ``skipped`` with the reason. Returns a dict: ``dir``, ``figures`` (list of dicts with
/// ``file``, ``caption``, ``thesis``), ``skipped`` (list of (file, why)), ``index_md``,
/// ``index_html``, ``title``. Raises RecordError for a missing or foreign file, ArgosError if
/// a figure cannot be drawn (e.g. no TrueType font).
#[pyfunction]
#[pyo3(signature = (path, out, title=None))]
fn report<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: PathBuf,
    title: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let rep = py
        .detach(|| argos::report::report(&path, &out, title.as_deref()))
        .map_err(report_to_py_err)?;
    let text = serde_json::to_string(&rep).map_err(|e| ArgosError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// `RunData` as the dict of `read_run`.
fn run_dict<'py>(py: Python<'py>, run: &argos::record::RunData) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = run.t.len();
    d.set_item("t", run.t.clone().into_pyarray(py))?;
    let m12 =
        |rows: &Vec<[f64; NUM_JOINTS]>| Array2::from_shape_fn((n, NUM_JOINTS), |(i, j)| rows[i][j]);
    for (k, v) in [
        ("q", &run.q),
        ("qd", &run.qd),
        ("tau", &run.tau),
        ("q_des", &run.q_des),
        ("qd_des", &run.qd_des),
        ("kp", &run.kp),
        ("kd", &run.kd),
        ("tau_ff", &run.tau_ff),
    ] {
        d.set_item(k, m12(v).into_pyarray(py))?;
    }
    let m3 = |rows: &Vec<[f64; 3]>| Array2::from_shape_fn((n, 3), |(i, j)| rows[i][j]);
    for (k, v) in [
        ("base_position", &run.base_position),
        ("base_euler", &run.base_euler),
        ("base_linear_velocity", &run.base_linear_velocity),
        ("base_angular_velocity", &run.base_angular_velocity),
    ] {
        d.set_item(k, m3(v).into_pyarray(py))?;
    }
    d.set_item(
        "base_orientation",
        Array2::from_shape_fn((n, 4), |(i, j)| run.base_orientation[i][j]).into_pyarray(py),
    )?;
    let m43 = |rows: &Vec<[[f64; 3]; NUM_LEGS]>| {
        numpy::ndarray::Array3::from_shape_fn((n, NUM_LEGS, 3), |(i, l, j)| rows[i][l][j])
    };
    d.set_item("foot_forces", m43(&run.foot_forces).into_pyarray(py))?;
    d.set_item("foot_positions", m43(&run.foot_positions).into_pyarray(py))?;
    d.set_item(
        "contact",
        Array2::from_shape_fn((n, NUM_LEGS), |(i, l)| run.contact[i][l]).into_pyarray(py),
    )?;
    // The controller's internals (framework 2; zero rows for controllers without them).
    let m = run.controller_t.len();
    d.set_item("controller_t", run.controller_t.clone().into_pyarray(py))?;
    d.set_item(
        "stride_phase",
        Array2::from_shape_fn((m, NUM_LEGS), |(i, l)| run.stride_phase[i][l]).into_pyarray(py),
    )?;
    d.set_item(
        "leg_mode",
        Array2::from_shape_fn((m, NUM_LEGS), |(i, l)| run.leg_mode[i][l]).into_pyarray(py),
    )?;
    let c3 = |rows: &Vec<[f64; 3]>| Array2::from_shape_fn((m, 3), |(i, j)| rows[i][j]);
    d.set_item("desired_com", c3(&run.desired_com).into_pyarray(py))?;
    d.set_item("com", c3(&run.com).into_pyarray(py))?;
    d.set_item(
        "wrench",
        Array2::from_shape_fn((m, 6), |(i, j)| run.wrench[i][j]).into_pyarray(py),
    )?;
    let c43 = |rows: &Vec<[[f64; 3]; NUM_LEGS]>| {
        numpy::ndarray::Array3::from_shape_fn((m, NUM_LEGS, 3), |(i, l, j)| rows[i][l][j])
    };
    d.set_item("qp_forces", c43(&run.qp_forces).into_pyarray(py))?;
    d.set_item("footholds", c43(&run.footholds).into_pyarray(py))?;
    d.set_item("qp_solve_time", run.qp_solve_time.clone().into_pyarray(py))?;
    d.set_item("config_toml", run.config_toml.clone())?;
    match &run.summary {
        Some(v) => {
            let json = py.import("json")?;
            d.set_item("summary", json.call_method1("loads", (v.to_string(),))?)?;
        }
        None => d.set_item("summary", py.None())?,
    }
    Ok(d)
}

/// A temporary MCAP file for a run that is read back and not kept; deleted on drop.
struct TempRun(PathBuf);

impl TempRun {
    fn new() -> Self {
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        TempRun(std::env::temp_dir().join(format!(
            "argos-walk-{}-{n}-{nanos}.mcap",
            std::process::id()
        )))
    }
}

impl Drop for TempRun {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Walks Argos in the simulator with a thesis framework, as the CLI's ``argos walk`` does
/// (``argos::walk::walk``, entirely in Rust with the GIL released), and returns the recorded
/// run as NumPy arrays.
///
/// ``controller``: "vmc" (alias "force_distribution"; framework 2 of 4.3, optimal force
/// distribution, commanded by ``vx``, ``vy`` [m/s] and ``yaw_rate`` [rad/s]) or "toe"
/// (framework 1 of 4.2, toe trajectories at its fixed stride; the command is checked but not
/// used). ``duration``: simulated time [s]. ``terrain``: "flat"; "ramp" (level to x = 1 m, then
/// a 5 m ramp of ``angle_deg`` [deg], negative downhill); "hill" (up a 3 m ramp of
/// ``angle_deg`` from x = 1 m, then down again); "step" (a step of ``step_height`` [m] at
/// x = 1.5 m, negative down). ``pushes``: a sequence of ``(fx, fy, start, duration)`` [N, N, s,
/// s], world-frame forces on the trunk. ``params``: a dict of the controller's parameters (the
/// keys of ``ForceDistributionController.params``, or of ``ToeTrajectoryParams``: those of
/// ``ToeTrajectoryController.params``); missing keys keep the defaults. ``sim_config``: a
/// ``SimConfig`` instead of the default ground (vmc: that of 2.5.2; toe: that of 4.2.3, damping
/// 1e3 N s/m); a ``terrain`` other than "flat" and the ``pushes`` are applied on top.
/// ``record``: an MCAP file to keep (open it in Foxglove); without it the run is recorded to a
/// temporary file, read back and deleted. ``record_rate`` [Hz]: rows per simulated second.
///
/// Returns the dict of ``read_run`` (robot arrays of N rows; the controller's internals
/// ``controller_t``, ``stride_phase``, ``leg_mode`` (0 swing, 1 stance, 2 recovery),
/// ``desired_com``, ``com``, ``wrench``, ``qp_forces``, ``footholds``, ``qp_solve_time``, with
/// no rows for "toe") with ``summary``: the run summary (the keys of ``Sim.run``'s, among them
/// ``steady_mean_base_velocity``, ``steady_mean_yaw_rate`` [rad/s], ``fell`` and ``qp``:
/// ``{solves, failures, median_us, p99_us, max_iterations}``, None for "toe"); ``faults``:
/// ``{ik, contact_recoveries, qp_failures}``; ``command``: ``{vx, vy, yaw_rate}``.
///
/// Raises InvalidInputError for an unknown controller or terrain, NaN or infinity in the
/// terrain or the pushes, a negative push time or a non-positive ``record_rate``;
/// ControllerError for a bad command (not finite, |vx|, |vy| > 1.5 m/s, |yaw_rate| > 1.5
/// rad/s), a non-positive ``duration``, an unknown, mistyped or out-of-range parameter, or a
/// controller that fails 50 times in a row; SimError for a rejected configuration or a diverged
/// step; RecordError if the file cannot be written; KeyboardInterrupt on Ctrl-C. An exception
/// raised after the run started carries its summary as ``summary`` (the recording is finished).
///
/// >>> run = argos.walk(vx=0.4, duration=10.0)
/// >>> run["summary"]["steady_mean_base_velocity"][0]  # m/s forward
/// >>> run["qp_forces"].shape  # (2500, 4, 3) at 250 Hz
/// >>> run = argos.walk(terrain="step", pushes=[(0.0, 100.0, 4.0, 0.2)], record="walk.mcap")
#[pyfunction]
#[pyo3(
    signature = (
        controller = "vmc",
        vx = 0.4,
        vy = 0.0,
        yaw_rate = 0.0,
        duration = 10.0,
        terrain = "flat",
        angle_deg = 10.0,
        step_height = -0.03,
        pushes = None,
        params = None,
        sim_config = None,
        record = None,
        record_rate = 250.0
    ),
    text_signature = "(controller=\"vmc\", vx=0.4, vy=0.0, yaw_rate=0.0, duration=10.0, \
                      terrain=\"flat\", angle_deg=10.0, step_height=-0.03, pushes=None, \
                      params=None, sim_config=None, record=None, record_rate=250.0)"
)]
#[allow(clippy::too_many_arguments)]
fn walk<'py>(
    py: Python<'py>,
    controller: &str,
    vx: f64,
    vy: f64,
    yaw_rate: f64,
    duration: f64,
    terrain: &str,
    angle_deg: f64,
    step_height: f64,
    pushes: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyAny>>,
    sim_config: Option<PyRef<'py, PySimConfig>>,
    record: Option<PathBuf>,
    record_rate: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let command = walk_command(vx, vy, yaw_rate)?;
    let params = params_json(params)?;
    let mut setup = match controller {
        "vmc" | "force_distribution" | "force-distribution" => {
            let mut s = WalkSetup::force_distribution(command, duration);
            if let Some(v) = params {
                s.controller = WalkController::ForceDistribution(
                    serde_json::from_value::<ForceDistributionParams>(v).map_err(bad_params)?,
                );
            }
            s
        }
        "toe" | "toe_trajectory" => {
            let mut s = WalkSetup::toe_trajectory(duration);
            if let Some(v) = params {
                s.controller = WalkController::Toe(
                    serde_json::from_value::<ToeTrajectoryParams>(v).map_err(bad_params)?,
                );
            }
            s
        }
        other => {
            return Err(to_py_err(KinError::UnknownName {
                kind: "controller",
                name: other.to_string(),
                expected: "vmc (alias force_distribution), toe",
            }));
        }
    };
    if let Some(c) = sim_config {
        setup.sim = c.inner.clone();
    }
    let angle = angle_deg.to_radians();
    check_finite("terrain", &[angle, step_height]).py()?;
    let kind = match terrain {
        "flat" => None,
        "ramp" => Some(TerrainKind::Ramp { angle }),
        "hill" => Some(TerrainKind::Hill { angle }),
        "step" => Some(TerrainKind::Step {
            height: step_height,
        }),
        other => {
            return Err(to_py_err(KinError::UnknownName {
                kind: "terrain",
                name: other.to_string(),
                expected: "flat, ramp, hill, step",
            }));
        }
    };
    if let Some(k) = kind {
        setup = setup.on(k);
    }
    if let Some(pushes) = pushes.filter(|p| !p.is_none()) {
        let list: Vec<Bound<'py, PyAny>> = pushes.extract().map_err(|e| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "pushes must be a sequence of (fx, fy, start, duration): {e}"
            ))
        })?;
        for (i, p) in list.iter().enumerate() {
            let [fx, fy, start, dur] = array_n::<4>(p, &format!("push {i}"))?;
            if start < 0.0 || dur < 0.0 {
                return Err(InvalidInputError::new_err(format!(
                    "push {i}: expected (fx, fy, start, duration) in N, N, s, s with times >= 0, \
                     got start {start}, duration {dur}"
                )));
            }
            setup = setup.push([fx, fy, 0.0], start, dur);
        }
    }
    check_finite("recording rate", &[record_rate]).py()?;
    if record_rate <= 0.0 {
        return Err(InvalidInputError::new_err(format!(
            "recording rate must be positive, got {record_rate}"
        )));
    }
    let model = RobotModel::argos().py()?;
    let temp = if record.is_none() {
        Some(TempRun::new())
    } else {
        None
    };
    let path = record.unwrap_or_else(|| temp.as_ref().expect("no record path").0.clone());
    let mut interrupt = None;
    let mut n = 0u64;
    let result = py.detach(|| {
        let mut progress = |_t: f64| {
            n += 1;
            // Ctrl-C: Python's signal handlers run only with the GIL (as in Sim.run).
            if n.is_multiple_of(250)
                && let Err(e) = Python::attach(|py| py.check_signals())
            {
                interrupt = Some(e);
                return Flow::Stop("interrupted".into());
            }
            Flow::Continue
        };
        argos::walk::walk(
            &model,
            &setup,
            argos_kin::ARGOS_URDF,
            Some(&path),
            record_rate,
            &mut progress,
        )
    });
    let result = result.map_err(cli_to_py_err)?;
    let summary_py = summary_to_py(py, &result.summary)?;
    let err = match interrupt {
        Some(e) => Some(e),
        None => stop_error(&result.summary, result.summary.simulated_time),
    };
    if let Some(e) = err {
        e.value(py).setattr("summary", summary_py)?;
        return Err(e);
    }
    let run = argos::record::read_run(&path).map_err(record_to_py_err)?;
    drop(temp);
    let d = run_dict(py, &run)?;
    d.set_item("summary", summary_py)?;
    let f = PyDict::new(py);
    f.set_item("ik", result.faults.ik)?;
    f.set_item("contact_recoveries", result.faults.contact_recoveries)?;
    f.set_item("qp_failures", result.faults.qp_failures)?;
    d.set_item("faults", f)?;
    d.set_item("command", command_to_py(py, &result.command)?)?;
    Ok(d)
}

/// Python bindings of argos-kin, argos-sim, argos-ctrl and the argos recorder (import them from
/// ``argos``).
#[pymodule]
fn _argos(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GRAVITY", GRAVITY)?;
    m.add(
        "LEGS",
        PyTuple::new(py, LegId::ALL.iter().map(|l| l.name()))?,
    )?;
    m.add(
        "JOINTS",
        PyTuple::new(py, LegJoint::ALL.iter().map(|j| j.name()))?,
    )?;
    m.add("ArgosError", py.get_type::<ArgosError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("UnreachableError", py.get_type::<UnreachableError>())?;
    m.add("JointLimitError", py.get_type::<JointLimitError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("SingularityError", py.get_type::<SingularityError>())?;
    m.add("StaticsError", py.get_type::<StaticsError>())?;
    m.add("SimError", py.get_type::<SimError>())?;
    m.add("RecordError", py.get_type::<RecordError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("NlpError", py.get_type::<NlpError>())?;
    m.add_function(wrap_pyfunction!(nlp::nlp_solve, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_solve_test_problem, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_test_problem_names, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_two_link, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_nmpc, m)?)?;
    m.add("OptimizeError", py.get_type::<optimize::OptimizeError>())?;
    m.add_function(wrap_pyfunction!(optimize::optimize, m)?)?;
    m.add_class::<optimize::PyTrotPlan>()?;
    m.add_function(wrap_pyfunction!(read_run, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(walk, m)?)?;
    m.add_class::<PyRobotModel>()?;
    m.add_class::<PyLeg>()?;
    m.add_class::<PySrbd>()?;
    m.add_class::<PyLipm>()?;
    m.add_class::<PySimConfig>()?;
    m.add_class::<PySim>()?;
    m.add_class::<PyToeTrajectoryController>()?;
    m.add_class::<PyJointPdStand>()?;
    m.add_class::<PyForceDistributionController>()?;
    m.add_class::<PyForceDistribution>()?;
    m.add_function(wrap_pyfunction!(thesis_stance, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_from_euler, m)?)?;
    m.add_function(wrap_pyfunction!(euler_from_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(euler_rate_map, m)?)?;
    Ok(())
}
