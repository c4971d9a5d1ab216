//! Tracking an optimised plan (thesis 4.4.13 and 5.2's future work): the trajectory
//! optimisation of 4.4 gives a base trajectory, footholds, swing splines and contact forces for
//! a single rigid body; this controller makes the full robot follow it.
//!
//! - **Stance legs** (by the plan's schedule): the plan's wrench on the CoM, Σ fᵢ and
//!   Σ (pᵢ − r) × fᵢ, plus a PD on the base error (position, velocity, Euler angles, angular
//!   velocity against the plan's), is distributed over the feet in contact by framework 2's
//!   force QP (4-40)–(4-43), and mapped to joint torques by (4-44). The QP alone would split
//!   the load by its own minimum-norm rule, not the plan's: at every touch-down it moved the
//!   load at once onto the landing feet and unloaded the feet about to lift off (at 0.2 m/s a
//!   rear foot's command fell from 204 N to 33 N in one tick, the foot came off the ground,
//!   slipped 12 cm and the robot fell). So the plan's internal forces (the part of its forces
//!   that produces no wrench) are added to the QP's: f = QP(w) + f_plan − QP(A f_plan), which
//!   is the plan's forces plus the minimum-norm correction of the wrench while the QP's
//!   constraints are inactive, and is clamped into the friction pyramid. The plan is the
//!   feed-forward and the PD corrects what the single-rigid-body model leaves out.
//! - **Swing legs**: the foot follows the plan's swing polynomial (4-82) by inverse kinematics
//!   and the joint PD of framework 2 with gravity compensation. Each swing starts where the
//!   foot really is: the offset of the real lift-off point from the plan's fades out over the
//!   swing. A swing foot that senses ground after 60 % of its swing is force-controlled.
//!   The plan's swing polynomials end at full speed (at touch-down the foot moves forward at
//!   twice or three times the trunk's speed, 1.2 m/s at 0.4 m/s, 1.7 m/s at 0.6, and down at
//!   0.5 m/s): the foot hit the ground, bounced and slid up to 11 cm. The tracker keeps the
//!   plan's path and foothold but re-times the end of the swing so that the foot comes to rest
//!   on the foothold ([`PlanTrackerParams::touchdown_ramp`]); the SRBD plan has no swing-foot
//!   dynamics, so its timing along the path is free.
//! - After the plan's end the base PD holds the final pose with the weight as feed-forward; a
//!   foot still in swing when the plan ends comes down at [`FINAL_DESCENT_SPEED`] until it
//!   senses the ground, then stands.
//!
//! Every tick (`update`): the plan's clock and reference, the feet and the legs' modes, the
//! wrench, the stance forces, the joint commands, one named step each.

use argos_kin::{
    GRAVITY, JointCommand, JointTarget, LegId, NUM_JOINTS, NUM_LEGS, Observation, RobotModel,
    gravity_world, leg_joints,
};
use argos_to::trot::Plan;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::force_qp::{ForceDistribution, ForceQpParams};
use crate::telemetry::{FaultCounts, LegMode, QpTick, Telemetry};
use crate::{Controller, CtrlError};

/// Speed at which a foot still in swing when the plan ends descends to the ground \[m/s\]: a
/// 6 cm swing end lands in 0.3 s, gently (0.2 m/s is a tenth of a swing's peak speed).
pub const FINAL_DESCENT_SPEED: f64 = 0.2;

