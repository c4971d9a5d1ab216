//! The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F): Table 4-7, the
//! orientation of Fig. 4-36, the constraints of the plan, exact derivatives, a step terrain,
//! and the errors.
#![allow(clippy::needless_range_loop)]

use argos_to::elements::ElementNlp;
use argos_to::trot::{
    ContactSchedule, LEGS, Phase, PhaseDurationBounds, SwingShaping, Terrain, TrotError, TrotSetup,
};
use argos_to::{Barrier, BoundMultInit, IpmOptions, Nlp, Status};

fn phases(legs: &[(bool, usize)]) -> Vec<Phase> {
    legs.iter()
        .map(|&(contact, segments)| Phase { contact, segments })
        .collect()
}

#[test]
fn the_trot_schedule_is_appendix_f() {
    let s = ContactSchedule::trot(4, 0.3, 2, 1);
    assert_eq!(s.segments(), 24);
    assert!((s.duration() - 7.2).abs() < 1e-12);
    // FL and RR (C0 = 0): stance 1, then swing 2 / stance 4, ending with stance 3.
    let first = phases(&[
        (true, 1),
        (false, 2),
        (true, 4),
        (false, 2),
        (true, 4),
        (false, 2),
        (true, 4),
        (false, 2),
        (true, 3),
    ]);
    // FR and RL (C0 = 1): stance 4, swing 2, …, ending in swing at the final point.
    let second = phases(&[
        (true, 4),
        (false, 2),
        (true, 4),
        (false, 2),
        (true, 4),
        (false, 2),
        (true, 4),
        (false, 2),
    ]);
    assert_eq!(s.legs[0], first);
    assert_eq!(s.legs[3], first);
    assert_eq!(s.legs[1], second);
    assert_eq!(s.legs[2], second);
    s.validate().unwrap();
}

/// Table 4-7: 0.19 / 0.39 / 0.57 m/s planned for 0.2 / 0.4 / 0.6 m/s; Fig. 4-36: roll and yaw
/// of order 1e-6 … 1e-7, pitch of order 1e-3; every constraint holds.
#[test]
fn table_4_7_is_reproduced() {
    for (target, thesis) in [(0.2, 0.19), (0.4, 0.39), (0.6, 0.57)] {
        let setup = TrotSetup::appendix_f(target);
        let sol = setup.solve(&IpmOptions::default()).unwrap();
        assert_eq!(sol.status, Status::Optimal);
        assert!(
            (sol.mean_vx - thesis).abs() < 0.02,
            "target {target}: planned {} vs thesis {thesis}",
            sol.mean_vx
        );
        assert!(sol.max_violation < 1e-6, "violation {}", sol.max_violation);
        for (group, v) in &sol.violations {
            assert!(*v < 1e-6, "{group}: {v}");
        }
        let max_abs = |i: usize| {
            sol.plan
                .states
                .iter()
                .map(|x| x[i].abs())
                .fold(0.0, f64::max)
        };
        assert!(max_abs(6) < 1e-3 && max_abs(8) < 1e-3, "roll/yaw");
        assert!(max_abs(7) < 5e-3, "pitch {}", max_abs(7));
        // The plan's own physics: no slip, forces inside the pyramid and zero in swing, the
        // robot stops at the end.
        let plan = &sol.plan;
        let end = plan.states.last().unwrap();
        assert!(end[3] <= 1e-8);
        for (p, (feet, forces)) in plan.feet.iter().zip(&plan.forces).enumerate() {
            let t = p as f64 * 0.15;
            for leg in 0..LEGS {
                let f = forces[leg];
                assert!(f[2] >= -1e-8 && f[2] <= 3.0 * 52.96 * 9.81 + 1e-6);
                assert!(f[0].abs() <= 0.8 * f[2] + 1e-6 && f[1].abs() <= 0.8 * f[2] + 1e-6);
                if !setup.schedule.in_contact(leg, t) {
                    assert_eq!(f, [0.0; 3]);
                    assert!(feet[leg][2] >= -1e-8);
                } else {
                    assert!(feet[leg][2].abs() < 1e-12, "stance foot on the ground");
                }
            }
        }
    }
}

