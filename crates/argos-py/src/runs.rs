//! Walking runs and run files: `walk` (the CLI's `argos walk`: a thesis framework on a terrain
//! with pushes, its arrays collected in memory while it runs and recorded to MCAP on request),
//! `read_run` (an MCAP run file as NumPy arrays), `report` (`argos report` of a run file), and
//! [`SignalCheck`], Ctrl-C for every run that releases the GIL.

use std::path::{Path, PathBuf};

use argos::cli::CliError;
use argos::record::RunData;
use argos::scenario::Flow;
use argos::walk::{TerrainKind, WalkController, WalkResult, WalkSetup};
use argos_ctrl::{
    BaseEstimate, CtrlError, EstimatorParams, ForceDistributionParams, Gait, GaitChange, LegMode,
    Telemetry, ToeTrajectoryParams, WalkCommand,
};
use argos_kin::{
    JointCommand, JointTarget, KinError, NUM_JOINTS, NUM_LEGS, Observation, RobotModel,
    check_finite,
};
use argos_sim::Sim;
use numpy::IntoPyArray;
use numpy::ndarray::{Array2, Array3};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conversions::{array_n, bad_params, json_to_py, params_json, positive_rate, quat_wxyz};
use crate::ctrl::{command_to_py, walk_command};
use crate::errors::{
    IntoPyResult, InvalidInputError, cli_to_py_err, ctrl_to_py_err, report_to_py_err, stop_error,
    to_py_err,
};
use crate::kin::PyRobotModel;
use crate::sim::config::PySimConfig;

/// Adds `walk`, `read_run` and `report`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(walk, m)?)?;
    m.add_function(wrap_pyfunction!(read_run, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    Ok(())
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
///
/// The state estimate the controller ran on, one row per recorded period of a run on the
/// estimate (K = 0 rows otherwise; the ``base_*`` arrays are always the truth):
/// ``estimate_t`` (K,) [s], the control tick's time; ``estimate_position``,
/// ``estimate_euler`` [rad], ``estimate_linear_velocity`` [m/s] and their standard deviations
/// ``estimate_position_sd``, ``estimate_velocity_sd`` (K, 3).
#[pyfunction]
fn read_run<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let run = argos::record::read_run(&path).py()?;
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
    json_to_py(py, serde_json::to_value(&rep))
}

/// `RunData` as the dict of `read_run`.
fn run_dict<'py>(py: Python<'py>, run: &RunData) -> PyResult<Bound<'py, PyDict>> {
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
        Array3::from_shape_fn((n, NUM_LEGS, 3), |(i, l, j)| rows[i][l][j])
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
        Array3::from_shape_fn((m, NUM_LEGS, 3), |(i, l, j)| rows[i][l][j])
    };
    d.set_item("qp_forces", c43(&run.qp_forces).into_pyarray(py))?;
    d.set_item("footholds", c43(&run.footholds).into_pyarray(py))?;
    d.set_item("qp_solve_time", run.qp_solve_time.clone().into_pyarray(py))?;
    // The state estimate the controller ran on (zero rows for a run on the truth).
    let k = run.estimate_t.len();
    d.set_item("estimate_t", run.estimate_t.clone().into_pyarray(py))?;
    let e3 = |rows: &Vec<[f64; 3]>| Array2::from_shape_fn((k, 3), |(i, j)| rows[i][j]);
    for (key, v) in [
        ("estimate_position", &run.estimate_position),
        ("estimate_euler", &run.estimate_euler),
        ("estimate_linear_velocity", &run.estimate_linear_velocity),
        ("estimate_position_sd", &run.estimate_position_sd),
        ("estimate_velocity_sd", &run.estimate_velocity_sd),
    ] {
        d.set_item(key, e3(v).into_pyarray(py))?;
    }
    d.set_item("config_toml", run.config_toml.clone())?;
    match &run.summary {
        Some(v) => d.set_item("summary", json_to_py(py, Ok(v.clone()))?)?,
        None => d.set_item("summary", py.None())?,
    }
    Ok(d)
}

