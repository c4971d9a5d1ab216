//! The barrier parameter μ: the monotone Fiacco–McCormick update (IPOPT's
//! `mu_strategy monotone`), and the adaptive strategy (`mu_strategy adaptive`: Mehrotra's
//! probing oracle in a free mode, globalised by the decrease of the primal-dual KKT error, with
//! a monotone phase where it stalls; Nocedal, Wächter & Waltz 2009).

use super::Ipm;
use super::optimality::Errors;
use super::options::PROBE_REFINEMENT_TOL;
use super::step::Factorisation;

/// The adaptive strategy's state.
pub(super) struct Adaptive {
    /// Whether μ is set by the probing oracle (free mode); false in a monotone phase and
    /// always for the monotone strategy.
    pub free_mode: bool,
    /// The KKT errors of the last (at most 4) iterates accepted in free mode.
    refs: Vec<f64>,
    /// μ's floor: the monotone update's (IPOPT's adaptive default is 1e-11: on the trot that
    /// took 22 iterations against 20).
    mu_min: f64,
    /// μ's ceiling, set at the first iterate (IPOPT adaptive_mu_max_fact).
    mu_max: f64,
}

impl Adaptive {
    /// The state of a solve with tolerance `tol`, in free mode if `on`.
    pub fn new(on: bool, tol: f64) -> Self {
        Adaptive {
            free_mode: on,
            refs: Vec::new(),
            mu_min: tol / 10.0,
            mu_max: f64::INFINITY,
        }
    }
}

impl Ipm<'_> {
    /// Updates μ for this iteration: the adaptive strategy's switch between free mode and a
    /// monotone phase, then (outside free mode) the monotone update, which lowers μ while the
    /// barrier problem is solved to 10 μ, as often as that holds.
    pub(super) fn update_barrier(&mut self, err: &Errors) {
        if self.options.barrier == super::Barrier::Adaptive && self.prob.n_bounds > 0 {
            self.adaptive_globalisation();
        }
        if !self.adaptive.free_mode {
            let tol = self.options.tol;
            loop {
                let err_mu = self.barrier_error(err, self.mu);
                if err_mu > 10.0 * self.mu || self.mu <= tol / 10.0 {
                    break;
                }
                self.mu = (tol / 10.0).max((0.2 * self.mu).min(self.mu.powf(1.5)));
                self.filter.reset();
            }
        }
    }

    /// The adaptive strategy's globalisation: the primal-dual KKT error (squared 2-norms over
    /// the dimensions, IPOPT's quality_function_pd_system) must fall by 1e-4 against one of
    /// the last 4 free-mode iterates; where it does not, a monotone phase starts from 0.8 × the
    /// average complementarity.
    fn adaptive_globalisation(&mut self) {
        let (prob, it) = (&self.prob, &self.it);
        let (m, nz, n_bounds) = (prob.m, prob.nz(), prob.n_bounds);
        let (mut c2, mut csum) = (0.0, 0.0);
        for i in 0..nz {
            if prob.has_l[i] {
                let v = (it.z[i] - prob.l[i]) * it.vl[i];
                c2 += v * v;
                csum += v;
            }
            if prob.has_u[i] {
                let v = (prob.u[i] - it.z[i]) * it.vu[i];
                c2 += v * v;
                csum += v;
            }
        }
        let n_free = (0..nz).filter(|&i| !prob.fixed[i]).count().max(1);
        let d2: f64 = (0..nz)
            .filter(|&i| !prob.fixed[i])
            .map(|i| self.grad_l[i] * self.grad_l[i])
            .sum();
        let p2: f64 = it.cz.iter().map(|v| v * v).sum();
        let e = d2 / n_free as f64 + p2 / m.max(1) as f64 + c2 / n_bounds as f64;
        let avg_compl = csum / n_bounds as f64;
        let a = &mut self.adaptive;
        if a.mu_max.is_infinite() {
            // IPOPT adaptive_mu_max_fact: 1e3 × the first average complementarity.
            a.mu_max = 1e3 * avg_compl.max(self.options.tol);
        }
        let progress = a.refs.len() < 4 || a.refs.iter().any(|r| e <= 0.9999 * r);
        if a.free_mode && !progress {
            a.free_mode = false;
            self.mu = (0.8 * avg_compl).clamp(a.mu_min, a.mu_max);
            self.filter.reset();
        } else if !a.free_mode && progress {
            a.free_mode = true;
        }
        if a.free_mode {
            a.refs.push(e);
            if a.refs.len() > 4 {
                a.refs.remove(0);
            }
        }
    }

    /// Mehrotra's probing oracle: the affine-scaling step (μ = 0) with this iteration's
    /// factorisation sets μ = σ · (average complementarity), σ = (complementarity after the
    /// step / before)³ at most IPOPT's sigma_max (100). The probe only sets σ, so its solve is
    /// refined to [`PROBE_REFINEMENT_TOL`], not to the step's tolerance. Returns the
    /// fraction-to-the-boundary τ of free mode, max(0.99, 1 − E₀).
    pub(super) fn probe_barrier(
        &mut self,
        fact: &Factorisation,
        sigma: &[f64],
        err: &Errors,
    ) -> f64 {
        let (n, nz) = (self.prob.n, self.prob.nz());
        let grad: Vec<f64> = (0..nz)
            .map(|i| if i < n { self.it.p.grad[i] } else { 0.0 })
            .collect();
        let (rhs, _) = self.newton(fact, sigma, Some(PROBE_REFINEMENT_TOL), &grad);
        let (prob, it) = (&self.prob, &self.it);
        let (mut a_p, mut a_d) = (1.0f64, 1.0f64);
        let (mut csum, mut dl, mut du) = (0.0, vec![0.0; nz], vec![0.0; nz]);
        for i in 0..nz {
            let d = if prob.fixed[i] { 0.0 } else { rhs[i] };
            if prob.has_l[i] {
                let g = it.z[i] - prob.l[i];
                csum += g * it.vl[i];
                dl[i] = -it.vl[i] - it.vl[i] / g * d;
                if d < 0.0 {
                    a_p = a_p.min(-g / d);
                }
                if dl[i] < 0.0 {
                    a_d = a_d.min(-it.vl[i] / dl[i]);
                }
            }
            if prob.has_u[i] {
                let g = prob.u[i] - it.z[i];
                csum += g * it.vu[i];
                du[i] = -it.vu[i] + it.vu[i] / g * d;
                if d > 0.0 {
                    a_p = a_p.min(g / d);
                }
                if du[i] < 0.0 {
                    a_d = a_d.min(-it.vu[i] / du[i]);
                }
            }
        }
        let mut caff = 0.0;
        for i in 0..nz {
            let d = if prob.fixed[i] { 0.0 } else { rhs[i] };
            if prob.has_l[i] {
                caff += (it.z[i] + a_p * d - prob.l[i]) * (it.vl[i] + a_d * dl[i]);
            }
            if prob.has_u[i] {
                caff += (prob.u[i] - it.z[i] - a_p * d) * (it.vu[i] + a_d * du[i]);
            }
        }
        let sigma_c = (caff / csum).powi(3).min(100.0);
        let a = &self.adaptive;
        self.mu = (sigma_c * csum / prob.n_bounds as f64).clamp(a.mu_min, a.mu_max);
        self.filter.reset();
        0.99f64.max(1.0 - err.err0)
    }
}
