//! One 1 ms control period of the full robot: standing (four feet loaded) and a trotting contact
//! pattern (diagonal pairs alternating every 0.4 s), default contact and actuator models.
//!
//! `cargo bench -p argos-sim --bench sim_step`; real-time factor = 1 ms / time per step.

use argos_kin::{JointCommand, JointTarget, RobotModel, thesis_stance};
use argos_sim::{Sim, SimConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn hold(q: &[f64; 12]) -> JointCommand {
    JointCommand {
        joints: std::array::from_fn(|j| JointTarget::hold(q[j], 1e6, 1e4)),
    }
}

fn bench(c: &mut Criterion) {
    let model = RobotModel::argos().unwrap();
    let q = thesis_stance();
    let mut g = c.benchmark_group("sim_control_period");
    g.bench_function("standing", |b| {
        let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
        let cmd = hold(&q);
        for _ in 0..500 {
            sim.step(&cmd).unwrap();
        }
        b.iter(|| black_box(sim.step(&cmd).unwrap()))
    });
    g.bench_function("trot_contact_pattern", |b| {
        let mut sim = Sim::new(model.clone(), SimConfig::default()).unwrap();
        // Lift one diagonal pair (FL, RR) or the other (FR, RL) by bending hip and knee.
        let lifted = |pair: usize| {
            let mut qq = q;
            for leg in if pair == 0 { [0usize, 3] } else { [1, 2] } {
                qq[leg * 3 + 1] += 0.25;
                qq[leg * 3 + 2] += 0.5;
            }
            hold(&qq)
        };
        let cmds = [lifted(0), lifted(1)];
        let mut k = 0usize;
        b.iter(|| {
            let cmd = &cmds[(k / 400) % 2];
            k += 1;
            black_box(sim.step(cmd).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
