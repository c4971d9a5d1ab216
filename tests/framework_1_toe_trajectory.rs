//! Thesis 4.2.3: framework 1 (toe trajectories + joint PD of Table 4-1) trots Argos at about
//! 0.4 m/s with roll within ±2° and does not fall in 20 s; through the library and `argos walk`.

use std::process::Command;

use argos::ctrl::{ToeTrajectoryController, ToeTrajectoryParams};
use argos::kin::RobotModel;
use argos::scenario::{self, Flow, StopReason};
use argos::sim::{ContactConfig, RobotState, Sim, SimConfig};

#[test]
fn trots_at_about_0_4_m_s_for_20_s() {
    let model = RobotModel::argos().unwrap();
    let cfg = SimConfig {
        contact: ContactConfig {
            damping: 1e3,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut ctrl =
        ToeTrajectoryController::new(model.clone(), ToeTrajectoryParams::default()).unwrap();
    let mut sim = Sim::new(model.clone(), cfg).unwrap();
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))
    .unwrap();
    let mut max_tau: f64 = 0.0;
    let s = scenario::run(&mut sim, &mut ctrl, 20.0, |_, obs, _, _| {
        max_tau = obs.tau.iter().fold(max_tau, |m, t| m.max(t.abs()));
        Flow::Continue
    });
    assert_eq!(s.stop, StopReason::Completed);
    let vx = s.steady_mean_base_velocity[0];
    println!(
        "mean v_x {vx:.3} m/s, max |roll| {:.2}°",
        s.steady_max_roll_pitch[0].to_degrees()
    );
    assert!(
        (0.3..=0.5).contains(&vx),
        "steady mean forward velocity {vx} m/s"
    );
    assert!(
        s.steady_mean_base_velocity[1].abs() < 0.05,
        "lateral drift {:?}",
        s.steady_mean_base_velocity
    );
    assert!(
        s.steady_max_roll_pitch[0] < 2f64.to_radians(),
        "roll reached {:.2}°",
        s.steady_max_roll_pitch[0].to_degrees()
    );
    assert!(
        s.min_base_height > 0.85,
        "the trunk dropped to {} m",
        s.min_base_height
    );
    assert!(
        max_tau <= 120.0 + 1e-9,
        "torque {max_tau} N m beyond the ±120 N m saturation"
    );
    assert_eq!(s.controller_faults, 0);
}

#[test]
fn argos_walk_prints_the_steady_velocity() {
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["walk", "--controller", "toe", "--duration", "8", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let vx = v["summary"]["steady_mean_base_velocity"][0]
        .as_f64()
        .unwrap();
    assert!((0.3..=0.5).contains(&vx), "{vx}");
    let dir = std::env::temp_dir().join(format!("argos-walk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.toml");
    std::fs::write(&p, "step_length = 5.0\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args([
            "walk",
            "--controller",
            "toe",
            "--params",
            p.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("workspace"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
