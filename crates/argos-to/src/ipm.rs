//! A primal-dual interior-point method for [`Nlp`]s in the spirit of Wächter & Biegler (2006,
//! "On the implementation of an interior-point filter line-search algorithm", thesis ref. \[61\]):
//! slacks for the inequality rows, a log barrier on every finite bound with a monotone
//! (Fiacco–McCormick) barrier update, the fraction-to-boundary rule, a filter line search with
//! the switching condition, the Armijo rule and second-order corrections, and inertia
//! correction of the KKT matrix factored by sparse LDLᵀ ([`crate::kkt`]), a feasibility
//! restoration phase and warm starts.
//!
//! The Hessian of the Lagrangian is the problem's ([`Hessian::Exact`]) or, when the problem has
//! none ([`Nlp::has_hessian`]) or the options ask for it, a limited-memory BFGS approximation
//! ([`Hessian::LimitedMemory`], IPOPT's `hessian_approximation=limited-memory`) in the compact
//! representation of Byrd, Nocedal & Schnabel (1994):
//!
//! ```text
//! B = ξ I − V M⁻¹ Vᵀ,   V = [ξ S, Y],   M = [ξ SᵀS  L; Lᵀ  −D]
//! ```
//!
//! over the last `memory` pairs s = x₊ − x, y = ∇ₓL(x₊, λ₊) − ∇ₓL(x, λ₊) (S, Y their columns,
//! L the strictly lower part of SᵀY, D its diagonal), ξ = sᵀy / sᵀs of the newest pair (IPOPT's
//! `scalar1`, clamped to [1e-8, 1e8]). Powell's damping (y ← θ y + (1 − θ) B s when
//! sᵀy < 0.2 sᵀBs) keeps every pair's sᵀy > 0, so B stays positive definite; steps with
//! ‖s‖ ≈ 0 are skipped. The KKT matrix K = K₀ + U C Uᵀ, with K₀ the sparse matrix with W = ξ I
//! (factored by LDLᵀ as for an exact Hessian), U = [V; 0] and C = −M⁻¹, is never formed: its
//! systems are solved by the Sherman–Morrison–Woodbury formula
//!
//! ```text
//! K⁻¹ r = K₀⁻¹ r − Z (Vᵀ Zₓ − M)⁻¹ Vᵀ (K₀⁻¹ r)ₓ,   Z = K₀⁻¹ U   (2·memory extra solves),
//! ```
//!
//! and its inertia follows from Sylvester's law on the bordered matrix [K₀ U; Uᵀ M]:
//! pos(K) = pos(K₀) + neg(Vᵀ Zₓ − M) − pos(M), so the inertia correction works as with an
//! exact Hessian (δ_w is added to B).

use std::collections::VecDeque;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::kkt::{Kkt, KktOptions};
use crate::nlp::{EvalError, INF, Nlp, ProblemError, check};

/// How the interior point obtains the Hessian of the Lagrangian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Hessian {
    /// The problem's own ([`Nlp::hessian_values`]); for a problem without one
    /// ([`Nlp::has_hessian`] false) the solver uses `LimitedMemory { memory: 6 }`.
    Exact,
    /// Limited-memory BFGS from the last `memory` steps (IPOPT's `limited_memory_max_history`,
    /// default 6), even if the problem has a Hessian.
    LimitedMemory {
        /// Number of stored pairs (s, y), at least 1.
        memory: usize,
    },
}

/// The memory of [`Hessian::LimitedMemory`] used when a problem has no Hessian (IPOPT's
/// `limited_memory_max_history`).
pub const DEFAULT_MEMORY: usize = 6;

/// Options; defaults follow IPOPT's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IpmOptions {
    /// Convergence tolerance on the scaled optimality error (IPOPT `tol`: 1e-8).
    pub tol: f64,
    /// Iteration limit.
    pub max_iter: usize,
    /// Initial barrier parameter (IPOPT `mu_init`: 0.1).
    pub mu_init: f64,
    /// Print one line per iteration to stderr.
    pub verbose: bool,
    /// Start from a previous solution (primal and dual), e.g. the shifted solution of the last
    /// NMPC step; with it the point is pushed into the bounds by 1e-6 only and `mu_init` should
    /// be small (1e-4 … 1e-6).
    pub warm_start: Option<WarmStart>,
    /// Stop as soon as an iterate is feasible (‖c‖∞ ≤ tol) with f ≤ this value
    /// ([`Status::TargetReached`]); the restoration phase uses it to stop once the
    /// infeasibility has dropped enough, as IPOPT's does, instead of minimising it to the end.
    pub objective_target: Option<f64>,
    /// Exact Hessian or limited-memory BFGS (default [`Hessian::Exact`]; a problem without a
    /// Hessian always gets L-BFGS).
    pub hessian: Hessian,
    /// The "acceptable" tolerance on the scaled optimality error (IPOPT `acceptable_tol`:
    /// 1e-6), with IPOPT's acceptable bounds on the unscaled infeasibility (1e-2) and
    /// complementarity (1e-2): after `acceptable_iter` consecutive acceptable iterates the
    /// solver stops with [`Status::Acceptable`].
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterates before [`Status::Acceptable`] (IPOPT `acceptable_iter`
    /// is 15; here the default is 0, the test off, until every caller accepts the status).
    pub acceptable_iter: usize,
    /// How the barrier parameter μ is driven to zero (default [`Barrier::Monotone`], IPOPT's
    /// default `mu_strategy monotone`).
    pub barrier: Barrier,
    /// Relative relaxation of the bounds (IPOPT's `bound_relax_factor`: 1e-8): every finite
    /// bound of a variable that is not fixed and of an inequality row is moved outwards by
    /// this × max(1, |bound|) (at most 1e-4), so that an active bound never pins an iterate to
    /// the boundary of the barrier's domain. The solution may then violate an active bound by
    /// that much; `Solution::max_violation` measures against the unrelaxed bounds. 0 turns it
    /// off.
    pub bound_relax_factor: f64,
    /// IPOPT's watchdog (`watchdog_shortened_iter_trigger`: 10): after this many successive
    /// iterations whose line search cut the step, the next steps are taken in full as long as
    /// the line search of the iterate where the watchdog started would have accepted none (at
    /// most `watchdog_trial_iter_max` of them); if none of them is acceptable to that
    /// iterate's filter and merit values the solver returns there and backtracks along its
    /// direction. It lets the iterates leave a region where the filter and the barrier cut
    /// every step short (Chamberlain et al.'s watchdog technique). 0 turns it off.
    pub watchdog_shortened_iter_trigger: usize,
    /// The full steps the watchdog may take before it returns (IPOPT's
    /// `watchdog_trial_iter_max`: 3).
    pub watchdog_trial_iter_max: usize,
    /// Stopping tolerance of the iterative refinement of each KKT solve, relative to the
    /// right-hand side's max-norm (None: [`crate::kkt::REFINEMENT_TOL`], 1e-14, which in
    /// practice means at least one refinement step per solve, as IPOPT's
    /// `min_refinement_steps` 1). A looser one (IPOPT's `residual_ratio_max` is 1e-10) skips
    /// the refinement where the first solve is already that accurate: about a third of the
    /// solves of the trot (−8 % instructions, the same iterations on the straight trots), but
    /// on the two-link single-shooting row of Table 3-2 it ends at another local optimum
    /// (14.96 instead of IPOPT's 17.08), and the trot with an unreachable final x at
    /// `RestorationFailed` instead of `LocallyInfeasible`.
    pub refinement_tol: Option<f64>,
    /// The bound multipliers of a cold start (ignored with `warm_start`).
    pub bound_mult_init: BoundMultInit,
}

/// The barrier-parameter update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Barrier {
    /// Fiacco–McCormick: μ stays until the barrier problem is solved to 10 μ, then
    /// μ ← max(tol/10, min(0.2 μ, μ^1.5)) (IPOPT `mu_strategy monotone`).
    #[default]
    Monotone,
    /// A new μ every iteration from Mehrotra's probing heuristic, μ = σ · (average
    /// complementarity) with σ = (complementarity after the affine-scaling step / average)³,
    /// which costs one more solve with the iteration's factorisation; globalised by the
    /// decrease of the primal-dual KKT error over the last 4 accepted iterates and, where it
    /// stalls, a monotone phase from 0.8 × the average complementarity until it decreases
    /// again (IPOPT `mu_strategy adaptive`, `mu_oracle probing`,
    /// `adaptive_mu_globalization kkt-error`; Nocedal, Wächter & Waltz 2009).
    Adaptive,
}

/// The refinement tolerance of the adaptive barrier's affine-scaling probe, relative to the
/// right-hand side: σ = (complementarity after the probe / average)³ needs a few digits of the
/// probe, not the 1e-14 of the step.
const PROBE_REFINEMENT_TOL: f64 = 1e-8;

/// The bound multipliers of a cold start (IPOPT's `bound_mult_init_method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundMultInit {
    /// Every bound multiplier 1 (IPOPT's default, `bound_mult_init_val` 1).
    #[default]
    Constant,
    /// μ_init over the bound's gap at the starting point, so that every complementarity
    /// product starts at μ_init (IPOPT `mu-based`). On Appendix F's trot, whose force bounds
    /// start up to 3 m g away, the constant start puts the average complementarity near 140
    /// against μ_init = 0.1; mu-based takes 17–19 iterations at 0.2/0.4/0.6 m/s instead of
    /// 23–25, exactly IPOPT's counts with the same option (18/19/17), but 113 instead of 55 on
    /// the free-phase-duration trot.
    MuBased,
}

/// A primal-dual starting point: x, constraint multipliers, bound multipliers (lengths n, m,
/// n, n).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WarmStart {
    /// Variables.
    pub x: Vec<f64>,
    /// Constraint multipliers.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers.
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers.
    pub z_upper: Vec<f64>,
}

impl Default for IpmOptions {
    fn default() -> Self {
        IpmOptions {
            tol: 1e-8,
            max_iter: 3000,
            mu_init: 0.1,
            verbose: false,
            warm_start: None,
            objective_target: None,
            hessian: Hessian::Exact,
            acceptable_tol: 1e-6,
            acceptable_iter: 0,
            barrier: Barrier::Monotone,
            bound_relax_factor: 1e-8,
            watchdog_shortened_iter_trigger: 10,
            watchdog_trial_iter_max: 3,
            refinement_tol: None,
            bound_mult_init: BoundMultInit::Constant,
        }
    }
}

