//! Every quadruped in `assets/robots/` loads, and its legs' kinematics hold together: IK round
//! trips, Jacobians against finite differences, the standing posture within the limits.
//! (Pinocchio checks the same URDFs independently: crates/argos-py/tests/test_robots.py.)

use argos_kin::{LegId, RobotModel};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng, rngs::StdRng};

/// The robots argos knows other than its own (the vendored ones in `assets/robots/`).
fn robots() -> Vec<(String, RobotModel)> {
    let out: Vec<(String, RobotModel)> = argos_kin::known_robots()
        .into_iter()
        .filter(|n| n != argos_kin::DEFAULT_ROBOT)
        .map(|name| {
            let model = RobotModel::named(&name).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, model)
        })
        .collect();
    assert_eq!(out.len(), 6, "six robots in assets/robots");
    out
}

#[test]
fn six_quadrupeds_load_with_their_legs_where_the_hips_sit() {
    for (name, m) in robots() {
        println!(
            "{name:<9} {:>6.2} kg, trunk {:>6.2} kg, stance h = {:.3} m",
            m.total_mass(),
            m.trunk.mass,
            -m.foot_positions_body(&m.stance)[0].z
        );
        for leg in &m.legs {
            let g = &leg.geometry;
            println!(
                "   {} joints {:?} l1 {:.4} l2 {:.4} l3 {:.4} straight {:+.3} bend {:?} foot r {:.4} planar {} stance {:?}",
                leg.id,
                leg.joints
                    .iter()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>(),
                g.l1,
                g.l2,
                g.l3,
                g.knee_straight,
                leg.knee_bend,
                leg.foot_radius,
                g.planar,
                &m.stance[leg.id.index() * 3..leg.id.index() * 3 + 3]
            );
        }
        let hips: Vec<Vector3<f64>> = m.legs.iter().map(|l| l.hip_position).collect();
        assert!(
            hips[LegId::FL.index()].x > hips[LegId::RL.index()].x,
            "{name}"
        );
        let feet = m.foot_positions_body(&m.stance);
        for leg in LegId::ALL {
            let p = feet[leg.index()];
            assert_eq!(p.y > 0.0, leg.is_left(), "{name} {leg}: foot y {}", p.y);
            assert!(
                p.z < -0.1,
                "{name} {leg}: the stance foot is below the trunk"
            );
        }
    }
}

#[test]
fn ik_round_trips_and_jacobians_and_jdot_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(7);
    for (name, m) in robots() {
        for leg in &m.legs {
            let mut worst: f64 = 0.0;
            let mut solved = 0;
            for _ in 0..500 {
                let q = Vector3::from_fn(|j, _| {
                    let l = leg.limits[j];
                    rng.random_range(l.lower.max(-3.0)..l.upper.min(3.0))
                });
                let p = leg.foot_position(&q);
                if let Ok(q_ik) = leg.inverse_kinematics(&p) {
                    worst = worst.max((leg.foot_position(&q_ik) - p).norm());
                    solved += 1;
                }
                let h = 1e-6;
                let mut fd = Matrix3::zeros();
                for k in 0..3 {
                    let mut dq = Vector3::zeros();
                    dq[k] = h;
                    fd.set_column(
                        k,
                        &((leg.foot_position(&(q + dq)) - leg.foot_position(&(q - dq)))
                            / (2.0 * h)),
                    );
                }
                assert!((leg.jacobian(&q) - fd).norm() < 1e-8, "{name} {}", leg.id);
                // J̇q̇ = d/dt (J q̇) along q(t) = q + t q̇.
                let qd = Vector3::from_fn(|_, _| rng.random_range(-5.0..5.0));
                let jd_fd = (leg.jacobian(&(q + qd * h)) * qd - leg.jacobian(&(q - qd * h)) * qd)
                    / (2.0 * h);
                let jd = leg.jdot_qdot(&q, &qd);
                assert!(
                    (jd - jd_fd).norm() < 1e-6 * jd.norm().max(1.0),
                    "{name} {}: J̇q̇ {jd:?} vs {jd_fd:?}",
                    leg.id
                );
            }
            // Half the random joint configurations bend the knee the other way (or put the leg
            // above the ab/ad axis): their feet are reached on the leg's own branch when that is
            // within the limits.
            assert!(worst < 1e-9, "{name} {}: IK round trip {worst:e}", leg.id);
            assert!(
                solved > 100,
                "{name} {}: only {solved} of 500 solved",
                leg.id
            );
        }
    }
}
