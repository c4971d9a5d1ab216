//! Sequential quadratic programming on any [`Nlp`], with a real-time-iteration mode for NMPC.
//!
//! Each SQP iteration linearises the problem at the iterate (x, λ) and solves the QP
//!
//! ```text
//! minimise ½ dᵀ (W + δ_w I) d + ∇f(x)ᵀ d
//! subject to g_L ≤ g(x) + J(x) d ≤ g_U,  x_L ≤ x + d ≤ x_U
//! ```
//!
//! with W = ∇²f + Σ λᵢ ∇²gᵢ the exact Hessian of the Lagrangian. δ_w ≥ 0 convexifies the QP:
//! the KKT matrix `[W + δ_w I, Jᵀ; J, 0]` is factored ([`Kkt`], QDLDL with AMD ordering) and
//! δ_w raised (IPOPT's rule, as in [`crate::ipm`]) until its inertia is (n + n_s, m, 0), i.e.
//! W + δ_w I is positive definite on the null space of the equality rows. The QP is solved by a
//! primal-dual interior point with Mehrotra's predictor–corrector on the *same* [`Kkt`] (the
//! same pattern, so its symbolic factorisation is computed once per problem and kept across
//! QP iterations and SQP iterations). The step is globalised by a backtracking line search on
//! the ℓ1 merit function φ(x) = f(x) + ν ‖viol g(x)‖₁ with a second-order correction (the QP
//! solved again with the constraint values at the trial point) against the Maratos effect.
//!
//! Variables of the QP are relative: the step d, and for every inequality row the change Δs of
//! its slack s = clamp(g, g_L, g_U) (so that the regularisation δ_w vanishes at a solution).
//! Fixed variables (x_L = x_U) never move (d = x_L − x, no barrier).
//!
//! **Real-time iteration** ([`Sqp::prepare`], [`Sqp::feedback`]; Diehl, Bock & Schlöder 2005):
//! one QP per control step, linearised at the shifted previous solution. With the measured
//! state entering as the fixed first node of a transcription (initial-value embedding), the
//! linearisation does not depend on the measurement: [`Sqp::prepare`] evaluates the derivatives,
//! assembles and convexifies the QP before the measurement arrives; [`Sqp::feedback`] reads the
//! new bounds (the measured state), solves the QP and takes the full step. The structure never
//! changes, so everything symbolic is built once in [`Sqp::new`].

use std::time::Instant;

use serde::Serialize;

use crate::ipm::filter::{self, Filter};
use crate::ipm::{Status, WarmStart, push_inside};
use crate::kkt::{Kkt, KktOptions};
use crate::nlp::{INF, Nlp, ProblemError, check};
use crate::vector::{finite, norm_inf};

/// Options of the QP interior point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QpOptions {
    /// Tolerance on the dual and primal residuals (relative to max(1, ‖q‖∞), max(1, ‖b‖∞))
    /// and on the mean complementarity μ.
    pub tol: f64,
    /// Iteration limit.
    pub max_iter: usize,
}

impl Default for QpOptions {
    fn default() -> Self {
        QpOptions {
            tol: 1e-10,
            max_iter: 100,
        }
    }
}

/// Options of the SQP method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SqpOptions {
    /// Tolerance on the scaled KKT error: stationarity, constraint violation, complementarity
    /// (the same measure as [`crate::ipm`]'s with μ = 0).
    pub tol: f64,
    /// SQP iteration limit.
    pub max_iter: usize,
    /// The QP solver's options.
    pub qp: QpOptions,
    /// The Hessian of the QPs.
    pub hessian: HessianApproximation,
    /// The globalisation of the SQP step.
    pub globalisation: Globalisation,
    /// Try a second-order correction when the full step is rejected.
    pub second_order_correction: bool,
    /// Print one line per iteration to stderr.
    pub verbose: bool,
    /// Start from this primal-dual point instead of the problem's initial point.
    pub warm_start: Option<WarmStart>,
}

impl Default for SqpOptions {
    fn default() -> Self {
        SqpOptions {
            tol: 1e-8,
            max_iter: 200,
            qp: QpOptions::default(),
            hessian: HessianApproximation::Exact,
            globalisation: Globalisation::Filter,
            second_order_correction: true,
            verbose: false,
            warm_start: None,
        }
    }
}

/// The Hessian W of the QP sub-problems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HessianApproximation {
    /// The exact Hessian of the Lagrangian ∇²f + Σ λᵢ ∇²gᵢ (convexified if needed).
    Exact,
    /// ∇²f alone, the constraints' curvature dropped: for a (convex) least-squares objective
    /// this is the generalised Gauss–Newton Hessian of NMPC practice (cheaper, positive
    /// semi-definite, only linear convergence).
    ObjectiveOnly,
}

/// How the SQP step is globalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Globalisation {
    /// The filter line search of Wächter & Biegler (2005) on (‖viol g‖₁, f), falling back to
    /// the ℓ1 merit function when the filter rejects every step.
    Filter,
    /// Backtracking on the ℓ1 exact penalty function f + ν ‖viol g‖₁.
    L1Merit,
}

/// How a QP solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum QpStatus {
    /// Residuals and complementarity below the tolerance.
    Optimal,
    /// The iteration limit was reached.
    MaxIterations,
    /// The iterates grew without bound (‖·‖∞ > 1e14): the QP is infeasible or unbounded.
    InfeasibleOrUnbounded,
    /// The KKT matrix could not be factored with the right inertia.
    Singular,
    /// A NaN or infinity appeared.
    InvalidNumber,
}

/// Why the SQP method stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", content = "message", rename_all = "snake_case")]
pub enum SqpStatus {
    /// The KKT error is below `tol`.
    Optimal,
    /// The iteration limit was reached.
    MaxIterations,
    /// No step length gave sufficient decrease of the merit function.
    LineSearchFailed,
    /// A QP sub-problem was not solved.
    QpFailed(QpStatus),
    /// The Hessian could not be convexified (δ_w > 1e40).
    StepComputationFailed,
    /// The iterates grow without bound (‖x‖∞ > 1e20).
    Diverging,
    /// A callback returned NaN or infinity at an iterate.
    InvalidNumber(String),
    /// A callback failed at an iterate.
    CallbackFailed(String),
}

impl SqpStatus {
    /// The reason as the interior point's [`Status`] where both solvers have it (optimal,
    /// max_iterations, step_computation_failed, diverging, invalid_number, callback_failed);
    /// None for the SQP's own, `LineSearchFailed` and `QpFailed`.
    pub fn as_status(&self) -> Option<Status> {
        match self {
            SqpStatus::Optimal => Some(Status::Optimal),
            SqpStatus::MaxIterations => Some(Status::MaxIterations),
            SqpStatus::StepComputationFailed => Some(Status::StepComputationFailed),
            SqpStatus::Diverging => Some(Status::Diverging),
            SqpStatus::InvalidNumber(m) => Some(Status::InvalidNumber(m.clone())),
            SqpStatus::CallbackFailed(m) => Some(Status::CallbackFailed(m.clone())),
            SqpStatus::LineSearchFailed | SqpStatus::QpFailed(_) => None,
        }
    }

    /// The status's snake-case name, as serde writes it: [`Status::name`] for a reason the
    /// interior point shares (one spelling for both solvers), else `"line_search_failed"` or
    /// `"qp_failed"`.
    pub fn name(&self) -> &'static str {
        match (self.as_status(), self) {
            (Some(s), _) => s.name(),
            (None, SqpStatus::QpFailed(_)) => "qp_failed",
            (None, _) => "line_search_failed",
        }
    }
}

