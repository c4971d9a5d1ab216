//! `argos statics`, `ik`, `fk` and `model`: the robot model, its kinematics and its statics
//! (thesis 2.1, 2.2, 2.4).

use argos_kin::{RobotModel, check_finite, same_on_all_legs, solve_statics, statics as thesis};
use clap::ValueEnum;
use nalgebra::Vector3;
use serde_json::json;

use super::{CliError, deg_or, to_json};
use crate::output::{statics_json, statics_table};
use argos_kin::LegId;

/// Frame a foot position is given in.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Frame {
    /// Trunk frame (origin at the trunk CoM, x forward, y left, z up).
    Body,
    /// The leg's hip frame (origin at its abduction joint, axes parallel to the trunk).
    Hip,
}

/// The arguments of `argos statics`.
#[derive(Debug, clap::Args)]
pub struct StaticsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Hip angle of every leg \[deg\] (default: the robot's standing posture; Argos: the thesis stance, −45°).
    #[arg(long, allow_negative_numbers = true)]
    pub hip: Option<f64>,
    /// Knee angle of every leg \[deg\] (default: the standing posture; Argos: 90°).
    #[arg(long, allow_negative_numbers = true)]
    pub knee: Option<f64>,
    /// Abduction angle of every leg \[deg\] (default: the standing posture; Argos: 0°).
    #[arg(long, allow_negative_numbers = true)]
    pub abad: Option<f64>,
}

