//! Body ⇄ world transforms with Euler ZYX angles and the Euler-rate map (2-29).
//!
//! argos uses Euler angles `[roll, pitch, yaw]` with R = Rz(yaw)·Ry(pitch)·Rx(roll) about the
//! world axes (x forward, y left, z up). In these axes, (2-29) is exactly the map from the world
//! angular velocity ω to the Euler rates of this sequence (its θx, θy, θz read as roll, pitch,
//! yaw); see docs/conventions.md for how the thesis's frame maps onto argos's.

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result};

/// |cos(pitch)| below which the Euler-rate map (2-29) is treated as singular.
pub const EULER_SINGULARITY_TOL: f64 = 1e-6;

/// Rotation body → world of Euler ZYX angles `[roll, pitch, yaw]`.
pub fn rotation_from_euler(euler: &Vector3<f64>) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(euler[0], euler[1], euler[2]).matrix()
}

/// Euler ZYX angles `[roll, pitch, yaw]` of a rotation body → world (pitch in [−π/2, π/2]).
pub fn euler_from_rotation(rot: &Matrix3<f64>) -> Vector3<f64> {
    let (r, p, y) = Rotation3::from_matrix_unchecked(*rot).euler_angles();
    Vector3::new(r, p, y)
}

/// The Euler-rate map E(θ) of (2-29): θ̇ = E(θ) ω, with ω the angular velocity in the world
/// frame. Singular at pitch = ±90°, which is reported as [`KinError::EulerSingularity`].
pub fn euler_rate_map(euler: &Vector3<f64>) -> Result<Matrix3<f64>> {
    let (sp, cp) = euler[1].sin_cos();
    let (sy, cy) = euler[2].sin_cos();
    if cp.abs() < EULER_SINGULARITY_TOL {
        return Err(KinError::EulerSingularity {
            pitch: euler[1],
            tolerance: EULER_SINGULARITY_TOL,
        });
    }
    let tp = sp / cp;
    Ok(Matrix3::new(
        cy / cp,
        sy / cp,
        0.0,
        -sy,
        cy,
        0.0,
        cy * tp,
        sy * tp,
        1.0,
    ))
}

/// Derivatives ∂E/∂pitch and ∂E/∂yaw of the Euler-rate map (E does not depend on roll).
pub fn euler_rate_map_derivatives(euler: &Vector3<f64>) -> Result<[Matrix3<f64>; 2]> {
    let (sp, cp) = euler[1].sin_cos();
    let (sy, cy) = euler[2].sin_cos();
    if cp.abs() < EULER_SINGULARITY_TOL {
        return Err(KinError::EulerSingularity {
            pitch: euler[1],
            tolerance: EULER_SINGULARITY_TOL,
        });
    }
    let c2 = cp * cp;
    let tp = sp / cp;
    let d_pitch = Matrix3::new(
        cy * sp / c2,
        sy * sp / c2,
        0.0,
        0.0,
        0.0,
        0.0,
        cy / c2,
        sy / c2,
        0.0,
    );
    let d_yaw = Matrix3::new(
        -sy / cp,
        cy / cp,
        0.0,
        -cy,
        -sy,
        0.0,
        -sy * tp,
        cy * tp,
        0.0,
    );
    Ok([d_pitch, d_yaw])
}

/// Inverse of (2-29): the world angular velocity of Euler rates, ω = E(θ)⁻¹ θ̇ (never singular).
pub fn angular_velocity_from_euler_rates(
    euler: &Vector3<f64>,
    rates: &Vector3<f64>,
) -> Vector3<f64> {
    let (sp, cp) = euler[1].sin_cos();
    let (sy, cy) = euler[2].sin_cos();
    // ω = ψ̇ e_z + θ̇ Rz(ψ) e_y + φ̇ Rz(ψ) Ry(θ) e_x.
    Vector3::new(
        cy * cp * rates[0] - sy * rates[1],
        sy * cp * rates[0] + cy * rates[1],
        -sp * rates[0] + rates[2],
    )
}

/// Pose of the trunk frame in the world: position and Euler ZYX angles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BasePose {
    /// Trunk-frame origin in the world \[m\].
    pub position: Vector3<f64>,
    /// `[roll, pitch, yaw]` \[rad\].
    pub euler: Vector3<f64>,
}

impl BasePose {
    /// A pose from position and Euler angles.
    pub fn new(position: Vector3<f64>, euler: Vector3<f64>) -> Self {
        BasePose { position, euler }
    }

    /// Rotation body → world.
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation_from_euler(&self.euler)
    }

    /// A point given in the trunk frame, in the world frame.
    pub fn body_to_world(&self, p_body: &Vector3<f64>) -> Vector3<f64> {
        self.position + self.rotation() * p_body
    }

    /// A point given in the world frame, in the trunk frame.
    pub fn world_to_body(&self, p_world: &Vector3<f64>) -> Vector3<f64> {
        self.rotation().transpose() * (p_world - self.position)
    }

    /// A free vector (force, velocity, gravity) from the world frame to the trunk frame.
    pub fn vector_to_body(&self, v_world: &Vector3<f64>) -> Vector3<f64> {
        self.rotation().transpose() * v_world
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip_and_zyx_order() {
        let e = Vector3::new(0.1, -0.4, 2.0);
        let r = rotation_from_euler(&e);
        assert!((euler_from_rotation(&r) - e).norm() < 1e-12);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), e[0]);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), e[1]);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), e[2]);
        assert!(((rz * ry * rx).matrix() - r).norm() < 1e-12);
        let pose = BasePose::new(Vector3::new(1.0, 2.0, 0.9), e);
        let p = Vector3::new(0.43, 0.23, -0.9);
        assert!((pose.world_to_body(&pose.body_to_world(&p)) - p).norm() < 1e-12);
    }

    #[test]
    fn euler_rate_map_inverts_the_angular_velocity_and_matches_finite_differences() {
        let e = Vector3::new(0.3, 0.5, -1.1);
        let rates = Vector3::new(0.7, -0.2, 1.3);
        let w = angular_velocity_from_euler_rates(&e, &rates);
        let m = euler_rate_map(&e).unwrap();
        assert!((m * w - rates).norm() < 1e-12);
        // ω from the rotation's derivative: [ω]× = Ṙ Rᵀ.
        let h = 1e-6;
        let rd = (rotation_from_euler(&(e + rates * h)) - rotation_from_euler(&(e - rates * h)))
            / (2.0 * h);
        let wx = rd * rotation_from_euler(&e).transpose();
        let w_fd = Vector3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
        assert!((w - w_fd).norm() < 1e-8);
        let [dp, dy] = euler_rate_map_derivatives(&e).unwrap();
        for (k, d) in [(1usize, dp), (2, dy)] {
            let mut de = Vector3::zeros();
            de[k] = h;
            let fd = (euler_rate_map(&(e + de)).unwrap() - euler_rate_map(&(e - de)).unwrap())
                / (2.0 * h);
            assert!((fd - d).norm() < 1e-6);
        }
    }

    #[test]
    fn pitch_singularity_is_an_error() {
        let e = Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        assert!(matches!(
            euler_rate_map(&e),
            Err(KinError::EulerSingularity { .. })
        ));
        assert!(euler_rate_map_derivatives(&e).is_err());
    }
}