/// Why an SQP solve or a real-time iteration could not run.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SqpError {
    /// The problem description is invalid.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A callback failed or returned NaN at the starting point (or, in a real-time iteration,
    /// at the linearisation point).
    #[error("at the starting point: {0}")]
    Start(String),
    /// The problem handed to a solver built for another one: sizes, structures or the set of
    /// equality rows differ.
    #[error("the problem's structure changed: {0}")]
    StructureChanged(String),
    /// An option is out of range.
    #[error("invalid option: {0}")]
    Options(String),
    /// A warm start of the wrong lengths or with non-finite entries.
    #[error("warm start: {0}")]
    WarmStart(String),
    /// [`Sqp::feedback`] without a [`Sqp::prepare`] since the last step.
    #[error("feedback called without prepare")]
    NotPrepared,
}

/// What one SQP iteration did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SqpIterationLog {
    /// f(x) at the start of the iteration.
    pub objective: f64,
    /// Largest constraint violation.
    pub primal_infeasibility: f64,
    /// Scaled ‖∇L‖∞.
    pub dual_infeasibility: f64,
    /// Scaled complementarity.
    pub complementarity: f64,
    /// Step length taken.
    pub alpha: f64,
    /// Hessian regularisation δ_w.
    pub delta_w: f64,
    /// Interior-point iterations of the QP (both QPs with a second-order correction).
    pub qp_iterations: usize,
    /// ℓ1 penalty ν of the merit function.
    pub penalty: f64,
    /// Whether the accepted step is a second-order correction.
    pub second_order_correction: bool,
}

/// The result of an SQP solve: the fields of the interior point's [`crate::Solution`], with the
/// same names and meanings, the SQP's [`SqpStatus`] and log, and its QP iterations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SqpSolution {
    /// Why it stopped.
    pub status: SqpStatus,
    /// The last iterate.
    pub x: Vec<f64>,
    /// Constraint multipliers (the Lagrangian is f + λᵀg, as in [`crate::ipm`]).
    pub lambda: Vec<f64>,
    /// Multipliers of the lower variable bounds (≥ 0).
    pub z_lower: Vec<f64>,
    /// Multipliers of the upper variable bounds (≥ 0).
    pub z_upper: Vec<f64>,
    /// f(x).
    pub objective: f64,
    /// g(x).
    pub constraints: Vec<f64>,
    /// Largest violation of a constraint or variable bound.
    pub max_violation: f64,
    /// SQP iterations.
    pub iterations: usize,
    /// QP interior-point iterations, in total.
    pub qp_iterations: usize,
    /// Per-iteration log.
    pub log: Vec<SqpIterationLog>,
    /// Wall-clock time of the solve \[s\].
    pub solve_time: f64,
    /// Of which in callbacks \[s\].
    pub callback_time: f64,
    /// Of which in KKT factorisations and solves \[s\].
    pub linear_solver_time: f64,
}

/// What one real-time iteration did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RtiStep {
    /// How the QP ended (the step is taken only if `Optimal`).
    pub qp_status: QpStatus,
    /// Its interior-point iterations.
    pub qp_iterations: usize,
    /// Hessian regularisation δ_w of the QP.
    pub delta_w: f64,
    /// KKT error (max of the scaled stationarity, violation and complementarity) at the
    /// linearisation point, with the multipliers it was shifted with.
    pub kkt_error: f64,
    /// Wall-clock time of [`Sqp::prepare`] \[s\].
    pub preparation_time: f64,
    /// Wall-clock time of [`Sqp::feedback`] \[s\].
    pub feedback_time: f64,
}

/// The primal-dual iterate of an [`Sqp`], mutable (e.g. to shift it between NMPC steps).
pub struct IterateMut<'a> {
    /// Variables.
    pub x: &'a mut [f64],
    /// Constraint multipliers.
    pub lambda: &'a mut [f64],
    /// Lower-bound multipliers.
    pub z_lower: &'a mut [f64],
    /// Upper-bound multipliers.
    pub z_upper: &'a mut [f64],
}

/// Σ of the fixed variables: their step is ~1e-20 and is then set to 0 exactly.
const FIX_SIGMA: f64 = 1e20;
/// Regularisation of the constraint block (removed from the steps by iterative refinement).
const DELTA_C: f64 = 1e-9;

/// The convex QP  min ½ zᵀ(H + δ_w I)z + qᵀz  s.t.  A z = b,  l ≤ z ≤ u  over z = (d, Δs),
/// with A = [J, −I_ineq], and its primal-dual interior point (Mehrotra predictor–corrector).
struct Qp {
    n: usize,
    nz: usize,
    m: usize,
    kkt: Kkt,
    hess: Vec<(usize, usize)>,
    jac: Vec<(usize, usize)>,
    ineq: Vec<(usize, usize)>,
    /// KKT input values: the Hessian entries, the Jacobian entries, the slack entries (−1).
    input: Vec<f64>,
    n_hess: usize,
    n_jac: usize,
    delta_w: f64,
    q: Vec<f64>,
    b: Vec<f64>,
    l: Vec<f64>,
    u: Vec<f64>,
    has_l: Vec<bool>,
    has_u: Vec<bool>,
    fixed: Vec<bool>,
    /// Iterate.
    z: Vec<f64>,
    y: Vec<f64>,
    vl: Vec<f64>,
    vu: Vec<f64>,
    /// Scratch.
    sigma: Vec<f64>,
    rd: Vec<f64>,
    rp: Vec<f64>,
    rhs: Vec<f64>,
    dz_aff: Vec<f64>,
    dvl_aff: Vec<f64>,
    dvu_aff: Vec<f64>,
    dvl: Vec<f64>,
    dvu: Vec<f64>,
    /// Time in factorisations and solves \[s\].
    linear_time: f64,
}

impl Qp {
    fn new(
        n: usize,
        m: usize,
        hess: Vec<(usize, usize)>,
        jac: Vec<(usize, usize)>,
        ineq: Vec<(usize, usize)>,
    ) -> Qp {
        let ns = ineq.len();
        let nz = n + ns;
        let (kkt, layout) = Kkt::new(n, ns, m, &hess, &jac, &ineq, &KktOptions::default());
        let mut input = vec![0.0; layout.hess + layout.jac + ns];
        input[layout.hess + layout.jac..].fill(-1.0);
        Qp {
            n,
            nz,
            m,
            kkt,
            n_hess: layout.hess,
            n_jac: layout.jac,
            hess,
            jac,
            ineq,
            input,
            delta_w: 0.0,
            q: vec![0.0; nz],
            b: vec![0.0; m],
            l: vec![0.0; nz],
            u: vec![0.0; nz],
            has_l: vec![false; nz],
            has_u: vec![false; nz],
            fixed: vec![false; nz],
            z: vec![0.0; nz],
            y: vec![0.0; m],
            vl: vec![0.0; nz],
            vu: vec![0.0; nz],
            sigma: vec![0.0; nz],
            rd: vec![0.0; nz],
            rp: vec![0.0; m],
            rhs: vec![0.0; nz + m],
            dz_aff: vec![0.0; nz],
            dvl_aff: vec![0.0; nz],
            dvu_aff: vec![0.0; nz],
            dvl: vec![0.0; nz],
            dvu: vec![0.0; nz],
            linear_time: 0.0,
        }
    }

    fn jac_values(&self) -> &[f64] {
        &self.input[self.n_hess..self.n_hess + self.n_jac]
    }

    /// out = (H + δ_w I) z.
    fn h_times(&self, z: &[f64], out: &mut [f64]) {
        for i in 0..self.nz {
            out[i] = self.delta_w * z[i];
        }
        for (k, &(r, c)) in self.hess.iter().enumerate() {
            let v = self.input[k];
            out[r] += v * z[c];
            if r != c {
                out[c] += v * z[r];
            }
        }
    }

