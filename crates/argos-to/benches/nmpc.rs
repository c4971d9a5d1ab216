//! Per-step cost of NMPC on the two-link swing-up (Setup 4 of thesis 3.6.4: multiple shooting,
//! horizon 20, sampling 0.05 s, (3-53) with the weights (3-55) of `TwoLink::for_nmpc`), for each
//! solver: the interior point and SQP to convergence every step, and the real-time iteration
//! (exact and objective-only Hessian). Each criterion sample runs the closed loop (the plant's
//! RK4 step is not timed) and reports the mean time per controller step over 6 s swing-ups
//! (steps 2–120; the first, converged solve from the initial guess, is the initialisation and
//! not timed); before that, one closed-loop run per solver prints the median and p99 per-step
//! times, with and without the first step, and when the goal is reached.
//! `cargo bench -p argos-to --bench nmpc`

use std::hint::black_box;
use std::time::{Duration, Instant};

use argos_to::nmpc::{Nmpc, NmpcOptions, NmpcSolver, median_p99, run_with};
use argos_to::ocp::{Method, rk4_step};
use argos_to::sqp::HessianApproximation;
use argos_to::two_link::TwoLink;
use criterion::{Criterion, criterion_group, criterion_main};

const HORIZON: usize = 20;
const DT: f64 = 0.05;
const STEPS: usize = 120;

fn variants() -> Vec<(&'static str, NmpcOptions)> {
    let mut rti_gn = NmpcOptions::with_solver(NmpcSolver::Rti);
    rti_gn.sqp.hessian = HessianApproximation::ObjectiveOnly;
    vec![
        (
            "IPM to convergence",
            NmpcOptions::with_solver(NmpcSolver::Ipm),
        ),
        (
            "SQP to convergence",
            NmpcOptions::with_solver(NmpcSolver::Sqp),
        ),
        (
            "RTI, exact Hessian",
            NmpcOptions::with_solver(NmpcSolver::Rti),
        ),
        ("RTI, objective-only Hessian", rti_gn),
    ]
}

fn model(x: &[f64]) -> TwoLink {
    TwoLink::default().for_nmpc([x[0], x[1], x[2], x[3]])
}

fn bench(c: &mut Criterion) {
    for (name, options) in variants() {
        let run = run_with(
            model,
            Method::MultipleShooting,
            HORIZON,
            DT,
            &[0.0; 4],
            &TwoLink::goal(),
            0.05,
            STEPS as f64 * DT,
            &options,
        )
        .expect("the closed loop runs");
        let (median, p99) = median_p99(&run.solve_times);
        let (later_median, later_p99) = median_p99(&run.solve_times[1..]);
        let (fb_median, fb_p99) = median_p99(&run.feedback_times[1..]);
        eprintln!(
            "NMPC {name}: per step median {:.3} ms, p99 {:.3} ms (all 120 steps); steps 2–120 median {:.3} ms, p99 {:.3} ms, feedback median {:.3} ms, p99 {:.3} ms; first step {:.3} ms; goal at {:?} s; {} not optimal",
            median * 1e3,
            p99 * 1e3,
            later_median * 1e3,
            later_p99 * 1e3,
            fb_median * 1e3,
            fb_p99 * 1e3,
            run.solve_times[0] * 1e3,
            run.reached_at,
            run.not_optimal
        );
        c.bench_function(&format!("NMPC step, two-link, {name}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0u64;
                while done < iters {
                    let mut nmpc = Nmpc::new(
                        model(&[0.0; 4]),
                        Method::MultipleShooting,
                        HORIZON,
                        DT,
                        &options,
                    )
                    .expect("controller");
                    let mut x = vec![0.0; 4];
                    for k in 0..STEPS {
                        if done >= iters {
                            break;
                        }
                        let ocp = model(&x);
                        let t = Instant::now();
                        let step = black_box(nmpc.step(ocp).expect("step"));
                        // The first step (a converged solve from the initial guess) is the
                        // controller's initialisation: not timed.
                        if k > 0 {
                            total += t.elapsed();
                            done += 1;
                        }
                        x = rk4_step(&nmpc.nlp().elements.ocp, &x, &step.u, DT);
                    }
                }
                total
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
