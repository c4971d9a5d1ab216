//! The controllers on the state estimate (docs/estimation.md): standing and framework 2
//! walking with the IMU, encoders and contact switches only, the estimate held against the
//! simulator's truth; a slipping foot and a stuck contact sensor.

use argos::ctrl::{
    BaseEstimate, Controller, CtrlError, EstimatedController, EstimatorParams,
    ForceDistributionController, ForceDistributionParams, JointPdStand, WalkCommand,
};
use argos::kin::{JointCommand, Observation, RobotModel};
use argos::scenario::{self, Flow, RunSummary};
use argos::sim::{FrictionPatch, RobotState, Sim, SimConfig};

/// How far the estimate was from the truth over a run (after `from` seconds).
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
    /// The velocity's NEES (3 dof) averaged over the run: 3 for a consistent filter.
    mean_velocity_nees: f64,
    /// Per tick: time, |v̂ − v|, the largest velocity standard deviation.
    trace: Vec<(f64, f64, f64)>,
}

/// Sensors as a robot has them: the default MEMS IMU with turn-on biases as a calibrated one
/// leaves them (0.03 °/s, 3 mg: an accelerometer bias b tilts the estimate by b / g, which no
/// filter can tell from a tilt at rest) and 16-bit joint encoders.
fn robot_sensors() -> SimConfig {
    let mut sim = SimConfig::default();
    sim.sensors.encoder_resolution = std::f64::consts::TAU / 65536.0;
    sim.sensors.imu.gyro_bias = [5e-4, -3e-4, 4e-4];
    sim.sensors.imu.accel_bias = [0.03, -0.02, 0.03];
    sim
}

/// Runs `ctrl` (which must be behind an estimator) on `sim` for `duration` and compares its
/// estimate with the truth.
fn measure(sim: &mut Sim, ctrl: &mut dyn Controller, duration: f64) -> (RunSummary, Errors) {
    let mut e = Errors::default();
    let (mut n, mut v2, mut nees) = (0usize, 0.0, 0.0);
    let mut previous: Option<RobotState> = None;
    let summary = scenario::run(sim, ctrl, duration, |sim, _, _, ctrl| {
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
            e.distance += (truth.base_position - then.base_position).xy().norm();
            e.trace.push((est.t, dv.norm(), est.velocity_sd.max()));
        }
        previous = Some(truth);
        Flow::Continue
    });
    e.velocity_rms = (v2 / n as f64).sqrt();
    e.mean_velocity_nees = nees / n as f64;
    (summary, e)
}

/// Framework 2 at `vx` behind an estimator on `config`, and the simulator ready to start it.
fn framework_2(vx: f64, config: SimConfig) -> (Sim, EstimatedController) {
    let model = RobotModel::argos().unwrap();
    let inner = ForceDistributionController::new(
        model.clone(),
        ForceDistributionParams::default(),
        WalkCommand::forward(vx),
    )
    .unwrap();
    let mut sim = Sim::new(model.clone(), config).unwrap();
    sim.reset(&RobotState::standing(
        &model,
        inner.initial_joint_angles(),
        0.0,
        0.0,
    ))
    .unwrap();
    let ctrl =
        EstimatedController::new(&model, EstimatorParams::default(), Box::new(inner)).unwrap();
    (sim, ctrl)
}