/// IPOPT's adaptive barrier strategy (probing oracle, KKT-error globalisation) ends at the
/// monotone strategy's optimum of the 0.4 m/s trot, in fewer iterations (measured: 19 against
/// 25).
#[test]
fn the_adaptive_barrier_reaches_the_same_plan() {
    let setup = TrotSetup::appendix_f(0.4);
    let monotone = setup.solve(&IpmOptions::default()).unwrap();
    let adaptive = setup
        .solve(&IpmOptions {
            barrier: Barrier::Adaptive,
            ..Default::default()
        })
        .unwrap();
    assert_eq!(adaptive.status, Status::Optimal);
    let rel = (adaptive.objective - monotone.objective).abs() / monotone.objective;
    assert!(
        rel < 1e-9,
        "J {} vs {}",
        adaptive.objective,
        monotone.objective
    );
    assert!(adaptive.max_violation < 1e-6);
    assert!((adaptive.mean_vx - monotone.mean_vx).abs() < 1e-6);
    assert!(
        adaptive.iterations + 3 <= monotone.iterations,
        "adaptive {} iterations, monotone {}",
        adaptive.iterations,
        monotone.iterations
    );
    println!(
        "iterations: adaptive {}, monotone {}",
        adaptive.iterations, monotone.iterations
    );
}

/// IPOPT's mu-based bound multipliers (μ_init over each gap) start the 0.4 m/s trot with every
/// complementarity at μ_init instead of an average near 140 (force bounds up to 3 m g away
/// with multipliers 1), and reach the same optimum in fewer iterations: measured 19 against 25,
/// IPOPT's counts with the same option on the same NLP (benches/reference/trot_vs_casadi.py
/// --bound-mult-init mu-based).
#[test]
fn mu_based_bound_multipliers_reach_the_same_plan_sooner() {
    let setup = TrotSetup::appendix_f(0.4);
    let constant = setup.solve(&IpmOptions::default()).unwrap();
    let mu_based = setup
        .solve(&IpmOptions {
            bound_mult_init: BoundMultInit::MuBased,
            ..Default::default()
        })
        .unwrap();
    assert_eq!(mu_based.status, Status::Optimal);
    let rel = (mu_based.objective - constant.objective).abs() / constant.objective;
    assert!(
        rel < 1e-9,
        "J {} vs {}",
        mu_based.objective,
        constant.objective
    );
    assert!(mu_based.max_violation < 1e-6);
    assert!(
        mu_based.iterations + 4 <= constant.iterations,
        "mu-based {} iterations, constant {}",
        mu_based.iterations,
        constant.iterations
    );
}

/// A KKT refinement tolerance of 1e-10 of the right-hand side (skipping the refinement step
/// where the first solve is that accurate) takes the path of the default 1e-14 on Appendix
/// F's 0.4 m/s trot: the same iterations and optimum.
#[test]
fn a_looser_refinement_tolerance_keeps_the_trots_path() {
    let setup = TrotSetup::appendix_f(0.4);
    let trot = setup
        .solve(&IpmOptions {
            refinement_tol: Some(1e-10),
            ..Default::default()
        })
        .unwrap();
    let tight = setup.solve(&IpmOptions::default()).unwrap();
    assert_eq!(trot.status, Status::Optimal);
    assert_eq!(trot.iterations, tight.iterations);
    let rel = (trot.objective - tight.objective).abs() / tight.objective;
    assert!(rel < 1e-12, "J {} vs {}", trot.objective, tight.objective);
    assert!(trot.max_violation < 1e-7);
}

