//! Nonlinear model predictive control (thesis 3.4, Setup 4 of 3.6.4): at every sampling
//! instant the transcribed problem over the horizon is solved from the measured state, the
//! first control is applied, and the solution shifted by one interval warm-starts the next
//! solve (primal and dual variables).

use serde::Serialize;

use crate::ipm::{IpmOptions, SolveError, Status, WarmStart, solve};
use crate::nlp::Nlp;
use crate::ocp::{FinalTime, Method, Objective, Ocp, Transcription};

/// A closed-loop NMPC run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NmpcRun {
    /// Sampling times \[s\].
    pub t: Vec<f64>,
    /// Plant states at the sampling times.
    pub x: Vec<Vec<f64>>,
    /// Controls applied over each interval.
    pub u: Vec<Vec<f64>>,
    /// Wall-clock time of each solve \[s\] (the solver's, set-up of the KKT pattern included).
    pub solve_times: Vec<f64>,
    /// Wall-clock time of transcribing each step's problem \[s\].
    pub transcription_times: Vec<f64>,
    /// Interior-point iterations of each solve.
    pub iterations: Vec<usize>,
    /// Solves that did not end `Optimal` (their first control was applied anyway).
    pub not_optimal: usize,
    /// First time the state was within `goal_tolerance` of the goal \[s\].
    pub reached_at: Option<f64>,
}

/// One RK4 step of `ocp`'s dynamics over `dt` with constant `u` (the plant).
pub fn rk4_step<P: Ocp>(ocp: &P, x: &[f64], u: &[f64], dt: f64) -> Vec<f64> {
    let nx = x.len();
    let f = |x: &[f64]| {
        let mut d = vec![0.0; nx];
        ocp.dynamics(x, u, &mut d);
        d
    };
    let add = |k: &[f64], a: f64| -> Vec<f64> { (0..nx).map(|i| x[i] + a * k[i]).collect() };
    let k1 = f(x);
    let k2 = f(&add(&k1, 0.5 * dt));
    let k3 = f(&add(&k2, 0.5 * dt));
    let k4 = f(&add(&k3, dt));
    (0..nx)
        .map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

/// Shifts a point-major vector of `block`-sized blocks by one block, repeating the last.
fn shift(v: &[f64], block: usize, keep_tail: usize) -> Vec<f64> {
    let body = v.len() - keep_tail;
    let mut out = v.to_vec();
    out[..body - block].copy_from_slice(&v[block..body]);
    out
}

/// Runs NMPC: `make(x)` is the problem from state x (its objective the tracking cost, no
/// terminal constraint), transcribed by `method` over `horizon` intervals of `dt`, the
/// node-sum objective (3-53); the plant is one RK4 step of the same model per interval.
#[allow(clippy::too_many_arguments)]
pub fn run<P: Ocp>(
    make: impl Fn(&[f64]) -> P,
    method: Method,
    horizon: usize,
    dt: f64,
    x0: &[f64],
    goal: &[f64],
    goal_tolerance: f64,
    duration: f64,
    options: &IpmOptions,
) -> Result<NmpcRun, SolveError> {
    let steps = (duration / dt).round() as usize;
    let mut x = x0.to_vec();
    let mut run = NmpcRun {
        t: vec![0.0],
        x: vec![x.clone()],
        u: Vec::new(),
        solve_times: Vec::new(),
        transcription_times: Vec::new(),
        iterations: Vec::new(),
        not_optimal: 0,
        reached_at: None,
    };
    let mut warm: Option<WarmStart> = None;
    for k in 0..steps {
        let started = std::time::Instant::now();
        let ocp = make(&x);
        let (nx, nu) = (ocp.nx(), ocp.nu());
        let mut nlp = Transcription {
            ocp,
            method,
            segments: horizon,
            final_time: FinalTime::Fixed(horizon as f64 * dt),
            objective: Objective::NodeSum,
        }
        .nlp();
        run.transcription_times
            .push(started.elapsed().as_secs_f64());
        let opts = IpmOptions {
            warm_start: warm.take(),
            mu_init: if k == 0 { options.mu_init } else { 1e-4 },
            ..options.clone()
        };
        let sol = solve(&mut nlp, &opts)?;
        if sol.status != Status::Optimal {
            run.not_optimal += 1;
        }
        run.solve_times.push(sol.solve_time);
        run.iterations.push(sol.iterations);
        let u0 = sol.x[nx..nx + nu].to_vec();
        x = rk4_step(&nlp.elements.ocp, &x, &u0, dt);
        run.t.push((k + 1) as f64 * dt);
        run.x.push(x.clone());
        run.u.push(u0);
        if run.reached_at.is_none()
            && x.iter()
                .zip(goal)
                .all(|(a, b)| (a - b).abs() < goal_tolerance)
        {
            run.reached_at = Some((k + 1) as f64 * dt);
        }
        // Shift the solution by one interval for the next solve.
        let node = nx + nu;
        let rows = nlp.num_constraints() / horizon;
        let points_per_segment = nlp.num_variables() / node / horizon;
        let block = node * points_per_segment.max(1);
        warm = Some(WarmStart {
            x: shift(&sol.x, block, 0),
            lambda: shift(&sol.lambda, rows, 0),
            z_lower: shift(&sol.z_lower, block, 0),
            z_upper: shift(&sol.z_upper, block, 0),
        });
    }
    Ok(run)
}