/// Walks Argos in the simulator with a thesis framework, as the CLI's ``argos walk`` does
/// (the steps of ``argos::walk::walk``, entirely in Rust with the GIL released), and returns the
/// run as NumPy arrays, collected while it runs.
///
/// ``controller``: "vmc" (alias "force_distribution"; framework 2 of 4.3, optimal force
/// distribution, commanded by ``vx``, ``vy`` [m/s] and ``yaw_rate`` [rad/s]), "mpc" (the
/// convex MPC of Di Carlo et al. on argos's Riccati QP with framework 2's leg layer, the same
/// command; ``gait``: "trot" (default), "pace", "bound", "pronk", "walk" or "stand";
/// ``gaits``: changes while walking, "trot:0,bound:5" or ``[("bound", 5.0), …]``, each at the
/// first stride boundary after its time) or "toe" (framework 1 of 4.2, toe trajectories at its
/// fixed stride; the command is checked but not used). ``duration``: simulated time [s]. ``terrain``: "flat"; "ramp" (level to x = 1 m, then
/// a 5 m ramp of ``angle_deg`` [deg], negative downhill); "hill" (up a 3 m ramp of
/// ``angle_deg`` from x = 1 m, then down again); "step" (a step of ``step_height`` [m] at
/// x = 1.5 m, negative down). ``pushes``: a sequence of ``(fx, fy, start, duration)`` [N, N, s,
/// s], world-frame forces on the trunk. ``params``: a dict of the controller's parameters (the
/// keys of ``ForceDistributionController.params``, or of ``ToeTrajectoryParams``: those of
/// ``ToeTrajectoryController.params``); missing keys keep the defaults. ``sim_config``: a
/// ``SimConfig`` instead of the default ground (vmc: that of 2.5.2; toe: that of 4.2.3, damping
/// 1e3 N s/m); a ``terrain`` other than "flat" and the ``pushes`` are applied on top.
/// ``record``: an MCAP file to record the run to as well (open it in Foxglove; ``read_run``
/// reads back the arrays returned). ``record_rate`` [Hz]: rows per simulated second.
/// ``robot``: the robot, a name (``known_robots()``) or a ``RobotModel`` (default Argos); for
/// another robot framework 2's parameters and the simulator's substeps are carried over from
/// Argos's (``ForceDistributionParams::for_robot``, docs/robots.md), ``params`` on top.
/// ``estimator``: True to run the controller on the state estimate from the IMU, the joint
/// encoders and the contact switches instead of the simulator's true base state, or a dict of
/// the estimator's parameters over its defaults (docs/estimation.md); the returned robot
/// arrays stay the truth.
///
/// Returns the dict of ``read_run`` (robot arrays of N rows; the controller's internals
/// ``controller_t``, ``stride_phase``, ``leg_mode`` (0 swing, 1 stance, 2 recovery),
/// ``desired_com``, ``com``, ``wrench``, ``qp_forces``, ``footholds``, ``qp_solve_time``, with
/// no rows for "toe") with ``summary``: the run summary (the keys of ``Sim.run``'s, among them
/// ``steady_mean_base_velocity``, ``steady_mean_yaw_rate`` [rad/s], ``fell`` and ``qp``:
/// ``{solves, failures, median_us, p99_us, max_iterations}``, None for "toe"); ``faults``:
/// ``{ik, contact_recoveries, qp_failures}``; ``command``: ``{vx, vy, yaw_rate}``; with an
/// estimator, ``estimator_faults``: ``{imu_rejected, imu_missing, covariance_repairs, slips,
/// update_failures}``.
///
/// Raises InvalidInputError for an unknown controller or terrain, NaN or infinity in the
/// terrain or the pushes, a negative push time or a non-positive ``record_rate``;
/// ControllerError for a bad command (not finite, |vx|, |vy| > 3 m/s, |yaw_rate| > 3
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
        record_rate = 250.0,
        robot = None,
        estimator = None,
        gait = None,
        gaits = None
    ),
    text_signature = "(controller=\"vmc\", vx=0.4, vy=0.0, yaw_rate=0.0, duration=10.0, \
                      terrain=\"flat\", angle_deg=10.0, step_height=-0.03, pushes=None, \
                      params=None, sim_config=None, record=None, record_rate=250.0, robot=None, \
                      estimator=None, gait=None, gaits=None)"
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
    robot: Option<&Bound<'py, PyAny>>,
    estimator: Option<&Bound<'py, PyAny>>,
    gait: Option<&str>,
    gaits: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = robot_arg(robot)?;
    let command = walk_command(vx, vy, yaw_rate)?;
    let mut setup = walk_setup(&model, controller, command, duration, params)?;
    with_gaits(&mut setup, gait, gaits)?;
    if let Some(c) = sim_config {
        setup.sim = c.inner.clone();
    }
    if let Some(kind) = terrain_kind(terrain, angle_deg, step_height)? {
        setup = setup.on(kind);
    }
    setup = with_pushes(setup, pushes)?;
    if let Some(params) = estimator_arg(estimator)? {
        setup = setup.estimated(params);
    }
    positive_rate("recording rate", record_rate)?;
    let mut signals = SignalCheck::default();
    let result =
        py.detach(|| walk_collecting(&model, &setup, record.as_deref(), record_rate, &mut signals));
    let (result, run) = result.map_err(cli_to_py_err)?;
    let summary_py = json_to_py(py, serde_json::to_value(&result.summary))?;
    let err = match signals.raised {
        Some(e) => Some(e),
        None => stop_error(&result.summary, result.summary.simulated_time),
    };
    if let Some(e) = err {
        e.value(py).setattr("summary", summary_py)?;
        return Err(e);
    }
    let d = run_dict(py, &run)?;
    d.set_item("summary", summary_py)?;
    let f = PyDict::new(py);
    f.set_item("ik", result.faults.ik)?;
    f.set_item("contact_recoveries", result.faults.contact_recoveries)?;
    f.set_item("qp_failures", result.faults.qp_failures)?;
    d.set_item("faults", f)?;
    if let Some(e) = &result.estimator {
        d.set_item("estimator_faults", json_to_py(py, serde_json::to_value(e))?)?;
    }
    d.set_item("command", command_to_py(py, &result.command)?)?;
    Ok(d)
}

