//! Contact schedules: per leg, the sequence of stance and swing phases in whole collocation
//! segments (thesis 4.4.7, Fig. 4-34). The gait is data: any sequence and any durations.

use serde::{Deserialize, Serialize};

use super::TrotError;

/// Number of legs (FL, FR, RL, RR).
pub const LEGS: usize = 4;

/// Leg names in the order of argos (Appendix F's FL, FR, RL, RR).
pub const LEG_NAMES: [&str; LEGS] = ["FL", "FR", "RL", "RR"];

/// One phase of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Phase {
    /// Foot on the ground (stance) or in the air (swing).
    pub contact: bool,
    /// Duration in segments (≥ 1).
    pub segments: usize,
}

/// Per leg the phases over the horizon, and the segment duration h.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactSchedule {
    /// Segment duration h \[s\] (the collocation points are h/2 apart).
    pub h: f64,
    /// The phases of each leg, in time order; every leg's phases add up to the same number of
    /// segments N.
    pub legs: [Vec<Phase>; LEGS],
}

/// A phase of the whole robot: a maximal run of segments [first, end) over which no leg
/// changes between stance and swing (the unit whose duration
/// [`PhaseDurationBounds`](super::PhaseDurationBounds) frees).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct GaitPhase {
    /// Which legs are in stance.
    pub contact: [bool; LEGS],
    /// First segment.
    pub first: usize,
    /// One past the last segment.
    pub end: usize,
}

impl GaitPhase {
    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.end - self.first
    }
}

/// A phase located on the segment grid: segments [first, end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseSpan {
    /// Stance or swing.
    pub contact: bool,
    /// First segment.
    pub first: usize,
    /// One past the last segment.
    pub end: usize,
}

impl ContactSchedule {
    /// The trot of Appendix F (Fig. 4-34): `steps` gait cycles of `2 swing + 2 double` segments;
    /// the legs with `c0 = false` (FL and RR in Appendix F's C0 = [0, 1, 1, 0]) swing first,
    /// after `double` segments of four-leg stance; the other pair swings after the next
    /// `double` segments. Appendix F: swing 2, double 1, so ΔT_sw = 2h and ΔT_st = 4h
    /// ((4-83)–(4-84)), a cycle of 6h.
    pub fn trot(steps: usize, h: f64, swing: usize, double: usize) -> ContactSchedule {
        let c0 = [false, true, true, false];
        let cycle = 2 * swing + 2 * double;
        let n = steps * cycle;
        let legs = c0.map(|first_in_stance| {
            let start = if first_in_stance {
                2 * double + swing
            } else {
                double
            };
            let mut phases = Vec::new();
            let mut t = 0;
            for c in 0..steps {
                let s = c * cycle + start;
                if s > t {
                    phases.push(Phase {
                        contact: true,
                        segments: s - t,
                    });
                }
                phases.push(Phase {
                    contact: false,
                    segments: swing,
                });
                t = s + swing;
            }
            if n > t {
                phases.push(Phase {
                    contact: true,
                    segments: n - t,
                });
            }
            phases
        });
        ContactSchedule { h, legs }
    }

    /// The number of segments N.
    pub fn segments(&self) -> usize {
        self.legs[0].iter().map(|p| p.segments).sum()
    }

    /// The horizon T = N h \[s\].
    pub fn duration(&self) -> f64 {
        self.segments() as f64 * self.h
    }

    /// Checks that h is positive and finite, that every phase lasts at least one segment, that
    /// phases alternate and that all legs span the same horizon.
    pub fn validate(&self) -> Result<(), TrotError> {
        if !(self.h.is_finite() && self.h > 0.0) {
            return Err(TrotError::InvalidSetup(format!(
                "segment duration h must be positive, got {}",
                self.h
            )));
        }
        let n = self.segments();
        if n == 0 {
            return Err(TrotError::InvalidSetup(
                "the schedule has no segments".into(),
            ));
        }
        for (leg, phases) in self.legs.iter().enumerate() {
            if phases.iter().any(|p| p.segments == 0) {
                return Err(TrotError::InvalidSetup(format!(
                    "leg {}: a phase of zero segments",
                    LEG_NAMES[leg]
                )));
            }
            if phases.windows(2).any(|w| w[0].contact == w[1].contact) {
                return Err(TrotError::InvalidSetup(format!(
                    "leg {}: two consecutive phases of the same kind (merge them)",
                    LEG_NAMES[leg]
                )));
            }
            let total: usize = phases.iter().map(|p| p.segments).sum();
            if total != n {
                return Err(TrotError::InvalidSetup(format!(
                    "leg {} spans {total} segments, leg FL {n}",
                    LEG_NAMES[leg]
                )));
            }
        }
        Ok(())
    }

    /// The phases of `leg` located on the segment grid.
    pub fn spans(&self, leg: usize) -> Vec<PhaseSpan> {
        let mut t = 0;
        self.legs[leg]
            .iter()
            .map(|p| {
                let s = PhaseSpan {
                    contact: p.contact,
                    first: t,
                    end: t + p.segments,
                };
                t += p.segments;
                s
            })
            .collect()
    }

    /// Which legs are in stance during segment `k`.
    pub fn segment_contact(&self, k: usize) -> [bool; LEGS] {
        std::array::from_fn(|leg| {
            self.spans(leg)
                .iter()
                .any(|p| p.contact && p.first <= k && k < p.end)
        })
    }

    /// The phases of the whole robot: maximal runs of segments with the same stance legs (for
    /// Appendix F's trot: one segment of four-leg stance, two of diagonal stance, …).
    pub fn phases(&self) -> Vec<GaitPhase> {
        let mut out: Vec<GaitPhase> = Vec::new();
        for k in 0..self.segments() {
            let contact = self.segment_contact(k);
            match out.last_mut() {
                Some(last) if last.contact == contact => last.end = k + 1,
                _ => out.push(GaitPhase {
                    contact,
                    first: k,
                    end: k + 1,
                }),
            }
        }
        out
    }

    /// Whether `leg` is in stance at time `t` (a touch-down or lift-off instant counts as
    /// stance).
    pub fn in_contact(&self, leg: usize, t: f64) -> bool {
        let s = t / self.h;
        self.spans(leg)
            .iter()
            .find(|p| s >= p.first as f64 - 1e-9 && s <= p.end as f64 + 1e-9 && p.contact)
            .is_some()
    }
}
