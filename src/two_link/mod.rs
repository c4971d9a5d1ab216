//! `argos two-link`: the swing-up benchmarks of thesis 3.6 solved by argos's NLP solver.
//!
//! - [`solve`]: one open-loop solve (trapezoidal, Hermite–Simpson, RK4 multiple or single
//!   shooting, [`TwoLinkMethod`]) of Table 3-1's setup 1 or 2 ([`Problem`], posed by the one
//!   rule of the setups, `argos_to::two_link`'s [`Setup::final_time`]);
//! - [`table`](mod@table): Tables 3-2 and 3-3 for argos beside the thesis's own numbers (the
//!   side-by-side with CasADi+IPOPT on the identical transcriptions is
//!   `benches/reference/two_link_vs_casadi.py`);
//! - [`mpc`](mod@mpc): the closed-loop NMPC of Setup 4 (3.6.4);
//!
//! with the trajectory written as CSV ([`write_csv`]) and MCAP ([`write_mcap`], through
//! [`crate::record::write_two_link`]).

use std::io::Write;
use std::path::Path;

use argos_to::ocp::{FinalTime, Method, Objective};
use argos_to::single_shooting::SingleShooting;
use argos_to::two_link::{SwingUp, TwoLink, check_segments};
use argos_to::{Barrier, IpmOptions, Solution, Status};
use serde::Serialize;
use serde_json::{Value, json};

use crate::Error;

pub mod mpc;
pub mod table;

pub use argos_to::two_link::{Setup, SetupError};

pub use mpc::{
    MPC_DT, MPC_GOAL_TOLERANCE, MPC_HORIZON, MpcRun, mpc, mpc_report, mpc_summary, mpc_trajectory,
};
pub use table::{
    SINGLE_SHOOTING_HORIZONS, SolverColumns, Table, TableRow, ThesisColumns, table, table_problems,
    table_report,
};

/// Transcriptions of `argos two-link` (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, clap::ValueEnum)]
pub enum TwoLinkMethod {
    /// Trapezoidal collocation (3-6)–(3-12).
    Trapezoidal,
    /// Hermite–Simpson collocation, separated form (3-13)–(3-15).
    HermiteSimpson,
    /// RK4 multiple shooting (3-4)–(3-5).
    MultipleShooting,
    /// RK4 single shooting (3-1)–(3-3): the controls are the variables, the states are
    /// simulated. Only short horizons are within its reach (use --final-time).
    SingleShooting,
}

/// The CLI's name of a method (`--method`'s value).
pub fn method_name(m: TwoLinkMethod) -> &'static str {
    match m {
        TwoLinkMethod::Trapezoidal => "trapezoidal",
        TwoLinkMethod::HermiteSimpson => "hermite-simpson",
        TwoLinkMethod::MultipleShooting => "multiple-shooting",
        TwoLinkMethod::SingleShooting => "single-shooting",
    }
}

/// What an open-loop `argos two-link` solves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Problem {
    /// The transcription.
    #[serde(serialize_with = "serialize_method")]
    pub method: TwoLinkMethod,
    /// Table 3-1's setup: 1 (objective (3-37)) or 2 ((3-49) with (3-50)); its number in JSON.
    #[serde(serialize_with = "serialize_setup")]
    pub setup: Setup,
    /// Segments N.
    pub segments: usize,
    /// The final time: free in [1, 6] s, or fixed.
    pub final_time: FinalTime,
}

fn serialize_method<S: serde::Serializer>(m: &TwoLinkMethod, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(method_name(*m))
}

fn serialize_setup<S: serde::Serializer>(setup: &Setup, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u8(setup.number())
}

impl Problem {
    /// The CLI's problem: `setup` of Table 3-1 by `method` on `segments` segments (at least
    /// 1), its final time by the one rule of the setups, [`Setup::final_time`] (which
    /// Python's `argos.nlp.two_link` uses too): a given `final_time` \[s\] fixes it; else
    /// `free_time` Some(true) frees it in [1, 6] s, Some(false) fixes it at setup 2's 6 s (an
    /// error for setup 1, free only in the thesis), None takes the setup's own (setup 1 free,
    /// setup 2 fixed at 6 s).
    pub fn new(
        method: TwoLinkMethod,
        setup: Setup,
        free_time: Option<bool>,
        final_time: Option<f64>,
        segments: usize,
    ) -> Result<Self, SetupError> {
        Ok(Problem {
            method,
            setup,
            segments: check_segments(segments)?,
            final_time: setup.final_time(free_time, final_time)?,
        })
    }

