//! `argos two-link`: the swing-up of thesis 3.6 from the command line, its JSON, CSV and MCAP.

use std::process::Command;

#[test]
fn two_link_prints_json_and_writes_csv_and_mcap() {
    let dir = std::env::temp_dir().join(format!("argos-two-link-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, mcap) = (dir.join("t.csv"), dir.join("t.mcap"));
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args([
            "two-link",
            "--method",
            "hermite-simpson",
            "--segments",
            "20",
            "--json",
        ])
        .arg("--csv")
        .arg(&csv)
        .arg("--out")
        .arg(&mcap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"]["kind"], "optimal", "{v}");
    assert!(v["max_constraint_violation"].as_f64().unwrap() < 1e-8);
    assert!(v["iterations"].as_u64().unwrap() > 0);
    assert_eq!(v["variables"], 41 * 6);
    // The CSV: 21 nodes, from hanging (q = 0) to upright (q1 = π), |u| ≤ 20 N m.
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 21);
    assert_eq!(&rows[0][..5], &[0.0; 5]);
    let last = rows.last().unwrap();
    assert!((last[0] - 4.0).abs() < 1e-12 && (last[1] - std::f64::consts::PI).abs() < 1e-9);
    assert!(
        rows.iter()
            .all(|r| r[5].abs() <= 20.0 + 1e-8 && r[6].abs() <= 20.0 + 1e-8)
    );
    // The MCAP holds one state message per node and the summary.
    let bytes = std::fs::read(&mcap).unwrap();
    let states = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().unwrap().channel.topic == "/two_link")
        .count();
    assert_eq!(states, 21);
    // Bad input is an error, not a panic.
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["two-link", "--segments", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least one segment"));
    let _ = std::fs::remove_dir_all(&dir);
}