    /// out = A z.
    fn a_times(&self, z: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        let jv = self.jac_values();
        for (k, &(r, c)) in self.jac.iter().enumerate() {
            out[r] += jv[k] * z[c];
        }
        for &(row, s) in &self.ineq {
            out[row] -= z[self.n + s];
        }
    }

    /// out += Aᵀ y.
    fn add_at_times(&self, y: &[f64], out: &mut [f64]) {
        let jv = self.jac_values();
        for (k, &(r, c)) in self.jac.iter().enumerate() {
            out[c] += jv[k] * y[r];
        }
        for &(row, s) in &self.ineq {
            out[self.n + s] -= y[row];
        }
    }

    /// Loads the Hessian and Jacobian values into the KKT matrix.
    fn load_matrix(&mut self) {
        self.kkt.set(&self.input);
    }

    /// The smallest δ_w ≥ 0 (IPOPT's inertia-correction rule, starting from `last`) with which
    /// [W + δ_w I, Aᵀ; A, −δ_c I] has n_z positive pivots (fixed variables eliminated by a huge
    /// diagonal). Returns false if none up to 1e40 works.
    fn convexify(&mut self, last: &mut f64) -> bool {
        let t = Instant::now();
        for i in 0..self.nz {
            self.sigma[i] = if self.fixed[i] { FIX_SIGMA } else { 0.0 };
        }
        let nz = self.nz;
        let mut delta = 0.0;
        let mut ok = matches!(self.kkt.factor(&self.sigma, 0.0, DELTA_C), Some(p) if p == nz);
        if !ok {
            delta = if *last == 0.0 {
                1e-4
            } else {
                (*last / 3.0).max(1e-20)
            };
            let grow = if *last == 0.0 { 100.0 } else { 8.0 };
            while delta <= 1e40 {
                if matches!(self.kkt.factor(&self.sigma, delta, DELTA_C), Some(p) if p == nz) {
                    ok = true;
                    *last = delta;
                    break;
                }
                delta *= grow;
            }
        }
        self.delta_w = if ok { delta } else { 0.0 };
        self.linear_time += t.elapsed().as_secs_f64();
        ok
    }

    /// The residuals at the iterate: r_d = (H + δ_w I) z + q + Aᵀy − v_L + v_U (0 on fixed
    /// variables), r_p = A z − b; returns the mean complementarity μ and the number of bounds.
    fn residuals(&mut self) -> (f64, usize) {
        let mut rd = std::mem::take(&mut self.rd);
        let mut rp = std::mem::take(&mut self.rp);
        self.h_times(&self.z, &mut rd);
        self.add_at_times(&self.y, &mut rd);
        for i in 0..self.nz {
            rd[i] += self.q[i] - self.vl[i] + self.vu[i];
            if self.fixed[i] {
                rd[i] = 0.0;
            }
        }
        self.a_times(&self.z, &mut rp);
        for i in 0..self.m {
            rp[i] -= self.b[i];
        }
        self.rd = rd;
        self.rp = rp;
        let (mut sum, mut nb) = (0.0, 0);
        for i in 0..self.nz {
            if self.has_l[i] {
                sum += (self.z[i] - self.l[i]) * self.vl[i];
                nb += 1;
            }
            if self.has_u[i] {
                sum += (self.u[i] - self.z[i]) * self.vu[i];
                nb += 1;
            }
        }
        (if nb > 0 { sum / nb as f64 } else { 0.0 }, nb)
    }

    /// The largest α ≤ 1 keeping gaps and multipliers non-negative along (dz, dv_L, dv_U).
    fn max_step(&self, dz: &[f64], dvl: &[f64], dvu: &[f64]) -> f64 {
        let mut a = 1.0f64;
        for i in 0..self.nz {
            if self.has_l[i] {
                let t = self.z[i] - self.l[i];
                if dz[i] < 0.0 {
                    a = a.min(-t / dz[i]);
                }
                if dvl[i] < 0.0 {
                    a = a.min(-self.vl[i] / dvl[i]);
                }
            }
            if self.has_u[i] {
                let t = self.u[i] - self.z[i];
                if dz[i] > 0.0 {
                    a = a.min(t / dz[i]);
                }
                if dvu[i] < 0.0 {
                    a = a.min(-self.vu[i] / dvu[i]);
                }
            }
        }
        a
    }

    /// Factors the Newton matrix at the iterate; a wrong inertia (which the convexification
    /// should exclude, but rounding may not) is fixed by an extra shift that the iterative
    /// refinement then removes from the step.
    fn factor_newton(&mut self) -> Option<f64> {
        for i in 0..self.nz {
            self.sigma[i] = if self.fixed[i] {
                FIX_SIGMA
            } else {
                let mut s = 0.0;
                if self.has_l[i] {
                    s += self.vl[i] / (self.z[i] - self.l[i]);
                }
                if self.has_u[i] {
                    s += self.vu[i] / (self.u[i] - self.z[i]);
                }
                s
            };
        }
        let mut extra = 0.0;
        loop {
            if matches!(self.kkt.factor(&self.sigma, self.delta_w + extra, DELTA_C), Some(p) if p == self.nz)
            {
                return Some(extra);
            }
            extra = if extra == 0.0 { 1e-10 } else { extra * 100.0 };
            if extra > 1e-2 {
                return None;
            }
        }
    }

