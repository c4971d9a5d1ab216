//! Framework 2 costs: the force-distribution QP alone and one whole control tick (gait, footstep
//! planner, swing IK, pose finder, virtual wrench, QP, (4-44) torques), on observations recorded
//! from a real trot at 0.4 m/s (so stance sets, contact changes and active constraints occur as
//! in a run). Criterion gives the mean/median; the loop after it prints median and p99 per
//! call, the figures the issue asks for (thesis: QP 1–4 ms, 2 ms average).
//! `cargo bench --bench framework2`

use std::hint::black_box;
use std::time::Instant;

use argos::ctrl::{
    Controller, ForceDistribution, ForceDistributionController, ForceDistributionParams,
    ForceQpParams, LegMode, WalkCommand,
};
use argos::kin::{NUM_LEGS, Observation, RobotModel};
use argos::sim::{RobotState, Sim, SimConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;

type QpCase = ([bool; NUM_LEGS], [Vector3<f64>; NUM_LEGS], [f64; 6]);

/// Observations of 3 s of trotting after 1 s of start-up, and the QP inputs of every tick.
fn recorded_trot() -> (Vec<Observation>, Vec<QpCase>) {
    let model = RobotModel::argos().unwrap();
    let mut ctrl = ForceDistributionController::new(
        model.clone(),
        ForceDistributionParams::default(),
        WalkCommand::forward(0.4),
    )
    .unwrap();
    let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))
    .unwrap();
    let mut obs = sim.observe();
    ctrl.reset(&obs).unwrap();
    let (mut observations, mut cases) = (Vec::new(), Vec::new());
    for k in 0..4000 {
        let cmd = ctrl.update(obs.t, &obs).unwrap();
        if k >= 1000 {
            observations.push(obs);
            let tel = ctrl.telemetry().unwrap();
            let stance = tel.leg_mode.map(|m| m == LegMode::Stance);
            if stance.iter().any(|s| *s) {
                // Contact points relative to the CoM, as the controller gives them to the QP.
                let r = std::array::from_fn(|i| {
                    tel.desired_feet[i]
                        - Vector3::new(0.0, 0.0, model.legs[i].foot_radius)
                        - tel.com
                });
                cases.push((stance, r, tel.wrench));
            }
        }
        obs = sim.step(&cmd).unwrap();
    }
    (observations, cases)
}

fn percentiles(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize] * 1e6;
    (at(0.5), at(0.99))
}

fn bench(c: &mut Criterion) {
    let (observations, cases) = recorded_trot();
    let model = RobotModel::argos().unwrap();

    let mut qp = ForceDistribution::new(&model, ForceQpParams::default()).unwrap();
    let mut k = 0;
    c.bench_function("force QP (4-40), Clarabel, trot inputs", |b| {
        b.iter(|| {
            let (s, r, w) = &cases[k % cases.len()];
            k += 1;
            black_box(qp.solve(*s, r, w))
        })
    });

    let mut ctrl = ForceDistributionController::new(
        model.clone(),
        ForceDistributionParams::default(),
        WalkCommand::forward(0.4),
    )
    .unwrap();
    ctrl.reset(&observations[0]).unwrap();
    let mut k = 0;
    c.bench_function("framework-2 tick (all blocks, QP included)", |b| {
        b.iter(|| {
            let o = &observations[k % observations.len()];
            k += 1;
            black_box(ctrl.update(o.t, o).unwrap())
        })
    });

    // Per-call distribution (warm solvers: every stance set has been seen above).
    let mut qp_times = Vec::new();
    for (s, r, w) in cases.iter().cycle().take(20_000) {
        let t = Instant::now();
        black_box(qp.solve(*s, r, w));
        qp_times.push(t.elapsed().as_secs_f64());
    }
    let mut tick_times = Vec::new();
    for o in observations.iter().cycle().take(20_000) {
        let t = Instant::now();
        black_box(ctrl.update(o.t, o).unwrap());
        tick_times.push(t.elapsed().as_secs_f64());
    }
    let (qm, q99) = percentiles(qp_times);
    let (tm, t99) = percentiles(tick_times);
    println!(
        "force QP:        median {qm:6.1} µs, p99 {q99:6.1} µs (thesis: 1000–4000 µs, 2000 average)"
    );
    println!("framework-2 tick: median {tm:6.1} µs, p99 {t99:6.1} µs");
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
