//! State estimation: the trunk's pose and twist from what a robot senses (the IMU, the joint
//! encoders and the foot contact switches), so that a controller can run without the
//! simulator's truth (docs/estimation.md).
//!
//! [`StateEstimator::update`] reads like the estimator:
//! 1. check the IMU sample (a NaN or out-of-range sample is rejected and counted; a missing one
//!    is counted; either way the last good sample is held and the filter keeps predicting);
//! 2. orientation: the gyro integrated, tilt corrected by gravity ([`AttitudeFilter`]);
//! 3. position and velocity: predict with the IMU's acceleration, correct with each stance
//!    foot's leg odometry ([`LegOdometryKf`]), inflating a foot's noise when it slips;
//! 4. keep the covariance positive definite (repaired and counted if not).
//!
//! [`EstimatedController`] puts an estimator in front of any [`crate::Controller`].

pub mod attitude;
pub mod estimated;
pub mod kalman;

pub use attitude::AttitudeFilter;
pub use estimated::EstimatedController;
pub use kalman::{FootMeasurement, LegOdometryKf};

use argos_kin::{
    GRAVITY, ImuSample, LegId, NUM_LEGS, Observation, RobotModel, check_finite, leg_joints,
};
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::CtrlError;
use kalman::{BIAS, Covariance, ProcessNoise, State, foot_index};

/// The estimator's tuning. The noises are the filter's model of its inputs, not the sensors'
/// data-sheet values: the leg odometry's errors (foot rolling, impacts, link compliance) are
/// much larger than the encoders'.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorParams {
    /// The IMU's sample rate \[Hz\]: a gap longer than 1.5 sample periods is a missing sample.
    pub imu_rate: f64,
    /// Gyro range \[rad/s\]: a reading at or beyond it is rejected (saturated).
    pub gyro_range: f64,
    /// Accelerometer range \[m/s²\]: a reading at or beyond it is rejected (saturated).
    pub accel_range: f64,
    /// Tilt-correction gain of the attitude filter \[1/s\] (the inverse of its time constant).
    pub attitude_kp: f64,
    /// Gyro-bias gain of the attitude filter \[1/s²\].
    pub attitude_ki: f64,
    /// The accelerometer corrects the tilt only while its magnitude is within this fraction of
    /// g (beyond it, in an impact or a fall, it measures anything but gravity). Inside the gate
    /// every sample has the same weight: weighting by the magnitude biases the tilt in a gait
    /// whose vertical and forward accelerations are correlated (measured: 1.5° of pitch).
    pub accel_gate: f64,
    /// Process noise of the trunk position \[m/√s\].
    pub process_position: f64,
    /// Process noise of the trunk's horizontal velocity (the IMU acceleration's error: a tilt
    /// error of δ puts g δ into it) \[m/s/√s\].
    pub process_velocity: f64,
    /// Process noise of the trunk's vertical velocity (the accelerometer's own noise; a tilt
    /// error changes it only to second order) \[m/s/√s\].
    pub process_vertical_velocity: f64,
    /// Process noise of the accelerometer-bias state (the sensor's bias walk and the slowly
    /// changing tilt error it also takes up) \[m/s²/√s\].
    pub process_accel_bias: f64,
    /// Initial standard deviation of the accelerometer bias \[m/s²\].
    pub initial_accel_bias_sd: f64,
    /// Process noise of a stance foot's position \[m/√s\].
    pub process_stance_foot: f64,
    /// Process noise of a swing foot's position \[m/√s\] (large: it moves freely).
    pub process_swing_foot: f64,
    /// Standard deviation of a stance foot's kinematic position, horizontal \[m\].
    pub foot_position_sd: f64,
    /// Standard deviation of a stance foot's kinematic position, vertical (the ground yields
    /// under a compliant contact) \[m\].
    pub foot_vertical_position_sd: f64,
    /// Standard deviation of the horizontal trunk velocity a stance foot implies \[m/s\].
    pub foot_velocity_sd: f64,
    /// Standard deviation of the vertical trunk velocity a stance foot implies (a compliant
    /// ground moves under a foot whose load changes) \[m/s\].
    pub foot_vertical_velocity_sd: f64,
    /// A foot in contact is trusted in proportion to its sensed normal force, fully from this
    /// fraction of the robot's weight on (0: fully whenever the contact switch is closed, for a
    /// robot without force sensing). Its noise is divided by the trust. Weighting by the load
    /// treats touch-down and lift-off alike: a ramp after touch-down alone trusts the foot
    /// rising out of a compliant ground more than the foot sinking in, and the height drifts
    /// down (measured: 0.1–0.2 m in 20 s).
    pub trust_load: f64,
    /// χ² threshold (3 degrees of freedom) of a foot's velocity innovation above which the foot
    /// is taken as slipping (16.27: the 99.9 % quantile).
    pub slip_gate: f64,
    /// Initial standard deviation of the trunk position \[m\].
    pub initial_position_sd: f64,
    /// Initial standard deviation of the trunk velocity \[m/s\].
    pub initial_velocity_sd: f64,
    /// Smallest eigenvalue a repaired covariance gets.
    pub covariance_floor: f64,
}

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams {
            imu_rate: 1000.0,
            gyro_range: 2000f64.to_radians(),
            accel_range: 16.0 * GRAVITY,
            attitude_kp: 0.1,
            attitude_ki: 0.0,
            accel_gate: 0.5,
            process_position: 0.005,
            process_velocity: 0.15,
            process_vertical_velocity: 0.02,
            process_accel_bias: 0.01,
            initial_accel_bias_sd: 0.1,
            process_stance_foot: 0.005,
            process_swing_foot: 5.0,
            foot_position_sd: 0.01,
            foot_vertical_position_sd: 0.02,
            foot_velocity_sd: 0.1,
            foot_vertical_velocity_sd: 1.0,
            trust_load: 0.25,
            slip_gate: 16.27,
            initial_position_sd: 0.01,
            initial_velocity_sd: 0.1,
            covariance_floor: 1e-12,
        }
    }
}