    /// The objective: (3-37) as the method's quadrature for setup 1, (3-49)'s node sum for 2
    /// ([`Setup::objective`]).
    pub fn objective(&self) -> Objective {
        self.setup.objective()
    }

    /// The manipulator with the setup's running cost ([`Setup::model`]).
    pub fn model(&self) -> TwoLink {
        self.setup.model()
    }

    fn transcription(&self) -> Option<Method> {
        match self.method {
            TwoLinkMethod::Trapezoidal => Some(Method::Trapezoidal),
            TwoLinkMethod::HermiteSimpson => Some(Method::HermiteSimpson),
            TwoLinkMethod::MultipleShooting => Some(Method::MultipleShooting),
            TwoLinkMethod::SingleShooting => None,
        }
    }
}

/// A trajectory at the nodes: times, states (q₁, q₂, q̇₁, q̇₂) and controls (u₁, u₂). `u` has
/// one entry per node for an open-loop solve and one per interval (none at the last state) in
/// closed loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// Times \[s\].
    pub t: Vec<f64>,
    /// States.
    pub x: Vec<Vec<f64>>,
    /// Controls \[N m\].
    pub u: Vec<Vec<f64>>,
}

impl Trajectory {
    /// max_i |x_last,i − x_F,i|: how far the last state is from the goal (π, 0, 0, 0).
    pub fn goal_error(&self) -> f64 {
        let goal = TwoLink::goal();
        self.x.last().map_or(f64::INFINITY, |x| {
            x.iter()
                .zip(goal)
                .fold(0.0f64, |a, (v, g)| a.max((v - g).abs()))
        })
    }
}

/// A solved open-loop problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Solved {
    /// The problem.
    pub problem: Problem,
    /// The model (its costs are the setup's).
    pub model: TwoLink,
    /// The interior point's result.
    pub solution: Solution,
    /// The interior point's barrier strategy.
    pub barrier: Barrier,
    /// The node trajectory.
    pub trajectory: Trajectory,
}

/// Transcribes `p` (by single shooting, `argos_to::single_shooting`, for
/// [`TwoLinkMethod::SingleShooting`]) and solves it with argos's interior point (exact
/// Hessian, tol 1e-8). A solve that ends without convergence is returned with its status (see
/// [`require_optimal`]); an invalid problem is an error.
pub fn solve(p: &Problem) -> Result<Solved, Error> {
    solve_with(p, Barrier::Monotone)
}

/// [`solve`] with the interior point's barrier strategy `barrier` (`argos two-link
/// --barrier`).
pub fn solve_with(p: &Problem, barrier: Barrier) -> Result<Solved, Error> {
    let model = p.model();
    let options = IpmOptions {
        barrier,
        ..IpmOptions::default()
    };
    let (solution, trajectory) = match p.transcription() {
        Some(method) => {
            let r = SwingUp {
                method,
                segments: p.segments,
                final_time: p.final_time,
                objective: p.objective(),
            }
            .solve(&options)
            .map_err(|e| Error::Nlp(e.to_string()))?;
            (
                r.solution,
                Trajectory {
                    t: r.t,
                    x: r.x,
                    u: r.u,
                },
            )
        }
        None => {
            let mut nlp = SingleShooting::new(model, p.segments, p.final_time, p.objective())
                .map_err(|e| Error::Nlp(e.to_string()))?;
            let sol = argos_to::solve(&mut nlp, &options).map_err(|e| Error::Nlp(e.to_string()))?;
            let (t, x, u) = nlp.unpack(&sol.x);
            (sol, Trajectory { t, x, u })
        }
    };
    Ok(Solved {
        problem: *p,
        model,
        solution,
        barrier,
        trajectory,
    })
}

/// The status's snake-case name ("optimal", "restoration_failed", …), as in the JSON.
pub fn status_name(s: &Status) -> String {
    s.name().to_string()
}

/// The status's name with its message, if it has one (`invalid_number`, `callback_failed`).
fn status_text(s: &Status) -> String {
    match s {
        Status::InvalidNumber(m) | Status::CallbackFailed(m) => {
            format!("{} ({m})", status_name(s))
        }
        _ => status_name(s),
    }
}