/// The collocation defects vanish, and the plan's interpolants pass through the points: the
/// state interpolant (4-72) through the nodes with the midpoint condition (4-59), the forces
/// (4-70) and the feet (4-82) through their points.
#[test]
fn the_plan_interpolates_the_solution() {
    let sol = TrotSetup::appendix_f(0.4)
        .solve(&IpmOptions::default())
        .unwrap();
    let plan = &sol.plan;
    let h = 0.3;
    for p in 0..plan.states.len() {
        let t = p as f64 * h / 2.0;
        let x = plan.state(t);
        for i in 0..12 {
            // Midpoints: the Hermite cubic at h/2 is (4-59), which the solution satisfies.
            assert!(
                (x[i] - plan.states[p][i]).abs() < 1e-7,
                "state {i} at point {p}: {} vs {}",
                x[i],
                plan.states[p][i]
            );
        }
        for leg in 0..LEGS {
            let f = plan.force(leg, t);
            let q = plan.foot(leg, t);
            for i in 0..3 {
                assert!((f[i] - plan.forces[p][leg][i]).abs() < 1e-9);
                assert!((q[i] - plan.feet[p][leg][i]).abs() < 1e-9);
            }
        }
    }
    // Simpson's rule on the interpolant's derivative: x_{k+1} − x_k = h/6 (F_k + 4 F_m + F_{k+1}).
    for k in 0..24 {
        let (a, m, b) = (
            &plan.derivatives[2 * k],
            &plan.derivatives[2 * k + 1],
            &plan.derivatives[2 * k + 2],
        );
        for i in 0..12 {
            let d = plan.states[2 * k + 2][i]
                - plan.states[2 * k][i]
                - h / 6.0 * (a[i] + 4.0 * m[i] + b[i]);
            assert!(d.abs() < 1e-7, "defect {d} at segment {k}, state {i}");
        }
    }
}

/// Also checks the objective gradient against central differences, every variable.
fn check_derivatives(setup: &TrotSetup) {
    let problem = setup.problem().unwrap();
    let mut nlp = ElementNlp::new(problem);
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let mut x = vec![0.0; n];
    nlp.initial_point(&mut x);
    // A point off the guess: small angles and rates, perturbed feet and forces.
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.01 * ((i as f64 * 0.37).sin());
    }
    // The terms that claim a constant Hessian have the same one here as at the start.
    let mismatch = nlp.constant_hessian_mismatch(&x);
    assert!(mismatch < 1e-9, "constant Hessians differ by {mismatch:e}");
    // The analytic Euler-rate derivatives (fixed durations: every Euler-rate element, three per
    // segment) equal AD's, at a point with large angles and any multipliers.
    let far: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.4 * (i as f64 * 0.61).sin())
        .collect();
    let lambda: Vec<f64> = (0..m).map(|r| 3.0 * (r as f64 * 0.73).cos()).collect();
    let (worst, checked) = nlp.analytic_derivative_mismatch(&far, &lambda);
    assert!(
        worst < 1e-13,
        "analytic derivatives differ from AD by {worst:e}"
    );
    let expected = if setup.phase_durations.is_some() {
        0
    } else {
        3 * setup.schedule.segments()
    };
    assert_eq!(checked, expected, "elements with analytic derivatives");
    let js = nlp.jacobian_structure();
    let mut jv = vec![0.0; js.len()];
    nlp.jacobian_values(&x, &mut jv).unwrap();
    let mut dense = vec![vec![0.0; n]; m];
    for (k, &(r, c)) in js.iter().enumerate() {
        dense[r][c] += jv[k];
    }
    let eps = 1e-6;
    let mut grad = vec![0.0; n];
    nlp.gradient(&x, &mut grad).unwrap();
    for j in 0..n {
        let mut xp = x.clone();
        xp[j] += eps;
        let mut xm = x.clone();
        xm[j] -= eps;
        let fd = (nlp.objective(&xp).unwrap() - nlp.objective(&xm).unwrap()) / (2.0 * eps);
        assert!(
            (fd - grad[j]).abs() <= 1e-6 * (1.0 + fd.abs()),
            "∂f/∂x{j}: AD {} FD {fd}",
            grad[j]
        );
    }
    // Every 7th variable, and the last 20 (the phase boundary times when they are free).
    let columns: Vec<usize> = (0..n).step_by(7).chain(n.saturating_sub(20)..n).collect();
    let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
    for &j in &columns {
        let mut xp = x.clone();
        xp[j] += eps;
        let mut xm = x.clone();
        xm[j] -= eps;
        nlp.constraints(&xp, &mut gp).unwrap();
        nlp.constraints(&xm, &mut gm).unwrap();
        for r in 0..m {
            let fd = (gp[r] - gm[r]) / (2.0 * eps);
            assert!(
                (fd - dense[r][j]).abs() <= 1e-6 * (1.0 + fd.abs()),
                "∂g{r}/∂x{j}: AD {} FD {fd}",
                dense[r][j]
            );
        }
    }
    // Hessian of the Lagrangian with random multipliers against differences of ∇L.
    let lambda: Vec<f64> = (0..m).map(|i| (i as f64 * 0.71).cos()).collect();
    let hs = nlp.hessian_structure();
    let mut hv = vec![0.0; hs.len()];
    nlp.hessian_values(&x, 0.5, &lambda, &mut hv).unwrap();
    let mut hd = vec![vec![0.0; n]; n];
    for (k, &(r, c)) in hs.iter().enumerate() {
        hd[r][c] += hv[k];
        if r != c {
            hd[c][r] += hv[k];
        }
    }
    let grad_l = |nlp: &mut ElementNlp<_>, x: &[f64]| {
        let mut g = vec![0.0; n];
        nlp.gradient(x, &mut g).unwrap();
        g.iter_mut().for_each(|v| *v *= 0.5);
        let mut jv = vec![0.0; js.len()];
        nlp.jacobian_values(x, &mut jv).unwrap();
        for (k, &(r, c)) in js.iter().enumerate() {
            g[c] += lambda[r] * jv[k];
        }
        g
    };
    for &j in columns.iter().step_by(2) {
        let mut xp = x.clone();
        xp[j] += eps;
        let mut xm = x.clone();
        xm[j] -= eps;
        let (a, b) = (grad_l(&mut nlp, &xp), grad_l(&mut nlp, &xm));
        for i in 0..n {
            let fd = (a[i] - b[i]) / (2.0 * eps);
            assert!(
                (fd - hd[i][j]).abs() <= 1e-5 * (1.0 + fd.abs()),
                "∂²L/∂x{i}∂x{j}: AD {} FD {fd}",
                hd[i][j]
            );
        }
    }
}

