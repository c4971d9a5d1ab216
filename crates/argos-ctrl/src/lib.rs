//! # argos-ctrl
//!
//! Controllers of Argos behind one [`Controller`] trait. They read an
//! [`argos_kin::Observation`] and return an [`argos_kin::JointCommand`], so the same controller
//! drives the simulator and the real robot; this crate never depends on the simulator.
//!
//! - [`JointPdStand`]: the joint PD of thesis section 2.6 (Table 2-6) holding a stance;
//! - [`ToeTrajectoryController`]: framework 1 of thesis 4.2 (trot, swing polynomials, IK, joint
//!   PD of Table 4-1), built from [`GaitSchedule`] and [`Sextic`].
//!
//! Building blocks of framework 2 (4.3, optimal force distribution), each tested on its own:
//! [`footstep`] (4-13)–(4-17), [`EllipseSwing`] (4-18)–(4-33), [`pose`] (4-34)–(4-35),
//! [`virtual_wrench`] (4-39), [`ForceDistribution`] (4-40)–(4-43) with Clarabel; stance
//! torques (4-44) are `argos_kin::LegModel::stance_torques`. [`ForceDistributionController`]
//! assembles them into framework 2, commanded by a [`WalkCommand`] (v_x, v_y, ψ̇) and reporting
//! its internals as [`Telemetry`].
//!
//! [`PlanTracker`] follows a plan of the trajectory optimisation of 4.4 (`argos_to::trot`): the
//! plan's forces plus a base PD through the same force QP, swing feet on the plan's splines.
//!
//! [`estimator`]: the trunk's pose and twist from the IMU, encoders and contact switches
//! ([`StateEstimator`]); [`EstimatedController`] runs any controller on it.
//!
//! Shared by them: [`gait`] (schedules, the support polygon and its stability margin) and
//! [`telemetry`] (the internals of a tick: [`Telemetry`], [`LegMode`], [`FaultCounts`]).
#![warn(missing_docs)]
// Numeric loops over joints and legs index several arrays at once.
#![allow(clippy::needless_range_loop)]

pub mod ellipse;
pub mod estimator;
pub mod footstep;
pub mod force_qp;
pub mod framework2;
pub mod gait;
pub mod mpc;
pub mod pose;
pub mod stand;
pub mod swing;
pub mod telemetry;
pub mod toe;
pub mod tracker;
pub mod vmc;

pub use ellipse::EllipseSwing;
pub use estimator::{
    BaseEstimate, EstimatedController, EstimatorFaults, EstimatorParams, StateEstimator,
};
pub use force_qp::{ForceDistribution, ForceQpParams, ForceSolution};
pub use framework2::{ForceDistributionController, ForceDistributionParams, WalkCommand};
pub use gait::{
    Gait, GaitSchedule, LegPhase, stability_margin, support_margin, support_polygon,
    support_polygon_ccw,
};
pub use mpc::{ConvexMpc, ConvexMpcParams, GaitChange, MpcController, MpcParams, Prediction};
pub use stand::JointPdStand;
pub use swing::Sextic;
pub use telemetry::{FaultCounts, LegMode, QpTick, Telemetry};
pub use toe::{ToeTrajectoryController, ToeTrajectoryParams};
pub use tracker::{PlanTracker, PlanTrackerParams};
pub use vmc::{VmcGains, kff_x, virtual_wrench};

use argos_kin::{JointCommand, Observation};
use thiserror::Error;

/// What a controller can report instead of a command.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CtrlError {
    /// The observation cannot be used (NaN from a faulty sensor or estimator, …).
    #[error("bad observation: {0}")]
    Observation(String),
    /// A controller parameter outside its domain.
    #[error("invalid controller parameter: {0}")]
    Parameter(String),
    /// A controller that works for one robot only, given another.
    #[error("{controller} is written for {supported} only, not for robot `{robot}`")]
    UnsupportedRobot {
        /// The controller.
        controller: String,
        /// The robots it supports.
        supported: String,
        /// The robot it was given.
        robot: String,
    },
}

/// A controller: one call per control period.
pub trait Controller {
    /// A short name for logs and recordings.
    fn name(&self) -> &str;

    /// Prepares for a run starting at `obs` (called once before the first [`Controller::update`]).
    fn reset(&mut self, _obs: &Observation) -> Result<(), CtrlError> {
        Ok(())
    }

    /// The joint command for time `t` given the observation `obs`.
    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError>;

    /// The internals of the last tick, for controllers that have them.
    fn telemetry(&self) -> Option<&Telemetry> {
        None
    }

    /// The recoverable faults survived so far.
    fn faults(&self) -> FaultCounts {
        FaultCounts::default()
    }

    /// The state estimate the controller ran on in its last tick, for controllers behind an
    /// estimator ([`EstimatedController`]).
    fn estimate(&self) -> Option<&BaseEstimate> {
        None
    }

    /// The last plan of a predictive controller ([`MpcController`]): predicted states and
    /// forces over its horizon.
    fn prediction(&self) -> Option<&Prediction> {
        None
    }
}
