//! `argos._argos`: the Python bindings of argos-kin, argos-sim, argos-ctrl, argos-to and the
//! argos scenario loop and recorder; this file only registers what the modules define.
//!
//! The modules only convert: Python sequences / NumPy arrays in, NumPy arrays and dicts out,
//! the Rust errors to the `argos.ArgosError` hierarchy (`errors`). Every number is computed
//! by argos-kin, argos-sim, argos-ctrl, argos-to or the root crate: `Sim.run` is
//! `argos::scenario::run` with the recorder as its observer; `walk` runs the steps of
//! `argos::walk::walk` with an observer that collects its arrays (and records, on request).
//! Every array that enters is checked for its length ([`argos_kin::KinError::WrongLength`])
//! and for NaN and infinity ([`argos_kin::check_finite`]) before it reaches the kinematics, so
//! a NaN input raises `argos.InvalidInputError` and never comes back as a NaN output
//! (`conversions`). Two exceptions, both `argos.SimError`: the values of a `SimConfig` are
//! checked by `SimConfig::validate` (as for a TOML file), and the values of a joint command by
//! `Sim::step` (which rejects a NaN command and keeps its state); their lengths are still
//! checked here. Controller parameters and observations handed to a controller are checked by
//! argos-ctrl itself and raise `argos.ControllerError`; so do parameter dicts serde rejects
//! (an unknown key, a wrong type) and NaN or infinity in them, which JSON cannot carry to
//! argos-ctrl.
//!
//! Modules: `errors` (the exceptions and the error mapping), `conversions` (values in and
//! out), `kin` (the robot model, kinematics and statics), `sim` (the simulator, its
//! configuration, observations and commands), `ctrl` (the native controllers), `runs`
//! (`walk`, run files and reports), `optimize` (the trot's trajectory optimisation) and
//! `nlp` (`argos.nlp`: the NLP solver with Python callbacks as an `argos::to::Nlp`; its
//! problem checks are the solver's own).

mod conversions;
mod ctrl;
mod errors;
mod kin;
mod nlp;
mod ocp_qp;
mod optimize;
mod runs;
mod sim;

use pyo3::prelude::*;

// The paths `nlp` imports its helpers from.
pub(crate) use conversions::{arr1, check_len, floats};
pub(crate) use errors::{InvalidInputError, NlpError};

/// Python bindings of argos-kin, argos-sim, argos-ctrl and the argos recorder (import them from
/// ``argos``).
#[pymodule]
fn _argos(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    kin::register(m)?;
    sim::register(m)?;
    ctrl::register(m)?;
    runs::register(m)?;
    ocp_qp::register(m)?;
    m.add("OptimizeError", py.get_type::<optimize::OptimizeError>())?;
    m.add_function(wrap_pyfunction!(optimize::optimize, m)?)?;
    m.add_class::<optimize::PyTrotPlan>()?;
    m.add_function(wrap_pyfunction!(nlp::nlp_solve, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_solve_test_problem, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_test_problem_names, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_two_link, m)?)?;
    m.add_function(wrap_pyfunction!(nlp::nlp_nmpc, m)?)?;
    Ok(())
}