/// Exact derivatives of every term (rotated foot box, force continuity, step terrain)
/// against central differences.
#[test]
fn derivatives_match_finite_differences() {
    let mut setup = TrotSetup::appendix_f(0.4);
    setup.schedule = ContactSchedule::trot(1, 0.3, 2, 1);
    check_derivatives(&setup);
    setup.rotate_foot_box = true;
    setup.force_continuity = true;
    setup.terrain = Terrain::Step {
        x: 0.3,
        height: 0.05,
        width: 0.02,
    };
    check_derivatives(&setup);
}

/// A 5 cm step up: the stance feet stand on the height field, the swing feet clear it.
#[test]
fn a_step_terrain_is_walked_onto() {
    let mut setup = TrotSetup::appendix_f(0.4);
    let terrain = Terrain::Step {
        x: 1.2,
        height: 0.05,
        width: 0.01,
    };
    setup.terrain = terrain;
    setup.rotate_foot_box = true;
    let sol = setup.solve(&IpmOptions::default()).unwrap();
    assert!(sol.max_violation < 1e-6);
    let plan = &sol.plan;
    let mut on_top = 0;
    for (p, feet) in plan.feet.iter().enumerate() {
        for (leg, foot) in feet.iter().enumerate() {
            let ground = terrain.height(foot[0], foot[1]);
            if setup.schedule.in_contact(leg, p as f64 * 0.15) {
                assert!((foot[2] - ground).abs() < 1e-9);
                if ground > 0.049 {
                    on_top += 1;
                }
            } else {
                assert!(foot[2] >= ground - 1e-7, "swing foot below the terrain");
            }
        }
    }
    assert!(on_top > 0, "no stance point on top of the step");
    // The CoM climbs with the feet (its height above the ground under it stays in the band of
    // ±5 cm around 0.9231 m, which on top of the step means at least 0.9231 m absolute), and all
    // feet end on top.
    let end = plan.states.last().unwrap();
    let z_end = end[2] - terrain.height(end[0], end[1]);
    assert!((z_end - 0.9231).abs() <= 0.05 + 1e-7, "end height {z_end}");
    assert!(end[2] > 0.9231, "end height {}", end[2]);
    for foot in plan.feet.last().unwrap() {
        assert!(
            terrain.height(foot[0], foot[1]) > 0.049,
            "a foot ends below the step"
        );
    }
}

