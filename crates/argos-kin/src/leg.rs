//! Leg kinematics for any leg chain of three revolute joints: forward kinematics, the geometric
//! Jacobian, J̇q̇, the frames of the chain, and the leg's gravity torques G(q) (4-45)–(4-48) and
//! stance torques τ = G(q) − JᵀF (4-44). Inverse kinematics is in [`crate::ik`].
//!
//! Joint vectors are `[abad, hip, knee]` (thesis `[th3, th1, th2]` on Argos). Positions are in
//! the leg's hip frame (see [`LegModel`]) unless a name says otherwise. Joint `k`'s frame is its
//! parent body's frame moved by the joint origin; its body is that frame turned by q_k about the
//! joint axis, so that a point of the foot is
//!
//! ```text
//! p(q) = T₀ R(a₀, q₀) T₁ R(a₁, q₁) T₂ R(a₂, q₂) · foot
//! ```
//!
//! For Argos this is the thesis's (2-6)–(2-9); [`crate::thesis`] keeps those formulas and the
//! tests that the two agree.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result};
use crate::ids::{JOINTS_PER_LEG, LegJoint};
use crate::model::{ChainJoint, KneeBend, LegGeometry, LegModel};

/// Frames of one leg at a configuration, all in the hip frame (origin at the ab/ad joint,
/// axes parallel to the trunk frame), as returned by [`LegModel::frames`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegFrames {
    /// Joint origins (abad, hip, knee) \[m\]; the abad origin is the hip frame's origin (zero).
    pub joint_origins: [Vector3<f64>; 3],
    /// Unit joint axes (abad, hip, knee), pointing so that a positive joint angle is a
    /// right-handed rotation about them.
    pub joint_axes: [Vector3<f64>; 3],
    /// Rotations body frame → hip frame of the moving bodies (abad, thigh, calf).
    pub link_rotations: [Matrix3<f64>; 3],
    /// Body centres of mass (abad, thigh, calf) \[m\].
    pub link_coms: [Vector3<f64>; 3],
    /// Foot-sphere centre \[m\] (equal to [`LegModel::foot_position`]).
    pub foot: Vector3<f64>,
}

/// Rotation by `angle` about the unit `axis`.
pub(crate) fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Unit::new_unchecked(*axis), angle).matrix()
}

pub(crate) fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + two_pi
    } else {
        w
    }
}

impl LegGeometry {
    /// What the chain `joints` with the foot centre `foot` (in the calf frame) reduces to.
    pub fn of(joints: &[ChainJoint; JOINTS_PER_LEG], foot: &Vector3<f64>) -> LegGeometry {
        let (mut rot, mut origin) = (Matrix3::identity(), Vector3::zeros());
        let mut axes = [Vector3::zeros(); JOINTS_PER_LEG];
        let mut points = [Vector3::zeros(); JOINTS_PER_LEG];
        for (k, j) in joints.iter().enumerate() {
            origin += rot * j.origin;
            rot *= j.rotation;
            axes[k] = rot * j.axis;
            points[k] = origin;
        }
        let foot_zero = origin + rot * foot;
        let u = axes[1];
        let planar_proj = |v: Vector3<f64>| v - u * u.dot(&v);
        let a = planar_proj(points[2] - points[1]);
        let b = planar_proj(foot_zero - points[2]);
        let knee_axis_sign = if axes[2].dot(&u) >= 0.0 { 1.0 } else { -1.0 };
        let straight = u.dot(&b.cross(&a)).atan2(b.dot(&a));
        LegGeometry {
            l1: a.norm(),
            l2: b.norm(),
            l3: u.dot(&foot_zero).abs(),
            knee_straight: wrap_angle(knee_axis_sign * straight),
            abad_axis: axes[0],
            hip_axis: u,
            hip_point: points[1],
            knee_point: points[2],
            knee_axis_sign,
            foot_zero,
            planar: axes[2].cross(&u).norm() < 1e-9 && axes[0].cross(&u).norm() > 1e-6,
        }
    }
}

impl LegModel {
    /// +1 for left legs, −1 for right legs.
    pub fn side(&self) -> f64 {
        self.id.side_sign()
    }

