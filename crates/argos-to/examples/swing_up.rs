//! The two-link swing-up of thesis 3.6 by any transcription, printing the solver's progress.
//! `cargo run --release -p argos-to --example swing_up -- [trapezoidal|hermite-simpson|multiple-shooting] [1|2] [free|fixed]` (setup 1 fixed: T = 4 s)

use argos_to::ocp::Method;
use argos_to::two_link::SwingUp;
use argos_to::{Barrier, IpmOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let method = match args.get(1).map(String::as_str) {
        Some("hermite-simpson") => Method::HermiteSimpson,
        Some("multiple-shooting") => Method::MultipleShooting,
        _ => Method::Trapezoidal,
    };
    let free = args.get(3).map(String::as_str) != Some("fixed");
    let mut setup = match args.get(2).map(String::as_str) {
        Some("2") => SwingUp::setup2(method, free),
        _ => SwingUp::setup1(method),
    };
    if args.get(2).map(String::as_str) != Some("2") && !free {
        setup.final_time = argos_to::ocp::FinalTime::Fixed(4.0);
    }
    let r = setup
        .solve(&IpmOptions {
            verbose: !args.iter().any(|a| a == "-q"),
            barrier: if args.iter().any(|a| a == "--adaptive") {
                Barrier::Adaptive
            } else {
                Barrier::Monotone
            },
            ..Default::default()
        })
        .expect("the setup is well posed");
    let s = &r.solution;
    println!(
        "{:?}: {:?} after {} iterations, J = {:.6}, T = {:.3} s, max violation {:.1e}, {:.1} ms",
        method,
        s.status,
        s.iterations,
        s.objective,
        r.t.last().unwrap(),
        s.max_violation,
        s.solve_time * 1e3
    );
}
