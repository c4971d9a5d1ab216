//! The native side of `argos.nlp` (the Python module `argos/nlp.py` documents the API): Python
//! callbacks as an [`argos::to::Nlp`], solved by argos's interior point, the built-in test
//! problems of [`argos::to::problems`], the two-link swing-up of
//! [`argos::to::two_link::SwingUp`] and of [`argos::to::single_shooting::SingleShooting`]
//! (transcribed and solved in Rust without the GIL), and its closed-loop NMPC
//! ([`argos::to::nmpc::run_with`], Setup 4 of thesis 3.6.4).
//!
//! Only conversions happen here. Every check of the problem description that the solver makes
//! (bounds in order and not NaN, structure entries in range and in the lower triangle, a finite
//! start) is the solver's own, with its message: a [`SolveError::Problem`] raises
//! `argos.InvalidInputError`. The binding itself checks what the solver cannot see: that the
//! callbacks are callable, the lengths of the bound vectors, that a structure is two index
//! sequences of one length without negative entries, and that a Hessian structure comes with a Hessian (without a Hessian callback the solver uses
//! L-BFGS); those raise
//! `InvalidInputError` (or `TypeError` for a value of the wrong type) too.
//!
//! Callbacks: a callback that raises, or returns a value of the wrong type or length, is a
//! failure that ends the solve. The first failure is kept; from then on every callback returns
//! an [`EvalError`] with its message without calling Python, so the solver stops within its
//! iteration (a trial point that fails is cut, the restoration phase that follows fails at its
//! start). The solve then raises `argos.NlpError` with the failure's message, chained from the
//! Python exception (`__cause__`); an exception that is not an `Exception` (KeyboardInterrupt,
//! SystemExit) is re-raised as it is. NaN or infinity returned by a callback is not a failure of
//! the binding: the solver cuts the step at a trial point, ends with status `invalid_number` at
//! an iterate, and fails to start ([`SolveError::Start`], `NlpError`) at the starting point.

use argos::to::elements::Elements;
use argos::to::nmpc::{self, NmpcError, NmpcOptions, NmpcSolver};
use argos::to::ocp::{FinalTime, Method};
use argos::to::problems::{self, AdNlp, Reference, TestProblem};
use argos::to::single_shooting::{ShootingError, SingleShooting};
use argos::to::two_link::{Setup, SetupError, SwingUp, TwoLink};
use argos::to::{self, EvalError, INF, IpmOptions, Nlp, Solution, SolveError};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArray};
use pyo3::exceptions::{PyException, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTypeMethods};

use crate::{InvalidInputError, NlpError, arr1, check_len, floats};

/// The first failed callback of a solve.
struct Failure {
    /// The message every later callback returns as its [`EvalError`].
    message: String,
    /// The Python exception it raised (None for a return value of the wrong type or length).
    exception: Option<PyErr>,
}

/// Why one callback failed.
enum CallbackError {
    /// It raised (or Ctrl-C arrived).
    Raised(PyErr),
    /// It returned something unusable: what.
    Malformed(String),
}

impl From<PyErr> for CallbackError {
    fn from(e: PyErr) -> Self {
        CallbackError::Raised(e)
    }
}

/// A problem given by Python callables in the style of cyipopt.
struct PyNlp<'py> {
    py: Python<'py>,
    objective: Bound<'py, PyAny>,
    gradient: Bound<'py, PyAny>,
    constraints: Option<Bound<'py, PyAny>>,
    jacobian: Option<Bound<'py, PyAny>>,
    /// None: the solver approximates the Hessian by L-BFGS.
    hessian: Option<Bound<'py, PyAny>>,
    x0: Vec<f64>,
    x_l: Vec<f64>,
    x_u: Vec<f64>,
    g_l: Vec<f64>,
    g_u: Vec<f64>,
    jac: Vec<(usize, usize)>,
    hess: Vec<(usize, usize)>,
    failure: Option<Failure>,
}

/// `type: message` of a Python exception (the type alone if the message is empty).
fn describe(py: Python<'_>, e: &PyErr) -> String {
    let ty = e
        .get_type(py)
        .qualname()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "exception".into());
    match e.value(py).str() {
        Ok(s) if !s.to_string().is_empty() => format!("{ty}: {s}"),
        _ => ty,
    }
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .qualname()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "an object".into())
}

