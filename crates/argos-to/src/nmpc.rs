//! Nonlinear model predictive control (thesis 3.4, Setup 4 of 3.6.4): at every sampling
//! instant the transcribed problem over the horizon is solved from the measured state, the
//! first control is applied, and the solution shifted by one interval warm-starts the next
//! solve (primal and dual variables).
//!
//! The transcription is built once ([`Nmpc::new`]): between steps only the problem instance
//! inside it is replaced by the one for the measured state, which moves the bounds of the fixed
//! first node (the initial-value embedding) and leaves every structure as it is. Three solvers
//! ([`NmpcSolver`]):
//! - [`NmpcSolver::Ipm`]: [`crate::ipm::solve`] to convergence every step, warm-started
//!   (μ₀ = 1e-4 after the first step);
//! - [`NmpcSolver::Sqp`]: [`crate::sqp::Sqp::solve`] to convergence every step, warm-started,
//!   with the KKT pattern and its symbolic factorisation kept across all steps;
//! - [`NmpcSolver::Rti`]: the real-time iteration, one QP per step linearised at the shifted
//!   previous solution ([`crate::sqp::Sqp::prepare`], [`crate::sqp::Sqp::feedback`]).

use std::time::Instant;

use serde::Serialize;

use crate::elements::ElementNlp;
use crate::ipm::{IpmOptions, SolveError, Status, WarmStart, solve};
use crate::nlp::Nlp;
use crate::ocp::{FinalTime, Method, Objective, Ocp, Transcription, rk4_step};
use crate::sqp::{HessianApproximation, QpStatus, Sqp, SqpError, SqpOptions, SqpStatus};

/// A closed-loop NMPC run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NmpcRun {
    /// Sampling times \[s\].
    pub t: Vec<f64>,
    /// Plant states at the sampling times.
    pub x: Vec<Vec<f64>>,
    /// Controls applied over each interval.
    pub u: Vec<Vec<f64>>,
    /// Wall-clock time of each controller step \[s\]: updating the problem to the measured
    /// state, shifting the warm start and solving (for the interior point, its set-up of the
    /// KKT pattern included); the plant simulation is not included.
    pub solve_times: Vec<f64>,
    /// Of which updating the problem: setting the measured state in the transcription (built
    /// once) and shifting the previous solution \[s\].
    pub transcription_times: Vec<f64>,
    /// Of which the part after the measurement is known that a real-time iteration cannot
    /// prepare in advance (its QP solve); the whole step for the other solvers \[s\].
    pub feedback_times: Vec<f64>,
    /// Iterations of each step: interior-point or SQP iterations (1 for a real-time
    /// iteration).
    pub iterations: Vec<usize>,
    /// QP interior-point iterations of each step (0 for [`NmpcSolver::Ipm`]).
    pub qp_iterations: Vec<usize>,
    /// Steps whose solve did not end `Optimal`, or whose QP was not solved (their control
    /// was applied anyway: the solver's last iterate, or for a real-time iteration the
    /// shifted previous plan).
    pub not_optimal: usize,
    /// First time the state was within `goal_tolerance` of the goal \[s\].
    pub reached_at: Option<f64>,
}

/// Shifts a point-major vector of `block`-sized blocks by one block in place, repeating the
/// last block.
fn shift_in_place(v: &mut [f64], block: usize) {
    let len = v.len();
    if block == 0 || block > len {
        return;
    }
    // The last block stays where it is: it is repeated.
    v.copy_within(block.., 0);
}

/// Which solver an NMPC step uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NmpcSolver {
    /// The interior point to convergence, warm-started from the shifted solution.
    Ipm,
    /// SQP to convergence, warm-started from the shifted solution, KKT symbolic factorisation
    /// kept across steps.
    Sqp,
    /// The real-time iteration: one QP per step at the shifted previous solution.
    Rti,
}

