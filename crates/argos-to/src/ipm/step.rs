//! The search direction: the KKT matrix assembled at the iterate (Hessian, Jacobian, Σ),
//! factored with IPOPT's inertia correction (Algorithm IC: δ_w raised until the inertia is
//! (n_z, m, 0), δ_c where the matrix is singular), the Newton step of the barrier problem and
//! the bound multipliers' step, the fraction-to-the-boundary step lengths.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use crate::kkt::Kkt;
use crate::nlp::INF;
use crate::vector::finite;

use super::lbfgs::{Lbfgs, LowRank};
use super::optimality::Errors;
use super::problem::Problem;
use super::start::FIX_SIGMA;
use super::{Ipm, Iterate, Status};

/// The KKT matrix as factored for this iteration: whether it has the right inertia, its
/// regularisations and, under L-BFGS, the low-rank correction.
pub(super) struct Factorisation {
    pub ok: bool,
    pub delta_w: f64,
    pub delta_c: f64,
    pub low_rank: Option<LowRank>,
}

/// The primal-dual search direction of an iteration and what its line search needs.
pub(super) struct Step {
    pub dz: Vec<f64>,
    pub dlam: Vec<f64>,
    pub dvl: Vec<f64>,
    pub dvu: Vec<f64>,
    /// The largest primal step inside the bounds (fraction to the boundary; 0 without a step).
    pub alpha_max: f64,
    /// The dual step of the bound multipliers.
    pub alpha_z: f64,
    /// The fraction-to-the-boundary parameter τ.
    pub tau: f64,
    /// Σ of the KKT matrix.
    pub sigma: Vec<f64>,
    /// ∇φ_μ over z.
    pub grad_phi: Vec<f64>,
    pub fact: Factorisation,
}