/// Copies a callback's array of floats into `out`: a float64 NumPy array of any shape
/// (C order), any other NumPy array (converted), or a sequence of numbers.
fn read_values(obj: &Bound<'_, PyAny>, out: &mut [f64]) -> Result<(), CallbackError> {
    let py = obj.py();
    let mut copy = |s: &[f64]| -> Result<(), CallbackError> {
        if s.len() != out.len() {
            return Err(CallbackError::Malformed(format!(
                "returned {} values, expected {}",
                s.len(),
                out.len()
            )));
        }
        out.copy_from_slice(s);
        Ok(())
    };
    if obj.cast::<PyUntypedArray>().is_ok() {
        let contiguous = py
            .import("numpy")?
            .call_method1("ascontiguousarray", (obj, "float64"))?;
        let a = contiguous.cast::<PyArrayDyn<f64>>().map_err(PyErr::from)?;
        let ro = a.try_readonly().map_err(|e| {
            CallbackError::Malformed(format!("returned an array that cannot be read: {e}"))
        })?;
        let s = ro.as_slice().map_err(|e| {
            CallbackError::Malformed(format!("returned an array that cannot be read: {e}"))
        })?;
        return copy(s);
    }
    match obj.extract::<Vec<f64>>() {
        Ok(v) => copy(&v),
        Err(_) => Err(CallbackError::Malformed(format!(
            "returned {}, not an array of {} numbers",
            type_name(obj),
            out.len()
        ))),
    }
}

impl<'py> PyNlp<'py> {
    /// Runs one callback unless an earlier one failed; keeps its failure.
    fn guard<T>(
        &mut self,
        name: &str,
        f: impl FnOnce(&Self) -> Result<T, CallbackError>,
    ) -> Result<T, EvalError> {
        if let Some(fail) = &self.failure {
            return Err(EvalError(fail.message.clone()));
        }
        let result = match self.py.check_signals() {
            Ok(()) => f(self),
            Err(e) => Err(CallbackError::Raised(e)),
        };
        result.map_err(|e| {
            let fail = match e {
                CallbackError::Raised(err) => Failure {
                    message: format!("{name} callback raised {}", describe(self.py, &err)),
                    exception: Some(err),
                },
                CallbackError::Malformed(what) => Failure {
                    message: format!("{name} callback {what}"),
                    exception: None,
                },
            };
            let message = fail.message.clone();
            self.failure = Some(fail);
            EvalError(message)
        })
    }

    fn x(&self, x: &[f64]) -> Bound<'py, PyArray1<f64>> {
        arr1(self.py, x)
    }
}

impl Nlp for PyNlp<'_> {
    fn num_variables(&self) -> usize {
        self.x0.len()
    }
    fn num_constraints(&self) -> usize {
        self.g_l.len()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.copy_from_slice(&self.x_l);
        x_u.copy_from_slice(&self.x_u);
        g_l.copy_from_slice(&self.g_l);
        g_u.copy_from_slice(&self.g_u);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.guard("objective", |s| {
            let r = s.objective.call1((s.x(x),))?;
            r.extract::<f64>().map_err(|_| {
                CallbackError::Malformed(format!("returned {}, not a number", type_name(&r)))
            })
        })
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.guard("gradient", |s| {
            read_values(&s.gradient.call1((s.x(x),))?, grad)
        })
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        if g.is_empty() {
            return Ok(());
        }
        self.guard("constraints", |s| match &s.constraints {
            Some(c) => read_values(&c.call1((s.x(x),))?, g),
            None => Ok(()),
        })
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac.clone()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        if values.is_empty() {
            return Ok(());
        }
        self.guard("jacobian", |s| match &s.jacobian {
            Some(j) => read_values(&j.call1((s.x(x),))?, values),
            None => Ok(()),
        })
    }
    fn has_hessian(&self) -> bool {
        self.hessian.is_some()
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess.clone()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        if values.is_empty() {
            return Ok(());
        }
        self.guard("hessian", |s| match &s.hessian {
            Some(h) => {
                let r = h.call1((s.x(x), arr1(s.py, lambda), obj_factor))?;
                read_values(&r, values)
            }
            None => Err(CallbackError::Malformed(
                "no hessian callback (the solver uses L-BFGS)".into(),
            )),
        })
    }
}

fn invalid(msg: String) -> PyErr {
    InvalidInputError::new_err(msg)
}

fn callable<'py>(obj: Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    if obj.is_callable() {
        Ok(obj)
    } else {
        Err(PyTypeError::new_err(format!(
            "{what} must be callable, got {}",
            type_name(&obj)
        )))
    }
}

fn opt_callable<'py>(
    obj: Option<Bound<'py, PyAny>>,
    what: &str,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    obj.filter(|o| !o.is_none())
        .map(|o| callable(o, what))
        .transpose()
}