    /// Solves the QP from the interior start (z = 0 pushed inside its bounds, v = 1).
    fn solve(&mut self, opts: &QpOptions) -> (QpStatus, usize) {
        let t_lin = Instant::now();
        let (nz, m) = (self.nz, self.m);
        for i in 0..nz {
            self.z[i] = if self.fixed[i] {
                self.l[i]
            } else {
                push_inside(
                    0.0,
                    self.l[i],
                    self.u[i],
                    self.has_l[i],
                    self.has_u[i],
                    1e-2,
                )
            };
            self.vl[i] = if self.has_l[i] { 1.0 } else { 0.0 };
            self.vu[i] = if self.has_u[i] { 1.0 } else { 0.0 };
        }
        self.y.fill(0.0);
        let q_scale = norm_inf(&self.q).max(1.0);
        let b_scale = norm_inf(&self.b).max(1.0);
        let mut status = QpStatus::MaxIterations;
        let mut iter = 0;
        loop {
            let (mu, nb) = self.residuals();
            let (rd, rp) = (norm_inf(&self.rd), norm_inf(&self.rp));
            if !(rd.is_finite() && rp.is_finite() && mu.is_finite()) {
                status = QpStatus::InvalidNumber;
                break;
            }
            if rd <= opts.tol * q_scale && rp <= opts.tol * b_scale && mu <= opts.tol {
                status = QpStatus::Optimal;
                break;
            }
            if iter >= opts.max_iter {
                break;
            }
            if norm_inf(&self.z)
                .max(norm_inf(&self.y))
                .max(norm_inf(&self.vl))
                .max(norm_inf(&self.vu))
                > 1e14
            {
                status = QpStatus::InfeasibleOrUnbounded;
                break;
            }
            let Some(_) = self.factor_newton() else {
                status = QpStatus::Singular;
                break;
            };
            // Predictor (affine scaling): rhs = (−(H z + q + Aᵀy), −r_p).
            for i in 0..nz {
                self.rhs[i] = if self.fixed[i] {
                    0.0
                } else {
                    -self.rd[i] - self.vl[i] + self.vu[i]
                };
            }
            for i in 0..m {
                self.rhs[nz + i] = -self.rp[i];
            }
            let dw = self.delta_w;
            self.kkt.solve(&self.sigma, dw, &mut self.rhs);
            for i in 0..nz {
                let dz = if self.fixed[i] { 0.0 } else { self.rhs[i] };
                self.dz_aff[i] = dz;
                self.dvl_aff[i] = if self.has_l[i] {
                    -self.vl[i] - self.vl[i] / (self.z[i] - self.l[i]) * dz
                } else {
                    0.0
                };
                self.dvu_aff[i] = if self.has_u[i] {
                    -self.vu[i] + self.vu[i] / (self.u[i] - self.z[i]) * dz
                } else {
                    0.0
                };
            }
            let (mut dz_rhs, mut dvl, mut dvu) = (
                std::mem::take(&mut self.rhs),
                std::mem::take(&mut self.dvl),
                std::mem::take(&mut self.dvu),
            );
            if nb > 0 {
                let a_aff = self.max_step(&self.dz_aff, &self.dvl_aff, &self.dvu_aff);
                let mut mu_aff = 0.0;
                for i in 0..nz {
                    let d = self.dz_aff[i];
                    if self.has_l[i] {
                        mu_aff += (self.z[i] - self.l[i] + a_aff * d)
                            * (self.vl[i] + a_aff * self.dvl_aff[i]);
                    }
                    if self.has_u[i] {
                        mu_aff += (self.u[i] - self.z[i] - a_aff * d)
                            * (self.vu[i] + a_aff * self.dvu_aff[i]);
                    }
                }
                mu_aff /= nb as f64;
                let centring = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
                // Corrector: complementarity targets σμ with Mehrotra's second-order term.
                for i in 0..nz {
                    if self.fixed[i] {
                        dz_rhs[i] = 0.0;
                        continue;
                    }
                    let d = self.dz_aff[i];
                    let mut r = -self.rd[i];
                    if self.has_l[i] {
                        let t = self.z[i] - self.l[i];
                        let rl = centring * mu - t * self.vl[i] - d * self.dvl_aff[i];
                        r += rl / t;
                        dvl[i] = rl;
                    }
                    if self.has_u[i] {
                        let t = self.u[i] - self.z[i];
                        let ru = centring * mu - t * self.vu[i] + d * self.dvu_aff[i];
                        r -= ru / t;
                        dvu[i] = ru;
                    }
                    dz_rhs[i] = r;
                }
                for i in 0..m {
                    dz_rhs[nz + i] = -self.rp[i];
                }
                self.kkt.solve(&self.sigma, dw, &mut dz_rhs);
                for i in 0..nz {
                    if self.fixed[i] {
                        dz_rhs[i] = 0.0;
                    }
                    let d = dz_rhs[i];
                    dvl[i] = if self.has_l[i] {
                        (dvl[i] - self.vl[i] * d) / (self.z[i] - self.l[i])
                    } else {
                        0.0
                    };
                    dvu[i] = if self.has_u[i] {
                        (dvu[i] + self.vu[i] * d) / (self.u[i] - self.z[i])
                    } else {
                        0.0
                    };
                }
            } else {
                // No bounds: the equality-constrained QP is solved by the one Newton step.
                dvl.fill(0.0);
                dvu.fill(0.0);
            }
            let alpha = if nb > 0 {
                let a_max = self.max_step(&dz_rhs[..nz], &dvl, &dvu);
                if a_max >= 1.0 { 1.0 } else { 0.995 * a_max }
            } else {
                1.0
            };
            for i in 0..nz {
                self.z[i] += alpha * dz_rhs[i];
                self.vl[i] += alpha * dvl[i];
                self.vu[i] += alpha * dvu[i];
            }
            for i in 0..m {
                self.y[i] += alpha * dz_rhs[nz + i];
            }
            // Exact feasibility of the gaps against rounding.
            for i in 0..nz {
                if self.has_l[i] && self.z[i] <= self.l[i] {
                    self.z[i] = self.l[i] + 1e-300_f64.max(1e-16 * self.l[i].abs());
                }
                if self.has_u[i] && self.z[i] >= self.u[i] {
                    self.z[i] = self.u[i] - 1e-300_f64.max(1e-16 * self.u[i].abs());
                }
            }
            self.rhs = dz_rhs;
            self.dvl = dvl;
            self.dvu = dvu;
            iter += 1;
        }
        self.linear_time += t_lin.elapsed().as_secs_f64();
        (status, iter)
    }
}

/// The θ thresholds of the filter line search: of the switching rule and the upper limit.
#[derive(Clone, Copy)]
struct Thresholds {
    theta_min: f64,
    theta_max: f64,
}

/// Evaluations at the iterate.
struct Evals {
    f: f64,
    grad: Vec<f64>,
    g: Vec<f64>,
    jac: Vec<f64>,
    hess: Vec<f64>,
}

/// An SQP solver bound to one problem structure: the checked description, the KKT pattern with
/// its symbolic factorisation, the QP work space and the primal-dual iterate, all kept between
/// solves and real-time iterations.
pub struct Sqp {
    options: SqpOptions,
    n: usize,
    m: usize,
    x_l: Vec<f64>,
    x_u: Vec<f64>,
    g_l: Vec<f64>,
    g_u: Vec<f64>,
    slack_of_row: Vec<Option<usize>>,
    qp: Qp,
    x: Vec<f64>,
    lambda: Vec<f64>,
    z_lower: Vec<f64>,
    z_upper: Vec<f64>,
    ev: Evals,
    /// Trial point scratch: x, g.
    x_trial: Vec<f64>,
    g_trial: Vec<f64>,
    /// The QP solution saved while a second-order correction is tried.
    saved: (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
    b_saved: Vec<f64>,
    delta_w_last: f64,
    penalty: f64,
    callback_time: f64,
    /// ∇L scratch of the KKT error.
    grad_l: Vec<f64>,
    /// Zero multipliers (the objective-only Hessian).
    zero_m: Vec<f64>,
    /// Whether [`Sqp::prepare`] ran since the last step; the fixed-variable flags, δ_w (NaN
    /// if the convexification failed) and the time of that preparation.
    prepared: bool,
    prepared_fixed: Vec<bool>,
    prepared_delta: f64,
    prepared_time: f64,
}

impl Sqp {
    /// Checks `nlp`, builds the KKT pattern and the QP work space, and sets the iterate to
    /// `options.warm_start` or the problem's initial point.
    pub fn new(nlp: &dyn Nlp, options: SqpOptions) -> Result<Sqp, SqpError> {
        validate(&options)?;
        let c = check(nlp)?;
        let (n, m) = (c.n, c.m);
        let (ineq, slack_of_row) = c.slack_rows();
        let (nh, nj) = (c.hess.len(), c.jac.len());
        let qp = Qp::new(n, m, c.hess, c.jac, ineq);
        let nz = qp.nz;
        let mut s = Sqp {
            n,
            m,
            x_l: c.x_l,
            x_u: c.x_u,
            g_l: c.g_l,
            g_u: c.g_u,
            slack_of_row,
            qp,
            x: c.x0,
            lambda: vec![0.0; m],
            z_lower: vec![0.0; n],
            z_upper: vec![0.0; n],
            ev: Evals {
                f: 0.0,
                grad: vec![0.0; n],
                g: vec![0.0; m],
                jac: vec![0.0; nj],
                hess: vec![0.0; nh],
            },
            x_trial: vec![0.0; n],
            g_trial: vec![0.0; m],
            saved: (vec![0.0; nz], vec![0.0; m], vec![0.0; nz], vec![0.0; nz]),
            b_saved: vec![0.0; m],
            delta_w_last: 0.0,
            penalty: 0.0,
            callback_time: 0.0,
            grad_l: vec![0.0; n],
            zero_m: vec![0.0; m],
            prepared: false,
            prepared_fixed: vec![false; nz],
            prepared_delta: f64::NAN,
            prepared_time: 0.0,
            options,
        };
        if let Some(w) = s.options.warm_start.take() {
            s.set_iterate(&w)?;
        }
        Ok(s)
    }

    /// The options.
    pub fn options(&self) -> &SqpOptions {
        &self.options
    }

