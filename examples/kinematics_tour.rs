//! A tour of argos-kin: load Argos, stand it in the thesis stance and the walking stance of
//! Table 4-3, print foot positions, statics, the SRBD inertia, and an IK round trip.
//!
//! `cargo run --release --example kinematics_tour`

use argos::kin::{
    BasePose, LegId, RobotModel, Srbd, leg_joints, same_on_all_legs, solve_statics, thesis_stance,
};
use nalgebra::Vector3;

fn main() -> Result<(), argos::kin::KinError> {
    let model = RobotModel::argos()?;
    println!("{}: {:.2} kg", model.name, model.total_mass());

    // Statics of section 2.4.
    let s = solve_statics(&model, &thesis_stance(), [true; 4])?;
    print!("{}", argos::output::statics_table(&s));

    // The walking stance of Table 4-3 (hip −36°, knee 72°).
    let q = same_on_all_legs(0.0, (-36f64).to_radians(), 72f64.to_radians());
    let walk = solve_statics(&model, &q, [true; 4])?;
    println!(
        "Table 4-3 stance: trunk height {:.4} m, whole-robot CoM height {:.4} m",
        walk.trunk_height, walk.com_height
    );
    for leg in LegId::ALL {
        let p = model.leg(leg).foot_position_body(&leg_joints(&q, leg));
        println!(
            "  {leg} foot centre in trunk frame: ({:+.4}, {:+.4}, {:+.4}) m",
            p.x, p.y, p.z
        );
    }
    let srbd = Srbd::from_robot(&model, &q)?;
    println!(
        "SRBD at the Table 4-3 stance: m = {:.2} kg, I [kg m²] =\n{:.4}",
        srbd.mass, srbd.inertia
    );

    // Feet in the world for a pitched, yawed trunk.
    let pose = BasePose::new(
        Vector3::new(1.0, 0.5, walk.trunk_height),
        Vector3::new(0.0, 0.05, 0.3),
    );
    for (leg, p) in LegId::ALL.iter().zip(model.foot_positions_world(&pose, &q)) {
        println!(
            "  {leg} foot in world: ({:+.4}, {:+.4}, {:+.4}) m",
            p.x, p.y, p.z
        );
    }

    // IK round trip and a typed error.
    let fl = model.leg(LegId::FL);
    let target = Vector3::new(0.45, 0.25, -0.85);
    let qik = fl.inverse_kinematics_body(&target)?;
    println!(
        "IK FL -> {:.4?} rad, FK error {:.2e} m",
        qik.as_slice(),
        (fl.foot_position_body(&qik) - target).norm()
    );
    match fl.inverse_kinematics_body(&Vector3::new(0.45, 0.25, -1.6)) {
        Err(e) => println!("unreachable target: {e}"),
        Ok(q) => println!("unexpected solution {q:?}"),
    }
    Ok(())
}
