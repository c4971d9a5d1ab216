//! The thesis's leg formulas for Argos, section 2.2 in argos axes: forward kinematics
//! (2-6)–(2-9), the geometric Jacobian (2-12), J̇q̇ (2-14) and inverse kinematics (2-15)–(2-18).
//!
//! argos computes every leg with the general chain code of [`crate::leg`] and [`crate::ik`];
//! these closed forms are kept as the thesis prints them, as an independent reference that the
//! general code must reproduce on Argos (the tests below). With s = +1 for left and −1 for right
//! legs, a = th1 + th2eq, X = l1 sin th1 + l2 sin a and e = l1 cos th1 + l2 cos a (the leg's
//! extension below the hip joint), the foot centre is
//!
//! ```text
//! p = ( X,  s·(l3 cos th3 + e sin th3),  l3 sin th3 − e cos th3 )
//! ```
//!
//! which is (2-6)–(2-9) under argos (x, y, z) = thesis (x, −z, y).

use nalgebra::{Matrix3, Vector3};

use crate::leg::wrap_angle;
use crate::model::LegModel;

/// The thesis's leg parameters (Table 2-3 / Table 2-5) of one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisLeg {
    /// Thigh l1 \[m\].
    pub l1: f64,
    /// Calf l2 \[m\].
    pub l2: f64,
    /// Roll segment l3 \[m\].
    pub l3: f64,
    /// Knee offset θ: th2eq = th2 − θ \[rad\].
    pub theta: f64,
    /// +1 left, −1 right.
    pub side: f64,
}

/// sin/cos of ab/ad (s3, c3), hip (s1, c1) and hip + knee − θ (sa, ca); the thigh-plus-calf
/// projections x = l1 s1 + l2 sa and e = l1 c1 + l2 ca.
struct Terms {
    s3: f64,
    c3: f64,
    s1: f64,
    c1: f64,
    sa: f64,
    ca: f64,
    x: f64,
    e: f64,
}

impl ThesisLeg {
    /// The thesis parameters of a leg, read from its chain's geometry.
    pub fn of(leg: &LegModel) -> ThesisLeg {
        ThesisLeg {
            l1: leg.l1(),
            l2: leg.l2(),
            l3: leg.l3(),
            theta: leg.knee_offset(),
            side: leg.side(),
        }
    }

    /// Foot centre in the hip frame, (2-6)–(2-9).
    pub fn foot_position(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let Terms { s3, c3, x, e, .. } = self.terms(q);
        Vector3::new(
            x,
            self.side * (self.l3 * c3 + e * s3),
            self.l3 * s3 - e * c3,
        )
    }

    /// The sines, cosines and sagittal projections that (2-6)–(2-12) share.
    fn terms(&self, q: &Vector3<f64>) -> Terms {
        let (s3, c3) = q[0].sin_cos();
        let (s1, c1) = q[1].sin_cos();
        let (sa, ca) = (q[1] + q[2] - self.theta).sin_cos();
        Terms {
            s3,
            c3,
            s1,
            c1,
            sa,
            ca,
            x: self.l1 * s1 + self.l2 * sa,
            e: self.l1 * c1 + self.l2 * ca,
        }
    }

    /// Geometric Jacobian (2-12), columns (abad, hip, knee).
    pub fn jacobian(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let s = self.side;
        let Terms {
            s3,
            c3,
            sa,
            ca,
            x,
            e,
            ..
        } = self.terms(q);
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

    /// J̇ q̇ (2-14).
    pub fn jdot_qdot(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        let s = self.side;
        let Terms {
            s3,
            c3,
            s1,
            c1,
            sa,
            ca,
            e,
            ..
        } = self.terms(q);
        let (w3, w1) = (qd[0], qd[1]);
        let wa = qd[1] + qd[2];
        let e_d = -self.l1 * s1 * w1 - self.l2 * sa * wa;
        let x_dd = -self.l1 * s1 * w1 * w1 - self.l2 * sa * wa * wa;
        let e_dd = -self.l1 * c1 * w1 * w1 - self.l2 * ca * wa * wa;
        let y_dd =
            s * (-self.l3 * c3 * w3 * w3 + e_dd * s3 + 2.0 * e_d * c3 * w3 - e * s3 * w3 * w3);
        let z_dd = -self.l3 * s3 * w3 * w3 - e_dd * c3 + 2.0 * e_d * s3 * w3 + e * c3 * w3 * w3;
        Vector3::new(x_dd, y_dd, z_dd)
    }

    /// Inverse kinematics (2-15)–(2-18): the two ab/ad branches (leg below first), the knee
    /// branch th2eq ∈ [0, π]; `None` outside the workspace. Limits are not checked.
    pub fn inverse_kinematics(&self, target: &Vector3<f64>) -> Option<[Vector3<f64>; 2]> {
        let (l1, l2, l3) = (self.l1, self.l2, self.l3);
        let y_out = self.side * target.y;
        let rho2 = target.y * target.y + target.z * target.z;
        if rho2 < l3 * l3 {
            return None;
        }
        let ext = (rho2 - l3 * l3).sqrt();
        let d2 = target.x * target.x + ext * ext;
        let c2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if c2.abs() > 1.0 + 1e-12 {
            return None;
        }
        let th2eq = c2.clamp(-1.0, 1.0).acos();
        let psi1 = (l2 * th2eq.sin()).atan2(l1 + l2 * th2eq.cos());
        let phi3 = target.z.atan2(y_out);
        Some([ext, -ext].map(|e| {
            Vector3::new(
                wrap_angle(phi3 - (-e).atan2(l3)),
                wrap_angle(target.x.atan2(e) - psi1),
                th2eq + self.theta,
            )
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModel;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// Table 2-5 in argos axes: l1 = 0.45034 m, l2 = 0.61763 m, l3 = 0.23 m, θ = 0.21581 rad.
    #[test]
    fn argos_chain_has_the_thesis_parameters() {
        let model = RobotModel::argos().unwrap();
        for leg in &model.legs {
            let t = ThesisLeg::of(leg);
            assert!((t.l1 - 0.45034).abs() < 1e-12, "{}", t.l1);
            assert!((t.l2 - 0.61763).abs() < 1e-12, "{}", t.l2);
            assert!((t.l3 - 0.23).abs() < 1e-12, "{}", t.l3);
            assert!((t.theta - 0.21581).abs() < 1e-12, "{}", t.theta);
        }
    }

    #[test]
    fn general_chain_code_reproduces_the_thesis_formulas() {
        let model = RobotModel::argos().unwrap();
        let mut rng = StdRng::seed_from_u64(11);
        for leg in &model.legs {
            let t = ThesisLeg::of(leg);
            for _ in 0..300 {
                let q = Vector3::from_fn(|j, _| {
                    let l = leg.limits[j];
                    rng.random_range(l.lower..l.upper)
                });
                let qd = Vector3::from_fn(|_, _| rng.random_range(-5.0..5.0));
                assert!((leg.foot_position(&q) - t.foot_position(&q)).norm() < 1e-12);
                assert!((leg.jacobian(&q) - t.jacobian(&q)).norm() < 1e-12);
                assert!((leg.jdot_qdot(&q, &qd) - t.jdot_qdot(&q, &qd)).norm() < 1e-10);
                let p = t.foot_position(&q);
                let thesis = t.inverse_kinematics(&p).unwrap();
                let general = leg.inverse_kinematics(&p).unwrap();
                assert!(
                    thesis.iter().any(|b| (b - general).norm() < 1e-9),
                    "{}: general {general:?}, thesis {thesis:?}",
                    leg.id
                );
            }
        }
    }
}
