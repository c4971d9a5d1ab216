//! Section 2.6: Argos standing in the thesis stance under the stiff PD of Table 2-6.
//! `cargo run --release -p argos-sim --example stand -- [KP KD [stiff|soft]]`
use argos_kin::{JointCommand, JointTarget, RobotModel, thesis_stance};
use argos_sim::{ContactConfig, Sim, SimConfig};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kp: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1e6);
    let kd: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1e4);
    let stiff = args.get(3).map(|s| s == "stiff").unwrap_or(true);
    let mut cfg = SimConfig::default();
    if stiff {
        cfg.contact = ContactConfig::statics_experiment();
    }
    let mut sim = Sim::new(RobotModel::argos().unwrap(), cfg).unwrap();
    let q = thesis_stance();
    let cmd = JointCommand {
        joints: std::array::from_fn(|j| JointTarget::hold(q[j], kp, kd)),
    };
    let p0 = sim.foot_positions();
    let b0 = sim.state().base_position;
    let t0 = std::time::Instant::now();
    let mut obs = sim.observe();
    for k in 0..5000 {
        obs = sim.step(&cmd).unwrap();
        if k % 500 == 499 {
            let p = sim.foot_positions();
            println!(
                "  t={:.2} foot0 slip {:.3e} {:.3e} base x {:.6} pitch {:.6}",
                obs.t,
                p[0].x - p0[0].x,
                p[0].y - p0[0].y,
                obs.base_position.x,
                obs.base_euler().y
            );
        }
        if k % 1000 == 999 || k < 3 {
            println!(
                "t={:.3} z={:.5} tau FR {:.3?} RR {:.3?} Fz {:.2} {:.2}",
                obs.t,
                obs.base_position.z,
                &obs.tau[3..6],
                &obs.tau[9..12],
                obs.foot_forces[1].z,
                obs.foot_forces[3].z
            );
        }
    }
    let el = t0.elapsed().as_secs_f64();
    let p1 = sim.foot_positions();
    let slip = (0..4)
        .map(|i| ((p1[i] - p0[i]).xy()).norm())
        .fold(0.0, f64::max);
    println!(
        "slip {:.3e} m, base drift {:.3e} m, {:.1} us/step, rtf {:.1}",
        slip,
        (obs.base_position - b0).xy().norm(),
        el / 5000.0 * 1e6,
        5.0 / el
    );
}