impl EstimatorParams {
    /// Rejects non-positive or non-finite values.
    pub fn validate(&self) -> Result<(), CtrlError> {
        for (name, v) in [
            ("imu_rate", self.imu_rate),
            ("gyro_range", self.gyro_range),
            ("accel_range", self.accel_range),
            ("accel_gate", self.accel_gate),
            ("process_position", self.process_position),
            ("process_velocity", self.process_velocity),
            ("process_vertical_velocity", self.process_vertical_velocity),
            ("process_accel_bias", self.process_accel_bias),
            ("initial_accel_bias_sd", self.initial_accel_bias_sd),
            ("process_stance_foot", self.process_stance_foot),
            ("process_swing_foot", self.process_swing_foot),
            ("foot_position_sd", self.foot_position_sd),
            ("foot_vertical_position_sd", self.foot_vertical_position_sd),
            ("foot_velocity_sd", self.foot_velocity_sd),
            ("foot_vertical_velocity_sd", self.foot_vertical_velocity_sd),
            ("slip_gate", self.slip_gate),
            ("initial_position_sd", self.initial_position_sd),
            ("initial_velocity_sd", self.initial_velocity_sd),
            ("covariance_floor", self.covariance_floor),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CtrlError::Parameter(format!(
                    "estimator {name} must be positive and finite, got {v}"
                )));
            }
        }
        for (name, v) in [
            ("attitude_kp", self.attitude_kp),
            ("attitude_ki", self.attitude_ki),
            ("trust_load", self.trust_load),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CtrlError::Parameter(format!(
                    "estimator {name} must be non-negative and finite, got {v}"
                )));
            }
        }
        Ok(())
    }
}