impl Ipm<'_> {
    /// Assembles and factors the KKT matrix, corrects its inertia, probes μ in the adaptive
    /// strategy's free mode, and solves for the Newton step.
    pub(super) fn search_direction(&mut self, err: &Errors) -> Result<Step, Status> {
        let (n, m) = (self.prob.n, self.prob.m);
        let mut tau = 0.99f64.max(1.0 - self.mu);
        self.hessian_values()?;
        let t = Instant::now();
        let (h, j) = (self.layout.hess, self.layout.jac);
        self.input[..h].copy_from_slice(&self.hess_vals);
        self.input[h..h + j].copy_from_slice(&self.jac_vals);
        self.kkt.set(&self.input);
        let sigma = self.sigma();
        let mut fact = self.factor_with_inertia_correction(&sigma);
        // No step (δ_w beyond 1e20): with constraints, IPOPT's fallback is the restoration
        // phase (through an empty line search; an active watchdog returns to its start
        // instead), without them the solve ends.
        if !fact.ok && m == 0 {
            self.linear_solver_time += t.elapsed().as_secs_f64();
            return Err(Status::StepComputationFailed);
        }
        if self.adaptive.free_mode && fact.ok {
            tau = self.probe_barrier(&fact, &sigma, err);
        }
        let grad_phi = self.barrier_gradient();
        let rhs = self.accurate_newton(&mut fact, &sigma, &grad_phi);
        self.linear_solver_time += t.elapsed().as_secs_f64();
        let nz = self.prob.nz();
        let (dz, dlam) = rhs.split_at(nz);
        let (mut dz, dlam) = (dz.to_vec(), dlam.to_vec());
        // Fixed variables do not move (their huge Σ makes the step ~1e-20; make it exact).
        for i in 0..nz {
            if self.prob.fixed[i] {
                dz[i] = 0.0;
            }
        }
        let (dvl, dvu) = bound_multiplier_step(&self.prob, &self.it, &dz, self.mu);
        let alpha_max = if fact.ok {
            fraction_to_boundary(&self.it.z, &dz, &self.prob.l, &self.prob.u, tau)
        } else {
            0.0
        };
        if self.options.verbose {
            self.trace.limit = step_limit(&self.prob, &self.it.z, &dz, tau, n);
        }
        let alpha_z = dual_fraction(&self.prob, &self.it, &dvl, &dvu, tau);
        Ok(Step {
            dz,
            dlam,
            dvl,
            dvu,
            alpha_max,
            alpha_z,
            tau,
            sigma,
            grad_phi,
            fact,
        })
    }

    /// The Hessian block's values: the problem's Hessian of the Lagrangian at the iterate, or
    /// ξ on the diagonal under L-BFGS.
    fn hessian_values(&mut self) -> Result<(), Status> {
        let n = self.prob.n;
        if let Some(lb) = &self.lbfgs {
            self.hess_vals.iter_mut().for_each(|v| *v = lb.xi);
            return Ok(());
        }
        let obj_factor = 1.0;
        let tc = Instant::now();
        let r = self.prob.nlp.hessian_values(
            &self.it.z[..n],
            obj_factor,
            &self.it.lambda,
            &mut self.hess_vals,
        );
        self.prob.callback_time += tc.elapsed().as_secs_f64();
        if let Err(e) = r {
            return Err(Status::CallbackFailed(e.0));
        }
        if !finite(&self.hess_vals) {
            return Err(Status::InvalidNumber("non-finite Hessian value".into()));
        }
        Ok(())
    }

    /// Σ = V_L / (z − l) + V_U / (u − z), a huge value on the fixed variables.
    fn sigma(&self) -> Vec<f64> {
        let (prob, it) = (&self.prob, &self.it);
        (0..prob.nz())
            .map(|i| {
                if prob.fixed[i] {
                    return FIX_SIGMA;
                }
                let mut s = 0.0;
                if prob.has_l[i] {
                    s += it.vl[i] / (it.z[i] - prob.l[i]);
                }
                if prob.has_u[i] {
                    s += it.vu[i] / (prob.u[i] - it.z[i]);
                }
                s
            })
            .collect()
    }

    /// ∇φ_μ = ∇f − μ / (z − l) + μ / (u − z) over z (the slacks' ∇f is 0).
    fn barrier_gradient(&self) -> Vec<f64> {
        let (prob, it, mu) = (&self.prob, &self.it, self.mu);
        (0..prob.nz())
            .map(|i| {
                let gi = if i < prob.n { it.p.grad[i] } else { 0.0 };
                let mut b = gi;
                if prob.has_l[i] {
                    b -= mu / (it.z[i] - prob.l[i]);
                }
                if prob.has_u[i] {
                    b += mu / (prob.u[i] - it.z[i]);
                }
                b
            })
            .collect()
    }

    /// IPOPT's Algorithm IC: the factorisation with δ_w = 0 and δ_c = 1e-9, and, if its
    /// inertia is wrong, the perturbation ladder from δ_w_last / 3 (or 1e-4).
    fn factor_with_inertia_correction(&mut self, sigma: &[f64]) -> Factorisation {
        let n = self.prob.n;
        let mut fact = Factorisation {
            ok: false,
            delta_w: 0.0,
            delta_c: 1e-9,
            low_rank: None,
        };
        fact.ok = factor_kkt(
            &mut self.kkt,
            self.lbfgs.as_mut(),
            sigma,
            0.0,
            fact.delta_c,
            n,
            &mut fact.low_rank,
        );
        if !fact.ok
            && let Some(dw) = perturb(
                &mut self.kkt,
                self.lbfgs.as_mut(),
                sigma,
                first_perturbation(self.delta_w_last),
                self.delta_w_last,
                fact.delta_c,
                n,
                &mut fact.low_rank,
            )
        {
            fact.ok = true;
            fact.delta_w = dw;
            self.delta_w_last = dw;
        }
        fact
    }

    /// The Newton step for the gradient `grad` of the (barrier) objective over z: the solution
    /// of K (dz, dλ) = −(grad + Jᵀλ; c), fixed variables not moving; refined to the KKT
    /// options' tolerance or to `coarse`. Also IPOPT's residual ratio of the refined solve.
    pub(super) fn newton(
        &mut self,
        fact: &Factorisation,
        sigma: &[f64],
        coarse: Option<f64>,
        grad: &[f64],
    ) -> (Vec<f64>, f64) {
        let (n, m, nz) = (self.prob.n, self.prob.m, self.prob.nz());
        let mut rhs = vec![0.0; nz + m];
        for i in 0..nz {
            rhs[i] = if self.prob.fixed[i] {
                0.0
            } else {
                -(grad[i] + self.jtl[i])
            };
        }
        for i in 0..m {
            rhs[nz + i] = -self.it.cz[i];
        }
        let ratio = solve_kkt(
            &mut self.kkt,
            self.lbfgs.as_ref(),
            fact.low_rank.as_ref(),
            sigma,
            fact.delta_w,
            n,
            &mut rhs,
            coarse,
        );
        (rhs, ratio)
    }

    /// The Newton step of the barrier problem, made accurate: a solve that stays inaccurate
    /// after the refinement (IPOPT's residual ratio above residual_ratio_singular, 1e-5) comes
    /// from a factorisation that is numerically singular for the pivot-free LDLᵀ, whatever its
    /// inertia. As IPOPT does for a singular matrix: regularise the constraint block
    /// (δ_c = 1e-8 μ^¼, IPOPT's jacobian_regularization_value and _exponent) and raise δ_w
    /// along the inertia correction's ladder until the solve is accurate (beyond 1e20: no
    /// step, all zeros).
    fn accurate_newton(
        &mut self,
        fact: &mut Factorisation,
        sigma: &[f64],
        grad_phi: &[f64],
    ) -> Vec<f64> {
        let (n, m, nz) = (self.prob.n, self.prob.m, self.prob.nz());
        let (mut rhs, mut ratio) = if fact.ok {
            self.newton(fact, sigma, None, grad_phi)
        } else {
            (vec![0.0; nz + m], 0.0)
        };
        while fact.ok && ratio > 1e-5 {
            fact.delta_c = fact.delta_c.max(1e-8 * self.mu.powf(0.25));
            let start = if fact.delta_w == 0.0 {
                first_perturbation(self.delta_w_last)
            } else {
                fact.delta_w * perturbation_growth(self.delta_w_last, fact.delta_w)
            };
            let found = perturb(
                &mut self.kkt,
                self.lbfgs.as_mut(),
                sigma,
                start,
                self.delta_w_last,
                fact.delta_c,
                n,
                &mut fact.low_rank,
            );
            fact.ok = found.is_some();
            if let Some(dw) = found {
                fact.delta_w = dw;
                self.delta_w_last = dw;
                (rhs, ratio) = self.newton(fact, sigma, None, grad_phi);
            } else {
                rhs.iter_mut().for_each(|v| *v = 0.0);
            }
        }
        rhs
    }
}

