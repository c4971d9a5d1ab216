//! Initialisation: the checked problem in slack form, the KKT pattern and its symbolic
//! factorisation, the starting point pushed inside the bounds (IPOPT's bound_push), and the
//! multipliers: from a warm start, or λ by least squares and the bound multipliers by
//! `bound_mult_init`.

use crate::kkt::{Kkt, KktOptions};
use crate::nlp::{Nlp, check};
use crate::vector::{norm_inf, norm1};

use super::filter::Filter;
use super::lbfgs::Lbfgs;
use super::problem::{Problem, push_inside};
use super::{Barrier, BoundMultInit, Ipm, IpmOptions, Iterate, SolveError, Trace};

/// Σ of a fixed variable: its step is ~1e-20, then set to 0 exactly.
pub(super) const FIX_SIGMA: f64 = 1e20;

impl<'a> Ipm<'a> {
    /// Checks the problem and the options and sets up the solve at the starting point.
    pub(super) fn new(nlp: &'a mut dyn Nlp, options: &'a IpmOptions) -> Result<Self, SolveError> {
        let c = check(nlp)?;
        let (n, m) = (c.n, c.m);
        let lbfgs = options.validate(nlp.has_hessian())?.map(Lbfgs::new);
        // With L-BFGS the sparse part of W is ξ I: the KKT pattern has the x diagonal only.
        let hess_pattern: Vec<(usize, usize)> = if lbfgs.is_some() {
            (0..n).map(|i| (i, i)).collect()
        } else {
            c.hess.clone()
        };
        // The restoration phase uses the problem's Hessian terms only when the solve does.
        let resto_hess = if lbfgs.is_some() {
            Vec::new()
        } else {
            c.hess.clone()
        };
        let mut prob = Problem::new(nlp, &c, options.bound_relax_factor);
        let ns = prob.ineq.len();
        let nz = n + ns;
        let warm = options.warm_start.as_ref();
        if let Some(w) = warm
            && (w.x.len() != n
                || w.lambda.len() != m
                || w.z_lower.len() != n
                || w.z_upper.len() != n)
        {
            return Err(SolveError::Start(format!(
                "warm start has lengths x {}, λ {}, z_L {}, z_U {} for n = {n}, m = {m}",
                w.x.len(),
                w.lambda.len(),
                w.z_lower.len(),
                w.z_upper.len()
            )));
        }
        // The starting point, pushed into the bounds.
        let push = if warm.is_some() { 1e-6 } else { 1e-2 };
        let x_start = warm.map_or(&c.x0, |w| &w.x);
        if let Some(i) = x_start.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::Start(format!(
                "warm start x[{i}] is not finite"
            )));
        }
        let mut z = vec![0.0; nz];
        for i in 0..n {
            z[i] = match prob.fixed_value[i] {
                Some(v) => v,
                None => push_inside(
                    x_start[i],
                    prob.l[i],
                    prob.u[i],
                    prob.has_l[i],
                    prob.has_u[i],
                    push,
                ),
            };
        }
        let p = prob.eval(&z).map_err(SolveError::Start)?;
        for &(row, k) in &prob.ineq {
            let i = n + k;
            z[i] = push_inside(
                p.g[row],
                prob.l[i],
                prob.u[i],
                prob.has_l[i],
                prob.has_u[i],
                push,
            );
        }

        // The KKT pattern. Variables whose diagonal of W + Σ can be zero or tiny: not fixed, no
        // Hessian diagonal (Σ alone, which vanishes far from the bounds as μ → 0). The KKT
        // factorisation pairs each with a constraint row (2 × 2 pivots where the diagonal is
        // small).
        let mut hess_diag = vec![false; n];
        for &(r, col) in &hess_pattern {
            if r == col {
                hess_diag[r] = true;
            }
        }
        let unpivoted: Vec<usize> = (0..n)
            .filter(|&i| !prob.fixed[i] && !hess_diag[i])
            .collect();
        let kkt_options = KktOptions {
            unpivoted,
            condense_slacks: true,
            refinement_tol: options.refinement_tol,
        };
        let (kkt, layout) = Kkt::new(n, ns, m, &hess_pattern, &c.jac, &prob.ineq, &kkt_options);
        let mut input = vec![0.0; layout.hess + layout.jac + ns];
        for v in &mut input[layout.hess + layout.jac..] {
            *v = -1.0;
        }
        // The full Jacobian once (at the start); at the iterates only its entries that vary.
        let mut jac_vals = vec![0.0; layout.jac];
        prob.jacobian(&z[..n], &mut jac_vals, true)
            .map_err(SolveError::Start)?;
        input[layout.hess..layout.hess + layout.jac].copy_from_slice(&jac_vals);
        let cz = prob.residual(&p, &z);
        let theta0 = norm1(&cz);
        let adaptive_on = options.barrier == Barrier::Adaptive && prob.n_bounds > 0;
        let hess_vals = vec![0.0; layout.hess];
        let mut ipm = Ipm {
            options,
            prob,
            desc: c,
            lbfgs,
            resto_hess,
            kkt,
            layout,
            input,
            jac_vals,
            hess_vals,
            it: Iterate {
                z,
                p,
                cz,
                lambda: vec![0.0; m],
                vl: Vec::new(),
                vu: Vec::new(),
            },
            grad_l: vec![0.0; nz],
            jtl: vec![0.0; nz],
            mu: options.mu_init,
            adaptive: super::barrier::Adaptive::new(adaptive_on, options.tol),
            filter: Filter::default(),
            theta_max: 1e4 * theta0.max(1.0),
            theta_min: 1e-4 * theta0.max(1.0),
            delta_w_last: 0.0,
            watchdog: None,
            shortened: 0,
            watchdog_mu: f64::NAN,
            soft_resto: None,
            restorations: 0,
            acceptable_count: 0,
            previous: None,
            log: Vec::new(),
            iter: 0,
            linear_solver_time: 0.0,
            trace: Trace {
                mark: ' ',
                ..Default::default()
            },
        };
        ipm.initial_multipliers();
        Ok(ipm)
    }

    /// The bound multipliers (1, or μ_init over the gap with `BoundMultInit::MuBased`) and λ
    /// by least squares, [I Jᵀ; J 0] (w, λ) = (−(∇f − v_L + v_U), 0); or both from the warm
    /// start.
    fn initial_multipliers(&mut self) {
        let (options, prob, it) = (self.options, &self.prob, &mut self.it);
        let (n, m, nz) = (prob.n, prob.m, prob.nz());
        let one_where =
            |h: &[bool]| -> Vec<f64> { h.iter().map(|h| if *h { 1.0 } else { 0.0 }).collect() };
        it.vl = one_where(&prob.has_l);
        it.vu = one_where(&prob.has_u);
        let warm = options.warm_start.as_ref();
        if warm.is_none() && options.bound_mult_init == BoundMultInit::MuBased {
            for i in 0..nz {
                if prob.has_l[i] {
                    it.vl[i] = options.mu_init / (it.z[i] - prob.l[i]);
                }
                if prob.has_u[i] {
                    it.vu[i] = options.mu_init / (prob.u[i] - it.z[i]);
                }
            }
        }
        self.kkt.set(&self.input);
        if let Some(w) = warm {
            it.lambda.copy_from_slice(&w.lambda);
            for i in 0..n {
                if prob.has_l[i] {
                    it.vl[i] = w.z_lower[i].max(1e-6 * options.mu_init);
                }
                if prob.has_u[i] {
                    it.vu[i] = w.z_upper[i].max(1e-6 * options.mu_init);
                }
            }
            // Slack multipliers from the constraint multipliers' sign
            // (∂L/∂s = −λ − v_L + v_U = 0).
            for &(row, k) in &prob.ineq {
                let i = n + k;
                if prob.has_l[i] {
                    it.vl[i] = (-it.lambda[row]).max(options.mu_init);
                }
                if prob.has_u[i] {
                    it.vu[i] = it.lambda[row].max(options.mu_init);
                }
            }
        } else if m > 0 {
            let sig: Vec<f64> = (0..nz)
                .map(|i| if prob.fixed[i] { FIX_SIGMA } else { 1.0 })
                .collect();
            if self.kkt.factor(&sig, 0.0, 1e-9).is_some() {
                let mut rhs = vec![0.0; nz + m];
                for i in 0..nz {
                    let gi = if i < n { it.p.grad[i] } else { 0.0 };
                    rhs[i] = -(gi - it.vl[i] + it.vu[i]);
                }
                self.kkt.solve(&sig, 0.0, &mut rhs);
                let est = &rhs[nz..];
                if norm_inf(est) <= 1e3 {
                    it.lambda.copy_from_slice(est);
                }
            }
        }
    }
}
