//! `argos.Sim`: the simulator (argos-sim [`Sim`]) stepped from Python or run with a native
//! controller in Rust (`Sim.run`, [`scenario::run`] with the GIL released), recorded to MCAP
//! on request; its configuration `SimConfig` is in [`config`], the observation and command
//! dicts in [`observation`].

pub(crate) mod config;
pub(crate) mod observation;

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

use argos::record::Recorder;
use argos::scenario::{self, Flow, RunSummary};
use argos_kin::{NUM_JOINTS, check_finite};
use argos_sim::{RobotState, Sim, SimConfig};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conversions::{
    Arr1, arr1, array_n, euler_of, json_to_py, opt_q12, opt_vec3, positive_rate, quat_from_euler,
    quat_wxyz, rows_to_arr2,
};
use crate::ctrl::NativeController;
use crate::errors::{IntoPyResult, InvalidInputError, RecordError, record_to_py_err, stop_error};
use crate::kin::{PyRobotModel, model_or_argos};
use crate::runs::SignalCheck;
use config::PySimConfig;
use observation::{joint_command, observation_dict};

/// Adds `Sim` and `SimConfig`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimConfig>()?;
    m.add_class::<PySim>()?;
    Ok(())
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
/// world frame, rows FL, FR, RL, RR; ``contact`` (4,) bool; ``imu``: None or the trunk IMU's
/// sample of this control period, ``{"gyro": (3,) rad/s, "accel": (3,) m/s²}`` in the trunk
/// frame (the specific force: +g up at rest; docs/estimation.md). Sensor noise, if configured,
/// applies to observations only, not to ``state()`` and the other queries.
#[pyclass(module = "argos", name = "Sim")]
struct PySim {
    inner: Sim,
    recorder: Option<Recorder<BufWriter<File>>>,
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
        let model = model_or_argos(model)?;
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
        let cmd = joint_command(q_des, qd_des, kp, kd, tau_ff)?;
        let obs = self.inner.step(&cmd).py()?;
        if let Some(r) = self.recorder.as_mut() {
            r.record(&self.inner, &obs, &cmd).py()?;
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
        positive_rate("recording rate", rate_hz)?;
        self.recorder = Some(
            Recorder::create(
                &path,
                &self.inner,
                &self.inner.model().urdf.clone(),
                controller,
                rate_hz,
            )
            .py()?,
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
            r.finish(&summary).py()?;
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
        positive_rate("recording rate", rate_hz)?;
        let mut native = NativeController::of(controller)?;
        let ctrl = native.as_controller();
        if record.is_some() && self.recorder.is_some() {
            return Err(RecordError::new_err(
                "a recording is already running; call stop_recording() first or run without record",
            ));
        }
        let mut own = match &record {
            Some(path) => Some(
                Recorder::create(
                    path,
                    &self.inner,
                    &self.inner.model().urdf.clone(),
                    ctrl.name(),
                    rate_hz,
                )
                .py()?,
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
        let mut signals = SignalCheck::default();
        let controller_name = ctrl.name().to_string();
        let outcome = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                scenario::run(inner, ctrl, duration, |sim, obs, cmd, ctrl| {
                    let tel = ctrl.telemetry();
                    if let Some(r) = rec.as_mut()
                        && let Err(e) = r
                            .record(sim, obs, cmd)
                            .and_then(|_| tel.map_or(Ok(()), |t| r.record_controller(t)))
                    {
                        record_error = Some(e);
                        return Flow::Stop("recording failed".into());
                    }
                    signals.tick()
                })
            }))
        });
        let summary: RunSummary = match outcome {
            Ok(s) => s,
            Err(panic) => {
                // A bug below (a panic in the simulator or a controller): still leave a
                // complete file saying so, then let PyO3 raise it as a PanicException.
                if let Some(r) = own {
                    finish_after_panic(r, &controller_name, signals.ticks(), &*panic);
                }
                std::panic::resume_unwind(panic)
            }
        };
        if own.is_none() && recorder.is_some() {
            *recorded_steps += summary.steps;
        }
        let finished = own.map_or(Ok(()), |r| r.finish(&summary));
        let summary_py = json_to_py(py, serde_json::to_value(&summary))?;
        let err = if let Some(e) = signals.raised {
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

/// Finishes the file of a run that panicked with a summary saying so (`steps`: the control
/// periods it got through).
fn finish_after_panic(
    recorder: Recorder<BufWriter<File>>,
    controller: &str,
    steps: u64,
    panic: &(dyn std::any::Any + Send),
) {
    let message = panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("panic");
    let _ = recorder.finish(&serde_json::json!({
        "controller": controller,
        "steps": steps,
        "stop": {"kind": "simulator_failed", "message": format!("panic: {message}")},
    }));
}