/// Ok if the solve ended optimal, else an error that names the status, the iterations, the
/// objective, the violation and the distance of the last state from the goal (for single
/// shooting on a long horizon, with the hint that it needs a short one).
pub fn require_optimal(r: &Solved) -> Result<(), Error> {
    let s = &r.solution;
    if s.status == Status::Optimal {
        return Ok(());
    }
    let hint = if r.problem.method == TwoLinkMethod::SingleShooting {
        "; single shooting of the unstable swing-up works only on short horizons (∂x/∂u grows \
         like e^{λt}), e.g. --setup 1 --final-time 1 or --setup 2 --final-time 1.5 \
         (docs/solver.md)"
    } else {
        ""
    };
    Err(Error::Nlp(format!(
        "the {} solve of setup {} did not converge: status {} after {} iterations, \
         objective {:.6}, max constraint violation {:.1e}, final state {:.1e} from the goal{hint}",
        method_name(r.problem.method),
        r.problem.setup.number(),
        status_text(&s.status),
        s.iterations,
        s.objective,
        s.max_violation,
        r.trajectory.goal_error()
    )))
}

/// What `--json` prints for an open-loop solve: the setup, the solver's statistics and the
/// final time.
pub fn summary(r: &Solved) -> Value {
    let s = &r.solution;
    json!({
        "method": method_name(r.problem.method),
        "setup": r.problem.setup.number(),
        "segments": r.problem.segments,
        "final_time_setting": r.problem.final_time,
        "objective_kind": r.problem.objective(),
        "model": r.model,
        "barrier": r.barrier,
        "status": s.status,
        "iterations": s.iterations,
        "objective": s.objective,
        "max_constraint_violation": s.max_violation,
        "final_state_error": r.trajectory.goal_error(),
        "final_time": r.trajectory.t.last(),
        "solve_time": s.solve_time,
        "callback_time": s.callback_time,
        "linear_solver_time": s.linear_solver_time,
        "variables": s.x.len(),
        "constraints": s.constraints.len(),
    })
}

/// The text an open-loop solve prints.
pub fn report(r: &Solved) -> String {
    let (p, sol) = (&r.problem, &r.solution);
    let time = match p.final_time {
        FinalTime::Free { min, max, .. } => format!("free in [{min}, {max}] s"),
        FinalTime::Fixed(t) => format!("fixed at {t} s"),
    };
    format!(
        "two-link swing-up (thesis 3.6), setup {}, {}, N = {}, final time {time}: {}\n\
         {} iterations, {:.2} ms ({:.2} ms in callbacks, {:.2} ms in the linear solver), objective {:.6}, T = {:.4} s, max constraint violation {:.1e}, final state {:.1e} from the goal\n\
         {} variables, {} constraints\n",
        p.setup.number(),
        method_name(p.method),
        p.segments,
        status_name(&sol.status),
        sol.iterations,
        sol.solve_time * 1e3,
        sol.callback_time * 1e3,
        sol.linear_solver_time * 1e3,
        sol.objective,
        r.trajectory.t.last().copied().unwrap_or(0.0),
        sol.max_violation,
        r.trajectory.goal_error(),
        sol.x.len(),
        sol.constraints.len()
    )
}

/// Writes the node trajectory as CSV: t, q1, q2, qd1, qd2, u1, u2 (u1, u2 empty at a node
/// without a control: the last state of a closed-loop run).
pub fn write_csv(r: &Trajectory, path: &Path) -> Result<(), Error> {
    let mut f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut s = String::from("t,q1,q2,qd1,qd2,u1,u2\n");
    for k in 0..r.t.len() {
        let x = &r.x[k];
        let u =
            r.u.get(k)
                .map_or(",".to_string(), |u| format!("{},{}", u[0], u[1]));
        s.push_str(&format!(
            "{},{},{},{},{},{u}\n",
            r.t[k], x[0], x[1], x[2], x[3]
        ));
    }
    f.write_all(s.as_bytes()).map_err(|e| Error::io(path, e))
}

/// Writes the trajectory to MCAP: `/two_link` (`argos.TwoLinkState`: t, q, q̇, u per node; u
/// empty at a node without a control) and `/two_link_scene` (`foxglove.SceneUpdate`: the two
/// links of lengths `links` as lines, in the x-z plane, y = 0; q = 0 hangs down), with
/// `summary` as the metadata `argos.summary`.
/// Writes the trajectory to MCAP ([`crate::record::write_two_link`]): `/two_link`
/// (`argos.TwoLinkState`: t, q, q̇, u per node; u empty at a node without a control) and
/// `/two_link_scene` (`foxglove.SceneUpdate`: the two links of lengths `links` as lines, in the
/// x-z plane, y = 0; q = 0 hangs down), with `summary` as the metadata `argos.summary`.
pub fn write_mcap(
    r: &Trajectory,
    links: [f64; 2],
    summary: &Value,
    path: &Path,
) -> Result<(), Error> {
    Ok(crate::record::write_two_link(
        &r.t, &r.x, &r.u, links, summary, path,
    )?)
}