/// A target too far for the horizon: the CoM must end 10 m ahead after one 1.8 s gait cycle,
/// while the foot box lets the trunk move at most about 0.8 m over a stance. The solver reports
/// the problem as infeasible, and which constraint groups are violated.
#[test]
fn an_unreachable_target_is_reported_as_infeasible() {
    let mut setup = TrotSetup::appendix_f(0.4);
    setup.schedule = ContactSchedule::trot(1, 0.3, 2, 1);
    setup.final_x_min = Some(10.0);
    let err = setup
        .solve(&IpmOptions {
            max_iter: 500,
            ..Default::default()
        })
        .unwrap_err();
    match err {
        TrotError::NotConverged {
            status, violated, ..
        } => {
            assert!(
                matches!(
                    status,
                    Status::LocallyInfeasible | Status::RestorationFailed
                ),
                "{status:?}"
            );
            assert!(!violated.starts_with("none"), "{violated}");
            eprintln!("{status:?}: {violated}");
        }
        other => panic!("expected NotConverged, got {other}"),
    }
}

#[test]
fn bad_setups_are_typed_errors() {
    let mut s = TrotSetup::appendix_f(0.4);
    s.vx = f64::NAN;
    assert!(matches!(
        s.solve(&IpmOptions::default()),
        Err(TrotError::InvalidSetup(_))
    ));
    let mut s = TrotSetup::appendix_f(0.4);
    s.schedule.h = 0.0;
    assert!(matches!(s.problem(), Err(TrotError::InvalidSetup(_))));
    let mut s = TrotSetup::appendix_f(0.4);
    s.schedule.legs[2].pop();
    let e = s.problem().err().unwrap().to_string();
    assert!(e.contains("leg RL spans"), "{e}");
    let mut s = TrotSetup::appendix_f(0.4);
    s.box_lower[0][0] = 1.0;
    assert!(matches!(s.problem(), Err(TrotError::InvalidSetup(_))));
    let mut s = TrotSetup::appendix_f(0.4);
    s.inertia[0][0] = -1.0;
    assert!(matches!(s.problem(), Err(TrotError::InvalidSetup(_))));
}

fn free(setup: &TrotSetup) -> TrotSetup {
    let mut s = setup.clone();
    s.phase_durations = Some(PhaseDurationBounds {
        min_factor: 0.5,
        max_factor: 1.5,
    });
    s
}

/// Free phase durations: the derivatives of every term that depends on the boundary times
/// (collocation defects, Simpson weights, the moving reference, the swing reference's progress,
/// C¹ force continuity, the duration rows) against central differences.
#[test]
fn free_duration_derivatives_match_finite_differences() {
    let mut setup = TrotSetup::appendix_f(0.4);
    setup.schedule = ContactSchedule::trot(1, 0.3, 2, 1);
    setup.tangential_force_weight = 1e-3;
    setup.swing = Some(SwingShaping {
        height: 0.08,
        weight: 100.0,
        retraction: 0.15,
    });
    check_derivatives(&free(&setup));
    setup.rotate_foot_box = true;
    setup.force_continuity = true;
    setup.terrain = Terrain::Step {
        x: 0.3,
        height: 0.05,
        width: 0.02,
    };
    check_derivatives(&free(&setup));
}