/// The bound multipliers' step for the primal step `d`:
/// dv_L = μ / (z − l) − v_L − v_L / (z − l) · d, dv_U = μ / (u − z) − v_U + v_U / (u − z) · d
/// (0 where there is no bound).
pub(super) fn bound_multiplier_step(
    prob: &Problem,
    it: &Iterate,
    d: &[f64],
    mu: f64,
) -> (Vec<f64>, Vec<f64>) {
    let nz = prob.nz();
    let dvl = (0..nz)
        .map(|i| {
            if prob.has_l[i] {
                let g = it.z[i] - prob.l[i];
                mu / g - it.vl[i] - it.vl[i] / g * d[i]
            } else {
                0.0
            }
        })
        .collect();
    let dvu = (0..nz)
        .map(|i| {
            if prob.has_u[i] {
                let g = prob.u[i] - it.z[i];
                mu / g - it.vu[i] + it.vu[i] / g * d[i]
            } else {
                0.0
            }
        })
        .collect();
    (dvl, dvu)
}

/// IPOPT's safeguard (kappa_sigma 1e10): each bound multiplier kept within a factor 1e10 of
/// μ / gap, so that the primal-dual Σ stays close to the primal one μ / gap².
pub(super) fn safeguard_bound_multipliers(prob: &Problem, it: &mut Iterate, mu: f64) {
    for i in 0..prob.nz() {
        if prob.has_l[i] {
            let d = it.z[i] - prob.l[i];
            it.vl[i] = it.vl[i].clamp(mu / (1e10 * d), 1e10 * mu / d);
        }
        if prob.has_u[i] {
            let d = prob.u[i] - it.z[i];
            it.vu[i] = it.vu[i].clamp(mu / (1e10 * d), 1e10 * mu / d);
        }
    }
}

