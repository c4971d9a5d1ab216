//! `argos stand` and `argos drop`: the robot in a stance under a joint PD in the simulator
//! (thesis 2.6), standing on the ground or released above it.

use std::path::PathBuf;

use argos_ctrl::JointPdStand;
use argos_kin::{KinError, NUM_JOINTS, RobotModel, check_finite, same_on_all_legs, statics};
use argos_sim::{ContactConfig, RobotState, Sim, SimConfig};
use clap::ValueEnum;

use super::{CliError, deg_or, positive_duration, run_summary, sim_config};
use crate::progress::with_progress;
use crate::record::Recorder;
use crate::scenario::{self, RunSummary};

/// Ground of the stand experiment.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Ground {
    /// k = 1e5 N/m, b = 1e4 N s/m (the statics experiments of 2.6).
    Stiff,
    /// k = 1e4 N/m, b = 5e2 N s/m (the walking simulations, 2.5.2).
    Default,
}

/// The arguments of `argos stand`.
#[derive(Debug, clap::Args)]
pub struct StandArgs {
    /// Simulated time [s].
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Ground: `stiff` (2.6 statics experiment) or `default` (walking ground of 2.5.2).
    #[arg(long, value_enum, default_value = "stiff")]
    pub ground: Ground,
    /// PD gain K_P [N m/rad] (default: Table 2-6's 1e6 for Argos, carried over by similarity
    /// to another robot, `JointPdStand::for_robot`).
    #[arg(long)]
    pub kp: Option<f64>,
    /// PD gain K_D [N m s/rad] (default: Table 2-6's 1e4 for Argos, by similarity otherwise).
    #[arg(long)]
    pub kd: Option<f64>,
    /// Hip angle of every leg [deg] (default: the robot's standing posture, for Argos the
    /// thesis stance with hip −45°, knee 90°).
    #[arg(long, allow_negative_numbers = true)]
    pub hip: Option<f64>,
    /// Knee angle of every leg [deg] (default: the standing posture, for Argos 90°).
    #[arg(long, allow_negative_numbers = true)]
    pub knee: Option<f64>,
    /// Simulator configuration (TOML); replaces the `--ground` choice.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Record the run to this MCAP file (open it in Foxglove).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Recording rate [Hz].
    #[arg(long, default_value_t = 250.0)]
    pub record_rate: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The arguments of `argos drop`.
#[derive(Debug, clap::Args)]
pub struct DropArgs {
    /// Drop height of the feet above the ground [m].
    #[arg(long, default_value_t = 0.05)]
    pub height: f64,
    /// Simulated time [s].
    #[arg(long, default_value_t = 3.0)]
    pub duration: f64,
    /// PD gain K_P [N m/rad] (0 with --kd 0: a limp robot; default as for `stand`).
    #[arg(long)]
    pub kp: Option<f64>,
    /// PD gain K_D [N m s/rad] (default as for `stand`).
    #[arg(long)]
    pub kd: Option<f64>,
    /// Simulator configuration (TOML).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Record the run to this MCAP file (open it in Foxglove).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Recording rate [Hz].
    #[arg(long, default_value_t = 250.0)]
    pub record_rate: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `argos stand`: the stance of the arguments on the ground.
pub fn stand(model: &RobotModel, urdf: &str, a: &StandArgs) -> Result<String, CliError> {
    positive_duration(a.duration)?;
    let contact = match a.ground {
        Ground::Stiff => ContactConfig::statics_experiment(),
        Ground::Default => ContactConfig::default(),
    };
    let cfg = sim_config(
        &a.config,
        SimConfig {
            contact,
            ..Default::default()
        },
    )?;
    let q = if a.hip.is_none() && a.knee.is_none() {
        model.stance
    } else {
        same_on_all_legs(
            statics::THESIS_STANCE_ABAD,
            deg_or(a.hip, statics::THESIS_STANCE_HIP),
            deg_or(a.knee, statics::THESIS_STANCE_KNEE),
        )
    };
    check_finite("stance angles", &q)?;
    let run = StandRun {
        q,
        clearance: 0.0,
        kp: a.kp,
        kd: a.kd,
        duration: a.duration,
    };
    let summary = run.run(model, cfg, urdf, &a.out, a.record_rate)?;
    run_summary(&summary, a.json, "stand")
}

/// `argos drop`: the standing posture (for Argos the thesis stance) released `--height` above the ground.
pub fn drop(model: &RobotModel, urdf: &str, a: &DropArgs) -> Result<String, CliError> {
    positive_duration(a.duration)?;
    check_finite("drop height", &[a.height])?;
    if a.height < 0.0 {
        return Err(KinError::InvalidParameter(format!(
            "drop height must be ≥ 0, got {}",
            a.height
        ))
        .into());
    }
    let cfg = sim_config(&a.config, SimConfig::default())?;
    let run = StandRun {
        q: model.stance,
        clearance: a.height,
        kp: a.kp,
        kd: a.kd,
        duration: a.duration,
    };
    let summary = run.run(model, cfg, urdf, &a.out, a.record_rate)?;
    run_summary(&summary, a.json, "drop")
}

/// The robot released `clearance` above the ground in the stance `q`, held by a joint PD.
struct StandRun {
    q: [f64; NUM_JOINTS],
    clearance: f64,
    kp: Option<f64>,
    kd: Option<f64>,
    duration: f64,
}

impl StandRun {
    /// Runs it with a progress bar and Ctrl-C handling, recorded to `out` if given.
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
        let gains = JointPdStand::for_robot(model)?;
        let mut ctrl = JointPdStand::new(
            self.q,
            self.kp.unwrap_or(gains.kp[0]),
            self.kd.unwrap_or(gains.kd[0]),
        )?;
        let recorder = match out {
            Some(path) => Some(Recorder::create(
                path,
                &sim,
                urdf,
                argos_ctrl::Controller::name(&ctrl),
                record_rate,
            )?),
            None => None,
        };
        with_progress(self.duration, |progress| {
            scenario::run_recorded(
                &mut sim,
                &mut ctrl,
                self.duration,
                recorder,
                |_, obs, _, _| progress(obs.t),
            )
        })
    }
}
