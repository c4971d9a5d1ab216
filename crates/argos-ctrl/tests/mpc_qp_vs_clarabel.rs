//! The convex MPC's QP solved by argos's Riccati interior point against Clarabel (the design
//! card's QP solver, a general sparse interior point) on the identical problem: a trot step
//! with two feet in stance, the MPC's real data.

use argos_ctrl::mpc::{ClarabelQp, ConvexMpc, ConvexMpcParams, MpcInput};
use argos_kin::{NUM_LEGS, RobotModel, SrbdState};
use clarabel::solver::DefaultSettings;
use nalgebra::Vector3;

/// The MPC's inputs over its horizon: the state now, the reference, the stance feet and their
/// contact points at each step.
type Horizon = (
    SrbdState,
    Vec<SrbdState>,
    Vec<[bool; 4]>,
    Vec<[Vector3<f64>; 4]>,
);

/// A trot step on Argos: FL and RR in stance for the first half of the horizon, FR and RL for
/// the second, the trunk moving at 0.8 m/s and 5 cm low, rolled 3°.
fn trot_step(mpc: &ConvexMpc, model: &RobotModel) -> Horizon {
    let p = mpc.params();
    let q = model.walking_stance;
    let com = model.com_body(&q);
    let feet_b = model.foot_positions_body(&q);
    let height = -feet_b.iter().map(|f| f.z).sum::<f64>() / 4.0 + com.z;
    let mut x0 = SrbdState::zeros();
    x0[2] = height - 0.05;
    x0[3] = 0.8;
    x0[6] = 3f64.to_radians();
    let feet0: [Vector3<f64>; 4] = std::array::from_fn(|i| {
        let f = feet_b[i] - com;
        Vector3::new(f.x, f.y, x0[2] + f.z - model.legs[i].foot_radius)
    });
    let n = p.horizon;
    let reference = (1..=n)
        .map(|k| {
            let mut x = SrbdState::zeros();
            x[0] = 0.8 * k as f64 * p.dt;
            x[2] = height;
            x[3] = 0.8;
            x
        })
        .collect();
    let stance = (0..n)
        .map(|k| {
            if k < n / 2 {
                [true, false, false, true]
            } else {
                [false, true, true, false]
            }
        })
        .collect();
    let feet = (0..n)
        .map(|k| {
            std::array::from_fn(|i| {
                let ahead = if k >= n / 2 && (i == 1 || i == 2) {
                    0.2
                } else {
                    0.0
                };
                feet0[i] + Vector3::new(ahead, 0.0, 0.0)
            })
        })
        .collect();
    (x0, reference, stance, feet)
}

#[test]
fn the_riccati_interior_point_and_clarabel_agree_on_the_mpc_qp() {
    let model = RobotModel::argos().unwrap();
    let params = ConvexMpcParams {
        tol: 1e-10,
        ..ConvexMpcParams::default()
    };
    let mut mpc = ConvexMpc::new(&model, &model.walking_stance, params).unwrap();
    let (x0, reference, stance, feet) = trot_step(&mpc, &model);
    let input = MpcInput {
        x0,
        reference: &reference,
        stance: &stance,
        feet: &feet,
    };
    let sol = mpc.solve(&input).unwrap();
    assert_eq!(sol.status, argos_to::ocp_qp::QpStatus::Solved, "{sol:?}");

    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..Default::default()
    };
    let reference = ClarabelQp::new(mpc.qp(), Some(settings)).unwrap().solve();
    assert!(reference.solved);
    let z = &reference.z;
    let n = mpc.params().horizon;
    // The controls are forces over m g: compare the forces in newtons.
    let f_scale = model.total_mass() * argos_kin::GRAVITY;
    let mut worst: f64 = 0.0;
    for k in 0..n {
        let f = mpc.forces(k);
        for i in 0..NUM_LEGS {
            for j in 0..3 {
                let reference = z[12 * n + 12 * k + 3 * i + j] * f_scale;
                worst = worst.max((f[i][j] - reference).abs());
            }
        }
        let x = mpc.predicted(k + 1);
        for j in 0..12 {
            worst = worst.max((x[j] - z[12 * k + j]).abs() * 1e3);
        }
    }
    eprintln!(
        "Riccati vs Clarabel: largest difference {worst:.2e} (N, mm, mrad); {} iterations (Clarabel {})",
        sol.iterations, reference.iterations
    );
    assert!(
        worst < 1e-4,
        "largest difference {worst} (N, or mm and mrad)"
    );
    // Both solve the same problem to the same optimum.
    let scale = reference.objective.abs().max(1.0);
    assert!(
        (sol.objective - reference.objective).abs() < 1e-8 * scale,
        "{} vs {}",
        sol.objective,
        reference.objective
    );
    // The stance feet carry the weight; the swing feet nothing.
    let f0 = mpc.forces(0);
    assert!(f0[1].norm() + f0[2].norm() < 1e-6);
    let fz = f0[0].z + f0[3].z;
    assert!(fz > 0.8 * f_scale && fz < 2.0 * f_scale, "{fz}");
}
