//! A solved trajectory as continuous functions of time: the base state by the cubic Hermite
//! interpolant of Hermite–Simpson collocation (4-72), the feet by their phase polynomials
//! (constant in stance, the Lagrange polynomial through a swing's points, (4-73)–(4-82)), the
//! forces by one quadratic per segment (4-70).

use serde::{Deserialize, Serialize};

use super::schedule::{ContactSchedule, LEGS};

/// A plan: the values at the collocation points and the schedule. The points are h/2 apart
/// unless the plan has per-segment durations (free phase durations,
/// [`PhaseDurationBounds`](super::PhaseDurationBounds)): segment k then lasts
/// `segment_durations[k]` and its midpoint is at its half. Every interpolant below is on that
/// time grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The contact schedule (and h).
    pub schedule: ContactSchedule,
    /// States [r, ṙ, θ, ω] at the points.
    pub states: Vec<[f64; 12]>,
    /// Their derivatives F(x, p, f) (SRBD right-hand side) at the points.
    pub derivatives: Vec<[f64; 12]>,
    /// World foot positions at the points, legs FL, FR, RL, RR \[m\].
    pub feet: Vec<[[f64; 3]; LEGS]>,
    /// Foot forces (ground on robot, world frame) at the points \[N\].
    pub forces: Vec<[[f64; 3]; LEGS]>,
    /// The duration of each segment \[s\] when the phase durations were free; absent (and
    /// absent from the JSON, so older plans read as before): every segment lasts h.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment_durations: Option<Vec<f64>>,
}

/// The plan at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanSample {
    /// Time \[s\].
    pub t: f64,
    /// Base state [r, ṙ, θ, ω].
    pub state: [f64; 12],
    /// Foot positions \[m\].
    pub feet: [[f64; 3]; LEGS],
    /// Foot forces \[N\].
    pub forces: [[f64; 3]; LEGS],
    /// Which feet are in stance.
    pub contact: [bool; LEGS],
}

impl Plan {
    /// Horizon T \[s\].
    pub fn duration(&self) -> f64 {
        match &self.segment_durations {
            None => self.schedule.duration(),
            Some(d) => d.iter().sum(),
        }
    }

    /// The duration of segment k \[s\].
    pub fn segment_duration(&self, k: usize) -> f64 {
        match &self.segment_durations {
            None => self.schedule.h,
            Some(d) => d[k],
        }
    }

    /// The start time of segment k (k = N: the horizon) \[s\].
    pub fn segment_start(&self, k: usize) -> f64 {
        match &self.segment_durations {
            None => k as f64 * self.schedule.h,
            Some(d) => d[..k].iter().sum(),
        }
    }

    /// The time of collocation point p (node 2k at the start of segment k, midpoint 2k + 1 at
    /// its half) \[s\].
    pub fn point_time(&self, p: usize) -> f64 {
        match &self.segment_durations {
            None => p as f64 * self.schedule.h / 2.0,
            Some(_) => {
                let k = p / 2;
                let t = self.segment_start(k);
                if p % 2 == 1 {
                    t + 0.5 * self.segment_duration(k)
                } else {
                    t
                }
            }
        }
    }

    /// The duration of each phase of [`ContactSchedule::phases`] \[s\].
    pub fn phase_durations(&self) -> Vec<f64> {
        self.schedule
            .phases()
            .iter()
            .map(|ph| self.segment_start(ph.end) - self.segment_start(ph.first))
            .collect()
    }