/// Why the solver stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", content = "message", rename_all = "snake_case")]
pub enum Status {
    /// The optimality error is below `tol`.
    Optimal,
    /// A feasible iterate reached `IpmOptions::objective_target`.
    TargetReached,
    /// `IpmOptions::acceptable_iter` consecutive iterates met `IpmOptions::acceptable_tol` but
    /// not `tol`, or the line search failed at such an iterate (IPOPT's
    /// Solved_To_Acceptable_Level, which it also reports instead of starting its restoration
    /// phase at an acceptable point); the last one is returned.
    Acceptable,
    /// The iteration limit was reached.
    MaxIterations,
    /// The line search failed at a point where the infeasibility ‖c‖ is stationary and not zero.
    LocallyInfeasible,
    /// The line search failed elsewhere (a restoration phase would be needed).
    RestorationFailed,
    /// The iterates grow without bound (‖x‖∞ > 1e20).
    Diverging,
    /// The KKT matrix could not be made to have the right inertia.
    StepComputationFailed,
    /// A callback returned NaN or infinity at an iterate (not at a trial point: those are cut).
    InvalidNumber(String),
    /// A callback failed at an iterate.
    CallbackFailed(String),
}

/// What one iteration did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IterationLog {
    /// Objective.
    pub objective: f64,
    /// ‖c‖∞.
    pub primal_infeasibility: f64,
    /// Scaled ‖∇L‖∞.
    pub dual_infeasibility: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// Primal step length.
    pub alpha: f64,
    /// Hessian regularisation δ_w of the inertia correction.
    pub delta_w: f64,
}

/// The result of a solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    /// Why it stopped.
    pub status: Status,
    /// The last iterate.
    pub x: Vec<f64>,
    /// Constraint multipliers (sign: the Lagrangian is f + λᵀg).
    pub lambda: Vec<f64>,
    /// Multipliers of the lower and upper variable bounds (≥ 0).
    pub z_lower: Vec<f64>,
    /// Multipliers of the upper bounds (≥ 0).
    pub z_upper: Vec<f64>,
    /// f(x).
    pub objective: f64,
    /// g(x).
    pub constraints: Vec<f64>,
    /// Largest violation of a constraint or variable bound.
    pub max_violation: f64,
    /// Iterations.
    pub iterations: usize,
    /// Per-iteration log.
    pub log: Vec<IterationLog>,
    /// Wall-clock time of the solve \[s\].
    pub solve_time: f64,
    /// Of which in callbacks \[s\].
    pub callback_time: f64,
    /// Of which in KKT factorisations and solves \[s\].
    pub linear_solver_time: f64,
}

/// The filter of the line search, (θ, φ) pairs, with IPOPT's filter-reset heuristic: after 5
/// successive iterations whose last rejected trial was rejected by the filter alone, the filter
/// is emptied, at most 5 times per solve (IPOPT's `filter_reset_trigger`, `max_filter_resets`).
#[derive(Default)]
struct Filter {
    entries: Vec<(f64, f64)>,
    last_rejected_by_filter: bool,
    successive: usize,
    resets: usize,
}

impl Filter {
    /// Whether (θ, φ) is not dominated by an entry.
    fn acceptable(&self, th: f64, ph: f64) -> bool {
        !self.entries.iter().any(|&(ft, fp)| th >= ft && ph >= fp)
    }

    /// A trial point was accepted: the reset heuristic.
    fn accepted(&mut self) {
        if self.resets < 5 {
            if self.last_rejected_by_filter {
                self.successive += 1;
                if self.successive >= 5 {
                    self.reset();
                    self.resets += 1;
                }
            } else {
                self.successive = 0;
            }
        }
        self.last_rejected_by_filter = false;
    }

    /// Empties the filter (a new barrier problem, or after the restoration phase).
    fn reset(&mut self) {
        self.entries.clear();
        self.last_rejected_by_filter = false;
        self.successive = 0;
    }
}

/// An accepted trial: the point, its evaluation, whether to augment the filter, the primal step,
/// and the second-order-correction direction if the point is one.
type Accepted = (Vec<f64>, Point, bool, f64, Option<Vec<f64>>);

impl IterationLog {
    /// The log entry of an iterate with objective f and constraint residual c.
    fn of(f: f64, c: &[f64], dual: f64, mu: f64, alpha: f64, delta_w: f64) -> Self {
        IterationLog {
            objective: f,
            primal_infeasibility: norm_inf(c),
            dual_infeasibility: dual,
            mu,
            alpha,
            delta_w,
        }
    }
}

/// Where IPOPT's watchdog started: the iterate, its search direction and the reference values
/// of its line search, to return to if the full steps it lets through lead nowhere.
struct Watchdog {
    z: Vec<f64>,
    p: Point,
    cz: Vec<f64>,
    lambda: Vec<f64>,
    vl: Vec<f64>,
    vu: Vec<f64>,
    dz: Vec<f64>,
    dlam: Vec<f64>,
    dvl: Vec<f64>,
    dvu: Vec<f64>,
    alpha_z: f64,
    alpha_max: f64,
    theta: f64,
    phi: f64,
    dphi: f64,
    /// Full steps taken so far without the reference accepting one.
    trials: usize,
}

/// Everything the callbacks give at one point.
#[derive(Clone)]
struct Point {
    f: f64,
    grad: Vec<f64>,
    g: Vec<f64>,
}

struct Problem<'a> {
    nlp: &'a mut dyn Nlp,
    n: usize,
    m: usize,
    /// Inequality rows: (row, slack index).
    ineq: Vec<(usize, usize)>,
    /// Bounds of z = (x, s).
    l: Vec<f64>,
    u: Vec<f64>,
    /// Right-hand side of the equality rows (g_L), 0 for inequality rows.
    b: Vec<f64>,
    slack_of_row: Vec<Option<usize>>,
    /// Values of the fixed variables (x_L = x_U): they carry no barrier and never move.
    fixed_value: Vec<Option<f64>>,
    callback_time: f64,
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Problem<'_> {
    fn eval(&mut self, z: &[f64]) -> Result<Point, String> {
        let t = Instant::now();
        let x = &z[..self.n];
        let f = self.nlp.objective(x).map_err(|e: EvalError| e.0)?;
        let mut grad = vec![0.0; self.n];
        self.nlp.gradient(x, &mut grad).map_err(|e| e.0)?;
        let mut g = vec![0.0; self.m];
        self.nlp.constraints(x, &mut g).map_err(|e| e.0)?;
        self.callback_time += t.elapsed().as_secs_f64();
        if !f.is_finite() || !finite(&grad) || !finite(&g) {
            return Err("non-finite objective, gradient or constraint value".into());
        }
        Ok(Point { f, grad, g })
    }

    /// c(z): g − g_L on equality rows, g − s on inequality rows.
    fn residual(&self, p: &Point, z: &[f64]) -> Vec<f64> {
        (0..self.m)
            .map(|i| match self.slack_of_row[i] {
                Some(k) => p.g[i] - z[self.n + k],
                None => p.g[i] - self.b[i],
            })
            .collect()
    }

    fn barrier(&self, p: &Point, z: &[f64], mu: f64) -> f64 {
        let mut phi = p.f;
        for i in 0..z.len() {
            if self.l[i] > -INF {
                phi -= mu * (z[i] - self.l[i]).ln();
            }
            if self.u[i] < INF {
                phi -= mu * (self.u[i] - z[i]).ln();
            }
        }
        phi
    }
}

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// Pushes `v` into the interior of [l, u] by `push` (IPOPT's bound_push / bound_frac: 1e-2).
fn push_inside(v: f64, l: f64, u: f64, push: f64) -> f64 {
    let (k1, k2) = (push, push);
    let mut v = v;
    if l > -INF && u < INF && l == u {
        return l;
    }
    if l > -INF {
        let p = if u < INF {
            (k1 * l.abs().max(1.0)).min(k2 * (u - l))
        } else {
            k1 * l.abs().max(1.0)
        };
        v = v.max(l + p);
    }
    if u < INF {
        let p = if l > -INF {
            (k1 * u.abs().max(1.0)).min(k2 * (u - l))
        } else {
            k1 * u.abs().max(1.0)
        };
        v = v.min(u - p);
    }
    v
}

/// Why a solve could not start.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SolveError {
    /// The problem description is invalid.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A callback failed or returned NaN at the starting point.
    #[error("at the starting point: {0}")]
    Start(String),
    /// The options are invalid (e.g. an L-BFGS memory of 0).
    #[error("invalid options: {0}")]
    Options(String),
}

