//! Typed errors for bad robot descriptions and bad inputs, through the library and the CLI.

use argos::kin::{ARGOS_URDF, KinError, LegId, RobotModel};
use std::process::Command;

fn without_element(text: &str, start: &str, end: &str) -> String {
    let a = text.find(start).expect("element present");
    let b = a + text[a..].find(end).expect("element end") + end.len();
    format!("{}{}", &text[..a], &text[b..])
}

#[test]
fn malformed_urdf_is_a_parse_error() {
    let broken = &ARGOS_URDF[..ARGOS_URDF.len() / 2];
    assert!(matches!(
        RobotModel::from_urdf_str(broken),
        Err(KinError::UrdfParse(_))
    ));
    assert!(matches!(
        RobotModel::from_urdf_str("not xml at all"),
        Err(KinError::UrdfParse(_))
    ));
    assert!(matches!(
        RobotModel::from_urdf_file("/nonexistent/argos.urdf"),
        Err(KinError::UrdfIo { .. })
    ));
}

#[test]
fn urdf_missing_a_leg_names_the_leg() {
    let text = without_element(ARGOS_URDF, "<joint name=\"RL_knee_joint\"", "</joint>");
    match RobotModel::from_urdf_str(&text) {
        Err(KinError::UrdfMissingLeg { leg, what }) => {
            assert_eq!(leg, LegId::RL);
            assert!(what.contains("RL_knee_joint"));
        }
        other => panic!("expected a missing-leg error, got {other:?}"),
    }
}

#[test]
fn wrong_geometry_and_values_are_rejected() {
    // A right leg with the left leg's abduction axis.
    let text = ARGOS_URDF.replacen(
        "<joint name=\"FR_abad_joint\" type=\"revolute\">\n    <parent link=\"trunk\"/>\n    <child link=\"FR_abad\"/>\n    <origin xyz=\"0.43 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"-1 0 0\"/>",
        "<joint name=\"FR_abad_joint\" type=\"revolute\">\n    <parent link=\"trunk\"/>\n    <child link=\"FR_abad\"/>\n    <origin xyz=\"0.43 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"1 0 0\"/>",
        1,
    );
    assert_ne!(text, ARGOS_URDF);
    assert!(matches!(
        RobotModel::from_urdf_str(&text),
        Err(KinError::UrdfGeometry { .. })
    ));
    // A negative mass.
    let text = ARGOS_URDF.replacen("<mass value=\"2.91\"/>", "<mass value=\"-2.91\"/>", 1);
    assert!(matches!(
        RobotModel::from_urdf_str(&text),
        Err(KinError::UrdfValue { .. })
    ));
    // Inverted joint limits.
    let text = ARGOS_URDF.replacen(
        "lower=\"0.25\" upper=\"2.6\"",
        "lower=\"2.6\" upper=\"0.25\"",
        1,
    );
    assert!(matches!(
        RobotModel::from_urdf_str(&text),
        Err(KinError::UrdfValue { .. })
    ));
}

#[test]
fn cli_reports_bad_urdf_and_unreachable_targets() {
    let dir = std::env::temp_dir().join(format!("argos-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("broken.urdf");
    std::fs::write(&path, &ARGOS_URDF[..1000]).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["--urdf", path.to_str().unwrap(), "statics"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("malformed URDF"));

    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["ik", "--leg", "FL", "--foot", "0.4", "0.2", "-2.0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unreachable"));

    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args([
            "ik", "--leg", "RR", "--foot", "-0.44", "-0.23", "-0.9", "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let knee = v["q_rad"]["knee"].as_f64().unwrap();
    assert!(knee > 0.25 && knee < 2.6);

    let out = Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(["ik", "--leg", "FL", "--foot", "NaN", "0.2", "-0.9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("non-finite"));
}