    /// Segment index and local time τ ∈ [0, h_k] of t (clamped to the horizon).
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.schedule.segments();
        match &self.segment_durations {
            None => {
                let h = self.schedule.h;
                let t = t.clamp(0.0, n as f64 * h);
                let k = ((t / h).floor() as usize).min(n - 1);
                (k, t - k as f64 * h)
            }
            Some(d) => {
                let t = t.clamp(0.0, self.duration());
                let mut start = 0.0;
                for (k, hk) in d.iter().enumerate() {
                    if t < start + hk || k == n - 1 {
                        return (k, (t - start).clamp(0.0, *hk));
                    }
                    start += hk;
                }
                unreachable!("a schedule has segments")
            }
        }
    }

    /// Where t is on the segment grid: k + τ/h_k for t in segment k (t / h without free
    /// durations), clamped to [0, N]. Compare it with a [`PhaseSpan`](super::PhaseSpan)'s
    /// `first` and `end`.
    pub fn segment_position(&self, t: f64) -> f64 {
        match &self.segment_durations {
            None => t / self.schedule.h,
            Some(_) => {
                let (k, tau) = self.locate(t);
                k as f64 + tau / self.segment_duration(k)
            }
        }
    }

    /// Whether `leg` is in stance at time `t` on the plan's time grid (a touch-down or lift-off
    /// instant counts as stance).
    pub fn in_contact(&self, leg: usize, t: f64) -> bool {
        match &self.segment_durations {
            None => self.schedule.in_contact(leg, t),
            Some(_) => {
                let s = self.segment_position(t);
                self.schedule
                    .spans(leg)
                    .iter()
                    .any(|p| s >= p.first as f64 - 1e-9 && s <= p.end as f64 + 1e-9 && p.contact)
            }
        }
    }

    /// The base state at t by the cubic Hermite interpolant (4-72) on the segment's nodes.
    pub fn state(&self, t: f64) -> [f64; 12] {
        let (k, tau) = self.locate(t);
        let h = self.segment_duration(k);
        let (x0, f0) = (&self.states[2 * k], &self.derivatives[2 * k]);
        let (x1, f1) = (&self.states[2 * k + 2], &self.derivatives[2 * k + 2]);
        std::array::from_fn(|i| {
            let a = (2.0 * (x0[i] - x1[i]) + h * (f0[i] + f1[i])) / h.powi(3);
            let b = -(3.0 * (x0[i] - x1[i]) + h * (2.0 * f0[i] + f1[i])) / (h * h);
            x0[i] + tau * (f0[i] + tau * (b + tau * a))
        })
    }

    /// The force of `leg` at t: the quadratic (4-70) through the segment's three points.
    pub fn force(&self, leg: usize, t: f64) -> [f64; 3] {
        let (k, tau) = self.locate(t);
        let h = self.segment_duration(k);
        let s = tau / h;
        let (a, b, c) = (
            self.forces[2 * k][leg],
            self.forces[2 * k + 1][leg],
            self.forces[2 * k + 2][leg],
        );
        std::array::from_fn(|i| {
            (2.0 * a[i] - 4.0 * b[i] + 2.0 * c[i]) * s * s
                + (-3.0 * a[i] + 4.0 * b[i] - c[i]) * s
                + a[i]
        })
    }

    /// The position of `leg`'s foot at t: constant in stance, the Lagrange polynomial through
    /// the swing's points (degree 2 × segments: a quartic for two segments) in swing.
    pub fn foot(&self, leg: usize, t: f64) -> [f64; 3] {
        if self.segment_durations.is_some() {
            return self.foot_on_grid(leg, t);
        }
        let h = self.schedule.h;
        let n = self.schedule.segments();
        let t = t.clamp(0.0, n as f64 * h);
        let s = t / h;
        for span in self.schedule.spans(leg) {
            if s < span.first as f64 || s > span.end as f64 {
                continue;
            }
            let (a, b) = (2 * span.first, 2 * span.end);
            if span.contact {
                return self.feet[a][leg];
            }
            // Lagrange basis on the equally spaced points a..=b (spacing h/2).
            let u = (t - a as f64 * h / 2.0) / (h / 2.0);
            let m = b - a;
            let mut out = [0.0; 3];
            for j in 0..=m {
                let mut l = 1.0;
                for q in 0..=m {
                    if q != j {
                        l *= (u - q as f64) / (j as f64 - q as f64);
                    }
                }
                for i in 0..3 {
                    out[i] += l * self.feet[a + j][leg][i];
                }
            }
            return out;
        }
        self.feet[2 * n][leg]
    }

    /// [`Plan::foot`] with free durations: the Lagrange polynomial through the swing's points
    /// at their times.
    fn foot_on_grid(&self, leg: usize, t: f64) -> [f64; 3] {
        let n = self.schedule.segments();
        let t = t.clamp(0.0, self.duration());
        let s = self.segment_position(t);
        for span in self.schedule.spans(leg) {
            if s < span.first as f64 || s > span.end as f64 {
                continue;
            }
            let (a, b) = (2 * span.first, 2 * span.end);
            if span.contact {
                return self.feet[a][leg];
            }
            let times: Vec<f64> = (a..=b).map(|p| self.point_time(p)).collect();
            let mut out = [0.0; 3];
            for (j, tj) in times.iter().enumerate() {
                let mut l = 1.0;
                for (q, tq) in times.iter().enumerate() {
                    if q != j {
                        l *= (t - tq) / (tj - tq);
                    }
                }
                for i in 0..3 {
                    out[i] += l * self.feet[a + j][leg][i];
                }
            }
            return out;
        }
        self.feet[2 * n][leg]
    }

    /// Everything at t.
    pub fn sample(&self, t: f64) -> PlanSample {
        PlanSample {
            t,
            state: self.state(t),
            feet: std::array::from_fn(|l| self.foot(l, t)),
            forces: std::array::from_fn(|l| self.force(l, t)),
            contact: std::array::from_fn(|l| self.in_contact(l, t)),
        }
    }

    /// Samples every `dt` from 0 to T (T included).
    pub fn samples(&self, dt: f64) -> Vec<PlanSample> {
        let n = (self.duration() / dt).round() as usize;
        (0..=n)
            .map(|k| self.sample((k as f64 * dt).min(self.duration())))
            .collect()
    }

    /// Mean base velocity over `samples` uniform instants from 0 to T (Appendix F: the mean of
    /// v_x of the interpolant at 1000 instants of linspace(0, T)).
    pub fn mean_velocity(&self, samples: usize) -> [f64; 3] {
        let t_end = self.duration();
        let mut v = [0.0; 3];
        for k in 0..samples {
            let x = self.state(t_end * k as f64 / (samples - 1) as f64);
            for i in 0..3 {
                v[i] += x[3 + i] / samples as f64;
            }
        }
        v
    }
}