/// Indices of a structure: a sequence (or NumPy array) of non-negative integers.
fn indices(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<i64>> {
    if let Ok(a) = obj.cast::<PyArray1<i64>>()
        && let Ok(ro) = a.try_readonly()
        && let Ok(s) = ro.as_slice()
    {
        return Ok(s.to_vec());
    }
    obj.extract::<Vec<i64>>()
        .map_err(|e| PyTypeError::new_err(format!("{what} must be a sequence of integers: {e}")))
}

/// A structure `(rows, cols)` (or a callable returning one, as cyipopt's `jacobianstructure`),
/// `default` if None.
fn structure(
    obj: Option<Bound<'_, PyAny>>,
    what: &str,
    default: impl FnOnce() -> Vec<(usize, usize)>,
) -> PyResult<Vec<(usize, usize)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(default());
    };
    let obj = if obj.is_callable() { obj.call0()? } else { obj };
    let parts: Vec<Bound<'_, PyAny>> = obj.extract().map_err(|e| {
        PyTypeError::new_err(format!(
            "{what} must be (rows, cols), two sequences of integers: {e}"
        ))
    })?;
    if parts.len() != 2 {
        return Err(invalid(format!(
            "{what} must be (rows, cols), two sequences of integers, got {} sequences",
            parts.len()
        )));
    }
    let rows = indices(&parts[0], &format!("{what} rows"))?;
    let cols = indices(&parts[1], &format!("{what} cols"))?;
    if rows.len() != cols.len() {
        return Err(invalid(format!(
            "{what}: {} rows but {} cols (entry k is (rows[k], cols[k]))",
            rows.len(),
            cols.len()
        )));
    }
    rows.iter()
        .zip(&cols)
        .enumerate()
        .map(|(k, (&r, &c))| {
            if r < 0 || c < 0 {
                Err(invalid(format!(
                    "{what}: entry {k} = ({r}, {c}) has a negative index"
                )))
            } else {
                Ok((r as usize, c as usize))
            }
        })
        .collect()
}

/// A bound vector of length `n` (`fill` where None), values at or beyond ±1e19 as ±1e19 (the
/// solver's infinity; NaN is kept for the solver's check to reject).
fn bound_vector(
    obj: Option<Bound<'_, PyAny>>,
    what: &str,
    n: usize,
    fill: f64,
) -> PyResult<Vec<f64>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(vec![fill; n]);
    };
    let v = floats(&obj, what)?;
    check_len(what, n, v.len())?;
    Ok(v.into_iter().map(|x| x.clamp(-INF, INF)).collect())
}

fn options(
    tol: f64,
    max_iter: usize,
    verbose: bool,
    barrier: &str,
    watchdog: usize,
    refinement_tol: Option<f64>,
    bound_mult_init: &str,
) -> PyResult<IpmOptions> {
    if !(tol.is_finite() && tol > 0.0) {
        return Err(invalid(format!(
            "tol must be positive and finite, got {tol}"
        )));
    }
    Ok(IpmOptions {
        tol,
        max_iter,
        verbose,
        barrier: barrier_of(barrier)?,
        watchdog_shortened_iter_trigger: watchdog,
        refinement_tol,
        bound_mult_init: bound_mult_init_of(bound_mult_init)?,
        ..IpmOptions::default()
    })
}

/// The cold start's bound multipliers named "constant" or "mu-based" (IPOPT's
/// `bound_mult_init_method` values).
pub(crate) fn bound_mult_init_of(name: &str) -> PyResult<to::BoundMultInit> {
    match name {
        "constant" => Ok(to::BoundMultInit::Constant),
        "mu-based" => Ok(to::BoundMultInit::MuBased),
        other => Err(invalid(format!(
            "bound_mult_init must be \"constant\" or \"mu-based\", got {other:?}"
        ))),
    }
}

/// The barrier strategy named "monotone" or "adaptive" (IPOPT's `mu_strategy` values).
pub(crate) fn barrier_of(name: &str) -> PyResult<to::Barrier> {
    match name {
        "monotone" => Ok(to::Barrier::Monotone),
        "adaptive" => Ok(to::Barrier::Adaptive),
        other => Err(invalid(format!(
            "barrier must be \"monotone\" or \"adaptive\", got {other:?}"
        ))),
    }
}

/// The status as its snake-case name and its message (for `invalid_number` and
/// `callback_failed`), from the solver's own serialisation.
fn status_of(sol: &Solution) -> (String, Option<String>) {
    let message = match &sol.status {
        argos::to::Status::InvalidNumber(m) | argos::to::Status::CallbackFailed(m) => {
            Some(m.clone())
        }
        _ => None,
    };
    (sol.status.name().to_string(), message)
}

