//! [`Error`]: what the root crate's library functions (walks, plan tracking, the two-link
//! benchmarks, recording, reports, plots) return when a request cannot be done. It wraps the
//! workspace crates' errors with `#[from]`; the CLI prints its `Display` string (see
//! [`crate::cli`]).

use std::path::Path;

/// An error of the root crate: what was asked for cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// From the kinematics and model.
    #[error(transparent)]
    Kin(#[from] argos_kin::KinError),
    /// Output could not be written.
    #[error("cannot write JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// From the simulator.
    #[error(transparent)]
    Sim(#[from] argos_sim::SimError),
    /// From a controller.
    #[error(transparent)]
    Ctrl(#[from] argos_ctrl::CtrlError),
    /// Recording failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// The NLP solver could not start (an invalid problem), or a two-link solve failed.
    #[error("NLP: {0}")]
    Nlp(String),
    /// A two-link setup of Table 3-1 cannot be posed (argos_to::two_link::Setup::final_time).
    #[error(transparent)]
    Setup(#[from] argos_to::two_link::SetupError),
    /// The trajectory optimisation failed.
    #[error(transparent)]
    Optimize(#[from] argos_to::trot::TrotError),
    /// A plot could not be written.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A report could not be made.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// A file could not be read or written.
    #[error("cannot read `{path}`: {message}")]
    Io {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
}

impl Error {
    /// An [`Error::Io`] about `path`.
    pub fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// A file's text, or an [`Error::Io`] naming it.
pub fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}
