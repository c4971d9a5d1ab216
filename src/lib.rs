//! # argos
//!
//! Optimisation-based motion planning and control of the Argos quadruped. This root crate is the
//! facade over the workspace crates and holds the command-line interface (`argos` binary).
//!
//! - [`kin`] (`argos-kin`): the robot model from `assets/argos.urdf`, leg kinematics, frames,
//!   SRBD/LIPM models, statics, the robot interface types;
//! - [`sim`] (`argos-sim`): the Rapier simulator with compliant contact;
//! - [`ctrl`] (`argos-ctrl`): the `Controller` trait and controllers;
//! - [`to`] (`argos-to`): the NLP solver (and, in their issues, transcriptions and the
//!   trajectory optimisation);
//! - [`scenario`]: the closed loop of simulator and controller (recorded or not);
//! - [`walk`], [`optimize`], [`two_link`]: the thesis's experiments (walking runs of
//!   frameworks 1 and 2, the trot's trajectory optimisation and its tracking, the two-link
//!   benchmarks of 3.6);
//! - [`record`]: MCAP files (schemas, writing, reading); [`report`] and [`plot`]: the thesis's
//!   figures of a recorded run; [`output`]: renderings of results;
//! - [`progress`]: progress bars and Ctrl-C for long runs;
//! - [`Error`]: what the library's functions return when a request cannot be done;
//! - [`cli`]: the `argos` command line, on top of all of the above (nothing in the library
//!   depends on it).
#![warn(missing_docs)]

pub use argos_ctrl as ctrl;
pub use argos_kin as kin;
pub use argos_sim as sim;
pub use argos_to as to;

// The CLI's doc comments are its `--help` text: units in brackets ("[s]", "[deg]") are for the
// terminal (clap prints doc comments verbatim), not intra-doc links.
#[allow(rustdoc::broken_intra_doc_links)]
pub mod cli;
pub mod error;
pub mod optimize;
pub mod output;
pub mod plot;
pub mod progress;
pub mod record;
pub mod report;
pub mod scenario;
pub mod two_link;
pub mod walk;

pub use error::Error;