fn solution_dict<'py>(py: Python<'py>, sol: &Solution) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (status, message) = status_of(sol);
    d.set_item("success", status == "optimal")?;
    d.set_item("status", status)?;
    d.set_item("status_message", message)?;
    d.set_item("x", arr1(py, &sol.x))?;
    d.set_item("objective", sol.objective)?;
    d.set_item("lambda", arr1(py, &sol.lambda))?;
    d.set_item("z_lower", arr1(py, &sol.z_lower))?;
    d.set_item("z_upper", arr1(py, &sol.z_upper))?;
    d.set_item("constraints", arr1(py, &sol.constraints))?;
    d.set_item("max_violation", sol.max_violation)?;
    d.set_item("iterations", sol.iterations)?;
    d.set_item("solve_time", sol.solve_time)?;
    d.set_item("callback_time", sol.callback_time)?;
    d.set_item("linear_solver_time", sol.linear_solver_time)?;
    let log = PyDict::new(py);
    let column =
        |f: fn(&to::ipm::IterationLog) -> f64| -> Vec<f64> { sol.log.iter().map(f).collect() };
    log.set_item("objective", arr1(py, &column(|l| l.objective)))?;
    log.set_item(
        "primal_infeasibility",
        arr1(py, &column(|l| l.primal_infeasibility)),
    )?;
    log.set_item(
        "dual_infeasibility",
        arr1(py, &column(|l| l.dual_infeasibility)),
    )?;
    log.set_item("mu", arr1(py, &column(|l| l.mu)))?;
    log.set_item("alpha", arr1(py, &column(|l| l.alpha)))?;
    log.set_item("delta_w", arr1(py, &column(|l| l.delta_w)))?;
    d.set_item("log", log)?;
    Ok(d)
}

/// The exception of a failed solve: NlpError(message) from the callback's exception, or the
/// exception itself if it is not an `Exception` (KeyboardInterrupt, SystemExit).
fn failure_error(py: Python<'_>, message: String, exception: Option<PyErr>) -> PyErr {
    match exception {
        Some(e) if !e.is_instance_of::<PyException>(py) => e,
        Some(e) => {
            let err = NlpError::new_err(message);
            err.set_cause(py, Some(e));
            err
        }
        None => NlpError::new_err(message),
    }
}

/// The native side of ``argos.nlp.solve`` (which documents it).
#[pyfunction]
#[pyo3(
    name = "_nlp_solve",
    signature = (
        objective,
        gradient,
        x0,
        *,
        constraints = None,
        jacobian = None,
        jacobian_structure = None,
        hessian = None,
        hessian_structure = None,
        lb = None,
        ub = None,
        cl = None,
        cu = None,
        tol = 1e-8,
        max_iter = 3000,
        verbose = false,
        barrier = "monotone",
        watchdog = 10,
        refinement_tol = None,
        bound_mult_init = "constant"
    )
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn nlp_solve<'py>(
    py: Python<'py>,
    objective: Bound<'py, PyAny>,
    gradient: Bound<'py, PyAny>,
    x0: Bound<'py, PyAny>,
    constraints: Option<Bound<'py, PyAny>>,
    jacobian: Option<Bound<'py, PyAny>>,
    jacobian_structure: Option<Bound<'py, PyAny>>,
    hessian: Option<Bound<'py, PyAny>>,
    hessian_structure: Option<Bound<'py, PyAny>>,
    lb: Option<Bound<'py, PyAny>>,
    ub: Option<Bound<'py, PyAny>>,
    cl: Option<Bound<'py, PyAny>>,
    cu: Option<Bound<'py, PyAny>>,
    tol: f64,
    max_iter: usize,
    verbose: bool,
    barrier: &str,
    watchdog: usize,
    refinement_tol: Option<f64>,
    bound_mult_init: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(
        tol,
        max_iter,
        verbose,
        barrier,
        watchdog,
        refinement_tol,
        bound_mult_init,
    )?;
    let objective = callable(objective, "objective")?;
    let gradient = callable(gradient, "gradient")?;
    let constraints = opt_callable(constraints, "constraints")?;
    let jacobian = opt_callable(jacobian, "jacobian")?;
    // Without a Hessian the interior point approximates it by limited-memory BFGS.
    let hessian = opt_callable(hessian, "hessian")?;
    if hessian.is_none() && hessian_structure.as_ref().is_some_and(|h| !h.is_none()) {
        return Err(invalid(
            "hessian_structure needs hessian (without hessian the solver uses L-BFGS)".into(),
        ));
    }
    let x0 = floats(&x0, "x0")?;
    let n = x0.len();
    let x_l = bound_vector(lb, "lb", n, -INF)?;
    let x_u = bound_vector(ub, "ub", n, INF)?;
    let given = |o: &Option<Bound<'py, PyAny>>| o.as_ref().is_some_and(|o| !o.is_none());
    let m = match &constraints {
        None => {
            if given(&cl) || given(&cu) {
                return Err(invalid("cl and cu need constraints".into()));
            }
            if given(&jacobian) || given(&jacobian_structure) {
                return Err(invalid(
                    "jacobian and jacobian_structure need constraints".into(),
                ));
            }
            0
        }
        Some(_) => {
            if jacobian.is_none() {
                return Err(invalid(
                    "constraints need their jacobian (jacobian(x) returning the values at \
                     jacobian_structure)"
                        .into(),
                ));
            }
            match (&cl, &cu) {
                (Some(c), _) if !c.is_none() => floats(c, "cl")?.len(),
                (_, Some(c)) if !c.is_none() => floats(c, "cu")?.len(),
                _ => {
                    return Err(invalid(
                        "constraints need their bounds cl and/or cu (cl = cu for an equality)"
                            .into(),
                    ));
                }
            }
        }
    };
    let g_l = bound_vector(cl, "cl", m, -INF)?;
    let g_u = bound_vector(cu, "cu", m, INF)?;
    let jac = if m == 0 {
        Vec::new()
    } else {
        structure(jacobian_structure, "jacobian_structure", || {
            (0..m).flat_map(|r| (0..n).map(move |c| (r, c))).collect()
        })?
    };
    let hess = if hessian.is_none() {
        Vec::new()
    } else {
        structure(hessian_structure, "hessian_structure", || {
            (0..n).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
        })?
    };
    let mut nlp = PyNlp {
        py,
        objective,
        gradient,
        constraints,
        jacobian,
        hessian,
        x0,
        x_l,
        x_u,
        g_l,
        g_u,
        jac,
        hess,
        failure: None,
    };
    let result = to::solve(&mut nlp, &opts);
    let failure = nlp.failure.take();
    match result {
        Err(e @ (SolveError::Problem(_) | SolveError::Options(_))) => Err(invalid(e.to_string())),
        Err(e @ SolveError::Start(_)) => Err(failure_error(
            py,
            e.to_string(),
            failure.and_then(|f| f.exception),
        )),
        Ok(sol) => {
            let d = solution_dict(py, &sol)?;
            let Some(f) = failure else {
                return Ok(d);
            };
            let message = format!(
                "{} (the solve stopped at iteration {}; the exception's `result` is its last \
                 iterate)",
                f.message, sol.iterations
            );
            let err = failure_error(py, message, f.exception);
            // A KeyboardInterrupt takes attributes too; if an exception does not, it is
            // raised without.
            let _ = err.value(py).setattr("result", d);
            Err(err)
        }
    }
}