    /// Sets the options used by the next solve or real-time iteration.
    pub fn set_options(&mut self, options: SqpOptions) -> Result<(), SqpError> {
        validate(&options)?;
        self.options = options;
        Ok(())
    }

    /// The current iterate (variables, constraint multipliers, bound multipliers).
    pub fn iterate(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        (&self.x, &self.lambda, &self.z_lower, &self.z_upper)
    }

    /// The current iterate, mutable: e.g. shifted by one interval between NMPC steps. Call
    /// [`Sqp::prepare`] after changing it.
    pub fn iterate_mut(&mut self) -> IterateMut<'_> {
        self.prepared = false;
        IterateMut {
            x: &mut self.x,
            lambda: &mut self.lambda,
            z_lower: &mut self.z_lower,
            z_upper: &mut self.z_upper,
        }
    }

    /// Sets the iterate from a primal-dual point (lengths n, m, n, n; finite).
    pub fn set_iterate(&mut self, w: &WarmStart) -> Result<(), SqpError> {
        let (n, m) = (self.n, self.m);
        if w.x.len() != n || w.lambda.len() != m || w.z_lower.len() != n || w.z_upper.len() != n {
            return Err(SqpError::WarmStart(format!(
                "lengths x {}, λ {}, z_L {}, z_U {} for n = {n}, m = {m}",
                w.x.len(),
                w.lambda.len(),
                w.z_lower.len(),
                w.z_upper.len()
            )));
        }
        if !(finite(&w.x) && finite(&w.lambda) && finite(&w.z_lower) && finite(&w.z_upper)) {
            return Err(SqpError::WarmStart("a non-finite entry".into()));
        }
        self.x.copy_from_slice(&w.x);
        self.lambda.copy_from_slice(&w.lambda);
        self.z_lower.copy_from_slice(&w.z_lower);
        self.z_upper.copy_from_slice(&w.z_upper);
        self.prepared = false;
        Ok(())
    }

    /// The KKT factorisation counts (symbolic, numeric) so far: the symbolic one happens once.
    pub fn factorisation_counts(&self) -> (usize, usize) {
        self.qp.kkt.factorisation_counts()
    }

    /// Checks that `nlp` has this solver's sizes and structures.
    fn check_structure(&self, nlp: &dyn Nlp) -> Result<(), SqpError> {
        if nlp.num_variables() != self.n || nlp.num_constraints() != self.m {
            return Err(SqpError::StructureChanged(format!(
                "{} variables and {} constraints, the solver was built for {} and {}",
                nlp.num_variables(),
                nlp.num_constraints(),
                self.n,
                self.m
            )));
        }
        Ok(())
    }

    /// Re-reads the bounds (they may change between solves, e.g. the measured initial state;
    /// the set of equality rows may not).
    fn refresh_bounds(&mut self, nlp: &dyn Nlp) -> Result<(), SqpError> {
        self.check_structure(nlp)?;
        self.x_l.fill(-INF);
        self.x_u.fill(INF);
        let (mut g_l, mut g_u) = (std::mem::take(&mut self.g_l), std::mem::take(&mut self.g_u));
        g_l.fill(-INF);
        g_u.fill(INF);
        nlp.bounds(&mut self.x_l, &mut self.x_u, &mut g_l, &mut g_u);
        self.g_l = g_l;
        self.g_u = g_u;
        for (what, lo, hi) in [("x", &self.x_l, &self.x_u), ("g", &self.g_l, &self.g_u)] {
            for i in 0..lo.len() {
                if lo[i].is_nan() || hi[i].is_nan() || lo[i] > hi[i] {
                    return Err(SqpError::Problem(ProblemError::Bounds(format!(
                        "{what}[{i}]: lower {} > upper {} (or NaN)",
                        lo[i], hi[i]
                    ))));
                }
            }
        }
        for i in 0..self.m {
            if (self.g_l[i] != self.g_u[i]) != self.slack_of_row[i].is_some() {
                return Err(SqpError::StructureChanged(format!(
                    "row {i} changed between equality and inequality"
                )));
            }
        }
        Ok(())
    }

    fn project(&mut self) {
        for i in 0..self.n {
            self.x[i] = self.x[i].max(self.x_l[i]).min(self.x_u[i]);
        }
    }

    /// f, ∇f, g, J at x (not the Hessian).
    fn eval_first(&mut self, nlp: &mut dyn Nlp) -> Result<(), String> {
        let t = Instant::now();
        let r = (|| {
            self.ev.f = nlp.objective(&self.x).map_err(|e| e.0)?;
            nlp.gradient(&self.x, &mut self.ev.grad).map_err(|e| e.0)?;
            nlp.constraints(&self.x, &mut self.ev.g).map_err(|e| e.0)?;
            nlp.jacobian_values(&self.x, &mut self.ev.jac)
                .map_err(|e| e.0)
        })();
        self.callback_time += t.elapsed().as_secs_f64();
        r?;
        if !(self.ev.f.is_finite()
            && finite(&self.ev.grad)
            && finite(&self.ev.g)
            && finite(&self.ev.jac))
        {
            return Err("non-finite objective, gradient, constraint or Jacobian value".into());
        }
        Ok(())
    }

    fn eval_hessian(&mut self, nlp: &mut dyn Nlp) -> Result<(), SqpStatus> {
        let t = Instant::now();
        let r = match self.options.hessian {
            HessianApproximation::Exact => {
                nlp.hessian_values(&self.x, 1.0, &self.lambda, &mut self.ev.hess)
            }
            HessianApproximation::ObjectiveOnly => {
                nlp.hessian_values(&self.x, 1.0, &self.zero_m, &mut self.ev.hess)
            }
        };
        self.callback_time += t.elapsed().as_secs_f64();
        r.map_err(|e| SqpStatus::CallbackFailed(e.0))?;
        if !finite(&self.ev.hess) {
            return Err(SqpStatus::InvalidNumber("non-finite Hessian value".into()));
        }
        Ok(())
    }

    /// Σ of the constraint violations of g (the ℓ1 infeasibility) and their maximum.
    fn violation(&self, g: &[f64]) -> (f64, f64) {
        let (mut sum, mut max) = (0.0, 0.0f64);
        for i in 0..self.m {
            let v = (self.g_l[i] - g[i]).max(g[i] - self.g_u[i]).max(0.0);
            sum += v;
            max = max.max(v);
        }
        (sum, max)
    }

    /// The scaled KKT error at the iterate: (stationarity, violation, complementarity).
    fn kkt_error(&mut self) -> (f64, f64, f64) {
        let (n, m) = (self.n, self.m);
        let mut grad_l = std::mem::take(&mut self.grad_l);
        grad_l.copy_from_slice(&self.ev.grad);
        for (k, &(r, c)) in self.qp.jac.iter().enumerate() {
            grad_l[c] += self.ev.jac[k] * self.lambda[r];
        }
        let mut dual = 0.0f64;
        let mut compl = 0.0f64;
        let mut viol = self.violation(&self.ev.g).1;
        let (mut sum_mult, mut count) = (0.0, m);
        for j in 0..n {
            viol = viol
                .max(self.x_l[j] - self.x[j])
                .max(self.x[j] - self.x_u[j]);
            if self.x_l[j] == self.x_u[j] {
                continue;
            }
            let (zl, zu) = (self.z_lower[j], self.z_upper[j]);
            dual = dual.max((grad_l[j] - zl + zu).abs());
            if self.x_l[j] > -INF {
                compl = compl.max(zl * (self.x[j] - self.x_l[j]));
                count += 1;
            } else {
                compl = compl.max(zl);
            }
            if self.x_u[j] < INF {
                compl = compl.max(zu * (self.x_u[j] - self.x[j]));
                count += 1;
            } else {
                compl = compl.max(zu);
            }
            sum_mult += zl.abs() + zu.abs();
        }
        for i in 0..m {
            let l = self.lambda[i];
            sum_mult += l.abs();
            if self.slack_of_row[i].is_none() {
                continue;
            }
            // λ > 0 at an active upper bound, λ < 0 at an active lower bound.
            let gap = if l > 0.0 {
                self.g_u[i] - self.ev.g[i]
            } else {
                self.ev.g[i] - self.g_l[i]
            };
            compl = compl.max(if gap >= INF / 2.0 {
                l.abs()
            } else {
                l.abs() * gap.max(0.0)
            });
        }
        self.grad_l = grad_l;
        let s = (sum_mult / count.max(1) as f64).max(100.0) / 100.0;
        (dual / s, viol, compl / s)
    }

