//! Framework 2 (thesis 4.3) walking in the simulator: Table 4-5, yaw and lateral commands,
//! pushes, a step down and 10° slopes. Each run is as short as the claim allows.

use argos::ctrl::WalkCommand;
use argos::kin::{ARGOS_URDF, RobotModel};
use argos::record::read_run;
use argos::scenario::Flow;
use argos::walk::{TABLE_4_5, TerrainKind, WalkResult, WalkSetup, walk};

fn run(setup: &WalkSetup) -> WalkResult {
    let model = RobotModel::argos().unwrap();
    walk(&model, setup, ARGOS_URDF, None, 50.0, &mut |_| {
        Flow::Continue
    })
    .unwrap()
}

fn assert_upright(r: &WalkResult, max_deg: f64, what: &str) {
    let s = &r.summary;
    assert!(!s.fell, "{what}: fell ({s:?})");
    assert_eq!(
        s.stop,
        argos::scenario::StopReason::Completed,
        "{what}: {:?}",
        s.stop
    );
    let [roll, pitch] = s.steady_max_roll_pitch.map(f64::to_degrees);
    assert!(
        roll < max_deg && pitch < max_deg,
        "{what}: max |roll| {roll:.2}°, |pitch| {pitch:.2}°"
    );
}

#[test]
fn table_4_5_forward_velocities_within_3_percent() {
    for (v, thesis) in TABLE_4_5 {
        let r = run(&WalkSetup::force_distribution(WalkCommand::forward(v), 8.0));
        let m = r.summary.steady_mean_base_velocity[0];
        println!("v_d {v}: argos {m:.4} m/s (thesis {thesis})");
        assert!((m - v).abs() < 0.03 * v, "command {v} m/s: mean {m:.4} m/s");
        assert_upright(&r, 3.0, &format!("{v} m/s"));
        let qp = r.summary.qp.as_ref().expect("the QP ran");
        assert_eq!(qp.failures, 0, "{v} m/s: QP failures");
        assert!(qp.solves >= 7900);
    }
}

#[test]
fn yaw_rate_and_lateral_commands_are_tracked() {
    let r = run(&WalkSetup::force_distribution(
        WalkCommand {
            vx: 0.4,
            vy: 0.0,
            yaw_rate: 0.3,
        },
        8.0,
    ));
    let w = r.summary.steady_mean_yaw_rate;
    assert!((w - 0.3).abs() < 0.03, "yaw rate {w:.4} rad/s for 0.3");
    assert_upright(&r, 3.0, "turning");
    let r = run(&WalkSetup::force_distribution(
        WalkCommand {
            vx: 0.0,
            vy: 0.1,
            yaw_rate: 0.0,
        },
        8.0,
    ));
    let vy = r.summary.steady_mean_base_velocity[1];
    assert!((vy - 0.1).abs() < 0.02, "lateral {vy:.4} m/s for 0.1");
    assert!(r.summary.steady_mean_base_velocity[0].abs() < 0.02);
    assert_upright(&r, 3.0, "sideways");
}

/// Mean forward and lateral velocity over [t0, t1] of a recorded run.
fn mean_velocity(path: &std::path::Path, t0: f64, t1: f64) -> (f64, f64) {
    let d = read_run(path).unwrap();
    let i0 = d.t.iter().position(|t| *t >= t0).unwrap();
    let i1 = d.t.iter().position(|t| *t >= t1).unwrap();
    let dt = d.t[i1] - d.t[i0];
    (
        (d.base_position[i1][0] - d.base_position[i0][0]) / dt,
        (d.base_position[i1][1] - d.base_position[i0][1]) / dt,
    )
}

