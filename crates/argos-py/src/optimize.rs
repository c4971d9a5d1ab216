//! `argos.optimize`: the phase-based trajectory optimisation of the Argos trot (thesis 4.4,
//! Appendix F), [`argos::to::trot`], built and solved in Rust with the GIL released; the solved
//! plan as `argos.TrotPlan` (NumPy arrays at the collocation points, the interpolants of
//! [`Plan`] as evaluators, the solver's statistics).
//!
//! Only conversions happen here. The setup's own check ([`TrotSetup::validate`]: NaN or
//! infinite numbers, h ≤ 0, an empty schedule, a phase of zero segments) raises `ValueError`
//! with its message; so do the arguments the binding reads itself (a negative count, an unknown
//! terrain, a non-positive `tol`, times that are NaN). A solve that ends without an optimal
//! point raises `argos.OptimizeError` with the Rust error's message.

use argos::to::IpmOptions;
use argos::to::trot::{
    ContactSchedule, LEG_NAMES, LEGS, Plan, PlanSample, Terrain, TrotError, TrotSetup, TrotSolution,
};
use numpy::ndarray::{Array1, Array2, Array3, ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::conversions::json_to_py;
use crate::errors::ArgosError;

create_exception!(
    argos,
    OptimizeError,
    ArgosError,
    "argos.optimize did not find an optimal plan: the interior point stopped without converging (the iteration limit, a failed line search or restoration, a singular KKT system) or could not start. The message names the solver's status, the iterations and the constraint groups violated at the last iterate; the exception carries ``status`` (str), ``iterations`` (int) and, where the solver ran, ``plan``: the last iterate as a dict of arrays (``t``, ``states``, ``feet``, ``forces``, ``contact``), for inspection."
);

/// Largest number of instants `TrotPlan.samples` produces.
const MAX_SAMPLES: usize = 10_000_000;

fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A count argument ≥ 0 (`ValueError` if negative).
fn count(value: i64, what: &str) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| {
        value_error(format!(
            "{what} must be a non-negative integer, got {value}"
        ))
    })
}

/// A float entry `key` of the terrain dict.
fn terrain_float(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    let Some(v) = d.get_item(key)? else {
        return Err(value_error(format!(
            "terrain of kind \"step\" needs the key {key:?} (keys: kind, x, height, width)"
        )));
    };
    let x: f64 = v.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "terrain[{key:?}] must be a number, got {}",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    if !x.is_finite() {
        return Err(value_error(format!(
            "terrain[{key:?}] must be finite, got {x}"
        )));
    }
    Ok(x)
}

/// None, "flat", {"kind": "flat"} or {"kind": "step", "x", "height", "width"}.
fn terrain_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Terrain> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Terrain::Flat);
    };
    if let Ok(s) = obj.cast::<PyString>() {
        return match s.to_str()? {
            "flat" => Ok(Terrain::Flat),
            other => Err(value_error(format!(
                "unknown terrain {other:?}; expected None, \"flat\", {{\"kind\": \"flat\"}} or \
                 {{\"kind\": \"step\", \"x\": ..., \"height\": ..., \"width\": ...}}"
            ))),
        };
    }
    let d = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "terrain must be None, \"flat\" or a dict, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    let kind: String = match d.get_item("kind")? {
        Some(k) => k
            .extract()
            .map_err(|_| PyTypeError::new_err("terrain[\"kind\"] must be a str"))?,
        None => {
            return Err(value_error(
                "the terrain dict needs a \"kind\" (\"flat\" or \"step\")",
            ));
        }
    };
    let allowed: &[&str] = match kind.as_str() {
        "flat" => &["kind"],
        "step" => &["kind", "x", "height", "width"],
        other => {
            return Err(value_error(format!(
                "unknown terrain kind {other:?}; expected \"flat\" or \"step\""
            )));
        }
    };
    for k in d.keys() {
        let k: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("terrain keys must be str"))?;
        if !allowed.contains(&k.as_str()) {
            return Err(value_error(format!(
                "unknown key {k:?} in a terrain of kind {kind:?}; its keys: {}",
                allowed.join(", ")
            )));
        }
    }
    if kind == "flat" {
        return Ok(Terrain::Flat);
    }
    let width = terrain_float(d, "width")?;
    if width <= 0.0 {
        return Err(value_error(format!(
            "terrain[\"width\"] (the step's smoothing length) must be positive, got {width}"
        )));
    }
    Ok(Terrain::Step {
        x: terrain_float(d, "x")?,
        height: terrain_float(d, "height")?,
        width,
    })
}