/// Solves `nlp` from its initial point.
pub fn solve(nlp: &mut dyn Nlp, options: &IpmOptions) -> Result<Solution, SolveError> {
    let start = Instant::now();
    let c = check(nlp)?;
    let (n, m) = (c.n, c.m);
    if !(options.bound_relax_factor.is_finite() && options.bound_relax_factor >= 0.0) {
        return Err(SolveError::Options(format!(
            "bound_relax_factor must be finite and non-negative, got {}",
            options.bound_relax_factor
        )));
    }
    if let Some(t) = options.refinement_tol
        && !(t.is_finite() && t > 0.0)
    {
        return Err(SolveError::Options(format!(
            "refinement_tol must be positive and finite, got {t}"
        )));
    }
    let memory = match options.hessian {
        Hessian::LimitedMemory { memory: 0 } => {
            return Err(SolveError::Options(
                "the L-BFGS memory must be at least 1".into(),
            ));
        }
        Hessian::LimitedMemory { memory } => Some(memory),
        Hessian::Exact if !nlp.has_hessian() => Some(DEFAULT_MEMORY),
        Hessian::Exact => None,
    };
    let mut lbfgs = memory.map(Lbfgs::new);
    // With L-BFGS the sparse part of W is ξ I: the KKT pattern has the x diagonal only.
    let diagonal: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
    let hess_pattern: &[(usize, usize)] = if lbfgs.is_some() { &diagonal } else { &c.hess };
    // The restoration phase uses the problem's Hessian terms only when the solve does.
    let resto_hess: &[(usize, usize)] = if lbfgs.is_some() { &[] } else { &c.hess };
    // Fixed variables (x_L = x_U) stay at their value: bounds l = u are handled by keeping the
    // variable's step zero (huge diagonal); simplest exact treatment.
    let mut ineq = Vec::new();
    let mut slack_of_row = vec![None; m];
    for i in 0..m {
        if c.g_l[i] != c.g_u[i] {
            slack_of_row[i] = Some(ineq.len());
            ineq.push((i, ineq.len()));
        }
    }
    let ns = ineq.len();
    let nz = n + ns;
    let mut l = c.x_l.clone();
    let mut u = c.x_u.clone();
    for &(row, _) in &ineq {
        l.push(c.g_l[row]);
        u.push(c.g_u[row]);
    }
    let fixed: Vec<bool> = (0..nz).map(|i| l[i] == u[i]).collect();
    // IPOPT's bound relaxation: every finite bound of a variable that is not fixed, and of an
    // inequality row, moves outwards by bound_relax_factor × max(1, |bound|), at most 1e-4
    // (IPOPT's constr_viol_tol).
    let relax = options.bound_relax_factor;
    for i in 0..nz {
        if fixed[i] || relax == 0.0 {
            continue;
        }
        if l[i] > -INF {
            l[i] -= (relax * l[i].abs().max(1.0)).min(1e-4);
        }
        if u[i] < INF {
            u[i] += (relax * u[i].abs().max(1.0)).min(1e-4);
        }
    }
    let mut prob = Problem {
        nlp,
        n,
        m,
        ineq: ineq.clone(),
        l: l.iter()
            .zip(&fixed)
            .map(|(v, f)| if *f { -INF } else { *v })
            .collect(),
        u: u.iter()
            .zip(&fixed)
            .map(|(v, f)| if *f { INF } else { *v })
            .collect(),
        b: c.g_l.clone(),
        slack_of_row,
        fixed_value: (0..nz).map(|i| fixed[i].then_some(l[i])).collect(),
        callback_time: 0.0,
    };
    let (has_l, has_u): (Vec<bool>, Vec<bool>) = (
        prob.l.iter().map(|v| *v > -INF).collect(),
        prob.u.iter().map(|v| *v < INF).collect(),
    );

    // Starting point.
    let warm = options.warm_start.as_ref();
    if let Some(w) = warm
        && (w.x.len() != n || w.lambda.len() != m || w.z_lower.len() != n || w.z_upper.len() != n)
    {
        return Err(SolveError::Start(format!(
            "warm start has lengths x {}, λ {}, z_L {}, z_U {} for n = {n}, m = {m}",
            w.x.len(),
            w.lambda.len(),
            w.z_lower.len(),
            w.z_upper.len()
        )));
    }
    let push = if warm.is_some() { 1e-6 } else { 1e-2 };
    let x_start = warm.map_or(&c.x0, |w| &w.x);
    if let Some(i) = x_start.iter().position(|v| !v.is_finite()) {
        return Err(SolveError::Start(format!(
            "warm start x[{i}] is not finite"
        )));
    }
    let mut z = vec![0.0; nz];
    for i in 0..n {
        z[i] = if fixed[i] {
            l[i]
        } else {
            push_inside(x_start[i], l[i], u[i], push)
        };
    }
    let mut p = prob.eval(&z).map_err(SolveError::Start)?;
    for &(row, k) in &prob.ineq {
        z[n + k] = push_inside(p.g[row], l[n + k], u[n + k], push);
    }
    let (mut vl, mut vu) = (
        has_l
            .iter()
            .map(|h| if *h { 1.0 } else { 0.0 })
            .collect::<Vec<_>>(),
        has_u
            .iter()
            .map(|h| if *h { 1.0 } else { 0.0 })
            .collect::<Vec<_>>(),
    );
    if warm.is_none() && options.bound_mult_init == BoundMultInit::MuBased {
        for i in 0..nz {
            if has_l[i] {
                vl[i] = options.mu_init / (z[i] - prob.l[i]);
            }
            if has_u[i] {
                vu[i] = options.mu_init / (prob.u[i] - z[i]);
            }
        }
    }

    // Variables whose diagonal of W + Σ can be zero or tiny: not fixed, no Hessian diagonal
    // (Σ alone, which vanishes far from the bounds as μ → 0). The KKT factorisation pairs
    // each with a constraint row (2 × 2 pivots where the diagonal is small).
    let mut hess_diag = vec![false; n];
    for &(r, col) in hess_pattern {
        if r == col {
            hess_diag[r] = true;
        }
    }
    let unpivoted: Vec<usize> = (0..n).filter(|&i| !fixed[i] && !hess_diag[i]).collect();
    let kkt_options = KktOptions {
        unpivoted,
        condense_slacks: true,
        refinement_tol: options.refinement_tol,
    };
    let (mut kkt, layout) = Kkt::new(n, ns, m, hess_pattern, &c.jac, &ineq, &kkt_options);
    let n_in = layout.hess + layout.jac + ns;
    let mut input = vec![0.0; n_in];
    for v in &mut input[layout.hess + layout.jac..] {
        *v = -1.0;
    }
    let mut jac_vals = vec![0.0; layout.jac];
    let mut hess_vals = vec![0.0; layout.hess];
    let mut lin_time = 0.0;
    // The full Jacobian once (at the start); at the iterates only its entries that vary.
    let eval_jac =
        |prob: &mut Problem, x: &[f64], out: &mut [f64], full: bool| -> Result<(), String> {
            let t = Instant::now();
            if full {
                prob.nlp.jacobian_values(x, out).map_err(|e| e.0)?;
            } else {
                prob.nlp.jacobian_values_varying(x, out).map_err(|e| e.0)?;
            }
            prob.callback_time += t.elapsed().as_secs_f64();
            if finite(out) {
                Ok(())
            } else {
                Err("non-finite Jacobian value".into())
            }
        };
    let jt_times = |jac: &[f64], lambda: &[f64], out: &mut [f64]| {
        out.iter_mut().for_each(|v| *v = 0.0);
        for (k, &(r, col)) in c.jac.iter().enumerate() {
            out[col] += jac[k] * lambda[r];
        }
        for &(row, s) in &ineq {
            out[n + s] -= lambda[row];
        }
    };
    let fix_sigma = 1e20;

    // Least-squares multipliers: [I Jᵀ; J 0] (w, λ) = (−(∇f − v_L + v_U), 0).
    eval_jac(&mut prob, &z[..n], &mut jac_vals, true).map_err(SolveError::Start)?;
    input[layout.hess..layout.hess + layout.jac].copy_from_slice(&jac_vals);
    kkt.set(&input);
    let mut lambda = vec![0.0; m];
    if let Some(w) = warm {
        lambda.copy_from_slice(&w.lambda);
        for i in 0..n {
            if has_l[i] {
                vl[i] = w.z_lower[i].max(1e-6 * options.mu_init);
            }
            if has_u[i] {
                vu[i] = w.z_upper[i].max(1e-6 * options.mu_init);
            }
        }
        // Slack multipliers from the constraint multipliers' sign (∂L/∂s = −λ − v_L + v_U = 0).
        for &(row, k) in &prob.ineq {
            let i = n + k;
            if has_l[i] {
                vl[i] = (-lambda[row]).max(options.mu_init);
            }
            if has_u[i] {
                vu[i] = lambda[row].max(options.mu_init);
            }
        }
    } else if m > 0 {
        let sig: Vec<f64> = (0..nz)
            .map(|i| if fixed[i] { fix_sigma } else { 1.0 })
            .collect();
        if kkt.factor(&sig, 0.0, 1e-9).is_some() {
            let mut rhs = vec![0.0; nz + m];
            for i in 0..nz {
                let gi = if i < n { p.grad[i] } else { 0.0 };
                rhs[i] = -(gi - vl[i] + vu[i]);
            }
            kkt.solve(&sig, 0.0, &mut rhs);
            let est = &rhs[nz..];
            if norm_inf(est) <= 1e3 {
                lambda.copy_from_slice(est);
            }
        }
    }

    let mut mu = options.mu_init;
    let mut filter = Filter::default();
    let mut cz = prob.residual(&p, &z);
    let theta0 = norm1(&cz);
    let theta_max = 1e4 * theta0.max(1.0);
    let theta_min = 1e-4 * theta0.max(1.0);
    let mut delta_w_last = 0.0f64;
    let mut log = Vec::new();
    let mut status = Status::MaxIterations;
    let mut iter = 0;
    let mut grad_l = vec![0.0; nz];
    let mut jtl = vec![0.0; nz];
    let mut restorations = 0usize;
    let mut acceptable_count = 0usize;
    // IPOPT's soft restoration phase: Some(iterations in it).
    let mut soft_resto: Option<usize> = None;
    // The last iterate's x, ∇f and Jacobian, for the L-BFGS pair of the step from it.
    let mut previous: Option<(Vec<f64>, Vec<f64>, Vec<f64>)> = None;
    let mut dbg: (f64, f64, usize, char, f64, String) = (0.0, 0.0, 0, ' ', 0.0, String::new());
    let n_bounds = has_l.iter().chain(&has_u).filter(|h| **h).count();
    // Barrier::Adaptive: free mode (μ from the probing oracle) while the KKT error decreases,
    // `refs` the errors of the last accepted iterates; a monotone phase otherwise.
    let mut free_mode = options.barrier == Barrier::Adaptive && n_bounds > 0;
    let mut refs: Vec<f64> = Vec::new();
    // The same floor as the monotone update's (IPOPT's adaptive default is 1e-11: on the trot
    // that took 22 iterations against 20).
    let mu_min = options.tol / 10.0;
    let mut mu_max = f64::INFINITY;
    // IPOPT's watchdog: the active one, the successive shortened steps, and the μ it belongs
    // to (a new μ ends it where it is, as in IPOPT).
    let mut watchdog: Option<Watchdog> = None;
    let mut shortened = 0usize;
    let mut watchdog_mu = f64::NAN;
    loop {
        // Derivatives at the iterate.
        if let Err(e) = eval_jac(&mut prob, &z[..n], &mut jac_vals, false) {
            status = Status::InvalidNumber(e);
            break;
        }
        if let Some(lb) = lbfgs.as_mut() {
            if let Some((x_old, g_old, j_old)) = previous.take() {
                // s = x₊ − x, y = ∇ₓL(x₊, λ₊) − ∇ₓL(x, λ₊); fixed variables take no part.
                let mut s: Vec<f64> = (0..n).map(|i| z[i] - x_old[i]).collect();
                let mut y: Vec<f64> = (0..n).map(|i| p.grad[i] - g_old[i]).collect();
                for (k, &(r, col)) in c.jac.iter().enumerate() {
                    y[col] += (jac_vals[k] - j_old[k]) * lambda[r];
                }
                for i in 0..n {
                    if fixed[i] {
                        (s[i], y[i]) = (0.0, 0.0);
                    }
                }
                lb.update(&s, &y);
            }
            previous = Some((z[..n].to_vec(), p.grad.clone(), jac_vals.clone()));
        }
        jt_times(&jac_vals, &lambda, &mut grad_l);
        // Jᵀλ itself is the Newton step's right-hand side too (below: neither changes before).
        jtl.copy_from_slice(&grad_l);
        for i in 0..n {
            grad_l[i] += p.grad[i];
        }
        for i in 0..nz {
            grad_l[i] += -vl[i] + vu[i];
        }
        // Optimality error (IPOPT (5)), s_max = 100.
        let nb = has_l.iter().chain(&has_u).filter(|h| **h).count();
        let s_d = ((norm1(&lambda) + norm1(&vl) + norm1(&vu)) / ((m + nb).max(1) as f64))
            .max(100.0)
            / 100.0;
        let s_c = ((norm1(&vl) + norm1(&vu)) / (nb.max(1) as f64)).max(100.0) / 100.0;
        let dual_inf = (0..nz)
            .filter(|&i| !fixed[i])
            .fold(0.0f64, |a, i| a.max(grad_l[i].abs()));
        let primal_inf = norm_inf(&cz);
        let compl = |mu: f64| {
            let mut e = 0.0f64;
            for i in 0..nz {
                if has_l[i] {
                    e = e.max(((z[i] - prob.l[i]) * vl[i] - mu).abs());
                }
                if has_u[i] {
                    e = e.max(((prob.u[i] - z[i]) * vu[i] - mu).abs());
                }
            }
            e
        };
        let err0 = (dual_inf / s_d).max(primal_inf).max(compl(0.0) / s_c);
        if options.verbose {
            eprintln!(
                "{iter:4} f {:+.8e} inf_pr {primal_inf:.2e} inf_du {:.2e} mu {mu:.1e} a_pr {:.2e} a_du {:.2e} ls {} {} dw {:.1e} lim {}",
                p.f,
                dual_inf / s_d,
                dbg.0,
                dbg.1,
                dbg.2,
                dbg.3,
                dbg.4,
                dbg.5
            );
        }
        if err0 <= options.tol {
            status = Status::Optimal;
            break;
        }
        // IPOPT's acceptable point test (acceptable_constr_viol_tol and
        // acceptable_compl_inf_tol 1e-2, acceptable_dual_inf_tol 1e10).
        let acceptable_here = err0 <= options.acceptable_tol
            && primal_inf <= 1e-2
            && compl(0.0) <= 1e-2
            && dual_inf <= 1e10;
        if acceptable_here {
            acceptable_count += 1;
        } else {
            acceptable_count = 0;
        }
        if options.acceptable_iter > 0 && acceptable_count >= options.acceptable_iter {
            status = Status::Acceptable;
            break;
        }
        if options
            .objective_target
            .is_some_and(|target| p.f <= target && primal_inf <= options.tol)
        {
            status = Status::TargetReached;
            break;
        }
        if iter >= options.max_iter {
            break;
        }
        if norm_inf(&z[..n]) > 1e20 {
            status = Status::Diverging;
            break;
        }
        if options.barrier == Barrier::Adaptive && n_bounds > 0 {
            // The primal-dual KKT error, squared 2-norms over the dimensions (IPOPT's
            // quality_function_pd_system), and the average complementarity.
            let (mut c2, mut csum) = (0.0, 0.0);
            for i in 0..nz {
                if has_l[i] {
                    let v = (z[i] - prob.l[i]) * vl[i];
                    c2 += v * v;
                    csum += v;
                }
                if has_u[i] {
                    let v = (prob.u[i] - z[i]) * vu[i];
                    c2 += v * v;
                    csum += v;
                }
            }
            let n_free = (0..nz).filter(|&i| !fixed[i]).count().max(1);
            let d2: f64 = (0..nz)
                .filter(|&i| !fixed[i])
                .map(|i| grad_l[i] * grad_l[i])
                .sum();
            let p2: f64 = cz.iter().map(|v| v * v).sum();
            let e = d2 / n_free as f64 + p2 / m.max(1) as f64 + c2 / n_bounds as f64;
            let avg_compl = csum / n_bounds as f64;
            if mu_max.is_infinite() {
                // IPOPT adaptive_mu_max_fact: 1e3 × the first average complementarity.
                mu_max = 1e3 * avg_compl.max(options.tol);
            }
            let progress = refs.len() < 4 || refs.iter().any(|r| e <= 0.9999 * r);
            if free_mode && !progress {
                free_mode = false;
                mu = (0.8 * avg_compl).clamp(mu_min, mu_max);
                filter.reset();
            } else if !free_mode && progress {
                free_mode = true;
            }
            if free_mode {
                refs.push(e);
                if refs.len() > 4 {
                    refs.remove(0);
                }
            }
        }
        // Monotone barrier update (in the adaptive strategy's monotone phase too).
        if !free_mode {
            loop {
                let err_mu = (dual_inf / s_d).max(primal_inf).max(compl(mu) / s_c);
                if err_mu > 10.0 * mu || mu <= options.tol / 10.0 {
                    break;
                }
                mu = (options.tol / 10.0).max((0.2 * mu).min(mu.powf(1.5)));
                filter.reset();
            }
        }
        let mut tau = 0.99f64.max(1.0 - mu);

        // KKT values.
        let obj_factor = 1.0;
        let lam_g: Vec<f64> = lambda.clone();
        if let Some(lb) = &lbfgs {
            hess_vals.iter_mut().for_each(|v| *v = lb.xi);
        } else {
            let tc = Instant::now();
            let r = prob
                .nlp
                .hessian_values(&z[..n], obj_factor, &lam_g, &mut hess_vals);
            prob.callback_time += tc.elapsed().as_secs_f64();
            if let Err(e) = r {
                status = Status::CallbackFailed(e.0);
                break;
            }
            if !finite(&hess_vals) {
                status = Status::InvalidNumber("non-finite Hessian value".into());
                break;
            }
        }
        let t = Instant::now();
        input[..layout.hess].copy_from_slice(&hess_vals);
        input[layout.hess..layout.hess + layout.jac].copy_from_slice(&jac_vals);
        kkt.set(&input);
        let sigma: Vec<f64> = (0..nz)
            .map(|i| {
                if fixed[i] {
                    return fix_sigma;
                }
                let mut s = 0.0;
                if has_l[i] {
                    s += vl[i] / (z[i] - prob.l[i]);
                }
                if has_u[i] {
                    s += vu[i] / (prob.u[i] - z[i]);
                }
                s
            })
            .collect();
        // Inertia correction (IPOPT Algorithm IC).
        let mut delta_c = 1e-9;
        let mut delta_w = 0.0;
        let mut low_rank: Option<LowRank> = None;
        let mut ok = factor_kkt(
            &mut kkt,
            lbfgs.as_mut(),
            &sigma,
            0.0,
            delta_c,
            n,
            &mut low_rank,
        );
        if !ok
            && let Some(dw) = perturb(
                &mut kkt,
                lbfgs.as_mut(),
                &sigma,
                first_perturbation(delta_w_last),
                delta_w_last,
                delta_c,
                n,
                &mut low_rank,
            )
        {
            ok = true;
            delta_w = dw;
            delta_w_last = dw;
        }
        // No step (δ_w beyond 1e20): with constraints, IPOPT's fallback is the restoration
        // phase (below, through an empty line search; an active watchdog returns to its start
        // instead), without them the solve ends.
        if !ok && m == 0 {
            lin_time += t.elapsed().as_secs_f64();
            status = Status::StepComputationFailed;
            break;
        }
        // The Newton step for the gradient `grad` of the (barrier) objective in z: the solution
        // of K (dz, dλ) = −(grad + Jᵀλ; c), fixed variables not moving.
        // Also IPOPT's residual ratio of the refined solve.
        let newton = |kkt: &mut Kkt,
                      lbfgs: Option<&Lbfgs>,
                      low_rank: Option<&LowRank>,
                      delta_w: f64,
                      coarse: Option<f64>,
                      grad: &dyn Fn(usize) -> f64|
         -> (Vec<f64>, f64) {
            let mut rhs = vec![0.0; nz + m];
            for i in 0..nz {
                rhs[i] = if fixed[i] { 0.0 } else { -(grad(i) + jtl[i]) };
            }
            for i in 0..m {
                rhs[nz + i] = -cz[i];
            }
            let ratio = solve_kkt(kkt, lbfgs, low_rank, &sigma, delta_w, n, &mut rhs, coarse);
            (rhs, ratio)
        };
        if free_mode && ok {
            // Mehrotra's probing: the affine-scaling step (μ = 0) with this factorisation. It
            // only sets σ, so its solve is refined to PROBE_REFINEMENT_TOL, not to the step's
            // tolerance (on the trot most probes then take one triangular solve, not 2–3).
            let coarse = Some(PROBE_REFINEMENT_TOL);
            let (rhs, _) = newton(
                &mut kkt,
                lbfgs.as_ref(),
                low_rank.as_ref(),
                delta_w,
                coarse,
                &|i| {
                    if i < n { p.grad[i] } else { 0.0 }
                },
            );
            let (mut a_p, mut a_d) = (1.0f64, 1.0f64);
            let (mut csum, mut dl, mut du) = (0.0, vec![0.0; nz], vec![0.0; nz]);
            for i in 0..nz {
                let d = if fixed[i] { 0.0 } else { rhs[i] };
                if has_l[i] {
                    let g = z[i] - prob.l[i];
                    csum += g * vl[i];
                    dl[i] = -vl[i] - vl[i] / g * d;
                    if d < 0.0 {
                        a_p = a_p.min(-g / d);
                    }
                    if dl[i] < 0.0 {
                        a_d = a_d.min(-vl[i] / dl[i]);
                    }
                }
                if has_u[i] {
                    let g = prob.u[i] - z[i];
                    csum += g * vu[i];
                    du[i] = -vu[i] + vu[i] / g * d;
                    if d > 0.0 {
                        a_p = a_p.min(g / d);
                    }
                    if du[i] < 0.0 {
                        a_d = a_d.min(-vu[i] / du[i]);
                    }
                }
            }
            let mut caff = 0.0;
            for i in 0..nz {
                let d = if fixed[i] { 0.0 } else { rhs[i] };
                if has_l[i] {
                    caff += (z[i] + a_p * d - prob.l[i]) * (vl[i] + a_d * dl[i]);
                }
                if has_u[i] {
                    caff += (prob.u[i] - z[i] - a_p * d) * (vu[i] + a_d * du[i]);
                }
            }
            // σ at most IPOPT's sigma_max (100); τ from the optimality error as in IPOPT's
            // free mode.
            let sigma_c = (caff / csum).powi(3).min(100.0);
            mu = (sigma_c * csum / n_bounds as f64).clamp(mu_min, mu_max);
            tau = 0.99f64.max(1.0 - err0);
            filter.reset();
        }
        // Right-hand side −(∇φ_μ + Jᵀλ; c).
        let mut grad_phi = vec![0.0; nz];
        for i in 0..nz {
            let gi = if i < n { p.grad[i] } else { 0.0 };
            let mut b = gi;
            if has_l[i] {
                b -= mu / (z[i] - prob.l[i]);
            }
            if has_u[i] {
                b += mu / (prob.u[i] - z[i]);
            }
            grad_phi[i] = b;
        }
        let (mut rhs, mut ratio) = if ok {
            newton(
                &mut kkt,
                lbfgs.as_ref(),
                low_rank.as_ref(),
                delta_w,
                None,
                &|i| grad_phi[i],
            )
        } else {
            (vec![0.0; nz + m], 0.0)
        };
        // A solve that stays inaccurate after the refinement (IPOPT's residual ratio above
        // residual_ratio_singular, 1e-5) comes from a factorisation that is numerically
        // singular for the pivot-free LDLᵀ, whatever its inertia. As IPOPT does for a singular
        // matrix: regularise the constraint block (δ_c = 1e-8 μ^¼, IPOPT's
        // jacobian_regularization_value and _exponent) and raise δ_w along the inertia
        // correction's ladder until the solve is accurate (beyond 1e20: no step).
        while ok && ratio > 1e-5 {
            delta_c = delta_c.max(1e-8 * mu.powf(0.25));
            let start = if delta_w == 0.0 {
                first_perturbation(delta_w_last)
            } else {
                delta_w * perturbation_growth(delta_w_last, delta_w)
            };
            let found = perturb(
                &mut kkt,
                lbfgs.as_mut(),
                &sigma,
                start,
                delta_w_last,
                delta_c,
                n,
                &mut low_rank,
            );
            ok = found.is_some();
            if let Some(dw) = found {
                delta_w = dw;
                delta_w_last = dw;
                (rhs, ratio) = newton(
                    &mut kkt,
                    lbfgs.as_ref(),
                    low_rank.as_ref(),
                    delta_w,
                    None,
                    &|i| grad_phi[i],
                );
            } else {
                rhs.iter_mut().for_each(|v| *v = 0.0);
            }
        }
        lin_time += t.elapsed().as_secs_f64();
        let (dz, dlam) = rhs.split_at(nz);
        let (mut dz, mut dlam) = (dz.to_vec(), dlam.to_vec());
        // Fixed variables do not move (their huge Σ makes the step ~1e-20; make it exact).
        for i in 0..nz {
            if fixed[i] {
                dz[i] = 0.0;
            }
        }
        let mut dvl: Vec<f64> = (0..nz)
            .map(|i| {
                if has_l[i] {
                    mu / (z[i] - prob.l[i]) - vl[i] - vl[i] / (z[i] - prob.l[i]) * dz[i]
                } else {
                    0.0
                }
            })
            .collect();
        let mut dvu: Vec<f64> = (0..nz)
            .map(|i| {
                if has_u[i] {
                    mu / (prob.u[i] - z[i]) - vu[i] + vu[i] / (prob.u[i] - z[i]) * dz[i]
                } else {
                    0.0
                }
            })
            .collect();
        // Fraction to the boundary.
        let frac = |x: &[f64], d: &[f64], lo: &[f64], hi: &[f64]| -> f64 {
            let mut a = 1.0f64;
            for i in 0..x.len() {
                if lo[i] > -INF && d[i] < 0.0 {
                    a = a.min(-tau * (x[i] - lo[i]) / d[i]);
                }
                if hi[i] < INF && d[i] > 0.0 {
                    a = a.min(tau * (hi[i] - x[i]) / d[i]);
                }
            }
            a
        };
        let mut alpha_max = if ok {
            frac(&z, &dz, &prob.l, &prob.u)
        } else {
            0.0
        };
        if options.verbose {
            let mut lim = String::new();
            let mut a = 1.0f64;
            for i in 0..nz {
                let ai = if prob.l[i] > -INF && dz[i] < 0.0 {
                    -tau * (z[i] - prob.l[i]) / dz[i]
                } else if prob.u[i] < INF && dz[i] > 0.0 {
                    tau * (prob.u[i] - z[i]) / dz[i]
                } else {
                    1.0
                };
                if ai < a {
                    a = ai;
                    lim = format!(
                        "{}{} d {:.1e} gap {:.1e}",
                        if i < n { "x" } else { "s" },
                        if i < n { i } else { i - n },
                        dz[i],
                        (z[i] - prob.l[i]).min(prob.u[i] - z[i])
                    );
                }
            }
            dbg.5 = lim;
        }
        let mut ls_count = 0usize;
        let mut alpha_z = 1.0f64;
        for i in 0..nz {
            if has_l[i] && dvl[i] < 0.0 {
                alpha_z = alpha_z.min(-tau * vl[i] / dvl[i]);
            }
            if has_u[i] && dvu[i] < 0.0 {
                alpha_z = alpha_z.min(-tau * vu[i] / dvu[i]);
            }
        }

        // Filter line search (IPOPT section 2.3) with second-order corrections.
        let theta = norm1(&cz);
        let phi = prob.barrier(&p, &z, mu);
        let dphi: f64 = (0..nz).map(|i| grad_phi[i] * dz[i]).sum();
        // The watchdog (IPOPT's BacktrackingLineSearch): a new μ ends it; after
        // `watchdog_shortened_iter_trigger` successive shortened steps it starts here.
        if mu != watchdog_mu {
            watchdog = None;
            shortened = 0;
            watchdog_mu = mu;
        }
        let trigger = options.watchdog_shortened_iter_trigger;
        if watchdog.is_none() && soft_resto.is_none() && trigger > 0 && shortened >= trigger {
            watchdog = Some(Watchdog {
                z: z.clone(),
                p: p.clone(),
                cz: cz.clone(),
                lambda: lambda.clone(),
                vl: vl.clone(),
                vu: vu.clone(),
                dz: dz.clone(),
                dlam: dlam.clone(),
                dvl: dvl.clone(),
                dvu: dvu.clone(),
                alpha_z,
                alpha_max,
                theta,
                phi,
                dphi,
                trials: 0,
            });
        }
        // The reference values of the acceptance tests: the iterate's, or while the watchdog
        // is active (and after it returned) those of the iterate where it started.
        let (theta, phi, dphi) = watchdog
            .as_ref()
            .map_or((theta, phi, dphi), |w| (w.theta, w.phi, w.dphi));
        let (s_phi, s_theta, delta, eta, g_theta, g_phi): (f64, f64, f64, f64, f64, f64) =
            (2.3, 1.1, 1.0, 1e-8, 1e-5, 1e-8);
        let alpha_min = {
            let mut a: f64 = g_theta;
            if dphi < 0.0 {
                a = a.min(g_phi * theta / -dphi);
                if theta <= theta_min {
                    a = a.min(delta * theta.powf(s_theta) / (-dphi).powf(s_phi));
                }
            }
            0.05 * a
        };
        let trial = |prob: &mut Problem, zt: &[f64]| -> Option<(Point, f64, f64)> {
            let pt = prob.eval(zt).ok()?;
            let th = norm1(&prob.residual(&pt, zt));
            let ph = prob.barrier(&pt, zt, mu);
            ph.is_finite().then_some((pt, th, ph))
        };
        // IPOPT's Compare_le: a ≤ b up to 10 ε |base|.
        let le = |a: f64, b: f64, base: f64| a - b <= 10.0 * f64::EPSILON * base.abs();
        let switching =
            |a: f64| dphi < 0.0 && a * (-dphi).powf(s_phi) > delta * theta.powf(s_theta);
        let armijo = |ph: f64, a: f64| le(ph - phi, eta * a * dphi, phi);
        // Some(augment the filter) if the trial point (θ, φ), tested with the step a, is
        // accepted (IPOPT's FilterLSAcceptor): the Armijo condition where θ ≤ θ_min and the
        // switching condition holds, else a sufficient decrease of θ or φ (and no increase of φ
        // by more than 10^5 of its magnitude, IPOPT's obj_max_inc); then acceptable to the
        // filter. The filter is augmented unless the step is of f-type (switching condition and
        // Armijo at the point), whatever θ_min.
        let decide = |th: f64, ph: f64, a: f64, filter: &mut Filter| -> Option<bool> {
            if th > theta_max {
                return None;
            }
            let current = if theta <= theta_min && switching(a) {
                armijo(ph, a)
            } else {
                let base = if phi.abs() > 10.0 {
                    phi.abs().log10()
                } else {
                    1.0
                };
                let too_fast = ph > phi && (ph - phi).log10() > 5.0 + base;
                !too_fast
                    && (le(th, (1.0 - g_theta) * theta, theta) || le(ph - phi, -g_phi * theta, phi))
            };
            if !current {
                filter.last_rejected_by_filter = false;
                return None;
            }
            if !filter.acceptable(th, ph) {
                filter.last_rejected_by_filter = true;
                return None;
            }
            filter.accepted();
            Some(!(switching(a) && armijo(ph, a)))
        };
        let mut alpha = alpha_max;
        let mut accepted: Option<Accepted> = None;
        let mut first = true;
        // Backtracking cuts of the accepted step (IPOPT's n_steps), and the watchdog's mark
        // for the log ('w' a full step let through, 'W' the watchdog's success).
        let mut n_steps = 0usize;
        let mut watchdog_mark = None;
        if let Some(mut w) = watchdog.take() {
            // One trial, the full step, tested against the watchdog's reference with its
            // step α (IPOPT's watchdog_alpha_primal_test); no second-order correction.
            ls_count += 1;
            let zt: Vec<f64> = (0..nz).map(|i| z[i] + alpha * dz[i]).collect();
            let ev = if ok { trial(&mut prob, &zt) } else { None };
            let mut back = ev.is_none();
            let mut keep = false;
            if let Some((pt, th, ph)) = ev {
                if let Some(augment) = decide(th, ph, w.alpha_max, &mut filter) {
                    accepted = Some((zt, pt, augment, alpha, None));
                    watchdog_mark = Some('W');
                } else {
                    w.trials += 1;
                    if w.trials > options.watchdog_trial_iter_max {
                        back = true;
                    } else {
                        // Taken although not acceptable; the filter stays as it is.
                        accepted = Some((zt, pt, false, alpha, None));
                        watchdog_mark = Some('w');
                        keep = true;
                    }
                }
            }
            if keep {
                watchdog = Some(w);
            } else if back {
                // Return to where the watchdog started and backtrack along its direction
                // from half its step (IPOPT's StopWatchDog and skip_first_trial_point).
                Watchdog {
                    z,
                    p,
                    cz,
                    lambda,
                    vl,
                    vu,
                    dz,
                    dlam,
                    dvl,
                    dvu,
                    alpha_z,
                    alpha_max,
                    ..
                } = w;
                alpha = 0.5 * alpha_max;
                first = false;
                shortened = 0;
                // The step is from the watchdog's start, not from this iterate.
                previous = None;
            }
        }
        // In the soft restoration phase the step is the soft restoration step, no backtracking.
        while soft_resto.is_none()
            && accepted.is_none()
            && alpha >= alpha_min.min(alpha_max)
            && alpha > 1e-16
        {
            ls_count += 1;
            let zt: Vec<f64> = (0..nz).map(|i| z[i] + alpha * dz[i]).collect();
            if let Some((pt, th, ph)) = trial(&mut prob, &zt) {
                if let Some(augment) = decide(th, ph, alpha, &mut filter) {
                    accepted = Some((zt, pt, augment, alpha, None));
                    break;
                }
                if first && th >= theta {
                    // Second-order correction: c_soc = α c(z) + c(z + α d), up to 4 times.
                    let ct = prob.residual(&pt, &zt);
                    let mut c_soc: Vec<f64> = (0..m).map(|i| alpha * cz[i] + ct[i]).collect();
                    let mut theta_old = th;
                    for _ in 0..4 {
                        let mut r = vec![0.0; nz + m];
                        for i in 0..nz {
                            // IPOPT's SOC: the dual-infeasibility part of the right-hand side
                            // unchanged, the constraint part c_soc (Wächter & Biegler 2006,
                            // section 2.4).
                            r[i] = if fixed[i] {
                                0.0
                            } else {
                                -(grad_phi[i] + jtl[i])
                            };
                        }
                        for i in 0..m {
                            r[nz + i] = -c_soc[i];
                        }
                        solve_kkt(
                            &mut kkt,
                            lbfgs.as_ref(),
                            low_rank.as_ref(),
                            &sigma,
                            delta_w,
                            n,
                            &mut r,
                            None,
                        );
                        for i in 0..nz {
                            if fixed[i] {
                                r[i] = 0.0;
                            }
                        }
                        let alpha_soc = frac(&z, &r[..nz], &prob.l, &prob.u);
                        let zs: Vec<f64> = (0..nz).map(|i| z[i] + alpha_soc * r[i]).collect();
                        let Some((ps, ths, phs)) = trial(&mut prob, &zs) else {
                            break;
                        };
                        if let Some(augment) = decide(ths, phs, alpha, &mut filter) {
                            accepted = Some((zs, ps, augment, alpha_soc, Some(r.clone())));
                            break;
                        }
                        if ths > 0.99 * theta_old {
                            break;
                        }
                        let cs = prob.residual(&ps, &zs);
                        for i in 0..m {
                            c_soc[i] = alpha_soc * c_soc[i] + cs[i];
                        }
                        theta_old = ths;
                    }
                    if accepted.is_some() {
                        break;
                    }
                }
            }
            first = false;
            alpha *= 0.5;
            n_steps += 1;
        }
        let Some((zt, pt, augment, a, soc)) = accepted else {
            // IPOPT's soft restoration phase: before the restoration phase (with the current
            // point added to the filter), and for at most 10 iterations, the primal-dual step
            // with the common step min(α_max, α_z) is taken if it is acceptable to the filter
            // (then the phase ends) or reduces the primal-dual error of the barrier problem by
            // a factor 0.9999 (IPOPT's soft_resto_pderror_reduction_factor).
            if soft_resto.is_none() {
                filter
                    .entries
                    .push(((1.0 - g_theta) * theta, phi - g_phi * theta));
            }
            let mu_pd = if free_mode { 0.0 } else { mu };
            let (bl, bu) = (prob.l.clone(), prob.u.clone());
            let pd_error = |zz: &[f64], gl: &[f64], cc: &[f64], l: &[f64], u: &[f64]| -> f64 {
                let dual: f64 = (0..nz).filter(|&i| !fixed[i]).map(|i| gl[i].abs()).sum();
                let mut compl_sum = 0.0;
                for i in 0..nz {
                    if has_l[i] {
                        compl_sum += ((zz[i] - bl[i]) * l[i] - mu_pd).abs();
                    }
                    if has_u[i] {
                        compl_sum += ((bu[i] - zz[i]) * u[i] - mu_pd).abs();
                    }
                }
                let n_free = (0..nz).filter(|&i| !fixed[i]).count().max(1);
                dual / n_free as f64
                    + norm1(cc) / m.max(1) as f64
                    + compl_sum / n_bounds.max(1) as f64
            };
            let soft = if soft_resto.is_none_or(|k| k < 10) {
                let a_s = alpha_max.min(alpha_z);
                let zs: Vec<f64> = (0..nz).map(|i| z[i] + a_s * dz[i]).collect();
                let lam_s: Vec<f64> = (0..m).map(|i| lambda[i] + a_s * dlam[i]).collect();
                let vl_s: Vec<f64> = (0..nz).map(|i| vl[i] + a_s * dvl[i]).collect();
                let vu_s: Vec<f64> = (0..nz).map(|i| vu[i] + a_s * dvu[i]).collect();
                trial(&mut prob, &zs).and_then(|(ps, ths, phs)| {
                    if decide(ths, phs, 0.0, &mut filter).is_some() {
                        return Some((zs, ps, lam_s, vl_s, vu_s, true));
                    }
                    let mut jac_s = jac_vals.clone();
                    eval_jac(&mut prob, &zs[..n], &mut jac_s, false).ok()?;
                    let mut gl = vec![0.0; nz];
                    jt_times(&jac_s, &lam_s, &mut gl);
                    for i in 0..n {
                        gl[i] += ps.grad[i];
                    }
                    for i in 0..nz {
                        gl[i] += -vl_s[i] + vu_s[i];
                    }
                    let cs = prob.residual(&ps, &zs);
                    let reduced = pd_error(&zs, &gl, &cs, &vl_s, &vu_s)
                        <= 0.9999 * pd_error(&z, &grad_l, &cz, &vl, &vu);
                    reduced.then_some((zs, ps, lam_s, vl_s, vu_s, false))
                })
            } else {
                None
            };
            if let Some((zs, ps, mut lam_s, mut vl_s, mut vu_s, original)) = soft {
                if original && soft_resto.is_some() {
                    // IPOPT, leaving the soft restoration phase through its original criterion,
                    // takes the iteration's regular dual step once more over the soft one:
                    // λ with the (never set, zero) primal step, the bound multipliers with α_z.
                    lam_s = lambda.clone();
                    vl_s = (0..nz).map(|i| vl[i] + alpha_z * dvl[i]).collect();
                    vu_s = (0..nz).map(|i| vu[i] + alpha_z * dvu[i]).collect();
                }
                soft_resto = if original {
                    None
                } else {
                    Some(soft_resto.map_or(1, |k| k + 1))
                };
                z = zs;
                p = ps;
                cz = prob.residual(&p, &z);
                lambda = lam_s;
                for i in 0..nz {
                    if has_l[i] {
                        let d = z[i] - prob.l[i];
                        vl[i] = vl_s[i].clamp(mu / (1e10 * d), 1e10 * mu / d);
                    }
                    if has_u[i] {
                        let d = prob.u[i] - z[i];
                        vu[i] = vu_s[i].clamp(mu / (1e10 * d), 1e10 * mu / d);
                    }
                }
                dbg.2 = ls_count;
                dbg.3 = if original { 'S' } else { 's' };
                iter += 1;
                log.push(IterationLog::of(
                    p.f,
                    &cz,
                    dual_inf / s_d,
                    mu,
                    alpha_max.min(alpha_z),
                    delta_w,
                ));
                continue;
            }
            soft_resto = None;
            // IPOPT calls no restoration at an acceptable point: the line search fails there
            // when the step is dominated by rounding, and minimising the infeasibility from a
            // feasible point can only move away from it.
            if acceptable_here {
                status = Status::Acceptable;
                break;
            }
            // No acceptable step: the feasibility restoration phase minimises the
            // infeasibility from here; a minimum with ‖c‖ > 0 is a locally infeasible point.
            restorations += 1;
            let theta_here = theta;
            let resto = restore(&mut prob, &z, &c.jac, resto_hess, mu, options);
            // The restoration's jump is no quasi-Newton step: start the memory afresh.
            previous = None;
            if let Some(lb) = lbfgs.as_mut() {
                lb.reset();
            }
            match resto {
                Some((zr, theta_r)) if theta_r < 0.9 * theta_here && restorations <= 20 => {
                    let Ok(pr) = prob.eval(&zr) else {
                        status = Status::RestorationFailed;
                        break;
                    };
                    z = zr;
                    p = pr;
                    cz = prob.residual(&p, &z);
                    lambda.iter_mut().for_each(|v| *v = 0.0);
                    for i in 0..nz {
                        if has_l[i] {
                            vl[i] = (mu / (z[i] - prob.l[i])).min(1e3);
                        }
                        if has_u[i] {
                            vu[i] = (mu / (prob.u[i] - z[i])).min(1e3);
                        }
                    }
                    filter.reset();
                    filter.entries.push((theta_here, f64::INFINITY));
                    shortened = 0;
                    iter += 1;
                    log.push(IterationLog {
                        objective: p.f,
                        primal_infeasibility: norm_inf(&cz),
                        dual_infeasibility: f64::NAN,
                        mu,
                        alpha: f64::NAN,
                        delta_w: f64::NAN,
                    });
                    continue;
                }
                Some((_, theta_r)) if theta_r > options.tol.sqrt() => {
                    status = Status::LocallyInfeasible;
                    break;
                }
                _ => {
                    status = Status::RestorationFailed;
                    break;
                }
            }
        };
        if augment {
            filter
                .entries
                .push(((1.0 - g_theta) * theta, phi - g_phi * theta));
        }
        // IPOPT counts the successive iterations whose step was cut.
        shortened = if n_steps == 0 { 0 } else { shortened + 1 };
        dbg.2 = ls_count;
        dbg.3 = if let Some(mark) = watchdog_mark {
            mark
        } else if soc.is_some() {
            'S'
        } else if augment {
            'h'
        } else {
            'f'
        };
        // After a second-order correction the multipliers follow its direction, as in IPOPT.
        let (dlam, dvl, dvu, alpha_z) = match soc {
            None => (dlam, dvl, dvu, alpha_z),
            Some(r) => {
                let d = &r[..nz];
                let dvl: Vec<f64> = (0..nz)
                    .map(|i| {
                        if has_l[i] {
                            let g = z[i] - prob.l[i];
                            mu / g - vl[i] - vl[i] / g * d[i]
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let dvu: Vec<f64> = (0..nz)
                    .map(|i| {
                        if has_u[i] {
                            let g = prob.u[i] - z[i];
                            mu / g - vu[i] + vu[i] / g * d[i]
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let mut az = 1.0f64;
                for i in 0..nz {
                    if has_l[i] && dvl[i] < 0.0 {
                        az = az.min(-tau * vl[i] / dvl[i]);
                    }
                    if has_u[i] && dvu[i] < 0.0 {
                        az = az.min(-tau * vu[i] / dvu[i]);
                    }
                }
                (r[nz..].to_vec(), dvl, dvu, az)
            }
        };
        z = zt;
        p = pt;
        cz = prob.residual(&p, &z);
        for i in 0..m {
            lambda[i] += a * dlam[i];
        }
        for i in 0..nz {
            if has_l[i] {
                vl[i] += alpha_z * dvl[i];
                let d = z[i] - prob.l[i];
                vl[i] = vl[i].clamp(mu / (1e10 * d), 1e10 * mu / d);
            }
            if has_u[i] {
                vu[i] += alpha_z * dvu[i];
                let d = prob.u[i] - z[i];
                vu[i] = vu[i].clamp(mu / (1e10 * d), 1e10 * mu / d);
            }
        }
        dbg.5 = format!("st {:.0e} {}", kkt.static_shift(), dbg.5);
        dbg.0 = a;
        dbg.1 = alpha_z;
        dbg.4 = delta_w;
        iter += 1;
        log.push(IterationLog::of(p.f, &cz, dual_inf / s_d, mu, a, delta_w));
    }
    let x = z[..n].to_vec();
    let mut viol = norm_inf(&cz);
    for i in 0..n {
        viol = viol.max(c.x_l[i] - x[i]).max(x[i] - c.x_u[i]);
    }
    for i in 0..m {
        viol = viol.max(c.g_l[i] - p.g[i]).max(p.g[i] - c.g_u[i]);
    }
    Ok(Solution {
        status,
        objective: p.f,
        constraints: p.g.clone(),
        max_violation: viol.max(0.0),
        x,
        lambda,
        z_lower: vl[..n].to_vec(),
        z_upper: vu[..n].to_vec(),
        iterations: iter,
        log,
        solve_time: start.elapsed().as_secs_f64(),
        callback_time: prob.callback_time,
        linear_solver_time: lin_time,
    })
}

/// The feasibility-restoration problem: min ½‖c(z)‖² + ½ ζ ‖D (z − z_R)‖² over z = (x, s)
/// within the bounds, D = diag(min(1, 1/|z_R,i|)), ζ = 1e-6 (a small proximity term keeps the
/// Hessian regular where c does not determine z). Exact Hessian JᵀJ + Σ cᵢ ∇²gᵢ + ζ D².
struct Restoration<'p, 'n> {
    prob: &'p mut Problem<'n>,
    z_r: Vec<f64>,
    d2: Vec<f64>,
    zeta: f64,
    jac: Vec<(usize, usize)>,
    /// Rows of the Jacobian: (column, entry index) of each.
    rows: Vec<Vec<(usize, usize)>>,
    hess: Vec<(usize, usize)>,
    /// Lower-triangle structure and, per structure entry, its position.
    structure: Vec<(usize, usize)>,
    index: std::collections::HashMap<(usize, usize), usize>,
}

impl<'p, 'n> Restoration<'p, 'n> {
    fn new(
        prob: &'p mut Problem<'n>,
        z_r: &[f64],
        jac: &[(usize, usize)],
        hess: &[(usize, usize)],
    ) -> Self {
        let (n, m) = (prob.n, prob.m);
        let nz = z_r.len();
        let mut rows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); m];
        for (k, &(r, col)) in jac.iter().enumerate() {
            rows[r].push((col, k));
        }
        let mut set = std::collections::BTreeSet::new();
        for i in 0..nz {
            set.insert((i, i));
        }
        for &(r, col) in hess {
            set.insert((r.max(col), r.min(col)));
        }
        for r in 0..m {
            let mut cols: Vec<usize> = rows[r].iter().map(|e| e.0).collect();
            if let Some(k) = prob.slack_of_row[r] {
                cols.push(n + k);
            }
            for &a in &cols {
                for &b in &cols {
                    if a >= b {
                        set.insert((a, b));
                    }
                }
            }
        }
        let structure: Vec<(usize, usize)> = set.into_iter().collect();
        let index = structure.iter().enumerate().map(|(k, e)| (*e, k)).collect();
        let d2 = z_r
            .iter()
            .map(|v| (1.0f64).min(1.0 / v.abs()).powi(2))
            .collect();
        Restoration {
            prob,
            z_r: z_r.to_vec(),
            d2,
            zeta: 1e-6,
            jac: jac.to_vec(),
            rows,
            hess: hess.to_vec(),
            structure,
            index,
        }
    }

    fn residual_and_jacobian(&mut self, z: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
        let n = self.prob.n;
        let p = self.prob.eval(z).map_err(EvalError)?;
        let c = self.prob.residual(&p, z);
        let mut jv = vec![0.0; self.jac.len()];
        self.prob.nlp.jacobian_values(&z[..n], &mut jv)?;
        Ok((c, jv))
    }
}

impl Nlp for Restoration<'_, '_> {
    fn num_variables(&self) -> usize {
        self.z_r.len()
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], _: &mut [f64], _: &mut [f64]) {
        x_l.copy_from_slice(&self.prob.l);
        x_u.copy_from_slice(&self.prob.u);
        // Fixed variables stay fixed in the restoration too.
        for (i, v) in self.prob.fixed_value.iter().enumerate() {
            if let Some(v) = v {
                (x_l[i], x_u[i]) = (*v, *v);
            }
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.z_r)
    }
    fn objective(&mut self, z: &[f64]) -> Result<f64, EvalError> {
        let p = self.prob.eval(z).map_err(EvalError)?;
        let c = self.prob.residual(&p, z);
        let prox: f64 = (0..z.len())
            .map(|i| self.d2[i] * (z[i] - self.z_r[i]).powi(2))
            .sum();
        Ok(0.5 * c.iter().map(|v| v * v).sum::<f64>() + 0.5 * self.zeta * prox)
    }
    fn gradient(&mut self, z: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let n = self.prob.n;
        let (c, jv) = self.residual_and_jacobian(z)?;
        for i in 0..z.len() {
            grad[i] = self.zeta * self.d2[i] * (z[i] - self.z_r[i]);
        }
        for (k, &(r, col)) in self.jac.iter().enumerate() {
            grad[col] += jv[k] * c[r];
        }
        for r in 0..c.len() {
            if let Some(s) = self.prob.slack_of_row[r] {
                grad[n + s] -= c[r];
            }
        }
        Ok(())
    }
    fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.structure.clone()
    }
    fn hessian_values(
        &mut self,
        z: &[f64],
        obj_factor: f64,
        _: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.prob.n;
        let (c, jv) = self.residual_and_jacobian(z)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..z.len() {
            values[self.index[&(i, i)]] += self.zeta * self.d2[i];
        }
        // Σ cᵢ ∇²gᵢ: the problem's Hessian with σ = 0 and λ = c.
        // (Without the problem's Hessian, i.e. under L-BFGS, the Gauss–Newton part alone.)
        let mut hv = vec![0.0; self.hess.len()];
        if !self.hess.is_empty() {
            self.prob.nlp.hessian_values(&z[..n], 0.0, &c, &mut hv)?;
        }
        for (k, &(r, col)) in self.hess.iter().enumerate() {
            values[self.index[&(r.max(col), r.min(col))]] += hv[k];
        }
        // JᵀJ, the slack columns included (entry −1).
        for r in 0..c.len() {
            let mut entries: Vec<(usize, f64)> =
                self.rows[r].iter().map(|&(col, k)| (col, jv[k])).collect();
            if let Some(s) = self.prob.slack_of_row[r] {
                entries.push((n + s, -1.0));
            }
            for &(a, va) in &entries {
                for &(b, vb) in &entries {
                    if a >= b {
                        values[self.index[&(a, b)]] += va * vb;
                    }
                }
            }
        }
        values.iter_mut().for_each(|v| *v *= obj_factor);
        Ok(())
    }
}

/// Runs the restoration phase from z; returns the point it reached and its ‖c‖₁, or None if
/// its solve failed.
fn restore(
    prob: &mut Problem,
    z: &[f64],
    jac: &[(usize, usize)],
    hess: &[(usize, usize)],
    mu: f64,
    options: &IpmOptions,
) -> Option<(Vec<f64>, f64)> {
    // Stop once ‖c‖₂ has dropped tenfold (IPOPT returns from its restoration as soon as the
    // original filter accepts the point): minimising ½‖c‖² to the end took over a thousand
    // iterations on the multiple-shooting swing-up, the proximity term being tiny.
    let start = {
        let p = prob.eval(z).ok()?;
        prob.residual(&p, z).iter().map(|v| v * v).sum::<f64>()
    };
    let mut r = Restoration::new(prob, z, jac, hess);
    let opts = IpmOptions {
        mu_init: mu.max(1e-2),
        verbose: false,
        warm_start: None,
        objective_target: Some(0.5 * 0.01 * start),
        max_iter: 500,
        hessian: Hessian::Exact,
        barrier: Barrier::Monotone,
        // The restoration problem's bounds are the relaxed ones already.
        bound_relax_factor: 0.0,
        ..options.clone()
    };
    let sol = solve(&mut r, &opts).ok()?;
    if !matches!(
        sol.status,
        Status::Optimal | Status::TargetReached | Status::Acceptable | Status::MaxIterations
    ) {
        return None;
    }
    let zr = sol.x;
    let p = prob.eval(&zr).ok()?;
    let theta = norm1(&prob.residual(&p, &zr));
    Some((zr, theta))
}

/// The limited-memory BFGS approximation of the Hessian of the Lagrangian in compact form (see
/// the module documentation): B = ξ I − V M⁻¹ Vᵀ.
struct Lbfgs {
    memory: usize,
    s: VecDeque<Vec<f64>>,
    y: VecDeque<Vec<f64>>,
    /// The scaling ξ of the initial matrix ξ I.
    xi: f64,
    /// V = [ξ S, Y] (n × 2k).
    v: DMatrix<f64>,
    /// M = [ξ SᵀS, L; Lᵀ, −D] (2k × 2k).
    m: DMatrix<f64>,
    /// M⁻¹.
    m_inv: DMatrix<f64>,
    /// Positive eigenvalues of M (k for well-posed pairs).
    m_positive: usize,
}

impl Lbfgs {
    fn new(memory: usize) -> Self {
        Lbfgs {
            memory,
            s: VecDeque::new(),
            y: VecDeque::new(),
            // IPOPT's limited_memory_init_val.
            xi: 1.0,
            v: DMatrix::zeros(0, 0),
            m: DMatrix::zeros(0, 0),
            m_inv: DMatrix::zeros(0, 0),
            m_positive: 0,
        }
    }

    /// Number of stored pairs.
    fn pairs(&self) -> usize {
        self.s.len()
    }

    /// Forgets the pairs (ξ stays).
    fn reset(&mut self) {
        self.s.clear();
        self.y.clear();
        self.v = DMatrix::zeros(0, 0);
        self.m = DMatrix::zeros(0, 0);
        self.m_inv = DMatrix::zeros(0, 0);
        self.m_positive = 0;
    }

    /// B x.
    fn times(&self, x: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = x.iter().map(|v| self.xi * v).collect();
        if self.pairs() > 0 {
            let vt_x = self.v.tr_mul(&DVector::from_column_slice(x));
            let w = &self.v * (&self.m_inv * vt_x);
            for i in 0..out.len() {
                out[i] -= w[i];
            }
        }
        out
    }

    /// Adds the pair (s, y), damped (Powell) so that sᵀy ≥ 0.2 sᵀBs, or skips it if the step
    /// is negligible.
    fn update(&mut self, s: &[f64], y: &[f64]) {
        let ss: f64 = s.iter().map(|v| v * v).sum();
        let s_norm = s.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if ss.is_nan() || ss <= 0.0 || s_norm < 1e-14 {
            return;
        }
        let bs = self.times(s);
        let sbs: f64 = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
        let sy: f64 = s.iter().zip(y).map(|(a, b)| a * b).sum();
        let y: Vec<f64> = if sy < 0.2 * sbs {
            let theta = 0.8 * sbs / (sbs - sy);
            (0..y.len())
                .map(|i| theta * y[i] + (1.0 - theta) * bs[i])
                .collect()
        } else {
            y.to_vec()
        };
        let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
        if sy.is_nan() || sy <= 1e-16 * ss || !finite(&y) {
            return;
        }
        self.s.push_back(s.to_vec());
        self.y.push_back(y);
        if self.s.len() > self.memory {
            self.s.pop_front();
            self.y.pop_front();
        }
        self.xi = (sy / ss).clamp(1e-8, 1e8);
        if !self.rebuild() {
            // Numerically dependent pairs: keep only the newest.
            let (s, y) = (self.s.pop_back(), self.y.pop_back());
            self.reset();
            if let (Some(s), Some(y)) = (s, y) {
                self.s.push_back(s);
                self.y.push_back(y);
                if !self.rebuild() {
                    self.reset();
                }
            }
        }
    }

    /// Recomputes V, M and M⁻¹; false if M is numerically singular.
    fn rebuild(&mut self) -> bool {
        let (k, n) = (self.pairs(), self.s[0].len());
        let mut v = DMatrix::zeros(n, 2 * k);
        for j in 0..k {
            for i in 0..n {
                v[(i, j)] = self.xi * self.s[j][i];
                v[(i, k + j)] = self.y[j][i];
            }
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut m = DMatrix::zeros(2 * k, 2 * k);
        for i in 0..k {
            for j in 0..k {
                m[(i, j)] = self.xi * dot(&self.s[i], &self.s[j]);
            }
            for j in 0..i {
                // L = strictly lower part of SᵀY.
                let l = dot(&self.s[i], &self.y[j]);
                m[(i, k + j)] = l;
                m[(k + j, i)] = l;
            }
            m[(k + i, k + i)] = -dot(&self.s[i], &self.y[i]);
        }
        let eig = m.clone().symmetric_eigen();
        let scale = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !(scale.is_finite() && scale > 0.0)
            || eig.eigenvalues.iter().any(|l| l.abs() <= 1e-13 * scale)
        {
            return false;
        }
        let Some(m_inv) = m.clone().try_inverse() else {
            return false;
        };
        self.m_positive = eig.eigenvalues.iter().filter(|l| **l > 0.0).count();
        self.v = v;
        self.m = m;
        self.m_inv = m_inv;
        true
    }
}

/// The Sherman–Morrison–Woodbury correction of the factored K₀ for the low-rank part of an
/// L-BFGS Hessian.
struct LowRank {
    /// Z = K₀⁻¹ U, U = [V; 0] ((n_z + m) × 2k).
    z: DMatrix<f64>,
    /// (Vᵀ Zₓ − M)⁻¹.
    cap_inv: DMatrix<f64>,
}

/// Factors the KKT matrix with Hessian regularisation δ_w and, under L-BFGS, forms the
/// low-rank correction into `low_rank`; true if the whole matrix (with B) has the inertia
/// (n_z, m, 0) that the step needs.
/// The first δ_w of IPOPT's perturbation for wrong inertia: 1e-4, or δ_w_last / 3.
fn first_perturbation(delta_w_last: f64) -> f64 {
    if delta_w_last == 0.0 {
        1e-4
    } else {
        (delta_w_last / 3.0).max(1e-20)
    }
}

/// IPOPT's growth of δ_w: ×100 the first time (or while far above δ_w_last), ×8 after.
fn perturbation_growth(delta_w_last: f64, delta_w: f64) -> f64 {
    if delta_w_last == 0.0 || 1e5 * delta_w_last < delta_w {
        100.0
    } else {
        8.0
    }
}

/// IPOPT's perturbation ladder from δ_w = `start`, growing by [`perturbation_growth`], never
/// beyond its max_hessian_perturbation 1e20: the first δ_w whose factorisation has the right
/// inertia, or None.
#[allow(clippy::too_many_arguments)]
fn perturb(
    kkt: &mut Kkt,
    mut lbfgs: Option<&mut Lbfgs>,
    sigma: &[f64],
    start: f64,
    delta_w_last: f64,
    delta_c: f64,
    n: usize,
    low_rank: &mut Option<LowRank>,
) -> Option<f64> {
    let mut trial = start;
    while trial <= 1e20 {
        if factor_kkt(
            kkt,
            lbfgs.as_deref_mut(),
            sigma,
            trial,
            delta_c,
            n,
            low_rank,
        ) {
            return Some(trial);
        }
        trial *= perturbation_growth(delta_w_last, trial);
    }
    None
}

fn factor_kkt(
    kkt: &mut Kkt,
    lbfgs: Option<&mut Lbfgs>,
    sigma: &[f64],
    delta_w: f64,
    delta_c: f64,
    n: usize,
    low_rank: &mut Option<LowRank>,
) -> bool {
    *low_rank = None;
    let nz = kkt.n_z;
    let Some(pos) = kkt.factor(sigma, delta_w, delta_c) else {
        return false;
    };
    let Some(lb) = lbfgs else {
        return pos == nz;
    };
    if lb.pairs() == 0 {
        return pos == nz;
    }
    let cols = lb.v.ncols();
    let dim = nz + kkt.m;
    let mut z = DMatrix::zeros(dim, cols);
    let mut col = vec![0.0; dim];
    for j in 0..cols {
        col.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            col[i] = lb.v[(i, j)];
        }
        kkt.solve(sigma, delta_w, &mut col);
        if !finite(&col) {
            return false;
        }
        z.column_mut(j).copy_from_slice(&col);
    }
    let mut cap = lb.v.tr_mul(&z.rows(0, n)) - &lb.m;
    cap = (&cap + cap.transpose()) * 0.5;
    let eig = cap.clone().symmetric_eigen();
    let scale = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let singular = !(scale.is_finite() && scale > 0.0)
        || eig.eigenvalues.iter().any(|l| l.abs() <= 1e-13 * scale);
    let cap_inv = if singular { None } else { cap.try_inverse() };
    let Some(cap_inv) = cap_inv else {
        // The correction cannot be applied reliably: drop the memory, W = ξ I.
        lb.reset();
        return pos == nz;
    };
    let negative = eig.eigenvalues.iter().filter(|l| **l < 0.0).count();
    // Sylvester's law on [K₀ U; Uᵀ M]: In(K₀) + In(−Cap) = In(M) + In(K).
    let positive = (pos + negative).checked_sub(lb.m_positive);
    *low_rank = Some(LowRank { z, cap_inv });
    positive == Some(nz)
}

/// Solves K d = rhs in place: the sparse factorisation (refined to the KKT options'
/// tolerance, or to `coarse` of the right-hand side where given) and, under L-BFGS, the
/// Sherman–Morrison–Woodbury correction.
#[allow(clippy::too_many_arguments)]
fn solve_kkt(
    kkt: &mut Kkt,
    lbfgs: Option<&Lbfgs>,
    low_rank: Option<&LowRank>,
    sigma: &[f64],
    delta_w: f64,
    n: usize,
    rhs: &mut [f64],
    coarse: Option<f64>,
) -> f64 {
    let ratio = match coarse {
        Some(tol) => kkt.solve_to(sigma, delta_w, rhs, tol),
        None => kkt.solve(sigma, delta_w, rhs),
    };
    if let (Some(lb), Some(lr)) = (lbfgs, low_rank) {
        let vt_y = lb.v.tr_mul(&DVector::from_column_slice(&rhs[..n]));
        let w = &lr.z * (&lr.cap_inv * vt_y);
        for i in 0..rhs.len() {
            rhs[i] -= w[i];
        }
    }
    ratio
}