/// Free phase durations at 0.4 m/s (Appendix F's problem, phases within 0.5 … 1.5 of their
/// nominal durations, the horizon fixed): the fixed-h plan is a feasible point of the free
/// problem with the same objective, and the free optimum is no worse; the durations keep their
/// bounds and add up to the horizon; the dynamics hold on the real time grid; the plan's
/// interpolants pass through its points and are continuous at the phase boundaries.
#[test]
fn free_phase_durations_lower_the_objective() {
    let fixed_setup = TrotSetup::appendix_f(0.4);
    let fixed = fixed_setup.solve(&IpmOptions::default()).unwrap();
    assert!(fixed.plan.segment_durations.is_none());
    let setup = free(&fixed_setup);
    // The fixed plan in the free problem: feasible, same objective.
    let problem = setup.problem().unwrap();
    let z = problem.point(&fixed.plan).unwrap();
    let mut nlp = ElementNlp::new(problem);
    let mut g = vec![0.0; nlp.num_constraints()];
    nlp.constraints(&z, &mut g).unwrap();
    let j_fixed = nlp.objective(&z).unwrap();
    assert!(
        (j_fixed - fixed.objective).abs() <= 1e-9 * fixed.objective.abs(),
        "fixed plan in the free problem: J {j_fixed} vs {}",
        fixed.objective
    );
    for (group, v) in nlp.elements.violations(&z, &g) {
        assert!(
            v < 1e-6,
            "the fixed plan violates {group} by {v} in the free problem"
        );
    }

    let sol = setup.solve(&IpmOptions::default()).unwrap();
    eprintln!(
        "fixed h: J {:.6} in {} iterations, {:.2} s, mean v_x {:.4}; free durations: J {:.6} in {} iterations, {:.2} s, mean v_x {:.4}",
        fixed.objective,
        fixed.iterations,
        fixed.solve_time,
        fixed.mean_vx,
        sol.objective,
        sol.iterations,
        sol.solve_time,
        sol.mean_vx
    );
    let plan = &sol.plan;
    eprintln!("phase durations: {:.3?}", plan.phase_durations());
    assert_eq!(sol.status, Status::Optimal);
    assert!(
        sol.objective <= fixed.objective * (1.0 + 1e-9),
        "free J {} > fixed J {}",
        sol.objective,
        fixed.objective
    );
    for (group, v) in &sol.violations {
        assert!(*v < 1e-6, "{group}: {v}");
    }
    // Durations: within the bounds, the horizon unchanged, the segments of a phase equal.
    let phases = setup.schedule.phases();
    let durations = plan.phase_durations();
    assert_eq!(durations.len(), phases.len());
    for (ph, d) in phases.iter().zip(&durations) {
        let nominal = ph.segments() as f64 * 0.3;
        assert!(
            *d >= 0.5 * nominal - 1e-8 && *d <= 1.5 * nominal + 1e-8,
            "phase {ph:?}: {d} s"
        );
        for k in ph.first..ph.end {
            assert!((plan.segment_duration(k) - d / ph.segments() as f64).abs() < 1e-12);
        }
    }
    assert!(
        (plan.duration() - 7.2).abs() < 1e-9,
        "horizon {}",
        plan.duration()
    );
    assert!(
        durations
            .iter()
            .any(|d| (d - 0.3 * (*d / 0.3).round()).abs() > 1e-3),
        "no phase moved: {durations:?}"
    );
    // Dynamics on the real grid: Simpson (4-58) and the Hermite midpoint (4-59) with h_k.
    let n = setup.schedule.segments();
    for k in 0..n {
        let h = plan.segment_duration(k);
        let (xa, xm, xb) = (
            &plan.states[2 * k],
            &plan.states[2 * k + 1],
            &plan.states[2 * k + 2],
        );
        let (fa, fm, fb) = (
            &plan.derivatives[2 * k],
            &plan.derivatives[2 * k + 1],
            &plan.derivatives[2 * k + 2],
        );
        for i in 0..12 {
            let simpson = xb[i] - xa[i] - h / 6.0 * (fa[i] + 4.0 * fm[i] + fb[i]);
            let hermite = xm[i] - 0.5 * (xa[i] + xb[i]) - h / 8.0 * (fa[i] - fb[i]);
            assert!(
                simpson.abs() < 1e-6,
                "Simpson defect {simpson} at segment {k}, state {i}"
            );
            assert!(
                hermite.abs() < 1e-6,
                "midpoint defect {hermite} at segment {k}, state {i}"
            );
        }
    }
    // The interpolants through the points at their real times, and the state interpolant's
    // derivative at the points is F there.
    for p in 0..plan.states.len() {
        let t = plan.point_time(p);
        let x = plan.state(t);
        let dt = 1e-6;
        let (xp, xm) = (plan.state(t + dt), plan.state(t - dt));
        for i in 0..12 {
            assert!(
                (x[i] - plan.states[p][i]).abs() < 1e-7,
                "state {i} at point {p}"
            );
            if p % 2 == 1 {
                let d = (xp[i] - xm[i]) / (2.0 * dt);
                assert!(
                    (d - plan.derivatives[p][i]).abs() < 1e-4 * (1.0 + d.abs()),
                    "ẋ{i} at midpoint {p}: {d} vs F {}",
                    plan.derivatives[p][i]
                );
            }
        }
        for leg in 0..LEGS {
            let (f, q) = (plan.force(leg, t), plan.foot(leg, t));
            for i in 0..3 {
                assert!(
                    (f[i] - plan.forces[p][leg][i]).abs() < 1e-7,
                    "force at point {p}"
                );
                assert!(
                    (q[i] - plan.feet[p][leg][i]).abs() < 1e-9,
                    "foot at point {p}"
                );
            }
            if plan.in_contact(leg, t) != setup.schedule.in_contact(leg, p as f64 * 0.15) {
                panic!("contact of leg {leg} at point {p}");
            }
        }
    }
    // Continuity at the phase boundaries.
    for ph in &phases[1..] {
        let t = plan.segment_start(ph.first);
        let e = 1e-9;
        let (a, b) = (plan.sample(t - e), plan.sample(t + e));
        for i in 0..12 {
            assert!(
                (a.state[i] - b.state[i]).abs() < 1e-6,
                "state {i} jumps at {t}"
            );
        }
        for leg in 0..LEGS {
            for i in 0..3 {
                assert!(
                    (a.feet[leg][i] - b.feet[leg][i]).abs() < 1e-6,
                    "foot jumps at {t}"
                );
                assert!(
                    (a.forces[leg][i] - b.forces[leg][i]).abs() < 1e-4,
                    "force jumps at {t}"
                );
            }
        }
    }
    // The mean velocity is on the real grid too.
    let v = plan.mean_velocity(1000)[0];
    let xs = plan.state(0.0)[0];
    let xe = plan.state(plan.duration())[0];
    assert!(
        (v - (xe - xs) / plan.duration()).abs() < 0.02,
        "mean v_x {v}"
    );

    // Warm start from the fixed plan: no worse either.
    let warm = setup
        .solve_from(&IpmOptions::default(), &fixed.plan)
        .unwrap();
    eprintln!(
        "free durations from the fixed plan: J {:.6} in {} iterations, {:.2} s",
        warm.objective, warm.iterations, warm.solve_time
    );
    assert!(warm.objective <= fixed.objective * (1.0 + 1e-9));
}

