//! Framework 2 of the thesis (section 4.3): motion planning and control by optimal force
//! distribution. Every tick ([`ForceDistributionController`]'s `update`, one named step each):
//!
//! 1. the gait scheduler (4.3.1) says which legs swing; legs in stance by the schedule that
//!    sense force are force-controlled, those that sense none (after a few ticks' debounce)
//!    move straight down until they do (4.3.4), swing legs are position-controlled (4.3.6) and
//!    switch to force control if they sense ground late in the swing (`early_touchdown`);
//! 2. a ground plane is fitted through the feet's last contact points; the pose finder
//!    (4-34)–(4-37) sets the desired trunk pose on it (roll and pitch following its slope by
//!    `follow_terrain`, 0 in the thesis);
//! 3. the virtual model (4-39), plus integral terms not in the thesis (`ki`), gives the wrench
//!    that would restore the pose; the QP (4-40)–(4-43) distributes it over the stance feet;
//! 4. (4-44) turns the forces into stance torques; the footstep planner (4-13)–(4-17) places
//!    every swing foot, the ellipse (4-18)–(4-33) takes it there, IK and the joint PD of
//!    Table 4-2 track it (4-38).
//!
//! Frames: the thesis's hip frames are aligned with the inertial frame. With a yaw-rate command
//! the robot turns, so argos uses the *heading frame*: world axes rotated by the trunk yaw,
//! origin at each hip. Gains act in the heading frame; the wrench is rotated back to the world
//! for the QP. Swing targets are level in the heading frame and rotated into the trunk frame
//! for IK, so a tilting trunk does not tilt the swing.

use std::time::Instant;

use argos_kin::{
    GRAVITY, JOINTS_PER_LEG, JointCommand, JointTarget, LegId, NUM_JOINTS, NUM_LEGS, Observation,
    RobotModel, Similarity, gravity_world, leg_joints, same_on_all_legs,
};
use nalgebra::{Matrix2, Matrix3, Rotation3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::ellipse::EllipseSwing;
use crate::footstep::{DEFAULT_ETA, foothold};
use crate::force_qp::{ForceDistribution, ForceQpParams};
use crate::gait::{GaitSchedule, LegPhase};
use crate::mpc::{ConvexMpc, ConvexMpcParams};
use crate::pose::desired_trunk_position;
use crate::telemetry::{FaultCounts, LegMode, QpTick, Telemetry};
use crate::vmc::{VmcGains, kff_x, virtual_wrench};
use crate::{Controller, CtrlError};

mod mpc_forces;

use mpc_forces::MpcForces;

/// The high-level command of 4.3 ((4-17), (4-37)): heading-frame velocities and yaw rate.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkCommand {
    /// Forward velocity v_x^d \[m/s\].
    pub vx: f64,
    /// Lateral velocity v_y^d (the thesis's v_z^d), positive to the left \[m/s\].
    pub vy: f64,
    /// Yaw rate ψ̇^d, positive counter-clockwise seen from above \[rad/s\].
    pub yaw_rate: f64,
}

impl WalkCommand {
    /// Forward walking at `vx`.
    pub fn forward(vx: f64) -> Self {
        WalkCommand {
            vx,
            ..Default::default()
        }
    }

    /// Rejects non-finite values and speeds beyond any walking robot's (|v| ≤ 3 m/s,
    /// |ψ̇| ≤ 3 rad/s): a bound on typing errors, not on what a robot can walk, which is
    /// measured (docs/controllers.md; the thesis recommends ≤ 0.9 m/s for framework 2).
    pub fn validate(&self) -> Result<(), CtrlError> {
        let ok = [self.vx, self.vy, self.yaw_rate]
            .iter()
            .all(|v| v.is_finite())
            && self.vx.abs() <= 3.0
            && self.vy.abs() <= 3.0
            && self.yaw_rate.abs() <= 3.0;
        if ok {
            Ok(())
        } else {
            Err(CtrlError::Parameter(format!(
                "walk command must be finite with |v_x|, |v_y| ≤ 3 m/s and |ψ̇| ≤ 3 rad/s, got {self:?}"
            )))
        }
    }
}

/// Parameters of framework 2; defaults from section 4.3.10 and Tables 4-2, 4-3, 4-4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForceDistributionParams {
    /// The gait (4.3.10: T = 0.8 s, T_sw = 0.3 s, the trot with all-stance phases of Fig. 4-11).
    pub gait: GaitSchedule,
    /// η of the footstep planner (4-16) (4.3.2: 1.2).
    pub eta: f64,
    /// Semi-minor axis of the swing ellipse b_ellipse \[m\] (4.3.10: 0.08 m).
    pub swing_height: f64,
    /// Swing PD K_P of (abad, hip, knee) \[N m/rad\]. Default 1000, 1000, 800; Table 4-2 has
    /// 1000, 100, 80 ([`ForceDistributionParams::table_4_2_swing_gains`]), which gives the 7 kg
    /// leg a natural frequency of about 8 rad/s, too slow for a 0.3 s swing: measured, the
    /// feet then land 8 cm (0.2 m/s) to 24 cm (0.9 m/s) behind the foothold and the robot falls
    /// at 0.9 m/s. With the defaults the landing error is 1–3 cm.
    pub swing_kp: [f64; JOINTS_PER_LEG],
    /// Swing PD K_D of (abad, hip, knee) \[N m s/rad\]. Default 90, 40, 30 (Table 4-2: 90, 10, 8).
    pub swing_kd: [f64; JOINTS_PER_LEG],
    /// Add the leg's gravity torques G(q) (4-48) to the swing PD as feed-forward. The thesis's
    /// (4-38) has none; with its soft hip and knee gains (100, 80 N m/rad) a swing leg then
    /// sags by about 0.1 rad, so argos compensates by default.
    pub swing_gravity_compensation: bool,
    /// Gains of the virtual model (4-39) (Table 4-4, in argos axes).
    pub vmc: VmcGains,
    /// The force-distribution QP (4-40) (Table 4-4 and 4.3.8).
    pub qp: ForceQpParams,
    /// Joint angles of the nominal stance \[rad\], index `3 * leg + joint` (Table 4-3: ab/ad 0°,
    /// hip −36°, knee 72° on every leg); sets the neutral foothold and the desired trunk height
    /// ("the torso's height at the nominal position", 4.3.5).
    pub nominal_stance: [f64; NUM_JOINTS],
    /// Scale of the forward feed-forward force k_ffx v_x^d of (4-39), (4-49) (1 for Argos: the
    /// thesis's 31.5 N; for another robot the mass ratio, [`ForceDistributionParams::for_robot`]).
    pub feed_forward_scale: f64,
    /// Speed of the straight-down motion of a foot that lost contact (4.3.4) \[m/s\]. The
    /// thesis gives no value; 0.3 m/s finds a ground 3 cm low within 0.1 s without a hard
    /// impact.
    pub recovery_speed: f64,
    /// Normal force above which a foot senses contact \[N\] (the QP's F_min is 2 N).
    pub contact_threshold: f64,
    /// Ticks without force before a stance foot counts as having lost contact (debounce of
    /// touch-down bounces).
    pub contact_loss_ticks: u32,
    /// Time all legs stand before the gait clock starts \[s\].
    pub settle_time: f64,
    /// Fraction of the swing after which a foot that senses force is taken as landed early and
    /// switched to force control for the rest of its swing (1 = never). Not in the thesis: its
    /// swing PD otherwise keeps pressing a foot that touched down early into the ground, an
    /// unplanned force that lifted the trunk by 10 cm in argos's first runs.
    pub early_touchdown: f64,
    /// Integral gains added to the virtual model (4-39), heading axes: on the velocity error
    /// (x, y) \[N/m\], the height error (z) \[N/(m s)\] and the roll, pitch, yaw errors
    /// \[N m/(rad s)\]. Not in the thesis (all 0 gives its controller). Two effects it does not
    /// cancel in argos's simulator, measured:
    /// - its k_ffx (4-49) makes the forward feed-forward a constant 31.5 N, tuned to Simscape's
    ///   gait losses; argos's losses are about a third of that at 0.4 m/s, so the thesis
    ///   controller alone overshoots the command by a third (0.54 m/s for 0.4);
    /// - the landing impulses of the 7 kg legs push the trunk up: with proportional height
    ///   control it settles 5 cm (0.4 m/s) to 9 cm (0.9 m/s) above the desired height (the thesis
    ///   saw the same, 4.3.10), stretching the legs out of reach at high speed.
    pub ki: [f64; 6],
    /// How much the desired trunk roll and pitch follow the ground plane fitted through the
    /// feet's last contact points (0: level trunk as in the thesis's flat-ground runs, 1:
    /// parallel to the ground). Measured at 0.3 m/s on 10°: 0 falls on the way down (a level
    /// trunk needs the downhill legs 7.5 cm longer than nominal, beyond their reach); 1 walks
    /// the ramps but falls at the crest of a hill, where the plane through the feet flips from
    /// +10° to −10° within a stride; 0.5 walks all three.
    pub follow_terrain: f64,
    /// Bound on each integral term \[N, N m\] (anti-windup).
    pub integral_limit: [f64; 6],
    /// The errors are clamped to ± these before they are integrated \[m/s, m/s, m, rad ×3\]
    /// (anti-windup): the integrals are for the small steady biases; a push's large transient
    /// error would otherwise wind them up and throw the robot back the other way (measured:
    /// −0.28 m/s sideways 2 s after a 150 N lateral push without the clamp).
    pub integral_error_band: [f64; 6],
}

