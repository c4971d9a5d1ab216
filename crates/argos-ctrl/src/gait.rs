//! Gait schedules: which leg is in swing or stance at time t, as data (period, swing
//! duration, per-leg phase offsets); the support polygon of the stance feet (in footprint or
//! counter-clockwise order) and the static stability margin of a point in it (the controllers'
//! [`support_margin`]).

use serde::{Deserialize, Serialize};

use crate::CtrlError;
use argos_kin::NUM_LEGS;
use nalgebra::Vector2;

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

/// The gaits by name: which legs swing together and for how much of the stride.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Gait {
    /// Diagonal pairs (FL+RR, FR+RL) alternate, half the stride in swing each.
    Trot,
    /// Lateral pairs (FL+RL, FR+RR) alternate, half the stride in swing each.
    Pace,
    /// Front and rear pairs alternate, half the stride in swing each.
    Bound,
    /// All four feet together: half the stride on the ground, half in flight.
    Pronk,
    /// The four-beat walk RL, FL, RR, FR, one foot in swing at a time (a quarter stride each):
    /// three feet always on the ground.
    Walk,
    /// No foot lifts.
    Stand,
}

impl Gait {
    /// Every gait.
    pub const ALL: [Gait; 6] = [
        Gait::Trot,
        Gait::Pace,
        Gait::Bound,
        Gait::Pronk,
        Gait::Walk,
        Gait::Stand,
    ];

    /// Its name (the serde and CLI name).
    pub fn name(self) -> &'static str {
        match self {
            Gait::Trot => "trot",
            Gait::Pace => "pace",
            Gait::Bound => "bound",
            Gait::Pronk => "pronk",
            Gait::Walk => "walk",
            Gait::Stand => "stand",
        }
    }

    /// The gait named `name`.
    pub fn from_name(name: &str) -> Result<Gait, CtrlError> {
        Gait::ALL
            .into_iter()
            .find(|g| g.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Gait::ALL.iter().map(|g| g.name()).collect();
                CtrlError::Parameter(format!(
                    "unknown gait `{name}` (expected one of {})",
                    names.join(", ")
                ))
            })
    }

    /// Each leg's lift-off in the stride, fractions of the period (FL, FR, RL, RR).
    pub fn offsets(self) -> [f64; NUM_LEGS] {
        match self {
            Gait::Trot => [0.0, 0.5, 0.5, 0.0],
            Gait::Pace => [0.0, 0.5, 0.0, 0.5],
            Gait::Bound => [0.0, 0.0, 0.5, 0.5],
            Gait::Pronk | Gait::Stand => [0.0; NUM_LEGS],
            Gait::Walk => [0.25, 0.75, 0.0, 0.5],
        }
    }

    /// The fraction of the stride a foot is in the air.
    pub fn swing_fraction(self) -> f64 {
        match self {
            Gait::Trot | Gait::Pace | Gait::Bound | Gait::Pronk => 0.5,
            Gait::Walk => 0.25,
            Gait::Stand => 0.0,
        }
    }

    /// The schedule of this gait with stride period `period` \[s\].
    pub fn schedule(self, period: f64) -> Result<GaitSchedule, CtrlError> {
        let g = GaitSchedule {
            period,
            swing_duration: self.swing_fraction() * period,
            offsets: self.offsets(),
        };
        g.validate()?;
        Ok(g)
    }
}

