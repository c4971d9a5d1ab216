//! # argos-kin
//!
//! The Argos robot model and the mathematics every other argos crate builds on:
//!
//! - [`RobotModel`]: trunk and legs loaded from `assets/argos.urdf` (or any URDF of the same
//!   structure), the single source of every mass, length and limit;
//! - leg kinematics of thesis 2.2 on [`LegModel`]: forward kinematics, Jacobian, J̇q̇, inverse
//!   kinematics, gravity and stance torques (4-44)–(4-48);
//! - [`robot`]: whole-robot kinematics on [`RobotModel`] (all feet, CoM, composite inertia,
//!   gravity torques), [`GRAVITY`] and the joint-vector helpers;
//! - [`frames`]: Euler ZYX body ⇄ world transforms and the Euler-rate map (2-29);
//! - [`srbd`]: single-rigid-body dynamics (2-25)–(2-29) with analytic Jacobians; [`lipm`]: (2-30);
//! - [`statics`]: the static stance of section 2.4 (Table 2-7);
//! - [`interface`]: [`Observation`] and [`JointCommand`], the robot interface.
//!
//! Conventions (docs/conventions.md): world x forward, y left, z up; legs FL, FR, RL, RR; joints
//! per leg abad, hip, knee with the thesis's zeros and signs; SI units and radians.
//!
//! ```
//! use argos_kin::{RobotModel, LegId, statics};
//! let model = RobotModel::argos()?;
//! let s = statics::solve_statics(&model, &statics::thesis_stance(), [true; 4])?;
//! assert!((s.legs[LegId::FR.index()].force.z - 106.2).abs() < 0.5);
//! let leg = model.leg(LegId::FL);
//! let q = leg.inverse_kinematics(&nalgebra::Vector3::new(0.0, 0.23, -0.9))?;
//! assert!((leg.foot_position(&q) - nalgebra::Vector3::new(0.0, 0.23, -0.9)).norm() < 1e-12);
//! # Ok::<(), argos_kin::KinError>(())
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod frames;
pub mod ids;
pub mod ik;
pub mod interface;
pub mod leg;
pub mod lipm;
pub mod model;
pub mod overrides;
pub mod robot;
pub mod robots;
pub mod similarity;
pub mod srbd;
pub mod statics;
pub mod thesis;
mod urdf;

pub use error::{KinError, Result, check_finite};
pub use frames::BasePose;
pub use ids::{JOINTS_PER_LEG, JointId, LegId, LegJoint, NUM_JOINTS, NUM_LEGS};
pub use interface::{ImuSample, JointCommand, JointTarget, Observation};
pub use leg::LegFrames;
pub use lipm::Lipm;
pub use model::{
    ARGOS_TOML, ARGOS_URDF, Body, ChainJoint, Inertial, JointLimits, KneeBend, LegGeometry,
    LegModel, LinkVisual, RobotModel, VisualShape,
};
pub use overrides::{LegOverride, RobotOverrides, StanceOverride};
pub use robot::{GRAVITY, gravity_world, leg_joints, same_on_all_legs};
pub use robots::{DEFAULT_ROBOT, find_robot, known_robots};
pub use similarity::Similarity;
pub use srbd::{FootStack, Mat12, Srbd, SrbdJacobians, SrbdState};
pub use statics::{LegStatics, StaticsSolution, solve_statics, thesis_stance};
