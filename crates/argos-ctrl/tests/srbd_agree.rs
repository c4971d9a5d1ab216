//! The three single-rigid-body models (2-25)–(2-29) held to each other, on random states,
//! forces and foot positions:
//!
//! 1. `argos_kin::srbd::Srbd`: f64, analytic Jacobians (the reference, also `argos.Srbd` in
//!    Python);
//! 2. the trot optimisation's dynamics defects (4-58)–(4-59) in `argos_to::trot`: the SRBD
//!    split into per-term constraint elements (velocity, f/m, Euler-rate map, gyroscopic term,
//!    per-leg torque), differentiated by forward-mode AD (the Euler-rate map analytically);
//! 3. the f64 right-hand side the trot's [`Plan`] stores as its derivatives (the cubic Hermite
//!    interpolation of the plan uses it).
//!
//! 4. the wrench model of the force-distribution QP (4-40)–(4-43) of both walking controllers,
//!    `argos_ctrl::force_qp::contact_wrench` (A x of (4-42): Σ fᵢ and Σ rᵢ × fᵢ about the CoM).
//!
//! Checked: 1 and 3 give the same ẋ at every point; the defects of 2 are Hermite–Simpson of
//! 1's ẋ; 2's Jacobian with respect to a midpoint's state and forces is −(4/6) h times 1's
//! analytic Jacobians; 1's Jacobians match central differences; the accelerations that 4's
//! wrench gives through the same rigid body (r̈ = Σf/m + g, ω̇ = I⁻¹(Σ r×f − ω × I ω)) are 1's.
//! What 4 does not model, by design: the controllers choose the wrench they ask the QP for (the
//! virtual wrench (4-39) of framework 2, the plan's wrench plus a PD in the tracker) without
//! the gyroscopic term ω × I ω or the Euler-rate map, so their accelerations are not compared;
//! the wrench itself is the SRBD's. This test lives in argos-ctrl, the crate that depends on
//! both argos-kin and argos-to.

// Numeric loops index several arrays at once (as in the crate).
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;

use argos_ctrl::force_qp::contact_wrench;
use argos_kin::RobotModel;
use argos_kin::srbd::{FootStack, Mat12, Srbd, SrbdState};
use argos_to::Nlp;
use argos_to::elements::{ElementNlp, Elements};
use argos_to::trot::{Plan, TrotProblem, TrotSetup};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng, rngs::StdRng};

/// Relative tolerance of values computed along different, equally exact routes.
const TOL: f64 = 1e-12;

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let n = a.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    d / n
}

/// A problem at a random point: the states random (|roll|, |pitch|, |yaw| < 0.6 rad), every
/// force component in [−50, 300] N, the foot variables moved by up to 10 cm from the start.
struct RandomPoint {
    problem: TrotProblem,
    z: Vec<f64>,
    plan: Plan,
    /// Per point and leg: the variables of its force, if it has one.
    force_vars: Vec<[Option<[usize; 3]>; 4]>,
}

