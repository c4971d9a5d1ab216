//! The Rust API end to end, as a robotics user scripts it: load Argos from its URDF, check a
//! foot target by IK, walk 10 s with framework 2 (thesis 4.3) recording to MCAP, make the
//! report of that run, optimise a trot (thesis 4.4), track the plan in the simulator (recorded
//! too) and report it. Everything lands in one directory.
//!
//! `cargo run --release --example end_to_end -- [OUT_DIR] [VX]`

use std::path::PathBuf;

use argos::ctrl::{PlanTrackerParams, WalkCommand};
use argos::kin::{LegId, RobotModel};
use argos::optimize::{optimize, track};
use argos::report::report;
use argos::scenario::Flow;
use argos::sim::SimConfig;
use argos::walk::{WalkSetup, walk};
use argos_to::trot::TrotSetup;
use nalgebra::Vector3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "argos-e2e".into()),
    );
    let vx: f64 = std::env::args().nth(2).map_or(Ok(0.4), |a| a.parse())?;
    std::fs::create_dir_all(&dir)?;

    // 1. The robot model and its kinematics.
    let model = RobotModel::argos()?;
    let leg = model.leg(LegId::FL);
    let target = Vector3::new(0.45, 0.25, -0.85);
    let q = leg.inverse_kinematics_body(&target)?;
    let back = leg.foot_position_body(&q);
    println!(
        "model: {:.1} kg; FL foot at {:?} m (trunk frame) by IK q = [{:.3}, {:.3}, {:.3}] rad, FK error {:.1e} m",
        model.total_mass(),
        target.as_slice(),
        q[0],
        q[1],
        q[2],
        (back - target).norm()
    );

    // 2. Framework 2 walks at vx for 10 s, recorded; then its report.
    let mcap = dir.join("walk.mcap");
    let setup = WalkSetup::force_distribution(
        WalkCommand {
            vx,
            vy: 0.0,
            yaw_rate: 0.0,
        },
        10.0,
    );
    let mut go_on = |_t: f64| Flow::Continue;
    let w = walk(
        &model,
        &setup,
        argos::kin::ARGOS_URDF,
        Some(&mcap),
        250.0,
        &mut go_on,
    )?;
    println!(
        "walk: mean v_x {:.3} m/s (command {vx}), fell {}, QP median {:.1} µs",
        w.summary.steady_mean_base_velocity[0],
        w.summary.fell,
        w.summary.qp.as_ref().map_or(f64::NAN, |q| q.median_us)
    );
    let rep = report(&mcap, &dir.join("walk_report"), None)?;
    println!(
        "report: {} figures, {}",
        rep.figures.len(),
        rep.index_html.display()
    );

    // 3. Optimise a trot at vx and track it, recorded; then its report.
    let trot = TrotSetup::for_robot(&model, vx);
    let sol = optimize(
        &trot,
        false,
        argos::to::Barrier::Monotone,
        argos::to::BoundMultInit::Constant,
    )?;
    println!(
        "plan: {:?} in {} iterations, {:.0} ms, mean planned v_x {:.3} m/s",
        sol.status,
        sol.iterations,
        sol.solve_time * 1e3,
        sol.mean_vx
    );
    let tracked_mcap = dir.join("track.mcap");
    let r = track(
        &model,
        &sol.plan,
        &trot.terrain,
        PlanTrackerParams::default(),
        None,
        SimConfig::default(),
        1.0,
        argos::kin::ARGOS_URDF,
        Some(&tracked_mcap),
        250.0,
        &mut go_on,
    )?;
    println!(
        "tracked: final CoM error {:.3} m, mean v_x {:.3} m/s, fell {}",
        r.final_error, r.mean_vx, r.summary.fell
    );
    let rep = report(&tracked_mcap, &dir.join("track_report"), None)?;
    println!(
        "report: {} figures, {}",
        rep.figures.len(),
        rep.index_html.display()
    );
    Ok(())
}
