//! Trunk position and velocity from leg odometry: a linear Kalman filter whose state is the
//! trunk-origin position and velocity and the four foot positions, all in the world frame
//! (the formulation of Bledt et al., "MIT Cheetah 3", IROS 2018, that Cheetah-Software and
//! legged_control run). The IMU's acceleration drives the prediction; each stance foot gives
//! two measurements: its position relative to the trunk (forward kinematics) and the trunk
//! velocity that keeps it still.
//!
//! The state, 21 numbers: x = \[p, v, b, f₁, f₂, f₃, f₄\], b the accelerometer's bias in the
//! trunk frame (it also takes up a small tilt error, which looks the same to the filter).
//! - Prediction over dt with the measured specific force rotated into the world, a_m, and the
//!   trunk orientation R: a = a_m − R b + g, p ← p + v dt + ½ a dt², v ← v + a dt, b and the
//!   feet stay (a stance foot's contact point moves with its rolling centre); a swing foot's
//!   process noise is inflated so that it is free to move.
//! - Measurement of foot i: yᵖ = fᵢ − p (the kinematic foot position, rotated into the world)
//!   and yᵛ = v (minus the foot's velocity relative to the trunk, rotated).
//!
//! A foot whose velocity innovation fails a χ² gate is slipping (or its contact flag is wrong):
//! its measurement noise is inflated by the excess, so the filter follows the other feet
//! instead of the slip, and its anchor may move.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// State dimension: position, velocity, accelerometer bias, four feet.
pub const STATE_DIM: usize = 21;
/// Index of the accelerometer bias in the state.
pub const BIAS: usize = 6;
/// The state vector.
pub type State = SVector<f64, STATE_DIM>;
/// The state covariance.
pub type Covariance = SMatrix<f64, STATE_DIM, STATE_DIM>;
type Meas = SVector<f64, 6>;
type MeasCov = SMatrix<f64, 6, 6>;
type MeasJac = SMatrix<f64, 6, STATE_DIM>;

/// Index of the first component of foot `i` in the state.
pub fn foot_index(i: usize) -> usize {
    9 + 3 * i
}

/// The process noise intensities of one prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    /// Trunk position \[m/√s\].
    pub position: f64,
    /// Trunk velocity per world axis \[m/s/√s\].
    pub velocity: Vector3<f64>,
    /// Accelerometer bias \[m/s²/√s\].
    pub bias: f64,
    /// Each foot's position \[m/√s\].
    pub feet: [f64; 4],
}

/// The filter: state and covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct LegOdometryKf {
    /// The state.
    pub x: State,
    /// Its covariance.
    pub p: Covariance,
}

/// One foot's measurement: its position relative to the trunk and the trunk velocity it
/// implies, world frame, with their standard deviations per world axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootMeasurement {
    /// fᵢ − p \[m\].
    pub relative_position: Vector3<f64>,
    /// v \[m/s\].
    pub velocity: Vector3<f64>,
    /// Standard deviations of `relative_position` \[m\].
    pub position_sd: Vector3<f64>,
    /// Standard deviations of `velocity` \[m/s\].
    pub velocity_sd: Vector3<f64>,
}

