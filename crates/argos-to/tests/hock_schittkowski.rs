//! The interior point on problems with known optima.
#![allow(clippy::needless_range_loop)]

use argos_to::problems::{AdNlp, TestProblem};
use argos_to::{Barrier, IpmOptions, Status, solve};

#[test]
fn solves_the_test_set_to_its_known_optima() {
    test_set(&IpmOptions::default());
}

#[test]
fn the_adaptive_barrier_solves_the_test_set_too() {
    // IPOPT's `mu_strategy adaptive` (probing oracle, KKT-error globalisation): the same optima,
    // and the infeasible problem still ends locally infeasible.
    let options = IpmOptions {
        barrier: Barrier::Adaptive,
        ..Default::default()
    };
    let iterations = test_set(&options);
    let monotone = test_set(&IpmOptions::default());
    println!("iterations over the set: adaptive {iterations}, monotone {monotone}");
    let sol = solve(&mut AdNlp(TestProblem::Infeasible), &options).unwrap();
    assert_eq!(sol.status, Status::LocallyInfeasible);
}

/// Solves every problem of the set with `options`, asserts the known optima; the total
/// number of iterations.
fn test_set(options: &IpmOptions) -> usize {
    let mut failures = Vec::new();
    let mut iterations = 0;
    for p in TestProblem::SOLVABLE {
        let sol = solve(&mut AdNlp(p), options).unwrap();
        iterations += sol.iterations;
        let f_star = p.optimum().unwrap();
        let ok = sol.status == Status::Optimal
            && (sol.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0)
            // IPOPT's bound relaxation (1e-8 × max(1, |bound|)): HS071's active g ≥ 25 ends
            // 2.5e-7 below 25, as in IPOPT.
            && sol.max_violation <= 1e-6;
        println!(
            "{p:?}: {:?} in {} iterations, f = {:.10} (f* = {f_star:.10}), violation {:.1e}",
            sol.status, sol.iterations, sol.objective, sol.max_violation
        );
        if !ok {
            failures.push(format!("{p:?}: {:?} f = {}", sol.status, sol.objective));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    iterations
}

#[test]
fn an_infeasible_problem_is_reported_not_crashed() {
    let sol = solve(&mut AdNlp(TestProblem::Infeasible), &IpmOptions::default()).unwrap();
    println!("{:?} after {} iterations", sol.status, sol.iterations);
    assert!(
        matches!(sol.status, Status::LocallyInfeasible),
        "{:?}",
        sol.status
    );
}

#[test]
fn hs071_matches_ipopt_point_and_multipliers() {
    // IPOPT's documented HS071 solution (its examples): x*, g multipliers, lower-bound
    // multipliers, with the same sign convention (Lagrangian f + λᵀg).
    let sol = solve(&mut AdNlp(TestProblem::Hs071), &IpmOptions::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    // IPOPT's printed objective, 1.7014017140224134e+01: below f* = 17.0140172890 because
    // both relax the bounds by 1e-8 (the active g ≥ 25 and x₀ ≥ 1).
    assert!(
        (sol.objective - 17.014_017_140_224_134).abs() < 1e-8,
        "f = {:.15}",
        sol.objective
    );
    let unrelaxed = solve(
        &mut AdNlp(TestProblem::Hs071),
        &IpmOptions {
            bound_relax_factor: 0.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((unrelaxed.objective - 17.014_017_289).abs() < 1e-8);
    assert!(
        unrelaxed.max_violation < 1e-8,
        "{}",
        unrelaxed.max_violation
    );
    let x = [1.0, 4.742_999_64, 3.821_149_98, 1.379_408_29];
    let lam = [-0.552_293_66, 0.161_468_56];
    for i in 0..4 {
        assert!((sol.x[i] - x[i]).abs() < 1e-6, "x[{i}] = {}", sol.x[i]);
    }
    for i in 0..2 {
        assert!(
            (sol.lambda[i] - lam[i]).abs() < 1e-6,
            "λ[{i}] = {}",
            sol.lambda[i]
        );
    }
    assert!(
        (sol.z_lower[0] - 1.087_871_21).abs() < 1e-6,
        "{:?}",
        sol.z_lower
    );
    assert!(sol.z_lower[1..].iter().all(|v| v.abs() < 1e-6));
    assert!(
        sol.iterations <= 12,
        "{} iterations (IPOPT: 8)",
        sol.iterations
    );
}

/// A problem with configurable defects for the error paths.
struct Broken {
    kind: u8,
}

impl argos_to::Nlp for Broken {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.fill(-10.0);
        x_u.fill(10.0);
        if self.kind == 0 {
            x_l[1] = 3.0;
            x_u[1] = 2.0;
        }
        g_l[0] = 0.0;
        g_u[0] = 0.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.fill(1.0);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, argos_to::EvalError> {
        if self.kind == 2 {
            return Ok(f64::NAN);
        }
        if self.kind == 3 {
            return Err(argos_to::EvalError("the user's objective raised".into()));
        }
        Ok(x[0] * x[0] + x[1] * x[1])
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), argos_to::EvalError> {
        g[0] = 2.0 * x[0];
        g[1] = 2.0 * x[1];
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), argos_to::EvalError> {
        g[0] = x[0] + x[1] - 1.0;
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        if self.kind == 1 {
            vec![(0, 0), (0, 5)]
        } else {
            vec![(0, 0), (0, 1)]
        }
    }
    fn jacobian_values(&mut self, _: &[f64], v: &mut [f64]) -> Result<(), argos_to::EvalError> {
        v.fill(1.0);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        if self.kind == 4 {
            vec![(0, 1)]
        } else {
            vec![(0, 0), (1, 1)]
        }
    }
    fn hessian_values(
        &mut self,
        _: &[f64],
        s: f64,
        _: &[f64],
        v: &mut [f64],
    ) -> Result<(), argos_to::EvalError> {
        let _ = s;
        v.fill(2.0);
        Ok(())
    }
}

#[test]
fn bad_problems_are_typed_errors() {
    use argos_to::{ProblemError, SolveError};
    let o = IpmOptions::default();
    assert!(matches!(
        solve(&mut Broken { kind: 0 }, &o),
        Err(SolveError::Problem(ProblemError::Bounds(_)))
    ));
    assert!(matches!(
        solve(&mut Broken { kind: 1 }, &o),
        Err(SolveError::Problem(ProblemError::Structure(_)))
    ));
    assert!(matches!(
        solve(&mut Broken { kind: 4 }, &o),
        Err(SolveError::Problem(ProblemError::Structure(_)))
    ));
    let e = solve(&mut Broken { kind: 2 }, &o).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
    let e = solve(&mut Broken { kind: 3 }, &o).unwrap_err();
    assert!(e.to_string().contains("the user's objective raised"), "{e}");
    // The well-posed variant: min x² + y² on x + y = 1 → (½, ½).
    let sol = solve(&mut Broken { kind: 9 }, &o).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert!((sol.x[0] - 0.5).abs() < 1e-8 && (sol.x[1] - 0.5).abs() < 1e-8);
}

/// The KKT refinement tolerance: a looser one still solves the test set to its optima (the
/// first solve of each step is accurate enough or refined until it is); zero, negative or
/// non-finite ones are an options error, not a solve that refines forever.
#[test]
fn the_refinement_tolerance_is_an_option() {
    let loose = IpmOptions {
        refinement_tol: Some(1e-10),
        ..IpmOptions::default()
    };
    test_set(&loose);
    for bad in [0.0, -1e-10, f64::NAN, f64::INFINITY] {
        let opts = IpmOptions {
            refinement_tol: Some(bad),
            ..IpmOptions::default()
        };
        match solve(&mut AdNlp(TestProblem::Hs071), &opts) {
            Err(argos_to::SolveError::Options(msg)) => {
                assert!(msg.contains("refinement_tol"), "{msg}")
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
}