/// The estimator of an `estimator=` argument: None or False for none, True for the defaults, a
/// dict of `EstimatorParams` fields over the defaults.
fn estimator_arg(estimator: Option<&Bound<'_, PyAny>>) -> PyResult<Option<EstimatorParams>> {
    let Some(e) = estimator.filter(|e| !e.is_none()) else {
        return Ok(None);
    };
    if let Ok(on) = e.extract::<bool>() {
        return Ok(on.then(EstimatorParams::default));
    }
    let over = params_json(Some(e))?.unwrap_or(serde_json::Value::Null);
    argos::walk::overlay(&EstimatorParams::default(), over)
        .map(Some)
        .map_err(bad_params)
}

/// The robot of a `robot=` argument: None for Argos, a name (``known_robots()``) or a
/// ``RobotModel``.
pub(crate) fn robot_arg(robot: Option<&Bound<'_, PyAny>>) -> PyResult<RobotModel> {
    match robot {
        None => RobotModel::argos().py(),
        Some(r) if r.is_none() => RobotModel::argos().py(),
        Some(r) => {
            if let Ok(m) = r.cast::<PyRobotModel>() {
                return Ok(m.borrow().inner.clone());
            }
            let name: String = r.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(
                    "robot must be a name (argos.known_robots()) or an argos.RobotModel",
                )
            })?;
            RobotModel::named(&name).py()
        }
    }
}

/// The walk of `controller` ("vmc", alias "force_distribution" or "force-distribution", or
/// "toe", alias "toe_trajectory") for `model` with its defaults (framework 2:
/// `ForceDistributionParams::for_robot`) and the parameters `params` on top.
fn walk_setup(
    model: &RobotModel,
    controller: &str,
    command: WalkCommand,
    duration: f64,
    params: Option<&Bound<'_, PyAny>>,
) -> PyResult<WalkSetup> {
    let params = params_json(params)?;
    let setup = match controller {
        "vmc" | "force_distribution" | "force-distribution" => {
            let base = ForceDistributionParams::for_robot(model).map_err(ctrl_to_py_err)?;
            let mut s = WalkSetup::force_distribution(command, duration);
            s.controller = WalkController::ForceDistribution(match params {
                Some(v) => argos::walk::overlay(&base, v).map_err(bad_params)?,
                None => base,
            });
            s
        }
        "mpc" => {
            let mut s = WalkSetup::mpc_for(model, command, duration).map_err(cli_to_py_err)?;
            if let (Some(v), WalkController::Mpc(base)) = (params, &mut s.controller) {
                *base = argos::walk::overlay(&*base, v).map_err(bad_params)?;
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
                expected: "vmc (alias force_distribution), mpc, toe",
            }));
        }
    };
    Ok(setup)
}

