//! The interpolants of each transcription, mesh refinement and piecewise-linear guesses
//! (thesis 3.3, (3-43)–(3-48)) on the two-link swing-up.
#![allow(clippy::needless_range_loop)]

use argos_to::ocp::{FinalTime, Method, Objective, Transcription, rk4_step};
use argos_to::two_link::TwoLink;
use argos_to::{IpmOptions, Status, solve};

/// The largest violation a solution may show: the interior point relaxes every bound by
/// 1e-8 × max(1, |bound|), as IPOPT does, so |u| ≤ 20 N m may end 2e-7 beyond (the
/// collocation defects themselves are below 1e-8).
const RELAXED_BOUNDS: f64 = 2.5e-7;

fn transcription(method: Method, segments: usize) -> Transcription<TwoLink> {
    Transcription {
        ocp: TwoLink::default(),
        method,
        segments,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    }
}

/// Largest one-segment error of the interpolant: from the interpolated state at each segment's
/// start, the plant (RK4 at 1 ms) driven by the interpolated control, against the interpolated
/// state at the segment's end (the swing-up is chaotic, so a replay over the whole horizon
/// would measure the chaos, not the interpolant).
fn segment_error(t: &Transcription<TwoLink>, z: &[f64]) -> f64 {
    let h = 4.0 / t.segments as f64;
    let steps = (h / 1e-3).round() as usize;
    let dt = h / steps as f64;
    let mut worst: f64 = 0.0;
    for k in 0..t.segments {
        let t0 = k as f64 * h;
        let mut x = t.interpolate(z, t0).0;
        for j in 0..steps {
            let (_, u) = t.interpolate(z, t0 + (j as f64 + 0.5) * dt);
            x = rk4_step(&TwoLink::default(), &x, &u, dt);
        }
        let end = t.interpolate(z, t0 + h).0;
        for i in 0..4 {
            worst = worst.max((x[i] - end[i]).abs());
        }
    }
    worst
}

#[test]
fn interpolants_pass_through_the_points_and_follow_the_dynamics() {
    let mut all = Vec::new();
    for method in [
        Method::Trapezoidal,
        Method::HermiteSimpson,
        Method::MultipleShooting,
    ] {
        let mut errors = Vec::new();
        // Multiple shooting on 20 segments (RK4 steps of 0.2 s through a 20 rad/s swing) is a
        // wild NLP from the linear guess: 139 to 449 iterations with δ_w up to 1e15, and the
        // optimum it ends at (or LocallyInfeasible) changes with the rounding of the
        // derivatives. The interpolant is tested on 40 and 80 segments there.
        let meshes = if method == Method::MultipleShooting {
            [40, 80]
        } else {
            [20, 40]
        };
        for n in meshes {
            let t = transcription(method, n);
            let mut nlp = transcription(method, n).nlp();
            let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
            assert_eq!(sol.status, Status::Optimal);
            // Through the points (nodes, and Hermite–Simpson's midpoints).
            let stride = if method == Method::HermiteSimpson {
                2
            } else {
                1
            };
            let np = stride * n + 1;
            for p in 0..np {
                let (x, u) = t.interpolate(&sol.x, 4.0 * p as f64 / (np - 1) as f64);
                for i in 0..4 {
                    assert!(
                        (x[i] - sol.x[6 * p + i]).abs() < 1e-9,
                        "{method:?} x at {p}"
                    );
                }
                // Shooting holds u_k over the segment; at a node it is that segment's.
                if method != Method::MultipleShooting || p < np - 1 {
                    for i in 0..2 {
                        assert!(
                            (u[i] - sol.x[6 * p + 4 + i]).abs() < 1e-9,
                            "{method:?} u at {p}"
                        );
                    }
                }
            }
            errors.push(segment_error(&t, &sol.x));
        }
        eprintln!(
            "{method:?}: segment error N={} {:.2e}, N={} {:.2e}",
            meshes[0], errors[0], meshes[1], errors[1]
        );
        // Finer mesh, smaller error. Measured (max over segments, rad or rad/s): trapezoidal
        // 16.4 → 8.9, Hermite–Simpson 7.6 → 3.3 for N = 20 → 40, shooting 4.8 → 1.9 for
        // N = 40 → 80. That large
        // is real: at the swing's 20 rad/s one RK4 step of 0.1 s is far from the plant, so the
        // N = 40 optima of every method (and IPOPT's on the same transcriptions) exploit their
        // discretisation; the interpolants show it, and refining the mesh is the cure.
        assert!(errors[1] < errors[0], "{method:?}: {errors:?}");
        all.push(errors[1]);
    }
    // The higher-order collocation is the more accurate: Hermite–Simpson beats trapezoidal.
    assert!(all[1] < all[0], "{all:?}");
}

/// Solve on 20 segments, interpolate onto 40, solve again from there: an optimum of the fine
/// mesh.
#[test]
fn mesh_refinement_resolves_warm() {
    for method in [Method::Trapezoidal, Method::HermiteSimpson] {
        let coarse = transcription(method, 20);
        let mut nlp = transcription(method, 20).nlp();
        let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
        let (fine, z0) = coarse.refine(&sol.x, 2);
        assert_eq!(fine.segments, 40);
        let mut warm = fine.nlp().with_initial_point(z0).unwrap();
        let w = solve(&mut warm, &IpmOptions::default()).unwrap();
        let mut cold = transcription(method, 40).nlp();
        let c = solve(&mut cold, &IpmOptions::default()).unwrap();
        eprintln!(
            "{method:?}: coarse J {:.6} ({} it), refined J {:.6} ({} it), cold J {:.6} ({} it)",
            sol.objective, sol.iterations, w.objective, w.iterations, c.objective, c.iterations
        );
        assert_eq!(w.status, Status::Optimal);
        assert!(w.max_violation < RELAXED_BOUNDS);
        // The swing-up has many local optima (measured, trapezoidal: coarse 0.845, refined
        // 2.362, cold 4.515); the refined solve is a feasible optimum of the fine mesh.
        assert!(w.objective.is_finite() && w.objective > 0.0);
    }
}

#[test]
fn a_piecewise_linear_guess_passes_through_its_waypoints() {
    let t = transcription(Method::Trapezoidal, 40);
    // Half way: the first link horizontal, swinging.
    let mid = vec![std::f64::consts::FRAC_PI_2, 0.0, 1.0, 0.0];
    let z0 = t.piecewise_linear_guess(&[(0.5, mid.clone())]).unwrap();
    for i in 0..4 {
        assert!((z0[6 * 20 + i] - mid[i]).abs() < 1e-12);
        // A quarter of the way: half way to the waypoint.
        let x0 = [0.0, 0.0, 0.0, 0.0][i];
        assert!((z0[6 * 10 + i] - 0.5 * (x0 + mid[i])).abs() < 1e-12);
    }
    let mut nlp = transcription(Method::Trapezoidal, 40)
        .nlp()
        .with_initial_point(z0)
        .unwrap();
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert!(sol.max_violation < RELAXED_BOUNDS);
    // Bad waypoints are typed errors.
    assert!(t.piecewise_linear_guess(&[(1.5, mid.clone())]).is_err());
    assert!(t.piecewise_linear_guess(&[(0.5, vec![0.0])]).is_err());
    assert!(
        transcription(Method::Trapezoidal, 40)
            .nlp()
            .with_initial_point(vec![0.0; 3])
            .is_err()
    );
}
