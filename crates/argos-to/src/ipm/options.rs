//! The interior point's options ([`IpmOptions`]) and the choices they hold: the Hessian, the
//! barrier update, the bound multipliers of a cold start, a warm start.

use serde::Serialize;

use super::SolveError;

/// How the interior point obtains the Hessian of the Lagrangian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Hessian {
    /// The problem's own ([`Nlp::hessian_values`](crate::nlp::Nlp::hessian_values)); for a problem without one
    /// ([`Nlp::has_hessian`](crate::nlp::Nlp::has_hessian) false) the solver uses `LimitedMemory { memory: 6 }`.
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
    /// ([`Status::TargetReached`](super::Status::TargetReached)); the restoration phase uses it to stop once the
    /// infeasibility has dropped enough, as IPOPT's does, instead of minimising it to the end.
    pub objective_target: Option<f64>,
    /// Exact Hessian or limited-memory BFGS (default [`Hessian::Exact`]; a problem without a
    /// Hessian always gets L-BFGS).
    pub hessian: Hessian,
    /// The "acceptable" tolerance on the scaled optimality error (IPOPT `acceptable_tol`:
    /// 1e-6), with IPOPT's acceptable bounds on the unscaled infeasibility (1e-2) and
    /// complementarity (1e-2): after `acceptable_iter` consecutive acceptable iterates the
    /// solver stops with [`Status::Acceptable`](super::Status::Acceptable).
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterates before [`Status::Acceptable`](super::Status::Acceptable) (IPOPT `acceptable_iter`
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
pub(super) const PROBE_REFINEMENT_TOL: f64 = 1e-8;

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

impl IpmOptions {
    /// Checks the options that can be out of range; the L-BFGS memory to use (None: the
    /// problem's exact Hessian), given whether the problem has a Hessian.
    pub(super) fn validate(&self, has_hessian: bool) -> Result<Option<usize>, SolveError> {
        if !(self.bound_relax_factor.is_finite() && self.bound_relax_factor >= 0.0) {
            return Err(SolveError::Options(format!(
                "bound_relax_factor must be finite and non-negative, got {}",
                self.bound_relax_factor
            )));
        }
        if let Some(t) = self.refinement_tol
            && !(t.is_finite() && t > 0.0)
        {
            return Err(SolveError::Options(format!(
                "refinement_tol must be positive and finite, got {t}"
            )));
        }
        match self.hessian {
            Hessian::LimitedMemory { memory: 0 } => Err(SolveError::Options(
                "the L-BFGS memory must be at least 1".into(),
            )),
            Hessian::LimitedMemory { memory } => Ok(Some(memory)),
            Hessian::Exact if !has_hessian => Ok(Some(DEFAULT_MEMORY)),
            Hessian::Exact => Ok(None),
        }
    }
}