/// The recoverable faults the estimator survived.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct EstimatorFaults {
    /// IMU samples rejected (NaN, infinite, or at the sensor's range).
    pub imu_rejected: u64,
    /// Control periods past a missing IMU sample (the last good one held).
    pub imu_missing: u64,
    /// Covariances repaired (not symmetric positive definite).
    pub covariance_repairs: u64,
    /// Foot measurements that failed the slip gate (their noise inflated).
    pub slips: u64,
    /// Foot updates skipped because the innovation covariance was not positive definite.
    pub update_failures: u64,
}

/// What the estimator believes, world frame (its origin and heading are the robot's at the
/// start: x, y and yaw start at 0, z at the feet's height above a ground at z = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaseEstimate {
    /// Time of the estimate \[s\].
    pub t: f64,
    /// Trunk-frame origin \[m\].
    pub position: Vector3<f64>,
    /// Trunk orientation, body → world.
    pub orientation: UnitQuaternion<f64>,
    /// Trunk-origin velocity \[m/s\].
    pub linear_velocity: Vector3<f64>,
    /// Trunk angular velocity \[rad/s\].
    pub angular_velocity: Vector3<f64>,
    /// The gyro bias the attitude filter has learnt \[rad/s\].
    pub gyro_bias: Vector3<f64>,
    /// Standard deviations of the position \[m\].
    pub position_sd: Vector3<f64>,
    /// Standard deviations of the velocity \[m/s\].
    pub velocity_sd: Vector3<f64>,
    /// How much each foot's odometry is trusted, 0 (swing) … 1.
    pub foot_trust: [f64; NUM_LEGS],
    /// Feet whose odometry failed the slip gate this tick.
    pub slipping: [bool; NUM_LEGS],
    /// The faults so far.
    pub faults: EstimatorFaults,
}

/// One leg's odometry, world axes (see `StateEstimator::leg_odometry`).
#[derive(Debug, Clone, Copy)]
struct LegOdometry {
    contact_point: Vector3<f64>,
    trunk_velocity: Vector3<f64>,
    rolling_velocity: Vector3<f64>,
}

/// The estimator: an attitude filter and a leg-odometry Kalman filter.
#[derive(Debug, Clone)]
pub struct StateEstimator {
    params: EstimatorParams,
    model: RobotModel,
    attitude: AttitudeFilter,
    kf: LegOdometryKf,
    /// The last good IMU sample and its time.
    imu: Option<(f64, ImuSample)>,
    /// Time of the last update.
    t: f64,
    /// The robot's weight \[N\].
    weight: f64,
    estimate: BaseEstimate,
    faults: EstimatorFaults,
}

