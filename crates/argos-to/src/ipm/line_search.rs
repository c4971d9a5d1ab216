//! The backtracking filter line search (Wächter & Biegler 2006, section 2.3) with up to four
//! second-order corrections, IPOPT's watchdog, and the update of the iterate by an accepted
//! trial point.

use crate::vector::norm1;

use super::filter::Reference;
use super::optimality::Errors;
use super::problem::Point;
use super::step::{
    Step, bound_multiplier_step, dual_fraction, fraction_to_boundary, safeguard_bound_multipliers,
};
use super::{Ipm, Iterate, IterationLog};

/// Where IPOPT's watchdog started: the iterate, its search direction and the reference values
/// of its line search, to return to if the full steps it lets through lead nowhere.
pub(super) struct Watchdog {
    it: Iterate,
    dz: Vec<f64>,
    dlam: Vec<f64>,
    dvl: Vec<f64>,
    dvu: Vec<f64>,
    alpha_z: f64,
    alpha_max: f64,
    reference: Reference,
    /// Full steps taken so far without the reference accepting one.
    trials: usize,
}

/// An accepted trial point.
pub(super) struct Trial {
    z: Vec<f64>,
    p: Point,
    /// Whether the filter is augmented by the iterate (an h-type step).
    augment: bool,
    /// The primal step length.
    alpha: f64,
    /// The second-order-correction direction, if the point is one.
    soc: Option<Vec<f64>>,
}

/// What one line search found.
pub(super) struct Search {
    /// The reference its acceptance tests used.
    pub reference: Reference,
    pub accepted: Option<Trial>,
    /// Trial points evaluated.
    pub trials: usize,
    /// Backtracking cuts of the accepted step (IPOPT's n_steps).
    cuts: usize,
    /// The watchdog's mark for the log ('w' a full step let through, 'W' its success).
    watchdog_mark: Option<char>,
}

