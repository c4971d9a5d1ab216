//! Table 3-1, Setup 1: the two-link swing-up with the effort objective (3-37), by the three
//! transcriptions of OptimTraj (trapezoidal, Hermite–Simpson, RK4 multiple shooting), with the
//! final time fixed at 4 s (the shared CasADi reference's: the thesis poses setup 1 with a free
//! final time only, so the 4 s is given explicitly) and free in [1, 6] s (Table 3-2), on argos's
//! own interior point. Writes the Hermite–Simpson trajectory as CSV.
//!
//! `cargo run --release --example two_link_setup1 -- [OUT.csv]`

use argos::two_link::TwoLinkMethod;
use argos::two_link::{Problem, Setup, report, require_optimal, solve, write_csv};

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
            // Free: the setup's own final time; fixed: at 4 s, given.
            let final_time = (!free_time).then_some(4.0);
            let solved = solve(&Problem::new(method, Setup::One, None, final_time, 40)?)?;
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
