//! Framework 1 of the thesis (4.2): Argos trotting with toe trajectories and joint PD.
//! `cargo run --release --example toe_trajectory_walk -- [SECONDS]`

use argos::ctrl::{ToeTrajectoryController, ToeTrajectoryParams};
use argos::kin::RobotModel;
use argos::scenario::{self, Flow};
use argos::sim::{ContactConfig, RobotState, Sim, SimConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let secs: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(20.0);
    let model = RobotModel::argos()?;
    // Section 4.2.3: ground k = 1e4 N/m, b = 1e3 N s/m.
    let cfg = SimConfig {
        contact: ContactConfig {
            damping: 1e3,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut ctrl = ToeTrajectoryController::new(model.clone(), ToeTrajectoryParams::default())?;
    let mut sim = Sim::new(model.clone(), cfg)?;
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))?;
    let mut x_at_5 = None;
    let mut max_roll: f64 = 0.0;
    let mut min_z = f64::INFINITY;
    let summary = scenario::run(&mut sim, &mut ctrl, secs, |_, obs, _, _| {
        if obs.t >= 5.0 && x_at_5.is_none() {
            x_at_5 = Some(obs.base_position.x);
        }
        if obs.t > 1.0 {
            max_roll = max_roll.max(obs.base_euler().x.abs());
        }
        min_z = min_z.min(obs.base_position.z);
        if ((obs.t * 1000.0).round() as u64).is_multiple_of(1000) {
            let e = obs.base_euler();
            println!(
                "t {:5.1} x {:7.3} z {:.3} vx {:6.3} roll {:6.2}° pitch {:6.2}° yaw {:6.2}°",
                obs.t,
                obs.base_position.x,
                obs.base_position.z,
                obs.base_linear_velocity.x,
                e.x.to_degrees(),
                e.y.to_degrees(),
                e.z.to_degrees()
            );
        }
        Flow::Continue
    });
    let v = (summary.final_base_position[0] - x_at_5.unwrap_or(0.0)) / (secs - 5.0);
    println!(
        "mean vx over [5, {secs}] s: {v:.3} m/s, max |roll| {:.2}°, min trunk height {min_z:.3} m, {:?}, {:.1}x real time",
        max_roll.to_degrees(),
        summary.stop,
        summary.real_time_factor
    );
    Ok(())
}
