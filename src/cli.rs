//! The `argos` command line.

use std::path::PathBuf;

use argos_kin::{
    KinError, LegId, RobotModel, check_finite, same_on_all_legs, solve_statics, statics,
};
use clap::{Parser, Subcommand, ValueEnum};
use nalgebra::Vector3;
use serde_json::json;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use indicatif::{ProgressBar, ProgressStyle};

use crate::output::{statics_json, statics_table};
use crate::record::Recorder;
use crate::scenario::{self, Flow, RunSummary};

use crate::walk::{TABLE_4_5, TerrainKind, WalkController, WalkResult, WalkSetup};
use argos_ctrl::{JointPdStand, WalkCommand};
use argos_sim::{ContactConfig, RobotState, Sim, SimConfig};

/// argos: motion planning and control of the Argos quadruped.
#[derive(Debug, Parser)]
#[command(name = "argos", version, about)]
pub struct Cli {
    /// Robot description (default: the built-in assets/argos.urdf).
    #[arg(long, global = true, value_name = "PATH")]
    pub urdf: Option<PathBuf>,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Frame a foot position is given in.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Frame {
    /// Trunk frame (origin at the trunk CoM, x forward, y left, z up).
    Body,
    /// The leg's hip frame (origin at its abduction joint, axes parallel to the trunk).
    Hip,
}

/// Ground of the stand experiment.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Ground {
    /// k = 1e5 N/m, b = 1e4 N s/m (the statics experiments of 2.6).
    Stiff,
    /// k = 1e4 N/m, b = 5e2 N s/m (the walking simulations, 2.5.2).
    Default,
}

/// Walking frameworks.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum Framework {
    /// Thesis 4.2: toe-level trajectory tracking with joint PD.
    Toe,
    /// Thesis 4.3: virtual model, force-distribution QP (Clarabel) and (4-44) torques.
    #[value(alias = "force-distribution")]
    Vmc,
}

/// Transcriptions of `argos two-link`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum TwoLinkMethod {
    /// Trapezoidal collocation (3-6)–(3-12).
    Trapezoidal,
    /// Hermite–Simpson collocation, separated form (3-13)–(3-15).
    HermiteSimpson,
    /// RK4 multiple shooting (3-4)–(3-5).
    MultipleShooting,
    /// RK4 single shooting (3-1)–(3-3): the controls are the variables, the states are
    /// simulated. Only short horizons are within its reach (use --final-time).
    SingleShooting,
}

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

/// NMPC solvers of `argos two-link --mpc`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum MpcSolverArg {
    /// The interior point to convergence every step, warm-started.
    Ipm,
    /// SQP to convergence every step, warm-started.
    Sqp,
    /// The real-time iteration: one QP per step (the first step converged).
    Rti,
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    let t: f64 = s.trim().parse().map_err(|e| format!("`{s}`: {e}"))?;
    if !(t.is_finite() && t > 0.0) {
        return Err(format!("`{s}`: must be positive and finite [s]"));
    }
    Ok(t)
}

/// Terrains of `argos walk`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum TerrainArg {
    /// Level ground.
    Flat,
    /// Level to x = 1 m, then a 5 m ramp of `--angle-deg` (negative: downhill).
    Ramp,
    /// Up a 3 m ramp of `--angle-deg` from x = 1 m and down again.
    Hill,
    /// A step of `--step-height` at x = 1.5 m (negative: down).
    Step,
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

