//! Leg and joint identifiers, in the order of Appendix F (FL, FR, RL, RR) and chain order per leg.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use crate::KinError;

/// Number of legs.
pub const NUM_LEGS: usize = 4;
/// Actuated joints per leg (abduction, hip, knee).
pub const JOINTS_PER_LEG: usize = 3;
/// Actuated joints of the robot.
pub const NUM_JOINTS: usize = NUM_LEGS * JOINTS_PER_LEG;

/// One of the four legs. The discriminant is the leg's index everywhere in argos.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum LegId {
    /// Front left.
    FL = 0,
    /// Front right.
    FR = 1,
    /// Rear left.
    RL = 2,
    /// Rear right.
    RR = 3,
}

impl LegId {
    /// All legs in index order.
    pub const ALL: [LegId; NUM_LEGS] = [LegId::FL, LegId::FR, LegId::RL, LegId::RR];

    /// Index 0..4.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The leg with index `i`, if `i < 4`.
    pub fn from_index(i: usize) -> Option<LegId> {
        Self::ALL.get(i).copied()
    }

    /// True for the front legs.
    pub fn is_front(self) -> bool {
        matches!(self, LegId::FL | LegId::FR)
    }

    /// True for the left legs.
    pub fn is_left(self) -> bool {
        matches!(self, LegId::FL | LegId::RL)
    }

    /// +1 for left legs, −1 for right legs (the sign of the leg's lateral offset, argos y).
    pub fn side_sign(self) -> f64 {
        if self.is_left() { 1.0 } else { -1.0 }
    }

    /// The two-letter name (`"FL"`, …), also the prefix of the leg's URDF joints and links.
    pub fn name(self) -> &'static str {
        match self {
            LegId::FL => "FL",
            LegId::FR => "FR",
            LegId::RL => "RL",
            LegId::RR => "RR",
        }
    }
}

impl fmt::Display for LegId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LegId {
    type Err = KinError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_uppercase().as_str() {
            "FL" => Ok(LegId::FL),
            "FR" => Ok(LegId::FR),
            "RL" => Ok(LegId::RL),
            "RR" => Ok(LegId::RR),
            _ => Err(KinError::UnknownName {
                kind: "leg",
                name: s.to_string(),
                expected: "FL, FR, RL, RR",
            }),
        }
    }
}

/// A joint of one leg, in chain order. Thesis names: abad = th3, hip = th1, knee = th2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum LegJoint {
    /// Abduction/adduction (thesis th3), rotation about the body x axis.
    Abad = 0,
    /// Hip flexion (thesis th1).
    Hip = 1,
    /// Knee (thesis th2, the motor angle; th2eq = th2 − knee offset).
    Knee = 2,
}

impl LegJoint {
    /// All joints of a leg in chain order.
    pub const ALL: [LegJoint; JOINTS_PER_LEG] = [LegJoint::Abad, LegJoint::Hip, LegJoint::Knee];

    /// Index 0..3 within the leg.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name (`"abad"`, `"hip"`, `"knee"`), as in the URDF joint names.
    pub fn name(self) -> &'static str {
        match self {
            LegJoint::Abad => "abad",
            LegJoint::Hip => "hip",
            LegJoint::Knee => "knee",
        }
    }
}

impl fmt::Display for LegJoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One of the twelve actuated joints. Its index is `3 * leg + joint`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct JointId {
    /// The leg.
    pub leg: LegId,
    /// The joint within the leg.
    pub joint: LegJoint,
}

impl JointId {
    /// Index 0..12 into every 12-vector of argos (`3 * leg + joint`).
    pub fn index(self) -> usize {
        self.leg.index() * JOINTS_PER_LEG + self.joint.index()
    }

    /// The joint with index `i`, if `i < 12`.
    pub fn from_index(i: usize) -> Option<JointId> {
        Some(JointId {
            leg: LegId::from_index(i / JOINTS_PER_LEG)?,
            joint: LegJoint::ALL[i % JOINTS_PER_LEG],
        })
    }
}

impl fmt::Display for JointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}_{}", self.leg, self.joint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_indices_round_trip() {
        for i in 0..NUM_JOINTS {
            let j = JointId::from_index(i).unwrap();
            assert_eq!(j.index(), i);
        }
        assert!(JointId::from_index(NUM_JOINTS).is_none());
        assert_eq!(
            JointId {
                leg: LegId::RL,
                joint: LegJoint::Knee
            }
            .to_string(),
            format!("{}_{}", LegId::RL.name(), LegJoint::Knee.name()),
            "a joint id reads as its leg and its role"
        );
    }

    #[test]
    fn leg_names_parse() {
        for leg in LegId::ALL {
            assert_eq!(leg.name().parse::<LegId>().unwrap(), leg);
        }
        assert!(matches!(
            "XX".parse::<LegId>(),
            Err(KinError::UnknownName { .. })
        ));
        assert_eq!(LegId::FR.side_sign(), -1.0);
        assert!(LegId::RL.is_left() && !LegId::RL.is_front());
    }
}