/// The status as its snake-case name (serde's tag).
fn status_name(status: &argos::to::Status) -> String {
    status.name().to_string()
}

fn leg_of(leg: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(s) = leg.cast::<PyString>() {
        let s = s.to_str()?;
        return LEG_NAMES
            .iter()
            .position(|n| n.eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                value_error(format!(
                    "unknown leg {s:?}; expected one of FL, FR, RL, RR or an index 0-3"
                ))
            });
    }
    let i: i64 = leg.extract().map_err(|_| {
        PyTypeError::new_err("leg must be a name (\"FL\", \"FR\", \"RL\", \"RR\") or an index 0-3")
    })?;
    if (0..LEGS as i64).contains(&i) {
        Ok(i as usize)
    } else {
        Err(value_error(format!(
            "leg index must be 0-3 (FL, FR, RL, RR), got {i}"
        )))
    }
}

/// Times: a number (`None` shape) or an array-like of any shape (its shape).
fn times(t: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Option<Vec<usize>>)> {
    let py = t.py();
    let is_array = t.cast::<PyUntypedArray>().is_ok_and(|a| a.ndim() > 0);
    let (v, shape) = if !is_array && let Ok(x) = t.extract::<f64>() {
        (vec![x], None)
    } else {
        let a = py
            .import("numpy")?
            .call_method1("ascontiguousarray", (t, "float64"))
            .map_err(|e| {
                PyTypeError::new_err(format!("t must be a number or an array of numbers: {e}"))
            })?;
        let a = a.cast::<PyArrayDyn<f64>>().map_err(PyErr::from)?;
        let ro = a
            .try_readonly()
            .map_err(|e| PyTypeError::new_err(format!("t cannot be read: {e}")))?;
        let shape = ro.shape().to_vec();
        let v = ro
            .as_slice()
            .map_err(|e| PyTypeError::new_err(format!("t cannot be read: {e}")))?
            .to_vec();
        (v, Some(shape))
    };
    if let Some(x) = v.iter().find(|x| x.is_nan()) {
        return Err(value_error(format!("times must not be NaN, got {x}")));
    }
    Ok((v, shape))
}

/// `f` at every time, as an array of shape `shape + inner` (`inner` alone for a number).
fn evaluate<'py, const K: usize>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    inner: &[usize],
    f: impl Fn(f64) -> [f64; K],
) -> PyResult<Bound<'py, PyAny>> {
    let (ts, shape) = times(t)?;
    let flat: Vec<f64> = ts.iter().flat_map(|&t| f(t)).collect();
    let mut dims = shape.unwrap_or_default();
    dims.extend_from_slice(inner);
    let a = ArrayD::from_shape_vec(IxDyn(&dims), flat).expect("K values per time");
    Ok(a.into_pyarray(py).into_any())
}

/// The times of the plan's points on its own grid (free phase durations: unequal segments).
fn point_times(plan: &Plan) -> Vec<f64> {
    (0..plan.states.len()).map(|p| plan.point_time(p)).collect()
}

fn contact_at(plan: &Plan, ts: &[f64]) -> Array2<bool> {
    Array2::from_shape_fn((ts.len(), LEGS), |(i, leg)| plan.in_contact(leg, ts[i]))
}

fn rows12(rows: &[[f64; 12]]) -> Array2<f64> {
    Array2::from_shape_fn((rows.len(), 12), |(i, j)| rows[i][j])
}