/// Options of an NMPC controller.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NmpcOptions {
    /// The solver.
    pub solver: NmpcSolver,
    /// Options of [`NmpcSolver::Ipm`] (its `warm_start` is set by the controller). The default
    /// has no bound relaxation (`bound_relax_factor` 0), so that the controls applied to the
    /// plant stay within the actuator limits exactly.
    pub ipm: IpmOptions,
    /// Options of [`NmpcSolver::Sqp`] and [`NmpcSolver::Rti`] (the QP options are the RTI's).
    pub sqp: SqpOptions,
    /// For [`NmpcSolver::Rti`]: solve the first problem to convergence (by SQP) before the
    /// real-time iterations start, as the RTI scheme assumes a good initial guess; otherwise
    /// the first step is a real-time iteration from the transcription's initial guess too.
    pub rti_converge_first: bool,
}

impl Default for NmpcOptions {
    fn default() -> Self {
        NmpcOptions {
            solver: NmpcSolver::Ipm,
            ipm: IpmOptions {
                bound_relax_factor: 0.0,
                ..IpmOptions::default()
            },
            sqp: SqpOptions::default(),
            rti_converge_first: true,
        }
    }
}

impl NmpcOptions {
    /// The default options with `solver`.
    pub fn with_solver(solver: NmpcSolver) -> Self {
        NmpcOptions {
            solver,
            ..Default::default()
        }
    }
}

/// Why an NMPC controller could not be built or could not take a step.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum NmpcError {
    /// The interior point refused the problem.
    #[error(transparent)]
    Ipm(#[from] SolveError),
    /// The SQP solver refused the problem.
    #[error(transparent)]
    Sqp(#[from] SqpError),
    /// A bad argument: horizon, sampling time, duration, state or goal dimensions, non-finite
    /// values.
    #[error("invalid NMPC input: {0}")]
    Input(String),
}

/// What one controller step did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NmpcStep {
    /// The control to apply over the next interval.
    pub u: Vec<f64>,
    /// Interior-point or SQP iterations (1 for a real-time iteration).
    pub iterations: usize,
    /// QP interior-point iterations.
    pub qp_iterations: usize,
    /// Whether the solve ended optimal (for a real-time iteration: its QP was solved).
    pub solved: bool,
    /// Wall-clock time of the step \[s\].
    pub time: f64,
    /// Of which updating the problem and shifting the warm start \[s\].
    pub update_time: f64,
    /// Of which after the measurement, for a real-time iteration its feedback phase \[s\].
    pub feedback_time: f64,
}

enum Backend {
    Ipm {
        options: Box<IpmOptions>,
        warm: Option<WarmStart>,
    },
    Sqp(Box<Sqp>),
    Rti {
        sqp: Box<Sqp>,
        converge_first: bool,
    },
}