/// The largest α ≤ 1 with v + α dv ≥ (1 − τ) v for the bound multipliers.
pub(super) fn dual_fraction(
    prob: &Problem,
    it: &Iterate,
    dvl: &[f64],
    dvu: &[f64],
    tau: f64,
) -> f64 {
    let mut alpha_z = 1.0f64;
    for i in 0..prob.nz() {
        if prob.has_l[i] && dvl[i] < 0.0 {
            alpha_z = alpha_z.min(-tau * it.vl[i] / dvl[i]);
        }
        if prob.has_u[i] && dvu[i] < 0.0 {
            alpha_z = alpha_z.min(-tau * it.vu[i] / dvu[i]);
        }
    }
    alpha_z
}

/// The fraction-to-the-boundary rule: the largest α ≤ 1 with x + α d at least a fraction
/// 1 − τ of its gap inside [lo, hi].
pub(super) fn fraction_to_boundary(x: &[f64], d: &[f64], lo: &[f64], hi: &[f64], tau: f64) -> f64 {
    let mut a = 1.0f64;
    for i in 0..x.len() {
        if lo[i] > -INF && d[i] < 0.0 {
            a = a.min(-tau * (x[i] - lo[i]) / d[i]);
        }
        if hi[i] < INF && d[i] > 0.0 {
            a = a.min(tau * (hi[i] - x[i]) / d[i]);
        }
    }
    a
}

/// Which entry limits the primal step, for the verbose log.
fn step_limit(prob: &Problem, z: &[f64], dz: &[f64], tau: f64, n: usize) -> String {
    let mut lim = String::new();
    let mut a = 1.0f64;
    for i in 0..prob.nz() {
        let ai = if prob.l[i] > -INF && dz[i] < 0.0 {
            -tau * (z[i] - prob.l[i]) / dz[i]
        } else if prob.u[i] < INF && dz[i] > 0.0 {
            tau * (prob.u[i] - z[i]) / dz[i]
        } else {
            1.0
        };
        if ai < a {
            a = ai;
            lim = format!(
                "{}{} d {:.1e} gap {:.1e}",
                if i < n { "x" } else { "s" },
                if i < n { i } else { i - n },
                dz[i],
                (z[i] - prob.l[i]).min(prob.u[i] - z[i])
            );
        }
    }
    lim
}

/// The first δ_w of IPOPT's perturbation for wrong inertia: 1e-4, or δ_w_last / 3.
fn first_perturbation(delta_w_last: f64) -> f64 {
    if delta_w_last == 0.0 {
        1e-4
    } else {
        (delta_w_last / 3.0).max(1e-20)
    }
}

/// IPOPT's growth of δ_w: ×100 the first time (or while far above δ_w_last), ×8 after.
fn perturbation_growth(delta_w_last: f64, delta_w: f64) -> f64 {
    if delta_w_last == 0.0 || 1e5 * delta_w_last < delta_w {
        100.0
    } else {
        8.0
    }
}

