//! `argos optimize`: the trajectory optimisation of thesis 4.4 from the command line, and the
//! plan tracked by the simulated robot (4.4.13's future work).

use std::process::Command;

fn argos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(args)
        .output()
        .unwrap()
}

/// The 0.4 m/s plan of Table 4-7 is solved, printed and written as JSON and MCAP; the robot
/// follows it in the simulator to within 5 cm of the planned final CoM without falling.
#[test]
fn optimize_and_track_at_0_4_m_per_s() {
    let dir = std::env::temp_dir().join(format!("argos-optimize-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (plan_json, mcap, plots) = (
        dir.join("plan.json"),
        dir.join("track.mcap"),
        dir.join("plots"),
    );
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["optimize", "--vx", "0.4", "--track", "--json"])
        .arg("--plan-json")
        .arg(&plan_json)
        .arg("--out")
        .arg(&mcap)
        .arg("--plots")
        .arg(&plots)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"]["kind"], "optimal", "{v}");
    assert!(v["max_constraint_violation"].as_f64().unwrap() < 1e-6);
    // With the robot's own numbers and the swing shaping the plan is not Appendix F's, but its
    // mean velocity is Table 4-7's to within its 0.02.
    let vx = v["mean_planned_vx"].as_f64().unwrap();
    assert!((vx - 0.39).abs() < 0.02, "planned {vx}");
    let track = &v["track"];
    assert_eq!(track["fell"], false, "{track}");
    let err = track["final_position_error"].as_f64().unwrap();
    assert!(err < 0.05, "final CoM error {err} m");
    // Standing after the plan (1 s), it stays where the plan ended: the feet still in swing at
    // the plan's end come down (the plan leaves the end of its last swings in the air; held
    // there, the robot balanced on two diagonal feet and drifted 19 cm sideways in the hold).
    let hold = track["hold_position_error"].as_f64().unwrap();
    assert!(hold < 0.05, "CoM error after the hold {hold} m");
    let tracked_vx = track["mean_vx"].as_f64().unwrap();
    assert!(
        (tracked_vx - vx).abs() < 0.03,
        "tracked {tracked_vx} vs planned {vx}"
    );
    assert_eq!(track["qp"]["failures"], 0);
    // The plan's torques (4-88) stay within the motors' limits.
    let ratio = v["max_torque_ratio"].as_f64().unwrap();
    assert!(ratio > 0.1 && ratio < 1.0, "torque ratio {ratio}");
    // Six figures, PNGs with content (a blank 900 × 840 PNG compresses to a few kB).
    for name in [
        "base_position.png",
        "base_orientation.png",
        "base_velocity.png",
        "foot_RL.png",
        "forces_RL.png",
        "torques_RL.png",
    ] {
        let bytes = std::fs::read(plots.join(name)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{name}");
        assert!(bytes.len() > 20_000, "{name} is {} bytes", bytes.len());
    }
    // The plan as JSON: 49 points, a contact schedule of four legs.
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_json).unwrap()).unwrap();
    assert_eq!(plan["states"].as_array().unwrap().len(), 49);
    assert_eq!(plan["schedule"]["legs"].as_array().unwrap().len(), 4);
    // The MCAP has the simulated run and the plan beside it.
    let bytes = std::fs::read(&mcap).unwrap();
    let mut counts = std::collections::BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *counts.entry(m.channel.topic.clone()).or_insert(0usize) += 1;
    }
    for topic in ["/plan", "/plan_scene", "/base", "/controller"] {
        assert!(
            counts.get(topic).copied().unwrap_or(0) > 100,
            "{topic}: {counts:?}"
        );
    }
}

