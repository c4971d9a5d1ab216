//! When the line search finds no acceptable step: IPOPT's soft restoration phase (the
//! primal-dual step taken while it reduces the primal-dual error), then the feasibility
//! restoration phase, which minimises ½‖c(z)‖² + ½ ζ ‖D (z − z_R)‖² from the iterate by a
//! nested interior-point solve and returns to the main loop once the infeasibility has
//! dropped tenfold; a minimum with ‖c‖ > 0 is a locally infeasible point.

use std::collections::{BTreeSet, HashMap};

use crate::nlp::{EvalError, Nlp};
use crate::vector::{norm_inf, norm1};

use super::filter::Reference;
use super::line_search::Search;
use super::optimality::{Errors, jt_times};
use super::problem::Problem;
use super::step::{Step, safeguard_bound_multipliers};
use super::{Barrier, Hessian, Ipm, IpmOptions, IterationLog, Status, solve};

impl Ipm<'_> {
    /// No trial point was accepted: a soft restoration step, else (unless the iterate is
    /// acceptable, where IPOPT calls no restoration) the restoration phase. Err ends the solve.
    pub(super) fn recover(
        &mut self,
        search: &Search,
        step: &Step,
        err: &Errors,
    ) -> Result<(), Status> {
        let reference = &search.reference;
        if self.soft_restoration(reference, step, err) {
            self.trace.trials = search.trials;
            return Ok(());
        }
        self.soft_resto = None;
        // IPOPT calls no restoration at an acceptable point: the line search fails there
        // when the step is dominated by rounding, and minimising the infeasibility from a
        // feasible point can only move away from it.
        if err.acceptable {
            return Err(Status::Acceptable);
        }
        self.restoration_phase(reference.theta)
    }

    /// IPOPT's soft restoration phase: before the restoration phase (with the current point
    /// added to the filter), and for at most 10 iterations, the primal-dual step with the
    /// common step min(α_max, α_z) is taken if it is acceptable to the filter (then the phase
    /// ends) or reduces the primal-dual error of the barrier problem by a factor 0.9999
    /// (IPOPT's soft_resto_pderror_reduction_factor). True if a step was taken.
    fn soft_restoration(&mut self, reference: &Reference, step: &Step, err: &Errors) -> bool {
        if self.soft_resto.is_none() {
            self.filter.augment(reference.theta, reference.phi);
        }
        let (n, m, nz) = (self.prob.n, self.prob.m, self.prob.nz());
        let mu_pd = if self.adaptive.free_mode {
            0.0
        } else {
            self.mu
        };
        let soft = if self.soft_resto.is_none_or(|k| k < 10) {
            let it = &self.it;
            let a_s = step.alpha_max.min(step.alpha_z);
            let zs: Vec<f64> = (0..nz).map(|i| it.z[i] + a_s * step.dz[i]).collect();
            let lam_s: Vec<f64> = (0..m).map(|i| it.lambda[i] + a_s * step.dlam[i]).collect();
            let vl_s: Vec<f64> = (0..nz).map(|i| it.vl[i] + a_s * step.dvl[i]).collect();
            let vu_s: Vec<f64> = (0..nz).map(|i| it.vu[i] + a_s * step.dvu[i]).collect();
            self.prob.trial(&zs, self.mu).and_then(|(ps, ths, phs)| {
                if reference.decide(ths, phs, 0.0, &mut self.filter).is_some() {
                    return Some((zs, ps, lam_s, vl_s, vu_s, true));
                }
                let mut jac_s = self.jac_vals.clone();
                self.prob.jacobian(&zs[..n], &mut jac_s, false).ok()?;
                let mut gl = vec![0.0; nz];
                jt_times(&self.desc.jac, &self.prob.ineq, n, &jac_s, &lam_s, &mut gl);
                for i in 0..n {
                    gl[i] += ps.grad[i];
                }
                for i in 0..nz {
                    gl[i] += -vl_s[i] + vu_s[i];
                }
                let cs = self.prob.residual(&ps, &zs);
                let it = &self.it;
                let reduced = self
                    .prob
                    .primal_dual_error(&zs, &gl, &cs, &vl_s, &vu_s, mu_pd)
                    <= 0.9999
                        * self.prob.primal_dual_error(
                            &it.z,
                            &self.grad_l,
                            &it.cz,
                            &it.vl,
                            &it.vu,
                            mu_pd,
                        );
                reduced.then_some((zs, ps, lam_s, vl_s, vu_s, false))
            })
        } else {
            None
        };
        let Some((zs, ps, mut lam_s, mut vl_s, mut vu_s, original)) = soft else {
            return false;
        };
        let it = &mut self.it;
        if original && self.soft_resto.is_some() {
            // IPOPT, leaving the soft restoration phase through its original criterion,
            // takes the iteration's regular dual step once more over the soft one:
            // λ with the (never set, zero) primal step, the bound multipliers with α_z.
            lam_s = it.lambda.clone();
            vl_s = (0..nz)
                .map(|i| it.vl[i] + step.alpha_z * step.dvl[i])
                .collect();
            vu_s = (0..nz)
                .map(|i| it.vu[i] + step.alpha_z * step.dvu[i])
                .collect();
        }
        self.soft_resto = if original {
            None
        } else {
            Some(self.soft_resto.map_or(1, |k| k + 1))
        };
        let (prob, mu) = (&self.prob, self.mu);
        it.z = zs;
        it.p = ps;
        it.cz = prob.residual(&it.p, &it.z);
        it.lambda = lam_s;
        it.vl = vl_s;
        it.vu = vu_s;
        safeguard_bound_multipliers(prob, it, mu);
        self.trace.mark = if original { 'S' } else { 's' };
        self.iter += 1;
        self.log.push(IterationLog::of(
            it.p.f,
            &it.cz,
            err.scaled_dual(),
            mu,
            step.alpha_max.min(step.alpha_z),
            step.fact.delta_w,
        ));
        true
    }

    /// The feasibility restoration phase from the iterate, whose infeasibility θ (the line
    /// search's reference) is `theta_here`. On success the iterate is the restored point with
    /// λ = 0 and v = μ / gap (at most 1e3), the filter reset to the one entry (θ, ∞).
    fn restoration_phase(&mut self, theta_here: f64) -> Result<(), Status> {
        self.restorations += 1;
        let resto = restore(
            &mut self.prob,
            &self.it.z,
            &self.desc.jac,
            &self.resto_hess,
            self.mu,
            self.options,
        );
        // The restoration's jump is no quasi-Newton step: start the memory afresh.
        self.previous = None;
        if let Some(lb) = self.lbfgs.as_mut() {
            lb.reset();
        }
        match resto {
            Some((zr, theta_r)) if theta_r < 0.9 * theta_here && self.restorations <= 20 => {
                let Ok(pr) = self.prob.eval(&zr) else {
                    return Err(Status::RestorationFailed);
                };
                let (prob, mu, it) = (&self.prob, self.mu, &mut self.it);
                it.z = zr;
                it.p = pr;
                it.cz = prob.residual(&it.p, &it.z);
                it.lambda.iter_mut().for_each(|v| *v = 0.0);
                for i in 0..prob.nz() {
                    if prob.has_l[i] {
                        it.vl[i] = (mu / (it.z[i] - prob.l[i])).min(1e3);
                    }
                    if prob.has_u[i] {
                        it.vu[i] = (mu / (prob.u[i] - it.z[i])).min(1e3);
                    }
                }
                // IPOPT keeps its filter (augmented by the iterate before the phase).
                self.shortened = 0;
                self.iter += 1;
                self.log.push(IterationLog {
                    objective: it.p.f,
                    primal_infeasibility: norm_inf(&it.cz),
                    dual_infeasibility: f64::NAN,
                    mu,
                    alpha: f64::NAN,
                    delta_w: f64::NAN,
                });
                Ok(())
            }
            Some((_, theta_r)) if theta_r > self.options.tol.sqrt() => {
                Err(Status::LocallyInfeasible)
            }
            _ => Err(Status::RestorationFailed),
        }
    }
}