/// The short set of built-in test problems, those with a known optimum first, in the order of
/// [`TestProblem::SOLVABLE`].
fn short_set() -> Vec<TestProblem> {
    let mut v = TestProblem::SOLVABLE.to_vec();
    v.push(TestProblem::Infeasible);
    v
}

/// A short-set problem's name ("Hs071").
fn problem_name(p: TestProblem) -> String {
    format!("{p:?}")
}

/// A built-in test problem: of the short set, or of the collections of
/// [`argos::to::problems`] (the Hock–Schittkowski collection, the degenerate problems).
enum Builtin {
    /// [`TestProblem`] (its old names, "Hs071").
    Short(TestProblem),
    /// [`problems::Problem`] (the collections' names, "hs071").
    Collection(problems::Problem),
}

impl Builtin {
    /// The problem named `name`: a collection's name exactly ("hs071"), else a short-set name
    /// in any case ("Hs071", "infeasible"), else a collection's name in any case ("HS071").
    fn find(name: &str) -> Option<Builtin> {
        let exact = problems::all().into_iter().find(|p| p.name() == name);
        let short = || {
            short_set()
                .into_iter()
                .find(|p| problem_name(*p).eq_ignore_ascii_case(name))
        };
        exact
            .map(Builtin::Collection)
            .or_else(|| short().map(Builtin::Short))
            .or_else(|| problems::get(name).map(Builtin::Collection))
    }
    fn name(&self) -> String {
        match self {
            Builtin::Short(p) => problem_name(*p),
            Builtin::Collection(p) => p.name().to_string(),
        }
    }
    /// The optimum a solver should reach (None: infeasible) and the published one.
    fn optima(&self) -> (Option<f64>, Option<f64>) {
        match self {
            Builtin::Short(p) => (p.optimum(), p.optimum()),
            Builtin::Collection(p) => match p.reference() {
                Reference::Optimal { optimum, published } => (Some(optimum), Some(published)),
                Reference::Infeasible => (None, None),
            },
        }
    }
    fn solve(self, opts: &IpmOptions) -> Result<Solution, SolveError> {
        match self {
            Builtin::Short(p) => to::solve(&mut AdNlp(p), opts),
            Builtin::Collection(p) => to::solve(&mut AdNlp(p), opts),
        }
    }
}