/// Gains of the plan tracker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanTrackerParams {
    /// Base PD, proportional (x, y, z \[N/m\], roll, pitch, yaw \[N m/rad\]). Table 4-4's
    /// framework-2 gains for z and the angles; x and y track a trajectory here (framework 2
    /// tracks a velocity and has no x term): 1000 N/m with 300 N s/m gives the 53 kg trunk
    /// 4.3 rad/s at a damping ratio of 0.65. With Table 4-4's lateral 350/100 the trunk drifted
    /// ±10 cm sideways over the 7.2 s plan (measured).
    pub kp: [f64; 6],
    /// Base PD, derivative (x, y, z \[N s/m\], roll, pitch, yaw \[N m s/rad\]).
    pub kd: [f64; 6],
    /// Swing PD K_P (abad, hip, knee) \[N m/rad\] (framework 2's defaults: 1000, 1000, 800).
    pub swing_kp: [f64; 3],
    /// Swing PD K_D (abad, hip, knee) \[N m s/rad\] (framework 2's defaults: 90, 40, 30).
    pub swing_kd: [f64; 3],
    /// The force QP (framework 2's, Table 4-4).
    pub qp: ForceQpParams,
    /// Fraction of a swing, in [0, 1], after which sensed ground ends it early and the foot is
    /// force-controlled (default 0.6; 1 = never).
    pub early_touchdown: f64,
    /// Normal force above which a foot senses ground \[N\] (default 5 N).
    pub contact_threshold: f64,
    /// Fraction of a swing, in [0, 1), over which the swing foot's progress along the plan's
    /// path slows to rest at the foothold (a half-cosine speed ramp; the rest of the swing runs
    /// 1/(1 − ramp/2) times faster, so the swing still ends on time). Default 0.4; 0 = the
    /// plan's own timing, whose feet touch down at full speed. Measured (final CoM error after
    /// the plan): 0.2 m/s, 0.4 m/s and 0.6 m/s track without falling for 0.2 … 0.5; at 0.15 the
    /// 0.4 and 0.6 m/s runs fall in the hold after the plan.
    pub touchdown_ramp: f64,
    /// Keep the plan's internal forces (its split of the load over the stance feet) instead of
    /// the QP's minimum-norm split (default true).
    pub plan_internal_forces: bool,
}

impl Default for PlanTrackerParams {
    fn default() -> Self {
        PlanTrackerParams {
            kp: [1000.0, 1000.0, 600.0, 400.0, 400.0, 400.0],
            kd: [300.0, 300.0, 120.0, 40.0, 40.0, 20.0],
            swing_kp: [1000.0, 1000.0, 800.0],
            swing_kd: [90.0, 40.0, 30.0],
            qp: ForceQpParams::default(),
            early_touchdown: 0.6,
            contact_threshold: 5.0,
            touchdown_ramp: 0.4,
            plan_internal_forces: true,
        }
    }
}

impl PlanTrackerParams {
    /// Rejects negative or non-finite gains, a touch-down fraction outside [0, 1] and a
    /// touch-down ramp outside [0, 1).
    pub fn validate(&self) -> Result<(), CtrlError> {
        let all = self
            .kp
            .iter()
            .chain(&self.kd)
            .chain(&self.swing_kp)
            .chain(&self.swing_kd)
            .chain([&self.contact_threshold]);
        if all.into_iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(CtrlError::Parameter(
                "plan tracker gains and threshold must be finite and ≥ 0".into(),
            ));
        }
        if !(0.0..=1.0).contains(&self.early_touchdown) {
            return Err(CtrlError::Parameter(format!(
                "early_touchdown must be in [0, 1], got {}",
                self.early_touchdown
            )));
        }
        if !(0.0..1.0).contains(&self.touchdown_ramp) {
            return Err(CtrlError::Parameter(format!(
                "touchdown_ramp must be in [0, 1), got {}",
                self.touchdown_ramp
            )));
        }
        Ok(())
    }
}

/// The swing's time warp: for the fraction `s` of the swing done, the fraction σ of the plan's
/// swing to be at and dσ/ds. dσ/ds is constant but for a half-cosine ramp down to 0 over the
/// last `ramp` of the swing, so the foot reaches the plan's touch-down point at rest (at zero
/// acceleration too); σ(0) = 0, σ(1) = 1, σ is C².
fn swing_warp(s: f64, ramp: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let s = s.clamp(0.0, 1.0);
    let total = 1.0 - ramp / 2.0;
    let u = 1.0 - s;
    if ramp > 0.0 && u < ramp {
        let g = u / 2.0 - ramp / (2.0 * PI) * (PI * u / ramp).sin();
        let dg = (1.0 - (PI * u / ramp).cos()) / 2.0;
        ((total - g) / total, dg / total)
    } else {
        (s / total, 1.0 / total)
    }
}

