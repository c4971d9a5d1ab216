//! # argos-to
//!
//! argos's own NLP solver, the direct transcriptions of thesis chapter 3 and the trajectory
//! optimisation of the Argos trot (thesis 4.4).
//!
//! - [`nlp`]: the problem interface, a sparse NLP with bounds, constraint Jacobian and
//!   Hessian of the Lagrangian given as triplets with a structure fixed once;
//! - [`ipm`]: a primal-dual interior-point method with a filter line search (Wächter & Biegler,
//!   thesis ref. \[61\]), inertia correction, second-order corrections and a feasibility
//!   restoration phase;
//! - [`sqp`]: sequential quadratic programming on the same KKT machinery, with a
//!   real-time-iteration mode for NMPC; its [`SqpSolution`] has the fields of the interior
//!   point's [`Solution`], its [`SqpStatus`] the names of [`Status`] for the reasons both share;
//! - [`kkt`] and [`ldl`]: the KKT matrix and its sparse LDLᵀ factorisation (AMD ordering,
//!   symbolic work once per problem, inertia from the pivots);
//! - [`problems`]: Hock–Schittkowski and other test problems with their known optima;
//! - [`ad`]: forward-mode automatic differentiation (value, gradient, Hessian) for elements;
//! - [`elements`]: NLPs assembled from small elements with exact derivatives;
//! - [`ocp`]: optimal-control problems and their transcriptions (trapezoidal, Hermite–Simpson,
//!   RK4 multiple shooting), and the one RK4 step ([`ocp::rk4`]) that multiple shooting, single
//!   shooting and the NMPC plant share;
//! - [`ocp_qp`]: stage-structured QPs of optimal control (the MPC problems) and their
//!   interior point on a Riccati recursion, cost linear in the horizon;
//! - [`single_shooting`]: RK4 single shooting (thesis 3.3.1) of an optimal-control problem;
//! - [`nmpc`]: nonlinear model predictive control with shift-and-warm-start (thesis 3.4);
//! - [`two_link`]: the two-link manipulator of thesis 3.6;
//! - [`trot`]: the phase-based trajectory optimisation of the Argos trot (thesis 4.4).
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]

pub mod ad;
pub mod elements;
pub mod ipm;
pub mod kkt;
pub mod ldl;
pub mod nlp;
pub mod nmpc;
pub mod ocp;
pub mod ocp_qp;
pub mod problems;
pub mod single_shooting;
pub mod sqp;
pub mod supernodal;
pub mod trot;
pub mod two_link;
mod vector;

pub use ipm::{Barrier, BoundMultInit, IpmOptions, Solution, SolveError, Status, WarmStart, solve};
pub use nlp::{EvalError, INF, Nlp, ProblemError};
pub use sqp::{SqpSolution, SqpStatus};
