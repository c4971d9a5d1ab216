//! The robot's own sensors as the simulator produces them: a trunk-mounted IMU (gyro and
//! accelerometer with white noise, bias random walk, range and rate), joint encoders with
//! quantisation, and foot contact switches with a force threshold. What a state estimator
//! works from (docs/estimation.md).
//!
//! The IMU sits at the trunk frame's origin with the trunk's axes. The accelerometer reports
//! the mean acceleration over the sample interval (what an IMU's anti-aliasing filter passes)
//! minus gravity, both in the trunk frame; the gyro reports the trunk's angular velocity at the
//! sample instant. Noise is discretised from the continuous densities the data sheets give: a
//! reading that stands for an interval Δt (one sample period, or the control period when the
//! IMU is faster and its samples are averaged) has white noise σ = density / √Δt and its bias
//! walks by σ = random walk · √Δt.

use argos_kin::ImuSample;
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// A trunk IMU. The defaults are the ADIS16448 MEMS IMU of the EuRoC MAV dataset (its
/// Kalibr calibration: gyro 1.6968e-4 rad/s/√Hz, 1.9393e-5 rad/s²/√Hz; accelerometer
/// 2.0e-3 m/s²/√Hz, 3.0e-3 m/s³/√Hz) sampled at the 1 kHz control rate, with the ranges of a
/// common MEMS part (±2000 °/s, ±16 g) and no turn-on bias.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuConfig {
    /// Sample rate \[Hz\]. The observation carries at most one sample per control period: an
    /// IMU faster than the control loop delivers the mean of its samples over the period.
    pub rate: f64,
    /// Gyro white-noise density \[rad/s/√Hz\].
    pub gyro_noise_density: f64,
    /// Gyro bias random walk \[rad/s²/√Hz\].
    pub gyro_bias_random_walk: f64,
    /// Accelerometer white-noise density \[m/s²/√Hz\].
    pub accel_noise_density: f64,
    /// Accelerometer bias random walk \[m/s³/√Hz\].
    pub accel_bias_random_walk: f64,
    /// Gyro bias at the start \[rad/s\].
    pub gyro_bias: [f64; 3],
    /// Accelerometer bias at the start \[m/s²\].
    pub accel_bias: [f64; 3],
    /// Gyro range: readings saturate at ± this \[rad/s\].
    pub gyro_range: f64,
    /// Accelerometer range: readings saturate at ± this \[m/s²\].
    pub accel_range: f64,
    /// The first sample after a reset is the mean of this long at rest \[s\].
    pub startup_average: f64,
}

impl Default for ImuConfig {
    fn default() -> Self {
        ImuConfig {
            rate: 1000.0,
            gyro_noise_density: 1.6968e-4,
            gyro_bias_random_walk: 1.9393e-5,
            accel_noise_density: 2.0e-3,
            accel_bias_random_walk: 3.0e-3,
            gyro_bias: [0.0; 3],
            accel_bias: [0.0; 3],
            gyro_range: 2000f64.to_radians(),
            accel_range: 16.0 * argos_kin::GRAVITY,
            startup_average: 1.0,
        }
    }
}

impl ImuConfig {
    /// An IMU without noise or bias (for tests that isolate the estimator's own error).
    pub fn ideal() -> Self {
        ImuConfig {
            gyro_noise_density: 0.0,
            gyro_bias_random_walk: 0.0,
            accel_noise_density: 0.0,
            accel_bias_random_walk: 0.0,
            ..ImuConfig::default()
        }
    }
}

/// The sensors besides the base-state noise of [`crate::NoiseConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Seed of the IMU's noise and bias (independent of `noise.seed`, so that adding an IMU
    /// does not change a run's other noise).
    pub seed: u64,
    /// The trunk IMU.
    pub imu: ImuConfig,
    /// Joint encoder resolution \[rad\]: the angles are rounded to multiples of it (0: exact,
    /// the default, as the thesis's Simscape model had; a 16-bit joint encoder is
    /// 2π / 65536 = 9.59e-5 rad).
    pub encoder_resolution: f64,
    /// A foot reports contact when its normal force exceeds this \[N\] (default 0: the thesis's
    /// pressure sensors, F_n > 0, section 2.1).
    pub contact_threshold: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            seed: 0,
            imu: ImuConfig::default(),
            encoder_resolution: 0.0,
            contact_threshold: 0.0,
        }
    }
}

impl SensorConfig {
    /// Rejects negative, NaN or infinite parameters.
    pub fn validate(&self) -> Result<()> {
        let i = &self.imu;
        let bad = |field: &str, reason: String| {
            Err(SimError::Config {
                field: format!("sensors.{field}"),
                reason,
            })
        };
        if !(i.rate.is_finite() && i.rate > 0.0) {
            return bad(
                "imu.rate",
                format!("must be positive and finite, got {}", i.rate),
            );
        }
        for (f, v) in [
            ("imu.gyro_noise_density", i.gyro_noise_density),
            ("imu.gyro_bias_random_walk", i.gyro_bias_random_walk),
            ("imu.accel_noise_density", i.accel_noise_density),
            ("imu.accel_bias_random_walk", i.accel_bias_random_walk),
            ("imu.startup_average", i.startup_average),
            ("encoder_resolution", self.encoder_resolution),
            ("contact_threshold", self.contact_threshold),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(f, format!("must be non-negative and finite, got {v}"));
            }
        }
        for (f, v) in [
            ("imu.gyro_range", i.gyro_range),
            ("imu.accel_range", i.accel_range),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(f, format!("must be positive and finite, got {v}"));
            }
        }
        for (f, b) in [
            ("imu.gyro_bias", i.gyro_bias),
            ("imu.accel_bias", i.accel_bias),
        ] {
            if !b.iter().all(|v| v.is_finite()) {
                return bad(f, "must be finite".into());
            }
        }
        Ok(())
    }

    /// The joint angle an encoder of this resolution reports.
    pub fn encoder(&self, q: f64) -> f64 {
        let r = self.encoder_resolution;
        if r > 0.0 { (q / r).round() * r } else { q }
    }
}

