//! The interior point on the whole Hock–Schittkowski collection and the degenerate and
//! infeasible problems beside it, with default options, against each problem's reference (the
//! optimum IPOPT reaches from the same start; the published one where they agree): status
//! Optimal, objective within 1e-6 (relative to max(1, |f*|)), violation ≤ 1e-6; LocallyInfeasible
//! for the infeasible problems. (Violation: 1e-6 or IPOPT's bound relaxation where larger, see
//! [`violation_tolerance`].)
//!
//! The problems argos does not solve today are listed in [`KNOWN_FAILURES`] with what argos
//! ends with and why (docs/hock-schittkowski.md has IPOPT's figures beside them). A problem of
//! the list must still fail (else the test asks for its removal: it now solves), every other
//! problem must pass (a regression fails the test).

use argos_to::problems::{self, AdFunctions, AdNlp, Problem, Reference};
use argos_to::{IpmOptions, Solution, Status, solve};

/// The problems argos fails today, with what it ends with (IPOPT's figures: the doc).
const KNOWN_FAILURES: &[(&str, &str)] = &[
    // No KKT point at x* (the constraint's gradient vanishes there): 449 iterations creeping
    // towards (1, 0), "optimal" at f = 0.99380; IPOPT stops short too (0.99458, 55 it).
    ("hs013", "Optimal at f = 0.9938 (f* = 1)"),
    // Another local minimum, (−0.5, 1/√2) with f = 23.1447 (on x₁ ≥ −0.5 and x₁ + x₂² ≥ 0),
    // in 9 iterations; IPOPT reaches f* = 0.25 (19 it).
    ("hs016", "Optimal at f = 23.1447 (f* = 0.25)"),
    // x₂ runs off to 1.9e21 along the objective's flat direction (exp(−x₂(aᵢ − 8)) → 0);
    // Diverging after 53 iterations at f = 0.0306479. IPOPT: 0.0306476 (22 it).
    ("hs057", "Diverging, x₂ → 1e21"),
    // Short first steps from x0 = 0 on the bounds (α = 0.025, 0.006), then the path to HS98's
    // local minimum 4.0712408; IPOPT reaches 3.1358058 (23 it).
    ("hs097", "Optimal at f = 4.0712 (f* = 3.1358)"),
];

/// The violation allowed at the solution: 1e-6, or IPOPT's bound relaxation (argos's default
/// too: every bound moved out by 1e-8 max(1, |bound|)) where that is larger (HS109's x ≤ 252
/// ends 2.5e-6 past it, HS114's x₅ ≤ 2000 2e-5, as with IPOPT).
fn violation_tolerance(p: &Problem) -> f64 {
    let (n, m) = (p.n(), p.m());
    let (mut x_l, mut x_u, mut g_l, mut g_u) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    p.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
    let largest = [x_l, x_u, g_l, g_u]
        .concat()
        .into_iter()
        .filter(|b| b.is_finite())
        .fold(1.0f64, |a, b| a.max(b.abs()));
    1e-6f64.max(1.01e-8 * largest)
}

/// Whether `sol` meets `p`'s reference; the reason when not.
fn verdict(p: &Problem, sol: &Solution) -> Result<(), String> {
    match p.reference() {
        Reference::Infeasible => match sol.status {
            Status::LocallyInfeasible => Ok(()),
            ref s => Err(format!("{s:?} (expected LocallyInfeasible)")),
        },
        Reference::Optimal { optimum, .. } => {
            let err = (sol.objective - optimum).abs() / optimum.abs().max(1.0);
            if sol.status != Status::Optimal {
                Err(format!("{:?}, f = {:.10}", sol.status, sol.objective))
            } else if err > 1e-6 {
                Err(format!("f = {:.10}, f* = {optimum:.10}", sol.objective))
            } else if sol.max_violation > violation_tolerance(p) {
                Err(format!("violation {:.1e}", sol.max_violation))
            } else {
                Ok(())
            }
        }
    }
}

#[test]
fn every_problem_meets_its_reference_or_is_a_known_failure() {
    let options = IpmOptions::default();
    let mut regressions = Vec::new();
    let mut fixed = Vec::new();
    let mut solved = 0;
    let all = problems::all();
    for p in &all {
        let sol = solve(&mut AdNlp(p.clone()), &options).unwrap();
        let known = KNOWN_FAILURES.iter().find(|(name, _)| *name == p.name());
        let v = verdict(p, &sol);
        println!(
            "{:<22} {:>4} it  f = {:>20.12e}  viol {:.1e}  {}",
            p.name(),
            sol.iterations,
            sol.objective,
            sol.max_violation,
            match &v {
                Ok(()) => "ok".to_string(),
                Err(why) => format!("FAIL: {why}"),
            }
        );
        match (v, known) {
            (Ok(()), None) => solved += 1,
            (Ok(()), Some(_)) => fixed.push(format!(
                "{} now solves: remove it from KNOWN_FAILURES",
                p.name()
            )),
            (Err(why), None) => regressions.push(format!("{}: {why}", p.name())),
            (Err(_), Some(_)) => {}
        }
    }
    println!("{solved} of {} problems meet their reference", all.len());
    assert!(regressions.is_empty(), "regressions: {regressions:#?}");
    assert!(fixed.is_empty(), "{fixed:#?}");
}

#[test]
fn the_known_failures_are_problems_of_the_collections() {
    for (name, _) in KNOWN_FAILURES {
        assert!(problems::get(name).is_some(), "{name}");
    }
}

#[test]
fn the_collection_has_its_problems_under_their_names() {
    let hs = problems::hs::collection();
    assert_eq!(hs.len(), 106);
    assert_eq!(problems::degenerate::collection().len(), 7);
    let hs071 = problems::hs::get("HS071").unwrap();
    assert_eq!(hs071.name(), "hs071");
    assert_eq!(hs071.optimum(), Some(17.014017289));
    assert!(problems::hs::get("hs067").is_none());
    // The published optimum where IPOPT reaches another one from the start.
    assert_eq!(
        problems::hs::get("hs044").unwrap().reference(),
        Reference::Optimal {
            optimum: -13.0,
            published: -15.0
        }
    );
}
