//! `argos two-link`: the swing-up benchmarks of thesis 3.6 solved by argos's NLP solver.
//!
//! - [`solve`]: one open-loop solve (trapezoidal, Hermite–Simpson, RK4 multiple or single
//!   shooting) of Table 3-1's setup 1 or 2;
//! - [`table`]: Tables 3-2 and 3-3 for argos, side by side with CasADi+IPOPT on the identical
//!   transcriptions (`benches/reference/two_link_vs_casadi.py --json --cases table`, run by the
//!   first Python that imports casadi) and the thesis's own numbers;
//! - [`mpc`]: the closed-loop NMPC of Setup 4 (3.6.4);
//!
//! with the trajectory written as CSV ([`write_csv`]) and MCAP ([`write_mcap`]).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use argos_to::nmpc::{self, NmpcOptions, NmpcRun, NmpcSolver};
use argos_to::ocp::{FinalTime, Method, Objective};
use argos_to::single_shooting::SingleShooting;
use argos_to::two_link::{SwingUp, TwoLink};
use argos_to::{Barrier, IpmOptions, Solution, Status};
use serde::Serialize;
use serde_json::{Value, json};

use crate::cli::{CliError, TwoLinkMethod};
use crate::record::RecordError;

fn io_err(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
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
    /// Table 3-1's setup: 1 (objective (3-37)) or 2 ((3-49) with (3-50)).
    pub setup: u8,
    /// Segments N.
    pub segments: usize,
    /// The final time: free in [1, 6] s, or fixed.
    pub final_time: FinalTime,
}

fn serialize_method<S: serde::Serializer>(m: &TwoLinkMethod, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(method_name(*m))
}

impl Problem {
    /// The CLI's problem: setup 1 or 2 of Table 3-1 by `method` on `segments` segments; the
    /// final time is `final_time` \[s\] if given, else free in [1, 6] s with `free_time`, else
    /// the setup's fixed one (setup 1: 4 s, the shared reference; setup 2: 6 s, Table 3-3).
    pub fn new(
        method: TwoLinkMethod,
        setup: u8,
        free_time: bool,
        final_time: Option<f64>,
        segments: usize,
    ) -> Result<Self, CliError> {
        if segments == 0 {
            return Err(CliError::Nlp(
                "the transcription needs at least one segment (--segments ≥ 1)".into(),
            ));
        }
        if !(1..=2).contains(&setup) {
            return Err(CliError::Nlp(format!("setup {setup}: expected 1 or 2")));
        }
        let final_time = match final_time {
            Some(t) if !(t.is_finite() && t > 0.0) => {
                return Err(CliError::Nlp(format!(
                    "--final-time {t}: must be positive and finite"
                )));
            }
            Some(t) => FinalTime::Fixed(t),
            None if free_time => FinalTime::Free {
                min: 1.0,
                max: 6.0,
                guess: 4.0,
            },
            None if setup == 1 => FinalTime::Fixed(4.0),
            None => FinalTime::Fixed(6.0),
        };
        Ok(Problem {
            method,
            setup,
            segments,
            final_time,
        })
    }

    /// The objective: (3-37) as the method's quadrature for setup 1, (3-49)'s node sum for 2.
    pub fn objective(&self) -> Objective {
        if self.setup == 1 {
            Objective::Integral
        } else {
            Objective::NodeSum
        }
    }

