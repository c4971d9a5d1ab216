//! `argos stand --json` runs the section 2.6 experiment (Table 2-6 PD, stiff ground) and its
//! steady torques match the simulation columns of Table 2-7; `argos drop` settles.

use std::process::Command;

const TABLE_2_7_SIM: [[f64; 3]; 2] = [[-9.4, -9.9, -34.1], [-20.7, -10.6, -50.0]];

fn argos(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn stand_json_reproduces_table_2_7_simulation_column() {
    let v = argos(&["stand", "--duration", "1.5", "--json"]);
    assert_eq!(v["stop"]["kind"], "completed");
    assert_eq!(v["steps"], 1500);
    let tau: Vec<f64> = v["final_torques"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for leg in 0..4 {
        let want = TABLE_2_7_SIM[if leg < 2 { 0 } else { 1 }];
        for k in 0..3 {
            let got = tau[leg * 3 + k];
            assert!(
                (got - want[k]).abs() < 0.5,
                "leg {leg} joint {k}: {got} vs {}",
                want[k]
            );
        }
    }
    assert!(v["max_foot_slip"].as_f64().unwrap() < 1e-3);
}

#[test]
fn drop_settles_and_bad_arguments_fail() {
    let v = argos(&["drop", "--height", "0.05", "--duration", "2", "--json"]);
    assert_eq!(v["stop"]["kind"], "completed");
    let fz: f64 = v["final_foot_forces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .sum();
    assert!((fz - 52.96 * 9.81).abs() < 5.0, "ΣFz = {fz}");
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["drop", "--height", "-1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let dir = std::env::temp_dir().join(format!("argos-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, "[contact]\nstiffness = -1.0\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["stand", "--config", cfg.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("contact.stiffness"));
}