    /// Loads the QP vector data at the iterate: q = ∇f, b, and the relative bounds.
    fn load_qp_data(&mut self) {
        let (n, m) = (self.n, self.m);
        let qp = &mut self.qp;
        qp.q[..n].copy_from_slice(&self.ev.grad);
        qp.q[n..].fill(0.0);
        for j in 0..n {
            let (lo, hi) = (self.x_l[j], self.x_u[j]);
            qp.has_l[j] = lo > -INF;
            qp.has_u[j] = hi < INF;
            qp.l[j] = if qp.has_l[j] { lo - self.x[j] } else { -INF };
            qp.u[j] = if qp.has_u[j] { hi - self.x[j] } else { INF };
            qp.fixed[j] = qp.has_l[j] && qp.has_u[j] && lo == hi;
        }
        for i in 0..m {
            let g = self.ev.g[i];
            match self.slack_of_row[i] {
                None => qp.b[i] = self.g_l[i] - g,
                Some(k) => {
                    let (lo, hi) = (self.g_l[i], self.g_u[i]);
                    let s = g.max(lo).min(hi);
                    let j = n + k;
                    qp.b[i] = s - g;
                    qp.has_l[j] = lo > -INF;
                    qp.has_u[j] = hi < INF;
                    qp.l[j] = if qp.has_l[j] { lo - s } else { -INF };
                    qp.u[j] = if qp.has_u[j] { hi - s } else { INF };
                    qp.fixed[j] = false;
                }
            }
        }
        for j in 0..qp.nz {
            if qp.fixed[j] {
                qp.has_l[j] = false;
                qp.has_u[j] = false;
            }
        }
    }

    /// Loads the Hessian and Jacobian values into the QP's KKT matrix.
    fn load_qp_matrix(&mut self) {
        let (nh, nj) = (self.qp.n_hess, self.qp.n_jac);
        self.qp.input[..nh].copy_from_slice(&self.ev.hess);
        self.qp.input[nh..nh + nj].copy_from_slice(&self.ev.jac);
        self.qp.load_matrix();
    }

    /// Evaluates f and g at `x_trial`; the merit φ = f + ν ‖viol g‖₁, or None if not finite.
    fn merit_at_trial(&mut self, nlp: &mut dyn Nlp) -> Option<(f64, f64)> {
        let t = Instant::now();
        let f = nlp.objective(&self.x_trial).ok();
        let ok = nlp.constraints(&self.x_trial, &mut self.g_trial).is_ok();
        self.callback_time += t.elapsed().as_secs_f64();
        let f = f?;
        if !ok || !f.is_finite() || !finite(&self.g_trial) {
            return None;
        }
        let theta = self.violation(&self.g_trial).0;
        Some((f + self.penalty * theta, f))
    }

    fn set_trial(&mut self, alpha: f64) {
        for j in 0..self.n {
            self.x_trial[j] = (self.x[j] + alpha * self.qp.z[j])
                .max(self.x_l[j])
                .min(self.x_u[j]);
        }
    }

    /// Takes the QP's multipliers as the new iterate's.
    fn take_multipliers(&mut self) {
        self.lambda.copy_from_slice(&self.qp.y);
        for j in 0..self.n {
            self.z_lower[j] = self.qp.vl[j];
            self.z_upper[j] = self.qp.vu[j];
        }
    }

    fn save_qp_solution(&mut self) {
        self.saved.0.copy_from_slice(&self.qp.z);
        self.saved.1.copy_from_slice(&self.qp.y);
        self.saved.2.copy_from_slice(&self.qp.vl);
        self.saved.3.copy_from_slice(&self.qp.vu);
        self.b_saved.copy_from_slice(&self.qp.b);
    }

    fn restore_qp_solution(&mut self) {
        self.qp.z.copy_from_slice(&self.saved.0);
        self.qp.y.copy_from_slice(&self.saved.1);
        self.qp.vl.copy_from_slice(&self.saved.2);
        self.qp.vu.copy_from_slice(&self.saved.3);
        self.qp.b.copy_from_slice(&self.b_saved);
    }

    /// Multipliers for a cold start (the Hessian of the first QP depends on them): the
    /// least-squares solution of ∇f + Jᵀλ = 0, [I Jᵀ; J 0] (w, λ) = (−∇f, 0), with the sign of
    /// inequality multipliers made consistent with their bounds; kept if ‖λ‖∞ ≤ 1e3 (IPOPT's
    /// rule), else λ = 0.
    fn least_squares_multipliers(&mut self) {
        if self.m == 0 {
            return;
        }
        self.load_qp_data();
        let (nh, nj) = (self.qp.n_hess, self.qp.n_jac);
        self.qp.input[..nh].fill(0.0);
        self.qp.input[nh..nh + nj].copy_from_slice(&self.ev.jac);
        self.qp.load_matrix();
        let nz = self.qp.nz;
        for i in 0..nz {
            self.qp.sigma[i] = if self.qp.fixed[i] { FIX_SIGMA } else { 1.0 };
        }
        if self.qp.kkt.factor(&self.qp.sigma, 0.0, DELTA_C).is_none() {
            return;
        }
        let mut rhs = std::mem::take(&mut self.qp.rhs);
        rhs.fill(0.0);
        for j in 0..self.n {
            if !self.qp.fixed[j] {
                rhs[j] = -self.ev.grad[j];
            }
        }
        self.qp.kkt.solve(&self.qp.sigma, 0.0, &mut rhs);
        let est = &rhs[nz..];
        if finite(est) && norm_inf(est) <= 1e3 {
            for i in 0..self.m {
                let mut l = est[i];
                if self.slack_of_row[i].is_some() {
                    if self.g_u[i] >= INF {
                        l = l.min(0.0);
                    }
                    if self.g_l[i] <= -INF {
                        l = l.max(0.0);
                    }
                }
                self.lambda[i] = l;
            }
        }
        self.qp.rhs = rhs;
    }

    /// Second-order correction of the full step: the same QP with the constraints' curvature
    /// along d moved to the right-hand side, b − (g(x + d) − g(x) − J d); `g_trial` must hold
    /// g(x + d). On success `x_trial` is x + d_soc and the QP holds its solution (the caller
    /// restores the saved one if it is rejected). Returns the QP's iterations and whether it
    /// was solved.
    fn second_order_correction(&mut self, opts: &SqpOptions) -> (bool, usize) {
        let (n, m) = (self.n, self.m);
        if !finite(&self.g_trial) {
            return (false, 0);
        }
        self.save_qp_solution();
        let mut jd = std::mem::take(&mut self.qp.rp);
        self.qp.a_times(&self.saved.0, &mut jd);
        // a_times includes −Δs on inequality rows; J d alone is needed.
        for &(row, s) in &self.qp.ineq {
            jd[row] += self.saved.0[n + s];
        }
        for i in 0..m {
            self.qp.b[i] -= self.g_trial[i] - self.ev.g[i] - jd[i];
        }
        self.qp.rp = jd;
        let (qs, qi) = self.qp.solve(&opts.qp);
        if qs == QpStatus::Optimal {
            self.set_trial(1.0);
            (true, qi)
        } else {
            self.restore_qp_solution();
            (false, qi)
        }
    }