/// The feasibility-restoration problem: min ½‖c(z)‖² + ½ ζ ‖D (z − z_R)‖² over z = (x, s)
/// within the bounds, D = diag(min(1, 1/|z_R,i|)), ζ = 1e-6 (a small proximity term keeps the
/// Hessian regular where c does not determine z). Exact Hessian JᵀJ + Σ cᵢ ∇²gᵢ + ζ D².
pub(super) struct Restoration<'p, 'n> {
    prob: &'p mut Problem<'n>,
    z_r: Vec<f64>,
    d2: Vec<f64>,
    zeta: f64,
    jac: Vec<(usize, usize)>,
    /// Rows of the Jacobian: (column, entry index) of each.
    rows: Vec<Vec<(usize, usize)>>,
    hess: Vec<(usize, usize)>,
    /// Lower-triangle structure and, per structure entry, its position.
    structure: Vec<(usize, usize)>,
    index: HashMap<(usize, usize), usize>,
}

impl<'p, 'n> Restoration<'p, 'n> {
    fn new(
        prob: &'p mut Problem<'n>,
        z_r: &[f64],
        jac: &[(usize, usize)],
        hess: &[(usize, usize)],
    ) -> Self {
        let (n, m) = (prob.n, prob.m);
        let nz = z_r.len();
        let mut rows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); m];
        for (k, &(r, col)) in jac.iter().enumerate() {
            rows[r].push((col, k));
        }
        let mut set = BTreeSet::new();
        for i in 0..nz {
            set.insert((i, i));
        }
        for &(r, col) in hess {
            set.insert((r.max(col), r.min(col)));
        }
        for r in 0..m {
            let mut cols: Vec<usize> = rows[r].iter().map(|e| e.0).collect();
            if let Some(k) = prob.slack_of_row[r] {
                cols.push(n + k);
            }
            for &a in &cols {
                for &b in &cols {
                    if a >= b {
                        set.insert((a, b));
                    }
                }
            }
        }
        let structure: Vec<(usize, usize)> = set.into_iter().collect();
        let index = structure.iter().enumerate().map(|(k, e)| (*e, k)).collect();
        let d2 = z_r
            .iter()
            .map(|v| (1.0f64).min(1.0 / v.abs()).powi(2))
            .collect();
        Restoration {
            prob,
            z_r: z_r.to_vec(),
            d2,
            zeta: 1e-6,
            jac: jac.to_vec(),
            rows,
            hess: hess.to_vec(),
            structure,
            index,
        }
    }

    fn residual_and_jacobian(&mut self, z: &[f64]) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
        let n = self.prob.n;
        let p = self.prob.eval(z).map_err(EvalError)?;
        let c = self.prob.residual(&p, z);
        let mut jv = vec![0.0; self.jac.len()];
        self.prob.nlp.jacobian_values(&z[..n], &mut jv)?;
        Ok((c, jv))
    }
}

