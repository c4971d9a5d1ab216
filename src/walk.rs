//! Walking runs: a thesis framework on a terrain with pushes, recorded or not. The CLI's
//! `argos walk`, the Python `argos.walk` and the integration tests all go through [`walk`].

use std::path::Path;

use argos_ctrl::{
    Controller, EstimatedController, EstimatorFaults, EstimatorParams, FaultCounts,
    ForceDistributionController, ForceDistributionParams, MpcController, MpcParams,
    ToeTrajectoryController, ToeTrajectoryParams, WalkCommand,
};
use argos_kin::{JointCommand, NUM_JOINTS, Observation, RobotModel};
use argos_sim::{ContactConfig, Push, RobotState, Sim, SimConfig, Terrain};
use serde::Serialize;

use crate::Error;
pub use crate::progress::Progress;
use crate::record::Recorder;
use crate::scenario::{self, Flow, RunSummary};

/// Which thesis framework walks. (Made once per run, so the variants' size difference does not
/// matter.)
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(clippy::large_enum_variant)]
pub enum WalkController {
    /// Framework 1 (4.2): toe trajectories and joint PD.
    Toe(ToeTrajectoryParams),
    /// Framework 2 (4.3): virtual model and force-distribution QP.
    ForceDistribution(ForceDistributionParams),
    /// Framework 2's leg layer with the stance forces of the convex MPC (thesis 5.2).
    Mpc(MpcParams),
}

/// Terrains the CLI names (`--terrain`); any [`Terrain`] can be given through a sim config.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum TerrainKind {
    /// Level ground at z = 0.
    Flat,
    /// Level for x < 1 m, then a ramp of `angle` \[rad\] (negative: downhill) 5 m long, then level.
    Ramp {
        /// Inclination \[rad\].
        angle: f64,
    },
    /// Up a ramp of `angle` \[rad\] from x = 1 m for 3 m, then down again for 3 m.
    Hill {
        /// Inclination \[rad\].
        angle: f64,
    },
    /// Level, then at x = 1.5 m a step of `height` \[m\] (negative: down).
    Step {
        /// Step height \[m\].
        height: f64,
    },
}

impl TerrainKind {
    /// The terrain.
    pub fn terrain(&self) -> Terrain {
        let ramp = |lengths: &[f64], heights: &[f64]| {
            // A heightfield with one row pair (the edge value holds across y) and samples at
            // the ramp's kinks: cell = the ramp length (all ramps of a terrain equally long).
            let cell = lengths[0];
            let row: Vec<f64> = heights.to_vec();
            Terrain::Heightfield {
                origin: [1.0, -cell],
                cell,
                heights: vec![row.clone(), row.clone(), row],
            }
        };
        match *self {
            TerrainKind::Flat => Terrain::Flat { height: 0.0 },
            TerrainKind::Ramp { angle } => ramp(&[5.0], &[0.0, 5.0 * angle.tan()]),
            TerrainKind::Hill { angle } => {
                let h = 3.0 * angle.tan();
                ramp(&[3.0, 3.0], &[0.0, h, 0.0])
            }
            TerrainKind::Step { height } => Terrain::Steps {
                heading: 0.0,
                edges: vec![1.5],
                heights: vec![0.0, height],
            },
        }
    }
}

/// Everything a walking run needs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WalkSetup {
    /// The controller and its parameters.
    pub controller: WalkController,
    /// The command (framework 2; framework 1 walks at its fixed stride).
    pub command: WalkCommand,
    /// Simulated time \[s\].
    pub duration: f64,
    /// The simulator configuration (terrain and pushes included).
    pub sim: SimConfig,
    /// Run the controller on a state estimate from the IMU, the encoders and the contact
    /// switches ([`EstimatedController`]) instead of the simulator's true base state (None,
    /// the default).
    pub estimator: Option<EstimatorParams>,
}

impl WalkSetup {
    /// Framework 2 at `command` on flat ground with the simulator defaults (the ground of 2.5.2).
    pub fn force_distribution(command: WalkCommand, duration: f64) -> Self {
        WalkSetup {
            controller: WalkController::ForceDistribution(ForceDistributionParams::default()),
            command,
            duration,
            sim: SimConfig::default(),
            estimator: None,
        }
    }

    /// Framework 2 for `model` ([`ForceDistributionParams::for_robot`]: Argos's parameters
    /// carried over by similarity; the simulator with [`SimConfig::for_robot`]'s substeps; for
    /// Argos the same as [`WalkSetup::force_distribution`]).
    pub fn force_distribution_for(
        model: &RobotModel,
        command: WalkCommand,
        duration: f64,
    ) -> Result<Self, Error> {
        Ok(WalkSetup {
            controller: WalkController::ForceDistribution(ForceDistributionParams::for_robot(
                model,
            )?),
            sim: SimConfig::for_robot(model),
            ..Self::force_distribution(command, duration)
        })
    }

    /// The MPC controller for `model` ([`MpcParams::for_robot`]) at `command`.
    pub fn mpc_for(model: &RobotModel, command: WalkCommand, duration: f64) -> Result<Self, Error> {
        Ok(WalkSetup {
            controller: WalkController::Mpc(MpcParams::for_robot(model)?),
            sim: SimConfig::for_robot(model),
            ..Self::force_distribution(command, duration)
        })
    }