/// An NMPC controller: the transcription over the horizon, built once, and its solver.
pub struct Nmpc<P: Ocp> {
    nlp: ElementNlp<Transcription<P>>,
    backend: Backend,
    nx: usize,
    nu: usize,
    /// Variables and constraint rows per segment (the shift).
    var_block: usize,
    row_block: usize,
    steps: usize,
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl<P: Ocp> Nmpc<P> {
    /// Transcribes `ocp` (the problem from the first measured state; its objective the tracking
    /// cost, no terminal constraint) by `method` over `horizon` intervals of `dt` with the
    /// node-sum objective (3-53), and sets up the solver of `options`.
    pub fn new(
        ocp: P,
        method: Method,
        horizon: usize,
        dt: f64,
        options: &NmpcOptions,
    ) -> Result<Self, NmpcError> {
        if horizon == 0 {
            return Err(NmpcError::Input(
                "the horizon must have at least 1 interval".into(),
            ));
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(NmpcError::Input(format!("sampling time dt = {dt}")));
        }
        let (nx, nu) = (ocp.nx(), ocp.nu());
        let x0 = ocp.initial_state();
        if x0.len() != nx || !finite(&x0) {
            return Err(NmpcError::Input(format!(
                "initial state {x0:?} for {nx} states"
            )));
        }
        let nlp = Transcription {
            ocp,
            method,
            segments: horizon,
            final_time: FinalTime::Fixed(horizon as f64 * dt),
            objective: Objective::NodeSum,
        }
        .nlp();
        let node = nx + nu;
        let points_per_segment = nlp.num_variables() / node / horizon;
        let var_block = node * points_per_segment.max(1);
        let row_block = nlp.num_constraints() / horizon;
        let backend = match options.solver {
            NmpcSolver::Ipm => Backend::Ipm {
                options: Box::new(options.ipm.clone()),
                warm: None,
            },
            NmpcSolver::Sqp => Backend::Sqp(Box::new(Sqp::new(&nlp, options.sqp.clone())?)),
            NmpcSolver::Rti => Backend::Rti {
                sqp: Box::new(Sqp::new(&nlp, options.sqp.clone())?),
                converge_first: options.rti_converge_first,
            },
        };
        Ok(Nmpc {
            nlp,
            backend,
            nx,
            nu,
            var_block,
            row_block,
            steps: 0,
        })
    }

    /// The transcribed problem (e.g. to unpack the predicted trajectory of the last step).
    pub fn nlp(&self) -> &ElementNlp<Transcription<P>> {
        &self.nlp
    }

    /// The KKT factorisation counts (symbolic, numeric) of the SQP and RTI solvers (None for
    /// the interior point, which builds its KKT system per solve).
    pub fn factorisation_counts(&self) -> Option<(usize, usize)> {
        match &self.backend {
            Backend::Ipm { .. } => None,
            Backend::Sqp(s) | Backend::Rti { sqp: s, .. } => Some(s.factorisation_counts()),
        }
    }

    /// The current primal iterate (the last step's plan, point-major).
    pub fn plan(&self) -> Vec<f64> {
        match &self.backend {
            Backend::Ipm { warm, .. } => warm.as_ref().map_or_else(Vec::new, |w| w.x.clone()),
            Backend::Sqp(s) | Backend::Rti { sqp: s, .. } => s.iterate().0.to_vec(),
        }
    }

    /// One controller step: `ocp` is the problem from the measured state (same dimensions as
    /// the first); returns the control to apply.
    pub fn step(&mut self, ocp: P) -> Result<NmpcStep, NmpcError> {
        let started = Instant::now();
        if ocp.nx() != self.nx || ocp.nu() != self.nu {
            return Err(NmpcError::Input(format!(
                "the problem has {} states and {} controls, the controller {} and {}",
                ocp.nx(),
                ocp.nu(),
                self.nx,
                self.nu
            )));
        }
        let x0 = ocp.initial_state();
        if x0.len() != self.nx || !finite(&x0) {
            return Err(NmpcError::Input(format!("measured state {x0:?}")));
        }
        self.nlp.elements.ocp = ocp;
        let first = self.steps == 0;
        let (vb, rb) = (self.var_block, self.row_block);
        let (nx, nu) = (self.nx, self.nu);
        // Shift the previous solution by one interval.
        match &mut self.backend {
            Backend::Ipm { warm, .. } => {
                if let Some(w) = warm.as_mut() {
                    shift_in_place(&mut w.x, vb);
                    shift_in_place(&mut w.lambda, rb);
                    shift_in_place(&mut w.z_lower, vb);
                    shift_in_place(&mut w.z_upper, vb);
                }
            }
            Backend::Sqp(s) | Backend::Rti { sqp: s, .. } => {
                if !first {
                    let it = s.iterate_mut();
                    shift_in_place(it.x, vb);
                    shift_in_place(it.lambda, rb);
                    shift_in_place(it.z_lower, vb);
                    shift_in_place(it.z_upper, vb);
                }
            }
        }
        let update_time = started.elapsed().as_secs_f64();
        let (iterations, qp_iterations, solved, feedback_time, u) = match &mut self.backend {
            Backend::Ipm { options, warm } => {
                let opts = IpmOptions {
                    warm_start: warm.take(),
                    mu_init: if first { options.mu_init } else { 1e-4 },
                    ..(**options).clone()
                };
                let sol = solve(&mut self.nlp, &opts)?;
                let u = sol.x[nx..nx + nu].to_vec();
                let out = (
                    sol.iterations,
                    0,
                    sol.status == Status::Optimal,
                    started.elapsed().as_secs_f64(),
                    u,
                );
                *warm = Some(WarmStart {
                    x: sol.x,
                    lambda: sol.lambda,
                    z_lower: sol.z_lower,
                    z_upper: sol.z_upper,
                });
                out
            }
            Backend::Sqp(s) => {
                let sol = s.solve(&mut self.nlp)?;
                (
                    sol.iterations,
                    sol.qp_iterations,
                    sol.status == SqpStatus::Optimal,
                    started.elapsed().as_secs_f64(),
                    s.iterate().0[nx..nx + nu].to_vec(),
                )
            }
            Backend::Rti {
                sqp,
                converge_first,
            } => {
                if first && *converge_first {
                    // The initial solve to convergence takes the exact Hessian whatever the
                    // real-time iterations use (an objective-only Hessian converges linearly).
                    let rti_options = sqp.options().clone();
                    sqp.set_options(SqpOptions {
                        hessian: HessianApproximation::Exact,
                        ..rti_options.clone()
                    })?;
                    let sol = sqp.solve(&mut self.nlp);
                    sqp.set_options(rti_options)?;
                    let sol = sol?;
                    (
                        sol.iterations,
                        sol.qp_iterations,
                        sol.status == SqpStatus::Optimal,
                        started.elapsed().as_secs_f64(),
                        sqp.iterate().0[nx..nx + nu].to_vec(),
                    )
                } else {
                    sqp.prepare(&mut self.nlp)?;
                    let r = sqp.feedback(&mut self.nlp)?;
                    (
                        1,
                        r.qp_iterations,
                        r.qp_status == QpStatus::Optimal,
                        r.feedback_time,
                        sqp.iterate().0[nx..nx + nu].to_vec(),
                    )
                }
            }
        };
        self.steps += 1;
        Ok(NmpcStep {
            u,
            iterations,
            qp_iterations,
            solved,
            time: started.elapsed().as_secs_f64(),
            update_time,
            feedback_time,
        })
    }
}

/// Runs NMPC with the interior point ([`NmpcSolver::Ipm`]): `make(x)` is the problem from state
/// x (its objective the tracking cost, no terminal constraint), transcribed by `method` over
/// `horizon` intervals of `dt`, the node-sum objective (3-53); the plant is one RK4 step of the
/// same model per interval. The solves use `options` without bound relaxation
/// (`bound_relax_factor` 0), so that the applied controls stay within their limits exactly. See
/// [`run_with`] for the other solvers.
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
    let opts = NmpcOptions {
        solver: NmpcSolver::Ipm,
        ipm: IpmOptions {
            bound_relax_factor: 0.0,
            ..options.clone()
        },
        ..Default::default()
    };
    run_with(
        make,
        method,
        horizon,
        dt,
        x0,
        goal,
        goal_tolerance,
        duration,
        &opts,
    )
    .map_err(|e| match e {
        NmpcError::Ipm(e) => e,
        other => SolveError::Start(other.to_string()),
    })
}

