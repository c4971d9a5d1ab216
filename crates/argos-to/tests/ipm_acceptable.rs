//! IPOPT's "acceptable" termination, and the iteration counts that follow IPOPT's path.

use argos_to::ocp::{FinalTime, Method, Objective, Transcription};
use argos_to::problems::{AdNlp, TestProblem};
use argos_to::two_link::TwoLink;
use argos_to::{IpmOptions, Status, solve};

/// With a tolerance no iterate can meet, the solver stops after `acceptable_iter` iterates
/// below `acceptable_tol`, at the optimum of HS071 (f* = 17.0140173).
#[test]
fn an_unreachable_tolerance_ends_acceptable() {
    let options = IpmOptions {
        tol: 1e-17,
        acceptable_iter: 3,
        ..Default::default()
    };
    let sol = solve(&mut AdNlp(TestProblem::Hs071), &options).unwrap();
    assert_eq!(
        sol.status,
        Status::Acceptable,
        "{} iterations",
        sol.iterations
    );
    assert!(
        (sol.objective - 17.014017145).abs() < 1e-6,
        "{}",
        sol.objective
    );
    assert!(sol.max_violation < 1e-6);
    // Off: the iterations go on until the line search fails at an acceptable iterate, where
    // IPOPT too reports an acceptable point instead of starting its restoration phase (or
    // until the iteration limit).
    let off = solve(
        &mut AdNlp(TestProblem::Hs071),
        &IpmOptions {
            acceptable_iter: 0,
            max_iter: 60,
            ..options
        },
    )
    .unwrap();
    println!(
        "acceptable_iter 3: {} iterations; off: {:?} after {}",
        sol.iterations, off.status, off.iterations
    );
    assert!(off.iterations > sol.iterations);
    assert!(matches!(
        off.status,
        Status::Acceptable | Status::MaxIterations
    ));
    assert!((off.objective - 17.014017145).abs() < 1e-6);
}

/// The trapezoidal two-link swing-up (N = 40, T = 4 s) takes IPOPT's path: 22 iterations
/// (benches/reference/two_link_vs_casadi.py).
#[test]
fn the_trapezoidal_swing_up_takes_22_iterations() {
    let mut nlp = Transcription {
        ocp: TwoLink::default(),
        method: Method::Trapezoidal,
        segments: 40,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    }
    .nlp();
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert_eq!(sol.iterations, 22);
    assert!(
        (sol.objective - 4.51475821).abs() < 1e-7,
        "{}",
        sol.objective
    );
}
