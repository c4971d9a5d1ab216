//! # argos-sim
//!
//! The Rapier-based Argos simulator (compliant foot contact of thesis 2.5, motor-driver
//! actuators, terrain, sensors, pushes). **Not implemented yet**: this crate is intentionally
//! empty until its issue lands; it exists so that the workspace layout and dependency rules
//! (`argos-kin` ← `argos-sim`) are fixed from the start.
