//! The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F): Table 4-7, the
//! orientation of Fig. 4-36, the constraints of the plan, exact derivatives, a step terrain,
//! and the errors.
#![allow(clippy::needless_range_loop)]

use argos_to::elements::ElementNlp;
use argos_to::trot::{ContactSchedule, LEGS, Phase, Terrain, TrotError, TrotSetup};
use argos_to::{IpmOptions, Nlp, Status};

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
    let js = nlp.jacobian_structure();
    let mut jv = vec![0.0; js.len()];
    nlp.jacobian_values(&x, &mut jv).unwrap();
    let mut dense = vec![vec![0.0; n]; m];
    for (k, &(r, c)) in js.iter().enumerate() {
        dense[r][c] += jv[k];
    }
    let eps = 1e-6;
    let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
    for j in (0..n).step_by(7) {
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
    for j in (0..n).step_by(11) {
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
        assert!(terrain.height(foot[0], foot[1]) > 0.049, "a foot ends below the step");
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
    assert!(matches!(s.solve(&IpmOptions::default()), Err(TrotError::InvalidSetup(_))));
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
