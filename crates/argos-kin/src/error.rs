//! The one error type of argos-kin.

use crate::ids::{LegId, LegJoint};
use thiserror::Error;

/// Everything that can go wrong in argos-kin. Every variant carries what a user needs to fix it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KinError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file `{path}`: {message}")]
    UrdfIo {
        /// Path given.
        path: String,
        /// Operating-system message.
        message: String,
    },
    /// The URDF text is not valid URDF/XML.
    #[error("malformed URDF: {0}")]
    UrdfParse(String),
    /// The URDF has no complete chain for a leg.
    #[error("URDF has no leg {leg}: {what} is missing")]
    UrdfMissingLeg {
        /// Leg that is missing.
        leg: LegId,
        /// The joint or link that was looked for.
        what: String,
    },
    /// A robot name that resolves to no URDF (`argos_kin::robots`).
    #[error(
        "unknown robot `{name}` (known: {known}; or give --urdf PATH, or add its folder to ARGOS_ROBOT_PATH)"
    )]
    UnknownRobot {
        /// Name given.
        name: String,
        /// The robots found.
        known: String,
    },
    /// The URDF does not describe a trunk with four legs of three revolute joints.
    #[error("not a quadruped with 3-DoF legs: {0}")]
    NotAQuadruped(String),
    /// A joint or link of the URDF is not of the form argos's leg model describes (docs/robot.md).
    #[error("URDF element `{element}` is not of the supported form: {reason}")]
    UrdfGeometry {
        /// Joint or link name.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// A number in the URDF is physically invalid (negative mass, non-finite, …).
    #[error("URDF element `{element}` has an invalid value: {reason}")]
    UrdfValue {
        /// Joint or link name.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// An inverse-kinematics target outside the leg's workspace.
    #[error(
        "foot target [{:.4}, {:.4}, {:.4}] m (hip frame) is unreachable for leg {leg}: {reason}",
        target[0], target[1], target[2]
    )]
    Unreachable {
        /// Leg.
        leg: LegId,
        /// Target in the leg's hip frame.
        target: [f64; 3],
        /// Why.
        reason: String,
    },
    /// A joint angle outside the URDF joint limits.
    #[error(
        "leg {leg} {joint} angle {angle:.4} rad ({:.2} deg) is outside its limits [{lower:.4}, {upper:.4}] rad",
        angle.to_degrees()
    )]
    JointLimit {
        /// Leg.
        leg: LegId,
        /// Joint.
        joint: LegJoint,
        /// Angle found.
        angle: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A NaN or infinite number where a finite one is required.
    #[error("non-finite input: {what} contains NaN or infinity")]
    NonFinite {
        /// Which input.
        what: String,
    },
    /// An input of the wrong length.
    #[error("{what} must have {expected} elements, got {got}")]
    WrongLength {
        /// Which input.
        what: String,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A name that is not one of the known ones.
    #[error("unknown {kind} `{name}` (expected one of {expected})")]
    UnknownName {
        /// Kind of name (leg, frame, …).
        kind: &'static str,
        /// Name given.
        name: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// The Euler-rate map (2-29) is singular at pitch = ±90°.
    #[error(
        "Euler ZYX rate map is singular at pitch {pitch:.6} rad (|cos(pitch)| < {tolerance:e})"
    )]
    EulerSingularity {
        /// Pitch angle.
        pitch: f64,
        /// Tolerance on |cos(pitch)|.
        tolerance: f64,
    },
    /// A physical model input that is out of its domain (non-positive mass or height, …).
    #[error("invalid model parameter: {0}")]
    InvalidParameter(String),
    /// No static equilibrium with non-negative normal foot forces exists.
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(String),
}

/// Result with [`KinError`].
pub type Result<T> = std::result::Result<T, KinError>;

/// Rejects NaN and infinity where numbers enter argos (bindings, CLI, configs).
pub fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(KinError::NonFinite {
            what: what.to_string(),
        })
    }
}