impl Default for ForceDistributionParams {
    fn default() -> Self {
        ForceDistributionParams {
            gait: GaitSchedule {
                period: 0.8,
                swing_duration: 0.3,
                offsets: [0.0, 0.5, 0.5, 0.0],
            },
            eta: DEFAULT_ETA,
            swing_height: 0.08,
            swing_kp: [1000.0, 1000.0, 800.0],
            swing_kd: [90.0, 40.0, 30.0],
            swing_gravity_compensation: true,
            vmc: VmcGains::default(),
            qp: ForceQpParams::default(),
            nominal_stance: same_on_all_legs(0.0, (-36f64).to_radians(), 72f64.to_radians()),
            feed_forward_scale: 1.0,
            recovery_speed: 0.3,
            contact_threshold: 2.0,
            contact_loss_ticks: 3,
            settle_time: 0.2,
            early_touchdown: 0.6,
            ki: [300.0, 0.0, 600.0, 0.0, 200.0, 0.0],
            follow_terrain: 0.5,
            integral_limit: [150.0, 150.0, 150.0, 50.0, 50.0, 50.0],
            integral_error_band: [0.05, 0.05, 0.02, 0.02, 0.02, 0.02],
        }
    }
}

impl ForceDistributionParams {
    /// The parameters for `model`: Argos's defaults (tuned on the thesis's robot) carried over
    /// by dynamic similarity ([`Similarity`], λ the leg length ratio, μ the mass ratio, times
    /// √λ), so that a robot of another size trots as Argos does at the same Froude number:
    /// - the nominal stance is the robot's walking posture ([`RobotModel::walking_stance`]) and
    ///   the trunk height follows from it; the gait period, swing time and settle time scale with
    ///   √λ, the swing height with λ, the recovery speed with √λ;
    /// - the swing PD with the leg's own inertia ratio (μ_leg λ² over τ² and τ: the same
    ///   natural frequency in scaled time); the virtual model's force gains with μ (per metre
    ///   μ/λ, per m/s μ/√λ), its roll, pitch and yaw gains with the whole robot's moment of
    ///   inertia ratio about that axis over τ² and τ, the integral terms and bounds likewise;
    /// - the QP's F_min and the contact threshold with μ (F_max stays 3 m g, its default), the
    ///   forward feed-forward with μ.
    ///
    /// For Argos itself (the reference) the result is [`ForceDistributionParams::default`]. Every
    /// field can still be overridden (`argos walk --params FILE`).
    pub fn for_robot(model: &RobotModel) -> Result<Self, CtrlError> {
        let argos = RobotModel::argos().map_err(|e| CtrlError::Parameter(e.to_string()))?;
        let d = ForceDistributionParams::default();
        // For Argos every ratio is exactly 1 and its walking stance is Table 4-3's, so this is
        // `default()` bit for bit (tested), without a special case.
        let s = Similarity::between(&argos, model);
        let (tau, len) = (s.time(), s.length);
        let leg_mass = |m: &RobotModel| m.legs.iter().map(|l| l.mass()).sum::<f64>();
        let inertia = |m: &RobotModel| m.composite_inertial(&m.walking_stance).inertia.diagonal();
        // Joint stiffness of a swing leg: inertia (μ_leg λ²) over τ².
        let leg = leg_mass(model) / leg_mass(&argos) * len * len;
        let (leg_k, leg_d) = (leg / (tau * tau), leg / tau);
        // Trunk rotation about each axis (roll, pitch, yaw): the whole robot's moment of
        // inertia ratio about it, over τ² and τ (the same frequency and damping ratio in scaled
        // time).
        let rot = inertia(model).component_div(&inertia(&argos));
        let rot_k = rot / (tau * tau);
        let rot_d = rot / tau;
        let rot_i = rot / (tau * tau * tau);
        let (mu, force_per_m, force_per_mps) = (s.mass, s.linear_stiffness(), s.linear_damping());
        let kp_scale = [
            force_per_m,
            force_per_m,
            force_per_m,
            rot_k.x,
            rot_k.y,
            rot_k.z,
        ];
        let kd_scale = [
            force_per_mps,
            force_per_mps,
            force_per_mps,
            rot_d.x,
            rot_d.y,
            rot_d.z,
        ];
        // ki: on the velocity error (x, y: force per metre), height (force per m s), angles.
        let ki_scale = [
            force_per_m,
            force_per_m,
            force_per_m / tau,
            rot_i.x,
            rot_i.y,
            rot_i.z,
        ];
        let limit_scale = [mu, mu, mu, s.torque(), s.torque(), s.torque()];
        let band_scale = [s.speed(), s.speed(), len, 1.0, 1.0, 1.0];
        let scale6 = |v: [f64; 6], k: [f64; 6]| std::array::from_fn(|i| v[i] * k[i]);
        let p = ForceDistributionParams {
            gait: GaitSchedule {
                period: d.gait.period * tau,
                swing_duration: d.gait.swing_duration * tau,
                offsets: d.gait.offsets,
            },
            swing_height: d.swing_height * len,
            swing_kp: d.swing_kp.map(|k| k * leg_k),
            swing_kd: d.swing_kd.map(|k| k * leg_d),
            vmc: VmcGains {
                kp: scale6(d.vmc.kp, kp_scale),
                kd: scale6(d.vmc.kd, kd_scale),
                kff_y: d.vmc.kff_y * force_per_mps,
                kff_weight: d.vmc.kff_weight,
            },
            qp: ForceQpParams {
                f_min: d.qp.f_min * mu,
                ..d.qp
            },
            nominal_stance: model.walking_stance,
            feed_forward_scale: mu,
            recovery_speed: d.recovery_speed * s.speed(),
            contact_threshold: d.contact_threshold * mu,
            settle_time: d.settle_time * tau,
            ki: scale6(d.ki, ki_scale),
            integral_limit: scale6(d.integral_limit, limit_scale),
            integral_error_band: scale6(d.integral_error_band, band_scale),
            ..d
        };
        p.validate()?;
        Ok(p)
    }

