//! Recording runs to MCAP with Foxglove's well-known JSON schemas, and reading them back.
//!
//! Channels (JSON encoding, each with its JSON Schema in the file):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | world → every link frame and foot frame |
//! | `/robot` | `foxglove.SceneUpdate` | the robot's URDF primitive visuals, frame-locked to the links (once) |
//! | `/contact_forces` | `foxglove.SceneUpdate` | one arrow per loaded foot, 1 m per 500 N |
//! | `/robot_description` | `argos.RobotDescription` | the URDF text (once; also an attachment) |
//! | `/joints` | `argos.JointStates` | per joint: q, qd, tau and the command q_des, qd_des, kp, kd, tau_ff |
//! | `/base` | `argos.BaseState` | trunk position, orientation, Euler angles, velocities |
//! | `/feet` | `argos.FootStates` | per foot: ground force, contact, position |
//! | `/controller` | `argos.ControllerState` | the controller's internals (framework 2: gait phase, leg modes, desired CoM and pose, virtual wrench, QP forces vs measured forces, footholds, QP solve) |
//! | `/controller_scene` | `foxglove.SceneUpdate` | footholds (yellow), desired CoM (red), QP forces (blue arrows, 1 m per 500 N) |
//! | `/plan` | `argos.PlanState` | a plan beside the run ([`Recorder::set_plan`]): planned CoM, velocity, Euler angles, feet, forces, contacts |
//! | `/plan_scene` | `foxglove.SceneUpdate` | the planned CoM and its path, footholds, planned forces (orange arrows) |
//! | `/imu` | `argos.Imu` | the IMU sample of the tick (gyro, specific force), when the simulator has an IMU |
//! | `/estimate` | `argos.BaseEstimate` | the state estimate the controller ran on, for a run on the estimate |
//! | `/mpc` | `argos.MpcPlan` | an MPC's plan at each update: predicted CoM, velocity, angles, rates over the horizon, planned forces per step; `next` the first step's (plot it against `/base`) |
//!
//! Metadata records: `argos.config` (simulator TOML, controller, robot) at the start and
//! `argos.summary` (the run summary as JSON, with why it stopped) at the end. A run that is
//! interrupted still calls [`Recorder::finish`], so the file is complete and says why.
//!
//! A plan written alone (`argos optimize --out`) has `/plan` and `/plan_scene` only
//! ([`write_plan`]); a two-link trajectory (`argos two-link --out`) has `/two_link`
//! (`argos.TwoLinkState`) and `/two_link_scene` ([`write_two_link`]).
//!
//! - [`schema`](mod@schema): the JSON Schemas and the message builders;
//! - [`write`](mod@write): [`McapWriter`], the one writer, and on it [`Recorder`], [`write_plan`],
//!   [`write_two_link`];
//! - [`read`](mod@read): [`read_run`] → [`RunData`].

use thiserror::Error;

pub mod read;
pub mod schema;
pub mod write;

pub use read::{RunData, read_run};
pub use schema::{CHANNELS, plan_messages, schemas};
pub use write::{McapWriter, Recorder, write_plan, write_two_link};

/// Newtons per metre of drawn contact-force arrow.
pub const FORCE_ARROW_SCALE: f64 = 500.0;

/// The frame on `/tf` that follows the trunk whatever the robot's trunk link is called (the
/// Foxglove layout's display frame): the trunk link itself when it has this name (Argos), else
/// a child of it at its origin.
pub const TRUNK_FRAME: &str = "trunk";

/// Recording and reading errors.
#[derive(Debug, Error)]
pub enum RecordError {
    /// File system.
    #[error("cannot write or read `{path}`: {message}")]
    Io {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
    /// From the MCAP library.
    #[error("MCAP error: {0}")]
    Mcap(String),
    /// A file that is not an argos run.
    #[error("not an argos run: {0}")]
    Format(String),
}

impl From<mcap::McapError> for RecordError {
    fn from(e: mcap::McapError) -> Self {
        RecordError::Mcap(e.to_string())
    }
}
