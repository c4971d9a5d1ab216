//! # argos
//!
//! Optimisation-based motion planning and control of the Argos quadruped. This root crate is the
//! facade over the workspace crates and holds the command-line interface (`argos` binary).
//!
//! - [`kin`] (`argos-kin`): the robot model from `assets/argos.urdf`, leg kinematics, frames,
//!   SRBD/LIPM models, statics, the robot interface types.
//!
//! The simulator (`argos-sim`), the controllers (`argos-ctrl`) and the trajectory optimisation
//! (`argos-to`) follow in their own issues.
#![warn(missing_docs)]

pub use argos_kin as kin;

pub mod cli;
pub mod output;