#[test]
fn bad_phase_duration_bounds_are_typed_errors() {
    for (lo, hi) in [(0.0, 1.5), (1.2, 1.5), (0.5, 0.9), (f64::NAN, 1.5)] {
        let mut s = TrotSetup::appendix_f(0.4);
        s.phase_durations = Some(PhaseDurationBounds {
            min_factor: lo,
            max_factor: hi,
        });
        assert!(
            matches!(s.problem(), Err(TrotError::InvalidSetup(_))),
            "{lo} {hi}"
        );
    }
}

/// The gait phases of Appendix F's trot: four-leg stance of one segment, diagonal stance of
/// two, alternately; the last is FL and RR alone in stance to the end.
#[test]
fn the_trot_has_sixteen_phases() {
    let s = ContactSchedule::trot(4, 0.3, 2, 1);
    let phases = s.phases();
    assert_eq!(phases.len(), 16);
    assert_eq!(phases[0].contact, [true; 4]);
    assert_eq!((phases[1].first, phases[1].end), (1, 3));
    assert_eq!(phases[1].contact, [false, true, true, false]);
    assert_eq!(phases.last().unwrap().end, 24);
    assert!(
        phases
            .windows(2)
            .all(|w| w[0].end == w[1].first && w[0].contact != w[1].contact)
    );
}

/// A plan's JSON round trip: a free-duration plan comes back equal, segment durations
/// included; a fixed-h plan writes none; JSON without them (a fixed plan, or one written
/// before free durations existed) reads as uniform h.
#[test]
fn plans_round_trip_through_json() {
    let opts = IpmOptions::default();
    let fixed = TrotSetup::appendix_f(0.4).solve(&opts).unwrap().plan;
    let free_plan = free(&TrotSetup::appendix_f(0.4)).solve(&opts).unwrap().plan;
    for plan in [&fixed, &free_plan] {
        let text = serde_json::to_string(plan).unwrap();
        let back: argos_to::trot::Plan = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, plan);
        for t in [0.0, 0.77, 3.3, 7.2] {
            assert_eq!(back.state(t), plan.state(t));
        }
    }
    let fixed_json = serde_json::to_value(&fixed).unwrap();
    assert!(
        fixed_json.get("segment_durations").is_none(),
        "{fixed_json}"
    );
    let mut v = serde_json::to_value(&free_plan).unwrap();
    assert!(v["segment_durations"].as_array().unwrap().len() == 24);
    v.as_object_mut().unwrap().remove("segment_durations");
    let uniform: argos_to::trot::Plan = serde_json::from_value(v).unwrap();
    assert_eq!(uniform.segment_durations, None);
    assert!((uniform.duration() - 7.2).abs() < 1e-12);
    assert!((uniform.segment_start(5) - 1.5).abs() < 1e-12);
}