fn legs3(rows: &[[[f64; 3]; LEGS]]) -> Array3<f64> {
    Array3::from_shape_fn((rows.len(), LEGS, 3), |(i, l, j)| rows[i][l][j])
}

/// The arrays of a plan at its collocation points: t, states, feet, forces, contact.
fn plan_dict<'py>(py: Python<'py>, plan: &Plan) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let ts = point_times(plan);
    d.set_item("t", Array1::from(ts.clone()).into_pyarray(py))?;
    d.set_item("states", rows12(&plan.states).into_pyarray(py))?;
    d.set_item("feet", legs3(&plan.feet).into_pyarray(py))?;
    d.set_item("forces", legs3(&plan.forces).into_pyarray(py))?;
    d.set_item("contact", contact_at(plan, &ts).into_pyarray(py))?;
    Ok(d)
}

/// A trajectory-optimisation error as the Python exception `argos.optimize` raises.
pub(crate) fn trot_to_py_err(e: TrotError) -> PyErr {
    Python::attach(|py| solve_error(py, e))
}

fn solve_error(py: Python<'_>, e: TrotError) -> PyErr {
    let msg = e.to_string();
    match e {
        TrotError::InvalidSetup(_) => value_error(msg),
        TrotError::Solver(_) => OptimizeError::new_err(msg),
        TrotError::NotConverged {
            status,
            iterations,
            plan,
            ..
        } => {
            let err = OptimizeError::new_err(msg);
            let value = err.value(py);
            let _ = value.setattr("status", status_name(&status));
            let _ = value.setattr("iterations", iterations);
            if let Ok(d) = plan_dict(py, &plan) {
                let _ = value.setattr("plan", d);
            }
            err
        }
    }
}