    /// Backtracking on the ℓ1 merit φ = f + ν ‖viol g‖₁ (Armijo, η = 1e-4) with ν > ‖λ_QP‖∞,
    /// so that the QP step is a descent direction; one second-order correction if the full
    /// step is rejected. Returns (step length, whether it is the correction) and the extra
    /// QP iterations.
    fn merit_search(
        &mut self,
        nlp: &mut dyn Nlp,
        opts: &SqpOptions,
    ) -> (Option<(f64, bool)>, usize) {
        let n = self.n;
        let y_max = norm_inf(&self.qp.y);
        if self.penalty < 1.1 * y_max + 1e-8 {
            self.penalty = 1.5 * y_max + 1e-6;
        }
        let theta = self.violation(&self.ev.g).0;
        let phi0 = self.ev.f + self.penalty * theta;
        let dfd: f64 = (0..n).map(|j| self.ev.grad[j] * self.qp.z[j]).sum();
        let slope = (dfd - self.penalty * theta).min(0.0);
        let eta = 1e-4;
        let slack = 1e-13 * phi0.abs().max(1.0);
        let mut alpha = 1.0;
        let mut qp_iters = 0;
        loop {
            self.set_trial(alpha);
            let trial = self.merit_at_trial(nlp);
            if let Some((phi, _)) = trial
                && phi <= phi0 + eta * alpha * slope + slack
            {
                return (Some((alpha, false)), qp_iters);
            }
            if alpha == 1.0 && opts.second_order_correction && self.m > 0 && trial.is_some() {
                let (ok, it) = self.second_order_correction(opts);
                qp_iters += it;
                if ok {
                    if let Some((phi, _)) = self.merit_at_trial(nlp)
                        && phi <= phi0 + eta * slope + slack
                    {
                        return (Some((1.0, true)), qp_iters);
                    }
                    self.restore_qp_solution();
                }
            }
            alpha *= 0.5;
            if alpha < 1e-12 {
                return (None, qp_iters);
            }
        }
    }

    /// The filter line search of Wächter & Biegler (2005, "Line search filter methods for
    /// nonlinear programming"), as in [`crate::ipm`] but on f and θ = ‖viol g‖₁: a step is
    /// accepted if it sufficiently reduces θ or f against the current point and is not
    /// dominated by the filter; with the switching condition an f-type step must satisfy the
    /// Armijo rule on f. One second-order correction if the full step is rejected and θ grew.
    fn filter_search(
        &mut self,
        nlp: &mut dyn Nlp,
        filter: &mut Filter,
        thresholds: Thresholds,
        opts: &SqpOptions,
    ) -> (Option<(f64, bool)>, usize) {
        let n = self.n;
        let theta = self.violation(&self.ev.g).0;
        let f0 = self.ev.f;
        let dfd: f64 = (0..n).map(|j| self.ev.grad[j] * self.qp.z[j]).sum();
        let Thresholds {
            theta_min,
            theta_max,
        } = thresholds;
        let alpha_min = filter::alpha_min(theta, dfd, theta_min).max(1e-12);
        let slack = 1e-13 * f0.abs().max(1.0);
        // Some(augment the filter) if (θ_t, f_t) at step a is accepted.
        let decide = |th: f64, ft: f64, a: f64, filter: &Filter| -> Option<bool> {
            if th > theta_max || !filter.acceptable(th, ft) {
                return None;
            }
            if theta <= theta_min && filter::switching(a, theta, dfd) {
                (ft <= f0 + filter::ETA_PHI * a * dfd + slack).then_some(false)
            } else if th <= (1.0 - filter::GAMMA_THETA) * theta
                || ft <= f0 - filter::GAMMA_PHI * theta + slack
            {
                Some(true)
            } else {
                None
            }
        };
        let mut alpha = 1.0;
        let mut qp_iters = 0;
        let mut result = None;
        while alpha >= alpha_min {
            self.set_trial(alpha);
            let trial = self.merit_at_trial(nlp);
            if let Some((_, ft)) = trial {
                let th = self.violation(&self.g_trial).0;
                if let Some(augment) = decide(th, ft, alpha, filter) {
                    result = Some((alpha, false, augment));
                    break;
                }
                if alpha == 1.0 && opts.second_order_correction && self.m > 0 && th >= theta {
                    let (ok, it) = self.second_order_correction(opts);
                    qp_iters += it;
                    if ok {
                        if let Some((_, fs)) = self.merit_at_trial(nlp) {
                            let ths = self.violation(&self.g_trial).0;
                            if let Some(augment) = decide(ths, fs, 1.0, filter) {
                                result = Some((1.0, true, augment));
                                break;
                            }
                        }
                        self.restore_qp_solution();
                    }
                }
            }
            alpha *= 0.5;
        }
        let Some((alpha, soc, augment)) = result else {
            return (None, qp_iters);
        };
        if augment {
            filter.augment(theta, f0);
        }
        (Some((alpha, soc)), qp_iters)
    }

