//! Typed errors for bad robot descriptions and bad inputs, through the library and the CLI.

use argos::kin::{ARGOS_URDF, KinError, RobotModel};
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
fn a_leg_of_two_joints_is_named_in_the_error() {
    // RL's knee welded: that chain has two movable joints.
    let text = ARGOS_URDF.replacen(
        "<joint name=\"RL_knee_joint\" type=\"revolute\">",
        "<joint name=\"RL_knee_joint\" type=\"fixed\">",
        1,
    );
    assert_ne!(text, ARGOS_URDF);
    match RobotModel::from_urdf_str(&text) {
        Err(e @ KinError::NotAQuadruped(_)) => {
            assert!(e.to_string().contains("`RL_abad_joint` (2 joints)"), "{e}");
        }
        other => panic!("expected a not-a-quadruped error, got {other:?}"),
    }
    // The knee joint removed: its calf is a second root.
    let text = without_element(ARGOS_URDF, "<joint name=\"RL_knee_joint\"", "</joint>");
    let e = RobotModel::from_urdf_str(&text).unwrap_err();
    assert!(matches!(e, KinError::UrdfParse(_)), "{e}");
    assert!(e.to_string().contains("RL_calf"), "{e}");
}

#[test]
fn wrong_geometry_and_values_are_rejected() {
    // A knee without an axis.
    let text = ARGOS_URDF.replacen(
        "<origin xyz=\"0 0 -0.45034\" rpy=\"0 0.21581 0\"/>\n    <axis xyz=\"0 -1 0\"/>",
        "<origin xyz=\"0 0 -0.45034\" rpy=\"0 0.21581 0\"/>\n    <axis xyz=\"0 0 0\"/>",
        1,
    );
    assert_ne!(text, ARGOS_URDF);
    let e = RobotModel::from_urdf_str(&text).unwrap_err();
    assert!(matches!(e, KinError::UrdfValue { .. }), "{e}");
    assert!(e.to_string().contains("axis is zero"), "{e}");
    // Front and rear hips at the same x: the legs cannot be named.
    let text = ARGOS_URDF
        .replace("xyz=\"0.43 0 0\"", "xyz=\"0 0 0\"")
        .replace("xyz=\"-0.43 0 0\"", "xyz=\"0 0 0\"");
    let e = RobotModel::from_urdf_str(&text).unwrap_err();
    assert!(matches!(e, KinError::NotAQuadruped(_)), "{e}");
    assert!(e.to_string().contains("front legs from the rear"), "{e}");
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

#[test]
fn cli_reports_robots_it_cannot_model_in_one_line() {
    let argos = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_argos"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        (out.status.code(), err)
    };
    let dir = std::env::temp_dir().join(format!("argos-robots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let arm = dir.join("arm.urdf");
    std::fs::write(
        &arm,
        r#"<robot name="arm"><link name="base"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <link name="l1"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    for (args, says) in [
        (
            vec!["--urdf", arm.to_str().unwrap(), "model"],
            "not a quadruped",
        ),
        (vec!["--robot", "nosuch", "model"], "unknown robot `nosuch`"),
        (
            vec!["--robot", "go1", "walk", "--controller", "toe"],
            "framework 1",
        ),
    ] {
        let (code, err) = argos(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err}"
        );
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let (code, _) = argos(&["--robot", "go1", "--urdf", arm.to_str().unwrap(), "model"]);
    assert_eq!(code, Some(2), "--robot and --urdf exclude each other");
    let (code, err) = argos(&["model", "--list"]);
    assert_eq!(code, Some(0), "{err}");
}
