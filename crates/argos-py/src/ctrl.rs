//! The native controllers (argos-ctrl): framework 1, `ToeTrajectoryController`; the stand
//! `JointPdStand`; framework 2, `ForceDistributionController`, and its QP on its own,
//! `ForceDistribution`; the convex MPC, `MpcController`. Their parameters are checked by
//! argos-ctrl (ControllerError); a parameter dict goes to serde through JSON.
//! [`NativeController`] hands any of them to a run in Rust (`Sim.run`).

use argos_ctrl::{
    Controller, ForceDistribution, ForceDistributionController, ForceDistributionParams,
    ForceQpParams, Gait, JointPdStand, MpcController, MpcParams, Telemetry,
    ToeTrajectoryController, ToeTrajectoryParams, WalkCommand,
};
use argos_kin::{NUM_JOINTS, check_finite};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::conversions::{
    Arr1, Arr2, arr1, array_n, bad_params, floats_n, json_to_py, leg_id, legs_vec3, number_or_n,
    params_json, rows_to_arr2, stance_flags,
};
use crate::errors::IntoPyResult;
use crate::kin::{PyRobotModel, model_or_argos};
use crate::sim::observation::{command_dict, observation_from_py};

/// Adds the controller classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyToeTrajectoryController>()?;
    m.add_class::<PyJointPdStand>()?;
    m.add_class::<PyForceDistributionController>()?;
    m.add_class::<PyMpcController>()?;
    m.add_class::<PyForceDistribution>()?;
    Ok(())
}

