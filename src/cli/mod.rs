//! The `argos` command line: the clap types ([`Cli`], [`Command`] and one `…Args` per
//! command) and [`run`], which loads the robot and dispatches to one function per command:
//!
//! - [`kinematics`]: `statics`, `ik`, `fk`, `model`;
//! - [`stand`]: `stand`, `drop`;
//! - [`walk`](mod@walk): `walk` (and the Table 4-5 sweep);
//! - [`report`](mod@report): `report`;
//! - [`two_link`](mod@two_link): `two-link` (open loop, `--table`, `--mpc`);
//! - [`optimize`](mod@optimize): `optimize`.
//!
//! The work is the library's ([`crate::walk`], [`crate::two_link`], [`crate::optimize`],
//! [`crate::report`], …); a command parses, calls it and renders the result as text or JSON.
//! Every error is a [`crate::Error`] (also named [`CliError`] here), which the binary prints as
//! one line `error: …` on standard error, exiting with status 2 (clap's usage errors exit 2
//! too).

use std::path::PathBuf;

use argos_kin::{KinError, LegId, RobotModel};
use argos_sim::SimConfig;
use clap::{Parser, Subcommand};
use serde::Serialize;

use crate::scenario::RunSummary;

pub mod kinematics;
pub mod optimize;
pub mod report;
pub mod stand;
pub mod two_link;
pub mod walk;

pub use crate::Error as CliError;
pub use crate::two_link::TwoLinkMethod;
pub use kinematics::{FkArgs, Frame, IkArgs, ModelArgs, StaticsArgs};
pub use optimize::{BarrierArg, BoundMultInitArg, OptimizeArgs};
pub use report::ReportArgs;
pub use stand::{DropArgs, Ground, StandArgs};
pub use two_link::{MpcSolverArg, TwoLinkArgs};
pub use walk::{Framework, TerrainArg, WalkArgs};

/// argos: motion planning and control of the Argos quadruped.
#[derive(Debug, Parser)]
#[command(name = "argos", version, about)]
pub struct Cli {
    /// Robot description (default: the built-in assets/argos.urdf); a `NAME.toml` beside it is
    /// read as its data file (docs/robots.md).
    #[arg(long, global = true, value_name = "PATH", conflicts_with = "robot")]
    pub urdf: Option<PathBuf>,
    /// A robot argos knows by name: `argos` (the default), or a directory of `ARGOS_ROBOT_PATH`
    /// or of the repository's `assets/robots/` (go1, go2, a1, solo12, anymal_c, hyq; `argos
    /// model --list` lists them).
    #[arg(long, global = true, value_name = "NAME")]
    pub robot: Option<String>,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Static foot forces and joint torques of the robot standing still (thesis 2.4, Table 2-7).
    Statics(StaticsArgs),
    /// Joint angles that put a foot centre at a target (thesis 2.2.2).
    Ik(IkArgs),
    /// Foot position of a leg for given joint angles (thesis (2-6)–(2-9)).
    Fk(FkArgs),
    /// Section 2.6: the robot standing in a stance under a joint PD (default: the thesis stance,
    /// Table 2-6 gains K_P = 1e6, K_D = 1e4, the stiff ground k = 1e5, b = 1e4) in the simulator.
    Stand(StandArgs),
    /// Passive drop test: the robot, holding its standing posture (Argos: the thesis stance) with the given PD, released
    /// above the default ground.
    Drop(DropArgs),
    /// Walk Argos in the simulator with a thesis framework: `vmc` (framework 2 of 4.3, optimal
    /// force distribution, commanded by --vx/--vy/--yaw-rate) or `toe` (framework 1 of 4.2, toe
    /// trajectories at its fixed stride, on the ground of 4.2.3).
    Walk(WalkArgs),
    /// The thesis's figures from a recorded run (`walk`, `stand`, `drop`, `optimize --out`,
    /// with or without --track) as PNGs: CoM position, velocity and orientation, joint angles,
    /// speeds and torques, foot trajectories and forces, the body wrench, the top view with
    /// support polygons, planned vs simulated; an index.md/index.html with the run's summary.
    Report(ReportArgs),
    /// The two-link manipulator swing-up of thesis 3.6 solved by argos's own NLP solver:
    /// Table 3-1's setup 1 (objective (3-37)) or 2 ((3-49) with (3-50)), free final time in
    /// [1, 6] s or fixed (setup 2: 6 s, or --final-time); by default the setup's own (setup 1
    /// free, setup 2 fixed), as argos.nlp.two_link poses them. Prints iterations,
    /// solve time, objective and the largest constraint violation; writes the trajectory. A
    /// solve that does not converge is an error (exit 2) that names the solver's status.
    /// --table prints Tables 3-2 and 3-3 beside the thesis; --mpc runs the
    /// closed-loop NMPC of Setup 4 (3.6.4).
    TwoLink(TwoLinkArgs),
    /// The trajectory optimisation of the Argos trot (thesis 4.4, Appendix F) by argos's own
    /// interior point: prints the decision variables, constraints, iterations, solve time,
    /// objective, largest violation and mean planned v_x; with --track the simulated robot
    /// follows the plan (argos_ctrl::PlanTracker) and the final CoM error is printed too.
    Optimize(OptimizeArgs),
    /// Summary of the robot model: masses, lengths, limits.
    Model(ModelArgs),
}

