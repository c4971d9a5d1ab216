//! Table 3-1, Setup 3: RK4 single shooting (3-1)–(3-3), the controls alone as variables, with
//! the tracking objective (3-49). Single shooting propagates every state from the controls, so
//! it only reaches the goal over short horizons (the thesis ran it inside an NMPC loop); here
//! the open-loop swing-up over T = 1.5 s, then the states re-simulated from the optimal
//! controls to show they are the solver's own (no defects to violate).
//! (argos's closed loop runs on multiple shooting: Setup 4, `--example two_link_setup4`.)
//!
//! `cargo run --release --example two_link_setup3 -- [T]`

use argos::two_link::TwoLinkMethod;
use argos::two_link::{Problem, Setup, report, require_optimal, solve};
use argos_to::ocp::rk4_step;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t_final: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(1.5);
    let p = Problem::new(
        TwoLinkMethod::SingleShooting,
        Setup::Two,
        None,
        Some(t_final),
        40,
    )?;
    let r = solve(&p)?;
    require_optimal(&r)?;
    print!("{}", report(&r));
    // Re-simulate: RK4 with the optimal piecewise-constant controls from the initial state.
    let tr = &r.trajectory;
    let model = p.model();
    let mut x = tr.x[0].clone();
    let mut worst = 0.0f64;
    for k in 0..tr.t.len() - 1 {
        x = rk4_step(&model, &x, &tr.u[k], tr.t[k + 1] - tr.t[k]);
        for (a, b) in x.iter().zip(&tr.x[k + 1]) {
            worst = worst.max((a - b).abs());
        }
    }
    println!("re-simulated states differ from the solver's by at most {worst:.1e}");
    Ok(())
}
