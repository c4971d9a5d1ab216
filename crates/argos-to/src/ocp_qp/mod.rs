//! Stage-structured quadratic programs of optimal control (the MPC problems) and their
//! interior-point solver on a Riccati recursion ([`RiccatiQp`]).
//!
//! An [`OcpQp`] over a horizon of N stages, states x_0 … x_N and controls u_0 … u_{N−1}:
//!
//! ```text
//! min  Σ_k ½ x_kᵀ Q_k x_k + u_kᵀ S_k x_k + ½ u_kᵀ R_k u_k + q_kᵀ x_k + r_kᵀ u_k
//! s.t. x_{k+1} = A_k x_k + B_k u_k + c_k          k = 0 … N−1
//!      C_k x_k + D_k u_k ≤ d_k                      k = 0 … N
//!      x_0 given
//! ```
//!
//! Dimensions may vary from stage to stage. The problem is kept in this structure all the way
//! to the linear algebra: each Newton step is one backward Riccati sweep over dense blocks of
//! the stage size and one forward roll-out, so the cost of an iteration is linear in N (as in
//! HPIPM, FATROP and acados), where a general sparse factorisation of the same KKT matrix
//! pays for fill-in and symbolic work. All storage is allocated when the problem and the
//! solver are built; a solve allocates nothing.

mod dense;
mod riccati;

pub use riccati::{QpOptions, QpSolution, QpStatus, RiccatiQp};

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// Why a structured QP could not be set up or solved.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum QpError {
    /// Matrices of the wrong size, a horizon of zero stages, …
    #[error("bad OCP-QP dimensions: {0}")]
    Dimensions(String),
    /// NaN or infinity in the problem data.
    #[error("OCP-QP data not finite: {0}")]
    NotFinite(String),
    /// A reduced Hessian that is not positive definite (the cost is not convex in the controls
    /// once the dynamics are eliminated).
    #[error(
        "OCP-QP not convex at stage {stage}: the reduced control Hessian is not positive definite"
    )]
    NotConvex {
        /// The stage.
        stage: usize,
    },
}

/// One stage of an [`OcpQp`]: its cost, dynamics to the next stage (none for the last) and
/// inequality constraints. `nx` is this stage's state dimension, `nu` its control dimension
/// (0 at the last stage), `nc` its number of inequalities.
#[derive(Debug, Clone, PartialEq)]
pub struct QpStage {
    /// Q_k (nx × nx), symmetric.
    pub q_xx: DMatrix<f64>,
    /// S_k (nu × nx).
    pub s_ux: DMatrix<f64>,
    /// R_k (nu × nu), symmetric.
    pub r_uu: DMatrix<f64>,
    /// q_k (nx).
    pub q: DVector<f64>,
    /// r_k (nu).
    pub r: DVector<f64>,
    /// A_k (nx_{k+1} × nx); empty at the last stage.
    pub a: DMatrix<f64>,
    /// B_k (nx_{k+1} × nu); empty at the last stage.
    pub b: DMatrix<f64>,
    /// c_k (nx_{k+1}); empty at the last stage.
    pub c: DVector<f64>,
    /// C_k (nc × nx).
    pub cx: DMatrix<f64>,
    /// D_k (nc × nu).
    pub du: DMatrix<f64>,
    /// d_k (nc).
    pub d: DVector<f64>,
}

impl QpStage {
    /// A stage of zeros: `nx` states, `nu` controls, `nc` inequalities, `nx_next` states at the
    /// next stage (0 for the last stage).
    pub fn zeros(nx: usize, nu: usize, nc: usize, nx_next: usize) -> QpStage {
        QpStage {
            q_xx: DMatrix::zeros(nx, nx),
            s_ux: DMatrix::zeros(nu, nx),
            r_uu: DMatrix::zeros(nu, nu),
            q: DVector::zeros(nx),
            r: DVector::zeros(nu),
            a: DMatrix::zeros(nx_next, nx),
            b: DMatrix::zeros(nx_next, nu),
            c: DVector::zeros(nx_next),
            cx: DMatrix::zeros(nc, nx),
            du: DMatrix::zeros(nc, nu),
            d: DVector::zeros(nc),
        }
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        self.q_xx.nrows()
    }

    /// Control dimension.
    pub fn nu(&self) -> usize {
        self.r_uu.nrows()
    }