/// Runs a parsed command and returns what it prints on standard output.
pub fn run(cli: &Cli) -> Result<String, CliError> {
    let path = robot_path(cli)?;
    let model = load(&path)?;
    let urdf = || urdf_text(&path);
    match &cli.command {
        Command::Statics(a) => kinematics::statics(&model, a),
        Command::Ik(a) => kinematics::ik(&model, a),
        Command::Fk(a) => kinematics::fk(&model, a),
        Command::Model(a) => kinematics::model(&model, a),
        Command::Stand(a) => stand::stand(&model, &urdf()?, a),
        Command::Drop(a) => stand::drop(&model, &urdf()?, a),
        Command::Walk(a) => walk::walk(&model, &urdf()?, a),
        Command::Report(a) => report::report(a),
        Command::TwoLink(a) => two_link::two_link(a),
        Command::Optimize(a) => optimize::optimize(&model, &urdf()?, a),
    }
}

/// The URDF file of `--urdf` or `--robot` (None: the built-in Argos).
fn robot_path(cli: &Cli) -> Result<Option<PathBuf>, KinError> {
    match (&cli.urdf, &cli.robot) {
        (Some(p), _) => Ok(Some(p.clone())),
        (None, Some(name)) if !name.eq_ignore_ascii_case(argos_kin::DEFAULT_ROBOT) => {
            argos_kin::find_robot(name).map(Some)
        }
        _ => Ok(None),
    }
}

/// The robot model of `--urdf`, or the built-in one.
fn load(urdf: &Option<PathBuf>) -> Result<RobotModel, KinError> {
    match urdf {
        Some(p) => RobotModel::from_urdf_file(p),
        None => RobotModel::argos(),
    }
}

/// The URDF text of `--urdf`, or the built-in one (recorded into MCAP files).
fn urdf_text(urdf: &Option<PathBuf>) -> Result<String, CliError> {
    match urdf {
        Some(p) => crate::error::read_text(p),
        None => Ok(argos_kin::ARGOS_URDF.to_string()),
    }
}

/// The simulator configuration of `--config`, or `default`.
fn sim_config(path: &Option<PathBuf>, default: SimConfig) -> Result<SimConfig, CliError> {
    match path {
        None => Ok(default),
        Some(p) => Ok(SimConfig::from_toml_str(&crate::error::read_text(p)?)?),
    }
}

/// `value` as pretty JSON with a final newline.
fn to_json(value: &impl Serialize) -> Result<String, CliError> {
    Ok(serde_json::to_string_pretty(value)? + "\n")
}

/// Ok for a finite duration ≥ 0.
fn positive_duration(d: f64) -> Result<(), CliError> {
    if d.is_finite() && d >= 0.0 {
        Ok(())
    } else {
        Err(KinError::InvalidParameter(format!("duration must be finite and ≥ 0, got {d}")).into())
    }
}

/// A degree argument in radians, or `default` \[rad\].
fn deg_or(v: Option<f64>, default: f64) -> f64 {
    v.map(f64::to_radians).unwrap_or(default)
}

/// A closed-loop run: its JSON, or `title`, time, drift and slip, and the final foot forces and
/// torques per leg.
fn run_summary(summary: &RunSummary, json: bool, title: &str) -> Result<String, CliError> {
    if json {
        return to_json(summary);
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

/// The report of the recorded run `out` into `dir`, if both are given.
fn report_of(
    dir: &Option<PathBuf>,
    out: &Option<PathBuf>,
) -> Result<Option<crate::report::Report>, CliError> {
    match (dir, out) {
        (Some(dir), Some(path)) => Ok(Some(crate::report::report(path, dir, None)?)),
        _ => Ok(None),
    }
}
