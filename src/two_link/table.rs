//! Tables 3-2 and 3-3 (`argos two-link --table`): every method and setup of the tables
//! (N = 40), and single shooting on its short horizons, solved by argos, beside the thesis's
//! numbers. CasADi+IPOPT on the identical transcriptions is the reference script's
//! (`benches/reference/two_link_vs_casadi.py --cases table`), not the library's.

use argos_to::Status;
use argos_to::ocp::FinalTime;
use serde::Serialize;

use super::{Problem, Setup, TwoLinkMethod, method_name, solve, status_name};
use crate::Error;

/// argos's numbers on one problem of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverColumns {
    /// Why the solver stopped ("optimal", …).
    pub status: String,
    /// Whether it converged.
    pub success: bool,
    /// Iterations.
    pub iterations: usize,
    /// Solve time \[s\] (`Solution::solve_time`).
    pub solve_time: f64,
    /// Objective.
    pub objective: f64,
    /// The largest violation of a constraint or bound.
    pub max_constraint_violation: f64,
    /// Final time T \[s\].
    pub final_time: f64,
}

/// The thesis's numbers for a row (Tables 3-2 and 3-3: FMINCON's interior point through
/// OptimTraj, on links the thesis does not give, so only for orientation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThesisColumns {
    /// "NLP Time" \[s\].
    pub solve_time: f64,
    /// Iterations.
    pub iterations: usize,
    /// Grid points.
    pub grid_points: usize,
    /// Objective ("Obj value").
    pub objective: f64,
}

/// A row of `argos two-link --table`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRow {
    /// The thesis table: "3-2" (setup 1) or "3-3" (setup 2).
    pub table: &'static str,
    /// Method, setup, segments and final time.
    pub problem: Problem,
    /// A human-readable label of the case ("T free", "T = 6 s", …).
    pub label: String,
    /// argos.
    pub argos: SolverColumns,
    /// The thesis (None for single shooting, which the tables do not have).
    pub thesis: Option<ThesisColumns>,
}

/// `argos two-link --table`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// The rows: Table 3-2 (setup 1, T free; single shooting T = 1 s), then Table 3-3
    /// (setup 2, T free and T = 6 s; single shooting T = 1.5 s).
    pub rows: Vec<TableRow>,
}

/// Single shooting's short horizons \[s\] (setup 1, setup 2): the setups of the tables (T up
/// to 6 s) are out of its reach (docs/solver.md).
pub const SINGLE_SHOOTING_HORIZONS: [f64; 2] = [1.0, 1.5];

/// The table's problems in order, with the thesis's numbers.
pub fn table_problems() -> Vec<(Problem, Option<ThesisColumns>)> {
    use Setup::{One, Two};
    use TwoLinkMethod::*;
    let th = |solve_time, iterations, grid_points, objective| {
        Some(ThesisColumns {
            solve_time,
            iterations,
            grid_points,
            objective,
        })
    };
    // Each problem posed by the one rule of the setups (Problem::new, Setup::final_time) from
    // (free_time, final_time): `free` in [1, 6] s, `fixed` at setup 2's 6 s, `short(t)` at
    // single shooting's horizon t.
    let (free, fixed) = ((Some(true), None), (Some(false), None));
    let short = |t| (None, Some(t));
    let p = |method, setup, (free_time, final_time)| {
        Problem::new(method, setup, free_time, final_time, 40)
            .expect("the tables' setups are posed as the thesis poses them")
    };
    vec![
        // Table 3-2.
        (p(Trapezoidal, One, free), th(2.88, 79, 30, 58.59)),
        (p(HermiteSimpson, One, free), th(10.45, 189, 40, 28.45)),
        (p(MultipleShooting, One, free), th(25.24, 204, 40, 32.93)),
        (
            p(SingleShooting, One, short(SINGLE_SHOOTING_HORIZONS[0])),
            None,
        ),
        // Table 3-3.
        (p(Trapezoidal, Two, free), th(10.25, 196, 30, 10.43)),
        (p(Trapezoidal, Two, fixed), th(8.58, 192, 30, 11.35)),
        (p(HermiteSimpson, Two, free), th(31.27, 400, 40, 10.33)),
        (p(HermiteSimpson, Two, fixed), th(11.46, 191, 40, 11.05)),
        (p(MultipleShooting, Two, free), th(73.95, 400, 40, 10.34)),
        (p(MultipleShooting, Two, fixed), th(30.48, 196, 40, 11.82)),
        (
            p(SingleShooting, Two, short(SINGLE_SHOOTING_HORIZONS[1])),
            None,
        ),
    ]
}