    /// Number of inequalities.
    pub fn nc(&self) -> usize {
        self.d.len()
    }
}

/// A stage-structured QP: N + 1 stages (the last one without controls or dynamics) and the
/// initial state.
#[derive(Debug, Clone, PartialEq)]
pub struct OcpQp {
    /// Stages 0 … N.
    pub stages: Vec<QpStage>,
    /// The initial state x_0.
    pub x0: DVector<f64>,
}

impl OcpQp {
    /// A problem of zeros with `dims[k] = (nx, nu, nc)` for stages k = 0 … N (the last with
    /// nu = 0).
    pub fn zeros(dims: &[(usize, usize, usize)]) -> Result<OcpQp, QpError> {
        if dims.len() < 2 {
            return Err(QpError::Dimensions(
                "a horizon needs at least one stage and the terminal stage".into(),
            ));
        }
        let n = dims.len() - 1;
        if dims[n].1 != 0 {
            return Err(QpError::Dimensions(
                "the terminal stage has no controls".into(),
            ));
        }
        let stages = (0..=n)
            .map(|k| {
                let (nx, nu, nc) = dims[k];
                let next = if k < n { dims[k + 1].0 } else { 0 };
                QpStage::zeros(nx, nu, nc, next)
            })
            .collect();
        Ok(OcpQp {
            stages,
            x0: DVector::zeros(dims[0].0),
        })
    }

    /// The horizon N (number of control stages).
    pub fn horizon(&self) -> usize {
        self.stages.len() - 1
    }

    /// Checks sizes and finiteness.
    pub fn validate(&self) -> Result<(), QpError> {
        let n = self.horizon();
        if self.stages.len() < 2 {
            return Err(QpError::Dimensions("empty horizon".into()));
        }
        if self.x0.len() != self.stages[0].nx() {
            return Err(QpError::Dimensions(format!(
                "x0 has {} entries, stage 0 has {} states",
                self.x0.len(),
                self.stages[0].nx()
            )));
        }
        for (k, st) in self.stages.iter().enumerate() {
            let (nx, nu, nc) = (st.nx(), st.nu(), st.nc());
            let next = if k < n { self.stages[k + 1].nx() } else { 0 };
            let shapes = [
                ("Q", st.q_xx.shape(), (nx, nx)),
                ("S", st.s_ux.shape(), (nu, nx)),
                ("q", (st.q.len(), 1), (nx, 1)),
                ("r", (st.r.len(), 1), (nu, 1)),
                ("A", st.a.shape(), (next, nx)),
                ("B", st.b.shape(), (next, nu)),
                ("c", (st.c.len(), 1), (next, 1)),
                ("C", st.cx.shape(), (nc, nx)),
                ("D", st.du.shape(), (nc, nu)),
            ];
            for (name, got, want) in shapes {
                if got != want {
                    return Err(QpError::Dimensions(format!(
                        "stage {k}: {name} is {got:?}, expected {want:?}"
                    )));
                }
            }
            if k == n && nu != 0 {
                return Err(QpError::Dimensions(
                    "the terminal stage has no controls".into(),
                ));
            }
            // NaN and ±∞ survive a sum (so does an overflow of values near f64::MAX, also
            // refused): one pass the compiler vectorises instead of a test per entry.
            let sum = [&st.q_xx, &st.s_ux, &st.r_uu, &st.a, &st.b, &st.cx, &st.du]
                .iter()
                .map(|m| m.as_slice().iter().sum::<f64>())
                .sum::<f64>()
                + [&st.q, &st.r, &st.c]
                    .iter()
                    .map(|v| v.as_slice().iter().sum::<f64>())
                    .sum::<f64>();
            if !sum.is_finite() {
                return Err(QpError::NotFinite(format!("stage {k}")));
            }
            // A row without a bound is left out, not given d = ∞.
            if !st.d.as_slice().iter().sum::<f64>().is_finite() {
                return Err(QpError::NotFinite(format!("stage {k}: d")));
            }
        }
        if self.x0.iter().any(|v| !v.is_finite()) {
            return Err(QpError::NotFinite("x0".into()));
        }
        Ok(())
    }
}

