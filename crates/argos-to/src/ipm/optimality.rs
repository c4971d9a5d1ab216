//! The derivatives at the iterate (the Jacobian, ∇L and, under L-BFGS, the new pair), the
//! scaled optimality error of IPOPT (its eq. (5), s_max = 100) and the stopping tests.

use crate::vector::{norm_inf, norm1};

use super::{Ipm, Status};

/// The optimality measures of an iterate.
pub(super) struct Errors {
    /// ‖∇L‖∞ over the free variables (unscaled).
    pub dual_inf: f64,
    /// The dual scaling s_d.
    pub s_d: f64,
    /// The complementarity scaling s_c.
    pub s_c: f64,
    /// ‖c‖∞.
    pub primal_inf: f64,
    /// The scaled optimality error E₀ (μ = 0).
    pub err0: f64,
    /// Whether the iterate passes IPOPT's acceptable-point test.
    pub acceptable: bool,
}

impl Errors {
    /// The scaled dual infeasibility (what the log shows).
    pub fn scaled_dual(&self) -> f64 {
        self.dual_inf / self.s_d
    }
}

impl Ipm<'_> {
    /// The Jacobian's varying entries at the iterate, the L-BFGS pair of the last step, Jᵀλ
    /// and ∇L = ∇f + Jᵀλ − v_L + v_U.
    pub(super) fn evaluate_derivatives(&mut self) -> Result<(), Status> {
        let n = self.prob.n;
        let nz = self.prob.nz();
        let it = &self.it;
        self.prob
            .jacobian(&it.z[..n], &mut self.jac_vals, false)
            .map_err(Status::InvalidNumber)?;
        if let Some(lb) = self.lbfgs.as_mut() {
            if let Some((x_old, g_old, j_old)) = self.previous.take() {
                // s = x₊ − x, y = ∇ₓL(x₊, λ₊) − ∇ₓL(x, λ₊); fixed variables take no part.
                let mut s: Vec<f64> = (0..n).map(|i| it.z[i] - x_old[i]).collect();
                let mut y: Vec<f64> = (0..n).map(|i| it.p.grad[i] - g_old[i]).collect();
                for (k, &(r, col)) in self.desc.jac.iter().enumerate() {
                    y[col] += (self.jac_vals[k] - j_old[k]) * it.lambda[r];
                }
                for i in 0..n {
                    if self.prob.fixed[i] {
                        (s[i], y[i]) = (0.0, 0.0);
                    }
                }
                lb.update(&s, &y);
            }
            self.previous = Some((it.z[..n].to_vec(), it.p.grad.clone(), self.jac_vals.clone()));
        }
        jt_times(
            &self.desc.jac,
            &self.prob.ineq,
            n,
            &self.jac_vals,
            &it.lambda,
            &mut self.grad_l,
        );
        // Jᵀλ itself is the Newton step's right-hand side too (neither changes before it).
        self.jtl.copy_from_slice(&self.grad_l);
        for i in 0..n {
            self.grad_l[i] += it.p.grad[i];
        }
        for i in 0..nz {
            self.grad_l[i] += -it.vl[i] + it.vu[i];
        }
        Ok(())
    }

    /// The optimality error of the iterate and its parts.
    pub(super) fn optimality_error(&self) -> Errors {
        let (m, nz) = (self.prob.m, self.prob.nz());
        let (it, fixed) = (&self.it, &self.prob.fixed);
        let nb = self.prob.n_bounds;
        let s_d = ((norm1(&it.lambda) + norm1(&it.vl) + norm1(&it.vu)) / ((m + nb).max(1) as f64))
            .max(100.0)
            / 100.0;
        let s_c = ((norm1(&it.vl) + norm1(&it.vu)) / (nb.max(1) as f64)).max(100.0) / 100.0;
        let dual_inf = (0..nz)
            .filter(|&i| !fixed[i])
            .fold(0.0f64, |a, i| a.max(self.grad_l[i].abs()));
        let primal_inf = norm_inf(&it.cz);
        let compl0 = self.complementarity(0.0);
        let err0 = (dual_inf / s_d).max(primal_inf).max(compl0 / s_c);
        // IPOPT's acceptable point test (acceptable_constr_viol_tol and
        // acceptable_compl_inf_tol 1e-2, acceptable_dual_inf_tol 1e10).
        let acceptable = err0 <= self.options.acceptable_tol
            && primal_inf <= 1e-2
            && compl0 <= 1e-2
            && dual_inf <= 1e10;
        Errors {
            dual_inf,
            s_d,
            s_c,
            primal_inf,
            err0,
            acceptable,
        }
    }

    /// max |gap · v − μ| over the finite bounds.
    pub(super) fn complementarity(&self, mu: f64) -> f64 {
        let (prob, it) = (&self.prob, &self.it);
        let mut e = 0.0f64;
        for i in 0..prob.nz() {
            if prob.has_l[i] {
                e = e.max(((it.z[i] - prob.l[i]) * it.vl[i] - mu).abs());
            }
            if prob.has_u[i] {
                e = e.max(((prob.u[i] - it.z[i]) * it.vu[i] - mu).abs());
            }
        }
        e
    }

    /// The barrier problem's optimality error E_μ.
    pub(super) fn barrier_error(&self, err: &Errors, mu: f64) -> f64 {
        (err.dual_inf / err.s_d)
            .max(err.primal_inf)
            .max(self.complementarity(mu) / err.s_c)
    }

    /// One line per iteration on stderr, with `verbose`.
    pub(super) fn print_iteration(&self, err: &Errors) {
        if !self.options.verbose {
            return;
        }
        let t = &self.trace;
        eprintln!(
            "{:4} f {:+.8e} inf_pr {:.2e} inf_du {:.2e} mu {:.1e} a_pr {:.2e} a_du {:.2e} ls {} {} dw {:.1e} lim {}",
            self.iter,
            self.it.p.f,
            err.primal_inf,
            err.dual_inf / err.s_d,
            self.mu,
            t.alpha_primal,
            t.alpha_dual,
            t.trials,
            t.mark,
            t.delta_w,
            t.limit
        );
    }

    /// The stopping tests, in IPOPT's order: optimal, acceptable, the objective target, the
    /// iteration limit, divergence.
    pub(super) fn termination(&mut self, err: &Errors) -> Option<Status> {
        let options = self.options;
        if err.err0 <= options.tol {
            return Some(Status::Optimal);
        }
        if err.acceptable {
            self.acceptable_count += 1;
        } else {
            self.acceptable_count = 0;
        }
        if options.acceptable_iter > 0 && self.acceptable_count >= options.acceptable_iter {
            return Some(Status::Acceptable);
        }
        if options
            .objective_target
            .is_some_and(|target| self.it.p.f <= target && err.primal_inf <= options.tol)
        {
            return Some(Status::TargetReached);
        }
        if self.iter >= options.max_iter {
            return Some(Status::MaxIterations);
        }
        if norm_inf(&self.it.z[..self.prob.n]) > 1e20 {
            return Some(Status::Diverging);
        }
        None
    }
}

/// `out` = Jᵀλ over z = (x, s): the Jacobian `jac` in the structure `structure`, −λ on each
/// inequality row's slack.
pub(super) fn jt_times(
    structure: &[(usize, usize)],
    ineq: &[(usize, usize)],
    n: usize,
    jac: &[f64],
    lambda: &[f64],
    out: &mut [f64],
) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for (k, &(r, col)) in structure.iter().enumerate() {
        out[col] += jac[k] * lambda[r];
    }
    for &(row, s) in ineq {
        out[n + s] -= lambda[row];
    }
}
