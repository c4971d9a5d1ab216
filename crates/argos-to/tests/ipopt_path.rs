//! argos's line search (IPOPT's watchdog, soft restoration phase, perturbation for wrong
//! inertia and its fallback to the restoration phase) against IPOPT's own log.
//!
//! The reference numbers are IPOPT 3.14's `print_level 5` output (CasADi 3.8 SX, MUMPS,
//! IPOPT's defaults, `benches/reference/two_link_vs_casadi.py`'s identical transcriptions): on
//! RK4 single shooting of setup 1 (T = 1 s, N = 40, from u = 0) iterations 1–10 are shortened
//! steps, so the watchdog starts at iteration 10 and lets the full steps of iterations 11–13
//! through (marked `w`), then returns to iteration 10 and backtracks its step (iteration 14).
use argos_to::ocp::{FinalTime, Method, Objective};
use argos_to::single_shooting::SingleShooting;
use argos_to::two_link::{SwingUp, TwoLink};
use argos_to::{IpmOptions, Status, solve};

/// IPOPT's objective at iterations 10, 11, 12 and 14 (printed to 8 digits).
const IPOPT_OBJECTIVES: [(usize, f64); 4] = [
    (10, 6.1005793e+00),
    (11, 1.1353767e+02),
    (12, 8.1351591e+01),
    (14, 6.7429641e+00),
];

fn single_shooting_log(options: &IpmOptions) -> Vec<f64> {
    let iterations = 15;
    let mut nlp = SingleShooting::new(
        TwoLink::default(),
        40,
        FinalTime::Fixed(1.0),
        Objective::Integral,
    )
    .unwrap();
    let options = IpmOptions {
        max_iter: iterations,
        ..options.clone()
    };
    let sol = solve(&mut nlp, &options).unwrap();
    assert_eq!(sol.iterations, iterations);
    // log[k - 1] is iterate k.
    sol.log.iter().map(|l| l.objective).collect()
}

#[test]
fn the_watchdog_takes_ipopts_full_steps_and_returns() {
    let f = single_shooting_log(&IpmOptions::default());
    for (k, ipopt) in IPOPT_OBJECTIVES {
        let argos = f[k - 1];
        assert!(
            (argos - ipopt).abs() <= 1e-7 * ipopt.abs(),
            "iteration {k}: argos {argos}, IPOPT {ipopt}"
        );
    }
}

#[test]
fn without_the_watchdog_the_step_stays_short() {
    let f = single_shooting_log(&IpmOptions {
        watchdog_shortened_iter_trigger: 0,
        ..Default::default()
    });
    // Iterations 1–10 are the same; iteration 11 is a backtracked step near iteration 10's
    // objective instead of IPOPT's full step to 113.5.
    assert!((f[9] - 6.1005793).abs() <= 1e-6);
    assert!((f[10] - f[9]).abs() < 2.0, "iteration 11: {}", f[10]);
}

#[test]
fn multiple_shooting_setup_1_takes_ipopts_iterations() {
    // IPOPT: 93 iterations to J = 8.416885 (T = 4.635 s); without the watchdog argos took 116.
    let r = SwingUp::setup1(Method::MultipleShooting)
        .solve(&IpmOptions::default())
        .unwrap();
    assert_eq!(r.solution.status, Status::Optimal);
    assert_eq!(r.solution.iterations, 93);
    assert!((r.solution.objective - 8.416885).abs() < 1e-6);
}

#[test]
fn multiple_shooting_case_a_takes_ipopts_iterations() {
    // IPOPT: 46 iterations to J = 5.581875 (T = 4 s), through its soft restoration phase at
    // iteration 27; argos took 62 without it (a restoration phase instead).
    let mut setup = SwingUp::setup1(Method::MultipleShooting);
    setup.final_time = FinalTime::Fixed(4.0);
    let r = setup.solve(&IpmOptions::default()).unwrap();
    assert_eq!(r.solution.status, Status::Optimal);
    assert_eq!(r.solution.iterations, 46);
    assert!((r.solution.objective - 5.581875).abs() < 1e-6);
}
