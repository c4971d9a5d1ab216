//! Physics checks of the simulator: momentum, free fall, a drop test, determinism, pushes,
//! saturation, and bad input.

use argos_kin::{ARGOS_URDF, JointCommand, JointTarget, KinError, RobotModel, thesis_stance};
use argos_sim::{Push, RobotState, Sim, SimConfig, SimError, Terrain};
use nalgebra::{UnitQuaternion, Vector3};

fn flying(_model: &RobotModel, qd_scale: f64) -> RobotState {
    RobotState {
        base_position: Vector3::new(0.0, 0.0, 10.0),
        base_orientation: UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
        base_linear_velocity: Vector3::new(0.3, -0.1, 0.2),
        base_angular_velocity: Vector3::new(0.2, -0.3, 0.5),
        q: thesis_stance(),
        qd: std::array::from_fn(|j| qd_scale * (1.7 * j as f64).sin()),
    }
}

fn hold(kp: f64, kd: f64) -> JointCommand {
    let q = thesis_stance();
    JointCommand {
        joints: std::array::from_fn(|j| JointTarget::hold(q[j], kp, kd)),
    }
}

#[test]
fn free_floating_robot_keeps_its_momentum() {
    let model = RobotModel::argos().unwrap();
    let cfg = SimConfig {
        gravity: [0.0; 3],
        ..Default::default()
    };
    let mut sim = Sim::new(model.clone(), cfg).unwrap();
    sim.reset(&flying(&model, 2.0)).unwrap();
    let (p0, l0) = sim.momentum();
    // Joints swing freely and are also driven by internal PD torques: both are internal.
    let cmd = hold(200.0, 5.0);
    for _ in 0..1000 {
        sim.step(&cmd).unwrap();
    }
    let (p1, l1) = sim.momentum();
    assert!(
        (p1 - p0).norm() / p0.norm() < 1e-6,
        "linear momentum drift {:.2e}",
        (p1 - p0).norm() / p0.norm()
    );
    assert!(
        (l1 - l0).norm() / l0.norm() < 1e-6,
        "angular momentum drift {:.2e}",
        (l1 - l0).norm() / l0.norm()
    );
}

#[test]
fn free_fall_matches_g() {
    let model = RobotModel::argos().unwrap();
    let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
    let mut s = flying(&model, 0.0);
    s.base_linear_velocity = Vector3::zeros();
    s.base_angular_velocity = Vector3::zeros();
    sim.reset(&s).unwrap();
    let c0 = sim.center_of_mass();
    let m = sim.total_mass();
    assert!((m - 52.96).abs() < 1e-9);
    let t = 0.5;
    for _ in 0..500 {
        sim.step(&JointCommand::zero()).unwrap();
    }
    let (p, _) = sim.momentum();
    let v = p / m;
    assert!(
        (v.z + 9.81 * t).abs() < 1e-9,
        "CoM speed {} vs −g t = {}",
        v.z,
        -9.81 * t
    );
    assert!(v.xy().norm() < 1e-9);
    // Semi-implicit Euler: z = z0 − g t²/2 − g h t/2.
    let dz = sim.center_of_mass().z - c0.z;
    let expected = -0.5 * 9.81 * t * t - 0.5 * 9.81 * 1e-3 * t;
    assert!(
        (dz - expected).abs() < 1e-9,
        "fell {dz} m, expected {expected}"
    );
}

#[test]
fn drop_from_5_cm_settles_without_growing_oscillation() {
    let model = RobotModel::argos().unwrap();
    let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
    sim.reset(&RobotState::standing(&model, thesis_stance(), 0.0, 0.05))
        .unwrap();
    let cmd = hold(1e6, 1e4);
    let mut z = Vec::new();
    for _ in 0..3000 {
        z.push(sim.step(&cmd).unwrap().base_position.z);
    }
    let z_end = *z.last().unwrap();
    // Deviation envelope per 0.25 s window never grows and ends below 0.1 mm.
    let env: Vec<f64> = z
        .chunks(250)
        .map(|w| w.iter().map(|v| (v - z_end).abs()).fold(0.0, f64::max))
        .collect();
    for w in env.windows(2).skip(1) {
        assert!(w[1] <= w[0] + 1e-6, "oscillation grew: {env:?}");
    }
    assert!(*env.last().unwrap() < 1e-4, "{env:?}");
    // Settled where the statics put it (flat ground, the feet ~1.3 cm deep at k = 1e4).
    let fz: f64 = sim.foot_forces().iter().map(|f| f.force.z).sum();
    assert!((fz - 52.96 * 9.81).abs() < 2.0, "ΣFz = {fz}");
}

