//! The two-link swing-up of thesis 3.6 by any transcription, printing the solver's progress.
//! `cargo run --release -p argos-to --example swing_up -- [trapezoidal|hermite-simpson|multiple-shooting] [1|2] [free|fixed]` (setup 1 fixed: T = 4 s)
//! `… --example swing_up -- single-shooting [1|2] [N]` (RK4 single shooting from u = 0 on its
//! short horizons: setup 1 T = 1 s, setup 2 T = 1.5 s; N = 40 unless given)

use argos_to::ocp::{FinalTime, Method, Objective};
use argos_to::single_shooting::SingleShooting;
use argos_to::two_link::{SwingUp, TwoLink};
use argos_to::{Barrier, IpmOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let options = IpmOptions {
        verbose: !args.iter().any(|a| a == "-q"),
        barrier: if args.iter().any(|a| a == "--adaptive") {
            Barrier::Adaptive
        } else {
            Barrier::Monotone
        },
        ..Default::default()
    };
    if args.get(1).map(String::as_str) == Some("single-shooting") {
        let setup2 = args.get(2).map(String::as_str) == Some("2");
        let segments = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(40);
        let (model, t, objective) = if setup2 {
            (
                TwoLink::default().with_tracking_cost(),
                1.5,
                Objective::NodeSum,
            )
        } else {
            (TwoLink::default(), 1.0, Objective::Integral)
        };
        let mut nlp = SingleShooting::new(model, segments, FinalTime::Fixed(t), objective)
            .expect("the setup is well posed");
        let s = argos_to::solve(&mut nlp, &options).expect("the setup is well posed");
        println!(
            "single shooting: {:?} after {} iterations, J = {:.6}, max violation {:.1e}, {:.1} ms",
            s.status,
            s.iterations,
            s.objective,
            s.max_violation,
            s.solve_time * 1e3
        );
        return;
    }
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
    let r = setup.solve(&options).expect("the setup is well posed");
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