impl StateEstimator {
    /// An estimator for `model`, to be started with [`StateEstimator::reset`].
    pub fn new(model: &RobotModel, params: EstimatorParams) -> Result<Self, CtrlError> {
        params.validate()?;
        Ok(StateEstimator {
            params,
            model: model.clone(),
            attitude: AttitudeFilter::level(),
            kf: LegOdometryKf {
                x: State::zeros(),
                p: Covariance::identity(),
            },
            imu: None,
            t: 0.0,
            weight: model.total_mass() * GRAVITY,
            estimate: BaseEstimate {
                t: 0.0,
                position: Vector3::zeros(),
                orientation: UnitQuaternion::identity(),
                linear_velocity: Vector3::zeros(),
                angular_velocity: Vector3::zeros(),
                gyro_bias: Vector3::zeros(),
                position_sd: Vector3::zeros(),
                velocity_sd: Vector3::zeros(),
                foot_trust: [0.0; NUM_LEGS],
                slipping: [false; NUM_LEGS],
                faults: EstimatorFaults::default(),
            },
            faults: EstimatorFaults::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &EstimatorParams {
        &self.params
    }

    /// The latest estimate.
    pub fn estimate(&self) -> &BaseEstimate {
        &self.estimate
    }

    /// The Kalman filter's state and covariance.
    pub fn filter(&self) -> &LegOdometryKf {
        &self.kf
    }

    /// Replaces the Kalman filter's covariance (a prior from elsewhere); a matrix that is not
    /// positive definite is repaired at the next update, and counted.
    pub fn set_covariance(&mut self, p: Covariance) {
        self.kf.p = p;
    }

    /// Starts at `obs`, the robot on level ground: roll and pitch from its IMU sample (level
    /// without one), x, y and yaw 0, the height from the feet, the velocity that its feet in
    /// contact imply (all four feet if none has closed its switch yet: put onto the ground).
    pub fn reset(&mut self, obs: &Observation) -> Result<(), CtrlError> {
        check_joints(obs)?;
        self.imu = obs.imu.filter(|s| self.usable(s)).map(|s| (obs.t, s));
        self.attitude = match &self.imu {
            Some((_, s)) => AttitudeFilter::from_gravity(&s.accel),
            None => AttitudeFilter::level(),
        };
        self.kf = LegOdometryKf {
            x: self.initial_state(obs),
            p: self.initial_covariance(),
        };
        self.t = obs.t;
        self.faults = EstimatorFaults::default();
        self.publish(obs, [false; NUM_LEGS]);
        Ok(())
    }

    /// The filter's state at a reset: the contact points (the bottoms of the foot spheres) on
    /// the ground at z = 0 below the start, the trunk above them at x = y = 0, moving as the
    /// feet in contact say (all four feet if none has closed its switch yet: the feet were
    /// just put onto the ground), the accelerometer bias zero.
    fn initial_state(&self, obs: &Observation) -> State {
        let legs = self.leg_odometry(obs, &self.held_sample());
        let height = -legs.iter().map(|l| l.contact_point.z).sum::<f64>() / NUM_LEGS as f64;
        let p = Vector3::new(0.0, 0.0, height);
        let any = obs.contact.iter().any(|c| *c);
        let stance: Vec<Vector3<f64>> = (0..NUM_LEGS)
            .filter(|&i| obs.contact[i] || !any)
            .map(|i| legs[i].trunk_velocity)
            .collect();
        let v = stance.iter().sum::<Vector3<f64>>() / stance.len() as f64;
        let mut x = State::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&p);
        x.fixed_rows_mut::<3>(3).copy_from(&v);
        for (i, leg) in legs.iter().enumerate() {
            x.fixed_rows_mut::<3>(foot_index(i))
                .copy_from(&(p + leg.contact_point));
        }
        x
    }

    /// The filter's covariance at a reset, from the initial standard deviations.
    fn initial_covariance(&self) -> Covariance {
        let pm = &self.params;
        let mut cov = Covariance::zeros();
        for k in 0..3 {
            cov[(k, k)] = pm.initial_position_sd.powi(2);
            cov[(3 + k, 3 + k)] = pm.initial_velocity_sd.powi(2);
            cov[(BIAS + k, BIAS + k)] = pm.initial_accel_bias_sd.powi(2);
            for i in 0..NUM_LEGS {
                let j = foot_index(i) + k;
                cov[(j, j)] = pm.initial_position_sd.powi(2) + pm.foot_position_sd.powi(2);
            }
        }
        cov
    }

    /// One estimator step with the sensors of `obs` (its base fields are not read).
    pub fn update(&mut self, obs: &Observation) -> Result<&BaseEstimate, CtrlError> {
        check_joints(obs)?;
        let dt = obs.t - self.t;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CtrlError::Observation(format!(
                "estimator: time must advance, got {} after {}",
                obs.t, self.t
            )));
        }
        let sample = self.take_imu(obs);
        self.update_attitude(&sample, dt);
        let trust = self.foot_trust(obs);
        let legs = self.leg_odometry(obs, &sample);
        self.predict(&legs, &sample, &trust, dt);
        let slipping = self.correct_with_legs(&legs, &trust);
        if self.kf.repair_covariance(self.params.covariance_floor) {
            self.faults.covariance_repairs += 1;
        }
        self.t = obs.t;
        self.publish(obs, slipping);
        Ok(&self.estimate)
    }

    /// `obs` with its base pose and twist replaced by the latest estimate.
    pub fn apply(&self, obs: &Observation) -> Observation {
        let e = &self.estimate;
        Observation {
            base_position: e.position,
            base_orientation: e.orientation,
            base_linear_velocity: e.linear_velocity,
            base_angular_velocity: e.angular_velocity,
            ..*obs
        }
    }