#[test]
fn pushes_are_rejected_within_two_seconds() {
    let model = RobotModel::argos().unwrap();
    let dir = std::env::temp_dir().join(format!("argos-push-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 150 N sideways and 200 N forward for 0.2 s at t = 3 s, trotting at 0.4 m/s.
    for (name, force) in [
        ("lateral", [0.0, 150.0, 0.0]),
        ("forward", [200.0, 0.0, 0.0]),
    ] {
        let setup =
            WalkSetup::force_distribution(WalkCommand::forward(0.4), 6.0).push(force, 3.0, 0.2);
        let path = dir.join(format!("{name}.mcap"));
        let r = walk(&model, &setup, ARGOS_URDF, Some(&path), 100.0, &mut |_| {
            Flow::Continue
        })
        .unwrap();
        assert!(!r.summary.fell, "{name} push: fell");
        // The push moves the robot: within the stride after it the velocity is off.
        let (vx_push, vy_push) = mean_velocity(&path, 3.0, 3.8);
        // Back within 10 % of the command 2 s after the push ended (t = 5.2 s): the mean over
        // the stride (0.8 s) centred there.
        let (vx, vy) = mean_velocity(&path, 4.8, 5.6);
        println!(
            "{name}: during ({vx_push:.3}, {vy_push:.3}) m/s, 2 s after ({vx:.3}, {vy:.3}) m/s"
        );
        assert!(
            (vx_push - 0.4).abs() + vy_push.abs() > 0.04,
            "{name}: the push had no effect"
        );
        assert!(
            ((vx - 0.4).powi(2) + vy.powi(2)).sqrt() < 0.04,
            "{name}: ({vx:.3}, {vy:.3}) m/s 2 s after the push"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_3_cm_step_down_is_found_by_contact_loss_recovery() {
    let r = run(
        &WalkSetup::force_distribution(WalkCommand::forward(0.4), 8.0)
            .on(TerrainKind::Step { height: -0.03 }),
    );
    assert_upright(&r, 4.0, "step down");
    assert!(
        r.faults.contact_recoveries > 0,
        "the step down never needed the recovery"
    );
    let m = r.summary.steady_mean_base_velocity[0];
    assert!((m - 0.4).abs() < 0.04, "{m}");
    // The trunk ends 3 cm lower, at its walking height above the lower ground.
    let z = r.summary.final_base_position[2];
    assert!((0.85..0.95).contains(&z), "final trunk height {z}");
}

#[test]
fn ten_degree_slopes_up_down_and_over_a_crest() {
    let a = 10f64.to_radians();
    for (name, terrain, secs) in [
        ("up", TerrainKind::Ramp { angle: a }, 12.0),
        ("down", TerrainKind::Ramp { angle: -a }, 12.0),
        ("hill", TerrainKind::Hill { angle: a }, 24.0),
    ] {
        let r = run(&WalkSetup::force_distribution(WalkCommand::forward(0.3), secs).on(terrain));
        let s = &r.summary;
        assert!(!s.fell, "{name}: fell");
        let m = s.steady_mean_base_velocity[0];
        assert!((m - 0.3).abs() < 0.03, "{name}: {m:.3} m/s");
        // On the ramp: the trunk is about where its walking height puts it above the ground.
        let x = s.final_base_position[0];
        let ground = terrain.terrain().height(x, s.final_base_position[1]);
        let h = s.final_base_position[2] - ground;
        assert!(
            (0.85..1.05).contains(&h),
            "{name}: trunk {h:.3} m above ground at x {x:.2}"
        );
        assert!(x > 0.3 * secs * 0.8, "{name}: only reached x = {x:.2}");
    }
}

#[test]
fn argos_walk_vmc_prints_the_summary_and_records_the_internals() {
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("argos-walk-vmc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("walk.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args([
            "walk",
            "--controller",
            "vmc",
            "--vx",
            "0.4",
            "--duration",
            "3",
            "--json",
        ])
        .args(["--terrain", "flat", "--record-rate", "50", "--out"])
        .arg(&mcap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["summary"];
    let vx = s["steady_mean_base_velocity"][0].as_f64().unwrap();
    assert!((0.3..0.5).contains(&vx), "{vx}");
    assert_eq!(s["fell"], false);
    let qp = &s["qp"];
    assert!(qp["solves"].as_u64().unwrap() > 2900, "{qp}");
    assert_eq!(qp["failures"], 0);
    assert!(qp["median_us"].as_f64().unwrap() > 0.0);
    assert!(qp["p99_us"].as_f64().unwrap() >= qp["median_us"].as_f64().unwrap());
    // The internals are in the file: QP forces balance the measured ones on average.
    let d = read_run(&mcap).unwrap();
    assert_eq!(d.controller_t.len(), d.t.len());
    assert!(d.controller_t.len() >= 140);
    let n = d.qp_forces.len() as f64;
    let (qp_z, meas_z): (f64, f64) = (0..d.qp_forces.len()).fold((0.0, 0.0), |(a, b), k| {
        let q: f64 = d.qp_forces[k].iter().map(|f| f[2]).sum();
        let m: f64 = d.foot_forces[k].iter().map(|f| f[2]).sum();
        (a + q / n, b + m / n)
    });
    let weight = RobotModel::argos().unwrap().total_mass() * 9.81;
    assert!(
        (meas_z - weight).abs() < 0.05 * weight,
        "measured {meas_z} N vs weight {weight}"
    );
    assert!(
        (qp_z - weight).abs() < 0.15 * weight,
        "QP {qp_z} N vs weight {weight}"
    );
    assert!(d.leg_mode.iter().any(|m| m.contains(&0)) && d.leg_mode.iter().any(|m| m.contains(&1)));
    // Bad commands are typed errors, not panics.
    for bad in [["--vx", "nan"], ["--yaw-rate", "9"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_argos"))
            .args(["walk", "--duration", "1"])
            .args(bad)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("walk command"),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn commands_change_while_walking() {
    use argos::ctrl::{Controller, ForceDistributionController, ForceDistributionParams};
    use argos::sim::{RobotState, Sim, SimConfig};
    let model = RobotModel::argos().unwrap();
    let mut ctrl = ForceDistributionController::new(
        model.clone(),
        ForceDistributionParams::default(),
        WalkCommand::forward(0.3),
    )
    .unwrap();
    let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))
    .unwrap();
    let mut obs = sim.observe();
    ctrl.reset(&obs).unwrap();
    let (mut x3, mut x4, mut x7, mut x8) = (0.0, 0.0, 0.0, 0.0);
    let mut margins = Vec::new();
    for k in 0..8000 {
        if k == 4000 {
            ctrl.set_command(WalkCommand::forward(0.7)).unwrap();
        }
        let cmd = ctrl.update(obs.t, &obs).unwrap();
        margins.extend(ctrl.telemetry().unwrap().support_margin);
        obs = sim.step(&cmd).unwrap();
        match k {
            2399 => x3 = obs.base_position.x,
            3199 => x4 = obs.base_position.x,
            6399 => x7 = obs.base_position.x,
            7199 => x8 = obs.base_position.x,
            _ => {}
        }
    }
    // Mean over one stride before and after the change.
    let (v1, v2) = ((x4 - x3) / 0.8, (x8 - x7) / 0.8);
    assert!((v1 - 0.3).abs() < 0.03, "before: {v1:.3} m/s");
    assert!((v2 - 0.7).abs() < 0.07, "after: {v2:.3} m/s");
    // A trot stands on support lines: the margin is mostly negative (dynamic, not static,
    // stability), positive in the four-leg phases.
    assert!(margins.iter().any(|m| *m > 0.0) && margins.iter().any(|m| *m < 0.0));
}