/// The names of the set `set` ("short", "hs", "degenerate", "all"), in order.
fn set_names(set: &str, include_infeasible: bool) -> PyResult<Vec<String>> {
    let short = || {
        short_set()
            .into_iter()
            .filter(|p| include_infeasible || p.optimum().is_some())
            .map(problem_name)
            .collect::<Vec<_>>()
    };
    let of = |v: Vec<problems::Problem>| -> Vec<String> {
        v.into_iter()
            .filter(|p| include_infeasible || p.optimum().is_some())
            .map(|p| p.name().to_string())
            .collect()
    };
    Ok(match set {
        "short" => short(),
        "hs" => of(problems::hs::collection()),
        "degenerate" => of(problems::degenerate::collection()),
        "all" => of(problems::all()),
        _ => {
            return Err(invalid(format!(
                "unknown test-problem set {set:?}; expected short, hs, degenerate or all"
            )));
        }
    })
}

/// The native side of ``argos.nlp.test_problem_names`` (which documents it).
#[pyfunction]
#[pyo3(
    name = "_nlp_test_problem_names",
    signature = (*, include_infeasible = false, collection = "short")
)]
pub(crate) fn nlp_test_problem_names(
    include_infeasible: bool,
    collection: &str,
) -> PyResult<Vec<String>> {
    set_names(collection, include_infeasible)
}

/// The native side of ``argos.nlp.solve_test_problem`` (which documents it).
#[pyfunction]
#[pyo3(
    name = "_nlp_solve_test_problem",
    signature = (
        name,
        *,
        tol = 1e-8,
        max_iter = 3000,
        verbose = false,
        barrier = "monotone",
        watchdog = 10,
        refinement_tol = None,
        bound_mult_init = "constant"
    )
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn nlp_solve_test_problem<'py>(
    py: Python<'py>,
    name: &str,
    tol: f64,
    max_iter: usize,
    verbose: bool,
    barrier: &str,
    watchdog: usize,
    refinement_tol: Option<f64>,
    bound_mult_init: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(
        tol,
        max_iter,
        verbose,
        barrier,
        watchdog,
        refinement_tol,
        bound_mult_init,
    )?;
    let Some(problem) = Builtin::find(name) else {
        let mut names = set_names("short", true)?;
        names.extend(set_names("all", true)?);
        return Err(invalid(format!(
            "unknown test problem {name:?}; expected one of {}",
            names.join(", ")
        )));
    };
    let (name, (optimum, published)) = (problem.name(), problem.optima());
    let result = py.detach(|| problem.solve(&opts));
    let sol = result.map_err(|e| match e {
        SolveError::Problem(_) | SolveError::Options(_) => invalid(e.to_string()),
        SolveError::Start(_) => NlpError::new_err(e.to_string()),
    })?;
    let d = solution_dict(py, &sol)?;
    d.set_item("name", name)?;
    d.set_item("optimum", optimum)?;
    d.set_item("published", published)?;
    Ok(d)
}

/// A method of `argos.nlp.two_link`: one of the transcriptions of [`argos::to::ocp`], or RK4
/// single shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
enum TwoLinkMethod {
    /// A transcription with the states as variables.
    Transcribed(Method),
    /// [`SingleShooting`]: the controls (and T) are the variables.
    SingleShooting,
}

/// The method named `name` (`argos.nlp.two_link`'s names).
fn two_link_method(name: &str) -> PyResult<TwoLinkMethod> {
    match name {
        "trapezoidal" => Ok(TwoLinkMethod::Transcribed(Method::Trapezoidal)),
        "hermite-simpson" => Ok(TwoLinkMethod::Transcribed(Method::HermiteSimpson)),
        "multiple-shooting" => Ok(TwoLinkMethod::Transcribed(Method::MultipleShooting)),
        "single-shooting" => Ok(TwoLinkMethod::SingleShooting),
        _ => Err(invalid(format!(
            "unknown method {name:?}; expected one of \"trapezoidal\", \"hermite-simpson\", \
             \"multiple-shooting\", \"single-shooting\""
        ))),
    }
}

/// The swing-up `setup` (1 or 2 of Table 3-1) with `segments` and the final time, posed by the
/// one source of the setups, [`SwingUp::new`] (the rule: [`Setup::final_time`]).
fn two_link_setup(
    method: Method,
    setup: i64,
    free_time: bool,
    segments: i64,
    final_time: Option<f64>,
) -> PyResult<SwingUp> {
    let bad = crate::errors::setup_to_py_err;
    let setup = Setup::from_number(setup).map_err(bad)?;
    let segments = usize::try_from(segments).map_err(|_| bad(SetupError::Segments(segments)))?;
    SwingUp::new(method, setup, segments, Some(free_time), final_time).map_err(bad)
}

fn method_name(m: TwoLinkMethod) -> &'static str {
    match m {
        TwoLinkMethod::Transcribed(Method::Trapezoidal) => "trapezoidal",
        TwoLinkMethod::Transcribed(Method::HermiteSimpson) => "hermite-simpson",
        TwoLinkMethod::Transcribed(Method::MultipleShooting) => "multiple-shooting",
        TwoLinkMethod::SingleShooting => "single-shooting",
    }
}