impl RandomPoint {
    fn new(setup: &TrotSetup, rng: &mut StdRng) -> RandomPoint {
        let problem = setup.problem().unwrap();
        let n = problem.num_variables();
        let np = problem.num_points();
        let (mut lo, mut hi, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        problem.variables(&mut lo, &mut hi, &mut z);
        // Which variables are forces: a unit change of one moves one force component.
        let base = problem.plan(&z);
        let mut force_vars = vec![[None; 4]; np];
        let mut is_force = vec![false; n];
        for (j, flag) in is_force.iter_mut().enumerate().skip(12 * np) {
            let mut zj = z.clone();
            zj[j] += 1.0;
            let pj = problem.plan(&zj);
            for p in 0..np {
                for leg in 0..4 {
                    for c in 0..3 {
                        if pj.forces[p][leg][c] != base.forces[p][leg][c] {
                            let fv: &mut [usize; 3] =
                                force_vars[p][leg].get_or_insert([usize::MAX; 3]);
                            fv[c] = j;
                            *flag = true;
                        }
                    }
                }
            }
        }
        for (j, zj) in z.iter_mut().enumerate() {
            *zj = if j < 12 * np {
                match j % 12 {
                    6..=8 => rng.random_range(-0.6..0.6),
                    _ => rng.random_range(-1.0..1.0),
                }
            } else if is_force[j] {
                rng.random_range(-50.0..300.0)
            } else {
                *zj + rng.random_range(-0.1..0.1)
            };
        }
        let plan = problem.plan(&z);
        assert!(
            force_vars.iter().flatten().flatten().count() > np,
            "the stance forces' variables were found"
        );
        RandomPoint {
            problem,
            z,
            plan,
            force_vars,
        }
    }
}

fn stack(v: &[[f64; 3]; 4]) -> FootStack {
    FootStack::from_fn(|i, _| v[i / 3][i % 3])
}

fn reference(setup: &TrotSetup) -> Srbd {
    let srbd = Srbd::new(setup.mass, Matrix3::from_fn(|r, c| setup.inertia[r][c])).unwrap();
    // The same gravity (9.81 m/s² down in both).
    assert_eq!(srbd.gravity.z, -setup.gravity);
    srbd
}

/// ẋ of model 1 at point `p` of a plan.
fn rhs_1(srbd: &Srbd, plan: &Plan, p: usize) -> SrbdState {
    let x = SrbdState::from_column_slice(&plan.states[p]);
    srbd.rhs(&x, &stack(&plan.feet[p]), &stack(&plan.forces[p]))
        .unwrap()
}

fn setups() -> Vec<TrotSetup> {
    let model = RobotModel::argos().unwrap();
    vec![
        TrotSetup::for_robot(&model, 0.4),
        TrotSetup::appendix_f(0.6),
    ]
}

#[test]
fn plan_derivatives_are_the_reference_rhs() {
    let mut rng = StdRng::seed_from_u64(11);
    for setup in setups() {
        let srbd = reference(&setup);
        let mut worst: f64 = 0.0;
        for _ in 0..5 {
            let pt = RandomPoint::new(&setup, &mut rng);
            for p in 0..pt.plan.states.len() {
                let a = rhs_1(&srbd, &pt.plan, p);
                let e = rel(a.as_slice(), &pt.plan.derivatives[p]);
                assert!(e < TOL, "point {p}: relative difference {e:e}");
                worst = worst.max(e);
            }
        }
        println!("plan derivatives vs Srbd::rhs: largest relative difference {worst:e}");
    }
}

#[test]
fn collocation_defects_are_hermite_simpson_of_the_reference() {
    let mut rng = StdRng::seed_from_u64(12);
    for setup in setups() {
        let srbd = reference(&setup);
        let h = setup.schedule.h;
        let mut worst: f64 = 0.0;
        for _ in 0..5 {
            let pt = RandomPoint::new(&setup, &mut rng);
            let n_seg = (pt.plan.states.len() - 1) / 2;
            // The dynamics rows: segment k's are where its state differences are.
            for k in 0..n_seg {
                for comp in 0..12 {
                    let vars: Vec<usize> = (0..3).map(|q| 12 * (2 * k + q) + comp).collect();
                    let e = (0..pt.problem.num_constraint_elements())
                        .find(|&e| pt.problem.constraint_vars(e) == vars)
                        .expect("a state-difference element");
                    assert_eq!(
                        pt.problem.constraint_rows(e),
                        vec![24 * k + comp, 24 * k + 12 + comp]
                    );
                }
            }
            let mut nlp = ElementNlp::new(pt.problem);
            let mut g = vec![0.0; nlp.num_constraints()];
            nlp.constraints(&pt.z, &mut g).unwrap();
            for k in 0..n_seg {
                let [x0, xm, x2] = [0, 1, 2].map(|q| pt.plan.states[2 * k + q]);
                let [f0, fm, f2] = [0, 1, 2].map(|q| rhs_1(&srbd, &pt.plan, 2 * k + q));
                for i in 0..12 {
                    // (4-58) and (4-59).
                    let a = x2[i] - x0[i] - h / 6.0 * (f0[i] + 4.0 * fm[i] + f2[i]);
                    let b = xm[i] - 0.5 * (x0[i] + x2[i]) - h / 8.0 * (f0[i] - f2[i]);
                    let scale_a = x2[i].abs()
                        + x0[i].abs()
                        + h / 6.0 * (f0[i].abs() + 4.0 * fm[i].abs() + f2[i].abs());
                    let scale_b = xm[i].abs()
                        + 0.5 * (x0[i].abs() + x2[i].abs())
                        + h / 8.0 * (f0[i].abs() + f2[i].abs());
                    let (ga, gb) = (g[24 * k + i], g[24 * k + 12 + i]);
                    assert!(
                        (ga - a).abs() < TOL * scale_a,
                        "segment {k} row A{i}: {ga} vs {a}"
                    );
                    assert!(
                        (gb - b).abs() < TOL * scale_b,
                        "segment {k} row B{i}: {gb} vs {b}"
                    );
                    worst = worst
                        .max((ga - a).abs() / scale_a)
                        .max((gb - b).abs() / scale_b);
                }
            }
        }
        println!("defects vs Hermite-Simpson of Srbd::rhs: largest relative difference {worst:e}");
    }
}

#[test]
fn transcription_jacobians_are_the_analytic_ones() {
    let mut rng = StdRng::seed_from_u64(13);
    for setup in setups() {
        let srbd = reference(&setup);
        let h = setup.schedule.h;
        let mut worst: f64 = 0.0;
        for _ in 0..3 {
            let pt = RandomPoint::new(&setup, &mut rng);
            let n_seg = (pt.plan.states.len() - 1) / 2;
            let force_vars = pt.force_vars.clone();
            let plan = pt.plan.clone();
            let mut nlp = ElementNlp::new(pt.problem);
            let structure = nlp.jacobian_structure();
            let mut values = vec![0.0; structure.len()];
            nlp.jacobian_values(&pt.z, &mut values).unwrap();
            let mut jac: HashMap<(usize, usize), f64> = HashMap::new();
            for (&(r, c), v) in structure.iter().zip(&values) {
                *jac.entry((r, c)).or_insert(0.0) += v;
            }
            let at = |r: usize, c: usize| jac.get(&(r, c)).copied().unwrap_or(0.0);
            for k in 0..n_seg {
                // The midpoint's state and forces enter only the A rows of segment k, through
                // −(4/6) h F.
                let p = 2 * k + 1;
                let x = SrbdState::from_column_slice(&plan.states[p]);
                let j1 = srbd
                    .jacobians(&x, &stack(&plan.feet[p]), &stack(&plan.forces[p]))
                    .unwrap();
                let c = -4.0 / 6.0 * h;
                let dx = Mat12::from_fn(|r, s| at(24 * k + r, 12 * p + s));
                let e = rel((j1.dx * c).as_slice(), dx.as_slice());
                assert!(e < TOL, "segment {k}: ∂/∂x relative difference {e:e}");
                worst = worst.max(e);
                for leg in 0..4 {
                    let Some(fv) = force_vars[p][leg] else {
                        continue;
                    };
                    let df = nalgebra::SMatrix::<f64, 12, 3>::from_fn(|r, s| at(24 * k + r, fv[s]));
                    let expect = j1.df.fixed_columns::<3>(3 * leg) * c;
                    let e = rel(expect.as_slice(), df.as_slice());
                    assert!(
                        e < TOL,
                        "segment {k} leg {leg}: ∂/∂f relative difference {e:e}"
                    );
                    worst = worst.max(e);
                }
            }
        }
        println!(
            "transcription Jacobians vs Srbd::jacobians: largest relative difference {worst:e}"
        );
    }
}

#[test]
fn reference_jacobians_match_central_differences() {
    let mut rng = StdRng::seed_from_u64(14);
    let setup = &setups()[0];
    let srbd = reference(setup);
    let pt = RandomPoint::new(setup, &mut rng);
    // F is linear in p and in f: their differences have no truncation error, and a larger
    // step keeps the rounding error (eps |F| / step) small next to forces of hundreds of N.
    let steps = [1e-6, 1e-3, 1e-3];
    for p in 0..pt.plan.states.len() {
        let x = SrbdState::from_column_slice(&pt.plan.states[p]);
        let (feet, forces) = (stack(&pt.plan.feet[p]), stack(&pt.plan.forces[p]));
        let j = srbd.jacobians(&x, &feet, &forces).unwrap();
        for (which, analytic) in [(0, j.dx), (1, j.dp), (2, j.df)] {
            let step = steps[which];
            let fd = Mat12::from_fn(|r, k| {
                let (mut a, mut b) = ([x, feet, forces], [x, feet, forces]);
                a[which][k] += step;
                b[which][k] -= step;
                let ra = srbd.rhs(&a[0], &a[1], &a[2]).unwrap();
                let rb = srbd.rhs(&b[0], &b[1], &b[2]).unwrap();
                (ra[r] - rb[r]) / (2.0 * step)
            });
            let e = rel(analytic.as_slice(), fd.as_slice());
            assert!(
                e < 1e-7,
                "point {p} block {which}: relative difference {e:e}"
            );
        }
    }
}

#[test]
fn the_force_qps_wrench_gives_the_reference_accelerations() {
    let mut rng = StdRng::seed_from_u64(15);
    for setup in setups() {
        let srbd = reference(&setup);
        let mut worst: f64 = 0.0;
        for _ in 0..3 {
            let pt = RandomPoint::new(&setup, &mut rng);
            for p in 0..pt.plan.states.len() {
                let x = &pt.plan.states[p];
                let com = Vector3::new(x[0], x[1], x[2]);
                let w_body = Vector3::new(x[9], x[10], x[11]);
                // Every foot in the QP's stance: a swing foot's force is 0 in the plan, as in 1.
                let r = std::array::from_fn(|i| Vector3::from(pt.plan.feet[p][i]) - com);
                let f = std::array::from_fn(|i| Vector3::from(pt.plan.forces[p][i]));
                let w = contact_wrench(&[true; 4], &r, &f);
                let acc = Vector3::new(w[0], w[1], w[2]) / srbd.mass + srbd.gravity;
                let torque = Vector3::new(w[3], w[4], w[5]);
                let wdot = srbd.inertia_inv * (torque - w_body.cross(&(srbd.inertia * w_body)));
                let xdot = rhs_1(&srbd, &pt.plan, p);
                let (e_acc, e_wdot) = (
                    rel(xdot.fixed_rows::<3>(3).as_slice(), acc.as_slice()),
                    rel(xdot.fixed_rows::<3>(9).as_slice(), wdot.as_slice()),
                );
                assert!(e_acc < TOL, "point {p}: r̈ relative difference {e_acc:e}");
                assert!(e_wdot < TOL, "point {p}: ω̇ relative difference {e_wdot:e}");
                worst = worst.max(e_acc).max(e_wdot);
            }
        }
        println!("force QP's wrench vs Srbd::rhs: largest relative difference {worst:e}");
    }
}
