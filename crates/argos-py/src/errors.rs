//! The `argos.ArgosError` hierarchy and the one mapping from each Rust error type of argos-kin,
//! argos-sim, argos-ctrl and the root crate to it; the message is always the Rust error's
//! `Display` string.

use argos::scenario::{RunSummary, StopReason};
use argos_ctrl::CtrlError;
use argos_kin::KinError;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

use crate::optimize;

create_exception!(
    argos,
    ArgosError,
    PyException,
    "Base class of every error raised by argos."
);
create_exception!(
    argos,
    UrdfError,
    ArgosError,
    "The URDF cannot be read, is malformed, lacks a leg, or has a value or structure argos's leg model does not support."
);
create_exception!(
    argos,
    NotAQuadrupedError,
    UrdfError,
    "The URDF is not a quadruped argos can model: a trunk with four chains of three revolute joints (an arm, a biped, a leg of two or four joints). The message says what was found."
);
create_exception!(
    argos,
    UnreachableError,
    ArgosError,
    "An inverse-kinematics target outside the leg's workspace."
);
create_exception!(
    argos,
    JointLimitError,
    ArgosError,
    "A joint angle outside the URDF joint limits (also: an IK target reachable only outside them)."
);
create_exception!(
    argos,
    InvalidInputError,
    ArgosError,
    "An input of the wrong length, containing NaN or infinity, an unknown name, or an invalid model parameter."
);
create_exception!(
    argos,
    SingularityError,
    ArgosError,
    "The Euler ZYX rate map is singular (pitch = ±90°)."
);
create_exception!(
    argos,
    StaticsError,
    ArgosError,
    "No static equilibrium with non-negative normal foot forces exists."
);
create_exception!(
    argos,
    SimError,
    ArgosError,
    "The simulator rejected a configuration value (or TOML that does not parse), a joint command (NaN, infinity, a negative gain) or an initial state, or a step diverged. The simulator keeps its last valid state."
);

create_exception!(
    argos,
    RecordError,
    ArgosError,
    "An MCAP run file cannot be written or read, or is not an argos run."
);

create_exception!(
    argos,
    ControllerError,
    ArgosError,
    "A controller rejected a parameter or an observation (NaN, infinity), or failed during a run."
);

create_exception!(
    argos,
    NlpError,
    ArgosError,
    "argos.nlp.solve could not start (a callback failed or returned NaN or infinity at the starting point) or a callback failed during the solve: it raised (the exception is chained as __cause__) or returned a value of the wrong type or length. One raised during the iterations (not at the start) carries the result dict of the solve, at its last iterate, as ``result``. An invalid problem description (lengths, bounds, sparsity structures, a Hessian structure without a Hessian) raises InvalidInputError instead."
);

/// Recorder errors (a file that cannot be written or read, or is no argos run) as
/// `argos.RecordError`.
pub(crate) fn record_to_py_err(e: argos::record::RecordError) -> PyErr {
    RecordError::new_err(e.to_string())
}

/// The one mapping from argos-kin errors to Python exceptions; the message is the Rust
/// error's `Display` string.
pub(crate) fn to_py_err(e: KinError) -> PyErr {
    let msg = e.to_string();
    match e {
        KinError::UrdfIo { .. }
        | KinError::UrdfParse(_)
        | KinError::UrdfMissingLeg { .. }
        | KinError::UrdfGeometry { .. }
        | KinError::UrdfValue { .. } => UrdfError::new_err(msg),
        KinError::NotAQuadruped(_) => NotAQuadrupedError::new_err(msg),
        KinError::Unreachable { .. } => UnreachableError::new_err(msg),
        KinError::JointLimit { .. } => JointLimitError::new_err(msg),
        KinError::NonFinite { .. }
        | KinError::WrongLength { .. }
        | KinError::UnknownName { .. }
        | KinError::UnknownRobot { .. }
        | KinError::InvalidParameter(_) => InvalidInputError::new_err(msg),
        KinError::EulerSingularity { .. } => SingularityError::new_err(msg),
        KinError::NoEquilibrium(_) => StaticsError::new_err(msg),
    }
}

/// argos-ctrl errors as `argos.ControllerError` with the Rust error's `Display` string.
pub(crate) fn ctrl_to_py_err(e: CtrlError) -> PyErr {
    ControllerError::new_err(e.to_string())
}