#[test]
fn standing_10_s_on_the_estimate() {
    let model = RobotModel::argos().unwrap();
    let mut sim = Sim::new(model.clone(), robot_sensors()).unwrap();
    let stand = JointPdStand::for_robot(&model).unwrap();
    let mut ctrl =
        EstimatedController::new(&model, EstimatorParams::default(), Box::new(stand)).unwrap();
    let (s, e) = measure(&mut sim, &mut ctrl, 10.0);
    println!(
        "standing: velocity RMS {:.4} m/s, tilt {:.3}°, drift {:.4} m, NEES {:.2}",
        e.velocity_rms,
        e.max_tilt.to_degrees(),
        e.final_position,
        e.mean_velocity_nees
    );
    assert!(!s.fell);
    assert!(
        e.velocity_rms <= 0.05,
        "velocity RMS {:.4} m/s",
        e.velocity_rms
    );
    assert!(
        e.max_tilt.to_degrees() <= 1.0,
        "tilt {:.3}°",
        e.max_tilt.to_degrees()
    );
    // Standing, the position must not drift at all (nothing is walked): within 1 cm.
    assert!(e.final_position <= 0.01, "drift {:.4} m", e.final_position);
}

#[test]
fn framework_2_walks_20_s_at_0_4_m_s_on_the_estimate() {
    let (mut sim, mut ctrl) = framework_2(0.4, robot_sensors());
    let (s, e) = measure(&mut sim, &mut ctrl, 20.0);
    println!(
        "walking: velocity RMS {:.4} m/s, tilt {:.3}°, drift {:.3} m over {:.2} m, NEES {:.2}",
        e.velocity_rms,
        e.max_tilt.to_degrees(),
        e.final_position,
        e.distance,
        e.mean_velocity_nees
    );
    assert!(!s.fell);
    let vx = s.steady_mean_base_velocity[0];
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

#[test]
fn a_foot_slipping_on_a_low_friction_patch_is_ridden_out() {
    let mut config = robot_sensors();
    config.friction_patches.push(FrictionPatch {
        x: [1.6, 2.0],
        y: [-1.0, 1.0],
        mu_static: 0.15,
        mu_kinetic: 0.1,
    });
    let (mut sim, mut ctrl) = framework_2(0.4, config);
    let (s, e) = measure(&mut sim, &mut ctrl, 10.0);
    let faults = ctrl.estimate().unwrap().faults;
    println!(
        "slip: max foot slip {:.3} m, {faults:?}, velocity RMS {:.4}",
        s.max_foot_slip, e.velocity_rms
    );
    assert!(!s.fell);
    assert!(
        s.max_foot_slip >= 0.05,
        "the patch must make a foot slip 5 cm: {:.3} m",
        s.max_foot_slip
    );
    assert!(faults.slips > 0, "the slip gate never fired");
    // The estimate recovers: its error over the last 2 s is as small as on good ground.
    let tail: Vec<f64> = e.trace.iter().filter(|x| x.0 > 8.0).map(|x| x.1).collect();
    let tail_rms = (tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64).sqrt();
    assert!(
        tail_rms <= 0.05,
        "velocity RMS after the patch {tail_rms:.4}"
    );
}

/// `inner` with foot `leg`'s contact switch and force sensor stuck at "loaded" from `from` for
/// `duration` seconds (the foot in fact swinging part of the time).
struct StuckContact {
    inner: EstimatedController,
    leg: usize,
    from: f64,
    duration: f64,
}

impl Controller for StuckContact {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn reset(&mut self, obs: &Observation) -> Result<(), CtrlError> {
        self.inner.reset(obs)
    }
    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        let mut o = *obs;
        if t >= self.from && t < self.from + self.duration {
            o.contact[self.leg] = true;
            o.foot_forces[self.leg].z = 300.0;
        }
        self.inner.update(t, &o)
    }
    fn estimate(&self) -> Option<&BaseEstimate> {
        self.inner.estimate()
    }
}