    /// Solves `nlp` from the current iterate (the problem's initial point or the warm start
    /// after [`Sqp::new`], the last solution after a solve): SQP iterations until the KKT
    /// error is below `tol`. The bounds are re-read first.
    pub fn solve(&mut self, nlp: &mut dyn Nlp) -> Result<SqpSolution, SqpError> {
        let start = Instant::now();
        self.callback_time = 0.0;
        self.qp.linear_time = 0.0;
        self.prepared = false;
        self.refresh_bounds(nlp)?;
        self.project();
        self.eval_first(nlp).map_err(SqpError::Start)?;
        if self
            .lambda
            .iter()
            .chain(&self.z_lower)
            .chain(&self.z_upper)
            .all(|v| *v == 0.0)
        {
            self.least_squares_multipliers();
        }
        let opts = self.options.clone();
        let mut log = Vec::new();
        let mut status = SqpStatus::MaxIterations;
        let mut iter = 0;
        let mut qp_total = 0;
        self.penalty = 0.0;
        let theta0 = self.violation(&self.ev.g).0;
        let mut filter = Filter::default();
        let thresholds = Thresholds {
            theta_min: 1e-4 * theta0.max(1.0),
            theta_max: 1e2 * theta0.max(1.0),
        };
        loop {
            if let Err(s) = self.eval_hessian(nlp) {
                status = s;
                break;
            }
            let (dual, viol, compl) = self.kkt_error();
            if opts.verbose {
                eprintln!(
                    "{iter:4} f {:+.8e} inf_pr {viol:.2e} inf_du {dual:.2e} compl {compl:.2e} δ_w {:.1e} ν {:.2e}",
                    self.ev.f, self.delta_w_last, self.penalty
                );
            }
            if dual <= opts.tol && viol <= opts.tol && compl <= opts.tol {
                status = SqpStatus::Optimal;
                break;
            }
            if iter >= opts.max_iter {
                break;
            }
            if norm_inf(&self.x) > 1e20 {
                status = SqpStatus::Diverging;
                break;
            }
            // The QP at the iterate.
            self.load_qp_data();
            self.load_qp_matrix();
            let mut delta_last = self.delta_w_last;
            if !self.qp.convexify(&mut delta_last) {
                status = SqpStatus::StepComputationFailed;
                break;
            }
            self.delta_w_last = delta_last;
            let (mut qs, qi) = self.qp.solve(&opts.qp);
            qp_total += qi;
            let mut qp_iters = qi;
            // A QP that is unbounded (zero curvature along a feasible direction, e.g. a linear
            // objective with λ = 0) or otherwise unsolved: more regularisation, a
            // Levenberg–Marquardt-like trust region on the step.
            let mut retries = 0;
            while qs != QpStatus::Optimal && retries < 10 {
                self.qp.delta_w = (10.0 * self.qp.delta_w).max(1e-4);
                let (s2, i2) = self.qp.solve(&opts.qp);
                qs = s2;
                qp_total += i2;
                qp_iters += i2;
                retries += 1;
            }
            if qs != QpStatus::Optimal {
                status = SqpStatus::QpFailed(qs);
                break;
            }
            let accepted = match opts.globalisation {
                Globalisation::Filter => {
                    let (r, it) = self.filter_search(nlp, &mut filter, thresholds, &opts);
                    qp_total += it;
                    qp_iters += it;
                    match r {
                        Some(a) => Some(a),
                        None => {
                            // The filter rejects every step (no restoration phase): fall back
                            // to the ℓ1 merit function from here, with a fresh filter.
                            filter.reset();
                            self.penalty = 0.0;
                            let (r, it) = self.merit_search(nlp, &opts);
                            qp_total += it;
                            qp_iters += it;
                            r
                        }
                    }
                }
                Globalisation::L1Merit => {
                    let (r, it) = self.merit_search(nlp, &opts);
                    qp_total += it;
                    qp_iters += it;
                    r
                }
            };
            let Some((alpha, soc)) = accepted else {
                status = SqpStatus::LineSearchFailed;
                break;
            };
            // x_trial holds the accepted point (x + α d or x + d_soc).
            std::mem::swap(&mut self.x, &mut self.x_trial);
            self.take_multipliers();
            iter += 1;
            if let Err(e) = self.eval_first(nlp) {
                status = SqpStatus::InvalidNumber(e);
                log.push(SqpIterationLog {
                    objective: self.ev.f,
                    primal_infeasibility: viol,
                    dual_infeasibility: dual,
                    complementarity: compl,
                    alpha,
                    delta_w: self.qp.delta_w,
                    qp_iterations: qp_iters,
                    penalty: self.penalty,
                    second_order_correction: soc,
                });
                break;
            }
            log.push(SqpIterationLog {
                objective: self.ev.f,
                primal_infeasibility: viol,
                dual_infeasibility: dual,
                complementarity: compl,
                alpha,
                delta_w: self.qp.delta_w,
                qp_iterations: qp_iters,
                penalty: self.penalty,
                second_order_correction: soc,
            });
        }
        let (_, viol, _) = self.kkt_error();
        Ok(SqpSolution {
            status,
            x: self.x.clone(),
            lambda: self.lambda.clone(),
            z_lower: self.z_lower.clone(),
            z_upper: self.z_upper.clone(),
            objective: self.ev.f,
            constraints: self.ev.g.clone(),
            max_violation: viol,
            iterations: iter,
            qp_iterations: qp_total,
            log,
            solve_time: start.elapsed().as_secs_f64(),
            callback_time: self.callback_time,
            linear_solver_time: self.qp.linear_time,
        })
    }

    /// Real-time iteration, preparation phase: evaluates f, ∇f, g, J and the Hessian of the
    /// Lagrangian at the current iterate (e.g. the shifted previous solution), loads the QP
    /// matrix and convexifies it. Needs no measurement: with the initial-value embedding the
    /// measured state only moves the bounds of the fixed first node, read by
    /// [`Sqp::feedback`].
    pub fn prepare(&mut self, nlp: &mut dyn Nlp) -> Result<(), SqpError> {
        let t = Instant::now();
        self.check_structure(nlp)?;
        self.prepared = false;
        self.eval_first(nlp).map_err(SqpError::Start)?;
        self.eval_hessian(nlp).map_err(|s| {
            SqpError::Start(match s {
                SqpStatus::CallbackFailed(e) | SqpStatus::InvalidNumber(e) => e,
                other => format!("{other:?}"),
            })
        })?;
        // The fixed set of the current bounds (the initial node stays fixed from step to step).
        self.load_qp_data();
        self.load_qp_matrix();
        let mut last = self.delta_w_last;
        let ok = self.qp.convexify(&mut last);
        self.delta_w_last = last;
        self.prepared_fixed.copy_from_slice(&self.qp.fixed);
        self.prepared_delta = if ok { self.qp.delta_w } else { f64::NAN };
        self.prepared_time = t.elapsed().as_secs_f64();
        self.prepared = true;
        Ok(())
    }

    /// Real-time iteration, feedback phase: re-reads the bounds (the measured state is the
    /// fixed first node), solves the prepared QP and, if it is solved, takes the full step and
    /// the QP's multipliers. The new `x` (e.g. its first control) is in [`Sqp::iterate`].
    pub fn feedback(&mut self, nlp: &mut dyn Nlp) -> Result<RtiStep, SqpError> {
        let t = Instant::now();
        if !self.prepared {
            return Err(SqpError::NotPrepared);
        }
        self.prepared = false;
        let (delta, prep_time) = (self.prepared_delta, self.prepared_time);
        let kkt_error = {
            let (a, b, c) = self.kkt_error();
            a.max(b).max(c)
        };
        self.refresh_bounds(nlp)?;
        self.load_qp_data();
        let mut delta_w = delta;
        if self.qp.fixed != self.prepared_fixed || delta.is_nan() {
            // The fixed set changed since the preparation: convexify again.
            let mut last = self.delta_w_last;
            delta_w = if self.qp.convexify(&mut last) {
                self.qp.delta_w
            } else {
                f64::NAN
            };
            self.delta_w_last = last;
        }
        if delta_w.is_nan() {
            return Ok(RtiStep {
                qp_status: QpStatus::Singular,
                qp_iterations: 0,
                delta_w,
                kkt_error,
                preparation_time: prep_time,
                feedback_time: t.elapsed().as_secs_f64(),
            });
        }
        self.qp.delta_w = delta_w;
        let opts = self.options.qp.clone();
        let (status, iterations) = self.qp.solve(&opts);
        if status == QpStatus::Optimal {
            self.set_trial(1.0);
            std::mem::swap(&mut self.x, &mut self.x_trial);
            self.take_multipliers();
        }
        Ok(RtiStep {
            qp_status: status,
            qp_iterations: iterations,
            delta_w,
            kkt_error,
            preparation_time: prep_time,
            feedback_time: t.elapsed().as_secs_f64(),
        })
    }
}

fn validate(options: &SqpOptions) -> Result<(), SqpError> {
    let positive = |v: f64| v > 0.0 && v.is_finite();
    if !positive(options.tol) || !positive(options.qp.tol) {
        return Err(SqpError::Options(format!(
            "tolerances must be positive and finite: tol = {}, qp.tol = {}",
            options.tol, options.qp.tol
        )));
    }
    if options.qp.max_iter == 0 {
        return Err(SqpError::Options("qp.max_iter = 0".into()));
    }
    Ok(())
}

/// Solves `nlp` by SQP from its initial point (or `options.warm_start`).
pub fn solve(nlp: &mut dyn Nlp, options: &SqpOptions) -> Result<SqpSolution, SqpError> {
    let mut sqp = Sqp::new(nlp, options.clone())?;
    sqp.solve(nlp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_names_are_serdes_tags_and_the_interior_points() {
        for s in [
            SqpStatus::Optimal,
            SqpStatus::MaxIterations,
            SqpStatus::LineSearchFailed,
            SqpStatus::QpFailed(QpStatus::Singular),
            SqpStatus::StepComputationFailed,
            SqpStatus::Diverging,
            SqpStatus::InvalidNumber("x".into()),
            SqpStatus::CallbackFailed("y".into()),
        ] {
            let v = serde_json::to_value(&s).unwrap();
            assert_eq!(v["kind"].as_str(), Some(s.name()), "{s:?}");
            if let Some(ipm) = s.as_status() {
                assert_eq!(serde_json::to_value(&ipm).unwrap(), v, "{s:?}");
            }
        }
    }
}
