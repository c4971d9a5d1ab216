//! The virtual-model wrench of thesis 4.3.8, (4-39): the force and torque that would bring the
//! trunk to its desired pose, with the gains of Table 4-4 and k_ffx of (4-49).

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::CtrlError;

/// Gains of (4-39) in argos axes (x forward, y left, z up; roll, pitch, yaw). Table 4-4 gives
/// them in thesis axes (x, up, lateral; roll, yaw, pitch): k_p = diag(0 600 350 400 400 400),
/// k_d = diag(150 120 100 40 20 40), k_ff = diag(k_ffx 1 0 0 0 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VmcGains {
    /// Proportional gains (x, y, z \[N/m\], roll, pitch, yaw \[N m/rad\]).
    pub kp: [f64; 6],
    /// Derivative gains (x, y, z \[N s/m\], roll, pitch, yaw \[N m s/rad\]).
    pub kd: [f64; 6],
    /// Feed-forward gain on the lateral velocity command \[N s/m\] (Table 4-4: 0).
    pub kff_y: f64,
    /// Feed-forward gain on m g, dimensionless (Table 4-4: 1).
    pub kff_weight: f64,
}

impl Default for VmcGains {
    fn default() -> Self {
        VmcGains {
            kp: [0.0, 350.0, 600.0, 400.0, 400.0, 400.0],
            kd: [150.0, 100.0, 120.0, 40.0, 40.0, 20.0],
            kff_y: 0.0,
            kff_weight: 1.0,
        }
    }
}

/// k_ffx of (4-49): 90 (1 − (v_x^d − 0.35)/v_x^d), the gains tuned at 0.35 m/s.
pub fn kff_x(v_x_des: f64) -> Result<f64, CtrlError> {
    if !(v_x_des.is_finite() && v_x_des > 0.0) {
        return Err(CtrlError::Parameter(format!(
            "k_ffx (4-49) needs v_x^d > 0, got {v_x_des}"
        )));
    }
    Ok(90.0 * (1.0 - (v_x_des - 0.35) / v_x_des))
}

/// (4-39): [F; T] = K_p (q_d − q) + K_d (q̇_d − q̇) + K_ff (v_x^d, v_y^d, m g, 0, 0, 0) with
/// q = (position, roll, pitch, yaw) and q̇ = (velocity, angular velocity) (world frame; the
/// orientation error is small, so Euler-angle errors and angular velocities mix as in the thesis).
#[allow(clippy::too_many_arguments)]
pub fn virtual_wrench(
    gains: &VmcGains,
    kffx: f64,
    pos_err: &Vector3<f64>,
    euler_err: &Vector3<f64>,
    vel_err: &Vector3<f64>,
    omega_err: &Vector3<f64>,
    v_des: &Vector3<f64>,
    weight: f64,
) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for k in 0..3 {
        w[k] = gains.kp[k] * pos_err[k] + gains.kd[k] * vel_err[k];
        w[3 + k] = gains.kp[3 + k] * euler_err[k] + gains.kd[3 + k] * omega_err[k];
    }
    w[0] += kffx * v_des.x;
    w[1] += gains.kff_y * v_des.y;
    w[2] += gains.kff_weight * weight;
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kff_x_of_4_49_and_the_wrench() {
        assert!((kff_x(0.35).unwrap() - 90.0).abs() < 1e-12);
        assert!((kff_x(0.7).unwrap() - 45.0).abs() < 1e-12);
        assert!(kff_x(0.0).is_err());
        let g = VmcGains::default();
        let z = Vector3::zeros();
        // At rest on target: only gravity compensation and the forward feed-forward.
        let w = virtual_wrench(
            &g,
            90.0,
            &z,
            &z,
            &z,
            &z,
            &Vector3::new(0.35, 0.0, 0.0),
            519.5,
        );
        assert!((w - Vector6::new(31.5, 0.0, 519.5, 0.0, 0.0, 0.0)).norm() < 1e-9);
        // 1 cm too low and pitched 0.01 rad: push up, torque back.
        let w = virtual_wrench(
            &g,
            0.0,
            &Vector3::new(0.0, 0.0, 0.01),
            &Vector3::new(0.0, 0.01, 0.0),
            &z,
            &z,
            &z,
            0.0,
        );
        assert!((w[2] - 6.0).abs() < 1e-12 && (w[4] - 4.0).abs() < 1e-12);
    }
}