/// The plan-tracking controller.
pub struct PlanTracker {
    params: PlanTrackerParams,
    model: RobotModel,
    plan: Plan,
    qp: ForceDistribution,
    t0: Option<f64>,
    /// World offset of the plan (the robot's initial CoM minus the plan's, in x and y).
    offset: Vector3<f64>,
    /// Per leg: the offset of the real lift-off point from the planned one, and whether the
    /// current swing ended early.
    liftoff_offset: [Vector3<f64>; NUM_LEGS],
    swing_index: [Option<usize>; NUM_LEGS],
    landed: [bool; NUM_LEGS],
    last_q: [Vector3<f64>; NUM_LEGS],
    telemetry: Telemetry,
    faults: FaultCounts,
}

fn rot_of(obs: &Observation) -> Matrix3<f64> {
    *obs.base_orientation.to_rotation_matrix().matrix()
}

impl PlanTracker {
    /// A tracker of `plan` for `model`.
    pub fn new(
        model: RobotModel,
        plan: Plan,
        params: PlanTrackerParams,
    ) -> Result<PlanTracker, CtrlError> {
        params.validate()?;
        if plan.states.is_empty() || plan.states.len() != 2 * plan.schedule.segments() + 1 {
            return Err(CtrlError::Parameter(
                "the plan's points do not match its schedule".into(),
            ));
        }
        let qp = ForceDistribution::new(&model, params.qp)?;
        let q0 = model.walking_stance;
        Ok(PlanTracker {
            params,
            qp,
            plan,
            t0: None,
            offset: Vector3::zeros(),
            liftoff_offset: [Vector3::zeros(); NUM_LEGS],
            swing_index: [None; NUM_LEGS],
            landed: [false; NUM_LEGS],
            last_q: std::array::from_fn(|i| leg_joints(&q0, LegId::ALL[i])),
            telemetry: Telemetry::default(),
            faults: FaultCounts::default(),
            model,
        })
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The world offset the plan is tracked at (set at reset).
    pub fn offset(&self) -> Vector3<f64> {
        self.offset
    }

    /// The joint angles whose feet stand on the plan's initial footholds with the trunk level
    /// at the plan's initial CoM (the walking posture, [`RobotModel::walking_stance`], where IK
    /// has no answer; Argos: hip −36°, knee 72°).
    pub fn initial_joint_angles(&self) -> [f64; NUM_JOINTS] {
        let mut q = self.model.walking_stance;
        let com_body = self.model.com_body(&q);
        let x0 = &self.plan.states[0];
        let r0 = Vector3::new(x0[0], x0[1], x0[2]);
        for (i, lm) in self.model.legs.iter().enumerate() {
            let foot = Vector3::from(self.plan.feet[0][i]) + Vector3::new(0.0, 0.0, lm.foot_radius);
            let target = foot - (r0 - com_body) - lm.hip_position;
            if let Ok(qi) = lm.inverse_kinematics(&target) {
                q[3 * i..3 * i + 3].copy_from_slice(qi.as_slice());
            }
        }
        q
    }

    /// The planned foot height at the start of `leg`'s last swing \[m\] (its lift-off point,
    /// on the terrain).
    fn final_liftoff_z(&self, leg: usize) -> f64 {
        let first = self
            .plan
            .schedule
            .spans(leg)
            .iter()
            .rev()
            .find(|p| !p.contact)
            .map_or(0, |p| p.first);
        self.plan.foot(leg, self.plan.segment_start(first))[2]
    }

    /// `leg`'s swing span at plan time `t` \[s\], if it swings then: its index, first segment
    /// and end segment.
    fn swing_span_at(&self, leg: usize, t: f64) -> Option<(usize, usize, usize)> {
        // The fractional segment index of t: on the plan's own time grid (free phase durations
        // make the segments unequal).
        let s = self.plan.segment_position(t);
        self.plan
            .schedule
            .spans(leg)
            .iter()
            .enumerate()
            .find(|(_, p)| !p.contact && s >= p.first as f64 && s < p.end as f64)
            .map(|(k, p)| (k, p.first, p.end))
    }

    /// The start and duration \[s\] of `leg`'s swing at plan time `t`, if it swings then.
    fn swing_span(&self, leg: usize, t: f64) -> Option<(f64, f64)> {
        self.swing_span_at(leg, t).map(|(_, first, end)| {
            let t0 = self.plan.segment_start(first);
            (t0, self.plan.segment_start(end) - t0)
        })
    }

    /// If `leg` swings at plan time `t` \[s\]: the index of its swing span and the fraction of
    /// that swing done, in [0, 1) (a swing lies within one phase, so its segments share one
    /// duration and the fraction is linear in time).
    fn swing_at(&self, leg: usize, t: f64) -> Option<(usize, f64)> {
        let s = self.plan.segment_position(t);
        self.swing_span_at(leg, t)
            .map(|(k, first, end)| (k, (s - first as f64) / (end - first) as f64))
    }

    /// Where `leg`'s foot is planned to be next on the ground at plan time `t` \[s\]: the
    /// touch-down time of its swing, or `t` itself in stance.
    fn next_contact_time(&self, leg: usize, t: f64) -> f64 {
        self.swing_span_at(leg, t)
            .map_or(t, |(_, _, end)| self.plan.segment_start(end))
    }
}

/// Where one tick is on the plan's clock.
#[derive(Debug, Clone, Copy)]
struct PlanClock {
    /// Time since the reset \[s\].
    t_rel: f64,
    /// The plan's duration \[s\].
    t_end: f64,
    /// Plan time: `t_rel`, held at `t_end` after the plan \[s\].
    tp: f64,
}

impl PlanClock {
    /// Still within the plan.
    fn in_plan(&self) -> bool {
        self.t_rel < self.t_end
    }
}

/// The trunk as measured in one tick (world frame).
struct Measured {
    /// Trunk → world rotation.
    rot: Matrix3<f64>,
    /// Gravity in trunk axes \[m/s²\].
    g_body: Vector3<f64>,
    /// Euler angles (roll, pitch, yaw) \[rad\].
    euler: Vector3<f64>,
    /// Whole-robot CoM \[m\] and its velocity \[m/s\].
    com: Vector3<f64>,
    v: Vector3<f64>,
    /// Angular velocity \[rad/s\].
    w: Vector3<f64>,
}

impl Measured {
    fn of(model: &RobotModel, obs: &Observation) -> Measured {
        let rot = rot_of(obs);
        let com_body = rot * model.com_body(&obs.q);
        let w = obs.base_angular_velocity;
        Measured {
            rot,
            g_body: rot.transpose() * gravity_world(),
            euler: obs.base_euler(),
            com: obs.base_position + com_body,
            v: obs.base_linear_velocity + w.cross(&com_body),
            w,
        }
    }
}

/// The plan's base state now, shifted to where the robot started (velocities zero after the
/// plan).
struct Reference {
    /// The plan's CoM, unshifted \[m\].
    r_plan: Vector3<f64>,
    /// The CoM shifted by the tracker's offset \[m\], its velocity \[m/s\].
    r: Vector3<f64>,
    v: Vector3<f64>,
    /// Euler angles \[rad\] and angular velocity \[rad/s\].
    euler: Vector3<f64>,
    w: Vector3<f64>,
}

/// The legs' modes in one tick.
struct Modes {
    mode: [LegMode; NUM_LEGS],
    /// Each leg's fraction of its swing done (0 in stance).
    swing_s: [f64; NUM_LEGS],
}

impl Modes {
    fn stance(&self) -> [bool; NUM_LEGS] {
        std::array::from_fn(|i| self.mode[i] == LegMode::Stance)
    }
}

/// The steps of one tick, in the order [`Controller::update`] runs them.
impl PlanTracker {
    /// Checks the inputs, resets at the first tick; the tick on the plan's clock.
    fn begin_tick(&mut self, t: f64, obs: &Observation) -> Result<PlanClock, CtrlError> {
        if !t.is_finite() {
            return Err(CtrlError::Observation("time is not finite".into()));
        }
        obs.validate()
            .map_err(|e| CtrlError::Observation(e.to_string()))?;
        if self.t0.is_none() {
            self.reset(obs)?;
        }
        let t_rel = t - self.t0.expect("set above");
        let t_end = self.plan.duration();
        Ok(PlanClock {
            t_rel,
            t_end,
            tp: t_rel.min(t_end),
        })
    }

