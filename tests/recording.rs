//! Runs recorded to MCAP read back as arrays; an interrupted run leaves a complete file that says
//! why it stopped.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use argos::ctrl::JointPdStand;
use argos::kin::{ARGOS_URDF, RobotModel};
use argos::record::{Recorder, read_run};
use argos::scenario::{self, Flow};
use argos::sim::{Sim, SimConfig};

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("argos-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn a_recorded_run_reads_back_as_arrays() {
    let path = tmp("stand.mcap");
    let mut sim = Sim::new(RobotModel::argos().unwrap(), SimConfig::default()).unwrap();
    let mut ctrl = JointPdStand::default();
    let mut rec = Recorder::create(&path, &sim, ARGOS_URDF, "joint_pd_stand", 100.0).unwrap();
    let mut last = None;
    let summary = scenario::run(&mut sim, &mut ctrl, 0.5, |sim, obs, cmd, _| {
        rec.record(sim, obs, cmd).unwrap();
        last = Some((*obs, *cmd));
        Flow::Continue
    });
    rec.finish(&summary).unwrap();
    let run = read_run(&path).unwrap();
    // 500 control periods recorded at 100 Hz: every 10th.
    assert_eq!(run.t.len(), 50);
    assert_eq!(run.q.len(), 50);
    assert_eq!(run.foot_forces.len(), 50);
    assert!((run.t[1] - run.t[0] - 0.01).abs() < 1e-12);
    let (obs, cmd) = last.unwrap();
    // The last recorded row is t = 0.491 s; compare a row we know exactly: the command.
    assert_eq!(run.q_des[49], std::array::from_fn(|j| cmd.joints[j].q_des));
    assert_eq!(run.kp[0][0], 1e6);
    assert!(run.t[49] <= obs.t);
    let s = run.summary.expect("finished file has a summary");
    assert_eq!(s["stop"]["kind"], "completed");
    assert!(run.config_toml.contains("control_period"));
}

#[test]
fn an_interrupted_cli_run_leaves_a_valid_file() {
    let path = tmp("interrupted.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args([
            "stand",
            "--duration",
            "600",
            "--json",
            "--out",
            path.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (the file has grown), then Ctrl-C it.
    let start = Instant::now();
    while std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0) < 300_000 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(printed["stop"]["kind"], "stopped");
    assert_eq!(printed["stop"]["message"], "interrupted");
    let run = read_run(&path).unwrap();
    assert!(!run.t.is_empty());
    let s = run
        .summary
        .expect("the interrupted run still wrote its summary");
    assert_eq!(s["stop"]["message"], "interrupted");
    assert!(s["simulated_time"].as_f64().unwrap() < 600.0);
    assert!((run.t.last().unwrap() - s["simulated_time"].as_f64().unwrap()).abs() < 0.01);
}

#[test]
fn a_cut_file_is_read_up_to_its_last_complete_record() {
    let path = tmp("cut.mcap");
    let mut sim = Sim::new(RobotModel::argos().unwrap(), SimConfig::default()).unwrap();
    let mut ctrl = JointPdStand::default();
    let mut rec = Recorder::create(&path, &sim, ARGOS_URDF, "joint_pd_stand", 1000.0).unwrap();
    let summary = scenario::run(&mut sim, &mut ctrl, 1.0, |sim, obs, cmd, _| {
        rec.record(sim, obs, cmd).unwrap();
        Flow::Continue
    });
    rec.finish(&summary).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let cut = tmp("cut2.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let run = read_run(&cut).unwrap();
    assert!(run.summary.is_none());
    assert!(
        !run.t.is_empty() && run.t.len() < 1000,
        "{} rows",
        run.t.len()
    );
    assert!(read_run(&tmp("missing.mcap")).is_err());
}

#[test]
fn identical_runs_give_bit_identical_mcap_files() {
    let record = |name: &str| {
        let path = tmp(name);
        let cfg = SimConfig {
            noise: argos::sim::NoiseConfig {
                seed: 3,
                joint_velocity: 1e-2,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut sim = Sim::new(RobotModel::argos().unwrap(), cfg).unwrap();
        let mut ctrl = JointPdStand::new(argos::kin::thesis_stance(), 3000.0, 60.0).unwrap();
        let mut rec = Recorder::create(&path, &sim, ARGOS_URDF, "joint_pd_stand", 500.0).unwrap();
        let summary = scenario::run(&mut sim, &mut ctrl, 0.3, |sim, obs, cmd, _| {
            rec.record(sim, obs, cmd).unwrap();
            Flow::Continue
        });
        // The wall-clock fields of the summary differ between runs; the recorded data must not.
        let mut s = serde_json::to_value(&summary).unwrap();
        s["wall_time"] = 0.into();
        s["real_time_factor"] = 0.into();
        rec.finish(&s).unwrap();
        std::fs::read(path).unwrap()
    };
    let (a, b) = (record("det_a.mcap"), record("det_b.mcap"));
    assert!(a.len() > 10_000);
    assert!(a == b, "the two recordings differ");
}