#[test]
fn identical_runs_are_bit_identical() {
    let model = RobotModel::argos().unwrap();
    let cfg = SimConfig {
        noise: argos_sim::NoiseConfig {
            seed: 7,
            joint_position: 1e-3,
            foot_force: 0.5,
            ..Default::default()
        },
        pushes: vec![Push {
            start: 0.1,
            duration: 0.1,
            force: [50.0, 20.0, 0.0],
            ..Default::default()
        }],
        ..Default::default()
    };
    let run = || {
        let mut sim = Sim::new(model.clone(), cfg.clone()).unwrap();
        let cmd = hold(3000.0, 60.0);
        (0..400)
            .map(|_| sim.step(&cmd).unwrap())
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(), run());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(format!("{x:?}"), format!("{y:?}"));
    }
}

#[test]
fn a_push_changes_momentum_by_its_impulse() {
    let model = RobotModel::argos().unwrap();
    let push = Push {
        start: 0.0,
        duration: 0.1,
        force: [100.0, -40.0, 10.0],
        point: [0.2, 0.1, 0.05],
        ..Default::default()
    };
    let cfg = SimConfig {
        gravity: [0.0; 3],
        pushes: vec![push],
        ..Default::default()
    };
    let mut sim = Sim::new(model.clone(), cfg).unwrap();
    sim.reset(&flying(&model, 0.0)).unwrap();
    let (p0, _) = sim.momentum();
    for _ in 0..200 {
        sim.step(&JointCommand::zero()).unwrap();
    }
    let (p1, _) = sim.momentum();
    let impulse = Vector3::new(100.0, -40.0, 10.0) * 0.1;
    assert!((p1 - p0 - impulse).norm() < 1e-6, "Δp = {:?}", p1 - p0);
}

#[test]
fn torques_are_saturated_at_the_urdf_limit() {
    let model = RobotModel::argos().unwrap();
    let cfg = SimConfig {
        gravity: [0.0; 3],
        ..Default::default()
    };
    let mut sim = Sim::new(model.clone(), cfg).unwrap();
    sim.reset(&flying(&model, 0.0)).unwrap();
    let mut cmd = hold(1e6, 1e4);
    cmd.joints[4].q_des += 0.5; // FR hip: 5e5 N m demanded
    let obs = sim.step(&cmd).unwrap();
    assert_eq!(obs.tau[4], 120.0);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let o = sim.step(&cmd).unwrap();
        worst = worst.max(o.tau.iter().fold(0.0, |a: f64, t| a.max(t.abs())));
    }
    assert!(
        worst <= 120.0 * (1.0 + 1e-9),
        "applied torque reached {worst} N m"
    );
}

#[test]
fn bad_input_is_a_typed_error_and_keeps_the_state() {
    let model = RobotModel::argos().unwrap();
    let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
    let good = hold(3000.0, 60.0);
    for _ in 0..10 {
        sim.step(&good).unwrap();
    }
    let before = sim.state();
    let t = sim.time();
    let mut bad = good;
    bad.joints[7].q_des = f64::NAN;
    assert!(matches!(sim.step(&bad), Err(SimError::Command(_))));
    let mut bad = good;
    bad.joints[2].kp = -1.0;
    assert!(matches!(sim.step(&bad), Err(SimError::Command(_))));
    assert_eq!(sim.state(), before);
    assert_eq!(sim.time(), t);
    sim.step(&good).unwrap();

    let mut s = sim.state();
    s.q[1] = 3.0; // hip beyond +60°
    assert!(matches!(sim.reset(&s), Err(SimError::State(_))));
    s.q[1] = f64::NAN;
    assert!(matches!(sim.reset(&s), Err(SimError::State(_))));

    let cfg = SimConfig::from_toml_str("[contact]\nstiffness = -5.0\n");
    assert!(matches!(cfg, Err(SimError::Config { .. })));
    let cfg = SimConfig {
        terrain: Terrain::Steps {
            heading: 0.0,
            edges: vec![1.0, 0.5],
            heights: vec![0.0; 3],
        },
        ..Default::default()
    };
    assert!(matches!(
        Sim::new(model.clone(), cfg),
        Err(SimError::Config { .. })
    ));

    // A URDF without a foot: the FL foot link and its joint removed.
    let cut = |text: &str, start: &str, end: &str| {
        let a = text.find(start).unwrap();
        let b = a + text[a..].find(end).unwrap() + end.len();
        format!("{}{}", &text[..a], &text[b..])
    };
    let text = cut(ARGOS_URDF, "<joint name=\"FL_foot_joint\"", "</joint>");
    let text = cut(&text, "<link name=\"FL_foot\"", "</link>");
    let e = RobotModel::from_urdf_str(&text).unwrap_err();
    assert!(matches!(e, KinError::UrdfGeometry { .. }), "{e}");
    assert!(e.to_string().contains("no foot found for leg FL"), "{e}");
}