    fn reference(&self, clock: &PlanClock) -> Reference {
        let x_des = self.plan.state(clock.tp);
        let r_plan = Vector3::new(x_des[0], x_des[1], x_des[2]);
        let (v, w) = if clock.in_plan() {
            (
                Vector3::new(x_des[3], x_des[4], x_des[5]),
                Vector3::new(x_des[9], x_des[10], x_des[11]),
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        Reference {
            r_plan,
            r: Vector3::new(x_des[0], x_des[1], x_des[2]) + self.offset,
            v,
            euler: Vector3::new(x_des[6], x_des[7], x_des[8]),
            w,
        }
    }

    /// Each foot's centre (world) by forward kinematics.
    fn measure_feet(&self, obs: &Observation, rot: &Matrix3<f64>) -> [Vector3<f64>; NUM_LEGS] {
        std::array::from_fn(|i| {
            let q = leg_joints(&obs.q, LegId::ALL[i]);
            obs.base_position + rot * self.model.legs[i].foot_position_body(&q)
        })
    }

    /// Each leg's mode: swing while the plan has it in the air (after the plan: while the plan
    /// ended in its swing) until it senses ground after `early_touchdown` of its swing, else
    /// stance. At each lift-off the offset of the real foot from the plan's is kept.
    fn update_modes(
        &mut self,
        clock: &PlanClock,
        feet_w: &[Vector3<f64>; NUM_LEGS],
        obs: &Observation,
    ) -> Modes {
        let mut modes = Modes {
            mode: [LegMode::Stance; NUM_LEGS],
            swing_s: [0.0; NUM_LEGS],
        };
        let (t_end, tp) = (clock.t_end, clock.tp);
        for i in 0..NUM_LEGS {
            let swing = if clock.in_plan() {
                self.swing_at(i, tp)
            } else if !self.plan.in_contact(i, t_end) && !self.landed[i] {
                // The plan ended in this leg's swing: keep it at the touch-down point until it
                // senses the ground.
                Some((usize::MAX, 1.0))
            } else {
                None
            };
            let Some((k, s)) = swing else {
                self.swing_index[i] = None;
                continue;
            };
            if self.swing_index[i] != Some(k) {
                // Lift-off: remember how far the real foot is from the plan's.
                self.swing_index[i] = Some(k);
                self.landed[i] = false;
                let planned = Vector3::from(self.plan.foot(i, tp)) + self.offset;
                let contact = feet_w[i] - Vector3::new(0.0, 0.0, self.model.legs[i].foot_radius);
                self.liftoff_offset[i] = contact - planned;
            }
            let p = &self.params;
            if s >= p.early_touchdown && obs.foot_forces[i].z > p.contact_threshold {
                self.landed[i] = true;
            }
            modes.swing_s[i] = s;
            if !self.landed[i] {
                modes.mode[i] = LegMode::Swing;
            }
        }
        modes
    }

    /// The wrench on the CoM, world frame: the plan's (its forces at its feet; after the plan,
    /// the weight) plus the base PD on position, velocity, Euler angles and angular velocity.
    fn wrench(&self, clock: &PlanClock, m: &Measured, d: &Reference) -> [f64; 6] {
        let p = &self.params;
        let mut f_plan = Vector3::zeros();
        let mut t_plan = Vector3::zeros();
        for i in 0..NUM_LEGS {
            let f = if clock.in_plan() {
                Vector3::from(self.plan.force(i, clock.tp))
            } else {
                Vector3::zeros()
            };
            f_plan += f;
            t_plan += (Vector3::from(self.plan.foot(i, clock.tp)) - d.r_plan).cross(&f);
        }
        if !clock.in_plan() {
            f_plan = Vector3::new(0.0, 0.0, self.model.total_mass() * GRAVITY);
        }
        let e_p = d.r - m.com;
        let e_v = d.v - m.v;
        let e_th = d.euler - m.euler;
        let e_w = d.w - m.w;
        let fb_f = Vector3::from_fn(|k, _| p.kp[k] * e_p[k] + p.kd[k] * e_v[k]);
        let fb_t = Vector3::from_fn(|k, _| p.kp[3 + k] * e_th[k] + p.kd[3 + k] * e_w[k]);
        let f_w = f_plan + fb_f;
        let t_w = t_plan + fb_t;
        [f_w.x, f_w.y, f_w.z, t_w.x, t_w.y, t_w.z]
    }

    /// The stance feet's forces (world): `wrench` distributed by the force QP (4-40)–(4-43),
    /// with the plan's internal forces while in the plan (module docs); none without a stance
    /// foot.
    fn stance_forces(
        &mut self,
        clock: &PlanClock,
        stance: [bool; NUM_LEGS],
        feet_w: &[Vector3<f64>; NUM_LEGS],
        com: &Vector3<f64>,
        wrench: &[f64; 6],
    ) -> ([Vector3<f64>; NUM_LEGS], Option<QpTick>) {
        if !stance.iter().any(|s| *s) {
            return ([Vector3::zeros(); NUM_LEGS], None);
        }
        let r: [Vector3<f64>; NUM_LEGS] = std::array::from_fn(|i| {
            feet_w[i] - Vector3::new(0.0, 0.0, self.model.legs[i].foot_radius) - com
        });
        let start = std::time::Instant::now();
        let sol = self.qp.solve(stance, &r, wrench);
        if !sol.solved {
            self.faults.qp_failures += 1;
        }
        let mut forces = sol.forces;
        if self.params.plan_internal_forces && clock.in_plan() {
            self.add_plan_internal_forces(clock.tp, stance, &r, &mut forces);
        }
        (
            forces,
            Some(QpTick {
                solved: sol.solved,
                iterations: sol.iterations,
                solve_time: start.elapsed().as_secs_f64(),
            }),
        )
    }

    /// f = QP(w) + f_plan − QP(A f_plan) on the stance feet, in the friction pyramid: the
    /// plan's forces on the feet the tracker has in stance (none on a foot that landed early:
    /// the plan has it in the air) and the wrench they make about the real CoM at the real feet
    /// `r` are distributed by the QP, and the difference added to the QP's `forces`.
    fn add_plan_internal_forces(
        &mut self,
        tp: f64,
        stance: [bool; NUM_LEGS],
        r: &[Vector3<f64>; NUM_LEGS],
        forces: &mut [Vector3<f64>; NUM_LEGS],
    ) {
        let f_ref: [Vector3<f64>; NUM_LEGS] = std::array::from_fn(|i| {
            if stance[i] {
                Vector3::from(self.plan.force(i, tp))
            } else {
                Vector3::zeros()
            }
        });
        let w_ref = crate::force_qp::contact_wrench(&stance, r, &f_ref);
        let sol_ref = self.qp.solve(stance, r, &w_ref);
        if !sol_ref.solved {
            self.faults.qp_failures += 1;
            return;
        }
        let (mu, f_min) = (self.params.qp.mu, self.params.qp.f_min);
        for i in (0..NUM_LEGS).filter(|&i| stance[i]) {
            let mut f = forces[i] + f_ref[i] - sol_ref.forces[i];
            f.z = f.z.max(f_min);
            f.x = f.x.clamp(-mu * f.z, mu * f.z);
            f.y = f.y.clamp(-mu * f.z, mu * f.z);
            forces[i] = f;
        }
    }

    /// `leg`'s foot centre on the plan at plan time `t` \[s\] (world, shifted).
    fn plan_foot_centre(&self, leg: usize, t: f64) -> Vector3<f64> {
        let radius = Vector3::new(0.0, 0.0, self.model.legs[leg].foot_radius);
        Vector3::from(self.plan.foot(leg, t)) + self.offset + radius
    }

    /// Where a swing foot should be and how fast it should move (world). In the plan: the
    /// plan's swing path, re-timed to end at rest ([`swing_warp`]), with the offset to the real
    /// lift-off point fading out along it. After the plan (which ended in this leg's swing and
    /// leaves its end free: no stance follows, so nothing puts it on the ground, it ends up to
    /// 10 cm high): descending from there at [`FINAL_DESCENT_SPEED`] until it senses the
    /// ground, at most to 10 cm below its last lift-off height.
    fn swing_reference(
        &self,
        leg: usize,
        clock: &PlanClock,
        swing_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (t_end, tp) = (clock.t_end, clock.tp);
        let at = |t: f64| self.plan_foot_centre(leg, t);
        if clock.in_plan() {
            let dt = 1e-3;
            let (t_w, sigma, rate) = match self.swing_span(leg, tp) {
                Some((t0, d)) => {
                    let (sigma, rate) = swing_warp((tp - t0) / d, self.params.touchdown_ramp);
                    (t0 + sigma * d, sigma, rate)
                }
                None => (tp, swing_s, 1.0),
            };
            let lift = self.liftoff_offset[leg] * (1.0 - sigma);
            (
                at(t_w) + lift,
                (at((t_w + dt).min(t_end)) - at((t_w - dt).max(0.0))) / (2.0 * dt) * rate,
            )
        } else {
            let end = at(t_end);
            let floor = self.final_liftoff_z(leg) + self.model.legs[leg].foot_radius - 0.10;
            let z = (end.z - FINAL_DESCENT_SPEED * (clock.t_rel - t_end)).max(floor);
            let vz = if z > floor { -FINAL_DESCENT_SPEED } else { 0.0 };
            (Vector3::new(end.x, end.y, z), Vector3::new(0.0, 0.0, vz))
        }
    }

    /// The joint targets of a swing leg whose foot should be at `p_w` moving at `v_w` (world):
    /// IK relative to the hip in trunk axes (the velocity relative to the moving hip), the
    /// joint PD with gravity compensation; an unreachable target keeps the last angles.
    fn swing_targets(
        &mut self,
        leg: usize,
        obs: &Observation,
        m: &Measured,
        p_w: &Vector3<f64>,
        v_w: &Vector3<f64>,
    ) -> [JointTarget; 3] {
        let (rot, w) = (m.rot, m.w);
        let lm = &self.model.legs[leg];
        let q = leg_joints(&obs.q, LegId::ALL[leg]);
        let hip_w = obs.base_position + rot * lm.hip_position;
        let target = rot.transpose() * (p_w - hip_w);
        let v_hip = obs.base_linear_velocity + w.cross(&(rot * lm.hip_position));
        let v_rel = rot.transpose() * (v_w - v_hip) - (rot.transpose() * w).cross(&target);
        let qd_des = match lm.inverse_kinematics(&target) {
            Ok(qt) => {
                self.last_q[leg] = qt;
                lm.jacobian(&qt)
                    .try_inverse()
                    .map(|ji| ji * v_rel)
                    .unwrap_or_else(Vector3::zeros)
            }
            Err(_) => {
                self.faults.ik += 1;
                Vector3::zeros()
            }
        };
        let g = lm.gravity_torques(&q, &m.g_body);
        let q_des = self.last_q[leg];
        let p = &self.params;
        std::array::from_fn(|j| JointTarget {
            q_des: q_des[j],
            qd_des: qd_des[j],
            kp: p.swing_kp[j],
            kd: p.swing_kd[j],
            tau_ff: g[j],
        })
    }

    /// The joint commands of all legs: (4-44) with `forces` in stance, the swing references
    /// tracked in swing; and the desired feet and footholds (swing: the next planned contact)
    /// for the telemetry.
    fn leg_commands(
        &mut self,
        obs: &Observation,
        clock: &PlanClock,
        m: &Measured,
        modes: &Modes,
        feet_w: &[Vector3<f64>; NUM_LEGS],
        forces: &[Vector3<f64>; NUM_LEGS],
    ) -> (
        JointCommand,
        [Vector3<f64>; NUM_LEGS],
        [Vector3<f64>; NUM_LEGS],
    ) {
        let mut out = JointCommand::zero();
        let mut desired_feet = *feet_w;
        let mut footholds = *feet_w;
        for i in 0..NUM_LEGS {
            let targets: [JointTarget; 3] = if modes.mode[i] == LegMode::Stance {
                let q = leg_joints(&obs.q, LegId::ALL[i]);
                let f_body = m.rot.transpose() * forces[i];
                let tau = self.model.legs[i].stance_torques(&q, &m.g_body, &f_body);
                std::array::from_fn(|j| JointTarget::torque(tau[j]))
            } else {
                let (p_w, v_w) = self.swing_reference(i, clock, modes.swing_s[i]);
                desired_feet[i] = p_w;
                footholds[i] = self.plan_foot_centre(i, self.next_contact_time(i, clock.tp));
                self.swing_targets(i, obs, m, &p_w, &v_w)
            };
            out.joints[3 * i..3 * i + 3].copy_from_slice(&targets);
        }
        (out, desired_feet, footholds)
    }
}

impl Controller for PlanTracker {
    fn name(&self) -> &str {
        "plan_tracker"
    }

    fn reset(&mut self, obs: &Observation) -> Result<(), CtrlError> {
        obs.validate()
            .map_err(|e| CtrlError::Observation(e.to_string()))?;
        self.t0 = Some(obs.t);
        let com = obs.base_position + rot_of(obs) * self.model.com_body(&obs.q);
        let r0 = &self.plan.states[0];
        self.offset = Vector3::new(com.x - r0[0], com.y - r0[1], 0.0);
        self.swing_index = [None; NUM_LEGS];
        self.landed = [false; NUM_LEGS];
        for i in 0..NUM_LEGS {
            self.last_q[i] = leg_joints(&obs.q, LegId::ALL[i]);
        }
        Ok(())
    }

    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        let clock = self.begin_tick(t, obs)?;
        let measured = Measured::of(&self.model, obs);
        // The plan now, shifted to where the robot started.
        let reference = self.reference(&clock);
        // Feet and modes: the plan's schedule, early touch-downs, lift-off offsets.
        let feet_w = self.measure_feet(obs, &measured.rot);
        let modes = self.update_modes(&clock, &feet_w, obs);
        let stance = modes.stance();
        // The plan's wrench plus the base PD, distributed over the stance feet.
        let wrench = self.wrench(&clock, &measured, &reference);
        let (forces, qp_tick) = self.stance_forces(&clock, stance, &feet_w, &measured.com, &wrench);
        // Stance torques (4-44); swing feet along the plan's re-timed paths.
        let (out, desired_feet, footholds) =
            self.leg_commands(obs, &clock, &measured, &modes, &feet_w, &forces);

        let xy: [nalgebra::Vector2<f64>; NUM_LEGS] = std::array::from_fn(|i| feet_w[i].xy());
        self.telemetry = Telemetry {
            t,
            // The tracker's phase is each leg's swing progress (0 in stance).
            stride_phase: modes.swing_s,
            leg_mode: modes.mode,
            desired_com: reference.r,
            com: measured.com,
            desired_euler: reference.euler,
            desired_velocity: reference.v,
            wrench,
            qp_forces: forces,
            measured_forces: obs.foot_forces,
            footholds,
            desired_feet,
            qp: qp_tick,
            support_margin: crate::gait::support_margin(&xy, &stance, &measured.com.xy()),
        };
        Ok(out)
    }

    fn telemetry(&self) -> Option<&Telemetry> {
        Some(&self.telemetry)
    }

    fn faults(&self) -> FaultCounts {
        self.faults
    }
}
