//! The convex MPC's QP (10 steps of 30 ms, 12 states, 12 forces, 24 inequalities per step) as
//! the MPC solves it in a trot: the QPs of 2 s of a 1 m/s trot on Argos, recorded, then solved
//! again by argos's Riccati interior point (cold, and warm from the previous tick's shifted
//! solution as in the controller) and by Clarabel on the same problem in this process; the
//! horizons 10, 20 and 40 for the cost against the horizon. Prints median and p99 per solve and
//! the ratios. `cargo bench --bench mpc`

use std::hint::black_box;
use std::time::Instant;

use argos::ctrl::mpc::ClarabelQp;
use argos::ctrl::{Controller, MpcController, MpcParams, WalkCommand};
use argos::kin::RobotModel;
use argos::sim::{RobotState, Sim, SimConfig};
use argos::to::ocp_qp::{OcpQp, QpOptions, RiccatiQp};
use criterion::{Criterion, criterion_group, criterion_main};

/// The MPC's QPs of `seconds` of trotting at 1 m/s after 1 s of start-up, one per MPC update.
fn recorded_qps(horizon: usize, seconds: f64) -> Vec<OcpQp> {
    let model = RobotModel::argos().unwrap();
    let mut params = MpcParams::for_robot(&model).unwrap();
    params.mpc.horizon = horizon;
    let mut ctrl = MpcController::new(model.clone(), params, WalkCommand::forward(1.0)).unwrap();
    let mut sim = Sim::new(model.clone(), SimConfig::for_robot(&model)).unwrap();
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))
    .unwrap();
    let mut obs = sim.observe();
    ctrl.reset(&obs).unwrap();
    let mut out = Vec::new();
    let dt = SimConfig::for_robot(&model).control_period;
    let steps = ((1.0 + seconds) / dt) as usize;
    for k in 0..steps {
        let cmd = ctrl.update(obs.t, &obs).unwrap();
        if k as f64 * dt >= 1.0 && ctrl.telemetry().and_then(|t| t.qp).is_some() {
            out.push(ctrl.mpc().qp().clone());
        }
        obs = sim.step(&cmd).unwrap();
    }
    out
}

/// Median and 99th percentile of `times` \[µs\].
fn stats(times: &mut [f64]) -> (f64, f64) {
    times.sort_by(f64::total_cmp);
    let pick = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
    (pick(0.5) * 1e6, pick(0.99) * 1e6)
}

fn time_riccati(qps: &[OcpQp], warm: bool) -> (Vec<f64>, usize) {
    let options = QpOptions {
        tol: 1e-6,
        max_iter: 40,
        ..QpOptions::default()
    };
    let mut solver = RiccatiQp::new(&qps[0], options).unwrap();
    let mut times = Vec::new();
    let mut iterations = 0;
    for (k, qp) in qps.iter().enumerate() {
        let start = Instant::now();
        let sol = if warm && k > 0 {
            solver.shift();
            solver.solve_warm(qp, 1e-2)
        } else {
            solver.solve(qp)
        }
        .unwrap();
        times.push(start.elapsed().as_secs_f64());
        assert_eq!(sol.status, argos::to::ocp_qp::QpStatus::Solved);
        iterations = iterations.max(sol.iterations);
        black_box(solver.u(0));
    }
    (times, iterations)
}

fn time_clarabel(qps: &[OcpQp]) -> (Vec<f64>, u32) {
    // Clarabel's defaults (gap 1e-8, feasibility 1e-8): at least the accuracy of argos's solve
    // (1e-6 scaled residuals, as the MPC runs it). Its set-up is timed too: the MPC's matrices
    // change every tick.
    let mut times = Vec::new();
    let mut iterations = 0;
    for qp in qps {
        let start = Instant::now();
        let sol = ClarabelQp::new(qp, None).unwrap().solve();
        times.push(start.elapsed().as_secs_f64());
        assert!(sol.solved);
        iterations = iterations.max(sol.iterations);
        black_box(&sol.z);
    }
    (times, iterations)
}

fn bench(c: &mut Criterion) {
    let qps = recorded_qps(10, 2.0);
    let mut g = c.benchmark_group("mpc_qp_10_steps");
    g.bench_function("riccati_cold", |b| {
        let mut solver = RiccatiQp::new(
            &qps[0],
            QpOptions {
                tol: 1e-6,
                ..QpOptions::default()
            },
        )
        .unwrap();
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % qps.len();
            black_box(solver.solve(&qps[k]).unwrap())
        })
    });
    g.finish();

    println!("\nThe MPC's QP, {} recorded trot ticks (1 m/s):", qps.len());
    let (mut cold, it_cold) = time_riccati(&qps, false);
    let (mut warm, it_warm) = time_riccati(&qps, true);
    let (mut cl, it_cl) = time_clarabel(&qps);
    let (cm, cp) = stats(&mut cold);
    let (wm, wp) = stats(&mut warm);
    let (lm, lp) = stats(&mut cl);
    println!(
        "  argos Riccati IPM, cold: median {cm:.1} µs, p99 {cp:.1} µs, ≤ {it_cold} iterations"
    );
    println!(
        "  argos Riccati IPM, warm: median {wm:.1} µs, p99 {wp:.1} µs, ≤ {it_warm} iterations"
    );
    println!(
        "  Clarabel (sparse IPM, set-up included as the MPC would need it): median {lm:.1} µs, p99 {lp:.1} µs, ≤ {it_cl} iterations"
    );
    println!("  ratio Clarabel / argos warm: {:.1}×", lm / wm);
    println!("\nCost against the horizon (warm, median per solve):");
    for n in [10, 20, 40] {
        let qps = recorded_qps(n, 1.0);
        let (mut t, it) = time_riccati(&qps, true);
        let (m, _) = stats(&mut t);
        println!(
            "  N = {n:>2}: {m:7.1} µs, {:.2} µs per step, ≤ {it} iterations",
            m / n as f64
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