    /// These parameters with the swing gains of Table 4-2 (hip 100/10, knee 80/8, abad 1000/90).
    pub fn table_4_2_swing_gains(self) -> Self {
        ForceDistributionParams {
            swing_kp: [1000.0, 100.0, 80.0],
            swing_kd: [90.0, 10.0, 8.0],
            ..self
        }
    }

    /// The thesis's controller as written: Table 4-2 swing gains, no integral terms, no
    /// gravity compensation in swing, no early touch-down, a level trunk
    /// (`assets/framework2-thesis.toml` holds the same for `argos walk --params`).
    pub fn thesis() -> Self {
        ForceDistributionParams {
            swing_gravity_compensation: false,
            early_touchdown: 1.0,
            ki: [0.0; 6],
            follow_terrain: 0.0,
            ..Self::default().table_4_2_swing_gains()
        }
    }

    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), CtrlError> {
        self.gait.validate()?;
        let finite = [
            self.eta,
            self.swing_height,
            self.feed_forward_scale,
            self.recovery_speed,
            self.contact_threshold,
            self.settle_time,
            self.early_touchdown,
            self.follow_terrain,
        ]
        .iter()
        .chain(&self.nominal_stance)
        .chain(&self.swing_kp)
        .chain(&self.swing_kd)
        .chain(&self.vmc.kp)
        .chain(&self.vmc.kd)
        .chain(&self.ki)
        .chain(&self.integral_limit)
        .chain(&self.integral_error_band)
        .all(|v| v.is_finite());
        let signs = self.swing_height >= 0.0
            && self.recovery_speed > 0.0
            && self.contact_threshold >= 0.0
            && self.settle_time >= 0.0
            && self.eta >= 0.0
            && (0.0..=1.0).contains(&self.follow_terrain)
            && self
                .ki
                .iter()
                .chain(&self.integral_limit)
                .all(|g| *g >= 0.0)
            && self
                .swing_kp
                .iter()
                .chain(&self.swing_kd)
                .chain(&self.vmc.kp)
                .chain(&self.vmc.kd)
                .all(|g| *g >= 0.0);
        if !(finite && signs) {
            return Err(CtrlError::Parameter(
                "framework-2 parameters must be finite; gains, heights, speeds and times ≥ 0"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// The feed-forward force k_ffx v_x^d of (4-39) with k_ffx of (4-49). (4-49) makes the product
/// 90 · 0.35 = 31.5 N for every v_x^d > 0 and is undefined at 0; argos ramps it linearly to 0
/// below 0.05 m/s and mirrors it for backward commands, so standing still gets no push.
pub fn forward_feed_forward(vx: f64) -> f64 {
    const RAMP: f64 = 0.05;
    let full = kff_x(RAMP.max(vx.abs())).expect("positive speed") * RAMP.max(vx.abs());
    full * (vx / RAMP).clamp(-1.0, 1.0)
}

#[derive(Debug, Clone, Copy)]
struct LegState {
    mode: LegMode,
    /// Foot at lift-off, relative to the hip in heading axes.
    swing_start: Vector3<f64>,
    /// Foot where the recovery began, relative to the hip in heading axes, and when.
    recovery_start: Vector3<f64>,
    recovery_t0: f64,
    no_force_ticks: u32,
    was_swing: bool,
    /// Time into the swing at the last tick (a smaller one starts a new swing) \[s\].
    swing_elapsed: f64,
    last_q: Vector3<f64>,
}

/// The framework-2 controller of thesis 4.3.
pub struct ForceDistributionController {
    params: ForceDistributionParams,
    model: RobotModel,
    qp: ForceDistribution,
    command: WalkCommand,
    /// Nominal foot (x, y) relative to each hip; nominal CoM height above the contact points.
    neutral: [Vector2<f64>; NUM_LEGS],
    com_height: f64,
    legs: [LegState; NUM_LEGS],
    t0: Option<f64>,
    last_t: f64,
    yaw_des: f64,
    /// Last contact point of each foot \[m\] (world).
    contacts: [Vector3<f64>; NUM_LEGS],
    /// Ground plane through them: z = z0 + gx (x − x0) + gy (y − y0).
    ground: GroundPlane,
    /// The integral terms of the wrench, heading axes \[N, N m\].
    integral: [f64; 6],
    telemetry: Telemetry,
    ik_faults: u64,
    recoveries: u64,
    qp_solves: u64,
    qp_failures: u64,
    /// The convex MPC in place of the virtual model and the force QP (an [`crate::MpcController`]).
    mpc: Option<Box<MpcForces>>,
    /// The gait now (the parameters' until [`ForceDistributionController::set_gait`]), the
    /// gait time its strides count from, and a gait to follow at a stride boundary.
    gait: GaitSchedule,
    gait_origin: f64,
    pending_gait: Option<(f64, GaitSchedule)>,
}

/// A ground plane z = z0 + gx (x − x0) + gy (y − y0) (world frame).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct GroundPlane {
    origin: Vector3<f64>,
    gradient: Vector2<f64>,
}

impl GroundPlane {
    /// Least-squares plane through four points; a degenerate set keeps the gradient level.
    fn fit(points: &[Vector3<f64>; NUM_LEGS]) -> GroundPlane {
        let origin = points.iter().sum::<Vector3<f64>>() / NUM_LEGS as f64;
        let (mut a, mut b) = (Matrix2::zeros(), Vector2::zeros());
        for p in points {
            let d = p - origin;
            a += d.xy() * d.xy().transpose();
            b += d.xy() * d.z;
        }
        let gradient = if a.determinant() > 1e-6 {
            a.try_inverse().map_or(Vector2::zeros(), |ai| ai * b)
        } else {
            Vector2::zeros()
        };
        GroundPlane { origin, gradient }
    }

    fn height(&self, xy: &Vector2<f64>) -> f64 {
        self.origin.z + self.gradient.dot(&(xy - self.origin.xy()))
    }
}

fn yaw_rotation(yaw: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).matrix()
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

impl ForceDistributionController {
    /// The controller for `model` with `params`, commanded `command`.
    pub fn new(
        model: RobotModel,
        params: ForceDistributionParams,
        command: WalkCommand,
    ) -> Result<Self, CtrlError> {
        params.validate()?;
        command.validate()?;
        let qp = ForceDistribution::new(&model, params.qp)?;
        let gait = params.gait.clone();
        let q0 = params.nominal_stance;
        let neutral = std::array::from_fn(|i| {
            let p = model.legs[i].foot_position(&leg_joints(&q0, LegId::ALL[i]));
            Vector2::new(p.x, p.y)
        });
        // Nominal CoM height above the ground: trunk level, the feet of the nominal stance on it.
        let com = model.com_body(&q0);
        let feet = model.foot_positions_body(&q0);
        let contact_z = feet
            .iter()
            .zip(&model.legs)
            .map(|(p, l)| p.z - l.foot_radius)
            .sum::<f64>()
            / NUM_LEGS as f64;
        let com_height = com.z - contact_z;
        let legs = std::array::from_fn(|i| LegState {
            mode: LegMode::Stance,
            swing_start: Vector3::zeros(),
            recovery_start: Vector3::zeros(),
            recovery_t0: 0.0,
            no_force_ticks: 0,
            was_swing: false,
            swing_elapsed: 0.0,
            last_q: leg_joints(&q0, LegId::ALL[i]),
        });
        Ok(ForceDistributionController {
            params,
            model,
            qp,
            command,
            neutral,
            com_height,
            legs,
            t0: None,
            last_t: 0.0,
            yaw_des: 0.0,
            contacts: [Vector3::zeros(); NUM_LEGS],
            ground: GroundPlane::default(),
            integral: [0.0; 6],
            telemetry: Telemetry::default(),
            ik_faults: 0,
            recoveries: 0,
            qp_solves: 0,
            qp_failures: 0,
            mpc: None,
            gait,
            gait_origin: 0.0,
            pending_gait: None,
        })
    }

    /// The same leg layer (gait, footholds, swing, stance torques, contact handling) with the
    /// stance forces from the convex MPC `mpc` instead of the virtual model and the force QP
    /// (which stays as the fallback when an MPC solve fails).
    pub(crate) fn with_mpc(
        model: RobotModel,
        params: ForceDistributionParams,
        mpc: ConvexMpcParams,
        command: WalkCommand,
    ) -> Result<Self, CtrlError> {
        let mpc = ConvexMpc::new(&model, &params.nominal_stance, mpc)?;
        let mut c = ForceDistributionController::new(model, params, command)?;
        c.mpc = Some(Box::new(MpcForces::new(mpc)));
        Ok(c)
    }

    /// The parameters.
    pub fn params(&self) -> &ForceDistributionParams {
        &self.params
    }

    /// The current command.
    pub fn command(&self) -> WalkCommand {
        self.command
    }

    /// Changes the command while walking (takes effect at the next tick).
    pub fn set_command(&mut self, command: WalkCommand) -> Result<(), CtrlError> {
        command.validate()?;
        self.command = command;
        Ok(())
    }

    /// The gait now.
    pub fn gait(&self) -> &GaitSchedule {
        &self.gait
    }

    /// Changes the gait while walking: `gait` takes over at the next stride boundary of the
    /// gait now (where no foot of a [`crate::Gait`] is in mid-swing), at once before the
    /// first tick. A later call replaces a change not yet made.
    pub fn set_gait(&mut self, gait: GaitSchedule) -> Result<(), CtrlError> {
        gait.validate()?;
        let Some(t0) = self.t0 else {
            self.gait = gait;
            self.gait_origin = 0.0;
            self.pending_gait = None;
            return Ok(());
        };
        let tg = (self.last_t - t0 - self.params.settle_time).max(0.0);
        let strides = ((tg - self.gait_origin) / self.gait.period - 1e-9)
            .ceil()
            .max(0.0);
        let at = self.gait_origin + strides * self.gait.period;
        self.pending_gait = Some((at, gait));
        Ok(())
    }

    /// Makes a pending gait change due at gait time `t_rel` − settle time.
    fn switch_gait(&mut self, t_rel: f64) {
        let tg = t_rel - self.params.settle_time;
        if let Some((at, _)) = &self.pending_gait
            && tg >= *at
        {
            let (at, next) = self.pending_gait.take().expect("checked");
            self.gait = next;
            self.gait_origin = at;
        }
    }

    /// The joint angles of the nominal stance (Table 4-3) for starting a run.
    pub fn initial_joint_angles(&self) -> [f64; NUM_JOINTS] {
        self.params.nominal_stance
    }

    /// Desired CoM height above the ground \[m\].
    pub fn com_height(&self) -> f64 {
        self.com_height
    }

    /// Times a swing or recovery target was out of reach and the leg kept its last angles.
    pub fn ik_faults(&self) -> u64 {
        self.ik_faults
    }

    /// Times a foot in stance by the schedule sensed no force and started the recovery (4.3.4).
    pub fn recoveries(&self) -> u64 {
        self.recoveries
    }

    /// QP solves so far.
    pub fn qp_solves(&self) -> u64 {
        self.qp_solves
    }

    /// The MPC and its last plan, for a controller built with one.
    pub(crate) fn mpc_plan(&self) -> Option<&ConvexMpc> {
        self.mpc.as_deref().map(|m| m.mpc())
    }

    /// The MPC's last plan as a [`crate::Prediction`] (None before its first solve).
    pub(crate) fn mpc_prediction(&self) -> Option<&crate::Prediction> {
        self.mpc.as_deref().and_then(|m| m.prediction())
    }

    /// QP solves that did not report solved (fallback forces used).
    pub fn qp_failures(&self) -> u64 {
        self.qp_failures
    }

    /// The phase of `leg` at controller time `t` (the gait starts after the settle time).
    fn leg_phase(&self, leg: usize, t_rel: f64) -> LegPhase {
        let tg = t_rel - self.params.settle_time;
        if tg < 0.0 {
            return LegPhase::Stance {
                s: 0.0,
                elapsed: t_rel,
            };
        }
        match &self.pending_gait {
            Some((at, next)) if tg >= *at => next.phase(leg, tg - at),
            _ => self.gait.phase(leg, tg - self.gait_origin),
        }
    }

    fn stride_phase(&self, leg: usize, t_rel: f64) -> f64 {
        let tg = (t_rel - self.params.settle_time).max(0.0) - self.gait_origin;
        let g = &self.gait;
        let ph = (tg / g.period - g.offsets[leg]).rem_euclid(1.0);
        // rem_euclid of a tiny negative number rounds to 1.0.
        if ph >= 1.0 { 0.0 } else { ph }
    }

    /// Joint target of a position-controlled leg whose foot should be at `p_h` moving at `v_h`
    /// (relative to the hip, heading axes).
    fn position_target(
        &mut self,
        leg: usize,
        q: &Vector3<f64>,
        p_h: &Vector3<f64>,
        v_h: &Vector3<f64>,
        to_trunk: &Matrix3<f64>,
        g_body: &Vector3<f64>,
    ) -> [JointTarget; JOINTS_PER_LEG] {
        let lm = &self.model.legs[leg];
        let target = to_trunk * p_h;
        let qd_des = match lm.inverse_kinematics(&target) {
            Ok(qt) => {
                self.legs[leg].last_q = qt;
                lm.jacobian(&qt)
                    .try_inverse()
                    .map(|ji| ji * (to_trunk * v_h))
                    .unwrap_or_else(Vector3::zeros)
            }
            Err(_) => {
                self.ik_faults += 1;
                Vector3::zeros()
            }
        };
        let q_des = self.legs[leg].last_q;
        let g = if self.params.swing_gravity_compensation {
            lm.gravity_torques(q, g_body)
        } else {
            Vector3::zeros()
        };
        std::array::from_fn(|j| JointTarget {
            q_des: q_des[j],
            qd_des: qd_des[j],
            kp: self.params.swing_kp[j],
            kd: self.params.swing_kd[j],
            tau_ff: g[j],
        })
    }
}

/// The trunk as measured in one tick, in the frames framework 2 works in.
struct Trunk {
    /// Trunk → world rotation.
    rot: Matrix3<f64>,
    /// Euler angles (roll, pitch, yaw) \[rad\].
    euler: Vector3<f64>,
    /// Heading → world rotation (the trunk's yaw).
    r_yaw: Matrix3<f64>,
    /// Heading → trunk rotation.
    to_trunk: Matrix3<f64>,
    /// Gravity in trunk axes \[m/s²\].
    g_body: Vector3<f64>,
    /// Whole-robot CoM (world) \[m\].
    com: Vector3<f64>,
    /// Base linear velocity (world) \[m/s\].
    v: Vector3<f64>,
    /// Base angular velocity (world) \[rad/s\].
    w: Vector3<f64>,
}

impl Trunk {
    fn measure(model: &RobotModel, obs: &Observation) -> Trunk {
        let rot = *obs.base_orientation.to_rotation_matrix().matrix();
        let euler = obs.base_euler();
        let r_yaw = yaw_rotation(euler.z);
        Trunk {
            rot,
            euler,
            r_yaw,
            to_trunk: rot.transpose() * r_yaw,
            g_body: rot.transpose() * gravity_world(),
            com: obs.base_position + rot * model.com_body(&obs.q),
            v: obs.base_linear_velocity,
            w: obs.base_angular_velocity,
        }
    }
}

/// The feet as measured in one tick: centres in the world and relative to their hips in
/// heading axes \[m\].
struct Feet {
    world: [Vector3<f64>; NUM_LEGS],
    heading: [Vector3<f64>; NUM_LEGS],
}

/// The desired motion of the trunk in one tick (4-34)–(4-37).
struct Desired {
    /// CoM position (world) \[m\].
    com: Vector3<f64>,
    /// Euler angles (roll, pitch, yaw) \[rad\].
    euler: Vector3<f64>,
    /// CoM velocity, heading axes and world \[m/s\].
    v_h: Vector3<f64>,
    v: Vector3<f64>,
    /// Angular velocity \[rad/s\].
    w: Vector3<f64>,
}

/// Where the gait is in one tick.
struct GaitNow {
    /// Time since the reset \[s\].
    t_rel: f64,
    /// Each leg's phase by the schedule.
    phases: [LegPhase; NUM_LEGS],
}

/// A swing foot in one tick, relative to its hip in heading axes: its foothold, and the swing
/// trajectory's position and velocity now \[m, m/s\].
struct SwingFoot {
    target: Vector3<f64>,
    p_h: Vector3<f64>,
    v_h: Vector3<f64>,
}

/// The joint commands of one tick and the feet they aim at (for the telemetry).
struct LegCommands {
    command: JointCommand,
    footholds: [Vector3<f64>; NUM_LEGS],
    desired_feet: [Vector3<f64>; NUM_LEGS],
}

/// The steps of one tick, in the order [`Controller::update`] runs them.
impl ForceDistributionController {
    /// Checks the inputs, resets at the first tick; the time since the reset and since the
    /// last tick \[s\].
    fn begin_tick(&mut self, t: f64, obs: &Observation) -> Result<(f64, f64), CtrlError> {
        if !t.is_finite() {
            return Err(CtrlError::Observation("time is not finite".into()));
        }
        obs.validate()
            .map_err(|e| CtrlError::Observation(e.to_string()))?;
        if self.t0.is_none() {
            self.reset(obs)?;
        }
        let t_rel = t - self.t0.expect("set above");
        let dt = (t - self.last_t).max(0.0);
        self.last_t = t;
        Ok((t_rel, dt))
    }

    /// Each foot's position by forward kinematics.
    fn measure_feet(&self, obs: &Observation, trunk: &Trunk) -> Feet {
        let mut feet = Feet {
            world: [Vector3::zeros(); NUM_LEGS],
            heading: [Vector3::zeros(); NUM_LEGS],
        };
        for i in 0..NUM_LEGS {
            let lm = &self.model.legs[i];
            let q = leg_joints(&obs.q, LegId::ALL[i]);
            let rel = trunk.rot * lm.foot_position(&q);
            feet.world[i] = obs.base_position + trunk.rot * lm.hip_position + rel;
            feet.heading[i] = trunk.r_yaw.transpose() * rel;
        }
        feet
    }

    /// Each leg's mode (4.3.4, 4.3.6): swing by the schedule (stance from an early touch-down
    /// on), stance while the foot senses force (after a debounce of `contact_loss_ticks`
    /// without), else recovery, moving straight down from where it lost the ground.
    fn update_leg_modes(
        &mut self,
        gait: &GaitNow,
        feet_h: &[Vector3<f64>; NUM_LEGS],
        obs: &Observation,
    ) {
        let p = &self.params;
        for i in 0..NUM_LEGS {
            let st = &mut self.legs[i];
            let force = obs.foot_forces[i].z;
            if let LegPhase::Swing { s, .. } = gait.phases[i] {
                let elapsed = match gait.phases[i] {
                    LegPhase::Swing { elapsed, .. } => elapsed,
                    LegPhase::Stance { .. } => 0.0,
                };
                // A new lift-off (also straight after another swing, at a gait change).
                if !st.was_swing || elapsed < st.swing_elapsed {
                    st.swing_start = feet_h[i];
                    st.mode = LegMode::Swing;
                }
                st.was_swing = true;
                st.swing_elapsed = elapsed;
                if st.mode == LegMode::Swing
                    && s >= p.early_touchdown
                    && force > p.contact_threshold
                {
                    st.mode = LegMode::Stance;
                    st.no_force_ticks = 0;
                }
                if st.mode == LegMode::Swing {
                    continue;
                }
            } else {
                st.was_swing = false;
            }
            if force > p.contact_threshold {
                st.mode = LegMode::Stance;
                st.no_force_ticks = 0;
            } else if st.mode == LegMode::Stance && st.no_force_ticks < p.contact_loss_ticks {
                st.no_force_ticks += 1;
            } else if st.mode != LegMode::Recovery {
                st.mode = LegMode::Recovery;
                st.recovery_start = feet_h[i];
                st.recovery_t0 = gait.t_rel;
                self.recoveries += 1;
            }
        }
    }

    /// The force-controlled legs.
    fn stance_legs(&self) -> [bool; NUM_LEGS] {
        std::array::from_fn(|i| self.legs[i].mode == LegMode::Stance)
    }

    /// The ground: a plane through the feet's last contact points (the stance feet's now).
    fn fit_ground(&mut self, stance: &[bool; NUM_LEGS], feet_w: &[Vector3<f64>; NUM_LEGS]) {
        for i in 0..NUM_LEGS {
            if stance[i] {
                self.contacts[i] =
                    feet_w[i] - Vector3::new(0.0, 0.0, self.model.legs[i].foot_radius);
            }
        }
        self.ground = GroundPlane::fit(&self.contacts);
    }

    /// The desired trunk motion: attitude following the ground plane by `follow_terrain`, the
    /// pose finder's position (4-34)–(4-36) at the nominal height above the ground, the
    /// commanded velocities (4-37).
    fn desired_motion(
        &self,
        feet_w: &[Vector3<f64>; NUM_LEGS],
        phases: &[LegPhase; NUM_LEGS],
        trunk: &Trunk,
    ) -> Desired {
        let (p, cmd) = (&self.params, self.command);
        let slope_h = trunk.r_yaw.fixed_view::<2, 2>(0, 0).transpose() * self.ground.gradient;
        let euler = Vector3::new(
            p.follow_terrain * slope_h.y.atan(),
            -p.follow_terrain * slope_h.x.atan(),
            self.yaw_des,
        );
        let xy: [Vector2<f64>; NUM_LEGS] = std::array::from_fn(|i| feet_w[i].xy());
        let pd_xy = desired_trunk_position(&xy, phases);
        let com = Vector3::new(
            pd_xy.x,
            pd_xy.y,
            self.ground.height(&trunk.com.xy()) + self.com_height,
        );
        let v_h = Vector3::new(cmd.vx, cmd.vy, 0.0);
        Desired {
            com,
            euler,
            v_h,
            v: trunk.r_yaw * v_h,
            w: Vector3::new(0.0, 0.0, cmd.yaw_rate),
        }
    }

    /// The virtual wrench (4-39) in heading axes plus the integral terms (updated after the
    /// settle time), rotated to the world: force \[N\] and torque about the CoM \[N m\].
    fn wrench(&mut self, d: &Desired, trunk: &Trunk, t_rel: f64, dt: f64) -> [f64; 6] {
        let (r_yaw, euler, cmd) = (trunk.r_yaw, trunk.euler, self.command);
        let pos_err = r_yaw.transpose() * (d.com - trunk.com);
        let vel_err = r_yaw.transpose() * (d.v - trunk.v);
        let euler_err = Vector3::new(
            d.euler.x - euler.x,
            d.euler.y - euler.y,
            wrap(self.yaw_des - euler.z),
        );
        let omega_err = r_yaw.transpose() * (d.w - trunk.w);
        let weight = self.model.total_mass() * GRAVITY;
        let fff = self.params.feed_forward_scale * forward_feed_forward(cmd.vx);
        let kffx = if cmd.vx != 0.0 { fff / cmd.vx } else { 0.0 };
        let wh = virtual_wrench(
            &self.params.vmc,
            kffx,
            &pos_err,
            &euler_err,
            &vel_err,
            &omega_err,
            &d.v_h,
            weight,
        );
        if t_rel >= self.params.settle_time {
            self.integrate(
                &[
                    vel_err.x,
                    vel_err.y,
                    pos_err.z,
                    euler_err.x,
                    euler_err.y,
                    euler_err.z,
                ],
                dt,
            );
        }
        let f_h = wh.fixed_rows::<3>(0)
            + Vector3::new(self.integral[0], self.integral[1], self.integral[2]);
        let t_h = wh.fixed_rows::<3>(3)
            + Vector3::new(self.integral[3], self.integral[4], self.integral[5]);
        let f_w = r_yaw * f_h;
        let t_w = r_yaw * t_h;
        [f_w.x, f_w.y, f_w.z, t_w.x, t_w.y, t_w.z]
    }

    /// One step of the wrench's integral terms on the errors `e` (clamped to the error band,
    /// the integrals to their limits).
    fn integrate(&mut self, e: &[f64; 6], dt: f64) {
        let p = &self.params;
        for k in 0..6 {
            let (lim, band) = (p.integral_limit[k], p.integral_error_band[k]);
            let ek = e[k].clamp(-band, band);
            self.integral[k] = (self.integral[k] + p.ki[k] * ek * dt).clamp(-lim, lim);
        }
    }

    /// The force-distribution QP (4-40)–(4-43): `wrench` over the stance feet (none if no foot
    /// is in stance).
    fn distribute(
        &mut self,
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
        let start = Instant::now();
        let sol = self.qp.solve(stance, &r, wrench);
        let tick = QpTick {
            solved: sol.solved,
            iterations: sol.iterations,
            solve_time: start.elapsed().as_secs_f64(),
        };
        self.qp_solves += 1;
        if !sol.solved {
            self.qp_failures += 1;
        }
        (sol.forces, Some(tick))
    }

    /// The joint commands of all legs: (4-44) with the QP's forces in stance, the swing and
    /// recovery feet tracked by IK and the joint PD (4-38).
    fn leg_commands(
        &mut self,
        obs: &Observation,
        trunk: &Trunk,
        feet_w: &[Vector3<f64>; NUM_LEGS],
        gait: &GaitNow,
        desired: &Desired,
        forces: &[Vector3<f64>; NUM_LEGS],
    ) -> Result<LegCommands, CtrlError> {
        let mut out = LegCommands {
            command: JointCommand::zero(),
            footholds: *feet_w,
            desired_feet: *feet_w,
        };
        for i in 0..NUM_LEGS {
            let q = leg_joints(&obs.q, LegId::ALL[i]);
            let hip_w = obs.base_position + trunk.rot * self.model.legs[i].hip_position;
            let targets = match self.legs[i].mode {
                LegMode::Stance => {
                    let f_body = trunk.rot.transpose() * forces[i];
                    let tau = self.model.legs[i].stance_torques(&q, &trunk.g_body, &f_body);
                    std::array::from_fn(|j| JointTarget::torque(tau[j]))
                }
                LegMode::Swing => {
                    let f = self.swing_foot(i, &gait.phases[i], &hip_w, trunk, desired)?;
                    out.footholds[i] = hip_w + trunk.r_yaw * f.target;
                    out.desired_feet[i] = hip_w + trunk.r_yaw * f.p_h;
                    self.position_target(i, &q, &f.p_h, &f.v_h, &trunk.to_trunk, &trunk.g_body)
                }
                LegMode::Recovery => {
                    let (ph, vh) = self.recovery_foot(i, gait.t_rel);
                    out.desired_feet[i] = hip_w + trunk.r_yaw * ph;
                    self.position_target(i, &q, &ph, &vh, &trunk.to_trunk, &trunk.g_body)
                }
            };
            out.command.joints[3 * i..3 * i + 3].copy_from_slice(&targets);
        }
        Ok(out)
    }

    /// A swing foot, relative to its hip at `hip_w` in heading axes: its foothold by the
    /// footstep planner (4-13)–(4-17) with the hip's velocity (turning moves the hips), on the
    /// ground plane, and the swing ellipse's (4-18)–(4-33) position and velocity now.
    fn swing_foot(
        &self,
        leg: usize,
        phase: &LegPhase,
        hip_w: &Vector3<f64>,
        trunk: &Trunk,
        d: &Desired,
    ) -> Result<SwingFoot, CtrlError> {
        let (p, lm) = (&self.params, &self.model.legs[leg]);
        let elapsed = match phase {
            LegPhase::Swing { elapsed, .. } => *elapsed,
            LegPhase::Stance { .. } => 0.0,
        };
        let (rot, r_yaw) = (trunk.rot, trunk.r_yaw);
        let v_hip = r_yaw.transpose() * (trunk.v + trunk.w.cross(&(rot * lm.hip_position)));
        let hip_h = r_yaw.transpose() * rot * lm.hip_position;
        let v_hip_des = d.v_h + d.w.cross(&hip_h);
        let h_hip = (hip_w.z - self.ground.height(&hip_w.xy())).max(0.1);
        let rf = foothold(
            &v_hip_des.xy(),
            &v_hip.xy(),
            self.gait.stance_duration(),
            h_hip,
            p.eta,
            GRAVITY,
        )?;
        let (tx, ty) = (self.neutral[leg].x + rf.x, self.neutral[leg].y + rf.y);
        let at = hip_w.xy() + (r_yaw * Vector3::new(tx, ty, 0.0)).xy();
        let target = Vector3::new(tx, ty, self.ground.height(&at) + lm.foot_radius - hip_w.z);
        let swing = EllipseSwing::new(
            self.legs[leg].swing_start,
            target,
            self.gait.swing_duration,
            p.swing_height,
        )?;
        let (p_h, v_h) = swing.sample(elapsed);
        Ok(SwingFoot { target, p_h, v_h })
    }

    /// A recovering foot (4.3.4), relative to its hip in heading axes: straight down from
    /// where it lost the ground at `recovery_speed`; position and velocity.
    fn recovery_foot(&self, leg: usize, t_rel: f64) -> (Vector3<f64>, Vector3<f64>) {
        let speed = self.params.recovery_speed;
        let down = speed * (t_rel - self.legs[leg].recovery_t0);
        let ph = self.legs[leg].recovery_start - Vector3::new(0.0, 0.0, down);
        (ph, Vector3::new(0.0, 0.0, -speed))
    }
}

impl Controller for ForceDistributionController {
    fn name(&self) -> &str {
        if self.mpc.is_some() {
            "mpc"
        } else {
            "force_distribution"
        }
    }

    fn reset(&mut self, obs: &Observation) -> Result<(), CtrlError> {
        obs.validate()
            .map_err(|e| CtrlError::Observation(e.to_string()))?;
        self.t0 = Some(obs.t);
        self.last_t = obs.t;
        self.yaw_des = obs.base_euler().z;
        let rot = *obs.base_orientation.to_rotation_matrix().matrix();
        for (i, lm) in self.model.legs.iter().enumerate() {
            let q = leg_joints(&obs.q, LegId::ALL[i]);
            let p = obs.base_position + rot * lm.foot_position_body(&q);
            self.contacts[i] = p - Vector3::new(0.0, 0.0, lm.foot_radius);
            self.legs[i].mode = LegMode::Stance;
            self.legs[i].was_swing = false;
            self.legs[i].swing_elapsed = 0.0;
            self.legs[i].no_force_ticks = 0;
            self.legs[i].last_q = q;
        }
        self.ground = GroundPlane::fit(&self.contacts);
        self.integral = [0.0; 6];
        self.gait = self.params.gait.clone();
        self.gait_origin = 0.0;
        self.pending_gait = None;
        if let Some(m) = &mut self.mpc {
            m.reset();
        }
        Ok(())
    }

    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        let (t_rel, dt) = self.begin_tick(t, obs)?;
        self.switch_gait(t_rel);
        let trunk = Trunk::measure(&self.model, obs);
        self.yaw_des = wrap(self.yaw_des + self.command.yaw_rate * dt);
        // Gait phase and contact: who swings, who stands, who lost the ground (4.3.1, 4.3.4).
        let feet = self.measure_feet(obs, &trunk);
        let gait = GaitNow {
            t_rel,
            phases: std::array::from_fn(|i| self.leg_phase(i, t_rel)),
        };
        self.update_leg_modes(&gait, &feet.heading, obs);
        let stance = self.stance_legs();
        // Pose finder (4-34)–(4-37) on the ground through the contacts.
        self.fit_ground(&stance, &feet.world);
        let desired = self.desired_motion(&feet.world, &gait.phases, &trunk);
        // Virtual model (4-39) and the force-distribution QP (4-40)–(4-43), or the MPC.
        let (wrench, qp_forces, qp_tick) = if self.mpc.is_some() {
            self.mpc_forces(obs, &trunk, &feet.world, &gait, &desired, stance, dt)
        } else {
            let wrench = self.wrench(&desired, &trunk, t_rel, dt);
            let (f, tick) = self.distribute(stance, &feet.world, &trunk.com, &wrench);
            (wrench, f, tick)
        };
        // Stance torques (4-44); footholds, swing ellipses and the joint PD (4-38).
        let legs = self.leg_commands(obs, &trunk, &feet.world, &gait, &desired, &qp_forces)?;

        let xy: [Vector2<f64>; NUM_LEGS] = std::array::from_fn(|i| feet.world[i].xy());
        self.telemetry = Telemetry {
            t,
            stride_phase: std::array::from_fn(|i| self.stride_phase(i, t_rel)),
            leg_mode: std::array::from_fn(|i| self.legs[i].mode),
            desired_com: desired.com,
            com: trunk.com,
            desired_euler: desired.euler,
            desired_velocity: desired.v,
            wrench,
            qp_forces,
            measured_forces: obs.foot_forces,
            footholds: legs.footholds,
            desired_feet: legs.desired_feet,
            qp: qp_tick,
            support_margin: crate::gait::support_margin(&xy, &stance, &trunk.com.xy()),
        };
        Ok(legs.command)
    }

    fn telemetry(&self) -> Option<&Telemetry> {
        Some(&self.telemetry)
    }

    fn faults(&self) -> FaultCounts {
        FaultCounts {
            ik: self.ik_faults,
            contact_recoveries: self.recoveries,
            qp_failures: self.qp_failures,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_argos_and_its_data_file_holds_table_4_3_once_more() {
        let argos = RobotModel::argos().unwrap();
        let d = ForceDistributionParams::default();
        // Table 4-3's stance is written here and in assets/argos.toml: they must agree.
        assert_eq!(d.nominal_stance, argos.walking_stance);
        assert_eq!(ForceDistributionParams::for_robot(&argos).unwrap(), d);
        let go1 = RobotModel::named("go1").unwrap();
        let p = ForceDistributionParams::for_robot(&go1).unwrap();
        assert_eq!(p.nominal_stance, go1.walking_stance);
        let s = argos_kin::Similarity::between(&argos, &go1);
        assert!((p.gait.period - d.gait.period * s.time()).abs() < 1e-12);
        assert!((p.swing_height - d.swing_height * s.length).abs() < 1e-12);
        assert!((p.qp.f_min - d.qp.f_min * s.mass).abs() < 1e-12);
    }

    #[test]
    fn feed_forward_of_4_49_is_31_5_newton() {
        for v in [0.2, 0.35, 0.5, 0.9] {
            assert!((forward_feed_forward(v) - 31.5).abs() < 1e-9);
        }
        assert_eq!(forward_feed_forward(0.0), 0.0);
        assert!((forward_feed_forward(-0.4) + 31.5).abs() < 1e-9);
        assert!((forward_feed_forward(0.025) - 15.75).abs() < 1e-9);
    }

    #[test]
    fn bad_commands_and_parameters_are_typed_errors() {
        let m = RobotModel::argos().unwrap();
        let p = ForceDistributionParams::default();
        assert!(
            ForceDistributionController::new(m.clone(), p.clone(), WalkCommand::forward(f64::NAN))
                .is_err()
        );
        let mut c =
            ForceDistributionController::new(m.clone(), p.clone(), WalkCommand::forward(0.4))
                .unwrap();
        assert!(c.set_command(WalkCommand::forward(9.0)).is_err());
        assert_eq!(c.command().vx, 0.4);
        let bad = ForceDistributionParams {
            recovery_speed: 0.0,
            ..p
        };
        assert!(ForceDistributionController::new(m, bad, WalkCommand::default()).is_err());
    }

    #[test]
    fn standing_on_four_feet_gives_the_statics_torques() {
        // The robot at rest in the Table 4-3 stance at its desired height, all feet loaded,
        // during the settle time: the wrench is m g straight up, the QP's min-norm forces are
        // the statics' and (4-44) gives the statics' torques (argos-kin's solve_statics, an
        // independent least-norm solution).
        let m = RobotModel::argos().unwrap();
        let mut c = ForceDistributionController::new(
            m.clone(),
            ForceDistributionParams::default(),
            WalkCommand::default(),
        )
        .unwrap();
        let q = c.initial_joint_angles();
        let st = argos_kin::solve_statics(&m, &q, [true; NUM_LEGS]).unwrap();
        assert!((c.com_height() - st.com_height).abs() < 1e-12);
        let mut obs = Observation::at_rest();
        obs.q = q;
        obs.base_position = Vector3::new(0.0, 0.0, st.trunk_height);
        for i in 0..NUM_LEGS {
            obs.foot_forces[i] = st.legs[i].force;
            obs.contact[i] = true;
        }
        c.reset(&obs).unwrap();
        let cmd = c.update(0.0, &obs).unwrap();
        let tel = c.telemetry().unwrap();
        let w = tel.wrench;
        assert!(w[0].abs() + w[1].abs() < 1e-9 && w[3..].iter().all(|v| v.abs() < 1e-9));
        assert!((w[2] - st.weight).abs() < 1e-9, "{w:?}");
        for i in 0..NUM_LEGS {
            assert_eq!(tel.leg_mode[i], LegMode::Stance);
            assert!(
                (tel.qp_forces[i] - st.legs[i].force).norm() < 0.01,
                "{i}: {:?} vs {:?}",
                tel.qp_forces[i],
                st.legs[i].force
            );
            for j in 0..3 {
                let tau = cmd.joints[3 * i + j].tau_ff;
                assert!(
                    (tau - st.legs[i].torques[j]).abs() < 0.01,
                    "leg {i} joint {j}: {tau} vs {}",
                    st.legs[i].torques[j]
                );
                assert_eq!(cmd.joints[3 * i + j].kp, 0.0);
            }
        }
    }

    #[test]
    fn the_thesis_preset_file_is_the_thesis_preset() {
        let text = include_str!("../../../../assets/framework2-thesis.toml");
        let p: ForceDistributionParams = toml::from_str(text).unwrap();
        assert_eq!(p, ForceDistributionParams::thesis());
        assert!(toml::from_str::<ForceDistributionParams>("no_such_gain = 1.0").is_err());
    }

    #[test]
    fn ground_plane_through_four_contacts() {
        let plane = |x: f64, y: f64| 0.1 + 0.176 * x - 0.05 * y;
        let pts = [(0.4, 0.25), (0.45, -0.22), (-0.42, 0.2), (-0.4, -0.26)]
            .map(|(x, y)| Vector3::new(x, y, plane(x, y)));
        let g = GroundPlane::fit(&pts);
        assert!((g.gradient - Vector2::new(0.176, -0.05)).norm() < 1e-12);
        assert!((g.height(&Vector2::new(1.0, 2.0)) - plane(1.0, 2.0)).abs() < 1e-12);
        // Degenerate (all on a line): level, through their mean height.
        let line = [0.0, 0.1, 0.2, 0.3].map(|x| Vector3::new(x, 0.0, x));
        assert_eq!(GroundPlane::fit(&line).gradient, Vector2::zeros());
    }
}
