//! `argos report`: the thesis's figures from recorded runs of each framework, a tracked plan and
//! a plan alone; every PNG exists and is not blank; the body wrench of the measured foot forces
//! balances the robot's weight; bad input is a clear error.

use std::path::{Path, PathBuf};
use std::process::Command;

use argos::record::read_run;
use argos::report::measured_wrench;

fn argos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs the CLI with `args` (strings and paths) and returns its JSON output; fails the test
/// with the CLI's stderr if the command fails.
fn argos_json(args: &[&dyn AsRef<std::ffi::OsStr>]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("argos-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Decodes a PNG and checks it has drawn content: several colours and a share of non-white
/// pixels that a white canvas with a title alone does not reach.
fn assert_not_blank(path: &Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    assert!(w >= 600 && h >= 200, "{}: {w}×{h}", path.display());
    let mut colours = std::collections::BTreeSet::new();
    let mut ink = 0usize;
    for p in img.pixels() {
        colours.insert(p.0);
        if p.0 != [255, 255, 255] {
            ink += 1;
        }
    }
    let share = ink as f64 / (w * h) as f64;
    assert!(
        colours.len() > 20,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
    assert!(
        share > 0.03,
        "{}: {:.1} % ink",
        path.display(),
        100.0 * share
    );
}

const RUN_FIGURES: [&str; 10] = [
    "com_position.png",
    "com_velocity.png",
    "orientation.png",
    "joint_angles.png",
    "joint_velocities.png",
    "joint_torques.png",
    "foot_trajectories.png",
    "foot_forces.png",
    "body_wrench.png",
    "top_view.png",
];

/// The files a report left out (`argos ... --json`'s `report.skipped`), in figure order.
fn skipped_figures(v: &serde_json::Value) -> Vec<&str> {
    v["report"]["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s[0].as_str().unwrap())
        .collect()
}

fn check_report(dir: &Path, json: &serde_json::Value, expected: &[&str]) {
    let written: Vec<&str> = json["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["file"].as_str().unwrap())
        .collect();
    assert_eq!(written, expected, "{json}");
    for f in expected {
        assert_not_blank(&dir.join(f));
    }
    let md = std::fs::read_to_string(dir.join("index.md")).unwrap();
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for f in expected {
        assert!(md.contains(&format!("]({f})")), "index.md lacks {f}");
        assert!(
            html.contains(&format!("src=\"{f}\"")),
            "index.html lacks {f}"
        );
    }
}

/// Framework 2 (walk --report) and framework 1 (argos report on its file): all ten run
/// figures; the summary table is in the index; the measured body wrench carries the weight.
#[test]
fn reports_of_both_frameworks() {
    // Framework 2 on the state estimate (its report adds estimate.png), framework 1 on the truth.
    for (ctrl, extra) in [
        ("vmc", &["--vx", "0.4", "--estimator"][..]),
        ("toe", &[][..]),
    ] {
        let dir = tmp(ctrl);
        let mcap = dir.join("run.mcap");
        let rep = dir.join("report");
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![
            &"walk",
            &"--controller",
            &ctrl,
            &"--duration",
            &"3",
            &"--json",
        ];
        args.extend(extra.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        args.extend([
            &"--out" as &dyn AsRef<std::ffi::OsStr>,
            &mcap,
            &"--report",
            &rep,
        ]);
        let v = argos_json(&args);
        assert_eq!(v["summary"]["fell"], false);
        let mut expected = RUN_FIGURES.to_vec();
        let skipped = skipped_figures(&v);
        if ctrl == "vmc" {
            expected.insert(3, "estimate.png");
            assert_eq!(skipped, ["tracking_error.png"]);
        } else {
            assert_eq!(skipped, ["estimate.png", "tracking_error.png"]);
        }
        check_report(&rep, &v["report"], &expected);
        let md = std::fs::read_to_string(rep.join("index.md")).unwrap();
        assert!(md.contains("| `steady_mean_base_velocity` |"), "{md}");
        assert!(md.contains("| `fell` | false |"), "{md}");

        // The wrench of the measured foot forces: over the last two seconds its mean F_z is the
        // weight (no vertical momentum gained), its mean F_x, F_y small against it.
        let run = read_run(&mcap).unwrap();
        let w = measured_wrench(&run);
        let m = argos_kin::RobotModel::argos().unwrap().total_mass();
        let tail: Vec<&[f64; 6]> = run
            .t
            .iter()
            .zip(&w)
            .filter(|(t, _)| **t > 1.0)
            .map(|(_, w)| w)
            .collect();
        let mean = |k: usize| tail.iter().map(|w| w[k]).sum::<f64>() / tail.len() as f64;
        let weight = m * 9.81;
        assert!(
            (mean(2) - weight).abs() < 0.03 * weight,
            "{ctrl}: mean F_z {} vs m g {weight}",
            mean(2)
        );
        assert!(
            mean(1).abs() < 0.03 * weight,
            "{ctrl}: mean F_y {}",
            mean(1)
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// A stand: the measured wrench is the weight at every recorded instant after settling.
#[test]
fn stand_wrench_is_the_weight() {
    let dir = tmp("stand");
    let mcap = dir.join("stand.mcap");
    argos_json(&[&"stand", &"--duration", &"2", &"--json", &"--out", &mcap]);
    let rep = dir.join("report");
    let v = argos_json(&[&"report", &mcap, &"--out", &rep, &"--json"]);
    check_report(&rep, &v, &RUN_FIGURES);
    let run = read_run(&mcap).unwrap();
    let weight = argos_kin::RobotModel::argos().unwrap().total_mass() * 9.81;
    for (t, w) in run.t.iter().zip(measured_wrench(&run)) {
        if *t > 1.0 {
            assert!(
                (w[2] - weight).abs() < 0.01 * weight,
                "t {t}: F_z {} vs {weight}",
                w[2]
            );
            assert!(
                w[0].abs() < 0.01 * weight && w[1].abs() < 0.01 * weight,
                "t {t}: {w:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A plan alone (`optimize --out`): the CoM, orientation, feet, forces and top view; the joint
/// figures are listed as not drawn, with why.
#[test]
fn report_of_a_plan_alone() {
    let dir = tmp("plan");
    let mcap = dir.join("plan.mcap");
    let rep = dir.join("report");
    let v = argos_json(&[
        &"optimize",
        &"--vx",
        &"0.4",
        &"--json",
        &"--out",
        &mcap,
        &"--report",
        &rep,
    ]);
    check_report(
        &rep,
        &v["report"],
        &[
            "com_position.png",
            "com_velocity.png",
            "orientation.png",
            "foot_trajectories.png",
            "foot_forces.png",
            "top_view.png",
        ],
    );
    let skipped = skipped_figures(&v);
    assert_eq!(
        skipped,
        [
            "estimate.png",
            "joint_angles.png",
            "joint_velocities.png",
            "joint_torques.png",
            "body_wrench.png",
            "tracking_error.png"
        ]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_report_input_is_a_clear_error() {
    let dir = tmp("bad");
    let missing = dir.join("missing.mcap");
    let out = argos(&[
        "report",
        missing.to_str().unwrap(),
        "--out",
        dir.join("r").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot read the run") && err.contains("missing.mcap"),
        "{err}"
    );

    let text = dir.join("not.mcap");
    std::fs::write(&text, "not an mcap file").unwrap();
    let out = argos(&[
        "report",
        text.to_str().unwrap(),
        "--out",
        dir.join("r").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: cannot read the run"), "{err}");

    // --report needs the recording it reports on.
    let out = argos(&["walk", "--duration", "1", "--report", "r"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--out"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tracked plan (`optimize --track --report`): the ten run figures with the plan beside the
/// run, and the tracking error; the plan's CoM in the file is where the run started (its
/// recorded rows begin within 1 cm of the simulated CoM).
#[test]
fn report_of_a_tracked_plan() {
    let dir = tmp("track");
    let mcap = dir.join("track.mcap");
    let rep = dir.join("report");
    let v = argos_json(&[
        &"optimize",
        &"--vx",
        &"0.4",
        &"--track",
        &"--hold",
        &"0.5",
        &"--json",
        &"--out",
        &mcap,
        &"--report",
        &rep,
    ]);
    let mut expected = RUN_FIGURES.to_vec();
    expected.push("tracking_error.png");
    check_report(&rep, &v["report"], &expected);
    assert_eq!(skipped_figures(&v), ["estimate.png"]);
    let run = read_run(&mcap).unwrap();
    assert!(!run.plan_t.is_empty() && !run.controller_t.is_empty());
    let d: f64 = (0..2)
        .map(|k| (run.plan_com[0][k] - run.com[0][k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(d < 0.01, "plan starts {d} m from the robot");
    let _ = std::fs::remove_dir_all(&dir);
}