/// A periodic gait: every leg swings for `swing_duration` once per `period`, starting at
/// `offset[leg] · period` into the cycle (a `swing_duration` of 0: no leg lifts, the stand).
/// Every stride starts (phase 0) with no foot in mid-swing for the gaits of [`Gait`], so one
/// can follow another at a stride boundary.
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
        if !(self.swing_duration >= 0.0 && self.swing_duration < self.period) {
            return Err(CtrlError::Parameter(format!(
                "swing duration {} must lie in [0, period = {})",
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

/// The support polygon (thesis 4.3.1, Fig. 4-12) of the feet in `stance`: their horizontal
/// positions in convex order (FL, FR, RR, RL around the footprint), `len` of them (4: a
/// quadrilateral, 3: a triangle, 2: a support line).
pub fn support_polygon(
    feet: &[Vector2<f64>; NUM_LEGS],
    stance: &[bool; NUM_LEGS],
) -> ([Vector2<f64>; NUM_LEGS], usize) {
    let mut out = [Vector2::zeros(); NUM_LEGS];
    let mut n = 0;
    // FL, FR, RR, RL is the order around a quadruped's footprint.
    for i in [0, 1, 3, 2] {
        if stance[i] {
            out[n] = feet[i];
            n += 1;
        }
    }
    (out, n)
}

/// The support polygon of the feet in `stance` as [`support_polygon`], but counter-clockwise
/// seen from above whatever the footprint: two or fewer feet in leg order (FL, FR, RL, RR),
/// three or four sorted by their angle about their centroid (atan2, from −π), `len` of them.
/// This is the polygon drawn in the reports; for the usual footprint (front feet ahead, left
/// feet left) it has the same vertices as [`support_polygon`] in the opposite order, starting
/// elsewhere. Neither is a convex hull: four feet one of which lies inside the triangle of the
/// others give a star-shaped quadrilateral.
pub fn support_polygon_ccw(
    feet: &[Vector2<f64>; NUM_LEGS],
    stance: &[bool; NUM_LEGS],
) -> ([Vector2<f64>; NUM_LEGS], usize) {
    let mut out = [Vector2::zeros(); NUM_LEGS];
    let mut n = 0;
    for i in 0..NUM_LEGS {
        if stance[i] {
            out[n] = feet[i];
            n += 1;
        }
    }
    if n > 2 {
        let (sx, sy) = out[..n]
            .iter()
            .fold((0.0, 0.0), |a, q| (a.0 + q.x, a.1 + q.y));
        let (cx, cy) = (sx / n as f64, sy / n as f64);
        let angle = |q: &Vector2<f64>| (q.y - cy).atan2(q.x - cx);
        out[..n].sort_by(|a, b| angle(a).total_cmp(&angle(b)));
    }
    (out, n)
}

/// Signed distance \[m\] of `p` from the border of a convex support polygon (positive inside,
/// the static stability margin), or −distance to the support line or point for fewer than three
/// vertices; None for an empty polygon.
pub fn stability_margin(polygon: &[Vector2<f64>], p: &Vector2<f64>) -> Option<f64> {
    let seg = |a: &Vector2<f64>, b: &Vector2<f64>| {
        let d = b - a;
        let t = if d.norm_squared() > 0.0 {
            ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + d * t - p).norm()
    };
    match polygon.len() {
        0 => None,
        1 => Some(-(polygon[0] - p).norm()),
        2 => Some(-seg(&polygon[0], &polygon[1])),
        n => {
            // Orientation-independent: inside iff all edge cross products share a sign.
            let mut sign = 0.0f64;
            let mut inside = true;
            let mut dist = f64::INFINITY;
            for k in 0..n {
                let (a, b) = (&polygon[k], &polygon[(k + 1) % n]);
                let c = (b - a).perp(&(p - a));
                if c != 0.0 {
                    if sign == 0.0 {
                        sign = c.signum();
                    } else if c.signum() != sign {
                        inside = false;
                    }
                }
                dist = dist.min(seg(a, b));
            }
            Some(if inside { dist } else { -dist })
        }
    }
}

/// The static stability margin of `p` in the support polygon of the feet in `stance`:
/// [`stability_margin`] of [`support_polygon`] (footprint order) — what the controllers report
/// as `Telemetry::support_margin`. None with no foot in stance.
pub fn support_margin(
    feet: &[Vector2<f64>; NUM_LEGS],
    stance: &[bool; NUM_LEGS],
    p: &Vector2<f64>,
) -> Option<f64> {
    let (polygon, n) = support_polygon(feet, stance);
    stability_margin(&polygon[..n], p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn support_polygons_and_margins() {
        let feet = [
            Vector2::new(0.43, 0.23),
            Vector2::new(0.43, -0.23),
            Vector2::new(-0.43, 0.23),
            Vector2::new(-0.43, -0.23),
        ];
        let (poly, n) = support_polygon(&feet, &[true; 4]);
        assert_eq!(n, 4);
        // The centre of a 0.86 × 0.46 rectangle is 0.23 m from its nearest edge.
        let m = stability_margin(&poly[..n], &Vector2::zeros()).unwrap();
        assert!((m - 0.23).abs() < 1e-12);
        assert!(stability_margin(&poly[..n], &Vector2::new(0.6, 0.0)).unwrap() < 0.0);
        // A trot's diagonal pair: a support line through the centre, margin 0 there.
        let (line, n) = support_polygon(&feet, &[true, false, false, true]);
        assert_eq!(n, 2);
        assert!(
            stability_margin(&line[..n], &Vector2::zeros())
                .unwrap()
                .abs()
                < 1e-12
        );
        let off = stability_margin(&line[..n], &Vector2::new(0.0, 0.1)).unwrap();
        assert!(off < 0.0);
        // Three legs: a triangle.
        let (tri, n) = support_polygon(&feet, &[true, true, true, false]);
        assert_eq!(n, 3);
        assert!(stability_margin(&tri[..n], &Vector2::new(0.2, 0.0)).unwrap() > 0.0);
        assert!(stability_margin(&tri[..n], &Vector2::new(-0.3, -0.1)).unwrap() < 0.0);
        assert!(stability_margin(&[], &Vector2::zeros()).is_none());
    }

    #[test]
    fn margins_by_hand() {
        // A square of four feet, side 0.4 m, about the origin (FL, FR, RL, RR).
        let square = [
            Vector2::new(0.2, 0.2),
            Vector2::new(0.2, -0.2),
            Vector2::new(-0.2, 0.2),
            Vector2::new(-0.2, -0.2),
        ];
        let all = [true; NUM_LEGS];
        let at = |feet, stance, x, y| support_margin(feet, stance, &Vector2::new(x, y)).unwrap();
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        // Inside: the distance to the nearest edge.
        close(at(&square, &all, 0.0, 0.0), 0.2);
        close(at(&square, &all, 0.1, 0.05), 0.1);
        close(at(&square, &all, -0.05, -0.15), 0.05);
        // On an edge: 0; outside: minus the distance to the nearest edge, or to a corner.
        close(at(&square, &all, 0.2, 0.1), 0.0);
        close(at(&square, &all, 0.3, 0.0), -0.1);
        close(at(&square, &all, 0.3, -0.3), -(0.02f64).sqrt());
        // The triangle FL, FR, RL of a 0.86 × 0.46 footprint: its hypotenuse FR–RL is the line
        // 0.46 x + 0.86 y = 0, |n| = √0.9512.
        let feet = [
            Vector2::new(0.43, 0.23),
            Vector2::new(0.43, -0.23),
            Vector2::new(-0.43, 0.23),
            Vector2::new(-0.43, -0.23),
        ];
        let tri = [true, true, true, false];
        let hyp = (0.9512f64).sqrt();
        // (0.1, 0): 0.046/|n| from the hypotenuse, 0.33 and 0.23 from the other edges.
        close(at(&feet, &tri, 0.1, 0.0), 0.046 / hyp);
        // (0.3, 0): 0.13 from the front edge x = 0.43 (0.138/|n| = 0.1415 from the hypotenuse).
        close(at(&feet, &tri, 0.3, 0.0), 0.13);
        // (−0.1, −0.1): behind the hypotenuse, its foot of the perpendicular inside FR–RL.
        close(at(&feet, &tri, -0.1, -0.1), -0.132 / hyp);
        // The diagonal pair FL–RR of a trot, the line 0.23 x − 0.43 y = 0: 0 on it, minus the
        // distance off it, minus the distance to the nearer foot beyond its ends.
        let diagonal = [true, false, false, true];
        close(at(&feet, &diagonal, 0.0, 0.0), 0.0);
        close(at(&feet, &diagonal, 0.0, 0.1), -0.043 / (0.2378f64).sqrt());
        close(at(&feet, &diagonal, 0.53, 0.23), -0.1);
        // One foot: minus the distance to it; none: no margin.
        close(at(&feet, &[false, true, false, false], 0.43, 0.07), -0.3);
        assert_eq!(
            support_margin(&feet, &[false; NUM_LEGS], &Vector2::zeros()),
            None
        );
    }

    #[test]
    fn counter_clockwise_support_polygons() {
        // A yawed, sheared footprint: FL, FR, RL, RR.
        let feet = [
            Vector2::new(0.41, 0.31),
            Vector2::new(0.50, -0.17),
            Vector2::new(-0.49, 0.12),
            Vector2::new(-0.38, -0.33),
        ];
        let area = |p: &[Vector2<f64>]| {
            (0..p.len())
                .map(|k| p[k].perp(&p[(k + 1) % p.len()]))
                .sum::<f64>()
                / 2.0
        };
        for mask in 0..16u32 {
            let stance: [bool; NUM_LEGS] = std::array::from_fn(|i| mask & (1 << i) != 0);
            let (ccw, n) = support_polygon_ccw(&feet, &stance);
            let (fixed, m) = support_polygon(&feet, &stance);
            assert_eq!(n, m);
            // The stance feet, each once.
            for i in (0..NUM_LEGS).filter(|&i| stance[i]) {
                assert_eq!(ccw[..n].iter().filter(|v| **v == feet[i]).count(), 1);
            }
            if n >= 3 {
                // Counter-clockwise (positive area), the footprint order's reversed (negative).
                assert!(area(&ccw[..n]) > 0.0 && area(&fixed[..n]) < 0.0);
                assert!((area(&ccw[..n]) + area(&fixed[..n])).abs() < 1e-12);
                let p = Vector2::new(0.05, -0.02);
                let (a, b) = (
                    stability_margin(&ccw[..n], &p).unwrap(),
                    stability_margin(&fixed[..n], &p).unwrap(),
                );
                assert!((a - b).abs() < 1e-12, "{mask}: {a} vs {b}");
            } else {
                // Leg order.
                let legs: Vec<Vector2<f64>> = (0..NUM_LEGS)
                    .filter(|&i| stance[i])
                    .map(|i| feet[i])
                    .collect();
                assert_eq!(&ccw[..n], &legs[..]);
            }
        }
        // All four: from the vertex at the smallest angle about the centroid, RR.
        let (ccw, _) = support_polygon_ccw(&feet, &[true; NUM_LEGS]);
        assert_eq!(ccw, [feet[3], feet[1], feet[0], feet[2]]);
    }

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

    #[test]
    fn named_gaits_swing_the_right_feet_together_and_no_foot_is_mid_swing_at_a_stride_start() {
        let pairs = |g: Gait| -> Vec<[bool; NUM_LEGS]> {
            let s = g.schedule(0.5).unwrap();
            (0..200)
                .map(|k| std::array::from_fn(|i| s.phase(i, k as f64 * 0.5 / 200.0).is_swing()))
                .collect()
        };
        for sw in pairs(Gait::Trot) {
            assert!(sw[0] == sw[3] && sw[1] == sw[2] && sw[0] != sw[1]);
        }
        for sw in pairs(Gait::Pace) {
            assert!(sw[0] == sw[2] && sw[1] == sw[3] && sw[0] != sw[1]);
        }
        for sw in pairs(Gait::Bound) {
            assert!(sw[0] == sw[1] && sw[2] == sw[3] && sw[0] != sw[2]);
        }
        for sw in pairs(Gait::Pronk) {
            assert!(sw.iter().all(|s| *s == sw[0]));
        }
        for sw in pairs(Gait::Walk) {
            assert_eq!(sw.iter().filter(|s| **s).count(), 1, "{sw:?}");
        }
        assert!(pairs(Gait::Stand).iter().all(|sw| sw.iter().all(|s| !s)));
        // The walk's footfall order: RL, FL, RR, FR.
        let walk = Gait::Walk.schedule(1.0).unwrap();
        let lifts: Vec<usize> = [0.01, 0.26, 0.51, 0.76]
            .iter()
            .map(|t| {
                (0..NUM_LEGS)
                    .find(|&i| walk.phase(i, *t).is_swing())
                    .unwrap()
            })
            .collect();
        assert_eq!(lifts, [2, 0, 3, 1]);
        // A stride boundary: every foot on the ground or lifting off, none mid-swing, so one
        // gait can follow another there.
        for g in Gait::ALL {
            let s = g.schedule(0.5).unwrap();
            for i in 0..NUM_LEGS {
                let just_before = s.phase(i, 0.5 - 1e-9);
                if let LegPhase::Swing { s: frac, .. } = just_before {
                    assert!(frac > 0.999, "{} leg {i}", g.name());
                }
            }
        }
    }

    #[test]
    fn gait_names_round_trip_and_unknown_ones_are_errors() {
        for g in Gait::ALL {
            assert_eq!(Gait::from_name(g.name()).unwrap(), g);
            let json = serde_json::to_string(&g).unwrap();
            assert_eq!(json, format!("\"{}\"", g.name()));
        }
        let e = Gait::from_name("gallop").unwrap_err().to_string();
        assert!(
            e.contains("unknown gait `gallop`") && e.contains("trot, pace"),
            "{e}"
        );
    }
}
