//! The filter line search's acceptance rules (Wächter & Biegler 2006, section 2.3, as in
//! IPOPT's FilterLSAcceptor): the filter of (θ, φ) pairs with IPOPT's reset heuristic, the
//! switching condition, the Armijo rule, the sufficient-decrease tests and the smallest step
//! length. The SQP ([`crate::sqp`]) shares the filter, the constants and the switching rule.

/// The line search's constants (IPOPT's defaults): s_φ, s_θ, δ, η_φ, γ_θ, γ_φ.
pub(crate) const S_PHI: f64 = 2.3;
pub(crate) const S_THETA: f64 = 1.1;
pub(crate) const DELTA: f64 = 1.0;
pub(crate) const ETA_PHI: f64 = 1e-8;
pub(crate) const GAMMA_THETA: f64 = 1e-5;
pub(crate) const GAMMA_PHI: f64 = 1e-8;

/// The filter of the line search, (θ, φ) pairs, with IPOPT's filter-reset heuristic: after 5
/// successive iterations whose last rejected trial was rejected by the filter alone, the filter
/// is emptied, at most 5 times per solve (IPOPT's `filter_reset_trigger`, `max_filter_resets`).
#[derive(Default)]
pub(crate) struct Filter {
    pub entries: Vec<(f64, f64)>,
    pub last_rejected_by_filter: bool,
    successive: usize,
    resets: usize,
}

impl Filter {
    /// Whether (θ, φ) is not dominated by an entry.
    pub fn acceptable(&self, th: f64, ph: f64) -> bool {
        !self.entries.iter().any(|&(ft, fp)| th >= ft && ph >= fp)
    }

    /// Adds the entry of an iterate with infeasibility θ and merit φ, moved by the margins:
    /// ((1 − γ_θ) θ, φ − γ_φ θ).
    pub fn augment(&mut self, theta: f64, phi: f64) {
        self.entries
            .push(((1.0 - GAMMA_THETA) * theta, phi - GAMMA_PHI * theta));
    }

    /// A trial point was accepted: the reset heuristic.
    pub fn accepted(&mut self) {
        if self.resets < 5 {
            if self.last_rejected_by_filter {
                self.successive += 1;
                if self.successive >= 5 {
                    self.reset();
                    self.resets += 1;
                }
            } else {
                self.successive = 0;
            }
        }
        self.last_rejected_by_filter = false;
    }

    /// Empties the filter (a new barrier problem, or after the restoration phase).
    pub fn reset(&mut self) {
        self.entries.clear();
        self.last_rejected_by_filter = false;
        self.successive = 0;
    }
}

/// The switching condition: the step α promises a decrease of the merit function (its
/// directional derivative `dphi` < 0) that dominates the infeasibility θ.
pub(crate) fn switching(alpha: f64, theta: f64, dphi: f64) -> bool {
    dphi < 0.0 && alpha * (-dphi).powf(S_PHI) > DELTA * theta.powf(S_THETA)
}

/// The smallest step length before the line search gives up (IPOPT's alpha_min_frac 0.05
/// times the smallest step that can still satisfy a test).
pub(crate) fn alpha_min(theta: f64, dphi: f64, theta_min: f64) -> f64 {
    let mut a: f64 = GAMMA_THETA;
    if dphi < 0.0 {
        a = a.min(GAMMA_PHI * theta / -dphi);
        if theta <= theta_min {
            a = a.min(DELTA * theta.powf(S_THETA) / (-dphi).powf(S_PHI));
        }
    }
    0.05 * a
}

/// IPOPT's Compare_le: a ≤ b up to 10 ε |base|.
fn le(a: f64, b: f64, base: f64) -> bool {
    a - b <= 10.0 * f64::EPSILON * base.abs()
}

/// The reference of one line search: the iterate's θ = ‖c‖₁, φ_μ and its directional
/// derivative along the step (or the watchdog's start's), and the θ thresholds of the solve.
#[derive(Clone, Copy)]
pub(super) struct Reference {
    pub theta: f64,
    pub phi: f64,
    pub dphi: f64,
    pub theta_min: f64,
    pub theta_max: f64,
}

impl Reference {
    /// The smallest step length of this line search.
    pub fn alpha_min(&self) -> f64 {
        alpha_min(self.theta, self.dphi, self.theta_min)
    }

    fn switching(&self, a: f64) -> bool {
        switching(a, self.theta, self.dphi)
    }

    fn armijo(&self, ph: f64, a: f64) -> bool {
        le(ph - self.phi, ETA_PHI * a * self.dphi, self.phi)
    }

    /// Some(augment the filter) if the trial point (θ, φ), tested with the step a, is
    /// accepted (IPOPT's FilterLSAcceptor): the Armijo condition where θ ≤ θ_min and the
    /// switching condition holds, else a sufficient decrease of θ or φ (and no increase of φ
    /// by more than 10^5 of its magnitude, IPOPT's obj_max_inc); then acceptable to the
    /// filter. The filter is augmented unless the step is of f-type (switching condition and
    /// Armijo at the point), whatever θ_min.
    pub fn decide(&self, th: f64, ph: f64, a: f64, filter: &mut Filter) -> Option<bool> {
        let (theta, phi) = (self.theta, self.phi);
        if th > self.theta_max {
            return None;
        }
        let current = if theta <= self.theta_min && self.switching(a) {
            self.armijo(ph, a)
        } else {
            let base = if phi.abs() > 10.0 {
                phi.abs().log10()
            } else {
                1.0
            };
            let too_fast = ph > phi && (ph - phi).log10() > 5.0 + base;
            !too_fast
                && (le(th, (1.0 - GAMMA_THETA) * theta, theta)
                    || le(ph - phi, -GAMMA_PHI * theta, phi))
        };
        if !current {
            filter.last_rejected_by_filter = false;
            return None;
        }
        if !filter.acceptable(th, ph) {
            filter.last_rejected_by_filter = true;
            return None;
        }
        filter.accepted();
        Some(!(self.switching(a) && self.armijo(ph, a)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_filter_rejects_dominated_points_and_resets() {
        let mut f = Filter::default();
        f.augment(1.0, 2.0);
        let (t, p) = f.entries[0];
        assert_eq!(t, 1.0 - GAMMA_THETA);
        assert_eq!(p, 2.0 - GAMMA_PHI);
        assert!(!f.acceptable(1.0, 3.0));
        assert!(f.acceptable(0.5, 3.0));
        assert!(f.acceptable(1.0, 1.0));
        f.reset();
        assert!(f.acceptable(1.0, 3.0));
    }

    #[test]
    fn an_f_type_step_does_not_augment_and_an_h_type_step_does() {
        let mut f = Filter::default();
        // θ = 0 below θ_min, φ decreasing along the step: the switching condition holds and
        // an Armijo decrease is an f-type step.
        let r = Reference {
            theta: 0.0,
            phi: 1.0,
            dphi: -1.0,
            theta_min: 1e-4,
            theta_max: 1e4,
        };
        assert_eq!(r.decide(0.0, 0.5, 1.0, &mut f), Some(false));
        // No Armijo decrease: rejected.
        assert_eq!(r.decide(0.0, 1.0, 1.0, &mut f), None);
        // Infeasible reference: a sufficient decrease of θ is an h-type step.
        let r = Reference { theta: 1.0, ..r };
        assert_eq!(r.decide(0.5, 1.0, 1.0, &mut f), Some(true));
        // Beyond θ_max: rejected.
        assert_eq!(r.decide(2e4, 0.0, 1.0, &mut f), None);
    }
}