fn label(p: &Problem) -> String {
    match (p.method, p.final_time) {
        (_, FinalTime::Free { .. }) => "T free".into(),
        (TwoLinkMethod::SingleShooting, FinalTime::Fixed(t)) => {
            format!("T = {t} s (short horizon)")
        }
        (_, FinalTime::Fixed(t)) => format!("T = {t} s"),
    }
}

/// Tables 3-2 and 3-3: every problem of [`table_problems`] solved by argos, beside the
/// thesis's numbers.
pub fn table() -> Result<Table, Error> {
    let mut rows = Vec::new();
    for (p, thesis) in table_problems() {
        let r = solve(&p)?;
        let s = &r.solution;
        rows.push(TableRow {
            table: match p.setup {
                Setup::One => "3-2",
                Setup::Two => "3-3",
            },
            problem: p,
            label: label(&p),
            argos: SolverColumns {
                status: status_name(&s.status),
                success: s.status == Status::Optimal,
                iterations: s.iterations,
                solve_time: s.solve_time,
                objective: s.objective,
                max_constraint_violation: s.max_violation,
                final_time: r.trajectory.t.last().copied().unwrap_or(f64::NAN),
            },
            thesis,
        });
    }
    Ok(Table { rows })
}

/// The table as text.
pub fn table_report(t: &Table) -> String {
    let mut s = String::from(
        "two-link swing-up, Tables 3-2 (setup 1, objective (3-37)) and 3-3 (setup 2, (3-49) with \
         (3-50)), N = 40; single shooting only on a short fixed horizon (the tables' horizons \
         are out of its reach)\n",
    );
    s.push_str(
        "CasADi+IPOPT on the identical transcriptions, beside argos: \
         benches/reference/two_link_vs_casadi.py --cases table\n",
    );
    s.push_str(
        "thesis: FMINCON interior point via OptimTraj, unknown link parameters and its own grid \
         (for orientation only)\n",
    );
    let head = format!(
        "{:<5} {:<17} {:<26} | {:>5} {:>9} {:>12} {:>8} {:>7} | {:>5} {:>8} {:>4} {:>7}",
        "table", "method", "case", "it", "time ms", "J", "viol", "T s", "it", "time s", "grid", "J"
    );
    s.push_str(&format!(
        "{:<51} | {:<54} | {}\n",
        "", "argos (interior point, exact Hessian)", "thesis"
    ));
    s.push_str(&head);
    s.push('\n');
    s.push_str(&"-".repeat(head.chars().count()));
    s.push('\n');
    for r in &t.rows {
        s.push_str(&format!(
            "{:<5} {:<17} {:<26} | {} | {}\n",
            r.table,
            method_name(r.problem.method),
            r.label,
            argos_columns(&r.argos),
            thesis_columns(r.thesis.as_ref())
        ));
    }
    let failed: Vec<String> = t
        .rows
        .iter()
        .filter(|r| !r.argos.success)
        .map(|r| {
            format!(
                "argos {} {}: {}",
                method_name(r.problem.method),
                r.label,
                r.argos.status
            )
        })
        .collect();
    if !failed.is_empty() {
        s.push_str(&format!("not converged: {}\n", failed.join("; ")));
    }
    s
}

/// argos's columns of a row: iterations, solve time, objective, violation, final time.
fn argos_columns(c: &SolverColumns) -> String {
    format!(
        "{:>5} {:>9.2} {:>12.6} {:>8.1e} {:>7.4}",
        c.iterations,
        c.solve_time * 1e3,
        c.objective,
        c.max_constraint_violation,
        c.final_time
    )
}

/// The thesis's columns of a row, or a dash (single shooting is not in its tables).
fn thesis_columns(th: Option<&ThesisColumns>) -> String {
    match th {
        Some(th) => format!(
            "{:>5} {:>8.2} {:>4} {:>7.2}",
            th.iterations, th.solve_time, th.grid_points, th.objective
        ),
        None => format!("{:^27}", "—"),
    }
}
