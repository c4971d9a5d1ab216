//! The MPC controller (docs/mpc.md): Argos trots, changes to a bound and back while moving,
//! printing every 0.3 s the trunk's speed, which feet swing (w) or stand (s), and the MPC's
//! plan one step ahead against what happened.
//! `cargo run --release --example mpc_walk -- [VX] [SECONDS] [GAIT CHANGES, e.g. bound:4,trot:8]`

use argos::ctrl::{GaitChange, LegMode, MpcController, MpcParams, WalkCommand};
use argos::kin::RobotModel;
use argos::scenario::{self, Flow};
use argos::sim::{RobotState, Sim, SimConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let vx: f64 = std::env::args().nth(1).map_or(Ok(0.8), |s| s.parse())?;
    let secs: f64 = std::env::args().nth(2).map_or(Ok(12.0), |s| s.parse())?;
    let changes = std::env::args().nth(3).unwrap_or("bound:4,trot:8".into());
    let model = RobotModel::argos()?;
    let mut params = MpcParams::for_robot(&model)?;
    params.gait_changes = GaitChange::parse_list(&changes)?;
    let mut ctrl = MpcController::new(model.clone(), params, WalkCommand::forward(vx))?;
    let mut sim = Sim::new(model.clone(), SimConfig::for_robot(&model))?;
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))?;
    let mut next_print = 0.0;
    let summary = scenario::run(&mut sim, &mut ctrl, secs, |_, obs, _, c| {
        if obs.t >= next_print {
            next_print += 0.3;
            let tel = c.telemetry().expect("the MPC reports its internals");
            let legs: String = tel
                .leg_mode
                .iter()
                .map(|m| if *m == LegMode::Swing { 'w' } else { 's' })
                .collect();
            let ahead = c.prediction().map_or(f64::NAN, |p| p.states[1][2]);
            println!(
                "t {:5.2} s  v_x {:5.3} m/s  legs FL FR RL RR {}  CoM z {:.3} m (planned one step on {:.3})",
                obs.t, obs.base_linear_velocity.x, legs, tel.com.z, ahead
            );
        }
        Flow::Continue
    });
    println!(
        "mean v_x {:.3} m/s for {vx}; fell: {}; MPC: {:?}",
        summary.steady_mean_base_velocity[0], summary.fell, summary.qp
    );
    Ok(())
}
