//! Framework 2 of the thesis (4.3): Argos trotting by optimal force distribution (virtual model,
//! Clarabel QP, (4-44) torques), printing the trunk state and leg modes (w swing, s stance,
//! r recovery) twice a second, the summary, where the feet landed against the planned
//! footholds and how the vertical force was shared.
//! `cargo run --release --example force_distribution_walk -- [VX] [SECONDS] [VY] [YAW_RATE] [PARAMS.toml]`

use argos::ctrl::{ForceDistributionController, ForceDistributionParams, LegMode, WalkCommand};
use argos::kin::RobotModel;
use argos::scenario::{self, Flow};
use argos::sim::{RobotState, Sim, SimConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: f64| -> Result<f64, std::num::ParseFloatError> {
        std::env::args().nth(i).map_or(Ok(default), |s| s.parse())
    };
    let (vx, secs, vy, yaw_rate) = (arg(1, 0.4)?, arg(2, 10.0)?, arg(3, 0.0)?, arg(4, 0.0)?);
    let model = RobotModel::argos()?;
    let command = WalkCommand { vx, vy, yaw_rate };
    let params: ForceDistributionParams = match std::env::args().nth(5) {
        Some(path) => toml::from_str(&std::fs::read_to_string(path)?)?,
        None => ForceDistributionParams::default(),
    };
    let mut ctrl = ForceDistributionController::new(model.clone(), params, command)?;
    let mut sim = Sim::new(model.clone(), SimConfig::default())?;
    sim.reset(&RobotState::standing(
        &model,
        ctrl.initial_joint_angles(),
        0.0,
        0.0,
    ))?;
    let (mut fm, mut fq, mut fsw, mut n) = (0.0, 0.0, 0.0, 0.0);
    let mut prev: Option<argos::ctrl::Telemetry> = None;
    let mut land_err = Vec::new();
    let summary = scenario::run(&mut sim, &mut ctrl, secs, |_, obs, _, ctrl| {
        let tel = ctrl.telemetry();
        if let (Some(t), Some(p)) = (tel, prev.as_ref()) {
            for i in 0..4 {
                if p.leg_mode[i] == LegMode::Swing && t.leg_mode[i] != LegMode::Swing {
                    land_err.push((t.footholds[i] - p.footholds[i]).xy());
                }
            }
        }
        prev = tel.copied();
        if let Some(t) = tel {
            n += 1.0;
            for i in 0..4 {
                fq += t.qp_forces[i].z;
                match t.leg_mode[i] {
                    LegMode::Stance => fm += t.measured_forces[i].z,
                    _ => fsw += t.measured_forces[i].z,
                }
            }
        }
        if ((obs.t * 1000.0).round() as u64).is_multiple_of(500) {
            let e = obs.base_euler();
            let modes: String = tel
                .map(|t| {
                    t.leg_mode
                        .iter()
                        .map(|m| match m {
                            LegMode::Swing => 'w',
                            LegMode::Stance => 's',
                            LegMode::Recovery => 'r',
                        })
                        .collect()
                })
                .unwrap_or_default();
            println!(
                "t {:5.2} x {:7.3} y {:6.3} z {:.3} v ({:6.3}, {:6.3}) roll {:6.2}° pitch {:6.2}° yaw {:7.2}° legs {modes} CoM z {:.3} (desired {:.3}) F_z {:.0} N",
                obs.t,
                obs.base_position.x,
                obs.base_position.y,
                obs.base_position.z,
                obs.base_linear_velocity.x,
                obs.base_linear_velocity.y,
                e.x.to_degrees(),
                e.y.to_degrees(),
                e.z.to_degrees(),
                tel.map_or(0.0, |t| t.com.z),
                tel.map_or(0.0, |t| t.desired_com.z),
                tel.map_or(0.0, |t| t.wrench[2]),
            );
        }
        Flow::Continue
    });
    println!("{}", serde_json::to_string_pretty(&summary)?);
    println!(
        "mean vertical force [N]: QP {:.1}, measured on force-controlled feet {:.1}, on the others {:.1}",
        fq / n,
        fm / n,
        fsw / n
    );
    let k = land_err.len().max(1) as f64;
    let mean: nalgebra::Vector2<f64> = land_err.iter().sum::<nalgebra::Vector2<f64>>() / k;
    println!(
        "touch-downs {}: mean landing error (measured − planned) x {:.3} y {:.3} m",
        land_err.len(),
        mean.x,
        mean.y
    );
    println!(
        "IK faults {}, contact-loss recoveries {}",
        ctrl.ik_faults(),
        ctrl.recoveries()
    );
    Ok(())
}