/// The IMU's state between samples: its biases, noise generator and the velocity at the last
/// sample.
#[derive(Debug, Clone)]
pub(crate) struct Imu {
    config: ImuConfig,
    rng: StdRng,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    /// Time and trunk-origin world velocity of the last sample.
    last: (f64, Vector3<f64>),
    /// The sample taken in the current control period.
    sample: Option<ImuSample>,
}

impl Imu {
    /// The IMU at time `t` with the trunk origin moving at `v` (world frame).
    pub(crate) fn new(config: &SensorConfig, t: f64, v: Vector3<f64>) -> Self {
        Imu {
            config: config.imu,
            rng: StdRng::seed_from_u64(config.seed),
            gyro_bias: config.imu.gyro_bias.into(),
            accel_bias: config.imu.accel_bias.into(),
            last: (t, v),
            sample: None,
        }
    }

    /// Called at the end of every control period at time `t`: takes a sample if one is due
    /// (`rate` samples per second, aligned to t = 0), from the trunk's orientation, its world
    /// angular velocity `omega` and its origin's world velocity `v`, with `gravity` (world).
    pub(crate) fn advance(
        &mut self,
        t: f64,
        orientation: &UnitQuaternion<f64>,
        omega: &Vector3<f64>,
        v: &Vector3<f64>,
        gravity: &Vector3<f64>,
    ) {
        let c = self.config;
        let due = (t * c.rate + 1e-6).floor() > (self.last.0 * c.rate + 1e-6).floor();
        if !due {
            self.sample = None;
            return;
        }
        let dt = t - self.last.0;
        let accel_world = (v - self.last.1) / dt;
        self.sample = Some(self.measure(orientation, omega, &accel_world, gravity, dt));
        self.last = (t, *v);
    }

    /// The reading of a trunk at rest in `orientation` at start-up: the mean of
    /// `startup_average` seconds of samples (the alignment a robot makes standing still
    /// before it walks), so its white noise is that of one sample over √(rate · time).
    pub(crate) fn sample_at_rest(
        &mut self,
        orientation: &UnitQuaternion<f64>,
        gravity: &Vector3<f64>,
    ) {
        let c = self.config;
        let n = (c.rate * c.startup_average).max(1.0);
        self.config = ImuConfig {
            gyro_noise_density: c.gyro_noise_density / n.sqrt(),
            accel_noise_density: c.accel_noise_density / n.sqrt(),
            gyro_bias_random_walk: 0.0,
            accel_bias_random_walk: 0.0,
            ..c
        };
        let z = Vector3::zeros();
        self.sample = Some(self.measure(orientation, &z, &z, gravity, 1.0 / c.rate));
        self.config = c;
    }

    /// A reading of the trunk's `omega` and `accel_world` (world frame), `dt` after the
    /// previous one: noise drawn, biases walked, ranges applied.
    fn measure(
        &mut self,
        orientation: &UnitQuaternion<f64>,
        omega: &Vector3<f64>,
        accel_world: &Vector3<f64>,
        gravity: &Vector3<f64>,
        dt: f64,
    ) -> ImuSample {
        let c = self.config;
        let rng = &mut self.rng;
        let mut gauss = |sd: f64| -> Vector3<f64> {
            Vector3::from_fn(|_, _| {
                if sd > 0.0 {
                    let z: f64 = StandardNormal.sample(rng);
                    sd * z
                } else {
                    0.0
                }
            })
        };
        let gyro_noise = gauss(c.gyro_noise_density / dt.sqrt());
        let accel_noise = gauss(c.accel_noise_density / dt.sqrt());
        self.gyro_bias += gauss(c.gyro_bias_random_walk * dt.sqrt());
        self.accel_bias += gauss(c.accel_bias_random_walk * dt.sqrt());
        let clip = |x: Vector3<f64>, range: f64| x.map(|e| e.clamp(-range, range));
        let gyro = orientation.inverse_transform_vector(omega) + self.gyro_bias + gyro_noise;
        let accel = orientation.inverse_transform_vector(&(accel_world - gravity))
            + self.accel_bias
            + accel_noise;
        ImuSample {
            gyro: clip(gyro, c.gyro_range),
            accel: clip(accel, c.accel_range),
        }
    }

    /// The sample of the current control period, if one was taken.
    pub(crate) fn sample(&self) -> Option<ImuSample> {
        self.sample
    }

    /// The current biases (gyro, accelerometer), for tests and evaluation.
    pub(crate) fn biases(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.gyro_bias, self.accel_bias)
    }
}