    fn usable(&self, s: &ImuSample) -> bool {
        let within =
            |v: &Vector3<f64>, range: f64| v.iter().all(|x| x.is_finite() && x.abs() < range);
        within(&s.gyro, self.params.gyro_range) && within(&s.accel, self.params.accel_range)
    }

    /// Step 1: this period's IMU sample if it is good, else the last good one (counted).
    fn take_imu(&mut self, obs: &Observation) -> ImuSample {
        match obs.imu {
            Some(s) if self.usable(&s) => self.imu = Some((obs.t, s)),
            Some(_) => self.faults.imu_rejected += 1,
            None => {}
        }
        let last = self.imu.map_or(f64::NEG_INFINITY, |(t, _)| t);
        if obs.t - last > 1.5 / self.params.imu_rate {
            self.faults.imu_missing += 1;
        }
        self.held_sample()
    }

    /// The last good IMU sample; before any, the reading of a trunk at rest in the estimated
    /// orientation.
    fn held_sample(&self) -> ImuSample {
        self.imu.map_or(
            ImuSample {
                gyro: Vector3::zeros(),
                accel: self
                    .attitude
                    .orientation()
                    .inverse_transform_vector(&Vector3::new(0.0, 0.0, GRAVITY)),
            },
            |(_, s)| s,
        )
    }

    /// Step 2: the orientation.
    fn update_attitude(&mut self, s: &ImuSample, dt: f64) {
        let p = &self.params;
        let deviation = (s.accel.norm() - GRAVITY).abs() / GRAVITY;
        let accel = (deviation < p.accel_gate).then_some((&s.accel, 1.0));
        self.attitude
            .update(&s.gyro, accel, p.attitude_kp, p.attitude_ki, dt);
    }

    /// Each foot's trust: 0 with the contact switch open, else its load over
    /// `trust_load` × the robot's weight, at most 1.
    fn foot_trust(&self, obs: &Observation) -> [f64; NUM_LEGS] {
        let full = self.params.trust_load * self.weight;
        std::array::from_fn(|i| match (obs.contact[i], full > 0.0) {
            (false, _) => 0.0,
            (true, false) => 1.0,
            (true, true) => (obs.foot_forces[i].z / full).clamp(0.0, 1.0),
        })
    }

    /// Step 3a: the prediction with the IMU's world acceleration; a stance foot's contact
    /// point moves with its rolling centre.
    fn predict(
        &mut self,
        legs: &[LegOdometry; NUM_LEGS],
        s: &ImuSample,
        trust: &[f64; NUM_LEGS],
        dt: f64,
    ) {
        let p = &self.params;
        let accel = self.attitude.orientation() * s.accel - Vector3::new(0.0, 0.0, GRAVITY);
        let stance = trust.map(|w| w > 0.0);
        let q_feet = stance.map(|on| {
            if on {
                p.process_stance_foot
            } else {
                p.process_swing_foot
            }
        });
        let rolling = std::array::from_fn(|i| {
            if stance[i] {
                legs[i].rolling_velocity
            } else {
                Vector3::zeros()
            }
        });
        let noise = ProcessNoise {
            position: p.process_position,
            velocity: Vector3::new(
                p.process_velocity,
                p.process_velocity,
                p.process_vertical_velocity,
            ),
            bias: p.process_accel_bias,
            feet: q_feet,
        };
        let r = *self.attitude.orientation().to_rotation_matrix().matrix();
        self.kf.predict(&accel, &r, &rolling, dt, &noise);
    }

