//! The Riccati interior point against dense, independent computations of the same problems.

use nalgebra::{DMatrix, DVector};

use super::{OcpQp, QpError, QpOptions, QpStatus, RiccatiQp};

/// A small deterministic generator (the tests need no crate for it).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn matrix(&mut self, r: usize, c: usize, scale: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| scale * self.next())
    }
    fn vector(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| scale * self.next())
    }
    /// A symmetric positive (semi)definite matrix M Mᵀ + shift I.
    fn spd(&mut self, n: usize, shift: f64) -> DMatrix<f64> {
        let m = self.matrix(n, n, 1.0);
        &m * m.transpose() + DMatrix::identity(n, n) * shift
    }
}

/// A random convex OCP-QP with stage dimensions `dims` and box-like inequalities on the
/// controls and the states (`nc` rows each, some active at the optimum).
fn random_qp(dims: &[(usize, usize, usize)], seed: u64) -> OcpQp {
    let mut g = Lcg(seed);
    let mut qp = OcpQp::zeros(dims).unwrap();
    let n = qp.horizon();
    qp.x0 = g.vector(dims[0].0, 1.0);
    for k in 0..=n {
        let (nx, nu, nc) = dims[k];
        let st = &mut qp.stages[k];
        st.q_xx = g.spd(nx, 0.0) * 0.5;
        st.q = g.vector(nx, 1.0);
        if nu > 0 {
            st.r_uu = g.spd(nu, 0.5);
            st.s_ux = g.matrix(nu, nx, 0.1);
            st.r = g.vector(nu, 1.0);
        }
        if k < n {
            let next = dims[k + 1].0;
            st.a = DMatrix::identity(next, nx) + g.matrix(next, nx, 0.2);
            st.b = g.matrix(next, nu, 0.5);
            st.c = g.vector(next, 0.1);
        }
        st.cx = g.matrix(nc, nx, 1.0);
        st.du = g.matrix(nc, nu, 1.0);
        // Tight enough that some rows are active, with the origin strictly feasible.
        st.d = DVector::from_fn(nc, |_, _| 0.05 + 0.3 * (g.next() + 1.0));
    }
    qp
}

/// The problem as one dense QP in z = (x_1 … x_N, u_0 … u_{N−1}): Hessian, gradient at z,
/// equality Jacobian E with right-hand side b (E z = b), inequality Jacobian G and h (G z ≤ h).
struct Dense {
    h: DMatrix<f64>,
    g: DVector<f64>,
    e: DMatrix<f64>,
    b: DVector<f64>,
    gi: DMatrix<f64>,
    hi: DVector<f64>,
}

fn dense(qp: &OcpQp) -> Dense {
    let n = qp.horizon();
    let nx: Vec<usize> = qp.stages.iter().map(|s| s.nx()).collect();
    let nu: Vec<usize> = qp.stages.iter().map(|s| s.nu()).collect();
    let nc: Vec<usize> = qp.stages.iter().map(|s| s.nc()).collect();
    // Offsets: x_k for k ≥ 1 first, then the controls.
    let mut xo = vec![usize::MAX; n + 1];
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
    let nin: usize = nc.iter().sum();
    let mut d = Dense {
        h: DMatrix::zeros(nz, nz),
        g: DVector::zeros(nz),
        e: DMatrix::zeros(neq, nz),
        b: DVector::zeros(neq),
        gi: DMatrix::zeros(nin, nz),
        hi: DVector::zeros(nin),
    };
    let (mut er, mut ir) = (0, 0);
    for k in 0..=n {
        let st = &qp.stages[k];
        // x_0 is data: its terms move to the gradient and the right-hand sides.
        if k > 0 {
            d.h.view_mut((xo[k], xo[k]), (nx[k], nx[k]))
                .copy_from(&st.q_xx);
            d.g.rows_mut(xo[k], nx[k]).copy_from(&st.q);
        }
        if k < n {
            d.h.view_mut((uo[k], uo[k]), (nu[k], nu[k]))
                .copy_from(&st.r_uu);
            let mut r = st.r.clone();
            if k > 0 {
                d.h.view_mut((uo[k], xo[k]), (nu[k], nx[k]))
                    .copy_from(&st.s_ux);
                d.h.view_mut((xo[k], uo[k]), (nx[k], nu[k]))
                    .copy_from(&st.s_ux.transpose());
            } else {
                r += &st.s_ux * &qp.x0;
            }
            d.g.rows_mut(uo[k], nu[k]).copy_from(&r);
            // x_{k+1} − A x_k − B u_k = c (+ A x_0 at k = 0).
            let m = nx[k + 1];
            d.e.view_mut((er, xo[k + 1]), (m, m))
                .copy_from(&DMatrix::identity(m, m));
            d.e.view_mut((er, uo[k]), (m, nu[k])).copy_from(&(-&st.b));
            let mut rhs = st.c.clone();
            if k > 0 {
                d.e.view_mut((er, xo[k]), (m, nx[k])).copy_from(&(-&st.a));
            } else {
                rhs += &st.a * &qp.x0;
            }
            d.b.rows_mut(er, m).copy_from(&rhs);
            er += m;
        }
        let mut h = st.d.clone();
        if k > 0 {
            d.gi.view_mut((ir, xo[k]), (nc[k], nx[k])).copy_from(&st.cx);
        } else {
            h -= &st.cx * &qp.x0;
        }
        if k < n {
            d.gi.view_mut((ir, uo[k]), (nc[k], nu[k])).copy_from(&st.du);
        }
        d.hi.rows_mut(ir, nc[k]).copy_from(&h);
        ir += nc[k];
    }
    d
}

