//! The NLP solver's costs: one KKT factorisation of the two-link Hermite–Simpson problem
//! (N = 40, at its solution) by the up-looking factorisation and by the supernodal one with
//! 2 × 2 pairs, and whole solves of HS071 and of the two-link swing-up by each
//! transcription (N = 40, T = 4 s, objective (3-37)).
//! `cargo bench -p argos-to --bench solver`

use std::hint::black_box;

use argos_to::kkt::{Kkt, KktOptions};
use argos_to::ocp::{FinalTime, Method, Objective, Transcription};
use argos_to::problems::{AdNlp, TestProblem};
use argos_to::two_link::TwoLink;
use argos_to::{IpmOptions, Nlp, solve};
use criterion::{Criterion, criterion_group, criterion_main};

fn swing_up(method: Method) -> argos_to::elements::ElementNlp<Transcription<TwoLink>> {
    Transcription {
        ocp: TwoLink::default(),
        method,
        segments: 40,
        final_time: FinalTime::Fixed(4.0),
        objective: Objective::Integral,
    }
    .nlp()
}

fn bench(c: &mut Criterion) {
    // One factorisation of the KKT matrix at the solution (no slacks: equality constraints).
    let mut nlp = swing_up(Method::HermiteSimpson);
    let sol = solve(&mut nlp, &IpmOptions::default()).unwrap();
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let (hs, js) = (nlp.hessian_structure(), nlp.jacobian_structure());
    let (mut kkt, layout) = Kkt::new(n, 0, m, &hs, &js, &[], &KktOptions::default());
    let mut input = vec![0.0; layout.hess + layout.jac];
    nlp.hessian_values(&sol.x, 1.0, &sol.lambda, &mut input[..layout.hess])
        .unwrap();
    nlp.jacobian_values(&sol.x, &mut input[layout.hess..])
        .unwrap();
    kkt.set(&input);
    let sigma = vec![1e-3; n];
    kkt.factor(&sigma, 0.0, 1e-9).expect("factors");
    c.bench_function(
        &format!(
            "KKT LDLᵀ refactorisation, two-link Hermite-Simpson N = 40 ({} × {})",
            n + m,
            n + m
        ),
        |b| b.iter(|| black_box(kkt.factor(&sigma, 0.0, 1e-9))),
    );
    // The same matrix by the supernodal factorisation, every variable paired with a
    // constraint row (every variable of this problem has a Hessian diagonal, so the solver
    // would pair none; here the factorisation chooses 1 × 1 or 2 × 2 for each pair).
    let all: Vec<usize> = (0..n).collect();
    let (mut paired, _) = Kkt::new(
        n,
        0,
        m,
        &hs,
        &js,
        &[],
        &KktOptions {
            unpivoted: all,
            ..Default::default()
        },
    );
    paired.set(&input);
    paired.factor(&sigma, 0.0, 1e-9).expect("factors");
    assert!(paired.pivots_pairs());
    c.bench_function(
        &format!(
            "KKT supernodal refactorisation with {} pairs, two-link Hermite-Simpson N = 40",
            paired.pairs().len()
        ),
        |b| b.iter(|| black_box(paired.factor(&sigma, 0.0, 1e-9))),
    );
    c.bench_function("solve HS071", |b| {
        b.iter(|| {
            black_box(solve(
                &mut AdNlp(TestProblem::Hs071),
                &IpmOptions::default(),
            ))
        })
    });
    for (name, method) in [
        ("trapezoidal", Method::Trapezoidal),
        ("Hermite-Simpson", Method::HermiteSimpson),
        ("multiple shooting", Method::MultipleShooting),
    ] {
        c.bench_function(&format!("solve two-link swing-up, {name}, N = 40"), |b| {
            b.iter(|| {
                let mut nlp = swing_up(method);
                black_box(solve(&mut nlp, &IpmOptions::default()))
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