/// The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F), solved by argos's
/// interior point in Rust (``argos::to::trot``, the GIL released): single-rigid-body dynamics
/// by Hermite-Simpson collocation on segments of ``h`` [s], the feet parameterised by phase
/// (one constant position per stance on the terrain, the swing points as variables), the foot
/// box of Table 4-6, the friction pyramid, Appendix F's bounds, objective (4-50) and initial
/// guess. Axes are argos's (x forward, y left, z up); the state is [r, rdot, theta, omega]
/// (12): position, velocity, Euler ZYX [roll, pitch, yaw], world angular velocity.
///
/// ``vx``: the target mean forward velocity [m/s] (the reference x(t) = vx t and the initial
/// velocity). ``robot``: None for Appendix F's numbers (mass, inertia, nominal feet and height,
/// as the thesis), or a ``RobotModel`` or a robot's name (``known_robots()``) for its numbers plus the swing shaping (8 cm
/// apex) and tangential-force weight that a plan meant to be tracked needs (``argos optimize``
/// without ``--thesis``; see docs/trajectory_optimization.md). ``final_x_min``: a hard lower
/// bound on the final CoM x [m] (Appendix F's x reference is only a cost). ``phase_bounds``:
/// ``(min_factor, max_factor)`` for free phase durations (thesis ref. [63]): each phase of the
/// gait (a run of segments with one contact set) lasts between these factors of its nominal
/// duration, 0 < min_factor <= 1 <= max_factor, the horizon fixed; ``t`` and the evaluators
/// then follow the plan's unequal segments, ``phase_durations`` lists them. ``steps``: gait cycles of the trot, each ``2 swing_segments + 2
/// double_support_segments`` segments (Appendix F: 4 of 2 + 1, h = 0.3 s: 24 segments, 7.2 s);
/// ``h`` [s] defaults to 0.3 for Argos and to 0.3 s × sqrt(leg length ratio) for another ``robot``.
/// ``rotate_foot_box``: the foot box in the body frame with the body rotation, as (4-60) writes
/// it (False: without it, as Appendix F). ``force_continuity``: C1 continuity of the force
/// between the quadratic pieces of a stance (4.4.13). ``terrain``: None or "flat", or
/// ``{"kind": "step", "x": x_step, "height": height, "width": width}`` [m], a step smoothed by a
/// logistic of length ``width``. ``tol``, ``max_iter``, ``verbose``: the interior point's
/// tolerance, iteration limit and per-iteration log (stderr); ``barrier``: its barrier strategy,
/// "monotone" (IPOPT's default) or "adaptive" (IPOPT's ``mu_strategy adaptive``; on the trot
/// 19 iterations instead of 25, each with one more, coarse, linear solve; 168 on the 5 cm
/// step). ``bound_mult_init``: the cold start's bound multipliers, "constant" (1, IPOPT's
/// default) or "mu-based" (mu_init over each bound's gap, IPOPT's ``bound_mult_init_method``;
/// on the flat trot 17-19 iterations instead of 23-25, as IPOPT with it; 113 instead of 55 with
/// free phase durations).
///
/// Returns the ``TrotPlan``. Raises ValueError for an invalid setup (NaN or infinite ``vx``,
/// ``h`` <= 0, ``steps`` = 0, a swing of zero segments, a negative count, an unknown or invalid
/// terrain, ``tol`` <= 0, an unknown ``barrier`` or ``bound_mult_init``) and OptimizeError when the solver stops without an optimal point.
///
/// >>> plan = argos.optimize(0.4)
/// >>> plan.objective, plan.iterations, plan.mean_vx  # 799.28, 41, 0.3878
/// >>> plan.state(1.5)[3]  # planned v_x at t = 1.5 s
#[pyfunction]
#[pyo3(signature = (
    vx = 0.4,
    *,
    steps = 4,
    h = None,
    swing_segments = 2,
    double_support_segments = 1,
    rotate_foot_box = false,
    force_continuity = false,
    terrain = None,
    robot = None,
    final_x_min = None,
    phase_bounds = None,
    tol = 1e-8,
    max_iter = 3000,
    verbose = false,
    barrier = "monotone",
    bound_mult_init = "constant"
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn optimize(
    py: Python<'_>,
    vx: f64,
    steps: i64,
    h: Option<f64>,
    swing_segments: i64,
    double_support_segments: i64,
    rotate_foot_box: bool,
    force_continuity: bool,
    terrain: Option<Bound<'_, PyAny>>,
    robot: Option<Bound<'_, PyAny>>,
    final_x_min: Option<f64>,
    phase_bounds: Option<(f64, f64)>,
    tol: f64,
    max_iter: i64,
    verbose: bool,
    barrier: &str,
    bound_mult_init: &str,
) -> PyResult<PyTrotPlan> {
    let bound_mult_init = match bound_mult_init {
        "constant" => argos::to::BoundMultInit::Constant,
        "mu-based" => argos::to::BoundMultInit::MuBased,
        other => {
            return Err(value_error(format!(
                "bound_mult_init must be \"constant\" or \"mu-based\", got {other:?}"
            )));
        }
    };
    let barrier = match barrier {
        "monotone" => argos::to::Barrier::Monotone,
        "adaptive" => argos::to::Barrier::Adaptive,
        other => {
            return Err(value_error(format!(
                "barrier must be \"monotone\" or \"adaptive\", got {other:?}"
            )));
        }
    };
    let steps = count(steps, "steps")?;
    let swing = count(swing_segments, "swing_segments")?;
    let double = count(double_support_segments, "double_support_segments")?;
    let max_iter = count(max_iter, "max_iter")?;
    if !(tol.is_finite() && tol > 0.0) {
        return Err(value_error(format!(
            "tol must be positive and finite, got {tol}"
        )));
    }
    if let Some(x) = final_x_min
        && !x.is_finite()
    {
        return Err(value_error(format!("final_x_min must be finite, got {x}")));
    }
    let model = match robot.as_ref().filter(|r| !r.is_none()) {
        Some(r) => Some(crate::runs::robot_arg(Some(r))?),
        None => None,
    };
    let mut setup = match &model {
        Some(m) => TrotSetup::for_robot(m, vx),
        None => TrotSetup::appendix_f(vx),
    };
    setup.final_x_min = final_x_min;
    setup.phase_durations =
        phase_bounds.map(
            |(min_factor, max_factor)| argos::to::trot::PhaseDurationBounds {
                min_factor,
                max_factor,
            },
        );
    let h = h.unwrap_or(setup.schedule.h);
    setup.schedule = ContactSchedule::trot(steps, h, swing, double);
    setup.rotate_foot_box = rotate_foot_box;
    setup.force_continuity = force_continuity;
    setup.terrain = terrain_of(terrain.as_ref())?;
    let options = IpmOptions {
        tol,
        max_iter,
        verbose,
        barrier,
        bound_mult_init,
        ..IpmOptions::default()
    };
    let result = py.detach(|| setup.solve(&options));
    match result {
        Ok(solution) => Ok(PyTrotPlan {
            setup,
            solution,
            model,
        }),
        Err(e) => Err(solve_error(py, e)),
    }
}

