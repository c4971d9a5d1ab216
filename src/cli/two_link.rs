//! `argos two-link`: the swing-up of thesis 3.6 ([`crate::two_link`]): one open-loop solve,
//! Tables 3-2 and 3-3 (`--table`), or the closed-loop NMPC of Setup 4 (`--mpc`).

use std::path::PathBuf;

use argos_to::nmpc::NmpcSolver;
use clap::ValueEnum;

use super::{BarrierArg, CliError, to_json};
use crate::two_link::{self as tl, Setup, TwoLinkMethod};

/// NMPC solvers of `argos two-link --mpc`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum MpcSolverArg {
    /// The interior point to convergence every step, warm-started.
    Ipm,
    /// SQP to convergence every step, warm-started.
    Sqp,
    /// The real-time iteration: one QP per step (the first step converged).
    Rti,
}

impl From<MpcSolverArg> for NmpcSolver {
    fn from(s: MpcSolverArg) -> Self {
        match s {
            MpcSolverArg::Ipm => NmpcSolver::Ipm,
            MpcSolverArg::Sqp => NmpcSolver::Sqp,
            MpcSolverArg::Rti => NmpcSolver::Rti,
        }
    }
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    let t: f64 = s.trim().parse().map_err(|e| format!("`{s}`: {e}"))?;
    if !(t.is_finite() && t > 0.0) {
        return Err(format!("`{s}`: must be positive and finite [s]"));
    }
    Ok(t)
}

/// The arguments of `argos two-link`.
#[derive(Debug, clap::Args)]
pub struct TwoLinkArgs {
    /// Transcription.
    #[arg(long, value_enum, default_value = "trapezoidal")]
    pub method: TwoLinkMethod,
    /// Table 3-1 setup: 1 or 2.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub setup: u8,
    /// Free final time in [1, 6] s. Without --free-time, --fixed-time or --final-time, the
    /// setup's own: free for setup 1 (Table 3-2), fixed at 6 s for setup 2 (Table 3-3).
    #[arg(long, conflicts_with_all = ["final_time", "fixed_time"])]
    pub free_time: bool,
    /// Fixed final time: 6 s for setup 2 (Table 3-3); setup 1 has a free one only (give
    /// --final-time to fix it).
    #[arg(long, conflicts_with = "final_time")]
    pub fixed_time: bool,
    /// A fixed final time T [s] instead of the setup's (single shooting needs a short
    /// one: setup 1 1 s, setup 2 1.5 s; the CasADi reference fixes setup 1 at 4 s).
    #[arg(long, value_name = "T", value_parser = positive_seconds, allow_hyphen_values = true)]
    pub final_time: Option<f64>,
    /// Number of segments N.
    #[arg(long, default_value_t = 40)]
    pub segments: usize,
    /// The interior point's barrier strategy (IPOPT's mu_strategy).
    #[arg(long, value_enum, default_value = "monotone", conflicts_with_all = ["table", "mpc"])]
    pub barrier: BarrierArg,
    /// Tables 3-2 and 3-3: every method and setup (N = 40) by argos and the thesis's
    /// numbers (CasADi+IPOPT beside argos: benches/reference/two_link_vs_casadi.py --cases
    /// table).
    #[arg(long, conflicts_with_all = ["mpc", "method", "setup", "free_time", "fixed_time", "final_time", "segments", "csv", "out"])]
    pub table: bool,
    /// The closed-loop NMPC of Setup 4 (3.6.4): multiple shooting, horizon 20, dt 0.05 s,
    /// weights (3-55), from hanging to upright.
    #[arg(long, conflicts_with_all = ["method", "setup", "free_time", "fixed_time", "final_time", "segments"])]
    pub mpc: bool,
    /// With --mpc: the solver of each step.
    #[arg(long, value_enum, requires = "mpc", default_value = "rti")]
    pub solver: MpcSolverArg,
    /// With --mpc: closed-loop duration [s].
    #[arg(long, requires = "mpc", default_value_t = 6.0, value_parser = positive_seconds, allow_hyphen_values = true)]
    pub duration: f64,
    /// Write the node trajectory as CSV (t, q1, q2, qd1, qd2, u1, u2).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the trajectory to MCAP (`/two_link`, `/two_link_scene`).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `argos two-link`: `--table`, `--mpc` or one open-loop solve.
pub fn two_link(a: &TwoLinkArgs) -> Result<String, CliError> {
    if a.table {
        table(a.json)
    } else if a.mpc {
        mpc(a)
    } else {
        open_loop(a)
    }
}

/// Tables 3-2 and 3-3.
fn table(json: bool) -> Result<String, CliError> {
    let t = tl::table()?;
    if json {
        to_json(&t)
    } else {
        Ok(tl::table_report(&t))
    }
}

/// The closed loop of Setup 4, its trajectory written as CSV and MCAP if asked.
fn mpc(a: &TwoLinkArgs) -> Result<String, CliError> {
    let r = tl::mpc(a.solver.into(), a.duration)?;
    let summary = tl::mpc_summary(&r);
    let traj = tl::mpc_trajectory(&r);
    if let Some(p) = &a.csv {
        tl::write_csv(&traj, p)?;
    }
    if let Some(p) = &a.out {
        tl::write_mcap(&traj, r.model.l, &summary, p)?;
    }
    if a.json {
        to_json(&summary)
    } else {
        Ok(tl::mpc_report(&r))
    }
}

/// One open-loop solve, which must end optimal, its trajectory written as CSV and MCAP if
/// asked.
fn open_loop(a: &TwoLinkArgs) -> Result<String, CliError> {
    let setup = Setup::from_number(a.setup.into())?;
    let free_time = match (a.free_time, a.fixed_time) {
        (true, _) => Some(true),
        (_, true) => Some(false),
        _ => None,
    };
    let p = tl::Problem::new(a.method, setup, free_time, a.final_time, a.segments)?;
    let r = tl::solve_with(&p, a.barrier.into())?;
    tl::require_optimal(&r)?;
    let summary = tl::summary(&r);
    if let Some(path) = &a.csv {
        tl::write_csv(&r.trajectory, path)?;
    }
    if let Some(path) = &a.out {
        tl::write_mcap(&r.trajectory, r.model.l, &summary, path)?;
    }
    if a.json {
        to_json(&summary)
    } else {
        Ok(tl::report(&r))
    }
}