/// Rows of equal length as a (rows, cols) array.
fn rows_arr2<'py>(py: Python<'py>, rows: &[Vec<f64>], cols: usize) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Array2::from_shape_vec((rows.len(), cols), flat)
        .expect("rows of one length")
        .into_pyarray(py)
}

/// An NLP started from a given point instead of its own initial point.
struct StartAt<N> {
    nlp: N,
    start: Vec<f64>,
}

impl<N: Nlp> Nlp for StartAt<N> {
    fn num_variables(&self) -> usize {
        self.nlp.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.nlp.num_constraints()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        self.nlp.bounds(x_l, x_u, g_l, g_u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.nlp.objective(x)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.nlp.gradient(x, grad)
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.nlp.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.nlp.jacobian_values(x, values)
    }
    fn has_hessian(&self) -> bool {
        self.nlp.has_hessian()
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.hessian_structure()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.nlp.hessian_values(x, obj_factor, lambda, values)
    }
}

/// A solved swing-up: the solver's result and the node trajectories (t, x, u).
type Solved = (Solution, Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>);

/// `setup` solved from `start`: [`SwingUp::solve`] with the transcription's initial point
/// replaced.
fn solve_swing_up_from(
    setup: &SwingUp,
    start: Vec<f64>,
    options: &IpmOptions,
) -> Result<Solved, SolveError> {
    let mut nlp = StartAt {
        nlp: setup.transcription().nlp(),
        start,
    };
    let sol = to::solve(&mut nlp, options)?;
    let (t, x, u) = nlp.nlp.elements.unpack(&sol.x);
    Ok((sol, t, x, u))
}

/// The native side of ``argos.nlp.two_link`` (which documents it).
#[pyfunction]
#[pyo3(
    name = "_nlp_two_link",
    signature = (
        method = "trapezoidal",
        *,
        setup = 1,
        free_time = true,
        segments = 40,
        final_time = None,
        initial_guess = None,
        tol = 1e-8,
        max_iter = 3000,
        verbose = false,
        barrier = "monotone",
        watchdog = 10,
        refinement_tol = None,
        bound_mult_init = "constant"
    )
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn nlp_two_link<'py>(
    py: Python<'py>,
    method: &str,
    setup: i64,
    free_time: bool,
    segments: i64,
    final_time: Option<f64>,
    initial_guess: Option<Bound<'py, PyAny>>,
    tol: f64,
    max_iter: usize,
    verbose: bool,
    barrier: &str,
    watchdog: usize,
    refinement_tol: Option<f64>,
    bound_mult_init: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(
        tol,
        max_iter,
        verbose,
        barrier,
        watchdog,
        refinement_tol,
        bound_mult_init,
    )?;
    let m = two_link_method(method)?;
    // The setup's segments, final time and objective (`SwingUp`'s method is not used for
    // single shooting).
    let transcribed = match m {
        TwoLinkMethod::Transcribed(t) => t,
        TwoLinkMethod::SingleShooting => Method::MultipleShooting,
    };
    let s = two_link_setup(transcribed, setup, free_time, segments, final_time)?;
    let guess = match initial_guess.filter(|o| !o.is_none()) {
        None => None,
        Some(o) => Some(floats(&o, "initial_guess")?),
    };
    let result = match m {
        TwoLinkMethod::Transcribed(_) => {
            if let Some(z0) = &guess {
                check_len("initial_guess", s.transcription().num_variables(), z0.len())?;
            }
            py.detach(|| match guess {
                None => s.solve(&opts).map(|r| (r.solution, r.t, r.x, r.u)),
                Some(z0) => solve_swing_up_from(&s, z0, &opts),
            })
        }
        TwoLinkMethod::SingleShooting => {
            let shooting = |e: ShootingError| invalid(e.to_string());
            let mut nlp = SingleShooting::new(s.model(), s.segments, s.final_time, s.objective)
                .map_err(shooting)?;
            if let Some(z0) = guess {
                check_len("initial_guess", nlp.num_variables(), z0.len())?;
                nlp = nlp.with_initial_guess(&z0).map_err(shooting)?;
            }
            py.detach(|| {
                to::solve(&mut nlp, &opts).map(|sol| {
                    let (t, x, u) = nlp.unpack(&sol.x);
                    (sol, t, x, u)
                })
            })
        }
    };
    let (sol, t, x, u) = result.map_err(|e| match e {
        SolveError::Problem(_) | SolveError::Options(_) => invalid(e.to_string()),
        SolveError::Start(_) => NlpError::new_err(e.to_string()),
    })?;
    let d = solution_dict(py, &sol)?;
    // The decision vector is `z`; `x` is the state trajectory.
    d.del_item("x")?;
    d.set_item("z", arr1(py, &sol.x))?;
    d.set_item("method", method_name(m))?;
    d.set_item("setup", setup)?;
    d.set_item("segments", s.segments)?;
    d.set_item("free_time", matches!(s.final_time, FinalTime::Free { .. }))?;
    d.set_item("final_time", *t.last().expect("N + 1 nodes"))?;
    d.set_item("t", arr1(py, &t))?;
    d.set_item("x", rows_arr2(py, &x, 4))?;
    d.set_item("u", rows_arr2(py, &u, 2))?;
    Ok(d)
}

