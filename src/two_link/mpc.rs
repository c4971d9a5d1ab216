//! Setup 4 of thesis 3.6.4 (`argos two-link --mpc`): the closed-loop NMPC of the swing-up.

use argos_to::nmpc::{self, NmpcOptions, NmpcRun, NmpcSolver};
use argos_to::ocp::Method;
use argos_to::two_link::TwoLink;
use serde_json::{Value, json};

use super::Trajectory;
use crate::Error;

/// Setup 4 of 3.6.4 (`argos two-link --mpc`): multiple shooting, horizon 20 intervals of
/// 0.05 s, objective (3-53) with the weights (3-55), no terminal constraint, from hanging at
/// rest; the plant is one RK4 step of the same model per interval.
pub const MPC_HORIZON: usize = 20;
/// Sampling time of Setup 4 \[s\].
pub const MPC_DT: f64 = 0.05;
/// The goal is reached when every state is within this of (π, 0, 0, 0).
pub const MPC_GOAL_TOLERANCE: f64 = 0.05;

/// A closed-loop run of Setup 4.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcRun {
    /// The solver.
    pub solver: NmpcSolver,
    /// Duration \[s\].
    pub duration: f64,
    /// The model.
    pub model: TwoLink,
    /// The run.
    pub run: NmpcRun,
}

/// Runs Setup 4 for `duration` seconds with `solver` (IPM or SQP to convergence, or the
/// real-time iteration, the first step converged).
pub fn mpc(solver: NmpcSolver, duration: f64) -> Result<MpcRun, Error> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::Nlp(format!(
            "--duration {duration}: must be positive and finite"
        )));
    }
    let model = TwoLink::default().for_nmpc([0.0; 4]);
    let run = nmpc::run_with(
        |x| TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]]),
        Method::MultipleShooting,
        MPC_HORIZON,
        MPC_DT,
        &[0.0; 4],
        &TwoLink::goal(),
        MPC_GOAL_TOLERANCE,
        duration,
        &NmpcOptions::with_solver(solver),
    )
    .map_err(|e| Error::Nlp(e.to_string()))?;
    Ok(MpcRun {
        solver,
        duration,
        model,
        run,
    })
}

fn mean(v: &[usize]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<usize>() as f64 / v.len() as f64
    }
}

/// The closed-loop trajectory (no control at the last state).
pub fn mpc_trajectory(r: &MpcRun) -> Trajectory {
    Trajectory {
        t: r.run.t.clone(),
        x: r.run.x.clone(),
        u: r.run.u.clone(),
    }
}

/// What `--mpc --json` prints.
pub fn mpc_summary(r: &MpcRun) -> Value {
    let run = &r.run;
    let (median, p99) = nmpc::median_p99(&run.solve_times);
    let (_, p99_after_first) = nmpc::median_p99(run.solve_times.get(1..).unwrap_or(&[]));
    let (feedback_median, feedback_p99) = nmpc::median_p99(&run.feedback_times);
    let max_u = run.u.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    json!({
        "setup": 4,
        "method": "multiple-shooting",
        "solver": r.solver,
        "horizon": MPC_HORIZON,
        "dt": MPC_DT,
        "duration": r.duration,
        "goal_tolerance": MPC_GOAL_TOLERANCE,
        "weights": r.model.weights,
        "model": r.model,
        "steps": run.solve_times.len(),
        "goal_time": run.reached_at,
        "final_state": run.x.last(),
        "final_state_error": mpc_trajectory(r).goal_error(),
        "max_abs_u": max_u,
        "solve_time_median": median,
        "solve_time_p99": p99,
        "solve_time_p99_after_first": p99_after_first,
        "first_step_time": run.solve_times.first(),
        "feedback_time_median": feedback_median,
        "feedback_time_p99": feedback_p99,
        "total_solve_time": run.solve_times.iter().sum::<f64>(),
        "mean_iterations": mean(&run.iterations),
        "mean_qp_iterations": mean(&run.qp_iterations),
        "not_optimal": run.not_optimal,
    })
}

/// The text `--mpc` prints.
pub fn mpc_report(r: &MpcRun) -> String {
    let v = mpc_summary(r);
    let ms = |k: &str| v[k].as_f64().unwrap_or(f64::NAN) * 1e3;
    let solver = match r.solver {
        NmpcSolver::Ipm => "interior point to convergence",
        NmpcSolver::Sqp => "SQP to convergence",
        NmpcSolver::Rti => "real-time iteration (first step converged)",
    };
    format!(
        "two-link NMPC (thesis 3.6.4, Setup 4): multiple shooting, horizon {MPC_HORIZON} × {MPC_DT} s, (3-53) with (3-55), {solver}\n\
         {} steps over {} s; goal (every state within {MPC_GOAL_TOLERANCE}) {}; final state {:.1e} from the goal; max |u| {:.2} N m\n\
         solve time per step: median {:.3} ms, p99 {:.3} ms (after the first step {:.3} ms), first step {:.3} ms; feedback median {:.3} ms, p99 {:.3} ms\n\
         {:.2} iterations and {:.2} QP iterations per step on average; {} steps not optimal\n",
        v["steps"],
        r.duration,
        match r.run.reached_at {
            Some(t) => format!("reached at {t:.2} s"),
            None => "not reached".into(),
        },
        v["final_state_error"].as_f64().unwrap_or(f64::NAN),
        v["max_abs_u"].as_f64().unwrap_or(f64::NAN),
        ms("solve_time_median"),
        ms("solve_time_p99"),
        ms("solve_time_p99_after_first"),
        ms("first_step_time"),
        ms("feedback_time_median"),
        ms("feedback_time_p99"),
        v["mean_iterations"].as_f64().unwrap_or(f64::NAN),
        v["mean_qp_iterations"].as_f64().unwrap_or(f64::NAN),
        r.run.not_optimal
    )
}