/// Errors of `argos::walk::walk` (the CLI's error type): each through the mapping of the crate
/// it comes from, with the Rust error's `Display` string.
pub(crate) fn cli_to_py_err(e: argos::cli::CliError) -> PyErr {
    use argos::cli::CliError;
    match e {
        CliError::Kin(k) => to_py_err(k),
        CliError::Sim(s) => sim_to_py_err(s),
        CliError::Ctrl(c) => ctrl_to_py_err(c),
        CliError::Record(r) => record_to_py_err(r),
        e @ CliError::Io { .. } => RecordError::new_err(e.to_string()),
        e @ CliError::Json(_) => ArgosError::new_err(e.to_string()),
        e @ CliError::Nlp(_) => NlpError::new_err(e.to_string()),
        CliError::Setup(e) => setup_to_py_err(e),
        CliError::Optimize(t) => optimize::trot_to_py_err(t),
        e @ CliError::Plot(_) => ArgosError::new_err(e.to_string()),
        CliError::Report(r) => report_to_py_err(r),
    }
}

/// A two-link setup that cannot be posed (`argos::to::two_link::SetupError`, the CLI's exit 2)
/// as `argos.InvalidInputError`, with the same message.
pub(crate) fn setup_to_py_err(e: argos::to::two_link::SetupError) -> PyErr {
    InvalidInputError::new_err(e.to_string())
}

/// `argos report` errors: an unreadable run as `RecordError`, the rest as `ArgosError`.
pub(crate) fn report_to_py_err(e: argos::report::ReportError) -> PyErr {
    match e {
        e @ argos::report::ReportError::Record(_) => RecordError::new_err(e.to_string()),
        e => ArgosError::new_err(e.to_string()),
    }
}

/// `.py()`: a Rust result as a Python one, through the mapping of the error's crate.
pub(crate) trait IntoPyResult<T> {
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for argos_kin::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py_err)
    }
}

/// argos-sim errors: model errors through [`to_py_err`], the rest as `argos.SimError` with the
/// Rust error's `Display` string.
pub(crate) fn sim_to_py_err(e: argos_sim::SimError) -> PyErr {
    match e {
        argos_sim::SimError::Kin(k) => to_py_err(k),
        e @ (argos_sim::SimError::Config { .. }
        | argos_sim::SimError::ConfigParse(_)
        | argos_sim::SimError::Command(_)
        | argos_sim::SimError::State(_)
        | argos_sim::SimError::Diverged { .. }) => SimError::new_err(e.to_string()),
    }
}

impl<T> IntoPyResult<T> for argos_sim::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(sim_to_py_err)
    }
}

impl<T> IntoPyResult<T> for Result<T, CtrlError> {
    fn py(self) -> PyResult<T> {
        self.map_err(ctrl_to_py_err)
    }
}

impl<T> IntoPyResult<T> for Result<T, argos::record::RecordError> {
    fn py(self) -> PyResult<T> {
        self.map_err(record_to_py_err)
    }
}

/// The exception for a run that did not complete (`t`: the simulated time it stopped at).
pub(crate) fn stop_error(summary: &RunSummary, t: f64) -> Option<PyErr> {
    match &summary.stop {
        StopReason::Completed => None,
        StopReason::ControllerFailed(m) => Some(ControllerError::new_err(format!(
            "controller {} failed at t = {t:.4} s: {m}",
            summary.controller,
        ))),
        StopReason::SimulatorFailed(m) => Some(SimError::new_err(m.clone())),
        StopReason::Stopped(m) => Some(SimError::new_err(format!("run stopped: {m}"))),
    }
}

/// Adds the exception classes to the module (`OptimizeError` is `optimize`'s).
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ArgosError", py.get_type::<ArgosError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("NotAQuadrupedError", py.get_type::<NotAQuadrupedError>())?;
    m.add("UnreachableError", py.get_type::<UnreachableError>())?;
    m.add("JointLimitError", py.get_type::<JointLimitError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("SingularityError", py.get_type::<SingularityError>())?;
    m.add("StaticsError", py.get_type::<StaticsError>())?;
    m.add("SimError", py.get_type::<SimError>())?;
    m.add("RecordError", py.get_type::<RecordError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("NlpError", py.get_type::<NlpError>())?;
    Ok(())
}