    /// Thigh length l₁ (hip axis to knee axis) \[m\].
    pub fn l1(&self) -> f64 {
        self.geometry.l1
    }

    /// Calf length l₂ (knee axis to foot centre) \[m\].
    pub fn l2(&self) -> f64 {
        self.geometry.l2
    }

    /// Lateral offset l₃ of the leg plane from the ab/ad axis \[m\].
    pub fn l3(&self) -> f64 {
        self.geometry.l3
    }

    /// The knee angle of the stretched leg (thesis θ for Argos, whose th2eq = knee − θ).
    pub fn knee_offset(&self) -> f64 {
        self.geometry.knee_straight
    }

    /// th2eq = knee − θ, the knee's bend from the stretched leg that the thesis's formulas use.
    pub fn knee_equivalent(&self, knee: f64) -> f64 {
        knee - self.geometry.knee_straight
    }

    /// Foot centre in the hip frame.
    pub fn foot_position(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let (mut rot, mut origin) = (Matrix3::identity(), Vector3::zeros());
        for (k, j) in self.joints.iter().enumerate() {
            origin += rot * j.origin;
            rot = rot * j.rotation * axis_rotation(&j.axis, q[k]);
        }
        origin + rot * self.foot
    }

    /// Foot centre in the trunk (body) frame.
    pub fn foot_position_body(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.hip_position + self.foot_position(q)
    }

    /// Geometric Jacobian ∂p/∂q, columns (abad, hip, knee), hip/body-frame axes: column k is
    /// the joint axis crossed with the lever from the joint to the foot.
    pub fn jacobian(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let f = self.frames(q);
        Matrix3::from_fn(|r, k| f.joint_axes[k].cross(&(f.foot - f.joint_origins[k]))[r])
    }

    /// Foot velocity J q̇ in the hip frame.
    pub fn foot_velocity(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        self.jacobian(q) * qd
    }

    /// The velocity-product term J̇ q̇ of the foot acceleration (2-14): a = J q̈ + J̇ q̇.
    ///
    /// With ωₖ the joint axes, oₖ their origins and p the foot: ṗ = Σ ωₖ q̇ₖ × (p − oₖ), and
    /// d/dt at q̈ = 0 gives Σ q̇ₖ (ω̇ₖ × (p − oₖ) + ωₖ × (ṗ − ȯₖ)) with ω̇ₖ = Ωₖ₋₁ × ωₖ and
    /// ȯₖ = Σ_{j<k} q̇ⱼ ωⱼ × (oₖ − oⱼ), Ωₖ₋₁ the angular velocity of joint k's parent body.
    pub fn jdot_qdot(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        let f = self.frames(q);
        let p_dot = self.jacobian(q) * qd;
        let mut acc = Vector3::zeros();
        let mut omega = Vector3::zeros();
        for k in 0..JOINTS_PER_LEG {
            let o_dot = (0..k).fold(Vector3::zeros(), |s, j| {
                s + qd[j] * f.joint_axes[j].cross(&(f.joint_origins[k] - f.joint_origins[j]))
            });
            let w_dot = omega.cross(&f.joint_axes[k]);
            acc += qd[k]
                * (w_dot.cross(&(f.foot - f.joint_origins[k]))
                    + f.joint_axes[k].cross(&(p_dot - o_dot)));
            omega += qd[k] * f.joint_axes[k];
        }
        acc
    }

    /// Checks `q` against the URDF joint limits.
    pub fn check_limits(&self, q: &Vector3<f64>) -> Result<()> {
        for j in LegJoint::ALL {
            let lim = &self.limits[j.index()];
            if !lim.contains(q[j.index()]) {
                return Err(KinError::JointLimit {
                    leg: self.id,
                    joint: j,
                    angle: q[j.index()],
                    lower: lim.lower,
                    upper: lim.upper,
                });
            }
        }
        Ok(())
    }

