//! Inverse kinematics of a leg: in closed form for the ab/ad–hip–knee family (hip and knee axes
//! parallel, any offsets: Argos, Go1, A1, Go2, Solo12, ANYmal, HyQ), by damped Newton iterations
//! for any other 3-joint chain.
//!
//! The closed form, in the hip frame at zero angles (u the hip axis, ω₀ the ab/ad axis through
//! the origin, r₁ and r₂ points on the hip and knee axes, f₀ the foot, P = I − uuᵀ):
//!
//! 1. **Ab/ad.** Turning hip and knee keeps the foot's coordinate along u, so the target p must
//!    satisfy (R(ω₀, q₀) u)·p = u·f₀: A cos q₀ + B sin q₀ = u·f₀ − C with A = u·p − (ω₀·u)(ω₀·p),
//!    B = (ω₀ × u)·p, C = (ω₀·u)(ω₀·p). Two roots: the leg below or above the ab/ad axis.
//! 2. **Knee.** In the leg plane the hip-to-foot distance ρ = |P(R₀ᵀp − r₁)| fixes the knee:
//!    |a + R(u, φ) b|² = ρ² with a = P(r₂ − r₁), b = P(f₀ − r₂), φ = ±q₂; two roots, bent either
//!    way from the stretched knee; the leg's [`KneeBend`](crate::KneeBend) picks one.
//! 3. **Hip.** The angle about u that turns a + R(u, φ) b onto P(R₀ᵀp − r₁).
//!
//! Each angle is then moved by whole turns into its joint's limits where that is possible.

use nalgebra::{Matrix3, Vector3};

use crate::error::{KinError, Result, check_finite};
use crate::ids::LegJoint;
use crate::leg::{axis_rotation, wrap_angle};
use crate::model::LegModel;

/// Rounding slack on the cosines of the closed form.
const ROUND: f64 = 1e-12;