/// Joint angles and torques of a plan at one instant for a robot model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanJoints {
    /// Time \[s\].
    pub t: f64,
    /// Joint angles by inverse kinematics of the planned feet from the planned trunk pose
    /// \[rad\], index 3 leg + joint.
    pub q: [f64; 12],
    /// (4-88): τ = −Jᵀ F of the planned foot forces (ground on robot, in the trunk frame)
    /// \[N m\]; zero for swing legs.
    pub tau: [f64; 12],
}

impl Plan {
    /// The joints of the plan at `t` for `model` (4-88): the trunk placed so that the
    /// whole-robot CoM at the nominal stance is the planned CoM, rotated by the planned Euler
    /// angles; each foot centre one foot radius above its planned contact point. A foot out of
    /// the leg's reach is the IK's typed error.
    pub fn joints(
        &self,
        model: &argos_kin::RobotModel,
        t: f64,
    ) -> Result<PlanJoints, argos_kin::KinError> {
        use nalgebra::Vector3;
        let s = self.sample(t);
        let x = &s.state;
        let rot = argos_kin::frames::rotation_from_euler(&Vector3::new(x[6], x[7], x[8]));
        let q_nom = model.walking_stance;
        let origin = Vector3::new(x[0], x[1], x[2]) - rot * model.com_body(&q_nom);
        let mut out = PlanJoints {
            t,
            q: [0.0; 12],
            tau: [0.0; 12],
        };
        for (i, lm) in model.legs.iter().enumerate() {
            let foot = Vector3::from(s.feet[i]) + Vector3::new(0.0, 0.0, lm.foot_radius);
            let target = rot.transpose() * (foot - origin) - lm.hip_position;
            let q = lm.inverse_kinematics(&target)?;
            let tau = -lm.jacobian(&q).transpose() * (rot.transpose() * Vector3::from(s.forces[i]));
            out.q[3 * i..3 * i + 3].copy_from_slice(q.as_slice());
            out.tau[3 * i..3 * i + 3].copy_from_slice(tau.as_slice());
        }
        Ok(out)
    }

    /// The joints every `dt` over the plan, the largest |τ| / effort limit over them (> 1: the
    /// plan asks for more torque than the motors have), and the instants at which a planned
    /// foot is out of its leg's reach (the foot box of (4-60) is only an approximation of the
    /// workspace; those instants are left out).
    pub fn joint_trajectory(
        &self,
        model: &argos_kin::RobotModel,
        dt: f64,
    ) -> (Vec<PlanJoints>, f64, Vec<f64>) {
        let limits = model.joint_limits();
        let n = (self.duration() / dt).round() as usize;
        let mut worst: f64 = 0.0;
        let mut out = Vec::with_capacity(n + 1);
        let mut unreachable = Vec::new();
        for k in 0..=n {
            let t = (k as f64 * dt).min(self.duration());
            match self.joints(model, t) {
                Ok(j) => {
                    for (tau, lim) in j.tau.iter().zip(&limits) {
                        worst = worst.max(tau.abs() / lim.effort);
                    }
                    out.push(j);
                }
                Err(_) => unreachable.push(t),
            }
        }
        (out, worst, unreachable)
    }
}
