//! Table 3-1, Setup 1: the two-link swing-up with the effort objective (3-37), by the three
//! transcriptions of OptimTraj (trapezoidal, Hermite–Simpson, RK4 multiple shooting), with the
//! final time fixed at 4 s and free in [1, 6] s (Tables 3-2 and 3-3), on argos's own interior
//! point. Writes the Hermite–Simpson trajectory as CSV.
//!
//! `cargo run --release --example two_link_setup1 -- [OUT.csv]`

use argos::two_link::TwoLinkMethod;
use argos::two_link::{Problem, report, require_optimal, solve, write_csv};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let csv = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "setup1.csv".into());
    for free_time in [false, true] {
        for method in [
            TwoLinkMethod::Trapezoidal,
            TwoLinkMethod::HermiteSimpson,
            TwoLinkMethod::MultipleShooting,
        ] {
            let solved = solve(&Problem::new(method, 1, free_time, None, 40)?)?;
            require_optimal(&solved)?;
            print!("{}", report(&solved));
            if method == TwoLinkMethod::HermiteSimpson && !free_time {
                write_csv(&solved.trajectory, std::path::Path::new(&csv))?;
                println!("trajectory (t, q1, q2, qd1, qd2, u1, u2) written to {csv}");
            }
        }
    }
    Ok(())
}
