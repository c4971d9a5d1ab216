//! Thesis section 2.6: Argos standing in the stance (2-44)–(2-46) under the joint PD of Table 2-6,
//! and the foot/trunk creep of a robot standing on the default ground.

use argos_kin::{JointCommand, JointTarget, LegId, NUM_LEGS, RobotModel, thesis_stance};
use argos_sim::{ContactConfig, Sim, SimConfig};

/// Table 2-6: K_P = 1e6, K_D = 1e4 on every joint.
fn table_2_6_hold() -> JointCommand {
    let q = thesis_stance();
    JointCommand {
        joints: std::array::from_fn(|j| JointTarget::hold(q[j], 1e6, 1e4)),
    }
}

/// Table 2-7, simulation (forward dynamics) column: (abad, hip, knee) [N m], front and rear.
const TABLE_2_7_SIM: [[f64; 3]; 2] = [[-9.4, -9.9, -34.1], [-20.7, -10.6, -50.0]];

#[test]
fn steady_torques_match_table_2_7_simulation_column() {
    let cfg = SimConfig {
        contact: ContactConfig::statics_experiment(),
        ..Default::default()
    };
    let mut sim = Sim::new(RobotModel::argos().unwrap(), cfg).unwrap();
    let cmd = table_2_6_hold();
    let mut obs = sim.observe();
    for _ in 0..1500 {
        obs = sim.step(&cmd).unwrap();
    }
    for leg in LegId::ALL {
        let want = TABLE_2_7_SIM[if leg.is_front() { 0 } else { 1 }];
        for (k, w) in want.iter().enumerate() {
            let got = obs.tau[leg.index() * 3 + k];
            assert!(
                (got - w).abs() < 0.5,
                "{leg} joint {k}: {got:.3} N m vs Table 2-7 {w}"
            );
        }
    }
    // The feet carry the weight: ΣF_z = m g at rest.
    let fz: f64 = obs.foot_forces.iter().map(|f| f.z).sum();
    let weight = sim.model().total_mass() * argos_kin::GRAVITY;
    assert!(
        (fz - weight).abs() < 1e-3 * weight,
        "ΣFz {fz} vs weight {weight}"
    );
}

#[test]
fn standing_on_the_default_ground_does_not_creep() {
    let mut sim = Sim::new(RobotModel::argos().unwrap(), SimConfig::default()).unwrap();
    let cmd = table_2_6_hold();
    let feet0 = sim.foot_positions();
    // Settle: the feet sink about 1.3 cm (rear) and 1.0 cm (front) under the weight at
    // k = 1e4 N/m, which pitches the trunk by 0.34° and moves its origin 5 mm back; the pitch mode
    // (damped only on compression, (2-40)) takes about 2 s.
    for _ in 0..2000 {
        sim.step(&cmd).unwrap();
    }
    let feet_settled = sim.foot_positions();
    let trunk_settled = sim.state().base_position;
    // Then stand still for 5 s.
    for _ in 0..5000 {
        sim.step(&cmd).unwrap();
    }
    let feet = sim.foot_positions();
    let trunk = sim.state().base_position;
    for i in 0..NUM_LEGS {
        let slip_total = (feet[i] - feet0[i]).xy().norm();
        let slip = (feet[i] - feet_settled[i]).xy().norm();
        assert!(
            slip_total < 1e-3,
            "foot {i} slipped {slip_total:.2e} m since t = 0"
        );
        assert!(
            slip < 1e-4,
            "foot {i} crept {slip:.2e} m in 5 s of standing"
        );
    }
    let drift = (trunk - trunk_settled).norm();
    assert!(
        drift < 1e-3,
        "trunk drifted {drift:.2e} m in 5 s of standing"
    );
}
