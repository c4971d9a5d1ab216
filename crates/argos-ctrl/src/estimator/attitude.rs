//! Trunk orientation from the IMU: the gyro integrated, its drift corrected towards the
//! gravity direction the accelerometer measures (a Mahony complementary filter with gyro-bias
//! estimation, Mahony, Hamel and Pflimlin, IEEE TAC 2008). Roll and pitch are observable from
//! gravity; yaw is the gyro's integral, starting at 0 (the world frame is the start heading).

use nalgebra::{UnitQuaternion, Vector3};

/// The complementary filter's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeFilter {
    orientation: UnitQuaternion<f64>,
    gyro_bias: Vector3<f64>,
}

impl AttitudeFilter {
    /// Level at yaw 0 with no bias.
    pub fn level() -> Self {
        AttitudeFilter {
            orientation: UnitQuaternion::identity(),
            gyro_bias: Vector3::zeros(),
        }
    }

    /// Roll and pitch from a specific-force reading at rest (it points up in the trunk frame),
    /// yaw 0.
    pub fn from_gravity(accel: &Vector3<f64>) -> Self {
        let up = accel.normalize();
        AttitudeFilter {
            // The rotation that takes the measured up (body) onto the world's z, without yaw:
            // roll = atan2(a_y, a_z), pitch = atan2(−a_x, √(a_y² + a_z²)).
            orientation: UnitQuaternion::from_euler_angles(
                up.y.atan2(up.z),
                (-up.x).atan2(up.y.hypot(up.z)),
                0.0,
            ),
            gyro_bias: Vector3::zeros(),
        }
    }

    /// Trunk orientation, body → world.
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.orientation
    }

    /// The estimated gyro bias \[rad/s\].
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.gyro_bias
    }

    /// The tilt error the accelerometer reading `accel` (body frame) shows: the cross product
    /// of the measured and the estimated up directions, weighted by `weight` ∈ \[0, 1\].
    pub fn tilt_error(&self, accel: &Vector3<f64>) -> Vector3<f64> {
        let up_est = self.orientation.inverse_transform_vector(&Vector3::z());
        accel.normalize().cross(&up_est)
    }

    /// One filter step of `dt` with the gyro reading `gyro` (body) and, if the accelerometer is
    /// to be trusted this sample, its reading with weight `accel_weight`: gains `kp` \[1/s\] on
    /// the tilt error and `ki` \[1/s²\] on the bias.
    pub fn update(
        &mut self,
        gyro: &Vector3<f64>,
        accel: Option<(&Vector3<f64>, f64)>,
        kp: f64,
        ki: f64,
        dt: f64,
    ) {
        let mut omega = gyro - self.gyro_bias;
        if let Some((a, w)) = accel {
            let e = self.tilt_error(a) * w;
            omega += e * kp;
            self.gyro_bias -= e * (ki * dt);
        }
        self.orientation *= UnitQuaternion::from_scaled_axis(omega * dt);
        self.orientation.renormalize();
    }

    /// The body-frame angular velocity a gyro reading `gyro` stands for, bias removed.
    pub fn angular_velocity_body(&self, gyro: &Vector3<f64>) -> Vector3<f64> {
        gyro - self.gyro_bias
    }

    /// Replaces the state (initialisation from a known pose).
    pub fn set(&mut self, orientation: UnitQuaternion<f64>, gyro_bias: Vector3<f64>) {
        self.orientation = orientation;
        self.gyro_bias = gyro_bias;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_gives_roll_and_pitch() {
        let truth = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.0);
        let accel = truth.inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        let f = AttitudeFilter::from_gravity(&accel);
        assert!(f.orientation().angle_to(&truth) < 1e-12);
    }

    #[test]
    fn converges_to_the_tilt_and_learns_a_gyro_bias() {
        // Truth: tilted 5° in roll, at rest; the gyro reads a constant bias.
        let truth = UnitQuaternion::from_euler_angles(5f64.to_radians(), 0.0, 0.0);
        let accel = truth.inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        let bias = Vector3::new(0.01, -0.02, 0.0);
        let mut f = AttitudeFilter::level();
        for _ in 0..60_000 {
            f.update(&bias, Some((&accel, 1.0)), 1.0, 0.1, 1e-3);
        }
        let (r, p, _) = f.orientation().euler_angles();
        assert!((r - 5f64.to_radians()).abs() < 1e-4, "roll {r}");
        assert!(p.abs() < 1e-4, "pitch {p}");
        // The bias about the vertical is unobservable from gravity (it turns the yaw): the rest
        // is learnt.
        let up = accel.normalize();
        let err = f.gyro_bias() - bias;
        let observable = err - up * err.dot(&up);
        assert!(observable.norm() < 1e-4, "bias error {err}");
    }

    #[test]
    fn tilt_error_is_the_derivative_direction() {
        // A small rotation δ about the error axis reduces the angle between the estimated and
        // measured up: d/dδ angle < 0 (finite difference).
        let f = AttitudeFilter::from_gravity(&Vector3::new(0.3, -0.2, 9.7));
        let measured = Vector3::new(-0.5, 0.4, 9.7);
        let e = f.tilt_error(&measured);
        let angle = |q: &UnitQuaternion<f64>| {
            q.inverse_transform_vector(&Vector3::z())
                .angle(&measured.normalize())
        };
        let h = 1e-6;
        let stepped = f.orientation() * UnitQuaternion::from_scaled_axis(e.normalize() * h);
        let slope = (angle(&stepped) - angle(&f.orientation())) / h;
        // The slope equals −|e| / sin(angle) · sin(angle) = −1 for a unit step along ê.
        assert!((slope + 1.0).abs() < 1e-4, "{slope}");
    }
}