/// The MPC's gait (`gait`) and gait changes (`gaits`: "trot:0,bound:5" or a sequence of
/// (name, time) pairs) on `setup`; an error for another controller.
fn with_gaits(
    setup: &mut WalkSetup,
    gait: Option<&str>,
    gaits: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let gaits = gaits.filter(|g| !g.is_none());
    if gait.is_none() && gaits.is_none() {
        return Ok(());
    }
    let WalkController::Mpc(p) = &mut setup.controller else {
        return Err(ctrl_to_py_err(CtrlError::Parameter(
            "gait and gaits choose the MPC's gaits (controller=\"mpc\")".into(),
        )));
    };
    if let Some(name) = gait {
        p.legs.gait = Gait::from_name(name)
            .and_then(|g| g.schedule(p.legs.gait.period))
            .map_err(ctrl_to_py_err)?;
    }
    if let Some(g) = gaits {
        let text = match g.extract::<String>() {
            Ok(t) => t,
            Err(_) => {
                let pairs: Vec<(String, f64)> = g.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(
                        "gaits must be \"gait:time,…\" or a sequence of (gait, time) pairs",
                    )
                })?;
                pairs
                    .iter()
                    .map(|(n, t)| format!("{n}:{t}"))
                    .collect::<Vec<_>>()
                    .join(",")
            }
        };
        p.gait_changes = GaitChange::parse_list(&text).map_err(ctrl_to_py_err)?;
    }
    Ok(())
}

/// The terrain named `terrain` (None for "flat": the ground of the setup's configuration).
fn terrain_kind(terrain: &str, angle_deg: f64, step_height: f64) -> PyResult<Option<TerrainKind>> {
    let angle = angle_deg.to_radians();
    check_finite("terrain", &[angle, step_height]).py()?;
    match terrain {
        "flat" => Ok(None),
        "ramp" => Ok(Some(TerrainKind::Ramp { angle })),
        "hill" => Ok(Some(TerrainKind::Hill { angle })),
        "step" => Ok(Some(TerrainKind::Step {
            height: step_height,
        })),
        other => Err(to_py_err(KinError::UnknownName {
            kind: "terrain",
            name: other.to_string(),
            expected: "flat, ramp, hill, step",
        })),
    }
}

