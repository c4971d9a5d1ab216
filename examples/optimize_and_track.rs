//! Trajectory optimisation of the trot (thesis 4.4) and the plan tracked in the simulator:
//! `cargo run --release --example optimize_and_track -- 0.4`.
use argos::optimize::{optimize, track};
use argos::scenario::Flow;
use argos_ctrl::PlanTrackerParams;
use argos_kin::RobotModel;
use argos_sim::SimConfig;
use argos_to::trot::TrotSetup;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let vx: f64 = std::env::args().nth(1).map_or(Ok(0.4), |a| a.parse())?;
    let model = RobotModel::argos()?;
    let setup = TrotSetup::for_robot(&model, vx);
    let sol = optimize(
        &setup,
        false,
        argos::to::Barrier::Monotone,
        argos::to::BoundMultInit::Constant,
    )?;
    println!(
        "plan: {:?}, {} iterations, {:.1} ms, mean planned v_x {:.4} m/s",
        sol.status,
        sol.iterations,
        sol.solve_time * 1e3,
        sol.mean_vx
    );
    let mut progress = |_t: f64| Flow::Continue;
    let r = track(
        &model,
        &sol.plan,
        &setup.terrain,
        PlanTrackerParams::default(),
        None,
        SimConfig::default(),
        1.0,
        argos_kin::ARGOS_URDF,
        None,
        250.0,
        &mut progress,
    )?;
    for s in r.trace.iter().step_by(250) {
        println!(
            "t {:5.2}  planned CoM ({:6.3} {:6.3} {:6.3})  simulated ({:6.3} {:6.3} {:6.3})",
            s.t, s.planned[0], s.planned[1], s.planned[2], s.com[0], s.com[1], s.com[2]
        );
    }
    println!(
        "final CoM error {:.3} m (max {:.3} m), mean v_x {:.4} m/s, fell: {}, faults {:?}",
        r.final_error, r.max_error, r.mean_vx, r.summary.fell, r.faults
    );
    Ok(())
}