impl LegOdometryKf {
    /// The state transition matrix over `dt` with the trunk orientation `r`.
    pub fn transition(r: &Matrix3<f64>, dt: f64) -> Covariance {
        let mut a = Covariance::identity();
        a.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(Matrix3::identity() * dt));
        a.fixed_view_mut::<3, 3>(0, BIAS)
            .copy_from(&(-r * (0.5 * dt * dt)));
        a.fixed_view_mut::<3, 3>(3, BIAS).copy_from(&(-r * dt));
        a
    }

    /// The prediction of the state over `dt` with the world acceleration `accel` before the
    /// bias correction (the specific force rotated by `r`, plus gravity) and the feet's known
    /// velocities `feet` (a rolling foot's contact point moves with its centre).
    pub fn predicted_state(
        x: &State,
        accel: &Vector3<f64>,
        r: &Matrix3<f64>,
        feet: &[Vector3<f64>; 4],
        dt: f64,
    ) -> State {
        let mut next = *x;
        let v = x.fixed_rows::<3>(3).into_owned();
        let a = accel - r * x.fixed_rows::<3>(BIAS);
        next.fixed_rows_mut::<3>(0)
            .copy_from(&(x.fixed_rows::<3>(0) + v * dt + a * (0.5 * dt * dt)));
        next.fixed_rows_mut::<3>(3).copy_from(&(v + a * dt));
        for (i, u) in feet.iter().enumerate() {
            let f = foot_index(i);
            next.fixed_rows_mut::<3>(f)
                .copy_from(&(x.fixed_rows::<3>(f) + u * dt));
        }
        next
    }

    /// Predicts over `dt` (see [`LegOdometryKf::predicted_state`]) with the white-noise
    /// intensities of `noise`.
    pub fn predict(
        &mut self,
        accel: &Vector3<f64>,
        r: &Matrix3<f64>,
        feet: &[Vector3<f64>; 4],
        dt: f64,
        noise: &ProcessNoise,
    ) {
        self.x = Self::predicted_state(&self.x, accel, r, feet, dt);
        let a = Self::transition(r, dt);
        self.p = a * self.p * a.transpose();
        let (q_position, q_velocity, q_feet) = (noise.position, &noise.velocity, &noise.feet);
        for k in 0..3 {
            self.p[(k, k)] += q_position * q_position * dt;
            self.p[(3 + k, 3 + k)] += q_velocity[k] * q_velocity[k] * dt;
            self.p[(BIAS + k, BIAS + k)] += noise.bias * noise.bias * dt;
            for (i, q) in q_feet.iter().enumerate() {
                let j = foot_index(i) + k;
                self.p[(j, j)] += q * q * dt;
            }
        }
    }

    /// The measurement model of foot `i`: h(x) = \[fᵢ − p, v\].
    pub fn measurement_of(x: &State, i: usize) -> Meas {
        let f = foot_index(i);
        let mut y = Meas::zeros();
        y.fixed_rows_mut::<3>(0)
            .copy_from(&(x.fixed_rows::<3>(f) - x.fixed_rows::<3>(0)));
        y.fixed_rows_mut::<3>(3).copy_from(&x.fixed_rows::<3>(3));
        y
    }

    /// ∂h/∂x of foot `i`'s measurement (the model is linear: this is exact).
    pub fn measurement_jacobian(i: usize) -> MeasJac {
        let mut h = MeasJac::zeros();
        let f = foot_index(i);
        for k in 0..3 {
            h[(k, k)] = -1.0;
            h[(k, f + k)] = 1.0;
            h[(3 + k, 3 + k)] = 1.0;
        }
        h
    }

    /// The squared Mahalanobis distance of a foot's velocity innovation.
    pub fn velocity_gate(&self, m: &FootMeasurement) -> f64 {
        let nu = m.velocity - self.x.fixed_rows::<3>(3);
        let s = self.p.fixed_view::<3, 3>(3, 3)
            + Matrix3::from_diagonal(&m.velocity_sd.component_mul(&m.velocity_sd));
        match s.cholesky() {
            Some(c) => nu.dot(&c.solve(&nu)),
            None => f64::INFINITY,
        }
    }

    /// Updates with foot `i`'s measurement. Returns false (and leaves the filter as it was)
    /// if the innovation covariance is not positive definite.
    pub fn update(&mut self, i: usize, m: &FootMeasurement) -> bool {
        let h = Self::measurement_jacobian(i);
        let mut y = Meas::zeros();
        y.fixed_rows_mut::<3>(0).copy_from(&m.relative_position);
        y.fixed_rows_mut::<3>(3).copy_from(&m.velocity);
        let nu = y - Self::measurement_of(&self.x, i);
        let mut r = MeasCov::zeros();
        for k in 0..3 {
            r[(k, k)] = m.position_sd[k].powi(2);
            r[(3 + k, 3 + k)] = m.velocity_sd[k].powi(2);
        }
        let ph = self.p * h.transpose();
        let s = h * ph + r;
        let Some(chol) = s.cholesky() else {
            return false;
        };
        // K = P Hᵀ S⁻¹, from S Kᵀ = H P.
        let k = chol.solve(&ph.transpose()).transpose();
        self.x += k * nu;
        // Joseph form: stays symmetric and positive semi-definite in floating point.
        let i_kh = Covariance::identity() - k * h;
        self.p = i_kh * self.p * i_kh.transpose() + k * r * k.transpose();
        true
    }

    /// Makes the covariance symmetric and, if it is not positive definite (a fault upstream or
    /// round-off), repairs it by raising its eigenvalues to `floor`. Returns whether it was
    /// repaired.
    pub fn repair_covariance(&mut self, floor: f64) -> bool {
        self.p = (self.p + self.p.transpose()) * 0.5;
        let finite = self.p.iter().all(|v| v.is_finite());
        if finite && self.p.cholesky().is_some() {
            return false;
        }
        if !finite {
            self.p = Covariance::identity() * floor.max(1.0);
            return true;
        }
        let mut eig = self.p.symmetric_eigen();
        eig.eigenvalues = eig.eigenvalues.map(|l| l.max(floor));
        self.p = eig.recompose();
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filter() -> LegOdometryKf {
        let mut x = State::zeros();
        for (k, v) in [0.1, -0.2, 0.5, 0.3, 0.01, -0.02].iter().enumerate() {
            x[k] = *v;
        }
        for i in 0..4 {
            x[foot_index(i)] = 0.3 * i as f64;
            x[foot_index(i) + 1] = -0.2;
        }
        LegOdometryKf {
            x,
            p: Covariance::identity() * 0.01,
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let kf = filter();
        let (accel, dt, h) = (Vector3::new(0.3, -0.4, 0.2), 2e-3, 1e-6);
        let feet = [Vector3::new(0.01, 0.0, -0.02); 4];
        let r = *nalgebra::Rotation3::from_euler_angles(0.1, -0.2, 0.7).matrix();
        let a = LegOdometryKf::transition(&r, dt);
        for j in 0..STATE_DIM {
            let mut plus = kf.x;
            plus[j] += h;
            let mut minus = kf.x;
            minus[j] -= h;
            let col = (LegOdometryKf::predicted_state(&plus, &accel, &r, &feet, dt)
                - LegOdometryKf::predicted_state(&minus, &accel, &r, &feet, dt))
                / (2.0 * h);
            assert!((col - a.column(j)).amax() < 1e-9, "transition column {j}");
            for i in 0..4 {
                let col = (LegOdometryKf::measurement_of(&plus, i)
                    - LegOdometryKf::measurement_of(&minus, i))
                    / (2.0 * h);
                let jac = LegOdometryKf::measurement_jacobian(i);
                assert!((col - jac.column(j)).amax() < 1e-9, "foot {i} column {j}");
            }
        }
    }

    #[test]
    fn a_measurement_pulls_the_state_and_shrinks_the_covariance() {
        let mut kf = filter();
        let truth_v = Vector3::new(0.5, 0.0, 0.0);
        let m = FootMeasurement {
            relative_position: kf.x.fixed_rows::<3>(foot_index(0)) - kf.x.fixed_rows::<3>(0),
            velocity: truth_v,
            position_sd: Vector3::repeat(0.01),
            velocity_sd: Vector3::repeat(0.05),
        };
        let before = kf.p.trace();
        assert!(kf.update(0, &m));
        assert!(kf.p.trace() < before);
        let v = kf.x.fixed_rows::<3>(3).into_owned();
        assert!((v - truth_v).norm() < (Vector3::new(0.3, 0.01, -0.02) - truth_v).norm());
        assert!((kf.p - kf.p.transpose()).amax() < 1e-15);
    }

    #[test]
    fn a_broken_covariance_is_repaired() {
        let mut kf = filter();
        assert!(!kf.repair_covariance(1e-9));
        kf.p[(4, 4)] = -1.0;
        assert!(kf.repair_covariance(1e-9));
        assert!(kf.p.cholesky().is_some());
        kf.p[(2, 7)] = f64::NAN;
        assert!(kf.repair_covariance(1e-9));
        assert!(kf.p.cholesky().is_some());
    }
}