/// The slowest and fastest plans of Table 4-7 are tracked too (they fell before the tracker kept
/// the plan's split of the load over the stance feet and brought the swing feet to rest at
/// touch-down): no fall, within 5 cm of the planned final CoM, and still there after the hold.
/// Both run at once (each is a solve and an 8 s simulation).
#[test]
fn optimize_and_track_at_0_2_and_0_6_m_per_s() {
    let runs: Vec<_> = ["0.2", "0.6"]
        .into_iter()
        .map(|vx| {
            std::thread::spawn(move || {
                let out = argos(&["optimize", "--vx", vx, "--track", "--json"]);
                assert!(
                    out.status.success(),
                    "{vx}: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
                (vx, v)
            })
        })
        .collect();
    for run in runs {
        let (vx, v) = run.join().unwrap();
        assert_eq!(v["status"]["kind"], "optimal", "{vx}: {v}");
        let track = &v["track"];
        assert_eq!(track["fell"], false, "{vx}: {track}");
        let err = track["final_position_error"].as_f64().unwrap();
        assert!(err < 0.05, "{vx}: final CoM error {err} m");
        let hold = track["hold_position_error"].as_f64().unwrap();
        assert!(hold < 0.05, "{vx}: CoM error after the hold {hold} m");
        let planned = v["mean_planned_vx"].as_f64().unwrap();
        let tracked = track["mean_vx"].as_f64().unwrap();
        assert!(
            (tracked - planned).abs() < 0.03,
            "{vx}: tracked {tracked} vs planned {planned}"
        );
    }
}

/// Without --track, --out writes the plan alone; the thesis's own numbers reproduce its
/// Table 4-7 entry.
#[test]
fn optimize_writes_the_plan_to_mcap() {
    let path = std::env::temp_dir().join(format!("argos-plan-{}.mcap", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["optimize", "--vx", "0.2", "--thesis", "--json", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let vx = v["mean_planned_vx"].as_f64().unwrap();
    assert!((vx - 0.19).abs() < 0.02, "planned {vx}");
    assert!(v["max_abs_roll"].as_f64().unwrap() < 1e-3);
    assert!(v["max_abs_yaw"].as_f64().unwrap() < 1e-3);
    let bytes = std::fs::read(&path).unwrap();
    let n = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().unwrap().channel.topic == "/plan")
        .count();
    assert_eq!(n, 721, "a message every 10 ms over 7.2 s");
}

#[test]
fn bad_optimize_arguments_are_errors() {
    for args in [
        &["optimize", "--vx", "nan"][..],
        &["optimize", "--steps", "0"],
        &["optimize", "--h", "-0.3"],
        &["optimize", "--final-x", "nan"],
    ] {
        let out = argos(args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("invalid trajectory-optimisation setup"),
            "{args:?}: {err}"
        );
    }
}

/// --final-x is a hard target: 10 cm beyond the free plan's end it binds (the plan ends there
/// and pays for it in objective); 10 m after 7.2 s is out of reach, a typed infeasibility.
#[test]
fn final_x_is_a_hard_target() {
    let json = |args: &[&str]| -> serde_json::Value {
        let out = argos(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let free = json(&["optimize", "--vx", "0.4", "--json", "--thesis"]);
    let x_end = free["final_state"][0]
        .as_f64()
        .unwrap_or_else(|| panic!("no final_state: {free}"));
    let target = format!("{}", x_end + 0.1);
    let pushed = json(&[
        "optimize",
        "--vx",
        "0.4",
        "--json",
        "--thesis",
        "--final-x",
        &target,
    ]);
    let x = pushed["final_state"][0].as_f64().unwrap();
    assert!(x >= x_end + 0.1 - 1e-6, "{x} vs {x_end} + 0.1");
    assert!(pushed["objective"].as_f64().unwrap() > free["objective"].as_f64().unwrap());
    let out = argos(&["optimize", "--vx", "0.4", "--final-x", "10"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("LocallyInfeasible") && err.contains("violated"),
        "{err}"
    );
}

/// --free-phases: the phase durations become variables within 0.5–1.5 of their nominal ones,
/// the horizon fixed; the optimum is below the fixed-h one (whose plan is feasible for it).
#[test]
fn free_phase_durations_from_the_cli() {
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["optimize", "--vx", "0.4", "--thesis", "--json"];
        args.extend_from_slice(extra);
        let out = argos(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let fixed = run(&[]);
    let free = run(&["--free-phases"]);
    let (j0, j) = (
        fixed["objective"].as_f64().unwrap(),
        free["objective"].as_f64().unwrap(),
    );
    assert!(j < j0 - 1.0, "free {j} vs fixed {j0}");
    let d: Vec<f64> = free["phase_durations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let d0: Vec<f64> = fixed["phase_durations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(d.len(), 16);
    assert!((d.iter().sum::<f64>() - 7.2).abs() < 1e-9);
    // (the bounds are relaxed by 1e-8 × max(1, |bound|), as IPOPT's)
    for (a, b) in d.iter().zip(&d0) {
        assert!(
            *a >= 0.5 * b - 2e-8 && *a <= 1.5 * b + 2e-8,
            "{a} vs nominal {b}"
        );
    }
    let out = argos(&["optimize", "--free-phases", "1.2,1.5"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn mu_based_bound_multipliers_are_an_option() {
    // IPOPT's bound_mult_init_method mu-based on Appendix F's 0.4 m/s trot: 19 iterations
    // (IPOPT's own count with it) instead of 25, the same optimum (799.2838888).
    let out = argos(&[
        "optimize",
        "--vx",
        "0.4",
        "--thesis",
        "--bound-mult-init",
        "mu-based",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["bound_mult_init"], "mu_based");
    assert_eq!(v["status"]["kind"], "optimal");
    let j = v["objective"].as_f64().unwrap();
    assert!((j - 799.2838888).abs() < 1e-5, "J = {j}");
    let it = v["iterations"].as_u64().unwrap();
    assert!(it <= 21, "{it} iterations");
    let bad = argos(&["optimize", "--bound-mult-init", "zero"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("bound-mult-init"));
}