/// A solved trot of ``argos.optimize``: the plan at its 2N + 1 collocation points (every h/2)
/// as NumPy arrays, its interpolants as evaluators, and the solver's statistics.
///
/// Evaluators take a time ``t`` [s] as a number (result shape ``(k,)``) or an array of any
/// shape ``S`` (result shape ``S + (k,)``), clamped to the horizon [0, T]: ``state`` by the
/// cubic Hermite interpolant of the collocation (4-72), ``foot`` constant in stance and the
/// Lagrange polynomial through a swing's points (4-82), ``force`` by one quadratic per segment
/// (4-70). Legs are ``"FL"``, ``"FR"``, ``"RL"``, ``"RR"`` or their indices 0-3.
#[pyclass(module = "argos", name = "TrotPlan", frozen)]
pub(crate) struct PyTrotPlan {
    setup: TrotSetup,
    solution: TrotSolution,
    /// The robot the plan was made for (None: Appendix F's numbers; tracking then uses Argos).
    model: Option<argos::kin::RobotModel>,
}

impl PyTrotPlan {
    fn plan(&self) -> &Plan {
        &self.solution.plan
    }
}

fn sample_arrays<'py>(py: Python<'py>, samples: &[PlanSample]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = samples.len();
    d.set_item(
        "t",
        Array1::from_iter(samples.iter().map(|s| s.t)).into_pyarray(py),
    )?;
    d.set_item(
        "states",
        Array2::from_shape_fn((n, 12), |(i, j)| samples[i].state[j]).into_pyarray(py),
    )?;
    d.set_item(
        "feet",
        Array3::from_shape_fn((n, LEGS, 3), |(i, l, j)| samples[i].feet[l][j]).into_pyarray(py),
    )?;
    d.set_item(
        "forces",
        Array3::from_shape_fn((n, LEGS, 3), |(i, l, j)| samples[i].forces[l][j]).into_pyarray(py),
    )?;
    d.set_item(
        "contact",
        Array2::from_shape_fn((n, LEGS), |(i, l)| samples[i].contact[l]).into_pyarray(py),
    )?;
    Ok(d)
}