impl Ipm<'_> {
    /// The line search along `step` from the iterate. An active watchdog first tries the full
    /// step against its own reference; if it returns to where it started, the iterate and
    /// `step` become the watchdog's and the search backtracks from half its step.
    pub(super) fn line_search(&mut self, step: &mut Step) -> Search {
        let nz = self.prob.nz();
        let theta = norm1(&self.it.cz);
        let phi = self.prob.barrier(&self.it.p, &self.it.z, self.mu);
        let dphi: f64 = (0..nz).map(|i| step.grad_phi[i] * step.dz[i]).sum();
        let own = Reference {
            theta,
            phi,
            dphi,
            theta_min: self.theta_min,
            theta_max: self.theta_max,
        };
        self.start_watchdog(step, own);
        // The reference values of the acceptance tests: the iterate's, or while the watchdog
        // is active (and after it returned) those of the iterate where it started.
        let reference = self.watchdog.as_ref().map_or(own, |w| w.reference);
        let mut search = Search {
            reference,
            accepted: None,
            trials: 0,
            cuts: 0,
            watchdog_mark: None,
        };
        let mut alpha = step.alpha_max;
        let mut first = true;
        if let Some(w) = self.watchdog.take()
            && self.watchdog_trial(w, step, &mut search)
        {
            alpha = 0.5 * step.alpha_max;
            first = false;
        }
        let alpha_min = reference.alpha_min();
        // In the soft restoration phase the step is the soft restoration step, no backtracking.
        while self.soft_resto.is_none()
            && search.accepted.is_none()
            && alpha >= alpha_min.min(step.alpha_max)
            && alpha > 1e-16
        {
            search.trials += 1;
            let zt: Vec<f64> = (0..nz).map(|i| self.it.z[i] + alpha * step.dz[i]).collect();
            if let Some((pt, th, ph)) = self.prob.trial(&zt, self.mu) {
                if let Some(augment) = reference.decide(th, ph, alpha, &mut self.filter) {
                    search.accepted = Some(Trial {
                        z: zt,
                        p: pt,
                        augment,
                        alpha,
                        soc: None,
                    });
                    break;
                }
                if first && th >= reference.theta {
                    search.accepted =
                        self.second_order_correction(step, &reference, &pt, &zt, alpha);
                    if search.accepted.is_some() {
                        break;
                    }
                }
            }
            first = false;
            alpha *= 0.5;
            search.cuts += 1;
        }
        search
    }

    /// The watchdog (IPOPT's BacktrackingLineSearch): a new μ ends it; after
    /// `watchdog_shortened_iter_trigger` successive shortened steps it starts here.
    fn start_watchdog(&mut self, step: &Step, reference: Reference) {
        if self.mu != self.watchdog_mu {
            self.watchdog = None;
            self.shortened = 0;
            self.watchdog_mu = self.mu;
        }
        let trigger = self.options.watchdog_shortened_iter_trigger;
        if self.watchdog.is_none()
            && self.soft_resto.is_none()
            && trigger > 0
            && self.shortened >= trigger
        {
            self.watchdog = Some(Watchdog {
                it: Iterate {
                    z: self.it.z.clone(),
                    p: self.it.p.clone(),
                    cz: self.it.cz.clone(),
                    lambda: self.it.lambda.clone(),
                    vl: self.it.vl.clone(),
                    vu: self.it.vu.clone(),
                },
                dz: step.dz.clone(),
                dlam: step.dlam.clone(),
                dvl: step.dvl.clone(),
                dvu: step.dvu.clone(),
                alpha_z: step.alpha_z,
                alpha_max: step.alpha_max,
                reference,
                trials: 0,
            });
        }
    }

    /// The active watchdog's one trial: the full step, tested against the watchdog's
    /// reference with its step α (IPOPT's watchdog_alpha_primal_test), no second-order
    /// correction. Accepted, or taken although not acceptable (at most
    /// `watchdog_trial_iter_max` times; the filter stays as it is), or the watchdog returns to
    /// where it started: then the iterate and `step` are the watchdog's and true is returned
    /// (backtrack from half its step, IPOPT's StopWatchDog and skip_first_trial_point).
    fn watchdog_trial(&mut self, mut w: Watchdog, step: &mut Step, search: &mut Search) -> bool {
        let nz = self.prob.nz();
        let alpha = step.alpha_max;
        search.trials += 1;
        let zt: Vec<f64> = (0..nz).map(|i| self.it.z[i] + alpha * step.dz[i]).collect();
        let ev = if step.fact.ok {
            self.prob.trial(&zt, self.mu)
        } else {
            None
        };
        let mut back = ev.is_none();
        let mut keep = false;
        if let Some((pt, th, ph)) = ev {
            let trial = |augment| Trial {
                z: zt,
                p: pt,
                augment,
                alpha,
                soc: None,
            };
            if let Some(augment) = w.reference.decide(th, ph, w.alpha_max, &mut self.filter) {
                search.accepted = Some(trial(augment));
                search.watchdog_mark = Some('W');
            } else {
                w.trials += 1;
                if w.trials > self.options.watchdog_trial_iter_max {
                    back = true;
                } else {
                    search.accepted = Some(trial(false));
                    search.watchdog_mark = Some('w');
                    keep = true;
                }
            }
        }
        if keep {
            self.watchdog = Some(w);
            return false;
        }
        if !back {
            return false;
        }
        let Watchdog {
            it,
            dz,
            dlam,
            dvl,
            dvu,
            alpha_z,
            alpha_max,
            ..
        } = w;
        self.it = it;
        (step.dz, step.dlam, step.dvl, step.dvu) = (dz, dlam, dvl, dvu);
        (step.alpha_z, step.alpha_max) = (alpha_z, alpha_max);
        self.shortened = 0;
        // The step is from the watchdog's start, not from this iterate.
        self.previous = None;
        true
    }

    /// Second-order corrections of the rejected full step to (zt, pt): c_soc = α c(z) +
    /// c(z + α d), up to 4 times, while each reduces θ by 1 %. IPOPT's SOC keeps the
    /// dual-infeasibility part of the right-hand side and replaces the constraint part by c_soc
    /// (Wächter & Biegler 2006, section 2.4).
    fn second_order_correction(
        &mut self,
        step: &Step,
        reference: &Reference,
        pt: &Point,
        zt: &[f64],
        alpha: f64,
    ) -> Option<Trial> {
        let (n, m, nz) = (self.prob.n, self.prob.m, self.prob.nz());
        let ct = self.prob.residual(pt, zt);
        let mut c_soc: Vec<f64> = (0..m).map(|i| alpha * self.it.cz[i] + ct[i]).collect();
        let mut theta_old = norm1(&ct);
        for _ in 0..4 {
            let mut r = vec![0.0; nz + m];
            for i in 0..nz {
                r[i] = if self.prob.fixed[i] {
                    0.0
                } else {
                    -(step.grad_phi[i] + self.jtl[i])
                };
            }
            for i in 0..m {
                r[nz + i] = -c_soc[i];
            }
            super::step::solve_kkt(
                &mut self.kkt,
                self.lbfgs.as_ref(),
                step.fact.low_rank.as_ref(),
                &step.sigma,
                step.fact.delta_w,
                n,
                &mut r,
                None,
            );
            for i in 0..nz {
                if self.prob.fixed[i] {
                    r[i] = 0.0;
                }
            }
            let alpha_soc =
                fraction_to_boundary(&self.it.z, &r[..nz], &self.prob.l, &self.prob.u, step.tau);
            let zs: Vec<f64> = (0..nz).map(|i| self.it.z[i] + alpha_soc * r[i]).collect();
            let (ps, ths, phs) = self.prob.trial(&zs, self.mu)?;
            if let Some(augment) = reference.decide(ths, phs, alpha, &mut self.filter) {
                return Some(Trial {
                    z: zs,
                    p: ps,
                    augment,
                    alpha: alpha_soc,
                    soc: Some(r),
                });
            }
            if ths > 0.99 * theta_old {
                return None;
            }
            let cs = self.prob.residual(&ps, &zs);
            for i in 0..m {
                c_soc[i] = alpha_soc * c_soc[i] + cs[i];
            }
            theta_old = ths;
        }
        None
    }

    /// Moves to the accepted trial point: the filter augmented for an h-type step, the
    /// multipliers along the step (after a second-order correction, along its direction, as in
    /// IPOPT), the bound multipliers kept within a factor 1e10 of μ / gap (IPOPT's kappa_sigma).
    pub(super) fn accept(&mut self, trial: Trial, search: &Search, step: &Step, err: &Errors) {
        let Trial {
            z: zt,
            p: pt,
            augment,
            alpha: a,
            soc,
        } = trial;
        if augment {
            self.filter
                .augment(search.reference.theta, search.reference.phi);
        }
        // IPOPT counts the successive iterations whose step was cut.
        self.shortened = if search.cuts == 0 {
            0
        } else {
            self.shortened + 1
        };
        self.trace.trials = search.trials;
        self.trace.mark = if let Some(mark) = search.watchdog_mark {
            mark
        } else if soc.is_some() {
            'S'
        } else if augment {
            'h'
        } else {
            'f'
        };
        let nz = self.prob.nz();
        let (soc_dlam, soc_dvl, soc_dvu, soc_alpha_z);
        let (dlam, dvl, dvu, alpha_z) = match &soc {
            None => (&step.dlam, &step.dvl, &step.dvu, step.alpha_z),
            Some(r) => {
                (soc_dvl, soc_dvu) = bound_multiplier_step(&self.prob, &self.it, &r[..nz], self.mu);
                soc_alpha_z = dual_fraction(&self.prob, &self.it, &soc_dvl, &soc_dvu, step.tau);
                soc_dlam = r[nz..].to_vec();
                (&soc_dlam, &soc_dvl, &soc_dvu, soc_alpha_z)
            }
        };
        let (prob, mu) = (&self.prob, self.mu);
        let it = &mut self.it;
        it.z = zt;
        it.p = pt;
        it.cz = prob.residual(&it.p, &it.z);
        for i in 0..prob.m {
            it.lambda[i] += a * dlam[i];
        }
        for i in 0..nz {
            if prob.has_l[i] {
                it.vl[i] += alpha_z * dvl[i];
            }
            if prob.has_u[i] {
                it.vu[i] += alpha_z * dvu[i];
            }
        }
        safeguard_bound_multipliers(prob, it, mu);
        if self.options.verbose {
            self.trace.limit = format!("st {:.0e} {}", self.kkt.static_shift(), self.trace.limit);
        }
        self.trace.alpha_primal = a;
        self.trace.alpha_dual = alpha_z;
        self.trace.delta_w = step.fact.delta_w;
        self.iter += 1;
        self.log.push(IterationLog::of(
            it.p.f,
            &it.cz,
            err.scaled_dual(),
            mu,
            a,
            step.fact.delta_w,
        ));
    }
}
