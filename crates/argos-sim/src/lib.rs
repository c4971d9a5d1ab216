//! # argos-sim
//!
//! A Rapier-based simulator of Argos (thesis 2.5): the robot as a floating-base multibody built
//! from the [`argos_kin::RobotModel`], motor-driver actuators evaluated at the physics rate with
//! an implicit PD, compliant foot contact (2-40) with stick-slip friction, terrain, sensors with
//! optional noise, and pushes. One [`Sim::step`] advances one control period (1 ms by default)
//! and returns an [`argos_kin::Observation`].
//!
//! ```
//! use argos_kin::{JointCommand, JointTarget, RobotModel, thesis_stance};
//! use argos_sim::{Sim, SimConfig};
//! let mut sim = Sim::new(RobotModel::argos()?, SimConfig::default())?;
//! let q = thesis_stance();
//! let cmd = JointCommand { joints: std::array::from_fn(|j| JointTarget::hold(q[j], 2000.0, 50.0)) };
//! let obs = sim.step(&cmd)?;
//! assert!((obs.t - 1e-3).abs() < 1e-12);
//! # Ok::<(), argos_sim::SimError>(())
//! ```
#![warn(missing_docs)]
// Numeric loops over joints and legs index several arrays at once.
#![allow(clippy::needless_range_loop)]

pub mod config;
pub mod contact;
pub mod error;
pub mod sensors;
pub mod sim;
pub mod terrain;

pub use config::{ContactConfig, FrictionModel, FrictionPatch, NoiseConfig, Push, SimConfig};
pub use contact::{FootContactState, FootForce};
pub use error::{Result, SimError};
pub use sensors::{ImuConfig, SensorConfig};
pub use sim::{RobotState, Sim};
pub use terrain::{ContactGeometry, Terrain};