/// A native controller taken from Python for a run in Rust, borrowed mutably for the run.
pub(crate) enum NativeController<'py> {
    Toe(PyRefMut<'py, PyToeTrajectoryController>),
    Stand(PyRefMut<'py, PyJointPdStand>),
    ForceDistribution(PyRefMut<'py, PyForceDistributionController>),
    Mpc(PyRefMut<'py, PyMpcController>),
}

impl<'py> NativeController<'py> {
    /// `controller` if it is one of the native controllers (TypeError otherwise: a Python
    /// controller is stepped with `Sim.step`).
    pub(crate) fn of(controller: &Bound<'py, PyAny>) -> PyResult<Self> {
        if let Ok(c) = controller.cast::<PyToeTrajectoryController>() {
            Ok(NativeController::Toe(c.try_borrow_mut()?))
        } else if let Ok(c) = controller.cast::<PyJointPdStand>() {
            Ok(NativeController::Stand(c.try_borrow_mut()?))
        } else if let Ok(c) = controller.cast::<PyForceDistributionController>() {
            Ok(NativeController::ForceDistribution(c.try_borrow_mut()?))
        } else if let Ok(c) = controller.cast::<PyMpcController>() {
            Ok(NativeController::Mpc(c.try_borrow_mut()?))
        } else {
            Err(PyTypeError::new_err(format!(
                "Sim.run needs a native controller (ToeTrajectoryController, \
                 ForceDistributionController, MpcController or JointPdStand), got {}; step a Python \
                 controller with Sim.step",
                controller.get_type().name()?
            )))
        }
    }

    /// The Rust controller.
    pub(crate) fn as_controller(&mut self) -> &mut (dyn Controller + Send) {
        match self {
            NativeController::Toe(c) => &mut c.inner,
            NativeController::Stand(c) => &mut c.inner,
            NativeController::ForceDistribution(c) => &mut c.inner,
            NativeController::Mpc(c) => &mut c.inner,
        }
    }
}

/// Per-joint-of-a-leg values (abad, hip, knee): a number for all three or 3 numbers, `default`
/// for None; values are checked by the controller.
fn per_leg_joint(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    default: [f64; 3],
) -> PyResult<[f64; 3]> {
    obj.map_or(Ok(default), |o| number_or_n::<3>(o, what))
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
pub(crate) struct PyToeTrajectoryController {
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
        let model = model_or_argos(model)?;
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
/// ``q_des`` [rad], shape (12,), defaults to the standing posture of ``model`` (a
/// ``RobotModel``, default Argos: the thesis stance, ``thesis_stance()``); ``kp`` [N m/rad] and
/// ``kd`` [N m s/rad] default to Table 2-6 (1e6 and 1e4) for Argos, carried over to another
/// robot by similarity, and are a number for all joints or 3 numbers (abad, hip, knee) for every
/// leg. A wrong length raises
/// InvalidInputError; NaN, infinity or a negative gain raises ControllerError.
#[pyclass(module = "argos", name = "JointPdStand")]
pub(crate) struct PyJointPdStand {
    inner: JointPdStand,
}

#[pymethods]
impl PyJointPdStand {
    #[new]
    #[pyo3(
        signature = (q_des = None, kp = None, kd = None, model = None),
        text_signature = "(q_des=None, kp=1e6, kd=1e4, model=None)"
    )]
    fn new(
        q_des: Option<&Bound<'_, PyAny>>,
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        model: Option<PyRef<'_, PyRobotModel>>,
    ) -> PyResult<Self> {
        let defaults = JointPdStand::for_robot(&model_or_argos(model)?).py()?;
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
pub(crate) fn walk_command(vx: f64, vy: f64, yaw_rate: f64) -> PyResult<WalkCommand> {
    let c = WalkCommand { vx, vy, yaw_rate };
    c.validate().py()?;
    Ok(c)
}

/// A walk command as a dict: ``vx``, ``vy`` [m/s], ``yaw_rate`` [rad/s].
pub(crate) fn command_to_py<'py>(py: Python<'py>, c: &WalkCommand) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("vx", c.vx)?;
    d.set_item("vy", c.vy)?;
    d.set_item("yaw_rate", c.yaw_rate)?;
    Ok(d)
}

/// A controller's telemetry as the dict of `ForceDistributionController.telemetry`.
fn telemetry_dict<'py>(py: Python<'py>, t: &Telemetry) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", t.t)?;
    d.set_item("stride_phase", arr1(py, &t.stride_phase))?;
    d.set_item(
        "leg_mode",
        PyTuple::new(py, t.leg_mode.iter().map(|m| m.name()))?,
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
/// command that is not finite or beyond |vx|, |vy| <= 3 m/s, |yaw_rate| <= 3 rad/s.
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
pub(crate) struct PyForceDistributionController {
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
        let model = model_or_argos(model)?;
        let base = ForceDistributionParams::for_robot(&model).py()?;
        let params = match params_json(params)? {
            Some(v) => argos::walk::overlay(&base, v).map_err(bad_params)?,
            None => base,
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
    /// that is not finite or beyond 3.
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

/// The MPC walking controller: the convex MPC of Di Carlo et al. (thesis 5.2's future work)
/// on argos's Riccati QP, re-planned at 100 Hz, with framework 2's leg layer (footholds, swing,
/// contact handling, stance torques at the control rate), commanded by ``vx``, ``vy`` [m/s]
/// and ``yaw_rate`` [rad/s], walking ``gait``: "trot" (default), "pace", "bound", "pronk",
/// "walk" or "stand". ``params``: a dict of ``MpcParams`` fields over the robot's defaults
/// (``legs``: framework 2's parameters, ``mpc``: horizon, dt, update_period, weights, friction,
/// ``gait_changes``); ``model``: the robot (default Argos). Raises ControllerError for a bad
/// command, gait or parameter.
///
/// >>> ctrl = argos.MpcController(vx=1.0, gait="bound")
/// >>> sim = argos.Sim()
/// >>> sim.reset_standing(ctrl.initial_joint_angles())
/// >>> summary = sim.run(ctrl, 5.0)
/// >>> ctrl.plan["states"].shape  # (11, 12): the predicted CoM, velocity, angles, rates
#[pyclass(module = "argos", name = "MpcController")]
pub(crate) struct PyMpcController {
    inner: MpcController,
    params: MpcParams,
}

#[pymethods]
impl PyMpcController {
    #[new]
    #[pyo3(signature = (vx = 0.4, vy = 0.0, yaw_rate = 0.0, gait = "trot", params = None, model = None))]
    fn new(
        vx: f64,
        vy: f64,
        yaw_rate: f64,
        gait: &str,
        params: Option<&Bound<'_, PyAny>>,
        model: Option<PyRef<'_, PyRobotModel>>,
    ) -> PyResult<Self> {
        let model = model_or_argos(model)?;
        let base = MpcParams::for_robot(&model).py()?;
        let mut params = match params_json(params)? {
            Some(v) => argos::walk::overlay(&base, v).map_err(bad_params)?,
            None => base,
        };
        params.legs.gait = Gait::from_name(gait)
            .and_then(|g| g.schedule(params.legs.gait.period))
            .py()?;
        let command = WalkCommand { vx, vy, yaw_rate };
        Ok(PyMpcController {
            inner: MpcController::new(model, params.clone(), command).py()?,
            params,
        })
    }

    /// The joint command for time ``t`` [s] given the observation ``obs``, as
    /// ``ForceDistributionController.update``.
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

    /// Prepares for a run starting at the observation ``obs`` (``Sim.run`` calls it): restarts
    /// the gait and the gait changes, forgets the last plan.
    fn reset(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<()> {
        let obs = observation_from_py(obs)?;
        self.inner.reset(&obs).py()
    }

    /// Changes the command (takes effect at the next tick), as
    /// ``ForceDistributionController.set_command``.
    #[pyo3(signature = (vx, vy = 0.0, yaw_rate = 0.0))]
    fn set_command(&mut self, vx: f64, vy: f64, yaw_rate: f64) -> PyResult<()> {
        self.inner
            .set_command(WalkCommand { vx, vy, yaw_rate })
            .py()
    }

    /// Changes the gait while walking ("trot", "pace", "bound", "pronk", "walk", "stand"): it
    /// takes over at the next stride boundary. Raises ControllerError for an unknown name.
    fn set_gait(&mut self, gait: &str) -> PyResult<()> {
        let g = Gait::from_name(gait).py()?;
        self.inner.set_gait(g).py()
    }

    /// The current command as a dict: ``vx``, ``vy`` [m/s], ``yaw_rate`` [rad/s].
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        command_to_py(py, &self.inner.command())
    }

    /// The gait schedule now as a dict: ``period``, ``swing_duration`` [s], ``offsets`` (4,).
    #[getter]
    fn gait<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, serde_json::to_value(self.inner.gait()))
    }

    /// The joint angles of the nominal stance [rad], shape (12,), for starting a run.
    fn initial_joint_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.inner.initial_joint_angles())
    }

    /// The parameters it was built with, as a dict of ``MpcParams`` fields.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, serde_json::to_value(&self.params))
    }

    /// The last plan: ``states`` (N + 1, 12) (CoM position [m], velocity [m/s], roll, pitch,
    /// yaw [rad], angular velocity [rad/s], world frame) and ``forces`` (N, 4, 3) [N] on each
    /// foot at each step of the horizon, ``dt`` [s] the step.
    #[getter]
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mpc = self.inner.mpc();
        let n = mpc.params().horizon;
        let states: Vec<f64> = (0..=n)
            .flat_map(|k| mpc.predicted(k).iter().copied().collect::<Vec<_>>())
            .collect();
        let forces: Vec<[[f64; 3]; 4]> = (0..n)
            .map(|k| mpc.forces(k).map(|f| [f.x, f.y, f.z]))
            .collect();
        let d = PyDict::new(py);
        d.set_item(
            "states",
            numpy::PyArray1::from_vec(py, states).reshape([n + 1, 12])?,
        )?;
        let flat: Vec<f64> = forces.iter().flatten().flatten().copied().collect();
        let arr = numpy::PyArray1::from_vec(py, flat).reshape([n, 4, 3])?;
        d.set_item("forces", arr)?;
        d.set_item("dt", mpc.params().dt)?;
        Ok(d)
    }

    /// The MPC's last QP as an ``OcpQp`` with the MPC's tolerance and iteration limit (solve it
    /// again, or hand ``qp.stacked()`` to another QP solver).
    #[getter]
    fn qp(&self) -> PyResult<crate::ocp_qp::PyOcpQp> {
        let mpc = self.inner.mpc();
        let options = argos::to::ocp_qp::QpOptions {
            tol: mpc.params().tol,
            max_iter: mpc.params().max_iter,
            ..Default::default()
        };
        crate::ocp_qp::PyOcpQp::of(mpc.qp().clone(), options)
    }

    /// The recoverable faults survived, as ``ForceDistributionController.faults``
    /// (``qp_failures``: MPC solves that did not converge; the previous plan or the force QP
    /// took over).
    #[getter]
    fn faults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.inner.faults();
        let d = PyDict::new(py);
        d.set_item("ik", f.ik)?;
        d.set_item("contact_recoveries", f.contact_recoveries)?;
        d.set_item("qp_failures", f.qp_failures)?;
        Ok(d)
    }

    /// The internals of the last tick, as ``ForceDistributionController.telemetry``
    /// (``qp_forces``: the MPC's forces now, ``wrench``: their sum and moment about the CoM).
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = Controller::telemetry(&self.inner)
            .copied()
            .unwrap_or_default();
        telemetry_dict(py, &t)
    }

    /// The controller's name in recordings and run summaries: "mpc".
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn __repr__(&self) -> String {
        let c = self.inner.command();
        format!(
            "MpcController(vx={} m/s, vy={} m/s, yaw_rate={} rad/s)",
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
        let model = model_or_argos(model)?;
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
