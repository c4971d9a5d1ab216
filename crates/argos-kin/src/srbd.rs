//! Single-rigid-body dynamics (2-25)–(2-29), the model of the thesis's trajectory optimisation
//! (4.4, (4-52)–(4-53)), in f64 with analytic Jacobians.
//!
//! `argos_to::trot` does not call this type: its collocation constraints write the same
//! equations term by term generically over dual numbers (derivatives by forward-mode AD, the
//! Euler-rate map's analytically), and it has its own f64 right-hand side for the derivatives
//! stored in a plan; so there are three implementations of one model. This one is the f64
//! reference with analytic derivatives (tested against finite differences) and what the Python
//! binding exposes as `argos.Srbd`; `crates/argos-ctrl/tests/srbd_agree.rs` holds the three
//! to each other (values and Jacobians to 1e-12), and the wrench of the walking controllers'
//! force QP (`argos_ctrl::force_qp::contact_wrench`) to this model's accelerations.
//!
//! State x = [r, ṙ, θ, ω] ∈ ℝ¹² (4-55): CoM position, CoM velocity, Euler ZYX angles
//! `[roll, pitch, yaw]`, angular velocity in the world frame. Inputs: foot contact points
//! p = [p₁ … p₄] and ground reaction forces f = [f₁ … f₄] (world frame, ℝ¹² each).
//!
//! ```text
//! ṙ = ṙ
//! r̈ = Σ fᵢ / m + g                                   (2-25)
//! θ̇ = E(θ) ω                                          (2-29)
//! ω̇ = I⁻¹ ( Σ (pᵢ − r) × fᵢ − ω × I ω )               (2-27)
//! ```
//!
//! As in the thesis, I is constant: the composite inertia at the nominal pose with axes parallel
//! to the world frame (valid for small roll and pitch and, unless the caller rotates it, yaw).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result};
use crate::frames::{euler_rate_map, euler_rate_map_derivatives};
use crate::ids::{NUM_JOINTS, NUM_LEGS};
use crate::model::RobotModel;
use crate::robot::gravity_world;

/// SRBD state x = [r, ṙ, θ, ω] (4-55), world frame: CoM position \[m\] (rows 0–2), CoM
/// velocity \[m/s\] (3–5), Euler ZYX angles `[roll, pitch, yaw]` \[rad\] (6–8), angular
/// velocity \[rad/s\] (9–11).
pub type SrbdState = SVector<f64, 12>;
/// Four stacked 3-vectors (foot positions \[m\] or ground reaction forces \[N\], world frame),
/// leg order FL, FR, RL, RR: rows `3 * leg .. 3 * leg + 3`.
pub type FootStack = SVector<f64, 12>;
/// A 12 × 12 Jacobian block.
pub type Mat12 = SMatrix<f64, 12, 12>;

/// Jacobians of the SRBD right-hand side ẋ = F(x, p, f) of [`Srbd::rhs`]; rows are the
/// components of ẋ in [`SrbdState`] order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SrbdJacobians {
    /// ∂ẋ/∂x, columns in [`SrbdState`] order.
    pub dx: Mat12,
    /// ∂ẋ/∂p, columns the foot positions in [`FootStack`] order (only the ω̇ rows are non-zero).
    pub dp: Mat12,
    /// ∂ẋ/∂f, columns the foot forces in [`FootStack`] order (the r̈ and ω̇ rows).
    pub df: Mat12,
}

