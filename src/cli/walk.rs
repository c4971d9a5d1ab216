//! `argos walk`: a thesis framework walking in the simulator on a terrain with pushes
//! ([`crate::walk::walk`]), recorded and reported or not, and the Table 4-5 sweep.

use std::path::PathBuf;

use argos_ctrl::{CtrlError, EstimatorParams, Gait, GaitChange, WalkCommand};
use argos_kin::{RobotModel, check_finite};
use clap::ValueEnum;
use serde_json::json;

use super::{CliError, positive_duration, report_of, run_summary, sim_config, to_json};
use crate::progress::with_progress;
use crate::walk::{TABLE_4_5, TerrainKind, WalkController, WalkResult, WalkSetup};

/// Walking frameworks.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
pub enum Framework {
    /// Thesis 4.2: toe-level trajectory tracking with joint PD.
    Toe,
    /// Thesis 4.3: virtual model, force-distribution QP (Clarabel) and (4-44) torques.
    #[value(alias = "force-distribution")]
    Vmc,
    /// Thesis 5.2's future work: the convex MPC of Di Carlo et al. on argos's Riccati QP, with
    /// framework 2's leg layer (every gait: --gait, --gaits).
    Mpc,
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

/// The arguments of `argos walk`.
#[derive(Debug, clap::Args)]
pub struct WalkArgs {
    /// Controller.
    #[arg(long, value_enum, default_value = "vmc")]
    pub controller: Framework,
    /// Gait of the MPC: trot, pace, bound, pronk, walk or stand (mpc).
    #[arg(long, value_name = "GAIT")]
    pub gait: Option<String>,
    /// Gait changes while walking, GAIT:TIME pairs (`trot:0,bound:5`), each at the first
    /// stride boundary after its time (mpc).
    #[arg(long, value_name = "LIST")]
    pub gaits: Option<String>,
    /// Forward velocity command v_x [m/s] (vmc, mpc).
    #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
    pub vx: f64,
    /// Lateral velocity command v_y [m/s], positive left (vmc, mpc).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub vy: f64,
    /// Yaw-rate command [rad/s], positive counter-clockwise (vmc, mpc).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub yaw_rate: f64,
    /// Simulated time [s].
    #[arg(long, default_value_t = 10.0)]
    pub duration: f64,
    /// Terrain.
    #[arg(long, value_enum, default_value = "flat")]
    pub terrain: TerrainArg,
    /// Ramp/hill inclination [deg].
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub angle_deg: f64,
    /// Step height [m] (negative: down).
    #[arg(long, default_value_t = -0.03, allow_hyphen_values = true)]
    pub step_height: f64,
    /// A push on the trunk: FX,FY,START,DURATION in N, N, s, s (world frame; repeatable).
    #[arg(long, value_parser = parse_push, allow_hyphen_values = true)]
    pub push: Vec<[f64; 4]>,
    /// Run the commands of Table 4-5 (0.2 … 0.9 m/s) and print the table (vmc, mpc).
    #[arg(long)]
    pub sweep: bool,
    /// Controller parameters (TOML of `ForceDistributionParams`, `ToeTrajectoryParams` or
    /// `MpcParams`, over the robot's defaults).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Simulator configuration (TOML; default: the ground of 2.5.2 for vmc, of 4.2.3 for
    /// toe); --terrain and --push are applied on top.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Run the controller on the state estimate (IMU, joint encoders and contact switches;
    /// docs/estimation.md) instead of the simulator's true base state.
    #[arg(long)]
    pub estimator: bool,
    /// Estimator parameters (TOML of `EstimatorParams`, over its defaults); implies
    /// --estimator.
    #[arg(long, value_name = "FILE")]
    pub estimator_params: Option<PathBuf>,
    /// Record the run to this MCAP file (open it in Foxglove).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// After the run, write the report of the recorded file (`argos report`) into DIR.
    #[arg(long, value_name = "DIR", requires = "out", conflicts_with = "sweep")]
    pub report: Option<PathBuf>,
    /// Recording rate [Hz].
    #[arg(long, default_value_t = 250.0)]
    pub record_rate: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `argos walk`: one run (text or JSON, with its report under `--report`) or, with `--sweep`,
/// Table 4-5.
pub fn walk(model: &RobotModel, urdf: &str, a: &WalkArgs) -> Result<String, CliError> {
    positive_duration(a.duration)?;
    let setup = setup(model, a)?;
    if a.sweep {
        if a.controller == Framework::Toe {
            return Err(CtrlError::Parameter(
                "--sweep runs the commands of Table 4-5 (vmc or mpc); toe walks at its fixed stride"
                    .into(),
            )
            .into());
        }
        return sweep(model, urdf, &setup, a);
    }
    let r = walk_with_progress(model, &setup, urdf, a.out.as_deref(), a.record_rate)?;
    let rep = report_of(&a.report, &a.out)?;
    if a.json {
        let Some(rep) = &rep else {
            return to_json(&r);
        };
        let mut v = serde_json::to_value(&r)?;
        v["report"] = serde_json::to_value(rep)?;
        return to_json(&v);
    }
    let mut s = walk_text(a, &r)?;
    if let Some(rep) = &rep {
        s.push_str(&rep.line());
    }
    Ok(s)
}

/// The walking run the arguments ask for: the framework (its parameters from `--params`), the
/// simulator (`--config`), the terrain and the pushes.
fn setup(model: &RobotModel, a: &WalkArgs) -> Result<WalkSetup, CliError> {
    let params_text = |path: &PathBuf| crate::error::read_text(path);
    let bad_toml = |path: &PathBuf, e: toml::de::Error| {
        CtrlError::Parameter(format!("{}: {e}", path.display()))
    };
    let mut setup = match a.controller {
        Framework::Toe => {
            let mut s = WalkSetup::toe_trajectory(a.duration);
            if let Some(path) = &a.params {
                s.controller = WalkController::Toe(
                    toml::from_str(&params_text(path)?).map_err(|e| bad_toml(path, e))?,
                );
            }
            s
        }
        Framework::Vmc => {
            let mut s = WalkSetup::force_distribution_for(model, command(a), a.duration)?;
            if let (Some(path), WalkController::ForceDistribution(base)) =
                (&a.params, &s.controller)
            {
                // The file's fields over the robot's parameters.
                let over: serde_json::Value =
                    toml::from_str(&params_text(path)?).map_err(|e| bad_toml(path, e))?;
                let params = crate::walk::overlay(base, over)
                    .map_err(|e| CtrlError::Parameter(format!("{}: {e}", path.display())))?;
                s.controller = WalkController::ForceDistribution(params);
            }
            s
        }
        Framework::Mpc => {
            let mut s = WalkSetup::mpc_for(model, command(a), a.duration)?;
            if let WalkController::Mpc(base) = &mut s.controller {
                if let Some(path) = &a.params {
                    let over: serde_json::Value =
                        toml::from_str(&params_text(path)?).map_err(|e| bad_toml(path, e))?;
                    *base = crate::walk::overlay(&*base, over)
                        .map_err(|e| CtrlError::Parameter(format!("{}: {e}", path.display())))?;
                }
                if let Some(name) = &a.gait {
                    base.legs.gait = Gait::from_name(name)?.schedule(base.legs.gait.period)?;
                }
                if let Some(list) = &a.gaits {
                    base.gait_changes = GaitChange::parse_list(list)?;
                }
            }
            s
        }
    };
    if a.controller != Framework::Mpc && (a.gait.is_some() || a.gaits.is_some()) {
        return Err(CtrlError::Parameter(
            "--gait and --gaits choose the MPC's gaits (--controller mpc)".into(),
        )
        .into());
    }
    setup.sim = sim_config(&a.config, setup.sim.clone())?;
    let angle = a.angle_deg.to_radians();
    check_finite("terrain", &[angle, a.step_height])?;
    let kind = match a.terrain {
        TerrainArg::Flat => None,
        TerrainArg::Ramp => Some(TerrainKind::Ramp { angle }),
        TerrainArg::Hill => Some(TerrainKind::Hill { angle }),
        TerrainArg::Step => Some(TerrainKind::Step {
            height: a.step_height,
        }),
    };
    if let Some(k) = kind {
        setup = setup.on(k);
    }
    for p in &a.push {
        setup = setup.push([p[0], p[1], 0.0], p[2], p[3]);
    }
    if let Some(path) = &a.estimator_params {
        let over: serde_json::Value =
            toml::from_str(&params_text(path)?).map_err(|e| bad_toml(path, e))?;
        let params = crate::walk::overlay(&EstimatorParams::default(), over)
            .map_err(|e| CtrlError::Parameter(format!("{}: {e}", path.display())))?;
        setup = setup.estimated(params);
    } else if a.estimator {
        setup = setup.estimated(EstimatorParams::default());
    }
    Ok(setup)
}

/// The velocity command of `--vx`, `--vy`, `--yaw-rate`.
fn command(a: &WalkArgs) -> WalkCommand {
    WalkCommand {
        vx: a.vx,
        vy: a.vy,
        yaw_rate: a.yaw_rate,
    }
}

/// Table 4-5: `setup` at each of its commands, beside the thesis's mean velocities.
fn sweep(
    model: &RobotModel,
    urdf: &str,
    setup: &WalkSetup,
    a: &WalkArgs,
) -> Result<String, CliError> {
    let mut rows = Vec::new();
    for (v, thesis) in TABLE_4_5 {
        let mut s = setup.clone();
        s.command = WalkCommand {
            vx: v,
            ..command(a)
        };
        let r = walk_with_progress(model, &s, urdf, None, a.record_rate)?;
        rows.push((v, thesis, r));
    }
    if a.json {
        let j: Vec<_> = rows
            .iter()
            .map(|(v, th, r)| json!({"command": v, "thesis_mean_vx": th, "result": r}))
            .collect();
        return to_json(&j);
    }
    let who = match a.controller {
        Framework::Mpc => "the MPC",
        _ => "framework 2",
    };
    let mut s = format!(
        "Table 4-5, {who} (mean v_x over the last 3/4 of each run)\n\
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
    Ok(s)
}

/// One walk as text: the run, its steady state, the command (vmc), the QP and the faults.
fn walk_text(a: &WalkArgs, r: &WalkResult) -> Result<String, CliError> {
    let title = match a.controller {
        Framework::Toe => "walk (framework 1, toe trajectories)",
        Framework::Vmc => "walk (framework 2, optimal force distribution)",
        Framework::Mpc => "walk (convex MPC on the Riccati QP)",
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
    if a.controller != Framework::Toe {
        let c = command(a);
        s.push_str(&format!(
            "command: v_x {:.3} m/s, v_y {:.3} m/s, yaw rate {:.3} rad/s\n",
            c.vx, c.vy, c.yaw_rate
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
    if let Some(e) = &r.estimator {
        s.push_str(&format!(
            "on the state estimate: {} IMU samples rejected, {} missing, {} slipping-foot updates, {} covariance repairs\n",
            e.imu_rejected, e.imu_missing, e.slips, e.covariance_repairs
        ));
    }
    Ok(s)
}

/// [`crate::walk::walk`] with a progress bar and Ctrl-C handling.
fn walk_with_progress(
    model: &RobotModel,
    setup: &WalkSetup,
    urdf: &str,
    out: Option<&std::path::Path>,
    record_rate: f64,
) -> Result<WalkResult, CliError> {
    with_progress(setup.duration, |progress| {
        crate::walk::walk(model, setup, urdf, out, record_rate, progress)
    })
}