/// The arguments of `argos ik`.
#[derive(Debug, clap::Args)]
pub struct IkArgs {
    /// Leg: FL, FR, RL or RR.
    #[arg(long)]
    pub leg: LegId,
    /// Target foot centre X Y Z \[m\].
    #[arg(long, num_args = 3, allow_negative_numbers = true, value_names = ["X", "Y", "Z"])]
    pub foot: Vec<f64>,
    /// Frame of the target.
    #[arg(long, value_enum, default_value = "body")]
    pub frame: Frame,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The arguments of `argos fk`.
#[derive(Debug, clap::Args)]
pub struct FkArgs {
    /// Leg: FL, FR, RL or RR.
    #[arg(long)]
    pub leg: LegId,
    /// Joint angles ABAD HIP KNEE \[deg\].
    #[arg(long, num_args = 3, allow_negative_numbers = true, value_names = ["ABAD", "HIP", "KNEE"])]
    pub q: Vec<f64>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The arguments of `argos model`.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    /// List the robots argos knows by name (`--robot NAME`) and where each is found.
    #[arg(long)]
    pub list: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `argos statics`: Table 2-7 for the stance of the arguments (default: the thesis's).
pub fn statics(model: &RobotModel, a: &StaticsArgs) -> Result<String, CliError> {
    let q = if a.abad.is_none() && a.hip.is_none() && a.knee.is_none() {
        model.stance
    } else {
        same_on_all_legs(
            deg_or(a.abad, thesis::THESIS_STANCE_ABAD),
            deg_or(a.hip, thesis::THESIS_STANCE_HIP),
            deg_or(a.knee, thesis::THESIS_STANCE_KNEE),
        )
    };
    check_finite("stance angles", &q)?;
    let s = solve_statics(model, &q, [true; 4])?;
    if a.json {
        to_json(&statics_json(&s))
    } else {
        Ok(statics_table(&s))
    }
}

/// `argos ik`: the joint angles of a foot target.
pub fn ik(model: &RobotModel, a: &IkArgs) -> Result<String, CliError> {
    let (leg, foot) = (a.leg, &a.foot);
    check_finite("foot target", foot)?;
    let target = Vector3::new(foot[0], foot[1], foot[2]);
    let l = model.leg(leg);
    let q = match a.frame {
        Frame::Body => l.inverse_kinematics_body(&target)?,
        Frame::Hip => l.inverse_kinematics(&target)?,
    };
    if a.json {
        return to_json(&json!({
            "leg": leg.name(),
            "q_rad": {"abad": q[0], "hip": q[1], "knee": q[2]},
            "q_deg": {"abad": q[0].to_degrees(), "hip": q[1].to_degrees(), "knee": q[2].to_degrees()},
        }));
    }
    Ok(format!(
        "{leg}: abad {:.4} rad ({:.2}°), hip {:.4} rad ({:.2}°), knee {:.4} rad ({:.2}°)\n",
        q[0],
        q[0].to_degrees(),
        q[1],
        q[1].to_degrees(),
        q[2],
        q[2].to_degrees()
    ))
}

/// `argos fk`: the foot centre of given joint angles, in the hip and the body frame.
pub fn fk(model: &RobotModel, a: &FkArgs) -> Result<String, CliError> {
    let (leg, q) = (a.leg, &a.q);
    check_finite("joint angles", q)?;
    let q = Vector3::new(q[0].to_radians(), q[1].to_radians(), q[2].to_radians());
    let l = model.leg(leg);
    l.check_limits(&q)?;
    let (ph, pb) = (l.foot_position(&q), l.foot_position_body(&q));
    if a.json {
        return to_json(
            &json!({"leg": leg.name(), "foot_hip_m": [ph.x, ph.y, ph.z], "foot_body_m": [pb.x, pb.y, pb.z]}),
        );
    }
    Ok(format!(
        "{leg} foot centre: hip frame ({:.5}, {:.5}, {:.5}) m, body frame ({:.5}, {:.5}, {:.5}) m\n",
        ph.x, ph.y, ph.z, pb.x, pb.y, pb.z
    ))
}

/// `argos model`: what was detected in the URDF, leg by leg: joints and their roles, lengths,
/// masses, limits, the foot, the knee's bend and the standing posture.
pub fn model(model: &RobotModel, a: &ModelArgs) -> Result<String, CliError> {
    if a.list {
        let mut s = String::new();
        for name in argos_kin::known_robots() {
            let at = if name == argos_kin::DEFAULT_ROBOT {
                "built in (assets/argos.urdf, assets/argos.toml)".to_string()
            } else {
                argos_kin::find_robot(&name)?.display().to_string()
            };
            s.push_str(&format!("{name:<10} {at}\n"));
        }
        return Ok(s);
    }
    if a.json {
        return to_json(model);
    }
    let feet = model.foot_positions_body(&model.stance);
    let h = (0..4)
        .map(|i| model.legs[i].foot_radius - feet[i].z)
        .sum::<f64>()
        / 4.0;
    let mut s = format!(
        "{}: total mass {:.3} kg (trunk `{}` {:.3} kg); standing trunk height {:.3} m above the ground\n",
        model.name,
        model.total_mass(),
        model.trunk_link,
        model.trunk.mass,
        h
    );
    for l in &model.legs {
        let g = &l.geometry;
        s.push_str(&format!(
            "{}: hip at ({:.3}, {:.3}, {:.3}) m, leg mass {:.3} kg, l1 {:.5} m, l2 {:.5} m, l3 {:.4} m, stretched knee {:.4} rad ({:.2}°), knee bends {}, foot r {:.4} m, IK {}\n",
            l.id,
            l.hip_position.x,
            l.hip_position.y,
            l.hip_position.z,
            l.mass(),
            g.l1,
            g.l2,
            g.l3,
            g.knee_straight,
            g.knee_straight.to_degrees(),
            match l.knee_bend {
                argos_kin::KneeBend::Backward => "backward",
                argos_kin::KneeBend::Forward => "forward",
            },
            l.foot_radius,
            if g.planar { "closed form" } else { "damped Newton" },
        ));
        let zero = l.frames(&nalgebra::Vector3::zeros());
        for (k, role) in ["ab/ad", "hip", "knee"].iter().enumerate() {
            let (j, lim, axis) = (&l.joints[k], &l.limits[k], zero.joint_axes[k]);
            s.push_str(&format!(
                "    {role:<5} `{}` axis at zero angles ({:+.3}, {:+.3}, {:+.3}), limits [{:.1}°, {:.1}°], {:.1} N m, {:.1} rad/s, body `{}` {:.3} kg, stance {:.2}°\n",
                j.name,
                axis.x,
                axis.y,
                axis.z,
                lim.lower.to_degrees(),
                lim.upper.to_degrees(),
                lim.effort,
                lim.velocity,
                j.link,
                l.links[k].mass,
                model.stance[l.id.index() * 3 + k].to_degrees()
            ));
        }
    }
    Ok(s)
}
