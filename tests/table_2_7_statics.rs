//! Thesis Table 2-7 (analytic column) and the static foot forces of section 2.4, from the URDF
//! model through argos-kin and through `argos statics --json`.

use argos::kin::{LegId, RobotModel, solve_statics, thesis_stance};
use std::process::Command;

/// (leg, F_n [N], abad, hip, knee [N m]) from thesis section 2.4 and Table 2-7.
const THESIS: [(LegId, f64, f64, f64, f64); 2] = [
    (LegId::FR, 106.2, -9.7, -9.8, -34.2),
    (LegId::RR, 153.6, -20.9, -10.5, -50.0),
];
/// The thesis's own analytic-versus-simulation spread [N m].
const TORQUE_TOL: f64 = 0.3;
/// Force tolerance of the issue [N].
const FORCE_TOL: f64 = 0.5;

fn check(leg: LegId, force: f64, torques: [f64; 3]) {
    let (_, f, abad, hip, knee) = THESIS
        .iter()
        .copied()
        .find(|t| t.0.is_front() == leg.is_front())
        .unwrap();
    assert!(
        (force - f).abs() < FORCE_TOL,
        "{leg}: F_n {force:.3} N vs thesis {f} N"
    );
    for (name, got, want) in [
        ("abad", torques[0], abad),
        ("hip", torques[1], hip),
        ("knee", torques[2], knee),
    ] {
        assert!(
            (got - want).abs() < TORQUE_TOL,
            "{leg} {name}: {got:.3} N m vs thesis {want} N m"
        );
    }
}

#[test]
fn library_reproduces_table_2_7() {
    let model = RobotModel::argos().unwrap();
    assert!(
        (model.total_mass() - 52.96).abs() < 1e-9,
        "Table 2-1 total mass"
    );
    let s = solve_statics(&model, &thesis_stance(), [true; 4]).unwrap();
    for l in &s.legs {
        check(l.leg, l.force.z, [l.torques[0], l.torques[1], l.torques[2]]);
    }
    // (2-31): the right side carries half the weight.
    let right: f64 = s.legs[LegId::FR.index()].force.z + s.legs[LegId::RR.index()].force.z;
    assert!((right - 0.5 * 52.96 * 9.81).abs() < 1e-9);
}

#[test]
fn cli_json_reproduces_table_2_7() {
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["statics", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for leg in LegId::ALL {
        let l = &v["legs"][leg.name()];
        let t = &l["torques_Nm"];
        check(
            leg,
            l["normal_force_N"].as_f64().unwrap(),
            [
                t["abad"].as_f64().unwrap(),
                t["hip"].as_f64().unwrap(),
                t["knee"].as_f64().unwrap(),
            ],
        );
    }
}