/// Runs NMPC in closed loop with the solver of `options` for `duration` seconds from `x0`: at
/// every sampling instant `make(x)` gives the problem from the measured state, the controller
/// step returns the first control, and the plant (one RK4 step of the same model) advances by
/// `dt`. `reached_at` is the first time every state is within `goal_tolerance` of `goal`.
#[allow(clippy::too_many_arguments)]
pub fn run_with<P: Ocp>(
    make: impl Fn(&[f64]) -> P,
    method: Method,
    horizon: usize,
    dt: f64,
    x0: &[f64],
    goal: &[f64],
    goal_tolerance: f64,
    duration: f64,
    options: &NmpcOptions,
) -> Result<NmpcRun, NmpcError> {
    if !(duration >= 0.0 && duration.is_finite()) {
        return Err(NmpcError::Input(format!("duration {duration}")));
    }
    if goal_tolerance.is_nan() || goal_tolerance <= 0.0 {
        return Err(NmpcError::Input(format!("goal tolerance {goal_tolerance}")));
    }
    if !finite(x0) || !finite(goal) {
        return Err(NmpcError::Input("non-finite initial state or goal".into()));
    }
    let first = make(x0);
    if x0.len() != first.nx() || goal.len() != first.nx() {
        return Err(NmpcError::Input(format!(
            "initial state of length {} and goal of length {} for {} states",
            x0.len(),
            goal.len(),
            first.nx()
        )));
    }
    let mut controller = Nmpc::new(first, method, horizon, dt, options)?;
    let steps = (duration / dt).round() as usize;
    let mut x = x0.to_vec();
    let mut run = NmpcRun {
        t: vec![0.0],
        x: vec![x.clone()],
        u: Vec::new(),
        solve_times: Vec::new(),
        transcription_times: Vec::new(),
        feedback_times: Vec::new(),
        iterations: Vec::new(),
        qp_iterations: Vec::new(),
        not_optimal: 0,
        reached_at: None,
    };
    for k in 0..steps {
        let step = controller.step(make(&x))?;
        if !step.solved {
            run.not_optimal += 1;
        }
        run.solve_times.push(step.time);
        run.transcription_times.push(step.update_time);
        run.feedback_times.push(step.feedback_time);
        run.iterations.push(step.iterations);
        run.qp_iterations.push(step.qp_iterations);
        x = rk4_step(&controller.nlp().elements.ocp, &x, &step.u, dt);
        if !finite(&x) {
            return Err(NmpcError::Input(format!(
                "the plant's state became non-finite at t = {}",
                (k + 1) as f64 * dt
            )));
        }
        run.t.push((k + 1) as f64 * dt);
        run.x.push(x.clone());
        run.u.push(step.u);
        if run.reached_at.is_none()
            && x.iter()
                .zip(goal)
                .all(|(a, b)| (a - b).abs() < goal_tolerance)
        {
            run.reached_at = Some((k + 1) as f64 * dt);
        }
    }
    Ok(run)
}

