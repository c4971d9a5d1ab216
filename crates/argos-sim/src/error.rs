//! The one error type of argos-sim.

use argos_kin::KinError;
use thiserror::Error;

/// What can go wrong building or stepping the simulator. After any error from
/// [`crate::Sim::step`] the simulator keeps its last valid state.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// From the robot model (URDF, kinematics).
    #[error(transparent)]
    Kin(#[from] KinError),
    /// A configuration value outside its physical domain.
    #[error("invalid simulator configuration: {field}: {reason}")]
    Config {
        /// The offending field, as a TOML path.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A TOML configuration that does not parse.
    #[error("cannot parse simulator configuration: {0}")]
    ConfigParse(String),
    /// A joint command that cannot be executed (NaN, negative gain, …).
    #[error("rejected joint command: {0}")]
    Command(String),
    /// An initial state that cannot be set (NaN, joint outside its limits, …).
    #[error("invalid initial state: {0}")]
    State(String),
    /// The physics produced a non-finite state: the step was undone.
    #[error("simulation diverged at t = {t:.4} s: {what}")]
    Diverged {
        /// Time of the failed step.
        t: f64,
        /// What became non-finite.
        what: String,
    },
}

/// Result with [`SimError`].
pub type Result<T> = std::result::Result<T, SimError>;