    /// Joint origins, axes, body rotations and body CoMs at `q`, by composing the chain.
    pub fn frames(&self, q: &Vector3<f64>) -> LegFrames {
        let (mut rot, mut origin) = (Matrix3::identity(), Vector3::zeros());
        let mut origins = [Vector3::zeros(); 3];
        let mut axes = [Vector3::zeros(); 3];
        let mut rotations = [Matrix3::identity(); 3];
        for (k, j) in self.joints.iter().enumerate() {
            origin += rot * j.origin;
            let joint_frame = rot * j.rotation;
            axes[k] = joint_frame * j.axis;
            rot = joint_frame * axis_rotation(&j.axis, q[k]);
            origins[k] = origin;
            rotations[k] = rot;
        }
        LegFrames {
            joint_origins: origins,
            joint_axes: axes,
            link_rotations: rotations,
            link_coms: std::array::from_fn(|k| origins[k] + rotations[k] * self.links[k].com),
            foot: origin + rot * self.foot,
        }
    }

    /// The knee's bend that its limits allow, if they allow only one: the limit range lies on
    /// one side of the stretched knee (for every 2π turn of it).
    pub fn knee_bend_from_limits(&self) -> Option<KneeBend> {
        let lim = &self.limits[LegJoint::Knee.index()];
        let straight = self.geometry.knee_straight;
        let two_pi = 2.0 * std::f64::consts::PI;
        let k_lo = ((lim.lower - straight) / two_pi).floor() as i64;
        let k_hi = ((lim.upper - straight) / two_pi).ceil() as i64;
        let inside = (k_lo..=k_hi).any(|k| {
            let s = straight + two_pi * k as f64;
            s > lim.lower + 1e-9 && s < lim.upper - 1e-9
        });
        if inside {
            return None;
        }
        let bend = wrap_angle(0.5 * (lim.lower + lim.upper) - straight);
        Some(self.bend_of_sign(bend.signum()))
    }

    /// Which way the knee bends when it turns from the stretched angle by an angle of `sign`.
    pub(crate) fn bend_of_sign(&self, sign: f64) -> KneeBend {
        let g = &self.geometry;
        let knee = g.knee_straight + sign * 0.5;
        let foot = self.foot_position(&Vector3::new(0.0, 0.0, knee));
        let line = foot - g.hip_point;
        let forward = line.cross(&Vector3::y());
        if (g.knee_point - g.hip_point).dot(&forward) < 0.0 {
            KneeBend::Backward
        } else {
            KneeBend::Forward
        }
    }

    /// +1 if this leg's knee bends by turning its joint positively from the stretched angle.
    pub fn bend_sign(&self) -> f64 {
        if self.bend_of_sign(1.0) == self.knee_bend {
            1.0
        } else {
            -1.0
        }
    }

    /// The foot centre (hip frame) of the standing posture: in the leg plane at zero ab/ad,
    /// below the hip axis by `extension` (l₁ + l₂).
    pub fn standing_foot(&self, extension: f64) -> Vector3<f64> {
        let g = &self.geometry;
        let u = g.hip_axis;
        let on_axis = g.hip_point + u * u.dot(&(g.foot_zero - g.hip_point));
        on_axis - Vector3::z() * extension * (g.l1 + g.l2)
    }

    /// Gravity torques G(q) = ∂U/∂q (4-45)–(4-48) of the leg's own links, for gravity
    /// `gravity_hip` \[m/s²\] expressed in the hip (trunk) frame, e.g. (0, 0, −9.81) for a level
    /// trunk. Valid for any link CoM, not only CoMs on the link axes as (4-47) assumes.
    pub fn gravity_torques(&self, q: &Vector3<f64>, gravity_hip: &Vector3<f64>) -> Vector3<f64> {
        let f = self.frames(q);
        let mut tau = Vector3::zeros();
        for j in 0..3 {
            for k in j..3 {
                let dc = f.joint_axes[j].cross(&(f.link_coms[k] - f.joint_origins[j]));
                tau[j] -= self.links[k].mass * gravity_hip.dot(&dc);
            }
        }
        tau
    }

    /// Stance joint torques (4-44): τ = G(q) − Jᵀ F, with F the ground reaction force on the
    /// foot \[N\], in the hip (trunk) frame.
    pub fn stance_torques(
        &self,
        q: &Vector3<f64>,
        gravity_hip: &Vector3<f64>,
        foot_force: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.gravity_torques(q, gravity_hip) - self.jacobian(q).transpose() * foot_force
    }