fn parse_push(s: &str) -> Result<[f64; 4], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("push `{s}`: {e}"))?;
    if v.len() != 4 || v.iter().any(|x| !x.is_finite()) || v[3] < 0.0 || v[2] < 0.0 {
        return Err(format!(
            "push `{s}`: expected FX,FY,START,DURATION (N, N, s, s; finite, times ≥ 0)"
        ));
    }
    Ok([v[0], v[1], v[2], v[3]])
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Static foot forces and joint torques of the robot standing still (thesis 2.4, Table 2-7).
    Statics {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Hip angle of every leg \[deg\] (default: the thesis stance, −45°).
        #[arg(long, allow_negative_numbers = true)]
        hip: Option<f64>,
        /// Knee angle of every leg \[deg\] (default: the thesis stance, 90°).
        #[arg(long, allow_negative_numbers = true)]
        knee: Option<f64>,
        /// Abduction angle of every leg \[deg\] (default: the thesis stance, 0°).
        #[arg(long, allow_negative_numbers = true)]
        abad: Option<f64>,
    },
    /// Joint angles that put a foot centre at a target (thesis 2.2.2).
    Ik {
        /// Leg: FL, FR, RL or RR.
        #[arg(long)]
        leg: LegId,
        /// Target foot centre X Y Z \[m\].
        #[arg(long, num_args = 3, allow_negative_numbers = true, value_names = ["X", "Y", "Z"])]
        foot: Vec<f64>,
        /// Frame of the target.
        #[arg(long, value_enum, default_value = "body")]
        frame: Frame,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Foot position of a leg for given joint angles (thesis (2-6)–(2-9)).
    Fk {
        /// Leg: FL, FR, RL or RR.
        #[arg(long)]
        leg: LegId,
        /// Joint angles ABAD HIP KNEE \[deg\].
        #[arg(long, num_args = 3, allow_negative_numbers = true, value_names = ["ABAD", "HIP", "KNEE"])]
        q: Vec<f64>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Section 2.6: the robot standing in a stance under a joint PD (default: the thesis stance,
    /// Table 2-6 gains K_P = 1e6, K_D = 1e4, the stiff ground k = 1e5, b = 1e4) in the simulator.
    Stand {
        /// Simulated time [s].
        #[arg(long, default_value_t = 5.0)]
        duration: f64,
        /// Ground: `stiff` (2.6 statics experiment) or `default` (walking ground of 2.5.2).
        #[arg(long, value_enum, default_value = "stiff")]
        ground: Ground,
        /// PD gain K_P [N m/rad].
        #[arg(long, default_value_t = 1e6)]
        kp: f64,
        /// PD gain K_D [N m s/rad].
        #[arg(long, default_value_t = 1e4)]
        kd: f64,
        /// Hip angle of every leg [deg] (default −45°).
        #[arg(long, allow_negative_numbers = true)]
        hip: Option<f64>,
        /// Knee angle of every leg [deg] (default 90°).
        #[arg(long, allow_negative_numbers = true)]
        knee: Option<f64>,
        /// Simulator configuration (TOML); replaces the `--ground` choice.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Record the run to this MCAP file (open it in Foxglove).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Recording rate [Hz].
        #[arg(long, default_value_t = 250.0)]
        record_rate: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Passive drop test: the robot, holding the thesis stance with the given PD, released
    /// above the default ground.
    Drop {
        /// Drop height of the feet above the ground [m].
        #[arg(long, default_value_t = 0.05)]
        height: f64,
        /// Simulated time [s].
        #[arg(long, default_value_t = 3.0)]
        duration: f64,
        /// PD gain K_P [N m/rad] (0 with --kd 0: a limp robot).
        #[arg(long, default_value_t = 1e6)]
        kp: f64,
        /// PD gain K_D [N m s/rad].
        #[arg(long, default_value_t = 1e4)]
        kd: f64,
        /// Simulator configuration (TOML).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Record the run to this MCAP file (open it in Foxglove).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Recording rate [Hz].
        #[arg(long, default_value_t = 250.0)]
        record_rate: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Walk Argos in the simulator with a thesis framework: `vmc` (framework 2 of 4.3, optimal
    /// force distribution, commanded by --vx/--vy/--yaw-rate) or `toe` (framework 1 of 4.2, toe
    /// trajectories at its fixed stride, on the ground of 4.2.3).
    Walk {
        /// Controller.
        #[arg(long, value_enum, default_value = "vmc")]
        controller: Framework,
        /// Forward velocity command v_x [m/s] (vmc).
        #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
        vx: f64,
        /// Lateral velocity command v_y [m/s], positive left (vmc).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        vy: f64,
        /// Yaw-rate command [rad/s], positive counter-clockwise (vmc).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        yaw_rate: f64,
        /// Simulated time [s].
        #[arg(long, default_value_t = 10.0)]
        duration: f64,
        /// Terrain.
        #[arg(long, value_enum, default_value = "flat")]
        terrain: TerrainArg,
        /// Ramp/hill inclination [deg].
        #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
        angle_deg: f64,
        /// Step height [m] (negative: down).
        #[arg(long, default_value_t = -0.03, allow_hyphen_values = true)]
        step_height: f64,
        /// A push on the trunk: FX,FY,START,DURATION in N, N, s, s (world frame; repeatable).
        #[arg(long, value_parser = parse_push, allow_hyphen_values = true)]
        push: Vec<[f64; 4]>,
        /// Run the commands of Table 4-5 (0.2 … 0.9 m/s) and print the table (vmc).
        #[arg(long)]
        sweep: bool,
        /// Controller parameters (TOML of `ForceDistributionParams` or `ToeTrajectoryParams`).
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Simulator configuration (TOML; default: the ground of 2.5.2 for vmc, of 4.2.3 for
        /// toe); --terrain and --push are applied on top.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Record the run to this MCAP file (open it in Foxglove).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// After the run, write the report of the recorded file (`argos report`) into DIR.
        #[arg(long, value_name = "DIR", requires = "out", conflicts_with = "sweep")]
        report: Option<PathBuf>,
        /// Recording rate [Hz].
        #[arg(long, default_value_t = 250.0)]
        record_rate: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// The thesis's figures from a recorded run (`walk`, `stand`, `drop`, `optimize --out`,
    /// with or without --track) as PNGs: CoM position, velocity and orientation, joint angles,
    /// speeds and torques, foot trajectories and forces, the body wrench, the top view with
    /// support polygons, planned vs simulated; an index.md/index.html with the run's summary.
    Report {
        /// The recorded run (MCAP).
        #[arg(value_name = "RUN.mcap")]
        run: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR", default_value = "report")]
        out: PathBuf,
        /// Title on every figure (default: the file name and the controller).
        #[arg(long)]
        title: Option<String>,
        /// Print JSON (the figures written and those left out, with why).
        #[arg(long)]
        json: bool,
    },
    /// The two-link manipulator swing-up of thesis 3.6 solved by argos's own NLP solver:
    /// Table 3-1's setup 1 (objective (3-37)) or 2 ((3-49) with (3-50)), free final time in
    /// [1, 6] s or fixed (setup 1: 4 s, setup 2: 6 s, or --final-time). Prints iterations,
    /// solve time, objective and the largest constraint violation; writes the trajectory. A
    /// solve that does not converge is an error (exit 2) that names the solver's status.
    /// --table prints Tables 3-2 and 3-3 beside CasADi+IPOPT and the thesis; --mpc runs the
    /// closed-loop NMPC of Setup 4 (3.6.4).
    TwoLink {
        /// Transcription.
        #[arg(long, value_enum, default_value = "trapezoidal")]
        method: TwoLinkMethod,
        /// Table 3-1 setup: 1 or 2.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
        setup: u8,
        /// Free final time in [1, 6] s (otherwise fixed).
        #[arg(long, conflicts_with = "final_time")]
        free_time: bool,
        /// A fixed final time T [s] instead of the setup's (single shooting needs a short
        /// one: setup 1 1 s, setup 2 1.5 s).
        #[arg(long, value_name = "T", value_parser = positive_seconds, allow_hyphen_values = true)]
        final_time: Option<f64>,
        /// Number of segments N.
        #[arg(long, default_value_t = 40)]
        segments: usize,
        /// The interior point's barrier strategy (IPOPT's mu_strategy).
        #[arg(long, value_enum, default_value = "monotone", conflicts_with_all = ["table", "mpc"])]
        barrier: BarrierArg,
        /// Tables 3-2 and 3-3: every method and setup (N = 40) by argos, CasADi+IPOPT on the
        /// identical transcriptions (benches/reference/two_link_vs_casadi.py, if a Python
        /// with casadi is found) and the thesis's numbers.
        #[arg(long, conflicts_with_all = ["mpc", "method", "setup", "free_time", "final_time", "segments", "csv", "out"])]
        table: bool,
        /// With --table: argos's columns only, without running CasADi.
        #[arg(long, requires = "table")]
        no_casadi: bool,
        /// With --table: IPOPT solves per problem, the median time is reported (single
        /// shooting: always 1).
        #[arg(long, requires = "table", default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
        repeats: u64,
        /// The closed-loop NMPC of Setup 4 (3.6.4): multiple shooting, horizon 20, dt 0.05 s,
        /// weights (3-55), from hanging to upright.
        #[arg(long, conflicts_with_all = ["method", "setup", "free_time", "final_time", "segments"])]
        mpc: bool,
        /// With --mpc: the solver of each step.
        #[arg(long, value_enum, requires = "mpc", default_value = "rti")]
        solver: MpcSolverArg,
        /// With --mpc: closed-loop duration [s].
        #[arg(long, requires = "mpc", default_value_t = 6.0, value_parser = positive_seconds, allow_hyphen_values = true)]
        duration: f64,
        /// Write the node trajectory as CSV (t, q1, q2, qd1, qd2, u1, u2).
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Write the trajectory to MCAP (`/two_link`, `/two_link_scene`).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F) by argos's own
    /// interior point: prints the decision variables, constraints, iterations, solve time,
    /// objective, largest violation and mean planned v_x; with --track the simulated robot
    /// follows the plan (argos_ctrl::PlanTracker) and the final CoM error is printed too.
    Optimize {
        /// Target mean forward velocity [m/s] (Table 4-7: 0.2, 0.4, 0.6).
        #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
        vx: f64,
        /// Gait cycles of the trot (Appendix F: 4).
        #[arg(long, default_value_t = 4)]
        steps: usize,
        /// Segment duration h [s] (Appendix F: 0.3).
        #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
        h: f64,
        /// The thesis's numbers (Appendix F's mass, inertia, nominal feet and height) instead
        /// of the robot model's; --track always uses the model's.
        #[arg(long)]
        thesis: bool,
        /// The foot box in the body frame, with the body rotation (the thesis's (4-60));
        /// Appendix F left it out.
        #[arg(long)]
        rotate_foot_box: bool,
        /// C¹ continuity of the stance forces between their quadratic pieces (4.4.13).
        #[arg(long)]
        force_continuity: bool,
        /// A step in the terrain at x = 1.2 m of this height [m] (0: flat).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        step_height: f64,
        /// Free phase durations (thesis ref. [63]): each phase of the gait (a run of segments
        /// with one contact set) lasts MIN..MAX times its nominal duration, the horizon fixed
        /// (default 0.5,1.5).
        #[arg(long, value_name = "MIN,MAX", num_args = 0..=1, default_missing_value = "0.5,1.5", value_parser = parse_factors)]
        free_phases: Option<[f64; 2]>,
        /// A hard lower bound on the final CoM x [m] (Appendix F's x reference is only a
        /// cost); one out of reach of the horizon is reported as locally infeasible.
        #[arg(long, value_name = "X", allow_hyphen_values = true)]
        final_x: Option<f64>,
        /// Track the plan in the simulator.
        #[arg(long)]
        track: bool,
        /// Seconds the tracked robot stands after the plan ends.
        #[arg(long, default_value_t = 1.0)]
        hold: f64,
        /// Write the plan as JSON.
        #[arg(long, value_name = "FILE")]
        plan_json: Option<PathBuf>,
        /// Record the plan (and with --track the simulated run beside it) to MCAP.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Write the report of the recorded file (`argos report`) into DIR.
        #[arg(long, value_name = "DIR", requires = "out")]
        report: Option<PathBuf>,
        /// Write the thesis's figures (Fig. 4-35 to 4-40) of the plan, with the simulated run
        /// beside it under --track, as PNGs into this directory.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Print the solver's iterations.
        #[arg(long)]
        verbose: bool,
        /// The interior point's barrier strategy (IPOPT's mu_strategy).
        #[arg(long, value_enum, default_value = "monotone")]
        barrier: BarrierArg,
        /// The bound multipliers of the start (IPOPT's bound_mult_init_method; mu-based: 17-19
        /// iterations on the flat trot instead of 23-25).
        #[arg(long, value_enum, default_value = "constant")]
        bound_mult_init: BoundMultInitArg,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Summary of the robot model: masses, lengths, limits.
    Model {
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// An error of the CLI: what the user asked for cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// From the kinematics and model.
    #[error(transparent)]
    Kin(#[from] KinError),
    /// Output could not be written.
    #[error("cannot write JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// From the simulator.
    #[error(transparent)]
    Sim(#[from] argos_sim::SimError),
    /// From a controller.
    #[error(transparent)]
    Ctrl(#[from] argos_ctrl::CtrlError),
    /// Recording failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// The NLP solver could not start (an invalid problem).
    #[error("NLP: {0}")]
    Nlp(String),
    /// The trajectory optimisation failed.
    #[error(transparent)]
    Optimize(#[from] argos_to::trot::TrotError),
    /// A plot could not be written.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A report could not be made.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// A file could not be read.
    #[error("cannot read `{path}`: {message}")]
    Io {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
}

/// One line naming a written report.
fn report_line(rep: &crate::report::Report) -> String {
    format!(
        "report: {} figures in {} (open {})\n",
        rep.figures.len(),
        rep.dir.display(),
        rep.index_html.display()
    )
}

fn sim_config(path: &Option<PathBuf>, default: SimConfig) -> Result<SimConfig, CliError> {
    match path {
        None => Ok(default),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| CliError::Io {
                path: p.display().to_string(),
                message: e.to_string(),
            })?;
            Ok(SimConfig::from_toml_str(&text)?)
        }
    }
}

/// Set by Ctrl-C (SIGINT/SIGTERM): the running scenario stops and finishes its recording.
fn interrupted() -> &'static Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // If a handler cannot be installed (already set by an embedding program), runs simply
        // cannot be interrupted gracefully.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::SeqCst));
        flag
    })
}

/// Runs a scenario with a progress bar, Ctrl-C handling and optional MCAP recording.
fn run_scenario(
    sim: &mut Sim,
    ctrl: &mut dyn argos_ctrl::Controller,
    duration: f64,
    urdf_text: &str,
    out: &Option<PathBuf>,
    record_rate: f64,
) -> Result<RunSummary, CliError> {
    let flag = interrupted().clone();
    let steps = (duration / sim.config().control_period).round() as u64;
    let bar = ProgressBar::new(steps);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps, {elapsed} elapsed, eta {eta}")
            .expect("valid template"),
    );
    let mut recorder = match out {
        Some(path) => Some(Recorder::create(
            path,
            sim,
            urdf_text,
            ctrl.name(),
            record_rate,
        )?),
        None => None,
    };
    let mut record_error = None;
    let summary = scenario::run(sim, ctrl, duration, |sim, obs, cmd, _| {
        if let Some(r) = recorder.as_mut()
            && let Err(e) = r.record(sim, obs, cmd)
        {
            record_error = Some(e);
            return Flow::Stop("recording failed".into());
        }
        if sim.time() > 0.0
            && ((obs.t / sim.config().control_period).round() as u64).is_multiple_of(100)
        {
            bar.set_position((obs.t / sim.config().control_period).round() as u64);
        }
        if flag.load(Ordering::SeqCst) {
            return Flow::Stop("interrupted".into());
        }
        Flow::Continue
    });
    bar.finish_and_clear();
    if let Some(r) = recorder {
        r.finish(&summary)?;
    }
    if let Some(e) = record_error {
        return Err(e.into());
    }
    Ok(summary)
}

/// Runs `f` with a progress callback that shows a bar of `duration` simulated seconds and
/// stops on Ctrl-C.
pub(crate) fn with_progress<R>(duration: f64, f: impl FnOnce(crate::walk::Progress) -> R) -> R {
    let flag = interrupted().clone();
    let bar = ProgressBar::new((duration * 1000.0).round() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} ms simulated, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template"),
    );
    let mut k = 0u64;
    let mut progress = |t: f64| {
        k += 1;
        if k.is_multiple_of(100) {
            bar.set_position((t * 1000.0).round() as u64);
        }
        if flag.load(Ordering::SeqCst) {
            Flow::Stop("interrupted".into())
        } else {
            Flow::Continue
        }
    };
    let r = f(&mut progress);
    bar.finish_and_clear();
    r
}

/// [`crate::walk::walk`] with a progress bar and Ctrl-C handling.
fn walk_with_progress(
    model: &RobotModel,
    setup: &WalkSetup,
    urdf: &str,
    out: Option<&std::path::Path>,
    record_rate: f64,
) -> Result<WalkResult, CliError> {
    let flag = interrupted().clone();
    let bar = ProgressBar::new((setup.duration * 1000.0).round() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} ms simulated, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template"),
    );
    let mut k = 0u64;
    let mut progress = |t: f64| {
        k += 1;
        if k.is_multiple_of(100) {
            bar.set_position((t * 1000.0).round() as u64);
        }
        if flag.load(Ordering::SeqCst) {
            Flow::Stop("interrupted".into())
        } else {
            Flow::Continue
        }
    };
    let r = crate::walk::walk(model, setup, urdf, out, record_rate, &mut progress);
    bar.finish_and_clear();
    r
}

/// The robot released `clearance` above the ground in the stance `q`, held by a joint PD.
struct StandRun {
    q: [f64; argos_kin::NUM_JOINTS],
    clearance: f64,
    kp: f64,
    kd: f64,
    duration: f64,
}

impl StandRun {
    fn run(
        &self,
        model: &RobotModel,
        cfg: SimConfig,
        urdf: &str,
        out: &Option<PathBuf>,
        record_rate: f64,
    ) -> Result<RunSummary, CliError> {
        let ground_z = cfg.terrain.height(0.0, 0.0);
        let mut sim = Sim::new(model.clone(), cfg)?;
        sim.reset(&RobotState::standing(
            model,
            self.q,
            ground_z,
            self.clearance,
        ))?;
        let mut ctrl = JointPdStand::new(self.q, self.kp, self.kd)?;
        run_scenario(&mut sim, &mut ctrl, self.duration, urdf, out, record_rate)
    }
}

fn run_summary(summary: &RunSummary, json: bool, title: &str) -> Result<String, CliError> {
    if json {
        return Ok(serde_json::to_string_pretty(summary)? + "\n");
    }
    let mut s = format!(
        "{title}: {:.3} s simulated in {:.2} s ({:.1}x real time), stop: {:?}\n",
        summary.simulated_time, summary.wall_time, summary.real_time_factor, summary.stop
    );
    s.push_str(&format!(
        "final trunk height {:.4} m, drift {:.2e} m, max foot slip {:.2e} m, controller faults {}\n",
        summary.final_base_position[2], summary.base_drift, summary.max_foot_slip, summary.controller_faults
    ));
    s.push_str("leg   F_n [N]   abad [N m]   hip [N m]   knee [N m]\n");
    for leg in LegId::ALL {
        let i = leg.index();
        let t = &summary.final_torques[3 * i..3 * i + 3];
        s.push_str(&format!(
            "{:<4} {:>8.2} {:>12.2} {:>11.2} {:>12.2}\n",
            leg.name(),
            summary.final_foot_forces[i],
            t[0],
            t[1],
            t[2]
        ));
    }
    Ok(s)
}

fn positive_duration(d: f64) -> Result<(), CliError> {
    if d.is_finite() && d >= 0.0 {
        Ok(())
    } else {
        Err(KinError::InvalidParameter(format!("duration must be finite and ≥ 0, got {d}")).into())
    }
}

fn urdf_text(urdf: &Option<PathBuf>) -> Result<String, CliError> {
    match urdf {
        Some(p) => std::fs::read_to_string(p).map_err(|e| CliError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        }),
        None => Ok(argos_kin::ARGOS_URDF.to_string()),
    }
}

fn load(urdf: &Option<PathBuf>) -> Result<RobotModel, KinError> {
    match urdf {
        Some(p) => RobotModel::from_urdf_file(p),
        None => RobotModel::argos(),
    }
}

/// Runs a parsed command and returns what it prints on standard output.
pub fn run(cli: &Cli) -> Result<String, CliError> {
    let model = load(&cli.urdf)?;
    match &cli.command {
        Command::Statics {
            json,
            hip,
            knee,
            abad,
        } => {
            let deg = |v: Option<f64>, d: f64| v.map(f64::to_radians).unwrap_or(d);
            let (a, h, k) = (
                deg(*abad, statics::THESIS_STANCE_ABAD),
                deg(*hip, statics::THESIS_STANCE_HIP),
                deg(*knee, statics::THESIS_STANCE_KNEE),
            );
            check_finite("stance angles", &[a, h, k])?;
            let s = solve_statics(&model, &same_on_all_legs(a, h, k), [true; 4])?;
            if *json {
                Ok(serde_json::to_string_pretty(&statics_json(&s))? + "\n")
            } else {
                Ok(statics_table(&s))
            }
        }
        Command::Ik {
            leg,
            foot,
            frame,
            json,
        } => {
            check_finite("foot target", foot)?;
            let target = Vector3::new(foot[0], foot[1], foot[2]);
            let l = model.leg(*leg);
            let q = match frame {
                Frame::Body => l.inverse_kinematics_body(&target)?,
                Frame::Hip => l.inverse_kinematics(&target)?,
            };
            if *json {
                let v = json!({
                    "leg": leg.name(),
                    "q_rad": {"abad": q[0], "hip": q[1], "knee": q[2]},
                    "q_deg": {"abad": q[0].to_degrees(), "hip": q[1].to_degrees(), "knee": q[2].to_degrees()},
                });
                Ok(serde_json::to_string_pretty(&v)? + "\n")
            } else {
                Ok(format!(
                    "{leg}: abad {:.4} rad ({:.2}°), hip {:.4} rad ({:.2}°), knee {:.4} rad ({:.2}°)\n",
                    q[0],
                    q[0].to_degrees(),
                    q[1],
                    q[1].to_degrees(),
                    q[2],
                    q[2].to_degrees()
                ))
            }
        }
        Command::Fk { leg, q, json } => {
            check_finite("joint angles", q)?;
            let q = Vector3::new(q[0].to_radians(), q[1].to_radians(), q[2].to_radians());
            let l = model.leg(*leg);
            l.check_limits(&q)?;
            let (ph, pb) = (l.foot_position(&q), l.foot_position_body(&q));
            if *json {
                let v = json!({"leg": leg.name(), "foot_hip_m": [ph.x, ph.y, ph.z], "foot_body_m": [pb.x, pb.y, pb.z]});
                Ok(serde_json::to_string_pretty(&v)? + "\n")
            } else {
                Ok(format!(
                    "{leg} foot centre: hip frame ({:.5}, {:.5}, {:.5}) m, body frame ({:.5}, {:.5}, {:.5}) m\n",
                    ph.x, ph.y, ph.z, pb.x, pb.y, pb.z
                ))
            }
        }
        Command::Stand {
            duration,
            ground,
            kp,
            kd,
            hip,
            knee,
            config,
            out,
            record_rate,
            json,
        } => {
            positive_duration(*duration)?;
            let contact = match ground {
                Ground::Stiff => ContactConfig::statics_experiment(),
                Ground::Default => ContactConfig::default(),
            };
            let cfg = sim_config(
                config,
                SimConfig {
                    contact,
                    ..Default::default()
                },
            )?;
            let deg = |v: Option<f64>, d: f64| v.map(f64::to_radians).unwrap_or(d);
            let q = same_on_all_legs(
                statics::THESIS_STANCE_ABAD,
                deg(*hip, statics::THESIS_STANCE_HIP),
                deg(*knee, statics::THESIS_STANCE_KNEE),
            );
            check_finite("stance angles", &q)?;
            let run = StandRun {
                q,
                clearance: 0.0,
                kp: *kp,
                kd: *kd,
                duration: *duration,
            };
            let summary = run.run(&model, cfg, &urdf_text(&cli.urdf)?, out, *record_rate)?;
            run_summary(&summary, *json, "stand")
        }
        Command::Drop {
            height,
            duration,
            kp,
            kd,
            config,
            out,
            record_rate,
            json,
        } => {
            positive_duration(*duration)?;
            check_finite("drop height", &[*height])?;
            if *height < 0.0 {
                return Err(KinError::InvalidParameter(format!(
                    "drop height must be ≥ 0, got {height}"
                ))
                .into());
            }
            let cfg = sim_config(config, SimConfig::default())?;
            let q = statics::thesis_stance();
            let run = StandRun {
                q,
                clearance: *height,
                kp: *kp,
                kd: *kd,
                duration: *duration,
            };
            let summary = run.run(&model, cfg, &urdf_text(&cli.urdf)?, out, *record_rate)?;
            run_summary(&summary, *json, "drop")
        }
        Command::Walk {
            controller,
            vx,
            vy,
            yaw_rate,
            duration,
            terrain,
            angle_deg,
            step_height,
            push,
            sweep,
            params,
            config,
            out,
            report,
            record_rate,
            json,
        } => {
            positive_duration(*duration)?;
            let read_params = |path: &PathBuf| -> Result<String, CliError> {
                std::fs::read_to_string(path).map_err(|e| CliError::Io {
                    path: path.display().to_string(),
                    message: e.to_string(),
                })
            };
            let bad_toml = |path: &PathBuf, e: toml::de::Error| {
                argos_ctrl::CtrlError::Parameter(format!("{}: {e}", path.display()))
            };
            let command = WalkCommand {
                vx: *vx,
                vy: *vy,
                yaw_rate: *yaw_rate,
            };
            let mut setup = match controller {
                Framework::Toe => {
                    let mut s = WalkSetup::toe_trajectory(*duration);
                    if let Some(path) = params {
                        s.controller = WalkController::Toe(
                            toml::from_str(&read_params(path)?).map_err(|e| bad_toml(path, e))?,
                        );
                    }
                    s
                }
                Framework::Vmc => {
                    let mut s = WalkSetup::force_distribution(command, *duration);
                    if let Some(path) = params {
                        s.controller = WalkController::ForceDistribution(
                            toml::from_str(&read_params(path)?).map_err(|e| bad_toml(path, e))?,
                        );
                    }
                    s
                }
            };
            setup.sim = sim_config(config, setup.sim.clone())?;
            let angle = angle_deg.to_radians();
            check_finite("terrain", &[angle, *step_height])?;
            let kind = match terrain {
                TerrainArg::Flat => None,
                TerrainArg::Ramp => Some(TerrainKind::Ramp { angle }),
                TerrainArg::Hill => Some(TerrainKind::Hill { angle }),
                TerrainArg::Step => Some(TerrainKind::Step {
                    height: *step_height,
                }),
            };
            if let Some(k) = kind {
                setup = setup.on(k);
            }
            for p in push {
                setup = setup.push([p[0], p[1], 0.0], p[2], p[3]);
            }
            let urdf = urdf_text(&cli.urdf)?;
            if *sweep {
                if *controller != Framework::Vmc {
                    return Err(argos_ctrl::CtrlError::Parameter(
                        "--sweep runs Table 4-5, a framework-2 (vmc) experiment".into(),
                    )
                    .into());
                }
                let mut rows = Vec::new();
                for (v, thesis) in TABLE_4_5 {
                    let mut s = setup.clone();
                    s.command = WalkCommand { vx: v, ..command };
                    let r = walk_with_progress(&model, &s, &urdf, None, *record_rate)?;
                    rows.push((v, thesis, r));
                }
                if *json {
                    let j: Vec<_> = rows
                        .iter()
                        .map(|(v, th, r)| json!({"command": v, "thesis_mean_vx": th, "result": r}))
                        .collect();
                    return Ok(serde_json::to_string_pretty(&j)? + "\n");
                }
                let mut s = String::from(
                    "Table 4-5, framework 2 (mean v_x over the last 3/4 of each run)\n\
                     v_x^d [m/s]  thesis [m/s]  argos [m/s]  error   max |roll|  max |pitch|  fell  QP median/p99 [µs]\n",
                );
                for (v, th, r) in &rows {
                    let m = r.summary.steady_mean_base_velocity[0];
                    let qp = r.summary.qp.as_ref();
                    s.push_str(&format!(
                        "{v:>11.2}  {th:>12.4}  {m:>11.4}  {:>+5.1}%  {:>9.2}°  {:>10.2}°  {:>4}  {:>6.1}/{:.1}\n",
                        100.0 * (m - v) / v,
                        r.summary.steady_max_roll_pitch[0].to_degrees(),
                        r.summary.steady_max_roll_pitch[1].to_degrees(),
                        if r.summary.fell { "yes" } else { "no" },
                        qp.map_or(f64::NAN, |q| q.median_us),
                        qp.map_or(f64::NAN, |q| q.p99_us),
                    ));
                }
                return Ok(s);
            }
            let r = walk_with_progress(&model, &setup, &urdf, out.as_deref(), *record_rate)?;
            let rep = match (report, out) {
                (Some(dir), Some(path)) => Some(crate::report::report(path, dir, None)?),
                _ => None,
            };
            if *json {
                if let Some(rep) = &rep {
                    let mut v = serde_json::to_value(&r)?;
                    v["report"] = serde_json::to_value(rep)?;
                    return Ok(serde_json::to_string_pretty(&v)? + "\n");
                }
                return Ok(serde_json::to_string_pretty(&r)? + "\n");
            }
            let title = match controller {
                Framework::Toe => "walk (framework 1, toe trajectories)",
                Framework::Vmc => "walk (framework 2, optimal force distribution)",
            };
            let sm = &r.summary;
            let mut s = run_summary(sm, false, title)?;
            s.push_str(&format!(
                "steady state (last 3/4): mean v_x {:.3} m/s, v_y {:.3} m/s, yaw rate {:.3} rad/s, max |roll| {:.2}°, max |pitch| {:.2}°, lowest trunk {:.3} m, fell: {}\n",
                sm.steady_mean_base_velocity[0],
                sm.steady_mean_base_velocity[1],
                sm.steady_mean_yaw_rate,
                sm.steady_max_roll_pitch[0].to_degrees(),
                sm.steady_max_roll_pitch[1].to_degrees(),
                sm.min_base_height,
                if sm.fell { "yes" } else { "no" }
            ));
            if controller == &Framework::Vmc {
                s.push_str(&format!(
                    "command: v_x {:.3} m/s, v_y {:.3} m/s, yaw rate {:.3} rad/s\n",
                    command.vx, command.vy, command.yaw_rate
                ));
            }
            if let Some(q) = &sm.qp {
                s.push_str(&format!(
                    "QP: {} solves, {} failures, solve time median {:.1} µs, p99 {:.1} µs, max {} iterations\n",
                    q.solves, q.failures, q.median_us, q.p99_us, q.max_iterations
                ));
            }
            s.push_str(&format!(
                "faults survived: {} IK, {} contact-loss recoveries, {} QP fallbacks\n",
                r.faults.ik, r.faults.contact_recoveries, r.faults.qp_failures
            ));
            if let Some(rep) = &rep {
                s.push_str(&report_line(rep));
            }
            Ok(s)
        }
        Command::Report {
            run,
            out,
            title,
            json,
        } => {
            let rep = crate::report::report(run, out, title.as_deref())?;
            if *json {
                return Ok(serde_json::to_string_pretty(&rep)? + "\n");
            }
            let mut s = report_line(&rep);
            for f in &rep.figures {
                s.push_str(&format!("  {:<22} {} ({})\n", f.file, f.caption, f.thesis));
            }
            for (f, why) in &rep.skipped {
                s.push_str(&format!("  {f:<22} not drawn: {why}\n"));
            }
            Ok(s)
        }
        Command::TwoLink {
            method,
            setup,
            free_time,
            final_time,
            segments,
            barrier,
            table,
            no_casadi,
            repeats,
            mpc,
            solver,
            duration,
            csv,
            out,
            json,
        } => {
            if *table {
                let t = crate::two_link::table(!*no_casadi, *repeats as usize)?;
                return Ok(if *json {
                    serde_json::to_string_pretty(&t)? + "\n"
                } else {
                    crate::two_link::table_report(&t)
                });
            }
            if *mpc {
                let solver = match solver {
                    MpcSolverArg::Ipm => argos_to::nmpc::NmpcSolver::Ipm,
                    MpcSolverArg::Sqp => argos_to::nmpc::NmpcSolver::Sqp,
                    MpcSolverArg::Rti => argos_to::nmpc::NmpcSolver::Rti,
                };
                let r = crate::two_link::mpc(solver, *duration)?;
                let summary = crate::two_link::mpc_summary(&r);
                let traj = crate::two_link::mpc_trajectory(&r);
                if let Some(p) = csv {
                    crate::two_link::write_csv(&traj, p)?;
                }
                if let Some(p) = out {
                    crate::two_link::write_mcap(&traj, r.model.l, &summary, p)?;
                }
                return Ok(if *json {
                    serde_json::to_string_pretty(&summary)? + "\n"
                } else {
                    crate::two_link::mpc_report(&r)
                });
            }
            let p =
                crate::two_link::Problem::new(*method, *setup, *free_time, *final_time, *segments)?;
            let r = crate::two_link::solve_with(&p, (*barrier).into())?;
            crate::two_link::require_optimal(&r)?;
            let summary = crate::two_link::summary(&r);
            if let Some(path) = csv {
                crate::two_link::write_csv(&r.trajectory, path)?;
            }
            if let Some(path) = out {
                crate::two_link::write_mcap(&r.trajectory, r.model.l, &summary, path)?;
            }
            if *json {
                return Ok(serde_json::to_string_pretty(&summary)? + "\n");
            }
            Ok(crate::two_link::report(&r))
        }
        Command::Optimize {
            vx,
            steps,
            h,
            thesis,
            rotate_foot_box,
            force_continuity,
            step_height,
            free_phases,
            final_x,
            track,
            hold,
            plan_json,
            out,
            report,
            plots,
            verbose,
            barrier,
            bound_mult_init,
            json,
        } => crate::optimize::command(
            &model,
            &crate::optimize::OptimizeArgs {
                vx: *vx,
                steps: *steps,
                h: *h,
                thesis: *thesis,
                rotate_foot_box: *rotate_foot_box,
                force_continuity: *force_continuity,
                step_height: *step_height,
                final_x: *final_x,
                free_phases: *free_phases,
                track: *track,
                hold: *hold,
                plan_json: plan_json.clone(),
                out: out.clone(),
                report: report.clone(),
                plots: plots.clone(),
                verbose: *verbose,
                barrier: (*barrier).into(),
                bound_mult_init: (*bound_mult_init).into(),
                json: *json,
            },
            &urdf_text(&cli.urdf)?,
        ),
        Command::Model { json } => {
            if *json {
                Ok(serde_json::to_string_pretty(&model)? + "\n")
            } else {
                let mut s = format!(
                    "{}: total mass {:.3} kg (trunk {:.3} kg)\n",
                    model.name,
                    model.total_mass(),
                    model.trunk.mass
                );
                for l in &model.legs {
                    s.push_str(&format!(
                        "{}: hip at ({:.3}, {:.3}, {:.3}) m, l1 {:.5} m, l2 {:.5} m, l3 {:.3} m, knee offset {:.4} rad ({:.3}°), foot r {:.3} m, leg mass {:.3} kg\n",
                        l.id,
                        l.hip_position.x,
                        l.hip_position.y,
                        l.hip_position.z,
                        l.l1,
                        l.l2,
                        l.l3,
                        l.knee_offset,
                        l.knee_offset.to_degrees(),
                        l.foot_radius,
                        l.mass()
                    ));
                }
                Ok(s)
            }
        }
    }
}
