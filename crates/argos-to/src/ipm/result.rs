//! What a solve returns: its [`Status`], the per-iteration [`IterationLog`], the
//! [`Solution`], and why a solve could not start ([`SolveError`]).

use serde::Serialize;

use crate::nlp::ProblemError;
use crate::vector::norm_inf;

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

impl Status {
    /// The status's snake-case name, as serde writes it (`"optimal"`,
    /// `"restoration_failed"`, …): the one spelling the CLI, the JSON and Python use.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::TargetReached => "target_reached",
            Status::Acceptable => "acceptable",
            Status::MaxIterations => "max_iterations",
            Status::LocallyInfeasible => "locally_infeasible",
            Status::RestorationFailed => "restoration_failed",
            Status::Diverging => "diverging",
            Status::StepComputationFailed => "step_computation_failed",
            Status::InvalidNumber(_) => "invalid_number",
            Status::CallbackFailed(_) => "callback_failed",
        }
    }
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

impl IterationLog {
    /// The log entry of an iterate with objective f and constraint residual c.
    pub(super) fn of(f: f64, c: &[f64], dual: f64, mu: f64, alpha: f64, delta_w: f64) -> Self {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_names_are_serdes_tags() {
        for s in [
            Status::Optimal,
            Status::TargetReached,
            Status::Acceptable,
            Status::MaxIterations,
            Status::LocallyInfeasible,
            Status::RestorationFailed,
            Status::Diverging,
            Status::StepComputationFailed,
            Status::InvalidNumber("x".into()),
            Status::CallbackFailed("y".into()),
        ] {
            let v = serde_json::to_value(&s).unwrap();
            assert_eq!(v["kind"].as_str(), Some(s.name()), "{s:?}");
        }
    }
}