    /// What each leg's encoders and the gyro say about its foot, world axes: the foot's
    /// contact point (the bottom of its sphere) relative to the trunk origin, the trunk
    /// velocity that keeps the contact point's material point still, and the velocity at which
    /// the contact point moves as the foot rolls.
    fn leg_odometry(&self, obs: &Observation, s: &ImuSample) -> [LegOdometry; NUM_LEGS] {
        let r = self.attitude.orientation();
        let omega = self.attitude.angular_velocity_body(&s.gyro);
        std::array::from_fn(|i| {
            let leg = LegId::ALL[i];
            let (q, qd) = (leg_joints(&obs.q, leg), leg_joints(&obs.qd, leg));
            let model = &self.model.legs[i];
            let centre = model.foot_position_body(&q);
            let centre_velocity = model.foot_velocity(&q, &qd) + omega.cross(&centre);
            // The foot link's angular velocity: the trunk's and its three joints'.
            let axes = model.frames(&q).joint_axes;
            let omega_foot = r * (omega + (0..3).map(|k| axes[k] * qd[k]).sum::<Vector3<f64>>());
            let down = Vector3::new(0.0, 0.0, -model.foot_radius);
            let rolling_velocity = -omega_foot.cross(&down);
            LegOdometry {
                contact_point: r * centre + down,
                trunk_velocity: -(r * centre_velocity) + rolling_velocity,
                rolling_velocity,
            }
        })
    }

    /// Step 3b: each trusted foot's odometry; returns the feet that failed the slip gate.
    fn correct_with_legs(
        &mut self,
        legs: &[LegOdometry; NUM_LEGS],
        trust: &[f64; NUM_LEGS],
    ) -> [bool; NUM_LEGS] {
        let p = self.params;
        let mut slipping = [false; NUM_LEGS];
        for i in 0..NUM_LEGS {
            if trust[i] <= 0.0 {
                continue;
            }
            let mut m = FootMeasurement {
                relative_position: legs[i].contact_point,
                velocity: legs[i].trunk_velocity,
                position_sd: Vector3::new(
                    p.foot_position_sd,
                    p.foot_position_sd,
                    p.foot_vertical_position_sd,
                ) / trust[i],
                velocity_sd: Vector3::new(
                    p.foot_velocity_sd,
                    p.foot_velocity_sd,
                    p.foot_vertical_velocity_sd,
                ) / trust[i],
            };
            let d2 = self.kf.velocity_gate(&m);
            if d2 > p.slip_gate {
                slipping[i] = true;
                self.faults.slips += 1;
                let inflation = (d2 / p.slip_gate).sqrt();
                m.position_sd *= inflation;
                m.velocity_sd *= inflation;
            }
            if !self.kf.update(i, &m) {
                self.faults.update_failures += 1;
            }
        }
        slipping
    }

    fn publish(&mut self, obs: &Observation, slipping: [bool; NUM_LEGS]) {
        let x = &self.kf.x;
        let p = &self.kf.p;
        let r = self.attitude.orientation();
        let gyro = self.imu.map_or(Vector3::zeros(), |(_, s)| s.gyro);
        let trust = self.foot_trust(obs);
        self.estimate = BaseEstimate {
            t: obs.t,
            position: x.fixed_rows::<3>(0).into_owned(),
            orientation: r,
            linear_velocity: x.fixed_rows::<3>(3).into_owned(),
            angular_velocity: r * self.attitude.angular_velocity_body(&gyro),
            gyro_bias: self.attitude.gyro_bias(),
            position_sd: Vector3::from_fn(|k, _| p[(k, k)].max(0.0).sqrt()),
            velocity_sd: Vector3::from_fn(|k, _| p[(3 + k, 3 + k)].max(0.0).sqrt()),
            foot_trust: trust,
            slipping,
            faults: self.faults,
        };
    }
}

