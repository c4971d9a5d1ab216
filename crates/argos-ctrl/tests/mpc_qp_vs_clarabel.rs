//! The convex MPC's QP solved by argos's Riccati interior point against Clarabel (the design
//! card's QP solver, a general sparse interior point) on the identical problem: a trot step
//! with two feet in stance, the MPC's real data.

use argos_ctrl::mpc::{ConvexMpc, ConvexMpcParams, MpcInput};
use argos_kin::{NUM_LEGS, RobotModel, SrbdState};
use argos_to::ocp_qp::OcpQp;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector, Vector3};

/// The problem in z = (x_1 … x_N, u_0 … u_{N−1}) for Clarabel: P (upper triangle), q, the
/// equalities (zero cone) stacked over the inequalities (non-negative cone).
fn to_clarabel(
    qp: &OcpQp,
) -> (
    DMatrix<f64>,
    DVector<f64>,
    DMatrix<f64>,
    DVector<f64>,
    usize,
) {
    let n = qp.horizon();
    let nx: Vec<usize> = qp.stages.iter().map(|s| s.nx()).collect();
    let nu: Vec<usize> = qp.stages.iter().map(|s| s.nu()).collect();
    let mut xo = vec![0; n + 1];
    let mut off = 0;
    for k in 1..=n {
        xo[k] = off;
        off += nx[k];
    }
    let mut uo = vec![0; n];
    for k in 0..n {
        uo[k] = off;
        off += nu[k];
    }
    let nz = off;
    let neq: usize = nx[1..].iter().sum();
    let nin: usize = qp.stages.iter().map(|s| s.nc()).sum();
    let (mut p, mut q) = (DMatrix::zeros(nz, nz), DVector::zeros(nz));
    let (mut a, mut b) = (DMatrix::zeros(neq + nin, nz), DVector::zeros(neq + nin));
    let (mut er, mut ir) = (0, neq);
    for k in 0..=n {
        let st = &qp.stages[k];
        if k > 0 {
            p.view_mut((xo[k], xo[k]), (nx[k], nx[k]))
                .copy_from(&st.q_xx);
            q.rows_mut(xo[k], nx[k]).copy_from(&st.q);
        }
        if k < n {
            p.view_mut((uo[k], uo[k]), (nu[k], nu[k]))
                .copy_from(&st.r_uu);
            let mut r = st.r.clone();
            if k > 0 {
                p.view_mut((uo[k], xo[k]), (nu[k], nx[k]))
                    .copy_from(&st.s_ux);
                p.view_mut((xo[k], uo[k]), (nx[k], nu[k]))
                    .copy_from(&st.s_ux.transpose());
            } else {
                r += &st.s_ux * &qp.x0;
            }
            q.rows_mut(uo[k], nu[k]).copy_from(&r);
            let m = nx[k + 1];
            a.view_mut((er, xo[k + 1]), (m, m)).fill_with_identity();
            a.view_mut((er, uo[k]), (m, nu[k])).copy_from(&(-&st.b));
            let mut rhs = st.c.clone();
            if k > 0 {
                a.view_mut((er, xo[k]), (m, nx[k])).copy_from(&(-&st.a));
            } else {
                rhs += &st.a * &qp.x0;
            }
            b.rows_mut(er, m).copy_from(&rhs);
            er += m;
        }
        let nc = st.nc();
        let mut h = st.d.clone();
        if k > 0 {
            a.view_mut((ir, xo[k]), (nc, nx[k])).copy_from(&st.cx);
        } else {
            h -= &st.cx * &qp.x0;
        }
        if k < n {
            a.view_mut((ir, uo[k]), (nc, nu[k])).copy_from(&st.du);
        }
        b.rows_mut(ir, nc).copy_from(&h);
        ir += nc;
    }
    (p, q, a, b, neq)
}

fn csc(m: &DMatrix<f64>, upper: bool) -> CscMatrix<f64> {
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    for c in 0..m.ncols() {
        for r in 0..m.nrows() {
            if m[(r, c)] != 0.0 && (!upper || r <= c) {
                ii.push(r);
                jj.push(c);
                vv.push(m[(r, c)]);
            }
        }
    }
    CscMatrix::new_from_triplets(m.nrows(), m.ncols(), ii, jj, vv)
}

/// A trot step on Argos: FL and RR in stance for the first half of the horizon, FR and RL for
/// the second, the trunk moving at 0.8 m/s and 5 cm low, rolled 3°.
fn trot_step(
    mpc: &ConvexMpc,
    model: &RobotModel,
) -> (
    SrbdState,
    Vec<SrbdState>,
    Vec<[bool; 4]>,
    Vec<[Vector3<f64>; 4]>,
) {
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

    let (p, q, a, b, neq) = to_clarabel(mpc.qp());
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..Default::default()
    };
    let cones = [
        SupportedConeT::ZeroConeT(neq),
        SupportedConeT::NonnegativeConeT(a.nrows() - neq),
    ];
    let mut clarabel = DefaultSolver::new(
        &csc(&p, true),
        q.as_slice(),
        &csc(&a, false),
        b.as_slice(),
        &cones,
        settings,
    )
    .unwrap();
    clarabel.solve();
    assert_eq!(clarabel.solution.status, SolverStatus::Solved);
    let z = DVector::from_column_slice(&clarabel.solution.x);
    let n = mpc.params().horizon;
    // The controls are forces over m g: compare the forces in newtons.
    let f_scale = model.total_mass() * 9.81;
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
        "Riccati vs Clarabel: largest difference {worst:.2e} (N, mm, mrad); {} iterations",
        sol.iterations
    );
    assert!(
        worst < 1e-4,
        "largest difference {worst} (N, or mm and mrad)"
    );
    // Both solve the same problem to the same optimum.
    let f_clarabel = 0.5 * z.dot(&(&p * &z)) + q.dot(&z);
    let st0 = &mpc.qp().stages[0];
    let constant = 0.5 * mpc.qp().x0.dot(&(&st0.q_xx * &mpc.qp().x0)) + st0.q.dot(&mpc.qp().x0);
    assert!(
        (sol.objective - constant - f_clarabel).abs() < 1e-8 * f_clarabel.abs().max(1.0),
        "{} vs {}",
        sol.objective - constant,
        f_clarabel
    );
    // The stance feet carry the weight; the swing feet nothing.
    let f0 = mpc.forces(0);
    assert!(f0[1].norm() + f0[2].norm() < 1e-6);
    let fz = f0[0].z + f0[3].z;
    assert!(fz > 0.8 * f_scale && fz < 2.0 * f_scale, "{fz}");
}