/// The NMPC solver named `name` (`argos.nlp.nmpc`'s names).
fn nmpc_solver(name: &str) -> PyResult<NmpcSolver> {
    match name {
        "ipm" => Ok(NmpcSolver::Ipm),
        "sqp" => Ok(NmpcSolver::Sqp),
        "rti" => Ok(NmpcSolver::Rti),
        _ => Err(invalid(format!(
            "unknown solver {name:?}; expected one of \"ipm\", \"sqp\", \"rti\""
        ))),
    }
}

fn usize_arr1<'py>(py: Python<'py>, v: &[usize]) -> Bound<'py, PyArray1<i64>> {
    v.iter()
        .map(|&i| i as i64)
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// The native side of ``argos.nlp.nmpc`` (which documents it).
#[pyfunction]
#[pyo3(
    name = "_nlp_nmpc",
    signature = (
        solver = "rti",
        *,
        duration = 6.0,
        horizon = 20,
        dt = 0.05,
        x0 = None,
        goal_tolerance = 0.05,
        rti_converge_first = true
    )
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn nlp_nmpc<'py>(
    py: Python<'py>,
    solver: &str,
    duration: f64,
    horizon: i64,
    dt: f64,
    x0: Option<Bound<'py, PyAny>>,
    goal_tolerance: f64,
    rti_converge_first: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let which = nmpc_solver(solver)?;
    if horizon < 1 {
        return Err(invalid(format!(
            "horizon must be at least 1, got {horizon}"
        )));
    }
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(invalid(format!(
            "duration must be non-negative and finite, got {duration}"
        )));
    }
    for (what, v) in [("dt", dt), ("goal_tolerance", goal_tolerance)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(invalid(format!(
                "{what} must be positive and finite, got {v}"
            )));
        }
    }
    let start: [f64; 4] = match x0.filter(|o| !o.is_none()) {
        None => [0.0; 4],
        Some(o) => {
            let v = floats(&o, "x0")?;
            check_len("x0", 4, v.len())?;
            if v.iter().any(|x| !x.is_finite()) {
                return Err(invalid(format!("x0 must be finite, got {v:?}")));
            }
            [v[0], v[1], v[2], v[3]]
        }
    };
    let options = NmpcOptions {
        rti_converge_first,
        ..NmpcOptions::with_solver(which)
    };
    let goal = TwoLink::goal();
    let run = py
        .detach(|| {
            nmpc::run_with(
                |x| TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]]),
                Method::MultipleShooting,
                horizon as usize,
                dt,
                &start,
                &goal,
                goal_tolerance,
                duration,
                &options,
            )
        })
        .map_err(|e| match e {
            NmpcError::Input(_) => invalid(e.to_string()),
            other => NlpError::new_err(other.to_string()),
        })?;
    let d = PyDict::new(py);
    d.set_item("solver", solver)?;
    d.set_item("method", "multiple-shooting")?;
    d.set_item("horizon", horizon)?;
    d.set_item("dt", dt)?;
    d.set_item("duration", duration)?;
    d.set_item("goal_tolerance", goal_tolerance)?;
    d.set_item("steps", run.solve_times.len())?;
    d.set_item("goal_time", run.reached_at)?;
    d.set_item("not_optimal", run.not_optimal)?;
    d.set_item("t", arr1(py, &run.t))?;
    d.set_item("x", rows_arr2(py, &run.x, 4))?;
    d.set_item("u", rows_arr2(py, &run.u, 2))?;
    d.set_item("solve_times", arr1(py, &run.solve_times))?;
    d.set_item("transcription_times", arr1(py, &run.transcription_times))?;
    d.set_item("feedback_times", arr1(py, &run.feedback_times))?;
    d.set_item("iterations", usize_arr1(py, &run.iterations))?;
    d.set_item("qp_iterations", usize_arr1(py, &run.qp_iterations))?;
    let (median, p99) = nmpc::median_p99(&run.solve_times);
    d.set_item("solve_time_median", median)?;
    d.set_item("solve_time_p99", p99)?;
    Ok(d)
}
