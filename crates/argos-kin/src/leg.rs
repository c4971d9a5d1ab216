//! Leg kinematics of thesis section 2.2 in argos axes: forward kinematics (2-6)–(2-9), the
//! geometric Jacobian (2-12), J̇q̇ of (2-14), inverse kinematics (2-15)–(2-18), and the leg's
//! gravity torques G(q) (4-45)–(4-48) and stance torques τ = G(q) − JᵀF (4-44).
//!
//! Joint vectors are `[abad, hip, knee]` = thesis `[th3, th1, th2]`, with th2eq = knee − θ.
//! Positions are in the leg's hip frame (see [`LegModel`]) unless a name says otherwise.
//! With s = +1 for left and −1 for right legs, a = th1 + th2eq, X = l1 sin th1 + l2 sin a and
//! e = l1 cos th1 + l2 cos a (the leg's extension below the hip joint), the foot centre is
//!
//! ```text
//! p = ( X,  s·(l3 cos th3 + e sin th3),  l3 sin th3 − e cos th3 )
//! ```
//!
//! which is (2-6)–(2-9) under argos (x, y, z) = thesis (x, −z, y).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result, check_finite};
use crate::ids::LegJoint;
use crate::model::LegModel;

/// Frames of one leg at a configuration, all in the hip frame (origin at the abduction joint,
/// axes parallel to the trunk frame), as returned by [`LegModel::frames`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegFrames {
    /// Joint origins (abad, hip, knee) \[m\]; the abad origin is the hip frame's origin (zero).
    pub joint_origins: [Vector3<f64>; 3],
    /// Unit joint axes (abad, hip, knee), pointing so that a positive joint angle is a
    /// right-handed rotation about them (abad ±x for left/right legs, hip and knee −y of
    /// their parent link).
    pub joint_axes: [Vector3<f64>; 3],
    /// Rotations link frame → hip frame of the links (abad, thigh, calf).
    pub link_rotations: [Matrix3<f64>; 3],
    /// Link centres of mass (abad, thigh, calf) \[m\].
    pub link_coms: [Vector3<f64>; 3],
    /// Foot-sphere centre \[m\] (equal to [`LegModel::foot_position`]).
    pub foot: Vector3<f64>,
}

fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + two_pi
    } else {
        w
    }
}

impl LegModel {
    /// +1 for left legs, −1 for right legs.
    pub fn side(&self) -> f64 {
        self.id.side_sign()
    }

    /// th2eq = knee − θ, the knee angle that the thesis's formulas use.
    pub fn knee_equivalent(&self, knee: f64) -> f64 {
        knee - self.knee_offset
    }

    /// Foot centre in the hip frame, (2-6)–(2-9).
    pub fn foot_position(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let s = self.side();
        let (s3, c3) = q[0].sin_cos();
        let (s1, c1) = q[1].sin_cos();
        let (sa, ca) = (q[1] + q[2] - self.knee_offset).sin_cos();
        let x = self.l1 * s1 + self.l2 * sa;
        let e = self.l1 * c1 + self.l2 * ca;
        Vector3::new(x, s * (self.l3 * c3 + e * s3), self.l3 * s3 - e * c3)
    }

    /// Foot centre in the trunk (body) frame.
    pub fn foot_position_body(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.hip_position + self.foot_position(q)
    }

    /// Geometric Jacobian ∂p/∂q (2-12), columns (abad, hip, knee), hip/body-frame axes.
    pub fn jacobian(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let s = self.side();
        let (s3, c3) = q[0].sin_cos();
        let (s1, c1) = q[1].sin_cos();
        let (sa, ca) = (q[1] + q[2] - self.knee_offset).sin_cos();
        let x = self.l1 * s1 + self.l2 * sa;
        let e = self.l1 * c1 + self.l2 * ca;
        let (l2c, l2s) = (self.l2 * ca, self.l2 * sa);
        Matrix3::new(
            0.0,
            e,
            l2c,
            s * (e * c3 - self.l3 * s3),
            -s * s3 * x,
            -s * s3 * l2s,
            self.l3 * c3 + e * s3,
            c3 * x,
            c3 * l2s,
        )
    }

    /// Foot velocity J q̇ (2-10) in the hip frame.
    pub fn foot_velocity(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        self.jacobian(q) * qd
    }

