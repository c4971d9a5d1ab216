//! The SQP method (`argos_to::sqp`) on the problems with known optima and on the two-link
//! swing-up, against the interior point.
#![allow(clippy::needless_range_loop)]

use argos_to::ocp::{FinalTime, Method, Objective, Transcription};
use argos_to::problems::{AdNlp, TestProblem};
use argos_to::sqp::{self, Globalisation, QpStatus, Sqp, SqpError, SqpOptions, SqpStatus};
use argos_to::two_link::{SwingUp, TwoLink};
use argos_to::{IpmOptions, Nlp, WarmStart, solve};

#[test]
fn solves_the_test_set_to_its_known_optima() {
    let mut failures = Vec::new();
    let mut solved = 0;
    for p in TestProblem::SOLVABLE {
        let s = sqp::solve(&mut AdNlp(p), &SqpOptions::default()).unwrap();
        let i = solve(&mut AdNlp(p), &IpmOptions::default()).unwrap();
        let f_star = p.optimum().unwrap();
        let ok = s.status == SqpStatus::Optimal
            && (s.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0)
            && s.max_violation <= 1e-7;
        println!(
            "{p:?}: {:?} in {} SQP iterations ({} QP iterations), f = {:.10} (f* = {f_star:.10}), violation {:.1e}; IPM {} iterations",
            s.status, s.iterations, s.qp_iterations, s.objective, s.max_violation, i.iterations
        );
        if ok {
            solved += 1;
        } else {
            failures.push(format!("{p:?}: {:?} f = {}", s.status, s.objective));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert_eq!(solved, 22);
}

#[test]
fn hs071_multipliers_match_ipopt() {
    let s = sqp::solve(&mut AdNlp(TestProblem::Hs071), &SqpOptions::default()).unwrap();
    assert_eq!(s.status, SqpStatus::Optimal);
    let x = [1.0, 4.742_999_64, 3.821_149_98, 1.379_408_29];
    let lam = [-0.552_293_66, 0.161_468_56];
    for i in 0..4 {
        assert!((s.x[i] - x[i]).abs() < 1e-6, "x[{i}] = {}", s.x[i]);
    }
    for i in 0..2 {
        assert!(
            (s.lambda[i] - lam[i]).abs() < 1e-6,
            "λ[{i}] = {}",
            s.lambda[i]
        );
    }
    assert!(
        (s.z_lower[0] - 1.087_871_21).abs() < 1e-6,
        "{:?}",
        s.z_lower
    );
    assert!(s.iterations <= 10, "{} iterations", s.iterations);
}

#[test]
fn the_l1_merit_globalisation_solves_the_test_set_too() {
    let opts = SqpOptions {
        globalisation: Globalisation::L1Merit,
        ..Default::default()
    };
    for p in [
        TestProblem::Rosenbrock,
        TestProblem::Hs006,
        TestProblem::Hs007,
        TestProblem::Hs014,
        TestProblem::Hs039,
        TestProblem::Hs043,
        TestProblem::Hs071,
        TestProblem::Hs076,
    ] {
        let s = sqp::solve(&mut AdNlp(p), &opts).unwrap();
        let f_star = p.optimum().unwrap();
        assert_eq!(s.status, SqpStatus::Optimal, "{p:?}");
        assert!(
            (s.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0),
            "{p:?}: {}",
            s.objective
        );
    }
}

#[test]
fn an_infeasible_problem_ends_with_a_status_not_a_panic() {
    let s = sqp::solve(&mut AdNlp(TestProblem::Infeasible), &SqpOptions::default()).unwrap();
    println!("{:?} after {} iterations", s.status, s.iterations);
    assert_ne!(s.status, SqpStatus::Optimal);
    assert!(s.max_violation > 0.1);
    assert!(s.x.iter().all(|v| v.is_finite()));
}

#[test]
fn bad_input_gives_typed_errors() {
    let bad_tol = SqpOptions {
        tol: f64::NAN,
        ..Default::default()
    };
    assert!(matches!(
        sqp::solve(&mut AdNlp(TestProblem::Hs071), &bad_tol),
        Err(SqpError::Options(_))
    ));
    let bad_warm = SqpOptions {
        warm_start: Some(WarmStart {
            x: vec![1.0; 3],
            lambda: vec![0.0; 2],
            z_lower: vec![0.0; 4],
            z_upper: vec![0.0; 4],
        }),
        ..Default::default()
    };
    assert!(matches!(
        sqp::solve(&mut AdNlp(TestProblem::Hs071), &bad_warm),
        Err(SqpError::WarmStart(_))
    ));
    // A solver built for one problem refuses another.
    let mut s = Sqp::new(&AdNlp(TestProblem::Hs071), SqpOptions::default()).unwrap();
    assert!(matches!(
        s.solve(&mut AdNlp(TestProblem::Hs048)),
        Err(SqpError::StructureChanged(_))
    ));
    // Feedback without preparation.
    assert!(matches!(
        s.feedback(&mut AdNlp(TestProblem::Hs071)),
        Err(SqpError::NotPrepared)
    ));
}

fn case_a(method: Method) -> argos_to::elements::ElementNlp<Transcription<TwoLink>> {
    Transcription {
        ocp: TwoLink::default(),
        method,
        segments: 40,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    }
    .nlp()
}

fn setup_nlp(s: &SwingUp) -> argos_to::elements::ElementNlp<Transcription<TwoLink>> {
    let model = match s.objective {
        Objective::Integral => TwoLink::default(),
        Objective::NodeSum => TwoLink::default().with_tracking_cost(),
    };
    Transcription {
        ocp: model,
        method: s.method,
        segments: s.segments,
        final_time: s.final_time,
        objective: s.objective,
    }
    .nlp()
}

#[test]
fn swing_up_matches_the_interior_point() {
    // Setups of Tables 3-2/3-3 (N = 40) on which both methods reach the same local optimum:
    // trapezoidal with T = 6 s fixed, multiple shooting with T free, both (3-49)/(3-50).
    for setup in [
        SwingUp::setup2(Method::Trapezoidal, false),
        SwingUp::setup2(Method::MultipleShooting, true),
    ] {
        let ip = solve(&mut setup_nlp(&setup), &IpmOptions::default()).unwrap();
        let mut nlp = setup_nlp(&setup);
        let s = sqp::solve(&mut nlp, &SqpOptions::default()).unwrap();
        let rel = (s.objective - ip.objective).abs() / ip.objective.abs();
        println!(
            "{:?} {:?}: SQP {:?} {} iterations ({} QP), J = {:.9}, {:.1} ms; IPM {} iterations, J = {:.9}, {:.1} ms; relative {rel:.1e}",
            setup.method,
            setup.final_time,
            s.status,
            s.iterations,
            s.qp_iterations,
            s.objective,
            s.solve_time * 1e3,
            ip.iterations,
            ip.objective,
            ip.solve_time * 1e3
        );
        assert_eq!(s.status, SqpStatus::Optimal);
        assert!(s.max_violation < 1e-8, "{}", s.max_violation);
        assert!(rel < 1e-6, "{rel}");
        let (_, x, _) = nlp.elements.unpack(&s.x);
        assert!((x[40][0] - std::f64::consts::PI).abs() < 1e-12);
    }
}

#[test]
fn swing_up_case_a_local_optima_of_sqp_and_the_interior_point() {
    // N = 40, T = 4 s, (3-37): from the linear initial guess SQP reaches a lower local optimum
    // than the interior point. Each solver started at the other's solution (primal and dual)
    // stays there: both are local optima of the same problem, and SQP with the interior
    // point's point reproduces its objective to 1e-6.
    for method in [Method::Trapezoidal, Method::MultipleShooting] {
        let ip = solve(&mut case_a(method), &IpmOptions::default()).unwrap();
        let s = sqp::solve(&mut case_a(method), &SqpOptions::default()).unwrap();
        println!(
            "{method:?}: SQP {:?} {} iterations ({} QP), J = {:.9}, {:.1} ms; IPM {:?} {} iterations, J = {:.9}, {:.1} ms",
            s.status,
            s.iterations,
            s.qp_iterations,
            s.objective,
            s.solve_time * 1e3,
            ip.status,
            ip.iterations,
            ip.objective,
            ip.solve_time * 1e3
        );
        assert_eq!(s.status, SqpStatus::Optimal);
        assert!(s.max_violation < 1e-8);
        assert!(s.objective < ip.objective);
        let warm = |x: &[f64], l: &[f64], zl: &[f64], zu: &[f64]| WarmStart {
            x: x.to_vec(),
            lambda: l.to_vec(),
            z_lower: zl.to_vec(),
            z_upper: zu.to_vec(),
        };
        let s_at_ip = sqp::solve(
            &mut case_a(method),
            &SqpOptions {
                warm_start: Some(warm(&ip.x, &ip.lambda, &ip.z_lower, &ip.z_upper)),
                ..Default::default()
            },
        )
        .unwrap();
        let ip_at_s = solve(
            &mut case_a(method),
            &IpmOptions {
                warm_start: Some(warm(&s.x, &s.lambda, &s.z_lower, &s.z_upper)),
                mu_init: 1e-6,
                ..Default::default()
            },
        )
        .unwrap();
        println!(
            "  SQP from the IPM's optimum: {:?} {} iterations J = {:.9}; IPM from SQP's: {:?} {} iterations J = {:.9}",
            s_at_ip.status,
            s_at_ip.iterations,
            s_at_ip.objective,
            ip_at_s.status,
            ip_at_s.iterations,
            ip_at_s.objective
        );
        assert_eq!(s_at_ip.status, SqpStatus::Optimal);
        assert!((s_at_ip.objective - ip.objective).abs() < 1e-6 * ip.objective);
        assert!((ip_at_s.objective - s.objective).abs() < 1e-6 * s.objective);
    }
}

#[test]
fn the_symbolic_factorisation_is_kept_across_solves() {
    let mut nlp = case_a(Method::Trapezoidal);
    let mut s = Sqp::new(&nlp, SqpOptions::default()).unwrap();
    let first = s.solve(&mut nlp).unwrap();
    assert_eq!(first.status, SqpStatus::Optimal);
    // Solving again from the solution: converged at once, no new symbolic factorisation.
    let again = s.solve(&mut nlp).unwrap();
    assert_eq!(again.status, SqpStatus::Optimal);
    assert!(again.iterations <= 1, "{}", again.iterations);
    let (symbolic, numeric) = s.factorisation_counts();
    assert_eq!(symbolic, 1);
    assert!(numeric > first.iterations);
    assert_eq!(QpStatus::Optimal, QpStatus::Optimal);
    let _ = nlp.num_variables();
}