#[pymethods]
impl PyTrotPlan {
    /// Tracks the plan in the simulator (``argos optimize --track``, thesis 4.4.13's future
    /// work): ``argos.ctrl.PlanTracker`` (stance legs: the plan's forces plus a base PD through
    /// the force-distribution QP, mapped by (4-44); swing legs: the plan's foot polynomials by
    /// IK and a joint PD) for the plan's horizon, then ``hold`` [s] standing. The plan is
    /// shifted to the robot's start. ``sim_config``: the simulator (default ``SimConfig()``);
    /// ``record``: an MCAP path for the run with the plan beside it (``argos.report`` draws
    /// both). Plans made with ``robot=`` are tracked on that robot, Appendix F plans on Argos:
    /// those leave their swing feet on the ground (their swing points sit at the box centres)
    /// and use the thesis's mass, so the robot falls following them (measured: 1.5 m off at
    /// 0.4 m/s); plan with ``robot=`` to track.
    ///
    /// Returns a dict: ``final_position_error`` (horizontal CoM error at the plan's end [m]),
    /// ``max_position_error``, ``hold_position_error`` (after the hold), ``final_planned`` and
    /// ``final_actual`` (CoM [m]), ``mean_vx`` [m/s], ``fell``, ``faults`` (ik,
    /// contact_recoveries, qp_failures), ``summary`` (the run summary), and arrays over the
    /// plan's horizon, one row per control period: ``t`` (N,) [s], ``planned`` (N, 12) (the
    /// plan's state, shifted), ``com``, ``euler``, ``velocity`` (N, 3), ``feet`` and ``forces``
    /// (N, 4, 3), ``tau`` (N, 12). Raises ControllerError, SimError or RecordError.
    #[pyo3(signature = (hold = 1.0, sim_config = None, record = None))]
    fn track<'py>(
        &self,
        py: Python<'py>,
        hold: f64,
        sim_config: Option<PyRef<'_, crate::sim::config::PySimConfig>>,
        record: Option<std::path::PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(hold.is_finite() && hold >= 0.0) {
            return Err(value_error(format!(
                "hold must be finite and >= 0, got {hold}"
            )));
        }
        let model = match &self.model {
            Some(m) => m.clone(),
            None => argos::kin::RobotModel::argos().map_err(crate::errors::to_py_err)?,
        };
        let config = sim_config.map_or_else(argos::sim::SimConfig::default, |c| c.inner.clone());
        let plan = self.plan().clone();
        let terrain = self.setup.terrain;
        let r = py
            .detach(|| {
                let mut go_on = |_t: f64| argos::scenario::Flow::Continue;
                argos::optimize::track(
                    &model,
                    &plan,
                    &terrain,
                    argos::ctrl::PlanTrackerParams::default(),
                    None,
                    config,
                    hold,
                    &model.urdf,
                    record.as_deref(),
                    250.0,
                    &mut go_on,
                )
            })
            .map_err(crate::errors::cli_to_py_err)?;
        let d = PyDict::new(py);
        d.set_item("final_position_error", r.final_error)?;
        d.set_item("max_position_error", r.max_error)?;
        d.set_item("hold_position_error", r.hold_error)?;
        d.set_item("final_planned", r.final_planned.to_vec())?;
        d.set_item("final_actual", r.final_actual.to_vec())?;
        d.set_item("mean_vx", r.mean_vx)?;
        d.set_item("fell", r.summary.fell)?;
        d.set_item("faults", json_to_py(py, serde_json::to_value(r.faults))?)?;
        d.set_item("summary", json_to_py(py, serde_json::to_value(&r.summary))?)?;
        let n = r.trace.len();
        let tr = &r.trace;
        d.set_item(
            "t",
            Array1::from_iter(tr.iter().map(|s| s.t)).into_pyarray(py),
        )?;
        let planned: Vec<[f64; 12]> = tr.iter().map(|s| s.planned).collect();
        d.set_item("planned", rows12(&planned).into_pyarray(py))?;
        let tau: Vec<[f64; 12]> = tr.iter().map(|s| s.tau).collect();
        d.set_item("tau", rows12(&tau).into_pyarray(py))?;
        for (key, f) in [
            (
                "com",
                (|s: &argos::optimize::TrackSample| s.com) as fn(&_) -> [f64; 3],
            ),
            ("euler", |s| s.euler),
            ("velocity", |s| s.velocity),
        ] {
            let a = Array2::from_shape_fn((n, 3), |(i, k)| f(&tr[i])[k]);
            d.set_item(key, a.into_pyarray(py))?;
        }
        let feet: Vec<[[f64; 3]; LEGS]> = tr.iter().map(|s| s.feet).collect();
        d.set_item("feet", legs3(&feet).into_pyarray(py))?;
        let forces: Vec<[[f64; 3]; LEGS]> = tr.iter().map(|s| s.forces).collect();
        d.set_item("forces", legs3(&forces).into_pyarray(py))?;
        Ok(d)
    }

    /// Times of the collocation points [s], shape (2N + 1,): 0, h/2, h, ..., T.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        Array1::from(point_times(self.plan()))
            .into_pyarray(py)
            .into_any()
    }

    /// States [x, y, z, vx, vy, vz, roll, pitch, yaw, wx, wy, wz] at the points, shape
    /// (2N + 1, 12) [m, m/s, rad, rad/s].
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        rows12(&self.plan().states).into_pyarray(py).into_any()
    }

    /// The state derivatives (the SRBD right-hand side) at the points, shape (2N + 1, 12).
    #[getter]
    fn derivatives<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        rows12(&self.plan().derivatives).into_pyarray(py).into_any()
    }

    /// World foot positions at the points, shape (2N + 1, 4, 3) [m], legs FL, FR, RL, RR.
    #[getter]
    fn feet<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        legs3(&self.plan().feet).into_pyarray(py).into_any()
    }

    /// Foot forces (ground on robot, world frame) at the points, shape (2N + 1, 4, 3) [N]; zero
    /// in swing and at touch-down and lift-off.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        legs3(&self.plan().forces).into_pyarray(py).into_any()
    }

    /// Whether each foot is in stance at the points, shape (2N + 1, 4) (a touch-down or
    /// lift-off point counts as stance).
    #[getter]
    fn contact<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let ts = point_times(self.plan());
        contact_at(self.plan(), &ts).into_pyarray(py).into_any()
    }

    /// The contact schedule: ``{"h": h, "legs": [[{"contact": bool, "segments": n}, ...] x 4]}``,
    /// the phases of each leg (FL, FR, RL, RR) in time order.
    #[getter]
    fn schedule<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, serde_json::to_value(&self.plan().schedule))
    }

    /// The whole setup of the problem as a dict (mass, inertia, nominal feet, foot box,
    /// friction, force bounds, weights, schedule, terrain, ...), argos axes, SI units.
    #[getter]
    fn setup<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, serde_json::to_value(&self.setup))
    }

    /// The duration of each phase of the gait [s] (a run of segments with one contact set), in
    /// order: the nominal ones (segments x h) unless the plan was made with ``phase_bounds``.
    #[getter]
    fn phase_durations<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        Array1::from(self.plan().phase_durations())
            .into_pyarray(py)
            .into_any()
    }

    /// Nominal segment duration h [s] (free phase durations scale it per phase).
    #[getter]
    fn h(&self) -> f64 {
        self.plan().schedule.h
    }

    /// Number of segments N.
    #[getter]
    fn num_segments(&self) -> usize {
        self.plan().schedule.segments()
    }

    /// Horizon T = N h [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.plan().duration()
    }

    /// The target forward velocity vx [m/s] the plan was optimised for.
    #[getter]
    fn vx(&self) -> f64 {
        self.setup.vx
    }

    /// The solver's status: "optimal" (or "target_reached").
    #[getter]
    fn status(&self) -> String {
        status_name(&self.solution.status)
    }

    /// Interior-point iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.solution.iterations
    }

    /// The objective (4-50) at the solution.
    #[getter]
    fn objective(&self) -> f64 {
        self.solution.objective
    }

    /// Largest violation of a constraint or bound at the solution.
    #[getter]
    fn max_violation(&self) -> f64 {
        self.solution.max_violation
    }

    /// The largest violation per constraint group, ``{group name: violation}``.
    #[getter]
    fn violations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in &self.solution.violations {
            d.set_item(name, *v)?;
        }
        Ok(d)
    }

    /// Mean planned forward velocity [m/s]: the mean of v_x of the state interpolant at 1000
    /// uniform instants of [0, T], as Appendix F computes it (Table 4-7).
    #[getter]
    fn mean_vx(&self) -> f64 {
        self.solution.mean_vx
    }

    /// Decision variables of the NLP.
    #[getter]
    fn num_variables(&self) -> usize {
        self.solution.num_variables
    }

    /// Constraint rows of the NLP.
    #[getter]
    fn num_constraints(&self) -> usize {
        self.solution.num_constraints
    }

    /// Wall-clock time of the solve [s] (building the NLP excluded).
    #[getter]
    fn solve_time(&self) -> f64 {
        self.solution.solve_time
    }

    /// Of the solve time, the time in the callbacks (the derivatives) [s].
    #[getter]
    fn callback_time(&self) -> f64 {
        self.solution.callback_time
    }

    /// Of the solve time, the time in KKT factorisations and solves [s].
    #[getter]
    fn linear_solver_time(&self) -> f64 {
        self.solution.linear_solver_time
    }

    /// The base state at ``t`` [s]: shape (12,), or ``t.shape + (12,)`` for an array.
    fn state<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(py, t, &[12], |t| self.plan().state(t))
    }

    /// The world position of ``leg``'s foot at ``t`` [s]: shape (3,), or ``t.shape + (3,)``.
    fn foot<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let leg = leg_of(leg)?;
        evaluate(py, t, &[3], |t| self.plan().foot(leg, t))
    }

    /// The force of ``leg``'s foot at ``t`` [s] [N]: shape (3,), or ``t.shape + (3,)``.
    fn force<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let leg = leg_of(leg)?;
        evaluate(py, t, &[3], |t| self.plan().force(leg, t))
    }

    /// The plan every ``dt`` [s] from 0 to T (T included): a dict of arrays ``t`` (n,),
    /// ``states`` (n, 12), ``feet`` (n, 4, 3), ``forces`` (n, 4, 3) and ``contact`` (n, 4).
    /// Raises ValueError unless ``dt`` is positive and finite (and gives at most 1e7 samples).
    fn samples<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyDict>> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(value_error(format!(
                "dt must be positive and finite, got {dt}"
            )));
        }
        let n = (self.plan().duration() / dt).round();
        if n >= MAX_SAMPLES as f64 {
            return Err(value_error(format!(
                "dt = {dt} s gives {n} samples over {} s; at most {MAX_SAMPLES}",
                self.plan().duration()
            )));
        }
        sample_arrays(py, &self.plan().samples(dt))
    }

    /// Mean base velocity [vx, vy, vz] [m/s] of the state interpolant over ``samples`` uniform
    /// instants of [0, T] (ends included), shape (3,). Raises ValueError for ``samples`` < 2.
    #[pyo3(signature = (samples = 1000))]
    fn mean_velocity<'py>(&self, py: Python<'py>, samples: i64) -> PyResult<Bound<'py, PyAny>> {
        if samples < 2 {
            return Err(value_error(format!(
                "samples must be at least 2, got {samples}"
            )));
        }
        let v = self.plan().mean_velocity(samples as usize);
        Ok(Array1::from(v.to_vec()).into_pyarray(py).into_any())
    }

    /// The setup and the solution (plan, statistics, violations) as a JSON string:
    /// ``{"setup": {...}, "plan": {"schedule", "states", "derivatives", "feet", "forces"},
    /// "status", "iterations", "objective", ...}``.
    fn to_json(&self) -> PyResult<String> {
        let mut v = serde_json::to_value(&self.solution)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let setup =
            serde_json::to_value(&self.setup).map_err(|e| PyValueError::new_err(e.to_string()))?;
        if let Some(m) = v.as_object_mut() {
            m.insert("setup".into(), setup);
        }
        Ok(v.to_string())
    }

    fn __repr__(&self) -> String {
        format!(
            "TrotPlan(vx={}, segments={}, h={}, status={}, iterations={}, objective={:.6}, \
             mean_vx={:.4})",
            self.setup.vx,
            self.num_segments(),
            self.h(),
            self.status(),
            self.solution.iterations,
            self.solution.objective,
            self.solution.mean_vx
        )
    }
}
