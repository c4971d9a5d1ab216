//! The controllers on the state estimate (docs/estimation.md): standing and framework 2
//! walking with the IMU, encoders and contact switches only, the estimate held against the
//! simulator's truth.

use argos::ctrl::{EstimatorParams, WalkCommand};
use argos::kin::{ARGOS_URDF, RobotModel};
use argos::scenario::Flow;
use argos::sim::SimConfig;
use argos::walk::{WalkResult, WalkSetup, walk_observed};
use nalgebra::Vector3;

/// How far the estimate was from the truth over a run.
#[derive(Debug, Default)]
struct Errors {
    /// RMS of |v̂ − v| \[m/s\].
    velocity_rms: f64,
    /// Largest |roll̂ − roll| and |pitcĥ − pitch| \[rad\].
    max_tilt: f64,
    /// Horizontal |p̂ − p| at the end \[m\].
    final_position: f64,
    /// Horizontal path length of the truth \[m\].
    distance: f64,
    /// NEES of the velocity (3 dof) averaged over the run: 3 for a consistent filter.
    mean_velocity_nees: f64,
}

/// Sensors as a robot has them: the default MEMS IMU and 16-bit joint encoders.
fn robot_sensors(mut sim: SimConfig) -> SimConfig {
    sim.sensors.encoder_resolution = std::f64::consts::TAU / 65536.0;
    sim
}

fn run(setup: &WalkSetup) -> (WalkResult, Errors) {
    let model = RobotModel::argos().unwrap();
    let mut e = Errors::default();
    let (mut n, mut v2, mut nees) = (0usize, 0.0, 0.0);
    let mut previous: Option<argos::sim::RobotState> = None;
    let mut last_xy: Option<Vector3<f64>> = None;
    let r = walk_observed(&model, setup, ARGOS_URDF, None, 50.0, |sim, _, _, ctrl| {
        let truth = sim.ground_truth();
        // The estimate is of the observation the controller was given, one period back.
        if let (Some(est), Some(then)) = (ctrl.estimate(), previous.as_ref()) {
            let dv = est.linear_velocity - then.base_linear_velocity;
            v2 += dv.norm_squared();
            nees += (0..3)
                .map(|k| (dv[k] / est.velocity_sd[k]).powi(2))
                .sum::<f64>();
            n += 1;
            let (re, pe, _) = est.orientation.euler_angles();
            let (rt, pt, _) = then.base_orientation.euler_angles();
            e.max_tilt = e.max_tilt.max((re - rt).abs()).max((pe - pt).abs());
            e.final_position = (est.position - then.base_position).xy().norm();
        }
        if let Some(p) = last_xy {
            e.distance += (truth.base_position - p).xy().norm();
        }
        last_xy = Some(truth.base_position);
        previous = Some(truth);
        Flow::Continue
    })
    .unwrap();
    e.velocity_rms = (v2 / n as f64).sqrt();
    e.mean_velocity_nees = nees / n as f64;
    (r, e)
}

#[test]
fn framework_2_walks_20_s_at_0_4_m_s_on_the_estimate() {
    let mut setup = WalkSetup::force_distribution(WalkCommand::forward(0.4), 20.0)
        .estimated(EstimatorParams::default());
    setup.sim = robot_sensors(setup.sim);
    let (r, e) = run(&setup);
    println!("{e:?}\n{:?}", r.summary);
    assert!(!r.summary.fell);
    let vx = r.summary.steady_mean_base_velocity[0];
    assert!((vx - 0.4).abs() < 0.03 * 0.4, "v_x {vx}");
    assert!(
        e.velocity_rms <= 0.05,
        "velocity RMS {:.4} m/s",
        e.velocity_rms
    );
    assert!(
        e.final_position <= 0.05 * e.distance,
        "drift {:.3} m over {:.2} m",
        e.final_position,
        e.distance
    );
    assert!(
        e.max_tilt.to_degrees() <= 1.0,
        "tilt {:.3}°",
        e.max_tilt.to_degrees()
    );
}