fn check_joints(obs: &Observation) -> Result<(), CtrlError> {
    check_finite("estimator joint angles", &obs.q)
        .and_then(|_| check_finite("estimator joint speeds", &obs.qd))
        .map_err(|e| CtrlError::Observation(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An observation of Argos standing still in its stance, level, with an ideal IMU sample.
    fn standing(t: f64) -> Observation {
        let model = RobotModel::argos().unwrap();
        let mut obs = Observation::at_rest();
        obs.t = t;
        obs.q = model.stance;
        obs.contact = [true; NUM_LEGS];
        let load = model.total_mass() * GRAVITY / NUM_LEGS as f64;
        obs.foot_forces = [Vector3::new(0.0, 0.0, load); NUM_LEGS];
        obs.imu = Some(ImuSample {
            gyro: Vector3::zeros(),
            accel: Vector3::new(0.0, 0.0, GRAVITY),
        });
        obs
    }

    fn estimator() -> StateEstimator {
        let model = RobotModel::argos().unwrap();
        let mut e = StateEstimator::new(&model, EstimatorParams::default()).unwrap();
        e.reset(&standing(0.0)).unwrap();
        e
    }

    #[test]
    fn bad_and_missing_imu_samples_are_counted_and_the_filter_keeps_predicting() {
        let mut e = estimator();
        let mut t = 0.0;
        let mut step = |e: &mut StateEstimator, imu: Option<ImuSample>| {
            t += 1e-3;
            let mut obs = standing(t);
            obs.imu = imu;
            *e.update(&obs).unwrap()
        };
        let nan = ImuSample {
            gyro: Vector3::new(f64::NAN, 0.0, 0.0),
            accel: Vector3::new(0.0, 0.0, GRAVITY),
        };
        let saturated = ImuSample {
            gyro: Vector3::zeros(),
            accel: Vector3::new(0.0, 0.0, 16.0 * GRAVITY),
        };
        let a = step(&mut e, Some(nan));
        let b = step(&mut e, Some(saturated));
        let c = step(&mut e, None);
        let d = step(&mut e, None);
        assert_eq!(d.faults.imu_rejected, 2);
        // The last good sample was at t = 0: from 2 ms on the gap exceeds 1.5 periods.
        assert_eq!(d.faults.imu_missing, 3);
        for x in [a, b, c, d] {
            assert!(x.position.iter().all(|v| v.is_finite()));
            assert!(x.orientation.angle() < 1e-9, "held the level sample");
            assert!(x.linear_velocity.norm() < 1e-3, "{}", x.linear_velocity);
        }
    }

    #[test]
    fn a_covariance_that_is_not_positive_definite_is_repaired_and_counted() {
        let mut e = estimator();
        let mut p = Covariance::identity() * 1e-4;
        p[(3, 3)] = -1.0;
        e.set_covariance(p);
        let est = *e.update(&standing(1e-3)).unwrap();
        assert_eq!(est.faults.covariance_repairs, 1);
        assert!(e.filter().p.cholesky().is_some());
        assert!(est.velocity_sd.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn bad_joint_readings_and_time_are_typed_errors() {
        let mut e = estimator();
        let mut obs = standing(1e-3);
        obs.q[4] = f64::NAN;
        assert!(matches!(e.update(&obs), Err(CtrlError::Observation(_))));
        assert!(matches!(
            e.update(&standing(0.0)),
            Err(CtrlError::Observation(_))
        ));
        let bad = EstimatorParams {
            foot_velocity_sd: -1.0,
            ..Default::default()
        };
        let model = RobotModel::argos().unwrap();
        assert!(matches!(
            StateEstimator::new(&model, bad),
            Err(CtrlError::Parameter(_))
        ));
    }

    #[test]
    fn standing_still_the_estimate_stays_put() {
        let mut e = estimator();
        let p0 = e.estimate().position;
        for k in 1..=2000 {
            e.update(&standing(k as f64 * 1e-3)).unwrap();
        }
        let est = e.estimate();
        assert!((est.position - p0).norm() < 1e-9, "{}", est.position - p0);
        assert!(est.linear_velocity.norm() < 1e-9);
        // The height is the stance's: the feet's contact points at z = 0.
        let model = RobotModel::argos().unwrap();
        let feet = model.foot_positions_body(&model.stance);
        let z = -(0..NUM_LEGS)
            .map(|i| feet[i].z - model.legs[i].foot_radius)
            .sum::<f64>()
            / NUM_LEGS as f64;
        assert!((est.position.z - z).abs() < 1e-12);
    }
}