    /// The velocity-product term J̇ q̇ of the foot acceleration (2-14): a = J q̈ + J̇ q̇.
    pub fn jdot_qdot(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        let s = self.side();
        let (s3, c3) = q[0].sin_cos();
        let (s1, c1) = q[1].sin_cos();
        let (sa, ca) = (q[1] + q[2] - self.knee_offset).sin_cos();
        let (w3, w1) = (qd[0], qd[1]);
        let wa = qd[1] + qd[2];
        let e = self.l1 * c1 + self.l2 * ca;
        let e_d = -self.l1 * s1 * w1 - self.l2 * sa * wa;
        let x_dd = -self.l1 * s1 * w1 * w1 - self.l2 * sa * wa * wa;
        let e_dd = -self.l1 * c1 * w1 * w1 - self.l2 * ca * wa * wa;
        let y_dd =
            s * (-self.l3 * c3 * w3 * w3 + e_dd * s3 + 2.0 * e_d * c3 * w3 - e * s3 * w3 * w3);
        let z_dd = -self.l3 * s3 * w3 * w3 - e_dd * c3 + 2.0 * e_d * s3 * w3 + e * c3 * w3 * w3;
        Vector3::new(x_dd, y_dd, z_dd)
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

    /// Inverse kinematics (2-15)–(2-18) of a foot-centre target in the hip frame.
    ///
    /// The knee branch is the one with th2eq ∈ [0, π] (the knee bends backward, as on Argos);
    /// of the two abduction branches (leg below or above the roll segment) the one within the
    /// joint limits is returned, preferring the leg below. A target outside the workspace gives
    /// [`KinError::Unreachable`], one reachable only outside the limits [`KinError::JointLimit`],
    /// a NaN target [`KinError::NonFinite`].
    pub fn inverse_kinematics(&self, target: &Vector3<f64>) -> Result<Vector3<f64>> {
        check_finite("IK target", target.as_slice())?;
        let unreachable = |reason: String| KinError::Unreachable {
            leg: self.id,
            target: [target.x, target.y, target.z],
            reason,
        };
        let (l1, l2, l3) = (self.l1, self.l2, self.l3);
        let s = self.side();
        let y_out = s * target.y;
        let rho2 = target.y * target.y + target.z * target.z;
        if rho2 < l3 * l3 {
            return Err(unreachable(format!(
                "its distance {:.4} m from the abduction axis is below the roll segment length l3 = {l3:.4} m",
                rho2.sqrt()
            )));
        }
        let ext = (rho2 - l3 * l3).sqrt();
        let d2 = target.x * target.x + ext * ext;
        let c2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        const ROUND: f64 = 1e-12;
        if c2 > 1.0 + ROUND {
            return Err(unreachable(format!(
                "hip-to-foot distance {:.4} m exceeds the fully stretched leg l1 + l2 = {:.4} m",
                d2.sqrt(),
                l1 + l2
            )));
        }
        if c2 < -1.0 - ROUND {
            return Err(unreachable(format!(
                "hip-to-foot distance {:.4} m is below the folded leg |l1 − l2| = {:.4} m",
                d2.sqrt(),
                (l1 - l2).abs()
            )));
        }
        // Rounding only: |c2| ≤ 1 + 1e-12 here.
        let th2eq = c2.clamp(-1.0, 1.0).acos();
        let psi1 = (l2 * th2eq.sin()).atan2(l1 + l2 * th2eq.cos());
        let phi3 = target.z.atan2(y_out);
        let mut first_err = None;
        for e in [ext, -ext] {
            let abad = wrap_angle(phi3 - (-e).atan2(l3));
            let hip = wrap_angle(target.x.atan2(e) - psi1);
            let q = Vector3::new(abad, hip, th2eq + self.knee_offset);
            match self.check_limits(&q) {
                Ok(()) => return Ok(q),
                Err(err) => {
                    first_err.get_or_insert(err);
                }
            }
        }
        Err(first_err.expect("two branches were tried"))
    }

    /// Inverse kinematics of a foot-centre target in the trunk frame.
    pub fn inverse_kinematics_body(&self, target_body: &Vector3<f64>) -> Result<Vector3<f64>> {
        check_finite("IK target", target_body.as_slice())?;
        self.inverse_kinematics(&(target_body - self.hip_position))
    }

    /// Joint origins, axes, link rotations and link CoMs at `q`, by composing the URDF chain.
    pub fn frames(&self, q: &Vector3<f64>) -> LegFrames {
        let s = self.side();
        let r_abad = rot_x(s * q[0]);
        let o_hip = r_abad * Vector3::new(0.0, s * self.l3, 0.0);
        let r_thigh = r_abad * rot_y(-q[1]);
        let o_knee = o_hip + r_thigh * Vector3::new(0.0, 0.0, -self.l1);
        let r_calf = r_thigh * rot_y(self.knee_offset - q[2]);
        let foot = o_knee + r_calf * Vector3::new(0.0, 0.0, -self.l2);
        let minus_y = Vector3::new(0.0, -1.0, 0.0);
        let origins = [Vector3::zeros(), o_hip, o_knee];
        let rotations = [r_abad, r_thigh, r_calf];
        LegFrames {
            joint_origins: origins,
            joint_axes: [
                Vector3::new(s, 0.0, 0.0),
                r_abad * minus_y,
                r_thigh * minus_y,
            ],
            link_rotations: rotations,
            link_coms: std::array::from_fn(|k| origins[k] + rotations[k] * self.links[k].com),
            foot,
        }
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
        let far = Vector3::new(0.0, -leg.l3, -(leg.l1 + leg.l2) - 0.01);
        assert!(matches!(
            leg.inverse_kinematics(&far),
            Err(KinError::Unreachable { .. })
        ));
        let inside = Vector3::new(0.0, -0.05, 0.0);
        assert!(matches!(
            leg.inverse_kinematics(&inside),
            Err(KinError::Unreachable { .. })
        ));
        let folded = Vector3::new(0.0, -leg.l3, -0.1);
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
        let sideways = Vector3::new(0.0, -leg.l3 - 0.8, -0.2);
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
            let (l1, l3) = (leg.l1, leg.l3);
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