fn stack(solver: &RiccatiQp, qp: &OcpQp) -> (DVector<f64>, DVector<f64>) {
    let n = qp.horizon();
    let mut z = Vec::new();
    for k in 1..=n {
        z.extend(solver.x(k).iter());
    }
    for k in 0..n {
        z.extend(solver.u(k).iter());
    }
    let lam: Vec<f64> = (0..=n)
        .flat_map(|k| solver.multipliers(k).iter().copied().collect::<Vec<_>>())
        .collect();
    (DVector::from_vec(z), DVector::from_vec(lam))
}

#[test]
fn the_stacked_form_is_the_dense_one() {
    let dims = [(6, 3, 4), (6, 3, 5), (5, 2, 3), (4, 0, 3)];
    let qp = random_qp(&dims, 11);
    let (st, d) = (qp.stacked(), dense(&qp));
    let densify = |t: &[(usize, usize, f64)], r: usize, c: usize| {
        let mut m = DMatrix::zeros(r, c);
        for (i, j, v) in t {
            m[(*i, *j)] += v;
        }
        m
    };
    let p = densify(&st.p, st.n, st.n);
    let p_full = &p + p.transpose() - DMatrix::from_diagonal(&p.diagonal());
    assert!((p_full - &d.h).amax() < 1e-14);
    assert!((DVector::from_vec(st.q.clone()) - &d.g).amax() < 1e-14);
    assert!((densify(&st.a, st.b.len(), st.n) - &d.e).amax() < 1e-14);
    assert!((DVector::from_vec(st.b.clone()) - &d.b).amax() < 1e-14);
    assert!((densify(&st.g, st.h.len(), st.n) - &d.gi).amax() < 1e-14);
    assert!((DVector::from_vec(st.h.clone()) - &d.hi).amax() < 1e-14);
}

#[test]
fn without_inequalities_one_newton_step_is_the_dense_kkt_solution() {
    let dims = [(4, 2, 0), (4, 2, 0), (3, 3, 0), (3, 1, 0), (5, 0, 0)];
    let qp = random_qp(&dims, 7);
    let mut s = RiccatiQp::new(&qp, QpOptions::default()).unwrap();
    let sol = s.solve(&qp).unwrap();
    assert_eq!(sol.status, QpStatus::Solved);
    assert_eq!(sol.iterations, 1);
    // [H Eᵀ; E 0] [z; π] = [−g; b], solved densely by LU.
    let d = dense(&qp);
    let (nz, ne) = (d.h.nrows(), d.e.nrows());
    let mut kkt = DMatrix::zeros(nz + ne, nz + ne);
    kkt.view_mut((0, 0), (nz, nz)).copy_from(&d.h);
    kkt.view_mut((nz, 0), (ne, nz)).copy_from(&d.e);
    kkt.view_mut((0, nz), (nz, ne)).copy_from(&d.e.transpose());
    let mut rhs = DVector::zeros(nz + ne);
    rhs.rows_mut(0, nz).copy_from(&(-&d.g));
    rhs.rows_mut(nz, ne).copy_from(&d.b);
    let reference = kkt.lu().solve(&rhs).unwrap();
    let (z, _) = stack(&s, &qp);
    let err = (&z - reference.rows(0, nz)).amax();
    assert!(err < 1e-10, "{err}");
}