    /// The manipulator with the setup's running cost.
    pub fn model(&self) -> TwoLink {
        if self.setup == 1 {
            TwoLink::default()
        } else {
            TwoLink::default().with_tracking_cost()
        }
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
pub fn solve(p: &Problem) -> Result<Solved, CliError> {
    solve_with(p, Barrier::Monotone)
}

/// [`solve`] with the interior point's barrier strategy `barrier` (`argos two-link
/// --barrier`).
pub fn solve_with(p: &Problem, barrier: Barrier) -> Result<Solved, CliError> {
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
            .map_err(|e| CliError::Nlp(e.to_string()))?;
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
                .map_err(|e| CliError::Nlp(e.to_string()))?;
            let sol =
                argos_to::solve(&mut nlp, &options).map_err(|e| CliError::Nlp(e.to_string()))?;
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
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v["kind"].as_str().map(String::from))
        .unwrap_or_else(|| format!("{s:?}"))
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
pub fn require_optimal(r: &Solved) -> Result<(), CliError> {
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
    Err(CliError::Nlp(format!(
        "the {} solve of setup {} did not converge: status {} after {} iterations, \
         objective {:.6}, max constraint violation {:.1e}, final state {:.1e} from the goal{hint}",
        method_name(r.problem.method),
        r.problem.setup,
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
        "setup": r.problem.setup,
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
        p.setup,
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
pub fn write_csv(r: &Trajectory, path: &Path) -> Result<(), CliError> {
    let mut f = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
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
    f.write_all(s.as_bytes()).map_err(|e| io_err(path, e))
}

/// Writes the trajectory to MCAP: `/two_link` (`argos.TwoLinkState`: t, q, q̇, u per node; u
/// empty at a node without a control) and `/two_link_scene` (`foxglove.SceneUpdate`: the two
/// links of lengths `links` as lines, in the x-z plane, y = 0; q = 0 hangs down), with
/// `summary` as the metadata `argos.summary`.
pub fn write_mcap(
    r: &Trajectory,
    links: [f64; 2],
    summary: &Value,
    path: &Path,
) -> Result<(), CliError> {
    let f = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let run = || -> Result<(), mcap::McapError> {
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(std::io::BufWriter::new(f))?;
        let state_schema = json!({"title": "argos.TwoLinkState", "type": "object", "properties": {
            "t": {"type": "number"}, "q": {"type": "array", "items": {"type": "number"}},
            "qd": {"type": "array", "items": {"type": "number"}}, "u": {"type": "array", "items": {"type": "number"}}},
            "required": ["t", "q", "qd", "u"]});
        let sid = w.add_schema(
            "argos.TwoLinkState",
            "jsonschema",
            state_schema.to_string().as_bytes(),
        )?;
        let scene_sid = w.add_schema(
            "foxglove.SceneUpdate",
            "jsonschema",
            json!({"title": "foxglove.SceneUpdate", "type": "object"})
                .to_string()
                .as_bytes(),
        )?;
        let c_state = w.add_channel(sid, "/two_link", "json", &BTreeMap::new())?;
        let c_scene = w.add_channel(scene_sid, "/two_link_scene", "json", &BTreeMap::new())?;
        let [l1, l2] = links;
        for k in 0..r.t.len() {
            let (x, t) = (&r.x[k], r.t[k]);
            let u: &[f64] = r.u.get(k).map_or(&[], |u| u.as_slice());
            let ns = (t * 1e9).round() as u64;
            let header = |ch, seq| mcap::records::MessageHeader {
                channel_id: ch,
                sequence: seq,
                log_time: ns,
                publish_time: ns,
            };
            let msg = json!({"t": t, "q": [x[0], x[1]], "qd": [x[2], x[3]], "u": u});
            w.write_to_known_channel(&header(c_state, 2 * k as u32), msg.to_string().as_bytes())?;
            // Elbow and tip: q measured from hanging down, in the x-z plane.
            let elbow = (l1 * x[0].sin(), -l1 * x[0].cos());
            let tip = (
                elbow.0 + l2 * (x[0] + x[1]).sin(),
                elbow.1 - l2 * (x[0] + x[1]).cos(),
            );
            let p = |x: f64, z: f64| json!({"x": x, "y": 0.0, "z": z});
            let scene = json!({"deletions": [], "entities": [{"timestamp": {"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000},
                "frame_id": "world", "id": "two_link", "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [],
                "lines": [{"type": 0, "pose": {"position": p(0.0, 0.0), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                    "thickness": 0.03, "scale_invariant": false, "points": [p(0.0, 0.0), p(elbow.0, elbow.1), p(tip.0, tip.1)],
                    "color": {"r": 0.2, "g": 0.4, "b": 1.0, "a": 1.0}, "colors": [], "indices": []}],
                "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": []}]});
            w.write_to_known_channel(
                &header(c_scene, 2 * k as u32 + 1),
                scene.to_string().as_bytes(),
            )?;
        }
        let mut meta = BTreeMap::new();
        meta.insert(
            "summary_json".to_string(),
            serde_json::to_string(summary).expect("serialisable"),
        );
        w.write_metadata(&mcap::records::Metadata {
            name: "argos.summary".into(),
            metadata: meta,
        })?;
        w.finish()?;
        Ok(())
    };
    run().map_err(|e| CliError::Record(RecordError::from(e)))
}

// ---------------------------------------------------------------------------------------------
// Tables 3-2 and 3-3.

/// One solver's numbers on one problem of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverColumns {
    /// Why the solver stopped (argos: "optimal", …; IPOPT: "Solve_Succeeded", …).
    pub status: String,
    /// Whether it converged.
    pub success: bool,
    /// Iterations.
    pub iterations: usize,
    /// Solve time \[s\] (argos: `Solution::solve_time`; IPOPT: CasADi's `t_wall_total`).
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
    /// CasADi+IPOPT on the identical transcription (None if it did not run).
    pub casadi: Option<SolverColumns>,
    /// |J_argos − J_IPOPT| / |J_IPOPT| (None without CasADi).
    pub objective_rel_diff: Option<f64>,
    /// The thesis (None for single shooting, which the tables do not have).
    pub thesis: Option<ThesisColumns>,
}

/// Whether and how the CasADi side ran.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CasadiInfo {
    /// It ran and gave every row.
    pub available: bool,
    /// The solver and its version (from the script), if it ran.
    pub solver: Option<String>,
    /// The Python interpreter used, if one imported casadi.
    pub python: Option<String>,
    /// What happened: why it is missing, or how it ran.
    pub note: String,
}

/// `argos two-link --table`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// The rows: Table 3-2 (setup 1, T free; single shooting T = 1 s), then Table 3-3
    /// (setup 2, T free and T = 6 s; single shooting T = 1.5 s).
    pub rows: Vec<TableRow>,
    /// The CasADi side.
    pub casadi: CasadiInfo,
}

/// The reference script, embedded so that the binary runs it from anywhere (piped to
/// `python -`).
const CASADI_SCRIPT: &str = include_str!("../benches/reference/two_link_vs_casadi.py");

/// Single shooting's short horizons \[s\] (setup 1, setup 2): the setups of the tables (T up
/// to 6 s) are out of its reach (docs/solver.md).
pub const SINGLE_SHOOTING_HORIZONS: [f64; 2] = [1.0, 1.5];

/// The table's problems in order, with the thesis's numbers.
pub fn table_problems() -> Vec<(Problem, Option<ThesisColumns>)> {
    use TwoLinkMethod::*;
    let th = |solve_time, iterations, grid_points, objective| {
        Some(ThesisColumns {
            solve_time,
            iterations,
            grid_points,
            objective,
        })
    };
    let free = FinalTime::Free {
        min: 1.0,
        max: 6.0,
        guess: 4.0,
    };
    let p = |method, setup, final_time| Problem {
        method,
        setup,
        segments: 40,
        final_time,
    };
    vec![
        // Table 3-2.
        (p(Trapezoidal, 1, free), th(2.88, 79, 30, 58.59)),
        (p(HermiteSimpson, 1, free), th(10.45, 189, 40, 28.45)),
        (p(MultipleShooting, 1, free), th(25.24, 204, 40, 32.93)),
        (
            p(
                SingleShooting,
                1,
                FinalTime::Fixed(SINGLE_SHOOTING_HORIZONS[0]),
            ),
            None,
        ),
        // Table 3-3.
        (p(Trapezoidal, 2, free), th(10.25, 196, 30, 10.43)),
        (
            p(Trapezoidal, 2, FinalTime::Fixed(6.0)),
            th(8.58, 192, 30, 11.35),
        ),
        (p(HermiteSimpson, 2, free), th(31.27, 400, 40, 10.33)),
        (
            p(HermiteSimpson, 2, FinalTime::Fixed(6.0)),
            th(11.46, 191, 40, 11.05),
        ),
        (p(MultipleShooting, 2, free), th(73.95, 400, 40, 10.34)),
        (
            p(MultipleShooting, 2, FinalTime::Fixed(6.0)),
            th(30.48, 196, 40, 11.82),
        ),
        (
            p(
                SingleShooting,
                2,
                FinalTime::Fixed(SINGLE_SHOOTING_HORIZONS[1]),
            ),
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

/// The key that matches a CasADi row to a problem: method, setup and "free" or T.
fn key(method: &str, setup: u64, final_time: &Value) -> String {
    let t = match final_time.as_f64() {
        Some(t) => format!("{t}"),
        None => final_time.as_str().unwrap_or("?").to_string(),
    };
    format!("{method}/{setup}/{t}")
}

fn problem_key(p: &Problem) -> String {
    let t = match p.final_time {
        FinalTime::Free { .. } => json!("free"),
        FinalTime::Fixed(t) => json!(t),
    };
    key(method_name(p.method), p.setup as u64, &t)
}

/// The Python interpreters tried for CasADi, in order: `$ARGOS_PYTHON`, the active virtualenv's,
/// the repository's `.venv` (at build time and in the working directory), `python3`.
fn python_candidates() -> Vec<String> {
    let mut c = Vec::new();
    if let Ok(p) = std::env::var("ARGOS_PYTHON") {
        c.push(p);
    }
    if let Ok(v) = std::env::var("VIRTUAL_ENV") {
        c.push(format!("{v}/bin/python"));
    }
    c.push(concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/bin/python").to_string());
    c.push(".venv/bin/python".to_string());
    c.push("python3".to_string());
    c.dedup();
    c
}

/// The first interpreter that imports casadi, or what was tried.
fn find_casadi_python() -> Result<String, String> {
    let tried = python_candidates();
    for p in &tried {
        let ok = Command::new(p)
            .args(["-c", "import casadi, numpy"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if ok {
            return Ok(p.clone());
        }
    }
    Err(format!(
        "no Python with casadi and numpy (tried {}; `pip install casadi` or set ARGOS_PYTHON)",
        tried.join(", ")
    ))
}

/// Runs the reference script's table mode with `python`: (solver, rows by key).
fn run_casadi(
    python: &str,
    repeats: usize,
) -> Result<(String, BTreeMap<String, SolverColumns>), String> {
    let mut child = Command::new(python)
        .args([
            "-",
            "--json",
            "--cases",
            "table",
            "--repeats",
            &repeats.to_string(),
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {python}: {e}"))?;
    child
        .stdin
        .take()
        .expect("piped")
        .write_all(CASADI_SCRIPT.as_bytes())
        .map_err(|e| format!("cannot pipe the script to {python}: {e}"))?;
    let out = child
        .wait_with_output()
        .map_err(|e| format!("{python}: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(5).collect();
        return Err(format!(
            "the CasADi script failed ({}): {}",
            out.status,
            tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
        ));
    }
    let v: Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("the CasADi script's output is not JSON: {e}"))?;
    let rows = v["rows"]
        .as_array()
        .ok_or("the CasADi script's output has no rows")?;
    let mut by_key = BTreeMap::new();
    for r in rows {
        let num = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        by_key.insert(
            key(
                r["method"].as_str().unwrap_or("?"),
                r["setup"].as_u64().unwrap_or(0),
                &r["final_time_setting"],
            ),
            SolverColumns {
                status: r["status"].as_str().unwrap_or("?").to_string(),
                success: r["success"].as_bool().unwrap_or(false),
                iterations: r["iterations"].as_u64().unwrap_or(0) as usize,
                solve_time: num("solve_time"),
                objective: num("objective"),
                max_constraint_violation: num("max_constraint_violation"),
                final_time: num("final_time"),
            },
        );
    }
    Ok((
        v["solver"]
            .as_str()
            .unwrap_or("IPOPT via CasADi")
            .to_string(),
        by_key,
    ))
}

/// Tables 3-2 and 3-3: every problem of [`table_problems`] solved by argos and, with
/// `casadi`, by IPOPT through the reference script (median of `repeats` solves for the
/// collocation methods, one for single shooting, whose IPOPT solves take seconds). Without a
/// Python that imports casadi, or if the script fails, the CasADi columns are empty and
/// [`CasadiInfo::note`] says why; that is not an error.
pub fn table(casadi: bool, repeats: usize) -> Result<Table, CliError> {
    let mut rows = Vec::new();
    for (p, thesis) in table_problems() {
        let r = solve(&p)?;
        let s = &r.solution;
        rows.push(TableRow {
            table: if p.setup == 1 { "3-2" } else { "3-3" },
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
            casadi: None,
            objective_rel_diff: None,
            thesis,
        });
    }
    let info = if !casadi {
        CasadiInfo {
            available: false,
            solver: None,
            python: None,
            note: "skipped (--no-casadi)".into(),
        }
    } else {
        match find_casadi_python() {
            Err(note) => CasadiInfo {
                available: false,
                solver: None,
                python: None,
                note,
            },
            Ok(python) => match run_casadi(&python, repeats) {
                Err(note) => CasadiInfo {
                    available: false,
                    solver: None,
                    python: Some(python),
                    note,
                },
                Ok((solver, by_key)) => {
                    let mut missing = 0;
                    for row in &mut rows {
                        match by_key.get(&problem_key(&row.problem)) {
                            Some(c) => {
                                row.objective_rel_diff = Some(
                                    (row.argos.objective - c.objective).abs()
                                        / c.objective.abs().max(1e-12),
                                );
                                row.casadi = Some(c.clone());
                            }
                            None => missing += 1,
                        }
                    }
                    CasadiInfo {
                        available: missing == 0,
                        solver: Some(solver),
                        python: Some(python),
                        note: if missing == 0 {
                            format!(
                                "benches/reference/two_link_vs_casadi.py --json --cases table --repeats {repeats}"
                            )
                        } else {
                            format!("the CasADi script gave no result for {missing} rows")
                        },
                    }
                }
            },
        }
    };
    Ok(Table { rows, casadi: info })
}

/// The table as text.
pub fn table_report(t: &Table) -> String {
    let mut s = String::from(
        "two-link swing-up, Tables 3-2 (setup 1, objective (3-37)) and 3-3 (setup 2, (3-49) with \
         (3-50)), N = 40; single shooting only on a short fixed horizon (the tables' horizons \
         are out of its reach)\n",
    );
    s.push_str(&format!(
        "CasADi+IPOPT: {}\n",
        match (&t.casadi.solver, t.casadi.available) {
            (Some(solver), _) => format!("{solver}; {}", t.casadi.note),
            (None, _) => format!("not available: {}", t.casadi.note),
        }
    ));
    s.push_str(
        "thesis: FMINCON interior point via OptimTraj, unknown link parameters and its own grid \
         (for orientation only)\n",
    );
    let head = format!(
        "{:<5} {:<17} {:<26} | {:>5} {:>9} {:>12} {:>8} {:>7} | {:>5} {:>9} {:>12} {:>8} {:>7} {:>8} | {:>5} {:>8} {:>4} {:>7}",
        "table",
        "method",
        "case",
        "it",
        "time ms",
        "J",
        "viol",
        "T s",
        "it",
        "time ms",
        "J",
        "viol",
        "T s",
        "ΔJ rel",
        "it",
        "time s",
        "grid",
        "J"
    );
    let group = format!(
        "{:<51} | {:<54} | {:<58} | {}",
        "", "argos (interior point, exact Hessian)", "CasADi+IPOPT", "thesis"
    );
    s.push_str(&group);
    s.push('\n');
    s.push_str(&head);
    s.push('\n');
    s.push_str(&"-".repeat(head.chars().count()));
    s.push('\n');
    let cols = |c: &SolverColumns| {
        format!(
            "{:>5} {:>9.2} {:>12.6} {:>8.1e} {:>7.4}",
            c.iterations,
            c.solve_time * 1e3,
            c.objective,
            c.max_constraint_violation,
            c.final_time
        )
    };
    for r in &t.rows {
        let casadi = match &r.casadi {
            Some(c) => format!(
                "{} {:>8.1e}",
                cols(c),
                r.objective_rel_diff.unwrap_or(f64::NAN)
            ),
            None => format!("{:^58}", "—"),
        };
        let thesis = match &r.thesis {
            Some(th) => format!(
                "{:>5} {:>8.2} {:>4} {:>7.2}",
                th.iterations, th.solve_time, th.grid_points, th.objective
            ),
            None => format!("{:^27}", "—"),
        };
        s.push_str(&format!(
            "{:<5} {:<17} {:<26} | {} | {casadi} | {thesis}\n",
            r.table,
            method_name(r.problem.method),
            r.label,
            cols(&r.argos)
        ));
    }
    let failed: Vec<String> = t
        .rows
        .iter()
        .flat_map(|r| {
            let mut v = Vec::new();
            if !r.argos.success {
                v.push(format!(
                    "argos {} {}: {}",
                    method_name(r.problem.method),
                    r.label,
                    r.argos.status
                ));
            }
            if let Some(c) = r.casadi.as_ref().filter(|c| !c.success) {
                v.push(format!(
                    "IPOPT {} {}: {}",
                    method_name(r.problem.method),
                    r.label,
                    c.status
                ));
            }
            v
        })
        .collect();
    if !failed.is_empty() {
        s.push_str(&format!("not converged: {}\n", failed.join("; ")));
    }
    if t.casadi.solver.is_some() {
        let differ: Vec<String> = t
            .rows
            .iter()
            .filter(|r| r.objective_rel_diff.is_some_and(|d| d > 1e-3))
            .map(|r| format!("{} {} {}", method_name(r.problem.method), r.table, r.label))
            .collect();
        s.push_str(&if differ.is_empty() {
            "every objective agrees with IPOPT's within 0.1 %\n".to_string()
        } else {
            format!(
                "objectives that differ from IPOPT's by more than 0.1 % (different local optima \
                 of the nonconvex problem, see docs/solver.md): {}\n",
                differ.join("; ")
            )
        });
    }
    s
}

// ---------------------------------------------------------------------------------------------
// NMPC, Setup 4.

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
pub fn mpc(solver: NmpcSolver, duration: f64) -> Result<MpcRun, CliError> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(CliError::Nlp(format!(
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
    .map_err(|e| CliError::Nlp(e.to_string()))?;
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