/// IPOPT's perturbation ladder from δ_w = `start`, growing by [`perturbation_growth`], never
/// beyond its max_hessian_perturbation 1e20: the first δ_w whose factorisation has the right
/// inertia, or None.
#[allow(clippy::too_many_arguments)]
fn perturb(
    kkt: &mut Kkt,
    mut lbfgs: Option<&mut Lbfgs>,
    sigma: &[f64],
    start: f64,
    delta_w_last: f64,
    delta_c: f64,
    n: usize,
    low_rank: &mut Option<LowRank>,
) -> Option<f64> {
    let mut trial = start;
    while trial <= 1e20 {
        if factor_kkt(
            kkt,
            lbfgs.as_deref_mut(),
            sigma,
            trial,
            delta_c,
            n,
            low_rank,
        ) {
            return Some(trial);
        }
        trial *= perturbation_growth(delta_w_last, trial);
    }
    None
}

/// Factors the KKT matrix with Hessian regularisation δ_w and, under L-BFGS, forms the
/// low-rank correction into `low_rank`; true if the whole matrix (with B) has the inertia
/// (n_z, m, 0) that the step needs.
fn factor_kkt(
    kkt: &mut Kkt,
    lbfgs: Option<&mut Lbfgs>,
    sigma: &[f64],
    delta_w: f64,
    delta_c: f64,
    n: usize,
    low_rank: &mut Option<LowRank>,
) -> bool {
    *low_rank = None;
    let nz = kkt.n_z;
    let Some(pos) = kkt.factor(sigma, delta_w, delta_c) else {
        return false;
    };
    let Some(lb) = lbfgs else {
        return pos == nz;
    };
    if lb.pairs() == 0 {
        return pos == nz;
    }
    let cols = lb.v.ncols();
    let dim = nz + kkt.m;
    let mut z = DMatrix::zeros(dim, cols);
    let mut col = vec![0.0; dim];
    for j in 0..cols {
        col.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            col[i] = lb.v[(i, j)];
        }
        kkt.solve(sigma, delta_w, &mut col);
        if !finite(&col) {
            return false;
        }
        z.column_mut(j).copy_from_slice(&col);
    }
    let mut cap = lb.v.tr_mul(&z.rows(0, n)) - &lb.m;
    cap = (&cap + cap.transpose()) * 0.5;
    let eig = cap.clone().symmetric_eigen();
    let scale = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let singular = !(scale.is_finite() && scale > 0.0)
        || eig.eigenvalues.iter().any(|l| l.abs() <= 1e-13 * scale);
    let cap_inv = if singular { None } else { cap.try_inverse() };
    let Some(cap_inv) = cap_inv else {
        // The correction cannot be applied reliably: drop the memory, W = ξ I.
        lb.reset();
        return pos == nz;
    };
    let negative = eig.eigenvalues.iter().filter(|l| **l < 0.0).count();
    // Sylvester's law on [K₀ U; Uᵀ M]: In(K₀) + In(−Cap) = In(M) + In(K).
    let positive = (pos + negative).checked_sub(lb.m_positive);
    *low_rank = Some(LowRank { z, cap_inv });
    positive == Some(nz)
}

/// Solves K d = rhs in place: the sparse factorisation (refined to the KKT options'
/// tolerance, or to `coarse` of the right-hand side where given) and, under L-BFGS, the
/// Sherman–Morrison–Woodbury correction.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve_kkt(
    kkt: &mut Kkt,
    lbfgs: Option<&Lbfgs>,
    low_rank: Option<&LowRank>,
    sigma: &[f64],
    delta_w: f64,
    n: usize,
    rhs: &mut [f64],
    coarse: Option<f64>,
) -> f64 {
    let ratio = match coarse {
        Some(tol) => kkt.solve_to(sigma, delta_w, rhs, tol),
        None => kkt.solve(sigma, delta_w, rhs),
    };
    if let (Some(lb), Some(lr)) = (lbfgs, low_rank) {
        let vt_y = lb.v.tr_mul(&DVector::from_column_slice(&rhs[..n]));
        let w = &lr.z * (&lr.cap_inv * vt_y);
        for i in 0..rhs.len() {
            rhs[i] -= w[i];
        }
    }
    ratio
}