/// The single-rigid-body model: mass, constant inertia and gravity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Srbd {
    /// Total mass m \[kg\].
    pub mass: f64,
    /// Inertia about the CoM, world-parallel axes \[kg m²\].
    pub inertia: Matrix3<f64>,
    /// Its inverse I⁻¹ \[1/(kg m²)\], computed once by [`Srbd::new`].
    pub inertia_inv: Matrix3<f64>,
    /// Gravity \[m/s²\], (2-26) in argos axes: (0, 0, −9.81).
    pub gravity: Vector3<f64>,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Srbd {
    /// A model with mass `mass` and inertia `inertia`; both must be positive (definite).
    pub fn new(mass: f64, inertia: Matrix3<f64>) -> Result<Srbd> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(KinError::InvalidParameter(format!(
                "SRBD mass must be positive, got {mass}"
            )));
        }
        if !inertia.iter().all(|v| v.is_finite())
            || (inertia - inertia.transpose()).norm() > 1e-9 * inertia.norm()
            || inertia.symmetric_eigenvalues().iter().any(|&e| e <= 0.0)
        {
            return Err(KinError::InvalidParameter(
                "SRBD inertia must be symmetric positive definite".into(),
            ));
        }
        let inertia_inv = inertia
            .try_inverse()
            .ok_or_else(|| KinError::InvalidParameter("SRBD inertia is not invertible".into()))?;
        Ok(Srbd {
            mass,
            inertia,
            inertia_inv,
            gravity: gravity_world(),
        })
    }

    /// The robot as one rigid body at the joint configuration `q_nominal`: total mass and
    /// composite inertia about the whole-robot CoM (trunk level, so trunk axes = world axes).
    pub fn from_robot(model: &RobotModel, q_nominal: &[f64; NUM_JOINTS]) -> Result<Srbd> {
        let c = model.composite_inertial(q_nominal);
        Srbd::new(c.mass, c.inertia)
    }

    fn torque(x: &SrbdState, p: &FootStack, f: &FootStack) -> Vector3<f64> {
        let r = x.fixed_rows::<3>(0).into_owned();
        let mut tau = Vector3::zeros();
        for i in 0..NUM_LEGS {
            let pi = p.fixed_rows::<3>(3 * i).into_owned();
            let fi = f.fixed_rows::<3>(3 * i).into_owned();
            tau += (pi - r).cross(&fi);
        }
        tau
    }

    /// The right-hand side ẋ = F(x, p, f). Errors at the Euler-rate singularity (pitch ±90°).
    pub fn rhs(&self, x: &SrbdState, p: &FootStack, f: &FootStack) -> Result<SrbdState> {
        let theta = x.fixed_rows::<3>(6).into_owned();
        let w = x.fixed_rows::<3>(9).into_owned();
        let e = euler_rate_map(&theta)?;
        let mut f_sum = Vector3::zeros();
        for i in 0..NUM_LEGS {
            f_sum += f.fixed_rows::<3>(3 * i);
        }
        let acc = f_sum / self.mass + self.gravity;
        let wdot = self.inertia_inv * (Self::torque(x, p, f) - w.cross(&(self.inertia * w)));
        let mut out = SrbdState::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&x.fixed_rows::<3>(3));
        out.fixed_rows_mut::<3>(3).copy_from(&acc);
        out.fixed_rows_mut::<3>(6).copy_from(&(e * w));
        out.fixed_rows_mut::<3>(9).copy_from(&wdot);
        Ok(out)
    }

    /// Analytic Jacobians of [`Srbd::rhs`] with respect to x, p and f.
    pub fn jacobians(&self, x: &SrbdState, p: &FootStack, f: &FootStack) -> Result<SrbdJacobians> {
        let r = x.fixed_rows::<3>(0).into_owned();
        let theta = x.fixed_rows::<3>(6).into_owned();
        let w = x.fixed_rows::<3>(9).into_owned();
        let e = euler_rate_map(&theta)?;
        let [de_pitch, de_yaw] = euler_rate_map_derivatives(&theta)?;
        let ii = self.inertia_inv;
        let mut dx = Mat12::zeros();
        let mut dp = Mat12::zeros();
        let mut df = Mat12::zeros();
        // ṙ
        dx.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&Matrix3::identity());
        // θ̇ = E(θ) ω
        dx.fixed_view_mut::<3, 1>(6, 7).copy_from(&(de_pitch * w));
        dx.fixed_view_mut::<3, 1>(6, 8).copy_from(&(de_yaw * w));
        dx.fixed_view_mut::<3, 3>(6, 9).copy_from(&e);
        // ω̇ = I⁻¹ (τ − ω × Iω)
        let mut dtau_dr = Matrix3::zeros();
        for i in 0..NUM_LEGS {
            let pi = p.fixed_rows::<3>(3 * i).into_owned();
            let fi = f.fixed_rows::<3>(3 * i).into_owned();
            dtau_dr += skew(&fi);
            dp.fixed_view_mut::<3, 3>(9, 3 * i)
                .copy_from(&(-ii * skew(&fi)));
            df.fixed_view_mut::<3, 3>(9, 3 * i)
                .copy_from(&(ii * skew(&(pi - r))));
            df.fixed_view_mut::<3, 3>(3, 3 * i)
                .copy_from(&(Matrix3::identity() / self.mass));
        }
        dx.fixed_view_mut::<3, 3>(9, 0).copy_from(&(ii * dtau_dr));
        let gyro = skew(&w) * self.inertia - skew(&(self.inertia * w));
        dx.fixed_view_mut::<3, 3>(9, 9).copy_from(&(-ii * gyro));
        Ok(SrbdJacobians { dx, dp, df })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::thesis_stance;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    fn random_point(rng: &mut StdRng) -> (SrbdState, FootStack, FootStack) {
        let x = SrbdState::from_fn(|i, _| match i {
            6..=8 => rng.random_range(-0.6..0.6),
            _ => rng.random_range(-1.0..1.0),
        });
        let p = FootStack::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let f = FootStack::from_fn(|_, _| rng.random_range(-50.0..300.0));
        (x, p, f)
    }

    #[test]
    fn jacobians_match_central_differences() {
        let model = RobotModel::argos().unwrap();
        let srbd = Srbd::from_robot(&model, &thesis_stance()).unwrap();
        let mut rng = StdRng::seed_from_u64(7);
        let h = 1e-6;
        for _ in 0..50 {
            let (x, p, f) = random_point(&mut rng);
            let jac = srbd.jacobians(&x, &p, &f).unwrap();
            for (which, analytic) in [(0, jac.dx), (1, jac.dp), (2, jac.df)] {
                let mut fd = Mat12::zeros();
                for k in 0..12 {
                    let (mut xp, mut pp, mut fp) = (x, p, f);
                    let (mut xm, mut pm, mut fm) = (x, p, f);
                    match which {
                        0 => {
                            xp[k] += h;
                            xm[k] -= h;
                        }
                        1 => {
                            pp[k] += h;
                            pm[k] -= h;
                        }
                        _ => {
                            fp[k] += h;
                            fm[k] -= h;
                        }
                    }
                    let col = (srbd.rhs(&xp, &pp, &fp).unwrap() - srbd.rhs(&xm, &pm, &fm).unwrap())
                        / (2.0 * h);
                    fd.set_column(k, &col);
                }
                let rel = (analytic - fd).norm() / analytic.norm().max(1e-12);
                assert!(rel < 1e-6, "block {which}: relative error {rel}");
            }
        }
    }

    #[test]
    fn standing_still_is_an_equilibrium() {
        let model = RobotModel::argos().unwrap();
        let q = thesis_stance();
        let srbd = Srbd::from_robot(&model, &q).unwrap();
        let s = crate::statics::solve_statics(&model, &q, [true; 4]).unwrap();
        let mut x = SrbdState::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&s.com);
        let p = FootStack::from_fn(|i, _| s.legs[i / 3].contact_point[i % 3]);
        let f = FootStack::from_fn(|i, _| s.legs[i / 3].force[i % 3]);
        let xd = srbd.rhs(&x, &p, &f).unwrap();
        assert!(xd.norm() < 1e-9, "{xd}");
        assert!((srbd.mass - model.total_mass()).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_and_singular_pitch_are_errors() {
        assert!(Srbd::new(-1.0, Matrix3::identity()).is_err());
        assert!(Srbd::new(1.0, -Matrix3::identity()).is_err());
        let srbd = Srbd::new(50.0, Matrix3::identity()).unwrap();
        let mut x = SrbdState::zeros();
        x[7] = std::f64::consts::FRAC_PI_2;
        let z = FootStack::zeros();
        assert!(matches!(
            srbd.rhs(&x, &z, &z),
            Err(KinError::EulerSingularity { .. })
        ));
        assert!(srbd.jacobians(&x, &z, &z).is_err());
    }
}