    /// Framework 1 with the parameters and ground of 4.2.3 (k = 1e4 N/m, b = 1e3 N s/m).
    pub fn toe_trajectory(duration: f64) -> Self {
        WalkSetup {
            controller: WalkController::Toe(ToeTrajectoryParams::default()),
            command: WalkCommand::default(),
            duration,
            sim: SimConfig {
                contact: ContactConfig {
                    damping: 1e3,
                    ..Default::default()
                },
                ..Default::default()
            },
            estimator: None,
        }
    }

    /// With the controller run on a state estimate with `params`.
    pub fn estimated(mut self, params: EstimatorParams) -> Self {
        self.estimator = Some(params);
        self
    }

    /// With `terrain`.
    pub fn on(mut self, terrain: TerrainKind) -> Self {
        self.sim.terrain = terrain.terrain();
        self
    }

    /// With a push of `force` \[N\] (world frame) at the trunk from `start` for `duration` \[s\].
    pub fn push(mut self, force: [f64; 3], start: f64, duration: f64) -> Self {
        self.sim.pushes.push(Push {
            start,
            duration,
            force,
            ..Default::default()
        });
        self
    }
}

/// `base` with the fields of `overrides` on top (a JSON object, e.g. a parameter file read
/// from TOML; nested tables are merged field by field, so a file that sets `vmc.kp` keeps the
/// base's `vmc.kd`). An unknown or mistyped field is an error, as when deserialising.
pub fn overlay<T: Serialize + serde::de::DeserializeOwned>(
    base: &T,
    overrides: serde_json::Value,
) -> Result<T, serde_json::Error> {
    fn merge(into: &mut serde_json::Value, from: serde_json::Value) {
        match (into, from) {
            (serde_json::Value::Object(a), serde_json::Value::Object(b)) => {
                for (k, v) in b {
                    match a.get_mut(&k) {
                        Some(slot) => merge(slot, v),
                        None => {
                            a.insert(k, v);
                        }
                    }
                }
            }
            (slot, v) => *slot = v,
        }
    }
    let mut value = serde_json::to_value(base)?;
    merge(&mut value, overrides);
    serde_json::from_value(value)
}

/// A finished walk.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WalkResult {
    /// The run summary (velocities, attitude, fall, QP statistics).
    pub summary: RunSummary,
    /// The command.
    pub command: WalkCommand,
    /// The recoverable faults the controller survived.
    pub faults: FaultCounts,
    /// The faults the state estimator survived, for a run on the estimate.
    pub estimator: Option<EstimatorFaults>,
}

/// Runs `setup` with `model`, recording to `out` at `record_rate` \[Hz\] if given.
pub fn walk(
    model: &RobotModel,
    setup: &WalkSetup,
    urdf: &str,
    out: Option<&Path>,
    record_rate: f64,
    progress: Progress,
) -> Result<WalkResult, Error> {
    walk_observed(model, setup, urdf, out, record_rate, |_, obs, _, _| {
        progress(obs.t)
    })
}

/// [`walk`] with an `observer` of every control period, called after the recorder with the
/// simulator, the observation, the command and the controller (its telemetry and estimate); its
/// [`Flow::Stop`] ends the run (e.g. the Python binding collects its arrays here).
pub fn walk_observed(
    model: &RobotModel,
    setup: &WalkSetup,
    urdf: &str,
    out: Option<&Path>,
    record_rate: f64,
    observer: impl FnMut(&Sim, &Observation, &JointCommand, &dyn Controller) -> Flow,
) -> Result<WalkResult, Error> {
    if !(setup.duration.is_finite() && setup.duration > 0.0) {
        return Err(Error::Ctrl(argos_ctrl::CtrlError::Parameter(format!(
            "duration must be positive, got {}",
            setup.duration
        ))));
    }
    setup.command.validate()?;
    let ground_z = setup.sim.terrain.height(0.0, 0.0);
    let mut sim = Sim::new(model.clone(), setup.sim.clone())?;
    let (mut ctrl, q0): (Box<dyn Controller + Send>, [f64; NUM_JOINTS]) = match &setup.controller {
        WalkController::Toe(p) => {
            let c = ToeTrajectoryController::new(model.clone(), p.clone())?;
            let q0 = c.initial_joint_angles();
            (Box::new(c), q0)
        }
        WalkController::ForceDistribution(p) => {
            let c = ForceDistributionController::new(model.clone(), p.clone(), setup.command)?;
            let q0 = c.initial_joint_angles();
            (Box::new(c), q0)
        }
        WalkController::Mpc(p) => {
            let c = MpcController::new(model.clone(), p.clone(), setup.command)?;
            let q0 = c.initial_joint_angles();
            (Box::new(c), q0)
        }
    };
    if let Some(params) = setup.estimator {
        ctrl = Box::new(EstimatedController::new(model, params, ctrl)?);
    }
    sim.reset(&RobotState::standing(model, q0, ground_z, 0.0))?;
    let recorder = match out {
        Some(path) => Some(Recorder::create(
            path,
            &sim,
            urdf,
            ctrl.name(),
            record_rate,
        )?),
        None => None,
    };
    let summary =
        scenario::run_recorded(&mut sim, ctrl.as_mut(), setup.duration, recorder, observer)?;
    Ok(WalkResult {
        summary,
        command: setup.command,
        faults: ctrl.faults(),
        estimator: ctrl.estimate().map(|e| e.faults),
    })
}

/// The commands of Table 4-5 and the thesis's mean velocities for them.
pub const TABLE_4_5: [(f64, f64); 6] = [
    (0.2, 0.1945),
    (0.35, 0.348),
    (0.5, 0.4986),
    (0.65, 0.6499),
    (0.8, 0.7873),
    (0.9, 0.8734),
];