#[test]
fn with_inequalities_the_solution_has_a_dense_kkt_certificate() {
    // Stage-varying dimensions, state and control constraints.
    let dims = [
        (6, 3, 4),
        (6, 3, 5),
        (6, 2, 3),
        (5, 3, 6),
        (5, 3, 4),
        (5, 2, 2),
        (4, 0, 3),
    ];
    for seed in 1..10 {
        let mut qp = random_qp(&dims, seed);
        if seed > 5 {
            // Controls that enter neither the dynamics nor the constraints (an MPC's feet in
            // the air): the solver keeps them out of its Riccati blocks. (From the origin, which
            // the inequalities keep strictly feasible, the fewer controls can still reach.)
            qp.x0.fill(0.0);
            for st in qp.stages.iter_mut().filter(|st| st.nu() > 1) {
                let j = seed as usize % st.nu();
                st.b.column_mut(j).fill(0.0);
                st.du.column_mut(j).fill(0.0);
                st.s_ux.row_mut(j).fill(0.0);
                let rjj = st.r_uu[(j, j)];
                st.r_uu.row_mut(j).fill(0.0);
                st.r_uu.column_mut(j).fill(0.0);
                st.r_uu[(j, j)] = rjj;
            }
        }
        let mut s = RiccatiQp::new(&qp, QpOptions::default()).unwrap();
        let sol = s.solve(&qp).unwrap();
        assert_eq!(sol.status, QpStatus::Solved, "seed {seed}: {sol:?}");
        assert!(sol.iterations < 30, "{sol:?}");
        let d = dense(&qp);
        let (z, lam) = stack(&s, &qp);
        // Primal feasibility.
        assert!((&d.e * &z - &d.b).amax() < 1e-8);
        let slack = &d.hi - &d.gi * &z;
        assert!(slack.min() > -1e-8, "seed {seed}: {}", slack.min());
        // Dual feasibility, complementarity and at least one active row.
        assert!(lam.min() >= 0.0);
        assert!(slack.component_mul(&lam).amax() < 1e-7);
        assert!(lam.max() > 1e-3, "seed {seed}: no active constraint");
        // Stationarity: H z + g + Gᵀλ ∈ range(Eᵀ); π by dense least squares.
        let grad = &d.h * &z + &d.g + d.gi.transpose() * &lam;
        let eet = &d.e * d.e.transpose();
        let pi = eet.lu().solve(&(-(&d.e * &grad))).unwrap();
        let stat = &grad + d.e.transpose() * pi;
        assert!(stat.amax() < 1e-7, "seed {seed}: {}", stat.amax());
        // The objective it reports is the dense one (x_0's constant terms aside).
        let f_dense = 0.5 * z.dot(&(&d.h * &z)) + d.g.dot(&z);
        let st0 = &qp.stages[0];
        let f0 = 0.5 * qp.x0.dot(&(&st0.q_xx * &qp.x0)) + st0.q.dot(&qp.x0);
        assert!((sol.objective - f_dense - f0).abs() < 1e-7 * (1.0 + f_dense.abs()));
    }
}

#[test]
fn a_warm_start_from_the_solution_converges_in_a_few_iterations() {
    let dims = [(6, 3, 4), (6, 3, 5), (6, 2, 3), (5, 3, 6), (4, 0, 3)];
    let qp = random_qp(&dims, 3);
    let mut s = RiccatiQp::new(&qp, QpOptions::default()).unwrap();
    let cold = s.solve(&qp).unwrap();
    let u: Vec<_> = (0..4).map(|k| s.u(k).clone()).collect();
    let warm = s.solve_warm(&qp, 1e-4).unwrap();
    assert!(s.u_mut(0).len() == 3);
    assert_eq!(warm.status, QpStatus::Solved);
    assert!(warm.iterations < cold.iterations, "{warm:?} vs {cold:?}");
    for k in 0..4 {
        assert!((s.u(k) - &u[k]).amax() < 1e-6);
    }
}

#[test]
fn bad_problems_are_typed_errors() {
    let dims = [(2, 1, 1), (2, 1, 1), (2, 0, 0)];
    let mut qp = random_qp(&dims, 1);
    let mut s = RiccatiQp::new(&qp, QpOptions::default()).unwrap();
    qp.stages[1].b[(0, 0)] = f64::NAN;
    assert!(matches!(s.solve(&qp), Err(QpError::NotFinite(_))));
    let mut qp = random_qp(&dims, 1);
    qp.stages[0].d[0] = f64::INFINITY;
    assert!(matches!(s.solve(&qp), Err(QpError::NotFinite(_))));
    let mut qp = random_qp(&dims, 1);
    qp.stages[0].r_uu[(0, 0)] = -50.0;
    assert!(matches!(s.solve(&qp), Err(QpError::NotConvex { stage: 0 })));
    let other = random_qp(&[(2, 1, 1), (2, 0, 0)], 1);
    assert!(matches!(s.solve(&other), Err(QpError::Dimensions(_))));
    assert!(OcpQp::zeros(&[(2, 0, 0)]).is_err());
    assert!(OcpQp::zeros(&[(2, 1, 0), (2, 1, 0)]).is_err());
}
