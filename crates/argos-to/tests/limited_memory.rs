//! The interior point with a limited-memory BFGS Hessian (IPOPT's
//! `hessian_approximation=limited-memory`): Hock–Schittkowski problems and Rosenbrock reach
//! their known optima, both when the problem has no Hessian and when L-BFGS is forced.
#![allow(clippy::needless_range_loop)]

use argos_to::ipm::{DEFAULT_MEMORY, Hessian};
use argos_to::problems::{AdNlp, TestProblem};
use argos_to::{EvalError, IpmOptions, Nlp, SolveError, Status, solve};

/// A problem with its Hessian hidden: `has_hessian` is false and the Hessian callbacks are
/// the trait's defaults (which fail if called).
struct NoHessian<P>(P);

impl<P: Nlp> Nlp for NoHessian<P> {
    fn num_variables(&self) -> usize {
        self.0.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.0.num_constraints()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        self.0.bounds(x_l, x_u, g_l, g_u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.0.initial_point(x)
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.0.objective(x)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.0.gradient(x, grad)
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.0.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.0.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.0.jacobian_values(x, values)
    }
    fn has_hessian(&self) -> bool {
        false
    }
}

#[test]
fn problems_without_a_hessian_reach_their_known_optima() {
    // All 22 problems of the test set: Rosenbrock, 20 Hock–Schittkowski problems (HS071
    // among them) and a degenerate one; at most 200 iterations (the exact Hessian needs <= 27).
    let mut failures = Vec::new();
    for p in TestProblem::SOLVABLE {
        let exact = solve(&mut AdNlp(p), &IpmOptions::default()).unwrap();
        let sol = solve(&mut NoHessian(AdNlp(p)), &IpmOptions::default()).unwrap();
        let f_star = p.optimum().unwrap();
        let ok = sol.status == Status::Optimal
            && (sol.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0)
            // (the bounds are relaxed by 1e-8 × max(1, |bound|), as IPOPT's)
            && sol.max_violation <= 1e-6
            && sol.iterations <= 200;
        println!(
            "{p:?}: L-BFGS {:?} in {} iterations (exact Hessian: {}), f = {:.10} (f* = {f_star:.10}), violation {:.1e}",
            sol.status, sol.iterations, exact.iterations, sol.objective, sol.max_violation
        );
        if !ok {
            failures.push(format!(
                "{p:?}: {:?} in {} iterations, f = {}",
                sol.status, sol.iterations, sol.objective
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn forced_limited_memory_matches_the_exact_solution_of_hs071() {
    let exact = solve(&mut AdNlp(TestProblem::Hs071), &IpmOptions::default()).unwrap();
    for memory in [1, 3, DEFAULT_MEMORY, 20] {
        let opts = IpmOptions {
            hessian: Hessian::LimitedMemory { memory },
            ..IpmOptions::default()
        };
        let sol = solve(&mut AdNlp(TestProblem::Hs071), &opts).unwrap();
        println!(
            "HS071, memory {memory}: {:?} in {} iterations (exact {}), f = {:.10}",
            sol.status, sol.iterations, exact.iterations, sol.objective
        );
        assert_eq!(sol.status, Status::Optimal);
        for i in 0..4 {
            assert!(
                (sol.x[i] - exact.x[i]).abs() < 1e-6,
                "x[{i}] = {}",
                sol.x[i]
            );
        }
        for i in 0..2 {
            assert!(
                (sol.lambda[i] - exact.lambda[i]).abs() < 1e-5,
                "λ[{i}] = {} vs {}",
                sol.lambda[i],
                exact.lambda[i]
            );
        }
    }
}

#[test]
fn a_memory_of_zero_is_an_error() {
    let opts = IpmOptions {
        hessian: Hessian::LimitedMemory { memory: 0 },
        ..IpmOptions::default()
    };
    assert!(matches!(
        solve(&mut AdNlp(TestProblem::Hs071), &opts),
        Err(SolveError::Options(_))
    ));
}

#[test]
fn an_infeasible_problem_without_a_hessian_is_reported() {
    let sol = solve(
        &mut NoHessian(AdNlp(TestProblem::Infeasible)),
        &IpmOptions::default(),
    )
    .unwrap();
    assert!(
        matches!(sol.status, Status::LocallyInfeasible),
        "{:?}",
        sol.status
    );
}
