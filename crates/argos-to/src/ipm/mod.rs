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
//!
//! ## The algorithm, phase by phase
//!
//! [`solve`] builds an `Ipm` (the problem in slack form, the KKT pattern with its symbolic
//! factorisation, the starting point) and runs its loop, one named phase per step of
//! Wächter & Biegler's Algorithm A:
//!
//! | phase | file |
//! |---|---|
//! | initialise: slack formulation, bound relaxation, starting point, least-squares multipliers | `problem.rs`, `start.rs` |
//! | evaluate: Jacobian and ∇L at the iterate, the L-BFGS pair | `optimality.rs` |
//! | convergence: the scaled optimality error and the stopping tests | `optimality.rs` |
//! | barrier update: monotone (Fiacco–McCormick) or adaptive (Mehrotra's probing) | `barrier.rs` |
//! | KKT assembly and inertia correction, the Newton step | `step.rs`, `lbfgs.rs` |
//! | filter line search with second-order corrections and the watchdog | `line_search.rs`, `filter.rs` |
//! | soft restoration and the feasibility restoration phase | `restoration.rs` |
//!
//! The options are in [`IpmOptions`], the results in [`Solution`] and [`Status`].

mod barrier;
pub(crate) mod filter;
mod lbfgs;
mod line_search;
mod optimality;
mod options;
mod problem;
mod restoration;
mod result;
mod start;
mod step;

use std::time::Instant;

pub use options::{Barrier, BoundMultInit, DEFAULT_MEMORY, Hessian, IpmOptions, WarmStart};
pub(crate) use problem::push_inside;
pub use result::{IterationLog, Solution, SolveError, Status};

use crate::kkt::{Kkt, Layout};
use crate::nlp::{Checked, Nlp};
use crate::vector::norm_inf;
use filter::Filter;
use lbfgs::Lbfgs;
use line_search::Watchdog;
use problem::{Point, Problem};

/// Solves `nlp` from its initial point (or `options.warm_start`).
pub fn solve(nlp: &mut dyn Nlp, options: &IpmOptions) -> Result<Solution, SolveError> {
    let start = Instant::now();
    let ipm = Ipm::new(nlp, options)?;
    Ok(ipm.run(start))
}

/// The primal-dual iterate: z = (x, s), the callbacks there, c(z), the constraint multipliers
/// λ and the bound multipliers v_L, v_U.
struct Iterate {
    z: Vec<f64>,
    p: Point,
    cz: Vec<f64>,
    lambda: Vec<f64>,
    vl: Vec<f64>,
    vu: Vec<f64>,
}

/// One solve in progress: the problem, the KKT system, the iterate and the state of each phase.
struct Ipm<'a> {
    options: &'a IpmOptions,
    prob: Problem<'a>,
    /// The problem's description as checked: its unrelaxed bounds and structures.
    desc: Checked,
    /// The L-BFGS approximation, where the Hessian is not exact.
    lbfgs: Option<Lbfgs>,
    /// The Hessian structure the restoration phase uses (the problem's, or none under L-BFGS).
    resto_hess: Vec<(usize, usize)>,
    kkt: Kkt,
    layout: Layout,
    /// The KKT values in `Kkt::set`'s order: Hessian, Jacobian, slack entries (−1).
    input: Vec<f64>,
    jac_vals: Vec<f64>,
    hess_vals: Vec<f64>,
    it: Iterate,
    /// ∇ₓL of the iterate (with the bound multipliers) and Jᵀλ.
    grad_l: Vec<f64>,
    jtl: Vec<f64>,
    /// The barrier parameter and the adaptive strategy's state.
    mu: f64,
    adaptive: barrier::Adaptive,
    filter: Filter,
    theta_min: f64,
    theta_max: f64,
    /// The last nonzero Hessian perturbation δ_w of the inertia correction.
    delta_w_last: f64,
    /// IPOPT's watchdog: the active one, the successive shortened steps, and the μ it belongs
    /// to (a new μ ends it where it is, as in IPOPT).
    watchdog: Option<Watchdog>,
    shortened: usize,
    watchdog_mu: f64,
    /// IPOPT's soft restoration phase: Some(iterations in it).
    soft_resto: Option<usize>,
    restorations: usize,
    acceptable_count: usize,
    /// The last iterate's x, ∇f and Jacobian, for the L-BFGS pair of the step from it.
    previous: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    log: Vec<IterationLog>,
    iter: usize,
    linear_solver_time: f64,
    trace: Trace,
}

/// What the verbose line of the next iteration shows of the last step: primal and dual step,
/// trial points, the line search's mark, δ_w and what limited the step.
#[derive(Default)]
struct Trace {
    alpha_primal: f64,
    alpha_dual: f64,
    trials: usize,
    mark: char,
    delta_w: f64,
    limit: String,
}

impl Ipm<'_> {
    /// The main loop: one iteration of Algorithm A per pass.
    fn run(mut self, start: Instant) -> Solution {
        let status = loop {
            if let Err(status) = self.evaluate_derivatives() {
                break status;
            }
            let err = self.optimality_error();
            self.print_iteration(&err);
            if let Some(status) = self.termination(&err) {
                break status;
            }
            self.update_barrier(&err);
            let mut step = match self.search_direction(&err) {
                Ok(step) => step,
                Err(status) => break status,
            };
            let mut search = self.line_search(&mut step);
            if let Some(trial) = search.accepted.take() {
                self.accept(trial, &search, &step, &err);
            } else if let Err(status) = self.recover(&search, &step, &err) {
                break status;
            }
        };
        self.solution(status, start)
    }

    /// The result at the last iterate.
    fn solution(self, status: Status, start: Instant) -> Solution {
        let (n, m, c) = (self.prob.n, self.prob.m, &self.desc);
        let Iterate {
            z,
            p,
            cz,
            lambda,
            vl,
            vu,
        } = self.it;
        let x = z[..n].to_vec();
        let mut viol = norm_inf(&cz);
        for i in 0..n {
            viol = viol.max(c.x_l[i] - x[i]).max(x[i] - c.x_u[i]);
        }
        for i in 0..m {
            viol = viol.max(c.g_l[i] - p.g[i]).max(p.g[i] - c.g_u[i]);
        }
        Solution {
            status,
            objective: p.f,
            constraints: p.g.clone(),
            max_violation: viol.max(0.0),
            x,
            lambda,
            z_lower: vl[..n].to_vec(),
            z_upper: vu[..n].to_vec(),
            iterations: self.iter,
            log: self.log,
            solve_time: start.elapsed().as_secs_f64(),
            callback_time: self.prob.callback_time,
            linear_solver_time: self.linear_solver_time,
        }
    }
}
