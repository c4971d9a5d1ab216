//! Table 3-1, Setup 2: the two-link swing-up with the tracking objective (3-49) and the weights
//! (3-50), N = 40, fixed final time 6 s and free in [1, 6] s (Table 3-3), by each
//! transcription, printing T and J side by side. (3-49) sums the state error over the nodes,
//! so a free final time ends at its upper bound, 6 s. Multiple shooting with T fixed lands in a
//! worse local optimum than with T free (J 85.6 vs 18.6; CasADi+IPOPT finds 29.6 on the same
//! transcription): the swing-up has several, and the start decides.
//!
//! `cargo run --release --example two_link_setup2`

use argos::two_link::TwoLinkMethod;
use argos::two_link::{Problem, Setup, method_name, require_optimal, solve};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("method               final time   iterations   objective J   T [s]   max violation");
    for method in [
        TwoLinkMethod::Trapezoidal,
        TwoLinkMethod::HermiteSimpson,
        TwoLinkMethod::MultipleShooting,
    ] {
        for free_time in [false, true] {
            let r = solve(&Problem::new(
                method,
                Setup::Two,
                Some(free_time),
                None,
                40,
            )?)?;
            require_optimal(&r)?;
            let s = &r.solution;
            println!(
                "{:<20} {:<12} {:>10}   {:>11.4}   {:>5.3}   {:.1e}",
                method_name(method),
                if free_time { "free" } else { "fixed 6 s" },
                s.iterations,
                s.objective,
                r.trajectory.t.last().copied().unwrap_or(f64::NAN),
                s.max_violation
            );
        }
    }
    Ok(())
}
