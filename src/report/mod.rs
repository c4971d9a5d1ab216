//! `argos report`: the thesis's figures from any recorded run, as PNGs, with an index.
//!
//! [`report`] reads an MCAP written by [`crate::record::Recorder`] (a walk of either framework, a
//! stand, a drop, a tracked plan) or by `argos optimize --out` (a plan alone) and writes, into a
//! directory:
//!
//! | file | content | thesis |
//! |---|---|---|
//! | `com_position.png` | CoM x, y, z: simulated, the controller's desired CoM, the plan | Fig. 4-4, 4-17, 4-35 |
//! | `com_velocity.png` | CoM velocity: simulated, commanded (4-37), planned | Fig. 4-5, 4-18 |
//! | `orientation.png` | roll, pitch, yaw: simulated, desired, planned | Fig. 4-6, 4-20, 4-36 |
//! | `estimate.png` | the state estimate against the truth: velocity (with +2σ), height, roll, pitch (runs on the estimate) | docs/estimation.md |
//! | `joint_angles.png` | per joint, desired vs actual angle | Fig. 4-7, 4-22–4-24 |
//! | `joint_velocities.png` | per joint, desired vs actual speed | Fig. 4-25–4-27 |
//! | `joint_torques.png` | per joint, applied and feed-forward torque, the URDF's limits | Fig. 4-8, 4-31, 4-40 |
//! | `foot_trajectories.png` | per foot, height over forward position (world), planned feet | Fig. 4-21, 4-38 |
//! | `foot_forces.png` | per foot and axis, measured vs QP (virtual) vs planned force | Fig. 4-28, 4-39 |
//! | `body_wrench.png` | force and torque on the body about the CoM: the controller's virtual wrench (4-39) vs the wrench of the measured foot forces | Fig. 4-29, 4-30 |
//! | `top_view.png` | CoM path, footholds and the support polygons of the stance feet | Fig. 4-19 |
//! | `tracking_error.png` | planned minus simulated CoM (tracked plans) | 4.4.13 |
//!
//! Figures whose data the run does not have are left out and listed with the reason (e.g. a
//! plan alone has no joint angles; framework 1 has no QP forces, so its force figure shows the
//! measured forces only). `index.md` and `index.html` link the figures and show the run's
//! summary table.
//!
//! [`report`] reads the run and draws the figures in the order of the table, one function each
//! in [`figures`]; [`index`] writes the index.

use std::path::{Path, PathBuf};

use argos_kin::RobotModel;
use serde_json::Value;
use thiserror::Error;

use crate::plot::PlotError;
use crate::record::{RecordError, RunData, read_run};

pub mod figures;
pub mod index;

pub use figures::measured_wrench;
pub use index::summary_rows;

use figures::{Has, Writer};

/// Why a report could not be made.
#[derive(Debug, Error)]
pub enum ReportError {
    /// The run file could not be read.
    #[error("cannot read the run: {0}")]
    Record(#[from] RecordError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The output directory or index could not be written.
    #[error("cannot write `{path}`: {message}")]
    Io {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
    /// The file holds neither robot states nor a plan.
    #[error("`{0}` has no robot states and no plan to plot")]
    Empty(String),
}

/// One written figure.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figure {
    /// The PNG's file name inside the report directory.
    pub file: String,
    /// What it shows.
    pub caption: String,
    /// The thesis figures it corresponds to.
    pub thesis: String,
}

/// What [`report`] wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    /// The report directory.
    pub dir: PathBuf,
    /// The figures written, in index order.
    pub figures: Vec<Figure>,
    /// Figures left out, with why.
    pub skipped: Vec<(String, String)>,
    /// The Markdown index.
    pub index_md: PathBuf,
    /// The HTML index.
    pub index_html: PathBuf,
    /// The title used on every figure.
    pub title: String,
}

impl Report {
    /// One line naming the report: how many figures, where, and the index to open.
    pub fn line(&self) -> String {
        format!(
            "report: {} figures in {} (open {})\n",
            self.figures.len(),
            self.dir.display(),
            self.index_html.display()
        )
    }
}

/// Writes the report of the run in `run_path` into `out_dir` (created if missing). `title`
/// defaults to the file name and the controller.
pub fn report(run_path: &Path, out_dir: &Path, title: Option<&str>) -> Result<Report, ReportError> {
    let run = read_run(run_path)?;
    if run.t.is_empty() && run.plan_t.is_empty() {
        return Err(ReportError::Empty(run_path.display().to_string()));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| ReportError::Io {
        path: out_dir.display().to_string(),
        message: e.to_string(),
    })?;
    let title = title.map_or_else(|| default_title(&run, run_path), str::to_string);
    let model = robot_model(&run);
    let has = Has::of(&run);
    let mut w = Writer::new(out_dir, &title);
    figures::com_position(&mut w, &run, has)?;
    figures::com_velocity(&mut w, &run, has)?;
    figures::orientation(&mut w, &run, has)?;
    figures::estimate(&mut w, &run, has)?;
    figures::joints(&mut w, &run, has, model.as_ref())?;
    figures::foot_trajectories(&mut w, &run, has)?;
    figures::foot_forces(&mut w, &run, has)?;
    figures::body_wrench(&mut w, &run, has)?;
    figures::top_view(&mut w, &run, has)?;
    figures::tracking_error(&mut w, &run, has)?;
    let (index_md, index_html) = index::write_index(&w, &run)?;
    Ok(Report {
        dir: w.dir,
        figures: w.figures,
        skipped: w.skipped,
        index_md,
        index_html,
        title,
    })
}

/// The recorded robot (its joint limits go on the torque figure), else the built-in one.
fn robot_model(run: &RunData) -> Option<RobotModel> {
    let recorded = if run.robot_description.is_empty() {
        None
    } else {
        RobotModel::from_urdf_str(&run.robot_description).ok()
    };
    recorded.or_else(|| RobotModel::argos().ok())
}

/// The run's title: the summary's controller and the file name.
fn default_title(run: &RunData, path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ctrl = run.summary.as_ref().and_then(|s| {
        s.get("controller")
            .and_then(Value::as_str)
            .map(str::to_string)
    });
    match ctrl {
        Some(c) => format!("{name} ({c})"),
        None if run.t.is_empty() => format!("{name} (plan)"),
        None => name,
    }
}