    /// Mass of the leg \[kg\].
    pub fn mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::LegId;
    use crate::model::RobotModel;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    fn random_q(leg: &LegModel, rng: &mut StdRng) -> Vector3<f64> {
        Vector3::from_fn(|j, _| {
            let l = leg.limits[j];
            rng.random_range(l.lower..l.upper)
        })
    }

    #[test]
    fn analytic_fk_matches_chain_composition() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(1);
        for leg in &model.legs {
            for _ in 0..200 {
                let q = random_q(leg, &mut rng);
                assert!((leg.foot_position(&q) - leg.frames(&q).foot).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn jacobian_and_jdot_match_finite_differences() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(2);
        let h = 1e-6;
        for leg in &model.legs {
            for _ in 0..200 {
                let q = random_q(leg, &mut rng);
                let qd = Vector3::from_fn(|_, _| rng.random_range(-5.0..5.0));
                let j = leg.jacobian(&q);
                let mut j_fd = Matrix3::zeros();
                for k in 0..3 {
                    let mut dq = Vector3::zeros();
                    dq[k] = h;
                    let col =
                        (leg.foot_position(&(q + dq)) - leg.foot_position(&(q - dq))) / (2.0 * h);
                    j_fd.set_column(k, &col);
                }
                let rel = (j - j_fd).norm() / j.norm();
                assert!(rel < 1e-6, "{}: J rel err {rel}", leg.id);
                // J̇q̇ = d/dt (J q̇) along q(t) = q + t q̇.
                let ht = 1e-6;
                let jd_fd = (leg.jacobian(&(q + qd * ht)) * qd - leg.jacobian(&(q - qd * ht)) * qd)
                    / (2.0 * ht);
                let jd = leg.jdot_qdot(&q, &qd);
                let rel = (jd - jd_fd).norm() / jd.norm().max(1e-9);
                assert!(rel < 1e-6, "{}: Jdot qdot rel err {rel}", leg.id);
            }
        }
    }

    #[test]
    fn jacobian_columns_are_axis_cross_lever() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(3);
        for leg in &model.legs {
            let q = random_q(leg, &mut rng);
            let f = leg.frames(&q);
            let j = leg.jacobian(&q);
            for k in 0..3 {
                let col = f.joint_axes[k].cross(&(f.foot - f.joint_origins[k]));
                assert!((j.column(k) - col).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn ik_round_trip_on_random_reachable_targets() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(4);
        for leg in &model.legs {
            let mut worst: f64 = 0.0;
            for _ in 0..2000 {
                let q = random_q(leg, &mut rng);
                let p = leg.foot_position(&q);
                let q_ik = leg
                    .inverse_kinematics(&p)
                    .unwrap_or_else(|e| panic!("{e} for q = {q:?}"));
                worst = worst.max((leg.foot_position(&q_ik) - p).norm());
                leg.check_limits(&q_ik).unwrap();
            }
            assert!(worst < 1e-9, "{}: worst FK∘IK error {worst}", leg.id);
        }
    }

    #[test]
    fn ik_recovers_the_thesis_stance_and_mirrors_sides() {
        let model = RobotModel::argos().unwrap();
        let q = Vector3::new(
            0.1,
            -std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
        );
        for leg in &model.legs {
            let q_ik = leg.inverse_kinematics(&leg.foot_position(&q)).unwrap();
            assert!((q_ik - q).norm() < 1e-10, "{}: {q_ik:?}", leg.id);
        }
        // Left and right feet are mirror images in y; positive abad moves both feet outward.
        let pl = model.leg(LegId::FL).foot_position(&q);
        let pr = model.leg(LegId::FR).foot_position(&q);
        assert!(
            (pl.x - pr.x).abs() < 1e-12
                && (pl.y + pr.y).abs() < 1e-12
                && (pl.z - pr.z).abs() < 1e-12
        );
        let q0 = Vector3::new(0.0, q[1], q[2]);
        assert!(pl.y > model.leg(LegId::FL).foot_position(&q0).y);
        // Positive hip moves the foot forward, thesis (2-6).
        let qf = Vector3::new(0.0, q[1] + 0.1, q[2]);
        assert!(
            model.leg(LegId::FL).foot_position(&qf).x > model.leg(LegId::FL).foot_position(&q0).x
        );
    }

    #[test]
    fn ik_errors_are_typed() {
        let model = RobotModel::argos().unwrap();
        let leg = model.leg(LegId::RR);
        let far = Vector3::new(0.0, -leg.l3(), -(leg.l1() + leg.l2()) - 0.01);
        assert!(matches!(
            leg.inverse_kinematics(&far),
            Err(KinError::Unreachable { .. })
        ));
        let inside = Vector3::new(0.0, -0.05, 0.0);
        assert!(matches!(
            leg.inverse_kinematics(&inside),
            Err(KinError::Unreachable { .. })
        ));
        let folded = Vector3::new(0.0, -leg.l3(), -0.1);
        assert!(matches!(
            leg.inverse_kinematics(&folded),
            Err(KinError::Unreachable { .. })
        ));
        let nan = Vector3::new(f64::NAN, 0.0, -0.8);
        assert!(matches!(
            leg.inverse_kinematics(&nan),
            Err(KinError::NonFinite { .. })
        ));
        // Reachable in space but only with the abduction far outside its ±35° range.
        let sideways = Vector3::new(0.0, -leg.l3() - 0.8, -0.2);
        assert!(matches!(
            leg.inverse_kinematics(&sideways),
            Err(KinError::JointLimit { .. })
        ));
    }

    #[test]
    fn gravity_torques_match_the_potential_energy_gradient() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(5);
        let g = Vector3::new(0.3, -1.2, -9.7);
        for leg in &model.legs {
            let q = random_q(leg, &mut rng);
            let energy = |q: &Vector3<f64>| -> f64 {
                let f = leg.frames(q);
                (0..3)
                    .map(|k| -leg.links[k].mass * g.dot(&f.link_coms[k]))
                    .sum()
            };
            let h = 1e-6;
            let tau = leg.gravity_torques(&q, &g);
            for k in 0..3 {
                let mut dq = Vector3::zeros();
                dq[k] = h;
                let fd = (energy(&(q + dq)) - energy(&(q - dq))) / (2.0 * h);
                assert!(
                    (tau[k] - fd).abs() < 1e-6,
                    "{} joint {k}: {} vs {fd}",
                    leg.id,
                    tau[k]
                );
            }
        }
    }

    /// (4-48) written out as the thesis prints it, in its own joint names, for CoMs on the link
    /// axes (as assets/argos.urdf has them) and a level trunk.
    #[test]
    fn gravity_torques_match_thesis_4_48() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(6);
        let g = 9.81;
        for leg in &model.legs {
            let (m3, m1, m2) = (leg.links[0].mass, leg.links[1].mass, leg.links[2].mass);
            let l3c = leg.links[0].com.y.abs();
            let l1c = -leg.links[1].com.z;
            let l2c = -leg.links[2].com.z;
            let (l1, l3) = (leg.l1(), leg.l3());
            for _ in 0..50 {
                let q = random_q(leg, &mut rng);
                let (q3, q1, q2) = (q[0], q[1], leg.knee_equivalent(q[2]));
                let g1 = (m1 * g * l1c * q1.sin()
                    + m2 * g * (l1 * q1.sin() + l2c * (q1 + q2).sin()))
                    * q3.cos();
                let g2 = m2 * g * l2c * (q1 + q2).sin() * q3.cos();
                let g3 = (m1 * g * l1c * q1.cos()
                    + m2 * g * (l1 * q1.cos() + l2c * (q1 + q2).cos()))
                    * q3.sin()
                    + g * ((m1 + m2) * l3 + m3 * l3c) * q3.cos();
                let tau = leg.gravity_torques(&q, &Vector3::new(0.0, 0.0, -g));
                let thesis = Vector3::new(g3, g1, g2);
                assert!(
                    (tau - thesis).norm() < 1e-10,
                    "{}: {tau:?} vs {thesis:?}",
                    leg.id
                );
            }
        }
    }
}
