//! Gait schedules: which leg is in swing or stance at time t, as data (period, swing
//! duration, per-leg phase offsets).

use serde::{Deserialize, Serialize};

use crate::CtrlError;
use argos_kin::NUM_LEGS;

/// Where one leg is in its cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegPhase {
    /// In the air; `s` ∈ [0, 1) is the fraction of the swing done, `elapsed` \[s\] since lift-off.
    Swing {
        /// Fraction of the swing.
        s: f64,
        /// Time since lift-off \[s\].
        elapsed: f64,
    },
    /// On the ground; `s` ∈ [0, 1) is the fraction of the stance done.
    Stance {
        /// Fraction of the stance.
        s: f64,
        /// Time since touch-down \[s\].
        elapsed: f64,
    },
}

impl LegPhase {
    /// True in swing.
    pub fn is_swing(&self) -> bool {
        matches!(self, LegPhase::Swing { .. })
    }
}

/// A periodic gait: every leg swings for `swing_duration` once per `period`, starting at
/// `offset[leg] · period` into the cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitSchedule {
    /// Stride period T \[s\].
    pub period: f64,
    /// Swing duration T_sw \[s\], 0 < T_sw < T.
    pub swing_duration: f64,
    /// Phase offset of each leg's lift-off in the cycle, fractions of T in [0, 1).
    pub offsets: [f64; NUM_LEGS],
}

impl GaitSchedule {
    /// The trot of Fig. 4-1: diagonal pairs alternate, each in swing for half the period.
    /// FL and RR lift off at t = 0 (Appendix F's C0 = [0, 1, 1, 0]).
    pub fn trot(period: f64) -> Result<GaitSchedule, CtrlError> {
        let g = GaitSchedule {
            period,
            swing_duration: 0.5 * period,
            offsets: [0.0, 0.5, 0.5, 0.0],
        };
        g.validate()?;
        Ok(g)
    }

    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), CtrlError> {
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(CtrlError::Parameter(format!(
                "gait period must be positive, got {}",
                self.period
            )));
        }
        if !(self.swing_duration > 0.0 && self.swing_duration < self.period) {
            return Err(CtrlError::Parameter(format!(
                "swing duration {} must lie in (0, period = {})",
                self.swing_duration, self.period
            )));
        }
        if self.offsets.iter().any(|o| !(0.0..1.0).contains(o)) {
            return Err(CtrlError::Parameter(
                "gait offsets must lie in [0, 1)".into(),
            ));
        }
        Ok(())
    }

    /// Stance duration T − T_sw \[s\].
    pub fn stance_duration(&self) -> f64 {
        self.period - self.swing_duration
    }

    /// The phase of `leg` (index 0..4) at time `t` ≥ 0.
    pub fn phase(&self, leg: usize, t: f64) -> LegPhase {
        let tau = (t / self.period - self.offsets[leg]).rem_euclid(1.0) * self.period;
        if tau < self.swing_duration {
            LegPhase::Swing {
                s: tau / self.swing_duration,
                elapsed: tau,
            }
        } else {
            let e = tau - self.swing_duration;
            LegPhase::Stance {
                s: e / self.stance_duration(),
                elapsed: e,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trot_alternates_diagonal_pairs() {
        let g = GaitSchedule::trot(0.75).unwrap();
        for k in 0..100 {
            let t = k as f64 * 0.0137;
            let p: Vec<bool> = (0..4).map(|i| g.phase(i, t).is_swing()).collect();
            assert_eq!(p[0], p[3]);
            assert_eq!(p[1], p[2]);
            assert_ne!(p[0], p[1]);
        }
        assert!(g.phase(0, 0.0).is_swing());
        assert!(matches!(g.phase(0, 0.375 + 1e-9), LegPhase::Stance { .. }));
        assert!(GaitSchedule::trot(-1.0).is_err());
    }
}
