//! Robots argos cannot model get a typed error that says what was found, never a panic: an
//! arm, a biped, legs of two or four joints, missing inertials, NaN.

use argos_kin::{KinError, RobotModel};

/// A URDF of a 10 kg box trunk with `legs` legs of `joints` revolute joints each, each link
/// 0.5 kg with a small inertia (or the `inertial` text given for every link), hips at the
/// corners of a 0.6 × 0.3 m rectangle (or along x for more than four legs).
fn robot(legs: usize, joints: usize, inertial: Option<&str>) -> String {
    let link_inertial = inertial.unwrap_or(
        r#"<inertial><origin xyz="0 0 -0.1"/><mass value="0.5"/>
           <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-4"/></inertial>"#,
    );
    let mut s = String::from(
        r#"<robot name="test"><link name="base"><inertial><mass value="10"/>
           <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/></inertial></link>"#,
    );
    for l in 0..legs {
        let (x, y) = if legs <= 4 {
            (
                if l < 2 { 0.3 } else { -0.3 },
                if l % 2 == 0 { 0.15 } else { -0.15 },
            )
        } else {
            (0.1 * l as f64, 0.0)
        };
        let mut parent = "base".to_string();
        for j in 0..joints {
            let child = format!("leg{l}_link{j}");
            let (xyz, axis) = if j == 0 {
                (format!("{x} {y} 0"), "1 0 0")
            } else {
                ("0 0 -0.2".to_string(), "0 1 0")
            };
            s += &format!(
                r#"<link name="{child}">{link_inertial}</link>
                <joint name="leg{l}_joint{j}" type="revolute"><parent link="{parent}"/>
                <child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>
                <limit lower="-3" upper="3" effort="30" velocity="20"/></joint>"#
            );
            parent = child;
        }
        s += &format!(
            r#"<link name="leg{l}_foot"/><joint name="leg{l}_foot_fixed" type="fixed">
            <parent link="{parent}"/><child link="leg{l}_foot"/><origin xyz="0 0 -0.2"/></joint>"#
        );
    }
    s + "</robot>"
}

fn error_of(text: &str) -> KinError {
    RobotModel::from_urdf_str(text).expect_err("not a robot argos can model")
}

#[test]
fn the_generator_makes_a_quadruped() {
    let m = RobotModel::from_urdf_str(&robot(4, 3, None)).unwrap();
    assert!((m.total_mass() - 16.0).abs() < 1e-12);
}

#[test]
fn arms_bipeds_and_legs_of_other_joint_counts_are_not_quadrupeds() {
    for (legs, joints, found) in [
        (1, 6, "found 1 chain: `leg0_joint0` (6 joints)"),
        (2, 6, "found 2 chains"),
        (4, 2, "(2 joints)"),
        (4, 4, "(4 joints)"),
        (6, 3, "found 6 chains"),
    ] {
        let e = error_of(&robot(legs, joints, None));
        let msg = e.to_string();
        assert!(
            matches!(e, KinError::NotAQuadruped(_)),
            "{legs}×{joints}: {msg}"
        );
        assert!(msg.contains(found), "{legs}×{joints}: {msg}");
    }
}

#[test]
fn missing_zero_and_nan_inertials_are_value_errors() {
    let zero = r#"<inertial><mass value="0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    let nan = r#"<inertial><mass value="NaN"/>
        <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-4"/></inertial>"#;
    let not_pd = r#"<inertial><mass value="0.5"/>
        <inertia ixx="1e-3" ixy="0" ixz="0" iyy="-1e-3" iyz="0" izz="1e-4"/></inertial>"#;
    for (what, inertial, says) in [
        ("missing", "", "no mass"),
        ("zero", zero, "no mass"),
        ("NaN", nan, "NaN"),
        ("not positive definite", not_pd, "inertia"),
    ] {
        let e = error_of(&robot(4, 3, Some(inertial)));
        let msg = e.to_string();
        assert!(matches!(e, KinError::UrdfValue { .. }), "{what}: {msg}");
        assert!(msg.contains(says), "{what}: {msg}");
    }
}

#[test]
fn nan_in_a_joint_and_unparsable_text_are_errors() {
    let text = robot(4, 3, None).replacen(
        r#"<origin xyz="0 0 -0.2"/>"#,
        r#"<origin xyz="0 NaN -0.2"/>"#,
        1,
    );
    let e = error_of(&text);
    assert!(matches!(e, KinError::UrdfValue { .. }), "{e}");
    assert!(matches!(error_of("<robot"), KinError::UrdfParse(_)));
    let e = RobotModel::named("no_such_robot").unwrap_err();
    assert!(matches!(e, KinError::UnknownRobot { .. }), "{e}");
    assert!(
        e.to_string().contains("go1"),
        "the error lists the known robots: {e}"
    );
}
