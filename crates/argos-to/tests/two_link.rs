//! Trapezoidal collocation of the two-link swing-up (thesis 3.6): exact derivatives (against
//! finite differences) and solutions.
#![allow(clippy::needless_range_loop)]

use argos_to::ocp::{FinalTime, Method, Objective, Transcription};
use argos_to::two_link::TwoLink;
use argos_to::{IpmOptions, Nlp, Status, solve};

/// The largest violation a solution may show: the interior point relaxes every bound by
/// 1e-8 × max(1, |bound|), as IPOPT does, so |u| ≤ 20 N m may end 2e-7 beyond (the
/// collocation defects themselves are below 1e-8).
const RELAXED_BOUNDS: f64 = 2.5e-7;

fn point(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

#[test]
fn derivatives_match_finite_differences() {
    for method in [
        Method::Trapezoidal,
        Method::HermiteSimpson,
        Method::MultipleShooting,
    ] {
        let free = FinalTime::Free {
            min: 1.0,
            max: 6.0,
            guess: 3.0,
        };
        check_derivatives(method, free);
        // A fixed final time: the quadratic cost's Hessian is computed once.
        check_derivatives(method, FinalTime::Fixed(2.5));
    }
}

fn check_derivatives(method: Method, final_time: FinalTime) {
    let mut nlp = Transcription {
        method,
        ocp: TwoLink::default().with_tracking_cost(),
        segments: 5,
        final_time,
        objective: Objective::Integral,
    }
    .nlp();
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let mut x = point(n, 7);
    if let FinalTime::Free { .. } = final_time {
        x[n - 1] = 2.5; // the final time
    }
    assert!(nlp.constant_hessian_mismatch(&x) < 1e-12);
    let lambda = point(m, 9);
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
    // ∇L = 0.7 ∇f + Jᵀλ by AD, differenced for the Hessian.
    let grad_l = |nlp: &mut dyn Nlp, x: &[f64]| {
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
    assert!(
        worst.iter().all(|w| *w < 1e-6),
        "{method:?}: relative errors: gradient {:.1e}, Jacobian {:.1e}, Hessian {:.1e}",
        worst[0],
        worst[1],
        worst[2]
    );
}

#[test]
fn swing_up_by_trapezoidal_collocation() {
    // The shared reference: N = 40, T = 4 s fixed, objective (3-37) (CasADi+IPOPT: 27
    // iterations).
    let tr = Transcription {
        method: Method::Trapezoidal,
        ocp: TwoLink::default(),
        segments: 40,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    };
    let mut nlp = tr.nlp();
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    println!(
        "fixed T: {:?}, {} iterations, J = {:.6}, violation {:.1e}, {:.1} ms",
        sol.status,
        sol.iterations,
        sol.objective,
        sol.max_violation,
        sol.solve_time * 1e3
    );
    assert_eq!(sol.status, Status::Optimal);
    // The collocation defects (3-9) vanish: the dynamics hold at the collocation points.
    assert!(sol.max_violation < RELAXED_BOUNDS, "{}", sol.max_violation);
    let (t, x, u) = nlp.elements.unpack(&sol.x);
    assert_eq!(t.len(), 41);
    assert!((x[40][0] - std::f64::consts::PI).abs() < 1e-12 && x[0][0] == 0.0);
    assert!(u.iter().flatten().all(|v| v.abs() <= 20.0 + 1e-8));
    // The objective is the trapezoid (3-38) of u².
    let h = 4.0 / 40.0;
    let j: f64 = (0..40)
        .map(|k| {
            0.5 * h
                * (u[k].iter().map(|v| v * v).sum::<f64>()
                    + u[k + 1].iter().map(|v| v * v).sum::<f64>())
        })
        .sum();
    assert!((j - sol.objective).abs() < 1e-9 * j.max(1.0));

    // Free final time in [1, 6] s with (3-49)/(3-50) (Setup 2).
    let mut nlp = Transcription {
        method: Method::Trapezoidal,
        ocp: TwoLink::default().with_tracking_cost(),
        segments: 30,
        final_time: FinalTime::Free {
            min: 1.0,
            max: 6.0,
            guess: 3.0,
        },
        objective: Objective::NodeSum,
    }
    .nlp();
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    let t_f = sol.x[nlp.num_variables() - 1];
    println!(
        "free T: {:?}, {} iterations, J = {:.6}, T = {t_f:.3} s, violation {:.1e}",
        sol.status, sol.iterations, sol.objective, sol.max_violation
    );
    assert_eq!(sol.status, Status::Optimal);
    assert!(sol.max_violation < RELAXED_BOUNDS);
    // (T ≤ 6 s relaxed by 6e-8, see RELAXED_BOUNDS)
    assert!((1.0 - 1e-7..=6.0 + 1e-7).contains(&t_f), "{t_f}");
}

#[test]
fn swing_up_by_hermite_simpson_collocation() {
    // The shared reference: N = 40, T = 4 s fixed, objective (3-37) (CasADi+IPOPT: 30
    // iterations).
    let mut nlp = Transcription {
        ocp: TwoLink::default(),
        method: Method::HermiteSimpson,
        segments: 40,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    }
    .nlp();
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    println!(
        "Hermite-Simpson: {:?}, {} iterations, J = {:.6}, violation {:.1e}, {:.1} ms",
        sol.status,
        sol.iterations,
        sol.objective,
        sol.max_violation,
        sol.solve_time * 1e3
    );
    assert_eq!(sol.status, Status::Optimal);
    assert!(sol.max_violation < RELAXED_BOUNDS, "{}", sol.max_violation);
    let (_, x, _) = nlp.elements.unpack(&sol.x);
    assert!((x[40][0] - std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn swing_up_by_multiple_shooting() {
    // The shared reference: N = 40, T = 4 s fixed, objective (3-37) (CasADi+IPOPT: 43
    // iterations).
    let mut nlp = Transcription {
        ocp: TwoLink::default(),
        method: Method::MultipleShooting,
        segments: 40,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    }
    .nlp();
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    println!(
        "multiple shooting: {:?}, {} iterations, J = {:.6}, violation {:.1e}, {:.1} ms",
        sol.status,
        sol.iterations,
        sol.objective,
        sol.max_violation,
        sol.solve_time * 1e3
    );
    assert_eq!(sol.status, Status::Optimal);
    assert!(sol.max_violation < RELAXED_BOUNDS, "{}", sol.max_violation);
}

#[test]
fn the_setups_of_tables_3_2_and_3_3_solve() {
    use argos_to::two_link::SwingUp;
    let methods = [
        Method::Trapezoidal,
        Method::HermiteSimpson,
        Method::MultipleShooting,
    ];
    let mut setups: Vec<(&str, SwingUp)> = Vec::new();
    for m in methods {
        setups.push(("setup 1 (3-37), T free", SwingUp::setup1(m)));
        setups.push(("setup 2 (3-49), T free", SwingUp::setup2(m, true)));
        setups.push(("setup 2 (3-49), T = 6 s", SwingUp::setup2(m, false)));
    }
    for (name, s) in setups {
        let r = s.solve(&IpmOptions::default()).unwrap();
        let sol = &r.solution;
        println!(
            "{name:24} {:?}: {:?}, {} iterations, J = {:.4}, T = {:.3} s, violation {:.1e}, {:.1} ms",
            s.method,
            sol.status,
            sol.iterations,
            sol.objective,
            r.t.last().unwrap(),
            sol.max_violation,
            sol.solve_time * 1e3
        );
        assert_eq!(sol.status, Status::Optimal, "{name} {:?}", s.method);
        assert!(sol.max_violation < RELAXED_BOUNDS);
        assert!((r.x.last().unwrap()[0] - std::f64::consts::PI).abs() < 1e-12);
    }
}

#[test]
fn table_3_1_final_time_rule() {
    // One rule for the CLI and Python (argos_to::two_link::Setup::final_time): setup 1 is posed
    // with a free final time only (3.6.1, Table 3-2), setup 2 free or fixed at 6 s (Table 3-3);
    // a given final time fixes either.
    use argos_to::two_link::{FREE_FINAL_TIME, Setup, SetupError, SwingUp};
    let (one, two) = (Setup::One, Setup::Two);
    assert_eq!(one.final_time(None, None), Ok(FREE_FINAL_TIME));
    assert_eq!(one.final_time(Some(true), None), Ok(FREE_FINAL_TIME));
    assert_eq!(
        one.final_time(Some(false), None),
        Err(SetupError::Setup1Fixed)
    );
    assert_eq!(
        one.final_time(Some(false), Some(4.0)),
        Ok(FinalTime::Fixed(4.0))
    );
    assert_eq!(
        one.final_time(Some(true), Some(4.0)),
        Ok(FinalTime::Fixed(4.0))
    );
    assert_eq!(two.final_time(None, None), Ok(FinalTime::Fixed(6.0)));
    assert_eq!(two.final_time(Some(false), None), Ok(FinalTime::Fixed(6.0)));
    assert_eq!(two.final_time(Some(true), None), Ok(FREE_FINAL_TIME));
    assert_eq!(two.final_time(None, Some(1.5)), Ok(FinalTime::Fixed(1.5)));
    for t in [0.0, -1.0, f64::INFINITY] {
        assert_eq!(two.final_time(None, Some(t)), Err(SetupError::FinalTime(t)));
    }
    assert!(matches!(
        one.final_time(None, Some(f64::NAN)),
        Err(SetupError::FinalTime(_))
    ));
    let msg = SetupError::Setup1Fixed.to_string();
    assert!(
        msg.contains("setup 1") && msg.contains("free final time only"),
        "{msg}"
    );
    assert_eq!(Setup::from_number(3), Err(SetupError::Setup(3)));
    assert_eq!(Setup::from_number(2).map(Setup::number), Ok(2));
    assert_eq!(
        FREE_FINAL_TIME,
        FinalTime::Free {
            min: 1.0,
            max: 6.0,
            guess: 4.0
        }
    );
    // SwingUp::new and the thesis's setups (setup1 / setup2, N = 40), field by field.
    let m = Method::HermiteSimpson;
    let swing = |segments, final_time, objective| SwingUp {
        method: m,
        segments,
        final_time,
        objective,
    };
    let s1 = swing(40, FREE_FINAL_TIME, Objective::Integral);
    assert_eq!(SwingUp::setup1(m), s1);
    assert_eq!(SwingUp::new(m, one, 40, None, None), Ok(s1.clone()));
    let s2_free = swing(40, FREE_FINAL_TIME, Objective::NodeSum);
    assert_eq!(SwingUp::setup2(m, true), s2_free);
    assert_eq!(SwingUp::new(m, two, 40, Some(true), None), Ok(s2_free));
    let s2_fixed = swing(40, FinalTime::Fixed(6.0), Objective::NodeSum);
    assert_eq!(SwingUp::setup2(m, false), s2_fixed);
    assert_eq!(SwingUp::new(m, two, 40, None, None), Ok(s2_fixed));
    assert_eq!(
        SwingUp::new(m, one, 10, Some(false), Some(4.0)),
        Ok(swing(10, FinalTime::Fixed(4.0), Objective::Integral))
    );
    assert_eq!(
        SwingUp::new(m, one, 40, Some(false), None),
        Err(SetupError::Setup1Fixed)
    );
    assert_eq!(
        SwingUp::new(m, one, 0, None, None),
        Err(SetupError::Segments(0))
    );
    assert_eq!(SwingUp::setup1(m).setup(), one);
    assert_eq!(
        SwingUp::setup2(m, false).model(),
        TwoLink::default().with_tracking_cost()
    );
}

#[test]
fn nmpc_swings_up_with_multiple_shooting() {
    // Setup 4 of 3.6.4 in closed loop: horizon 20, sampling 0.05 s, (3-53) with (3-55), no
    // terminal constraint, warm-started from the shifted solution. The shared CasADi reference
    // reaches the goal at t = 3.25 s with 6.1 ms per MPC step.
    let goal = TwoLink::goal();
    let run = argos_to::nmpc::run(
        |x| TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]]),
        Method::MultipleShooting,
        20,
        0.05,
        &[0.0; 4],
        &goal,
        0.05,
        6.0,
        &IpmOptions::default(),
    )
    .unwrap();
    let mut times = run.solve_times.clone();
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let mean_it = run.iterations.iter().sum::<usize>() as f64 / run.iterations.len() as f64;
    let mut tt = run.transcription_times.clone();
    tt.sort_by(f64::total_cmp);
    println!(
        "NMPC transcription: median {:.3} ms per step",
        tt[tt.len() / 2] * 1e3
    );
    println!(
        "NMPC: reached the goal at {:?} s; {} solves, median {:.2} ms, mean {:.1} iterations, {} not optimal; final x {:?}",
        run.reached_at,
        run.solve_times.len(),
        median * 1e3,
        mean_it,
        run.not_optimal,
        run.x.last().unwrap()
    );
    let reached = run.reached_at.expect("the swing-up reaches the goal");
    assert!(reached < 6.0);
    let last = run.x.last().unwrap();
    assert!(
        last.iter().zip(&goal).all(|(a, b)| (a - b).abs() < 0.05),
        "{last:?}"
    );
    assert!(run.u.iter().flatten().all(|u| u.abs() <= 20.0 + 1e-9));
}
