//! The problem interface: a sparse nonlinear program
//!
//! ```text
//! minimise f(x)  subject to  g_L ≤ g(x) ≤ g_U,  x_L ≤ x ≤ x_U
//! ```
//!
//! with the constraint Jacobian and the Hessian of the Lagrangian as sparse triplets whose
//! structure is given once. Equalities are rows with g_L = g_U; a bound at or beyond ±[`INF`] is
//! absent; a variable with x_L = x_U is fixed.

use thiserror::Error;

/// Bounds at or beyond ±INF are infinite (IPOPT's convention, `nlp_lower_bound_inf`).
pub const INF: f64 = 1e19;

/// A failed callback: its message (e.g. a Python exception's).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{0}")]
pub struct EvalError(pub String);

/// A sparse NLP. Callbacks take `&mut self` so problems can cache and count.
pub trait Nlp {
    /// Number of variables n.
    fn num_variables(&self) -> usize;
    /// Number of constraints m.
    fn num_constraints(&self) -> usize;
    /// Fills the variable bounds (length n) and the constraint bounds (length m).
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]);
    /// Fills the starting point (length n).
    fn initial_point(&self, x: &mut [f64]);
    /// f(x).
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError>;
    /// ∇f(x) (length n).
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError>;
    /// g(x) (length m).
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError>;
    /// (row, column) of every Jacobian entry ∂g_row/∂x_col, in the order of
    /// [`Nlp::jacobian_values`]; duplicates are summed.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// The Jacobian entries at x, in the order of the structure.
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError>;
    /// The entries of the Jacobian that depend on x, into `values`, which holds the result of
    /// an earlier [`Nlp::jacobian_values`] of the same problem (at any x): entries that are
    /// constant (e.g. of linear constraints) may be left as they are. The interior point calls
    /// this at every iterate after one full evaluation per solve. By default the full
    /// evaluation.
    fn jacobian_values_varying(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.jacobian_values(x, values)
    }
    /// Whether the problem gives the Hessian of the Lagrangian ([`Nlp::hessian_structure`],
    /// [`Nlp::hessian_values`]). A problem that returns false need not implement those two:
    /// the interior point then approximates the Hessian by limited-memory BFGS
    /// ([`crate::ipm::Hessian::LimitedMemory`]), as IPOPT's
    /// `hessian_approximation=limited-memory`.
    fn has_hessian(&self) -> bool {
        true
    }
    /// (row, column) with row ≥ column of every entry of the lower triangle of the Hessian of
    /// the Lagrangian σ ∇²f + Σ λ_i ∇²g_i; duplicates are summed. Empty by default (no
    /// Hessian, see [`Nlp::has_hessian`]).
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    /// The Hessian entries at (x, σ = `obj_factor`, λ), in the order of the structure. By
    /// default an error: a problem without a Hessian says so by [`Nlp::has_hessian`].
    fn hessian_values(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let _ = (x, obj_factor, lambda, values);
        Err(EvalError(
            "the problem has no Hessian (its has_hessian() should return false)".into(),
        ))
    }
}

/// A problem's description checked once: sizes, bounds, structures.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Checked {
    pub n: usize,
    pub m: usize,
    pub x_l: Vec<f64>,
    pub x_u: Vec<f64>,
    pub g_l: Vec<f64>,
    pub g_u: Vec<f64>,
    pub x0: Vec<f64>,
    pub jac: Vec<(usize, usize)>,
    pub hess: Vec<(usize, usize)>,
}

impl Checked {
    /// The rows that get a slack: every inequality row (g_L ≠ g_U) in row order, as (row, slack
    /// index) pairs, and for every row its slack index (None for an equality row). The one
    /// slack numbering of the interior point's z = (x, s) and of the SQP's QP variables (d, Δs).
    pub(crate) fn slack_rows(&self) -> (Vec<(usize, usize)>, Vec<Option<usize>>) {
        let mut ineq = Vec::new();
        let mut slack_of_row = vec![None; self.m];
        for i in 0..self.m {
            if self.g_l[i] != self.g_u[i] {
                slack_of_row[i] = Some(ineq.len());
                ineq.push((i, ineq.len()));
            }
        }
        (ineq, slack_of_row)
    }
}

/// Why a problem description is rejected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProblemError {
    /// A bound pair with lower > upper, or a NaN bound.
    #[error("inconsistent bounds: {0}")]
    Bounds(String),
    /// A structure entry out of range or in the upper triangle.
    #[error("bad sparsity structure: {0}")]
    Structure(String),
    /// A non-finite starting point.
    #[error("starting point: {0}")]
    Start(String),
}

pub(crate) fn check(nlp: &dyn Nlp) -> Result<Checked, ProblemError> {
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let (mut x_l, mut x_u) = (vec![-INF; n], vec![INF; n]);
    let (mut g_l, mut g_u) = (vec![-INF; m], vec![INF; m]);
    nlp.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
    for (what, lo, hi) in [("x", &x_l, &x_u), ("g", &g_l, &g_u)] {
        for i in 0..lo.len() {
            if lo[i].is_nan() || hi[i].is_nan() || lo[i] > hi[i] {
                return Err(ProblemError::Bounds(format!(
                    "{what}[{i}]: lower {} > upper {} (or NaN)",
                    lo[i], hi[i]
                )));
            }
        }
    }
    let mut x0 = vec![0.0; n];
    nlp.initial_point(&mut x0);
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return Err(ProblemError::Start(format!("x0[{i}] = {}", x0[i])));
    }
    let jac = nlp.jacobian_structure();
    if let Some(&(r, c)) = jac.iter().find(|(r, c)| *r >= m || *c >= n) {
        return Err(ProblemError::Structure(format!(
            "Jacobian entry ({r}, {c}) outside {m} × {n}"
        )));
    }
    let hess = if nlp.has_hessian() {
        nlp.hessian_structure()
    } else {
        Vec::new()
    };
    if let Some(&(r, c)) = hess.iter().find(|(r, c)| *r >= n || *c >= n || r < c) {
        return Err(ProblemError::Structure(format!(
            "Hessian entry ({r}, {c}) is outside the lower triangle of {n} × {n}"
        )));
    }
    Ok(Checked {
        n,
        m,
        x_l,
        x_u,
        g_l,
        g_u,
        x0,
        jac,
        hess,
    })
}
