//! RK4 single shooting (thesis 3.3.1) of the two-link swing-up: exact derivatives against
//! finite differences, and the setups of Tables 3-2 and 3-3 solved with the final state met and
//! the objective of multiple shooting (the same discretisation with the states eliminated).
#![allow(clippy::needless_range_loop)]

use argos_to::ipm::Hessian;
use argos_to::ocp::{FinalTime, Method, Objective};
use argos_to::single_shooting::{ShootingError, SingleShooting};
use argos_to::two_link::{SwingUp, TwoLink};
use argos_to::{IpmOptions, Nlp, Status, solve};

fn point(n: usize, seed: u64, scale: f64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            scale * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect()
}

fn check_derivatives(mut nlp: SingleShooting<TwoLink>, free: bool) {
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let mut x = point(n, 7, 4.0);
    if free {
        x[n - 1] = 1.2;
    }
    let lambda = point(m, 9, 2.0);
    let h = 1e-6;
    let mut grad = vec![0.0; n];
    nlp.gradient(&x, &mut grad).unwrap();
    let js = nlp.jacobian_structure();
    let mut jv = vec![0.0; js.len()];
    nlp.jacobian_values(&x, &mut jv).unwrap();
    let mut jac = vec![vec![0.0; n]; m];
    for (k, &(r, c)) in js.iter().enumerate() {
        jac[r][c] += jv[k];
    }
    let hs = nlp.hessian_structure();
    let mut hv = vec![0.0; hs.len()];
    nlp.hessian_values(&x, 0.7, &lambda, &mut hv).unwrap();
    let mut hess = vec![vec![0.0; n]; n];
    for (k, &(r, c)) in hs.iter().enumerate() {
        hess[r][c] += hv[k];
        if r != c {
            hess[c][r] += hv[k];
        }
    }
    let grad_l = |nlp: &mut SingleShooting<TwoLink>, x: &[f64]| {
        let mut g = vec![0.0; n];
        nlp.gradient(x, &mut g).unwrap();
        let mut jv = vec![0.0; js.len()];
        nlp.jacobian_values(x, &mut jv).unwrap();
        let mut out: Vec<f64> = g.iter().map(|v| 0.7 * v).collect();
        for (k, &(r, c)) in js.iter().enumerate() {
            out[c] += lambda[r] * jv[k];
        }
        out
    };
    let mut worst = [0.0f64; 3];
    for j in 0..n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        let fd = (nlp.objective(&xp).unwrap() - nlp.objective(&xm).unwrap()) / (2.0 * h);
        worst[0] = worst[0].max((fd - grad[j]).abs() / (1.0 + grad[j].abs()));
        let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
        nlp.constraints(&xp, &mut gp).unwrap();
        nlp.constraints(&xm, &mut gm).unwrap();
        for r in 0..m {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            worst[1] = worst[1].max((fd - jac[r][j]).abs() / (1.0 + jac[r][j].abs()));
        }
        let (lp, lm) = (grad_l(&mut nlp, &xp), grad_l(&mut nlp, &xm));
        for i in 0..n {
            let fd = (lp[i] - lm[i]) / (2.0 * h);
            worst[2] = worst[2].max((fd - hess[i][j]).abs() / (1.0 + hess[i][j].abs()));
        }
    }
    println!(
        "relative errors: gradient {:.1e}, Jacobian {:.1e}, Hessian {:.1e}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst.iter().all(|w| *w < 1e-5),
        "relative errors: gradient {:.1e}, Jacobian {:.1e}, Hessian {:.1e}",
        worst[0],
        worst[1],
        worst[2]
    );
}