impl LegModel {
    /// Inverse kinematics of a foot-centre target in the hip frame.
    ///
    /// Of the two ab/ad branches (leg below or above the ab/ad axis) the one within the joint
    /// limits is returned, preferring the leg below; the knee bends as [`LegModel::knee_bend`]
    /// says. A target outside the workspace gives [`KinError::Unreachable`], one reachable only
    /// outside the limits [`KinError::JointLimit`], a NaN target [`KinError::NonFinite`].
    pub fn inverse_kinematics(&self, target: &Vector3<f64>) -> Result<Vector3<f64>> {
        check_finite("IK target", target.as_slice())?;
        if !self.geometry.planar {
            return self.newton_ik(target);
        }
        let mut first_err = None;
        for abad in self.abad_roots(target)? {
            let q = self.hip_knee(abad, target)?;
            match self.wrapped_into_limits(&q) {
                Ok(q) => return Ok(q),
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

    fn unreachable(&self, target: &Vector3<f64>, reason: String) -> KinError {
        KinError::Unreachable {
            leg: self.id,
            target: [target.x, target.y, target.z],
            reason,
        }
    }

    /// The two ab/ad angles that put the target in the leg plane, the leg below first.
    fn abad_roots(&self, p: &Vector3<f64>) -> Result<[f64; 2]> {
        let g = &self.geometry;
        let (w0, u) = (g.abad_axis, g.hip_axis);
        let (wu, wp) = (w0.dot(&u), w0.dot(p));
        let a = u.dot(p) - wu * wp;
        let b = w0.cross(&u).dot(p);
        let rhs = u.dot(&g.foot_zero) - wu * wp;
        let r = a.hypot(b);
        if r < ROUND || rhs.abs() > r * (1.0 + ROUND) {
            return Err(self.unreachable(
                p,
                format!(
                    "its distance {:.4} m from the ab/ad axis is below the leg plane's offset l3 = {:.4} m",
                    r,
                    g.l3
                ),
            ));
        }
        let base = b.atan2(a);
        let delta = (rhs / r).clamp(-1.0, 1.0).acos();
        let roots = [wrap_angle(base + delta), wrap_angle(base - delta)];
        // The leg below the ab/ad axis is the root nearer the zero angle (the URDF's zero pose).
        Ok(if roots[0].abs() <= roots[1].abs() {
            roots
        } else {
            [roots[1], roots[0]]
        })
    }

    /// Hip and knee for the ab/ad angle `abad` (the knee bent as the leg's `knee_bend`).
    fn hip_knee(&self, abad: f64, p: &Vector3<f64>) -> Result<Vector3<f64>> {
        let g = &self.geometry;
        let u = g.hip_axis;
        let proj = |v: Vector3<f64>| v - u * u.dot(&v);
        let s = axis_rotation(&g.abad_axis, abad).transpose() * p;
        let t = proj(s - g.hip_point);
        let a = proj(g.knee_point - g.hip_point);
        let b = proj(g.foot_zero - g.knee_point);
        let (l1, l2) = (g.l1, g.l2);
        let rho = t.norm();
        let c = (rho * rho - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if c > 1.0 + ROUND {
            return Err(self.unreachable(
                p,
                format!(
                    "hip-to-foot distance {rho:.4} m exceeds the fully stretched leg l1 + l2 = {:.4} m",
                    l1 + l2
                ),
            ));
        }
        if c < -1.0 - ROUND {
            return Err(self.unreachable(
                p,
                format!(
                    "hip-to-foot distance {rho:.4} m is below the folded leg |l1 − l2| = {:.4} m",
                    (l1 - l2).abs()
                ),
            ));
        }
        let straight = a.dot(&u.cross(&b)).atan2(a.dot(&b));
        let bend = self.bend_sign() * c.clamp(-1.0, 1.0).acos();
        let phi = straight + g.knee_axis_sign * bend;
        let v = a + axis_rotation(&u, phi) * b;
        let hip = u.dot(&v.cross(&t)).atan2(v.dot(&t));
        Ok(Vector3::new(
            abad,
            wrap_angle(hip),
            wrap_angle(g.knee_straight + bend),
        ))
    }

    /// `q` with each angle moved by whole turns into its limits (the turn nearest zero where
    /// several fit), or the limit it cannot meet.
    fn wrapped_into_limits(&self, q: &Vector3<f64>) -> Result<Vector3<f64>> {
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut out = *q;
        for j in LegJoint::ALL {
            let k = j.index();
            let lim = &self.limits[k];
            let fits = (-3..=3)
                .map(|n| q[k] + two_pi * n as f64)
                .filter(|a| lim.contains(*a))
                .min_by(|a, b| a.abs().total_cmp(&b.abs()));
            match fits {
                Some(a) => out[k] = a,
                None => {
                    return Err(KinError::JointLimit {
                        leg: self.id,
                        joint: j,
                        angle: q[k],
                        lower: lim.lower,
                        upper: lim.upper,
                    });
                }
            }
        }
        Ok(out)
    }

    /// Damped least-squares Newton iterations from the middle of the joint ranges, for chains
    /// outside the closed form's family.
    fn newton_ik(&self, target: &Vector3<f64>) -> Result<Vector3<f64>> {
        const ITERATIONS: usize = 200;
        const TOL: f64 = 1e-12;
        let reach = self.geometry.l1 + self.geometry.l2;
        let damping = 1e-4 * reach * reach;
        let mut q = Vector3::from_fn(|k, _| {
            let l = &self.limits[k];
            if l.contains(0.0) {
                0.0
            } else {
                0.5 * (l.lower + l.upper)
            }
        });
        let mut err = target - self.foot_position(&q);
        for _ in 0..ITERATIONS {
            if err.norm() < TOL {
                return self.check_limits(&q).map(|_| q);
            }
            let j = self.jacobian(&q);
            let jjt = j * j.transpose() + Matrix3::identity() * damping;
            let step = match jjt.cholesky() {
                Some(ch) => j.transpose() * ch.solve(&err),
                None => break,
            };
            let mut scale = 1.0;
            loop {
                let trial = q + step * scale;
                let trial_err = target - self.foot_position(&trial);
                if trial_err.norm() < err.norm() || scale < 1e-6 {
                    q = trial;
                    err = trial_err;
                    break;
                }
                scale *= 0.5;
            }
        }
        if err.norm() < 1e-9 {
            return self.check_limits(&q).map(|_| q);
        }
        Err(self.unreachable(
            target,
            format!(
                "damped Newton iterations (the chain is outside the closed form's family) stopped {:.2e} m from it",
                err.norm()
            ),
        ))
    }
}