impl Nlp for Restoration<'_, '_> {
    fn num_variables(&self) -> usize {
        self.z_r.len()
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], _: &mut [f64], _: &mut [f64]) {
        x_l.copy_from_slice(&self.prob.l);
        x_u.copy_from_slice(&self.prob.u);
        // Fixed variables stay fixed in the restoration too.
        for (i, v) in self.prob.fixed_value.iter().enumerate() {
            if let Some(v) = v {
                (x_l[i], x_u[i]) = (*v, *v);
            }
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.z_r)
    }
    fn objective(&mut self, z: &[f64]) -> Result<f64, EvalError> {
        let p = self.prob.eval(z).map_err(EvalError)?;
        let c = self.prob.residual(&p, z);
        let prox: f64 = (0..z.len())
            .map(|i| self.d2[i] * (z[i] - self.z_r[i]).powi(2))
            .sum();
        Ok(0.5 * c.iter().map(|v| v * v).sum::<f64>() + 0.5 * self.zeta * prox)
    }
    fn gradient(&mut self, z: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let n = self.prob.n;
        let (c, jv) = self.residual_and_jacobian(z)?;
        for i in 0..z.len() {
            grad[i] = self.zeta * self.d2[i] * (z[i] - self.z_r[i]);
        }
        for (k, &(r, col)) in self.jac.iter().enumerate() {
            grad[col] += jv[k] * c[r];
        }
        for r in 0..c.len() {
            if let Some(s) = self.prob.slack_of_row[r] {
                grad[n + s] -= c[r];
            }
        }
        Ok(())
    }
    fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.structure.clone()
    }
    fn hessian_values(
        &mut self,
        z: &[f64],
        obj_factor: f64,
        _: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.prob.n;
        let (c, jv) = self.residual_and_jacobian(z)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..z.len() {
            values[self.index[&(i, i)]] += self.zeta * self.d2[i];
        }
        // Σ cᵢ ∇²gᵢ: the problem's Hessian with σ = 0 and λ = c.
        // (Without the problem's Hessian, i.e. under L-BFGS, the Gauss–Newton part alone.)
        let mut hv = vec![0.0; self.hess.len()];
        if !self.hess.is_empty() {
            self.prob.nlp.hessian_values(&z[..n], 0.0, &c, &mut hv)?;
        }
        for (k, &(r, col)) in self.hess.iter().enumerate() {
            values[self.index[&(r.max(col), r.min(col))]] += hv[k];
        }
        // JᵀJ, the slack columns included (entry −1).
        for r in 0..c.len() {
            let mut entries: Vec<(usize, f64)> =
                self.rows[r].iter().map(|&(col, k)| (col, jv[k])).collect();
            if let Some(s) = self.prob.slack_of_row[r] {
                entries.push((n + s, -1.0));
            }
            for &(a, va) in &entries {
                for &(b, vb) in &entries {
                    if a >= b {
                        values[self.index[&(a, b)]] += va * vb;
                    }
                }
            }
        }
        values.iter_mut().for_each(|v| *v *= obj_factor);
        Ok(())
    }
}

