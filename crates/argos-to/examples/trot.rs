//! The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F) for a target
//! velocity: `cargo run --release -p argos-to --example trot -- 0.4`.
use argos_to::trot::TrotSetup;
use argos_to::{Barrier, IpmOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let vx: f64 = std::env::args().nth(1).map_or(Ok(0.4), |a| a.parse())?;
    let verbose = std::env::args().any(|a| a == "-v");
    let setup = TrotSetup::appendix_f(vx);
    let adaptive = std::env::args().any(|a| a == "--adaptive");
    let options = IpmOptions {
        verbose,
        barrier: if adaptive {
            Barrier::Adaptive
        } else {
            Barrier::Monotone
        },
        ..Default::default()
    };
    let sol = setup.solve(&options)?;
    println!(
        "v_x target {vx}: {} variables, {} constraints, {:?} after {} iterations in {:.1} ms \
         (callbacks {:.1} ms, linear solver {:.1} ms); J = {:.6}, max violation {:.1e}; mean \
         planned v_x {:.4} m/s",
        sol.num_variables,
        sol.num_constraints,
        sol.status,
        sol.iterations,
        sol.solve_time * 1e3,
        sol.callback_time * 1e3,
        sol.linear_solver_time * 1e3,
        sol.objective,
        sol.max_violation,
        sol.mean_vx
    );
    let max_abs = |i: usize| {
        sol.plan
            .states
            .iter()
            .map(|x| x[i].abs())
            .fold(0.0, f64::max)
    };
    println!(
        "max |roll| {:.2e}, |pitch| {:.2e}, |yaw| {:.2e} rad",
        max_abs(6),
        max_abs(7),
        max_abs(8)
    );
    Ok(())
}
