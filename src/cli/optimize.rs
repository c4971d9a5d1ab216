//! `argos optimize`: the trajectory optimisation of the trot and, with `--track`, the plan
//! followed in the simulator ([`crate::optimize::command`]).

use std::path::PathBuf;

use argos_kin::RobotModel;
use clap::ValueEnum;

use super::CliError;

/// The interior point's barrier-parameter strategy (IPOPT's `mu_strategy`).
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum BarrierArg {
    /// Fiacco–McCormick: μ decreases once each barrier problem is solved (IPOPT's default).
    Monotone,
    /// μ from Mehrotra's probing heuristic every iteration, globalised by the KKT error.
    Adaptive,
}

/// The bound multipliers of the interior point's cold start (IPOPT's `bound_mult_init_method`).
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum BoundMultInitArg {
    /// All 1 (IPOPT's default).
    Constant,
    /// μ_init over each bound's gap: every complementarity starts at μ_init.
    MuBased,
}

impl From<BoundMultInitArg> for argos_to::BoundMultInit {
    fn from(b: BoundMultInitArg) -> Self {
        match b {
            BoundMultInitArg::Constant => argos_to::BoundMultInit::Constant,
            BoundMultInitArg::MuBased => argos_to::BoundMultInit::MuBased,
        }
    }
}

impl From<BarrierArg> for argos_to::Barrier {
    fn from(b: BarrierArg) -> Self {
        match b {
            BarrierArg::Monotone => argos_to::Barrier::Monotone,
            BarrierArg::Adaptive => argos_to::Barrier::Adaptive,
        }
    }
}

fn parse_factors(s: &str) -> Result<[f64; 2], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("phase bounds `{s}`: {e}"))?;
    match v[..] {
        [lo, hi] => Ok([lo, hi]),
        _ => Err(format!(
            "phase bounds `{s}`: expected MIN,MAX (factors of h)"
        )),
    }
}

/// The arguments of `argos optimize`.
#[derive(Debug, clap::Args)]
pub struct OptimizeArgs {
    /// Target mean forward velocity [m/s] (Table 4-7: 0.2, 0.4, 0.6).
    #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
    pub vx: f64,
    /// Gait cycles of the trot (Appendix F: 4).
    #[arg(long, default_value_t = 4)]
    pub steps: usize,
    /// Segment duration h [s] (default: Appendix F's 0.3 for Argos, × √λ for another robot of
    /// leg-length ratio λ).
    #[arg(long, allow_hyphen_values = true)]
    pub h: Option<f64>,
    /// The thesis's numbers (Appendix F's mass, inertia, nominal feet and height) instead
    /// of the robot model's; --track always uses the model's.
    #[arg(long)]
    pub thesis: bool,
    /// The foot box in the body frame, with the body rotation (the thesis's (4-60));
    /// Appendix F left it out.
    #[arg(long)]
    pub rotate_foot_box: bool,
    /// C¹ continuity of the stance forces between their quadratic pieces (4.4.13).
    #[arg(long)]
    pub force_continuity: bool,
    /// A step in the terrain at x = 1.2 m of this height [m] (0: flat).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub step_height: f64,
    /// Free phase durations (thesis ref. [63]): each phase of the gait (a run of segments
    /// with one contact set) lasts MIN..MAX times its nominal duration, the horizon fixed
    /// (default 0.5,1.5).
    #[arg(long, value_name = "MIN,MAX", num_args = 0..=1, default_missing_value = "0.5,1.5", value_parser = parse_factors)]
    pub free_phases: Option<[f64; 2]>,
    /// A hard lower bound on the final CoM x [m] (Appendix F's x reference is only a
    /// cost); one out of reach of the horizon is reported as locally infeasible.
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub final_x: Option<f64>,
    /// Track the plan in the simulator.
    #[arg(long)]
    pub track: bool,
    /// Track it on the state estimate (IMU, encoders, contact switches; docs/estimation.md)
    /// instead of the simulator's true base state.
    #[arg(long, requires = "track")]
    pub estimator: bool,
    /// Seconds the tracked robot stands after the plan ends.
    #[arg(long, default_value_t = 1.0)]
    pub hold: f64,
    /// Write the plan as JSON.
    #[arg(long, value_name = "FILE")]
    pub plan_json: Option<PathBuf>,
    /// Record the plan (and with --track the simulated run beside it) to MCAP.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write the report of the recorded file (`argos report`) into DIR.
    #[arg(long, value_name = "DIR", requires = "out")]
    pub report: Option<PathBuf>,
    /// Write the thesis's figures (Fig. 4-35 to 4-40) of the plan, with the simulated run
    /// beside it under --track, as PNGs into this directory.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Print the solver's iterations.
    #[arg(long)]
    pub verbose: bool,
    /// The interior point's barrier strategy (IPOPT's mu_strategy).
    #[arg(long, value_enum, default_value = "monotone")]
    pub barrier: BarrierArg,
    /// The bound multipliers of the start (IPOPT's bound_mult_init_method; mu-based: 17-19
    /// iterations on the flat trot instead of 23-25).
    #[arg(long, value_enum, default_value = "constant")]
    pub bound_mult_init: BoundMultInitArg,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `argos optimize`: [`crate::optimize::command`] with the arguments.
pub fn optimize(model: &RobotModel, urdf: &str, a: &OptimizeArgs) -> Result<String, CliError> {
    crate::optimize::command(model, &a.into(), urdf)
}

impl From<&OptimizeArgs> for crate::optimize::OptimizeArgs {
    fn from(a: &OptimizeArgs) -> Self {
        crate::optimize::OptimizeArgs {
            vx: a.vx,
            steps: a.steps,
            h: a.h,
            thesis: a.thesis,
            rotate_foot_box: a.rotate_foot_box,
            force_continuity: a.force_continuity,
            step_height: a.step_height,
            final_x: a.final_x,
            free_phases: a.free_phases,
            track: a.track,
            estimator: a.estimator,
            hold: a.hold,
            plan_json: a.plan_json.clone(),
            out: a.out.clone(),
            report: a.report.clone(),
            plots: a.plots.clone(),
            verbose: a.verbose,
            barrier: a.barrier.into(),
            bound_mult_init: a.bound_mult_init.into(),
            json: a.json,
        }
    }
}