/// Force continuity between the stance pieces (4.4.13's suggestion) on the robot's own trot
/// (`TrotSetup::for_robot`, the CLI's default). The pivot-free LDLᵀ of its KKT matrices meets
/// numerically singular factorisations there (a refined solve that stays off by 1e-5 and
/// grows under refinement); treated as IPOPT treats a singular matrix (δ_c = 1e-8 μ^¼ and δ_w
/// raised until the solve is accurate) the solve converges (measured: 44, 57, 68 iterations at
/// 0.4, 0.2, 0.6 m/s), where before it wandered for 520 iterations and ended locally
/// infeasible.
#[test]
fn force_continuity_on_the_robots_trot_converges() {
    let model = argos_kin::RobotModel::argos().unwrap();
    let mut setup = TrotSetup::for_robot(&model, 0.4);
    setup.force_continuity = true;
    let sol = setup.solve(&IpmOptions::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert!(sol.max_violation < 1e-7, "violation {}", sol.max_violation);
    for (group, v) in &sol.violations {
        assert!(*v < 1e-7, "{group}: {v}");
    }
    // 44 without the 2 × 2 pivots of the paired factorisation; 24–35 with the variables
    // paired but not the equality rows (a row eliminated before its variables has the pivot
    // −δ_c, whose fill left wrong pivot signs and a δ_w the matrix does not need); 24 with
    // the rows paired too.
    assert!(sol.iterations < 30, "{} iterations", sol.iterations);
    // C¹ forces: at every node inside a stance the slopes from both sides agree.
    let plan = &sol.plan;
    let h = setup.schedule.h;
    let dt = 1e-6;
    let mut joints = 0;
    for leg in 0..LEGS {
        for span in setup.schedule.spans(leg).iter().filter(|s| s.contact) {
            for k in span.first + 1..span.end {
                let t = k as f64 * h;
                let f = plan.force(leg, t);
                let (l, r) = (plan.force(leg, t - dt), plan.force(leg, t + dt));
                for i in 0..3 {
                    let (sl, sr) = ((f[i] - l[i]) / dt, (r[i] - f[i]) / dt);
                    assert!(
                        (sl - sr).abs() <= 1e-3 * sl.abs().max(1.0) + 1e-2,
                        "leg {leg} node {k} axis {i}: slopes {sl} and {sr}"
                    );
                }
                joints += 1;
            }
        }
    }
    assert!(joints > 0);
}

/// Appendix F's trot with force continuity, where a factorisation without pivoting reported
/// negative curvature the KKT matrix does not have: tangential-force columns without a Hessian
/// diagonal eliminated before their rows (1e-12 pivots; 102 iterations before they were
/// paired with a row for 2 × 2 pivots), and equality rows eliminated before all of their
/// variables (pivot −δ_c = −1e-9, fill 1e9, rounding errors of 1e-7 in later pivots; 53–70
/// iterations, depending on the rounding, before the rows were paired too). Now IPOPT's
/// (MUMPS) 24 iterations, without δ_w, and its objective 801.28536
/// (`benches/reference/trot_vs_casadi.py`, `Case(vx=0.4, force_continuity=True)`).
#[test]
fn force_continuity_on_appendix_fs_trot_takes_2x2_pivots() {
    let mut setup = TrotSetup::appendix_f(0.4);
    setup.force_continuity = true;
    let sol = setup.solve(&IpmOptions::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert!(sol.max_violation < 1e-7, "violation {}", sol.max_violation);
    assert!(sol.iterations < 30, "{} iterations", sol.iterations);
    assert!(
        (sol.objective - 801.28536).abs() < 1e-3 * 801.28536,
        "J = {}",
        sol.objective
    );
}
