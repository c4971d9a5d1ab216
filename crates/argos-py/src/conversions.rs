//! Conversions between Python and Rust values: Python sequences and NumPy arrays in (lengths
//! checked, [`KinError::WrongLength`]; NaN and infinity where the value goes straight to the
//! kinematics, [`check_finite`]), NumPy arrays, JSON values and quaternions out. Parameter dicts
//! go to serde through JSON ([`params_json`]).

use argos_ctrl::CtrlError;
use argos_kin::frames;
use argos_kin::{KinError, LegId, NUM_JOINTS, NUM_LEGS, check_finite};
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, UnitQuaternion, Vector2, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::{IntoPyResult, InvalidInputError, ctrl_to_py_err, to_py_err};

// ---------------------------------------------------------------------------------------------
// In: Python sequences and NumPy arrays
// ---------------------------------------------------------------------------------------------

/// A flat sequence of floats of any length (TypeError if it is not one).
pub(crate) fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    obj.extract::<Vec<f64>>()
        .map_err(|e| PyTypeError::new_err(format!("{what} must be a sequence of numbers: {e}")))
}

pub(crate) fn check_len(what: &str, expected: usize, got: usize) -> PyResult<()> {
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

/// Exactly `N` floats, length checked here; their values are left to the Rust side's own checks
/// (`SimConfig::validate`, `JointCommand::validate`, a controller's parameter checks).
pub(crate) fn floats_n<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let v = floats(obj, what)?;
    check_len(what, N, v.len())?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

/// Exactly `N` finite floats.
pub(crate) fn array_n<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let out = floats_n::<N>(obj, what)?;
    check_finite(what, &out).py()?;
    Ok(out)
}

/// `N` floats, or one number for all `N` (a Python or NumPy scalar, a 0-d array included: a
/// sized object is a sequence); values unchecked, as [`floats_n`].
pub(crate) fn number_or_n<const N: usize>(
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<[f64; N]> {
    if obj.len().is_ok() {
        return floats_n::<N>(obj, what);
    }
    let v: f64 = obj.extract().map_err(|e| {
        PyTypeError::new_err(format!(
            "{what} must be a number or a sequence of {N} numbers: {e}"
        ))
    })?;
    Ok([v; N])
}

/// A finite, positive rate such as a recording rate [Hz] (InvalidInputError otherwise).
pub(crate) fn positive_rate(what: &str, rate: f64) -> PyResult<()> {
    check_finite(what, &[rate]).py()?;
    if rate <= 0.0 {
        return Err(InvalidInputError::new_err(format!(
            "{what} must be positive, got {rate}"
        )));
    }
    Ok(())
}

pub(crate) fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from(array_n::<3>(obj, what)?))
}

pub(crate) fn vec2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector2<f64>> {
    Ok(Vector2::from(array_n::<2>(obj, what)?))
}

pub(crate) fn svec<const N: usize>(
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<SVector<f64, N>> {
    Ok(SVector::<f64, N>::from(array_n::<N>(obj, what)?))
}

pub(crate) fn opt_vec3(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    default: Vector3<f64>,
) -> PyResult<Vector3<f64>> {
    obj.map_or(Ok(default), |o| vec3(o, what))
}

/// Rows of `cols` finite floats each (a 2-D array or a sequence of sequences).
pub(crate) fn rows(obj: &Bound<'_, PyAny>, what: &str, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let rows: Vec<Bound<'_, PyAny>> = obj
        .extract()
        .map_err(|e| PyTypeError::new_err(format!("{what} must be a sequence of rows: {e}")))?;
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

pub(crate) fn mat3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix3<f64>> {
    let r = rows(obj, what, 3)?;
    check_len(what, 3, r.len())?;
    Ok(Matrix3::from_fn(|i, j| r[i][j]))
}

pub(crate) fn joints12(obj: &Bound<'_, PyAny>) -> PyResult<[f64; NUM_JOINTS]> {
    array_n::<NUM_JOINTS>(obj, "joint angles q12")
}

pub(crate) fn opt_q12(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; NUM_JOINTS]> {
    obj.map_or_else(|| Ok(argos_kin::thesis_stance()), joints12)
}

pub(crate) fn stance_flags(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[bool; NUM_LEGS]> {
    let Some(obj) = obj else {
        return Ok([true; NUM_LEGS]);
    };
    let v: Vec<bool> = obj.extract().map_err(|e| {
        PyTypeError::new_err(format!("stance must be a sequence of 4 booleans: {e}"))
    })?;
    check_len("stance flags", NUM_LEGS, v.len())?;
    let mut out = [false; NUM_LEGS];
    out.copy_from_slice(&v);
    Ok(out)
}

pub(crate) fn leg_id(name: &str) -> PyResult<LegId> {
    name.parse::<LegId>().py()
}

/// One finite 3-vector per leg (FL, FR, RL, RR): a (4, 3) array or 4 sequences of 3 numbers.
pub(crate) fn legs_vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[Vector3<f64>; NUM_LEGS]> {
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
pub(crate) fn py_to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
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
                PyTypeError::new_err(format!(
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
    Err(PyTypeError::new_err(format!(
        "{path}: cannot use a {} as a parameter value",
        obj.get_type().name()?
    )))
}

/// A parameter dict as JSON (None: none given); its errors when serde rejects it are
/// ControllerError, as for a parameter file of the CLI.
pub(crate) fn params_json(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<serde_json::Value>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) => {
            if !o.is_instance_of::<PyDict>() {
                return Err(PyTypeError::new_err(format!(
                    "params must be a dict, got {}",
                    o.get_type().name()?
                )));
            }
            py_to_json(o, "params").map(Some)
        }
    }
}

/// serde's rejection of a parameter dict as the CLI reports a bad parameter file.
pub(crate) fn bad_params(e: serde_json::Error) -> PyErr {
    ctrl_to_py_err(CtrlError::Parameter(format!("params: {e}")))
}

/// A JSON value (`serde_json::to_value` of a Rust struct) as Python objects (``json.loads``).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: Result<serde_json::Value, serde_json::Error>,
) -> PyResult<Bound<'py, PyAny>> {
    let v = v.map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

// ---------------------------------------------------------------------------------------------
// Out: NumPy arrays and Python objects
// ---------------------------------------------------------------------------------------------

pub(crate) type Arr1<'py> = Bound<'py, PyArray1<f64>>;
pub(crate) type Arr2<'py> = Bound<'py, PyArray2<f64>>;

pub(crate) fn arr1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

pub(crate) fn arr2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

pub(crate) fn rows_to_arr2<'py>(
    py: Python<'py>,
    rows: &[Vector3<f64>],
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), 3), |(i, j)| rows[i][j]).into_pyarray(py)
}

/// A unit quaternion as (w, x, y, z), the order of every quaternion argos hands to Python.
pub(crate) fn quat_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// The orientation of Euler ZYX angles [roll, pitch, yaw] [rad] as a unit quaternion.
pub(crate) fn quat_from_euler(e: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        frames::rotation_from_euler(e),
    ))
}

/// Euler ZYX angles [roll, pitch, yaw] [rad] of a unit quaternion.
pub(crate) fn euler_of(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    frames::euler_from_rotation(q.to_rotation_matrix().matrix())
}
