//! Statics of section 2.4: foot forces and joint torques of a robot standing still.
//!
//! The trunk is level, the ground is flat and frictionless forces are assumed (the thesis's
//! assumptions): every stance foot gets a vertical ground reaction. Force and moment balance
//! about the whole robot's CoM give three equations for the stance feet's normal forces; with
//! four feet this is under-determined and argos takes the minimum-norm solution, which for a
//! left/right-symmetric stance is exactly the thesis's sagittal-symmetry solution (2-31)–(2-32).
//! Joint torques follow from (4-44), τ = G(q) − JᵀF.

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result, check_finite};
use crate::ids::{LegId, NUM_JOINTS, NUM_LEGS};
use crate::model::RobotModel;
use crate::robot::{GRAVITY, gravity_world, leg_joints, same_on_all_legs};

/// Hip angle of the thesis statics stance (2-44) \[rad\].
pub const THESIS_STANCE_HIP: f64 = -std::f64::consts::FRAC_PI_4;
/// Knee angle of the thesis statics stance (2-45) \[rad\].
pub const THESIS_STANCE_KNEE: f64 = std::f64::consts::FRAC_PI_2;
/// Abduction angle of the thesis statics stance (2-46) \[rad\].
pub const THESIS_STANCE_ABAD: f64 = 0.0;

/// Stance feet may differ in height by at most this much \[m\] for the ground to be one level plane.
pub const LEVEL_TOLERANCE: f64 = 1e-3;

/// The joint configuration of the thesis statics, (2-44)–(2-46), on all four legs.
pub fn thesis_stance() -> [f64; NUM_JOINTS] {
    same_on_all_legs(THESIS_STANCE_ABAD, THESIS_STANCE_HIP, THESIS_STANCE_KNEE)
}

/// Statics of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegStatics {
    /// Which leg.
    pub leg: LegId,
    /// Whether the foot carries load.
    pub in_stance: bool,
    /// Contact point (bottom of the foot sphere) in the trunk frame \[m\].
    pub contact_point: Vector3<f64>,
    /// Ground reaction force on the foot \[N\] (trunk = world axes, the trunk is level).
    pub force: Vector3<f64>,
    /// Joint torques (abad, hip, knee) that hold the pose \[N m\], (4-44).
    pub torques: Vector3<f64>,
}

/// Static equilibrium of the whole robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticsSolution {
    /// Per leg, in order FL, FR, RL, RR.
    pub legs: [LegStatics; NUM_LEGS],
    /// Total weight \[N\].
    pub weight: f64,
    /// Whole-robot CoM in the trunk frame \[m\].
    pub com: Vector3<f64>,
    /// Height of the trunk-frame origin above the ground \[m\].
    pub trunk_height: f64,
    /// Height of the whole-robot CoM above the ground \[m\].
    pub com_height: f64,
}