#[test]
fn a_contact_sensor_stuck_for_50_ms_is_caught_by_the_slip_gate() {
    let (mut sim, inner) = framework_2(0.4, robot_sensors());
    // Find a time at which foot 0 swings: run the same walk to 4 s and look.
    let mut probe = framework_2(0.4, robot_sensors());
    let mut swing_start = None;
    scenario::run(&mut probe.0, &mut probe.1, 4.0, |_, obs, _, _| {
        if obs.t > 3.0 && !obs.contact[0] && swing_start.is_none() {
            swing_start = Some(obs.t);
        }
        Flow::Continue
    });
    let from = swing_start.expect("foot 0 swings") + 0.02;
    let mut ctrl = StuckContact {
        inner,
        leg: 0,
        from,
        duration: 0.05,
    };
    let (s, e) = measure(&mut sim, &mut ctrl, 6.0);
    let faults = ctrl.estimate().unwrap().faults;
    let window: Vec<f64> = e
        .trace
        .iter()
        .filter(|x| x.0 >= from && x.0 < from + 0.3)
        .map(|x| x.1)
        .collect();
    let worst = window.iter().copied().fold(0.0, f64::max);
    println!("stuck contact at {from:.3} s: worst |dv| {worst:.3} m/s, {faults:?}");
    assert!(!s.fell);
    assert!(faults.slips > 0, "the gate must see the swinging foot");
    assert!(
        worst < 0.15,
        "velocity error {worst:.3} m/s while the sensor was stuck"
    );
}

#[test]
fn framework_2_on_the_estimate_rides_out_its_pushes_the_step_and_the_slopes() {
    use argos::walk::{TerrainKind, WalkSetup, walk};
    let model = RobotModel::argos().unwrap();
    let a = 10f64.to_radians();
    let on_estimate = |vx: f64, secs: f64| {
        let mut s = WalkSetup::force_distribution(WalkCommand::forward(vx), secs)
            .estimated(EstimatorParams::default());
        s.sim = robot_sensors();
        s
    };
    // Framework 2's limits on the truth (docs/controllers.md): pushes of 350 N lateral and
    // 300 N forward for 0.2 s, a 3 cm step down, 10° slopes.
    for (name, setup) in [
        (
            "350 N lateral",
            on_estimate(0.4, 6.0).push([0.0, 350.0, 0.0], 3.0, 0.2),
        ),
        (
            "300 N forward",
            on_estimate(0.4, 6.0).push([300.0, 0.0, 0.0], 3.0, 0.2),
        ),
        (
            "3 cm step down",
            on_estimate(0.4, 8.0).on(TerrainKind::Step { height: -0.03 }),
        ),
        (
            "10° up",
            on_estimate(0.3, 12.0).on(TerrainKind::Ramp { angle: a }),
        ),
        (
            "10° down",
            on_estimate(0.3, 12.0).on(TerrainKind::Ramp { angle: -a }),
        ),
    ] {
        let r = walk(&model, &setup, &model.urdf, None, 50.0, &mut |_| {
            Flow::Continue
        })
        .unwrap();
        let s = &r.summary;
        let vx = s.steady_mean_base_velocity[0];
        println!("{name}: fell {}, v_x {vx:.3}, {:?}", s.fell, r.estimator);
        assert!(!s.fell, "{name}: fell on the estimate");
        assert_eq!(s.stop, argos::scenario::StopReason::Completed, "{name}");
        assert!(r.estimator.is_some());
    }
}

/// `argos optimize --track --estimator`: the plan tracker runs on the estimate, and the
/// recording has the estimate beside the truth. (It does not yet track as well as on the truth:
/// docs/estimation.md.)
#[test]
fn the_plan_tracker_runs_on_the_estimate_from_the_cli() {
    let dir = std::env::temp_dir().join(format!("argos-track-estimate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("track.mcap");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_argos"))
        .args([
            "optimize",
            "--vx",
            "0.4",
            "--track",
            "--estimator",
            "--hold",
            "0",
        ])
        .args(["--json", "--out"])
        .arg(&mcap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["track"]["final_position_error"].as_f64().is_some(), "{v}");
    let run = argos::record::read_run(&mcap).unwrap();
    assert!(!run.estimate_t.is_empty() && run.estimate_t.len() <= run.t.len());
    // Without --track the flag is refused (clap's `requires`), exit code 2.
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["optimize", "--vx", "0.4", "--estimator"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