/// Runs the restoration phase from z; returns the point it reached and its ‖c‖₁, or None if
/// its solve failed.
pub(super) fn restore(
    prob: &mut Problem,
    z: &[f64],
    jac: &[(usize, usize)],
    hess: &[(usize, usize)],
    mu: f64,
    options: &IpmOptions,
) -> Option<(Vec<f64>, f64)> {
    // Stop once ‖c‖₂ has dropped tenfold (IPOPT returns from its restoration as soon as the
    // original filter accepts the point): minimising ½‖c‖² to the end took over a thousand
    // iterations on the multiple-shooting swing-up, the proximity term being tiny.
    let start = {
        let p = prob.eval(z).ok()?;
        prob.residual(&p, z).iter().map(|v| v * v).sum::<f64>()
    };
    let mut r = Restoration::new(prob, z, jac, hess);
    let opts = IpmOptions {
        mu_init: mu.max(1e-2),
        verbose: false,
        warm_start: None,
        objective_target: Some(0.5 * 0.01 * start),
        max_iter: 500,
        hessian: Hessian::Exact,
        barrier: Barrier::Monotone,
        // The restoration problem's bounds are the relaxed ones already.
        bound_relax_factor: 0.0,
        ..options.clone()
    };
    let sol = solve(&mut r, &opts).ok()?;
    if !matches!(
        sol.status,
        Status::Optimal | Status::TargetReached | Status::Acceptable | Status::MaxIterations
    ) {
        return None;
    }
    let zr = sol.x;
    let p = prob.eval(&zr).ok()?;
    let theta = norm1(&prob.residual(&p, &zr));
    Some((zr, theta))
}
