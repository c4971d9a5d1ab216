//! FK + Jacobian + IK for the four legs of Argos (ns per call), with the generic chain
//! composition (`LegModel::frames`, what a URDF-walking library does) as in-process reference.
//!
//! `cargo bench --bench kinematics`

use argos::kin::{LegId, RobotModel, leg_joints, statics::thesis_stance};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = RobotModel::argos().unwrap();
    let q12 = thesis_stance();
    let qs: Vec<Vector3<f64>> = LegId::ALL.iter().map(|&l| leg_joints(&q12, l)).collect();
    let targets: Vec<Vector3<f64>> = model
        .legs
        .iter()
        .zip(&qs)
        .map(|(l, q)| l.foot_position(q) + Vector3::new(0.01, 0.0, 0.02))
        .collect();
    let qd = Vector3::new(0.3, -1.0, 2.0);

    let mut g = c.benchmark_group("four_legs");
    g.bench_function("fk", |b| {
        b.iter(|| {
            for (l, q) in model.legs.iter().zip(&qs) {
                black_box(l.foot_position(black_box(q)));
            }
        })
    });
    g.bench_function("fk_chain_reference", |b| {
        b.iter(|| {
            for (l, q) in model.legs.iter().zip(&qs) {
                black_box(l.frames(black_box(q)).foot);
            }
        })
    });
    g.bench_function("jacobian", |b| {
        b.iter(|| {
            for (l, q) in model.legs.iter().zip(&qs) {
                black_box(l.jacobian(black_box(q)));
            }
        })
    });
    g.bench_function("jdot_qdot", |b| {
        b.iter(|| {
            for (l, q) in model.legs.iter().zip(&qs) {
                black_box(l.jdot_qdot(black_box(q), &qd));
            }
        })
    });
    g.bench_function("ik", |b| {
        b.iter(|| {
            for (l, p) in model.legs.iter().zip(&targets) {
                black_box(l.inverse_kinematics(black_box(p)).unwrap());
            }
        })
    });
    g.bench_function("fk_jacobian_ik", |b| {
        b.iter(|| {
            for ((l, q), p) in model.legs.iter().zip(&qs).zip(&targets) {
                black_box(l.foot_position(black_box(q)));
                black_box(l.jacobian(black_box(q)));
                black_box(l.inverse_kinematics(black_box(p)).unwrap());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