/// Median and 99th percentile (nearest rank) of per-step times \[s\]; (NaN, NaN) if empty.
pub fn median_p99(times: &[f64]) -> (f64, f64) {
    if times.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mut t = times.to_vec();
    t.sort_by(f64::total_cmp);
    let rank = |p: f64| {
        let k = (p * t.len() as f64).ceil() as usize;
        t[k.clamp(1, t.len()) - 1]
    };
    let n = t.len();
    let median = if n % 2 == 1 {
        t[n / 2]
    } else {
        0.5 * (t[n / 2 - 1] + t[n / 2])
    };
    (median, rank(0.99))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shift_repeats_the_last_block() {
        let mut v = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        shift_in_place(&mut v, 2);
        assert_eq!(v, vec![3.0, 4.0, 5.0, 6.0, 5.0, 6.0]);
        let mut w = vec![1.0, 2.0];
        shift_in_place(&mut w, 2);
        assert_eq!(w, vec![1.0, 2.0]);
    }

    #[test]
    fn median_and_p99() {
        let t: Vec<f64> = (1..=100).map(|v| v as f64).collect();
        let (m, p) = median_p99(&t);
        assert_eq!(m, 50.5);
        assert_eq!(p, 99.0);
        assert_eq!(median_p99(&[3.0, 1.0, 2.0]), (2.0, 3.0));
    }
}