/// Solves the statics of the robot at joint configuration `q` with the feet in `stance` on
/// level ground. Errors if fewer than two feet are in stance, if the stance feet are not level,
/// or if the CoM is not above the support polygon (a foot would have to pull).
pub fn solve_statics(
    model: &RobotModel,
    q: &[f64; NUM_JOINTS],
    stance: [bool; NUM_LEGS],
) -> Result<StaticsSolution> {
    check_finite("joint angles", q)?;
    for leg in &model.legs {
        leg.check_limits(&leg_joints(q, leg.id))?;
    }
    let stance_legs: Vec<usize> = (0..NUM_LEGS).filter(|&i| stance[i]).collect();
    if stance_legs.len() < 2 {
        return Err(KinError::NoEquilibrium(format!(
            "{} foot in stance: at least two are needed (three for a general CoM)",
            stance_legs.len()
        )));
    }
    let feet = model.foot_positions_body(q);
    let contacts: [Vector3<f64>; NUM_LEGS] =
        std::array::from_fn(|i| feet[i] - Vector3::new(0.0, 0.0, model.legs[i].foot_radius));
    let z_min = stance_legs
        .iter()
        .map(|&i| contacts[i].z)
        .fold(f64::INFINITY, f64::min);
    let z_max = stance_legs
        .iter()
        .map(|&i| contacts[i].z)
        .fold(f64::NEG_INFINITY, f64::max);
    if z_max - z_min > LEVEL_TOLERANCE {
        return Err(KinError::NoEquilibrium(format!(
            "stance feet differ in height by {:.4} m (> {LEVEL_TOLERANCE} m): not on one level ground",
            z_max - z_min
        )));
    }
    let ground_z =
        stance_legs.iter().map(|&i| contacts[i].z).sum::<f64>() / stance_legs.len() as f64;
    let whole = model.composite_inertial(q);
    let weight = whole.mass * GRAVITY;
    let c = whole.com;

    // Force balance and moments about the CoM: A f = [W, 0, 0].
    let n = stance_legs.len();
    let a = DMatrix::from_fn(3, n, |r, k| {
        let p = contacts[stance_legs[k]];
        match r {
            0 => 1.0,
            1 => p.x - c.x,
            _ => p.y - c.y,
        }
    });
    let b = DVector::from_vec(vec![weight, 0.0, 0.0]);
    let pinv = a
        .clone()
        .pseudo_inverse(1e-12)
        .map_err(|e| KinError::NoEquilibrium(e.to_string()))?;
    let f = &pinv * &b;
    let residual = (&a * &f - &b).norm();
    if residual > 1e-9 * weight {
        return Err(KinError::NoEquilibrium(format!(
            "the CoM ({:.4}, {:.4}) m is not above the line through the stance feet",
            c.x, c.y
        )));
    }
    if let Some(k) = (0..n).find(|&k| f[k] < -1e-9 * weight) {
        return Err(KinError::NoEquilibrium(format!(
            "the CoM ({:.4}, {:.4}) m is outside the support polygon: leg {} would have to pull with {:.2} N",
            c.x,
            c.y,
            LegId::ALL[stance_legs[k]],
            -f[k]
        )));
    }

    let mut normal = [0.0; NUM_LEGS];
    for (k, &i) in stance_legs.iter().enumerate() {
        normal[i] = f[k].max(0.0);
    }
    let g = gravity_world();
    let legs = std::array::from_fn(|i| {
        let leg = &model.legs[i];
        let force = Vector3::new(0.0, 0.0, normal[i]);
        LegStatics {
            leg: leg.id,
            in_stance: stance[i],
            contact_point: contacts[i],
            force,
            torques: leg.stance_torques(&leg_joints(q, leg.id), &g, &force),
        }
    });
    Ok(StaticsSolution {
        legs,
        weight,
        com: c,
        trunk_height: -ground_z,
        com_height: c.z - ground_z,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_stance_is_argos_s_standing_posture() {
        // (2-44)–(2-46) are written here and in assets/argos.toml: they must agree.
        assert_eq!(crate::RobotModel::argos().unwrap().stance, thesis_stance());
    }

    #[test]
    fn forces_balance_the_weight_and_moments() {
        let model = RobotModel::argos().unwrap();
        let s = solve_statics(&model, &thesis_stance(), [true; 4]).unwrap();
        let total: f64 = s.legs.iter().map(|l| l.force.z).sum();
        assert!((total - s.weight).abs() < 1e-9);
        let mx: f64 = s
            .legs
            .iter()
            .map(|l| l.force.z * (l.contact_point.y - s.com.y))
            .sum();
        let my: f64 = s
            .legs
            .iter()
            .map(|l| l.force.z * (l.contact_point.x - s.com.x))
            .sum();
        assert!(mx.abs() < 1e-9 && my.abs() < 1e-9);
        // Symmetric left/right.
        assert!((s.legs[0].force.z - s.legs[1].force.z).abs() < 1e-9);
        assert!((s.legs[0].torques - s.legs[1].torques).norm() < 1e-9);
    }

    #[test]
    fn three_legs_and_impossible_stances() {
        let model = RobotModel::argos().unwrap();
        let q = thesis_stance();
        // Three legs: determinate. The legs put the CoM 6 cm behind the trunk origin, so it lies
        // inside the triangle FL-RL-RR but outside FL-FR-RL (behind the FR-RL diagonal).
        let s = solve_statics(&model, &q, [true, false, true, true]).unwrap();
        assert_eq!(s.legs[1].force.z, 0.0);
        assert!(matches!(
            solve_statics(&model, &q, [true, true, true, false]),
            Err(KinError::NoEquilibrium(_))
        ));
        assert!(s.legs.iter().all(|l| l.force.z >= 0.0));
        // Two front legs: the CoM is behind them.
        assert!(matches!(
            solve_statics(&model, &q, [true, true, false, false]),
            Err(KinError::NoEquilibrium(_))
        ));
        assert!(matches!(
            solve_statics(&model, &q, [true, false, false, false]),
            Err(KinError::NoEquilibrium(_))
        ));
        let mut bad = q;
        bad[4] = f64::NAN;
        assert!(matches!(
            solve_statics(&model, &bad, [true; 4]),
            Err(KinError::NonFinite { .. })
        ));
        let mut uneven = q;
        uneven[5] += 0.3;
        assert!(matches!(
            solve_statics(&model, &uneven, [true; 4]),
            Err(KinError::NoEquilibrium(_))
        ));
    }
}