/// `setup` with the pushes `(fx, fy, start, duration)` [N, N, s, s] of `pushes` (None: none).
fn with_pushes(mut setup: WalkSetup, pushes: Option<&Bound<'_, PyAny>>) -> PyResult<WalkSetup> {
    let Some(pushes) = pushes.filter(|p| !p.is_none()) else {
        return Ok(setup);
    };
    let list: Vec<Bound<'_, PyAny>> = pushes.extract().map_err(|e| {
        PyTypeError::new_err(format!(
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
    Ok(setup)
}

/// [`argos::walk::walk_observed`] recording to `out` if given, with the arrays of `read_run`
/// collected in memory as the run goes.
fn walk_collecting(
    model: &RobotModel,
    setup: &WalkSetup,
    out: Option<&Path>,
    rate_hz: f64,
    signals: &mut SignalCheck,
) -> Result<(WalkResult, RunData), CliError> {
    let mut arrays: Option<RunArrays> = None;
    let result = argos::walk::walk_observed(
        model,
        setup,
        &model.urdf,
        out,
        rate_hz,
        |sim, obs, cmd, ctrl| {
            arrays
                .get_or_insert_with(|| RunArrays::new(sim, rate_hz))
                .record(sim, obs, cmd, ctrl.telemetry(), ctrl.estimate());
            signals.tick()
        },
    )?;
    let run = arrays.map_or_else(
        || RunData {
            config_toml: setup.sim.to_toml_string(),
            ..Default::default()
        },
        |a| a.run,
    );
    Ok((result, run))
}

/// The arrays of `read_run`, collected while a run goes: a row every k-th control period,
/// starting with the first, k = round(1 / (rate · control period)) and at least 1, with the
/// values a [`Recorder`] at that rate writes (controller rows for controllers that report
/// telemetry), so the rows are those `read_run` reads back from its file.
struct RunArrays {
    every: u64,
    ticks: u64,
    run: RunData,
}

impl RunArrays {
    fn new(sim: &Sim, rate_hz: f64) -> Self {
        RunArrays {
            every: (1.0 / (rate_hz * sim.config().control_period))
                .round()
                .max(1.0) as u64,
            ticks: 0,
            run: RunData {
                config_toml: sim.config().to_toml_string(),
                ..Default::default()
            },
        }
    }

    /// One control period: `obs` after the step under `cmd`, the controller's `tel` and
    /// `estimate` of it.
    fn record(
        &mut self,
        sim: &Sim,
        obs: &Observation,
        cmd: &JointCommand,
        tel: Option<&Telemetry>,
        estimate: Option<&BaseEstimate>,
    ) {
        let write = self.ticks.is_multiple_of(self.every);
        self.ticks += 1;
        if !write {
            return;
        }
        let r = &mut self.run;
        r.t.push(obs.t);
        r.q.push(obs.q);
        r.qd.push(obs.qd);
        r.tau.push(obs.tau);
        let command = |f: fn(&JointTarget) -> f64| std::array::from_fn(|j| f(&cmd.joints[j]));
        r.q_des.push(command(|j| j.q_des));
        r.qd_des.push(command(|j| j.qd_des));
        r.kp.push(command(|j| j.kp));
        r.kd.push(command(|j| j.kd));
        r.tau_ff.push(command(|j| j.tau_ff));
        r.base_position.push(obs.base_position.into());
        r.base_orientation.push(quat_wxyz(&obs.base_orientation));
        r.base_euler.push(obs.base_euler().into());
        r.base_linear_velocity.push(obs.base_linear_velocity.into());
        r.base_angular_velocity
            .push(obs.base_angular_velocity.into());
        r.foot_forces.push(obs.foot_forces.map(Into::into));
        r.contact.push(obs.contact);
        r.foot_positions.push(sim.foot_positions().map(Into::into));
        if let Some(t) = tel {
            r.controller_t.push(t.t);
            r.stride_phase.push(t.stride_phase);
            r.leg_mode.push(t.leg_mode.map(leg_mode_code));
            r.desired_com.push(t.desired_com.into());
            r.com.push(t.com.into());
            r.wrench.push(t.wrench);
            r.qp_forces.push(t.qp_forces.map(Into::into));
            r.footholds.push(t.footholds.map(Into::into));
            r.qp_solve_time
                .push(t.qp.map_or(f64::NAN, |q| q.solve_time));
            r.desired_euler.push(t.desired_euler.into());
            r.desired_velocity.push(t.desired_velocity.into());
        }
        if let Some(e) = estimate {
            r.estimate_t.push(e.t);
            r.estimate_position.push(e.position.into());
            let m = e.orientation.to_rotation_matrix();
            r.estimate_euler
                .push(argos::kin::frames::euler_from_rotation(m.matrix()).into());
            r.estimate_linear_velocity.push(e.linear_velocity.into());
            r.estimate_position_sd.push(e.position_sd.into());
            r.estimate_velocity_sd.push(e.velocity_sd.into());
        }
    }
}

/// A leg mode as its code in the arrays of `read_run` ([`RunData::leg_mode`]).
fn leg_mode_code(m: LegMode) -> u8 {
    match m {
        LegMode::Swing => 0,
        LegMode::Stance => 1,
        LegMode::Recovery => 2,
    }
}

/// Ctrl-C during a run that released the GIL: Python's signal handlers run only with the GIL,
/// so the run takes it every 250 control periods (0.25 s simulated at 1 ms, a few ms of wall
/// time) to run them; an exception one raises (KeyboardInterrupt) stops the run and is kept.
#[derive(Default)]
pub(crate) struct SignalCheck {
    ticks: u64,
    /// The exception a signal handler raised.
    pub(crate) raised: Option<PyErr>,
}

impl SignalCheck {
    /// One control period of the run.
    pub(crate) fn tick(&mut self) -> Flow {
        self.ticks += 1;
        if self.ticks.is_multiple_of(250)
            && let Err(e) = Python::attach(|py| py.check_signals())
        {
            self.raised = Some(e);
            return Flow::Stop("interrupted".into());
        }
        Flow::Continue
    }

    /// Control periods so far.
    pub(crate) fn ticks(&self) -> u64 {
        self.ticks
    }
}
