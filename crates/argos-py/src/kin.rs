//! The robot model and its kinematics and statics (argos-kin): `RobotModel`, `Leg`, the
//! single-rigid-body model `Srbd`, the pendulum `Lipm`, and the frame functions
//! (`rotation_from_euler`, `euler_from_rotation`, `euler_rate_map`, `thesis_stance`).

use std::path::PathBuf;

use argos_kin::frames;
use argos_kin::{
    GRAVITY, JointLimits, KinError, LegId, LegJoint, LegModel, Lipm, NUM_LEGS, RobotModel, Srbd,
    SrbdState, check_finite,
};
use nalgebra::{SVector, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::conversions::{
    Arr1, Arr2, arr1, arr2, floats, joints12, leg_id, mat3, opt_q12, opt_vec3, rows, rows_to_arr2,
    stance_flags, svec, vec2, vec3,
};
use crate::errors::IntoPyResult;

/// Adds the constants (`GRAVITY`, `LEGS`, `JOINTS`), classes and functions of this module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("GRAVITY", GRAVITY)?;
    m.add(
        "LEGS",
        PyTuple::new(py, LegId::ALL.iter().map(|l| l.name()))?,
    )?;
    m.add(
        "JOINTS",
        PyTuple::new(py, LegJoint::ALL.iter().map(|j| j.name()))?,
    )?;
    m.add_class::<PyRobotModel>()?;
    m.add_class::<PyLeg>()?;
    m.add_class::<PySrbd>()?;
    m.add_class::<PyLipm>()?;
    m.add_function(wrap_pyfunction!(thesis_stance, m)?)?;
    m.add_function(wrap_pyfunction!(known_robots, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_from_euler, m)?)?;
    m.add_function(wrap_pyfunction!(euler_from_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(euler_rate_map, m)?)?;
    Ok(())
}

/// The model a constructor was given, or the Argos robot of the thesis (`RobotModel.argos()`).
pub(crate) fn model_or_argos(model: Option<PyRef<'_, PyRobotModel>>) -> PyResult<RobotModel> {
    match model {
        Some(m) => Ok(m.inner.clone()),
        None => RobotModel::argos().py(),
    }
}

/// Position limits [rad], one row per joint: columns lower, upper.
fn limits_array<'py>(py: Python<'py>, limits: &[JointLimits]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((limits.len(), 2), |(i, j)| {
        if j == 0 {
            limits[i].lower
        } else {
            limits[i].upper
        }
    })
    .into_pyarray(py)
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

    /// Thigh length l1: distance between the hip and knee axes [m].
    #[getter]
    fn l1(&self) -> f64 {
        self.inner.l1()
    }

    /// Calf length l2: knee axis to foot centre, across the leg plane [m].
    #[getter]
    fn l2(&self) -> f64 {
        self.inner.l2()
    }

    /// Lateral offset l3 of the leg plane from the ab/ad axis [m].
    #[getter]
    fn l3(&self) -> f64 {
        self.inner.l3()
    }

    /// The knee angle of the stretched leg [rad] (Argos: the knee offset theta, th2eq = knee -
    /// theta).
    #[getter]
    fn knee_offset(&self) -> f64 {
        self.inner.knee_offset()
    }

    /// URDF names of the leg's joints in chain order (ab/ad, hip, knee).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// URDF names of the links the joints move (ab/ad body, thigh, calf).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner.joints.iter().map(|j| j.link.clone()).collect()
    }

    /// Foot-sphere centre in the calf (knee joint's child link) frame [m].
    #[getter]
    fn foot_offset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.foot.as_slice())
    }

    /// Which way the knee bends on the IK branch: "backward" or "forward".
    #[getter]
    fn knee_bend(&self) -> &'static str {
        match self.inner.knee_bend {
            argos_kin::KneeBend::Backward => "backward",
            argos_kin::KneeBend::Forward => "forward",
        }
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
        limits_array(py, &self.inner.limits)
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
            self.inner.id,
            self.inner.l1(),
            self.inner.l2(),
            self.inner.l3(),
            self.inner.knee_offset()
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

    /// Loads a robot from a URDF file (str or os.PathLike): legs found in the kinematic tree,
    /// whatever the names. ``overrides`` is a robot data file (TOML; by default ``NAME.toml``
    /// beside ``NAME.urdf`` when there is one). Raises UrdfError, or NotAQuadrupedError for a
    /// URDF without four 3-joint legs.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None))]
    fn from_urdf(path: PathBuf, overrides: Option<PathBuf>) -> PyResult<Self> {
        let inner = match overrides {
            None => RobotModel::from_urdf_file(path).py()?,
            Some(o) => {
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| argos_kin::KinError::UrdfIo {
                        path: path.display().to_string(),
                        message: e.to_string(),
                    })
                    .py()?;
                let o = argos_kin::RobotOverrides::from_toml_file(&o).py()?;
                RobotModel::from_urdf_str_with(&text, &o).py()?
            }
        };
        Ok(PyRobotModel { inner })
    }

    /// The robot called ``name``: "argos", or a folder of ``assets/robots`` or of the
    /// directories in ``ARGOS_ROBOT_PATH`` (``known_robots()`` lists them). Raises
    /// InvalidInputError for an unknown name, with the known ones.
    #[staticmethod]
    fn named(name: &str) -> PyResult<Self> {
        Ok(PyRobotModel {
            inner: RobotModel::named(name).py()?,
        })
    }

    /// The standing posture [rad], shape (12,): the robot data file's, or feet below the hips
    /// at 0.8 of the stretched leg.
    #[getter]
    fn stance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.stance)
    }

    /// The nominal posture of a gait [rad], shape (12,): the data file's ``[walking_stance]``
    /// (Argos: Table 4-3, hip -36 deg, knee 72 deg), else the standing posture.
    #[getter]
    fn walking_stance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.walking_stance)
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
        limits_array(py, &self.inner.joint_limits())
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
// Frame functions
// ---------------------------------------------------------------------------------------------

/// The names ``RobotModel.named`` knows: "argos" first, then the robots found in
/// ``ARGOS_ROBOT_PATH`` and ``assets/robots``.
#[pyfunction]
fn known_robots() -> Vec<String> {
    argos_kin::known_robots()
}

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