/// An [`OcpQp`] as one QP in z = (x_1 … x_N, u_0 … u_{N−1}) (x_0 is data), for a general QP
/// solver (a reference, or a replay of an MPC's problem): minimise ½ zᵀ P z + qᵀ z + constant
/// subject to A z = b (the dynamics) and G z ≤ h. Matrices as (row, column, value) triplets,
/// P's upper triangle only.
#[derive(Debug, Clone, PartialEq)]
pub struct StackedQp {
    /// Number of variables.
    pub n: usize,
    /// P, upper triangle.
    pub p: Vec<(usize, usize, f64)>,
    /// q.
    pub q: Vec<f64>,
    /// The terms of the objective in x_0 alone.
    pub constant: f64,
    /// A (dynamics, one row per state of x_1 … x_N).
    pub a: Vec<(usize, usize, f64)>,
    /// b.
    pub b: Vec<f64>,
    /// G (the inequalities of every stage).
    pub g: Vec<(usize, usize, f64)>,
    /// h.
    pub h: Vec<f64>,
}

impl OcpQp {
    /// The problem as one QP ([`StackedQp`]).
    pub fn stacked(&self) -> StackedQp {
        let n = self.horizon();
        let nx: Vec<usize> = self.stages.iter().map(|s| s.nx()).collect();
        let nu: Vec<usize> = self.stages.iter().map(|s| s.nu()).collect();
        // Offsets: the states x_1 … x_N first, then the controls.
        let mut xo = vec![0; n + 1];
        let mut off = 0;
        for k in 1..=n {
            xo[k] = off;
            off += nx[k];
        }
        let mut uo = vec![0; n];
        for k in 0..n {
            uo[k] = off;
            off += nu[k];
        }
        let mut out = StackedQp {
            n: off,
            p: Vec::new(),
            q: vec![0.0; off],
            constant: 0.0,
            a: Vec::new(),
            b: Vec::new(),
            g: Vec::new(),
            h: Vec::new(),
        };
        let push = |t: &mut Vec<(usize, usize, f64)>,
                    r0: usize,
                    c0: usize,
                    m: &DMatrix<f64>,
                    s: f64,
                    upper: bool| {
            for c in 0..m.ncols() {
                for r in 0..m.nrows() {
                    let v = m[(r, c)];
                    if v != 0.0 && (!upper || r0 + r <= c0 + c) {
                        t.push((r0 + r, c0 + c, s * v));
                    }
                }
            }
        };
        let x0 = &self.x0;
        for k in 0..=n {
            let st = &self.stages[k];
            if k > 0 {
                push(&mut out.p, xo[k], xo[k], &st.q_xx, 1.0, true);
                out.q[xo[k]..xo[k] + nx[k]].copy_from_slice(st.q.as_slice());
            } else {
                out.constant = 0.5 * x0.dot(&(&st.q_xx * x0)) + st.q.dot(x0);
            }
            if k < n {
                push(&mut out.p, uo[k], uo[k], &st.r_uu, 1.0, true);
                let mut r = st.r.clone();
                if k > 0 {
                    push(&mut out.p, xo[k], uo[k], &st.s_ux.transpose(), 1.0, true);
                } else {
                    r += &st.s_ux * x0;
                }
                out.q[uo[k]..uo[k] + nu[k]].copy_from_slice(r.as_slice());
                // x_{k+1} − A x_k − B u_k = c (+ A x_0 at k = 0).
                let row = out.b.len();
                let m = nx[k + 1];
                push(
                    &mut out.a,
                    row,
                    xo[k + 1],
                    &DMatrix::identity(m, m),
                    1.0,
                    false,
                );
                push(&mut out.a, row, uo[k], &st.b, -1.0, false);
                let mut rhs = st.c.clone();
                if k > 0 {
                    push(&mut out.a, row, xo[k], &st.a, -1.0, false);
                } else {
                    rhs += &st.a * x0;
                }
                out.b.extend(rhs.iter());
            }
            let row = out.h.len();
            let mut h = st.d.clone();
            if k > 0 {
                push(&mut out.g, row, xo[k], &st.cx, 1.0, false);
            } else {
                h -= &st.cx * x0;
            }
            if k < n {
                push(&mut out.g, row, uo[k], &st.du, 1.0, false);
            }
            out.h.extend(h.iter());
        }
        out
    }
}

#[cfg(test)]
mod tests;
