//! NMPC of the two-link swing-up (Setup 4 of thesis 3.6.4: multiple shooting, horizon 20,
//! sampling 0.05 s, (3-53) with the weights (3-55), no terminal constraint) in closed loop with
//! each solver: the full interior-point solve, the full SQP solve and the real-time iteration.
//! The tests assert closed-loop behaviour, never timings (those are in `benches/nmpc.rs`).

use argos_to::nmpc::{Nmpc, NmpcError, NmpcOptions, NmpcRun, NmpcSolver, median_p99, run_with};
use argos_to::ocp::Method;
use argos_to::sqp::HessianApproximation;
use argos_to::two_link::TwoLink;

fn swing_up(method: Method, options: &NmpcOptions) -> NmpcRun {
    run_with(
        |x| TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]]),
        method,
        20,
        0.05,
        &[0.0; 4],
        &TwoLink::goal(),
        0.05,
        6.0,
        options,
    )
    .unwrap()
}

fn report(name: &str, run: &NmpcRun) {
    let (m, p) = median_p99(&run.solve_times);
    let (fm, fp) = median_p99(&run.feedback_times);
    let qp: usize = run.qp_iterations[1..].iter().sum();
    println!(
        "{name}: goal at {:?} s; step median {:.3} ms, p99 {:.3} ms, first {:.3} ms; feedback median {:.3} ms, p99 {:.3} ms; {:.1} QP iterations per later step; {} not optimal",
        run.reached_at,
        m * 1e3,
        p * 1e3,
        run.solve_times[0] * 1e3,
        fm * 1e3,
        fp * 1e3,
        qp as f64 / (run.qp_iterations.len() - 1) as f64,
        run.not_optimal
    );
}

fn assert_swings_up(run: &NmpcRun, by: f64) {
    let goal = TwoLink::goal();
    assert_eq!(run.not_optimal, 0, "every step's solve or QP succeeds");
    let reached = run.reached_at.expect("the swing-up reaches the goal");
    assert!(reached <= by, "goal reached at {reached} s");
    // It stays there: the last second within the tolerance.
    for x in &run.x[run.x.len() - 20..] {
        assert!(
            x.iter().zip(&goal).all(|(a, b)| (a - b).abs() < 0.05),
            "{x:?}"
        );
    }
    assert!(run.u.iter().flatten().all(|u| u.abs() <= 20.0 + 1e-9));
    assert_eq!(run.u.len(), 120);
}

#[test]
fn real_time_iteration_swings_up() {
    let run = swing_up(
        Method::MultipleShooting,
        &NmpcOptions::with_solver(NmpcSolver::Rti),
    );
    report("RTI (exact Hessian)", &run);
    assert_swings_up(&run, 2.0);
    // One QP per step after the first (converged) one.
    assert!(run.iterations[1..].iter().all(|&i| i == 1));
    assert!(
        run.qp_iterations[1..]
            .iter()
            .all(|&i| (1..=30).contains(&i))
    );
}

#[test]
fn real_time_iteration_with_the_objective_hessian_swings_up() {
    let mut options = NmpcOptions::with_solver(NmpcSolver::Rti);
    options.sqp.hessian = HessianApproximation::ObjectiveOnly;
    let run = swing_up(Method::MultipleShooting, &options);
    report("RTI (objective-only Hessian)", &run);
    assert_swings_up(&run, 2.0);
}

#[test]
fn real_time_iteration_from_the_initial_guess_swings_up() {
    // No converged first solve: every step, the first included, is one QP. The first QPs
    // start from the linear initial guess (hanging at rest), so the swing-up takes longer.
    let options = NmpcOptions {
        rti_converge_first: false,
        ..NmpcOptions::with_solver(NmpcSolver::Rti)
    };
    let run = swing_up(Method::MultipleShooting, &options);
    report("RTI from the initial guess", &run);
    assert!(run.iterations.iter().all(|&i| i == 1));
    assert_swings_up(&run, 4.0);
}

#[test]
fn full_sqp_and_interior_point_swing_up_alike() {
    let sqp = swing_up(
        Method::MultipleShooting,
        &NmpcOptions::with_solver(NmpcSolver::Sqp),
    );
    let ipm = swing_up(
        Method::MultipleShooting,
        &NmpcOptions::with_solver(NmpcSolver::Ipm),
    );
    report("SQP to convergence", &sqp);
    report("IPM to convergence", &ipm);
    assert_swings_up(&sqp, 2.0);
    assert_swings_up(&ipm, 2.0);
    // Both solve every step to 1e-8: the same closed loop.
    assert_eq!(sqp.reached_at, ipm.reached_at);
    for (a, b) in sqp.u.iter().zip(&ipm.u) {
        for i in 0..2 {
            assert!((a[i] - b[i]).abs() < 1e-5, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn everything_symbolic_is_built_once() {
    let mut nmpc = Nmpc::new(
        TwoLink::default().for_nmpc([0.0; 4]),
        Method::MultipleShooting,
        20,
        0.05,
        &NmpcOptions::with_solver(NmpcSolver::Rti),
    )
    .unwrap();
    let mut x = vec![0.0; 4];
    for _ in 0..40 {
        let step = nmpc
            .step(TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]]))
            .unwrap();
        assert!(step.solved);
        x = argos_to::ocp::rk4_step(&nmpc.nlp().elements.ocp, &x, &step.u, 0.05);
    }
    let (symbolic, numeric) = nmpc.factorisation_counts().unwrap();
    assert_eq!(symbolic, 1);
    assert!(numeric > 40);
    // The plan starts at the measured state (the fixed first node).
    let plan = nmpc.plan();
    let last = nmpc.nlp().elements.ocp.x0;
    assert!(plan[..4].iter().zip(&last).all(|(a, b)| a == b));
}

#[test]
fn bad_input_gives_typed_errors() {
    let ocp = || TwoLink::default().for_nmpc([0.0; 4]);
    let opts = NmpcOptions::with_solver(NmpcSolver::Rti);
    assert!(matches!(
        Nmpc::new(ocp(), Method::MultipleShooting, 0, 0.05, &opts),
        Err(NmpcError::Input(_))
    ));
    assert!(matches!(
        Nmpc::new(ocp(), Method::MultipleShooting, 20, -0.05, &opts),
        Err(NmpcError::Input(_))
    ));
    let mut nmpc = Nmpc::new(ocp(), Method::MultipleShooting, 20, 0.05, &opts).unwrap();
    assert!(matches!(
        nmpc.step(TwoLink::default().for_nmpc([f64::NAN, 0.0, 0.0, 0.0])),
        Err(NmpcError::Input(_))
    ));
    let r = run_with(
        |x| TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]]),
        Method::MultipleShooting,
        20,
        0.05,
        &[0.0; 4],
        &[0.0; 3],
        0.05,
        1.0,
        &opts,
    );
    assert!(matches!(r, Err(NmpcError::Input(_))));
}
