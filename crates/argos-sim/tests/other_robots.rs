//! The simulator on every quadruped argos knows: each stands in its standing posture, a joint
//! driven past its limit stops there, and a robot that falls comes to rest on the ground.

use argos_kin::{JointCommand, JointTarget, NUM_LEGS, RobotModel, Similarity, known_robots};
use argos_sim::{RobotState, Sim, SimConfig};
use nalgebra::{UnitQuaternion, Vector3};

fn robots() -> Vec<(String, RobotModel)> {
    known_robots()
        .into_iter()
        .map(|name| {
            let model = RobotModel::named(&name).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, model)
        })
        .collect()
}

/// Table 2-6's joint PD (K_P = 1e6 N m/rad, K_D = 1e4 N m s/rad on Argos), carried over to
/// `model` by similarity, holding `q`.
fn hold(model: &RobotModel, q: &[f64; 12]) -> JointCommand {
    let s = Similarity::between(&RobotModel::argos().unwrap(), model);
    JointCommand {
        joints: std::array::from_fn(|j| {
            JointTarget::hold(q[j], 1e6 * s.torque(), 1e4 * s.rotational_damping())
        }),
    }
}

#[test]
fn every_robot_stands_five_seconds_without_slipping() {
    for (name, model) in robots() {
        let weight = model.total_mass() * argos_kin::GRAVITY;
        let cmd = hold(&model, &model.stance);
        let mut sim = Sim::new(model, SimConfig::default()).unwrap();
        let h0 = sim.state().base_position.z;
        // Settle for 1 s (the feet sink into the compliant ground), then stand 4 s.
        for _ in 0..1000 {
            sim.step(&cmd).unwrap();
        }
        let feet_settled = sim.foot_positions();
        let mut obs = sim.observe();
        // ΣF_z of the feet, averaged over the last second.
        let mut fz = 0.0;
        for i in 0..4000 {
            obs = sim.step(&cmd).unwrap();
            if i >= 3000 {
                fz += obs.foot_forces.iter().map(|f| f.z).sum::<f64>() / 1000.0;
            }
        }
        let feet = sim.foot_positions();
        let slip = (0..NUM_LEGS)
            .map(|i| (feet[i] - feet_settled[i]).xy().norm())
            .fold(0.0, f64::max);
        let h = obs.base_position.z;
        println!(
            "{name:<9} stands: slip {slip:.2e} m, h {h0:.3} → {h:.3} m, ΣFz/mg {:.5}, {} body contact points",
            fz / weight,
            sim.body_contact_points()
        );
        assert!(slip < 1e-3, "{name}: a foot slipped {slip:.2e} m");
        assert!(
            (fz - weight).abs() < 1e-3 * weight,
            "{name}: the feet carry {fz} N of {weight} N"
        );
        assert_eq!(
            sim.body_contact_points(),
            0,
            "{name}: only the feet touch the ground"
        );
        assert!(h > 0.9 * h0, "{name}: the trunk sank from {h0} to {h}");
    }
}

#[test]
fn a_joint_driven_past_its_limit_stops_at_the_limit() {
    let model = RobotModel::argos().unwrap();
    let limits = model.joint_limits();
    // The robot held in the air (no gravity), one knee driven 0.5 rad beyond its upper limit.
    let knee = 2;
    let mut q = model.stance;
    let cfg = SimConfig {
        gravity: [0.0; 3],
        ..Default::default()
    };
    let mut sim = Sim::new(model.clone(), cfg.clone()).unwrap();
    let mut state = sim.state();
    state.base_position.z += 1.0;
    sim.reset(&state).unwrap();
    q[knee] = limits[knee].upper + 0.5;
    let cmd = hold(&model, &q);
    for _ in 0..500 {
        sim.step(&cmd).unwrap();
    }
    let got = sim.state().q[knee];
    assert!(
        (got - limits[knee].upper).abs() < 1e-3,
        "the knee stopped at {got} rad, its limit is {}",
        limits[knee].upper
    );
    // Without hard stops it goes to the target.
    let mut free = Sim::new(
        model.clone(),
        SimConfig {
            joint_hard_stops: false,
            ..cfg
        },
    )
    .unwrap();
    free.reset(&state).unwrap();
    for _ in 0..500 {
        free.step(&cmd).unwrap();
    }
    assert!((free.state().q[knee] - q[knee]).abs() < 1e-3);
}

#[test]
fn a_fallen_robot_comes_to_rest_on_the_ground_above_it() {
    for name in ["argos", "go2"] {
        let model = RobotModel::named(name).unwrap();
        let weight = model.total_mass() * argos_kin::GRAVITY;
        let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
        // On its back, 0.3 m up, limp (no motor torque).
        let mut state = RobotState::standing(&model, model.stance, 0.0, 0.0);
        state.base_orientation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 3.0);
        state.base_position.z = 0.3;
        sim.reset(&state).unwrap();
        let limp = JointCommand {
            joints: std::array::from_fn(|_| JointTarget::hold(0.0, 0.0, 0.0)),
        };
        for _ in 0..3000 {
            sim.step(&limp).unwrap();
        }
        let s = sim.state();
        let f = sim.body_contact_force();
        println!(
            "{name}: at rest at h {:.3} m, speed {:.1e} m/s, body contacts carry {:.3} of the weight",
            s.base_position.z,
            s.base_linear_velocity.norm(),
            f.z / weight
        );
        assert!(
            s.base_position.z > 0.0,
            "{name}: the trunk is above the ground"
        );
        assert!(s.base_linear_velocity.norm() < 0.05, "{name}: at rest");
        assert!(
            f.z > 0.5 * weight,
            "{name}: the trunk and links, not the feet, carry it ({} N of {weight} N)",
            f.z
        );
        // Without body contacts the trunk sinks through the ground.
        let mut ghost = Sim::new(
            model.clone(),
            SimConfig {
                body_contacts: false,
                ..Default::default()
            },
        )
        .unwrap();
        ghost.reset(&state).unwrap();
        for _ in 0..1000 {
            ghost.step(&limp).unwrap();
        }
        assert!(
            ghost.state().base_position.z < 0.0,
            "{name}: without them it falls through"
        );
    }
}
