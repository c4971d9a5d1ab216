//! # argos-ctrl
//!
//! The walking controllers of thesis 4.2 and 4.3 and plan trackers. **Not implemented yet**:
//! this crate is intentionally empty until its issue lands.