#[test]
fn derivatives_match_finite_differences() {
    let free = FinalTime::Free {
        min: 1.0,
        max: 6.0,
        guess: 3.0,
    };
    for (model, time, objective) in [
        (TwoLink::default(), free, Objective::Integral),
        (
            TwoLink::default().with_tracking_cost(),
            free,
            Objective::NodeSum,
        ),
        (
            TwoLink::default().with_tracking_cost(),
            FinalTime::Fixed(1.5),
            Objective::Integral,
        ),
        // No terminal constraint: the state bounds at node N are rows.
        (
            TwoLink::default().for_nmpc([0.1, -0.2, 0.3, 0.0]),
            FinalTime::Fixed(1.0),
            Objective::NodeSum,
        ),
    ] {
        let is_free = matches!(time, FinalTime::Free { .. });
        check_derivatives(
            SingleShooting::new(model, 8, time, objective).unwrap(),
            is_free,
        );
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let ocp = TwoLink::default();
    assert_eq!(
        SingleShooting::new(ocp, 0, FinalTime::Fixed(4.0), Objective::Integral).err(),
        Some(ShootingError::Segments)
    );
    assert!(matches!(
        SingleShooting::new(ocp, 10, FinalTime::Fixed(f64::NAN), Objective::Integral),
        Err(ShootingError::FinalTime(_))
    ));
    assert!(matches!(
        SingleShooting::new(
            ocp,
            10,
            FinalTime::Free {
                min: 3.0,
                max: 2.0,
                guess: 2.5
            },
            Objective::Integral
        ),
        Err(ShootingError::FinalTime(_))
    ));
    // Without the Hessian, asking for it is an error (not a panic).
    let mut nlp = SingleShooting::new(ocp, 4, FinalTime::Fixed(4.0), Objective::Integral)
        .unwrap()
        .without_hessian();
    assert!(!nlp.has_hessian());
    let z = vec![0.0; nlp.num_variables()];
    let lam = vec![0.0; nlp.num_constraints()];
    assert!(nlp.hessian_values(&z, 1.0, &lam, &mut []).is_err());
}

fn model_of(s: &SwingUp) -> TwoLink {
    match s.objective {
        Objective::Integral => TwoLink::default(),
        Objective::NodeSum => TwoLink::default().with_tracking_cost(),
    }
}

/// The largest entry of the constraint Jacobian ∂x_k/∂u at the multiple-shooting solution: the
/// open-loop amplification that single shooting has to live with.
fn sensitivity_at(s: &SwingUp, u: &[Vec<f64>]) -> f64 {
    let mut nlp = SingleShooting::new(model_of(s), s.segments, s.final_time, s.objective).unwrap();
    let z: Vec<f64> = u[..s.segments].iter().flatten().copied().collect();
    let mut jv = vec![0.0; nlp.jacobian_structure().len()];
    nlp.jacobian_values(&z, &mut jv).unwrap();
    jv.iter().fold(0.0, |a, v| a.max(v.abs()))
}

#[test]
#[cfg_attr(debug_assertions, ignore = "seconds in release; run with --release")]
fn short_swing_ups_solve_by_single_shooting() {
    // Setups 1 and 2 of Table 3-1 with N = 40 and a short fixed horizon: the upright position is
    // unstable, ∂x_N/∂u grows like e^{λt} (max entry 38 at T = 1 s, 5.9e3 at 2 s, 2.8e7 at 3 s,
    // 1e10 at the 4.6 s of setup 1's optimum, where the multiple-shooting controls simulated
    // open loop miss x_F by 4.7), so the free-time setups (T up to 6 s) are out of reach of
    // single shooting in double precision, for IPOPT as well (see docs/solver.md).
    let mut one = SwingUp::setup1(Method::MultipleShooting);
    one.final_time = FinalTime::Fixed(1.0);
    let mut two = SwingUp::setup2(Method::MultipleShooting, false);
    two.final_time = FinalTime::Fixed(1.5);
    for (name, s) in [("setup 1, T = 1 s", one), ("setup 2, T = 1.5 s", two)] {
        let ms = s.solve(&IpmOptions::default()).unwrap();
        assert_eq!(ms.solution.status, Status::Optimal);
        let amplification = sensitivity_at(&s, &ms.u);
        for exact in [true, false] {
            let mut nlp =
                SingleShooting::new(model_of(&s), s.segments, s.final_time, s.objective).unwrap();
            nlp.exact_hessian = exact;
            let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
            let (_, x, u) = nlp.unpack(&sol.x);
            let xf = x.last().unwrap();
            let goal = TwoLink::goal();
            let final_violation = (0..4).fold(0.0f64, |a, i| a.max((xf[i] - goal[i]).abs()));
            let rel = (sol.objective - ms.solution.objective) / ms.solution.objective;
            println!(
                "{name}: single shooting ({}) {:?}, {} iterations, {:.0} ms, J = {:.6}, |x_N − x_F| {:.1e}; multiple shooting {} iterations, {:.1} ms, J = {:.6}: ΔJ {:+.2e}; max ∂x/∂u {amplification:.1e}",
                if exact { "exact Hessian" } else { "L-BFGS" },
                sol.status,
                sol.iterations,
                sol.solve_time * 1e3,
                sol.objective,
                final_violation,
                ms.solution.iterations,
                ms.solution.solve_time * 1e3,
                ms.solution.objective,
                rel
            );
            assert_eq!(sol.status, Status::Optimal, "{name}");
            assert!(final_violation < 1e-8, "{final_violation}");
            // The bounds are relaxed by 1e-8 × max(1, |bound|), as IPOPT's: |q1| ≤ 1.5 π may
            // end 4.7e-8 beyond, |u| ≤ 20 2e-7.
            assert!(sol.max_violation < 2.5e-7, "{}", sol.max_violation);
            assert!(u.iter().flatten().all(|v| v.abs() <= 20.0 * (1.0 + 1e-8)));
            // The same discretisation with the states eliminated: multiple shooting's optimum is
            // a KKT point here too, and single shooting ends there (setup 1: 17.08, as IPOPT;
            // 14.96, another local optimum, before argos treated numerically singular
            // factorisations as IPOPT does).
            assert!(rel < 1e-6, "{name}: ΔJ = {rel}");
        }
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "slow in debug; run with --release")]
fn forced_limited_memory_solves_a_collocation_swing_up() {
    // L-BFGS on a large sparse problem (trapezoidal, N = 40, T = 4 s fixed, 246 variables): the
    // low-rank term on the sparse KKT matrix. (With T free, setup 1, L-BFGS ends at another
    // local optimum, J = 6.20 against 2.26.)
    let mut s = SwingUp::setup1(Method::Trapezoidal);
    s.final_time = FinalTime::Fixed(4.0);
    let exact = s.solve(&IpmOptions::default()).unwrap();
    let lbfgs = s
        .solve(&IpmOptions {
            hessian: Hessian::LimitedMemory { memory: 6 },
            ..IpmOptions::default()
        })
        .unwrap();
    println!(
        "trapezoidal setup 1: exact {} iterations {:.1} ms J = {:.6}; L-BFGS {:?} {} iterations {:.1} ms J = {:.6}",
        exact.solution.iterations,
        exact.solution.solve_time * 1e3,
        exact.solution.objective,
        lbfgs.solution.status,
        lbfgs.solution.iterations,
        lbfgs.solution.solve_time * 1e3,
        lbfgs.solution.objective
    );
    // Optimal, or acceptable where the L-BFGS steps drown in rounding before the scaled dual
    // infeasibility reaches 1e-8 (measured: 7.9e-8 at the 48th iterate, the line search fails
    // there; IPOPT reports such a point as solved to an acceptable level too).
    assert!(
        matches!(lbfgs.solution.status, Status::Optimal | Status::Acceptable),
        "{:?}",
        lbfgs.solution.status
    );
    assert!(lbfgs.solution.max_violation < 1e-7);
    // The swing-up is nonconvex and L-BFGS ends at another local optimum (J = 4.83 against
    // 4.51): the exact-Hessian solver warm-started there stays there, i.e. it is a KKT point.
    let l = &lbfgs.solution;
    let check = s
        .solve(&IpmOptions {
            warm_start: Some(argos_to::WarmStart {
                x: l.x.clone(),
                lambda: l.lambda.clone(),
                z_lower: l.z_lower.clone(),
                z_upper: l.z_upper.clone(),
            }),
            mu_init: 1e-9,
            ..IpmOptions::default()
        })
        .unwrap();
    println!(
        "exact Hessian from the L-BFGS point: {:?}, {} iterations, J = {:.6}",
        check.solution.status, check.solution.iterations, check.solution.objective
    );
    assert_eq!(check.solution.status, Status::Optimal);
    let rel = (check.solution.objective - l.objective) / l.objective;
    assert!(rel.abs() < 1e-6, "{rel}");
    assert!(check.solution.iterations <= 10);
}
