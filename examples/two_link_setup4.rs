//! Table 3-1, Setup 4 (thesis 3.6.4): closed-loop NMPC of the two-link manipulator, RK4
//! multiple shooting with horizon 20 × 0.05 s and the weights (3-55), from hanging to upright.
//! Each solver in turn: the interior point to convergence, the SQP to convergence, and the
//! real-time iteration (one QP per step, warm-started from the shifted plan).
//!
//! `cargo run --release --example two_link_setup4 -- [DURATION]`

use argos::two_link::{mpc, mpc_report};
use argos_to::nmpc::NmpcSolver;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let duration: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(4.0);
    for solver in [NmpcSolver::Ipm, NmpcSolver::Sqp, NmpcSolver::Rti] {
        let run = mpc(solver, duration)?;
        print!("{}", mpc_report(&run));
        println!();
    }
    Ok(())
}
