//! Dynamic similarity between two robots: how a controller's parameters, tuned for one
//! quadruped, carry over to another.
//!
//! Two robots of the same shape whose legs differ in length by λ and whose masses differ by μ
//! move alike under gravity when time is scaled by √λ (equal Froude numbers v²/(g l)): a gait
//! period, a swing time and a speed carry over as τ = √λ, √λ and √λ, a force as μ, a torque as
//! μ λ, an inertia as μ λ². A gain carries over as the quantity it maps to over the one it maps
//! from: a joint stiffness (N m/rad) as μ λ, a joint damping (N m s/rad) as μ λ τ, a Cartesian
//! stiffness (N/m) as μ / λ. Robots are not exactly similar (mass distributions differ), so these
//! are starting values, each overridable where it is used.
//!
//! The length is the leg's thigh plus calf (l1 + l2, averaged over the legs), the mass the whole
//! robot's.

use serde::{Deserialize, Serialize};

use crate::model::RobotModel;

/// The scale factors from a reference robot to another.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Similarity {
    /// Length ratio λ = (l1 + l2) / (l1 + l2)_ref.
    pub length: f64,
    /// Mass ratio μ = m / m_ref.
    pub mass: f64,
}

impl Similarity {
    /// The identity (a robot to itself).
    pub const IDENTITY: Similarity = Similarity {
        length: 1.0,
        mass: 1.0,
    };

    /// The leg length of `model` that the length ratio compares: thigh plus calf, averaged over
    /// the four legs \[m\].
    pub fn leg_length(model: &RobotModel) -> f64 {
        model.legs.iter().map(|l| l.l1() + l.l2()).sum::<f64>() / model.legs.len() as f64
    }

    /// From `reference` to `model`.
    pub fn between(reference: &RobotModel, model: &RobotModel) -> Similarity {
        Similarity {
            length: Self::leg_length(model) / Self::leg_length(reference),
            mass: model.total_mass() / reference.total_mass(),
        }
    }

    /// Time ratio √λ (periods, durations).
    pub fn time(&self) -> f64 {
        self.length.sqrt()
    }

    /// Speed ratio λ / τ = √λ.
    pub fn speed(&self) -> f64 {
        self.length / self.time()
    }

    /// Angular rate ratio 1 / τ.
    pub fn rate(&self) -> f64 {
        1.0 / self.time()
    }

    /// Force ratio μ.
    pub fn force(&self) -> f64 {
        self.mass
    }

    /// Torque ratio μ λ (also a joint or rotational stiffness, N m/rad).
    pub fn torque(&self) -> f64 {
        self.mass * self.length
    }

    /// Rotational damping ratio μ λ τ (N m s/rad).
    pub fn rotational_damping(&self) -> f64 {
        self.torque() * self.time()
    }

    /// Cartesian stiffness ratio μ / λ (N/m).
    pub fn linear_stiffness(&self) -> f64 {
        self.mass / self.length
    }

    /// Cartesian damping ratio μ τ / λ (N s/m).
    pub fn linear_damping(&self) -> f64 {
        self.linear_stiffness() * self.time()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_is_similar_to_itself_and_the_ratios_compose() {
        let argos = RobotModel::argos().unwrap();
        let s = Similarity::between(&argos, &argos);
        assert_eq!(s, Similarity::IDENTITY);
        // Thigh and calf of Argos: l1 = 0.45034 m, l2 = 0.61763 m (2-6)–(2-8).
        assert!((Similarity::leg_length(&argos) - (0.45034 + 0.61763)).abs() < 1e-4);
        let t = Similarity {
            length: 0.25,
            mass: 0.5,
        };
        assert_eq!(t.time(), 0.5);
        assert_eq!(t.speed(), 0.5);
        assert_eq!(t.rate(), 2.0);
        assert_eq!(t.torque(), 0.125);
        assert_eq!(t.rotational_damping(), 0.0625);
        assert_eq!(t.linear_stiffness(), 2.0);
        assert_eq!(t.linear_damping(), 1.0);
        // Equal Froude numbers: v² / (g l) is unchanged by the speed and length ratios.
        assert!((t.speed().powi(2) / t.length - 1.0).abs() < 1e-15);
    }
}