#[test]
fn standing_on_a_flat_heightfield_equals_flat_ground() {
    let model = RobotModel::argos().unwrap();
    let hf = Terrain::heightfield([-5.0, -5.0], 0.5, vec![vec![0.0; 21]; 21]).unwrap();
    let run = |terrain: Terrain| {
        let mut sim = Sim::new(
            model.clone(),
            SimConfig {
                terrain,
                ..Default::default()
            },
        )
        .unwrap();
        let cmd = hold(1e6, 1e4);
        let mut o = sim.observe();
        for _ in 0..300 {
            o = sim.step(&cmd).unwrap();
        }
        o
    };
    let (a, b) = (run(Terrain::default()), run(hf));
    assert!((a.base_position - b.base_position).norm() < 1e-12);
}

#[test]
fn standing_on_a_10_degree_slope_holds_by_friction() {
    // μs = 0.9 > tan 10° = 0.18: the stick springs must hold the robot on the incline.
    let model = RobotModel::argos().unwrap();
    let slope = 10f64.to_radians();
    let cfg = SimConfig {
        terrain: Terrain::Plane {
            height: 0.0,
            slope,
            heading: 0.0,
        },
        ..Default::default()
    };
    let mut sim = Sim::new(model.clone(), cfg).unwrap();
    // Start aligned with the slope (nose up by 10°), the lowest foot just touching it.
    let mut s = RobotState::standing(&model, thesis_stance(), 0.0, 0.0);
    s.base_orientation = UnitQuaternion::from_euler_angles(0.0, -slope, 0.0);
    let n = Vector3::new(-slope.sin(), 0.0, slope.cos());
    let r = model.legs[0].foot_radius;
    let lowest = model
        .foot_positions_body(&thesis_stance())
        .iter()
        .map(|p| n.dot(&(s.base_position + s.base_orientation * p)))
        .fold(f64::INFINITY, f64::min);
    s.base_position.z += (r + 1e-3 - lowest) / n.z;
    sim.reset(&s).unwrap();
    let cmd = hold(1e6, 1e4);
    for _ in 0..2000 {
        sim.step(&cmd).unwrap();
    }
    let feet = sim.foot_positions();
    let trunk = sim.state().base_position;
    for _ in 0..3000 {
        sim.step(&cmd).unwrap();
    }
    let slip = (0..4)
        .map(|i| (sim.foot_positions()[i] - feet[i]).norm())
        .fold(0.0, f64::max);
    assert!(slip < 1e-3, "feet slid {slip:.2e} m down the slope");
    assert!((sim.state().base_position - trunk).norm() < 1e-3);
    // The ground's reaction balances gravity: it has a +x (uphill) component against sliding.
    let f: Vector3<f64> = sim.foot_forces().iter().map(|f| f.force).sum();
    assert!(
        (f.z - 52.96 * 9.81).abs() < 2.0 && f.x.abs() < 2.0,
        "total ground force {f:?}"
    );
    assert!(sim.foot_forces().iter().all(|f| f.normal_force > 0.0));
}

#[test]
fn a_diverging_step_is_an_error_and_the_state_is_kept() {
    // Explicit contact damping of 1e6 N s/m on a falling light leg cannot be integrated at 1 ms:
    // b h / m ≫ 2. The step must fail with Diverged and leave the simulator as it was.
    let model = RobotModel::argos().unwrap();
    let cfg = SimConfig {
        contact: argos_sim::ContactConfig {
            stiffness: 1e7,
            damping: 1e6,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut sim = Sim::new(model.clone(), cfg).unwrap();
    sim.reset(&RobotState::standing(&model, thesis_stance(), 0.0, 0.02))
        .unwrap();
    let cmd = hold(100.0, 1.0);
    let mut diverged = None;
    for _ in 0..2000 {
        let before = (sim.state(), sim.time());
        match sim.step(&cmd) {
            Ok(_) => {}
            Err(e) => {
                assert!(matches!(e, SimError::Diverged { .. }), "{e}");
                // Restored up to the rounding of re-applying the joint angles.
                let now = sim.state();
                assert_eq!(sim.time(), before.1);
                let dq = now
                    .q
                    .iter()
                    .zip(&before.0.q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(dq < 1e-12 && (now.base_position - before.0.base_position).norm() < 1e-12);
                assert_eq!(now.qd, before.0.qd);
                diverged = Some(e);
                break;
            }
        }
    }
    assert!(
        diverged.is_some(),
        "expected the stiff explicit contact to diverge"
    );
}
