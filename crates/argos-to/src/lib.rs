//! # argos-to
//!
//! The sparse interior-point/SQP NLP solver, direct transcriptions and the trajectory
//! optimisation of thesis 4.4. **Not implemented yet**: this crate is intentionally empty until
//! its issue lands.
