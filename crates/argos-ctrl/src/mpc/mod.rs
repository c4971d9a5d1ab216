//! Model-predictive control (thesis 5.2's future work): the convex MPC of Di Carlo et al.
//! ([`convex`]) behind [`MpcController`].
//!
//! [`MpcController`] is framework 2's leg layer (gait schedule, footholds by the Raibert
//! heuristic with the capture-point term of (4-16), swing ellipses, contact handling, stance
//! torques τ = Jᵀf + G(q) at the control rate) with its stance forces from the MPC, re-planned
//! every [`ConvexMpcParams::update_period`], as Cheetah-Software's convex MPC sits apart from
//! its 1 kHz leg controller. The virtual model and the force QP remain as the fallback when a
//! solve fails.

pub mod convex;
pub mod replay;

pub use convex::{ConvexMpc, ConvexMpcParams, MpcBody, MpcInput};
pub use replay::{ClarabelQp, ClarabelSolution};

use argos_kin::{JointCommand, NUM_JOINTS, Observation, RobotModel, Similarity};
use serde::{Deserialize, Serialize};

use crate::framework2::{ForceDistributionController, ForceDistributionParams, WalkCommand};
use crate::gait::{Gait, GaitSchedule};
use crate::telemetry::{FaultCounts, Telemetry};
use crate::{Controller, CtrlError};

/// A predictive controller's last plan: from controller time `t`, `states` at steps 0 … N
/// ([`argos_kin::SrbdState`]: CoM, velocity, roll/pitch/yaw, angular velocity, world frame) and
/// `forces` on each foot at steps 0 … N−1 \[N\], `dt` apart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Prediction {
    /// Time of the plan's first step \[s\] (the observation's clock).
    pub t: f64,
    /// Step \[s\].
    pub dt: f64,
    /// Predicted states x_0 … x_N.
    pub states: Vec<argos_kin::SrbdState>,
    /// Planned foot forces u_0 … u_{N−1} \[N\].
    pub forces: Vec<[nalgebra::Vector3<f64>; argos_kin::NUM_LEGS]>,
}

/// The stride period of the MPC's trot on Argos \[s\]: framework 2's 0.8 s stride (4.3)
/// cannot reach far enough above 1.3 m/s (at 1.4 m/s it sags to 0.76 m and runs 7.5 % slow);
/// at 0.5 s with half of it in swing the trot tracks 0.2 … 2.0 m/s within 1 %
/// (tests/mpc.rs, docs/controllers.md).
pub const MPC_TROT_PERIOD: f64 = 0.5;

/// Parameters of an [`MpcController`]: its leg layer (framework 2's parameters; the virtual
/// model's gains only matter for the fallback) and the MPC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcParams {
    /// Gait, swing, footholds, contact handling (and the fallback's gains).
    pub legs: ForceDistributionParams,
    /// The MPC.
    pub mpc: ConvexMpcParams,
    /// Gait changes while walking, in time order: each takes over at the first stride
    /// boundary after its time (the stride period stays `legs.gait.period`).
    pub gait_changes: Vec<GaitChange>,
}

/// A change of gait at a time of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitChange {
    /// Controller time from the first tick \[s\].
    pub at: f64,
    /// The gait.
    pub gait: Gait,
}

impl GaitChange {
    /// Parses `gait:time` pairs separated by commas (`trot:0,bound:5`).
    pub fn parse_list(text: &str) -> Result<Vec<GaitChange>, CtrlError> {
        let mut out: Vec<GaitChange> = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, at) = item.split_once(':').ok_or_else(|| {
                CtrlError::Parameter(format!("gait change `{item}` is not gait:time"))
            })?;
            let at: f64 = at.trim().parse().map_err(|_| {
                CtrlError::Parameter(format!("gait change `{item}`: `{at}` is not a time"))
            })?;
            out.push(GaitChange {
                at,
                gait: Gait::from_name(name.trim())?,
            });
        }
        validate_changes(&out)?;
        Ok(out)
    }
}

fn validate_changes(changes: &[GaitChange]) -> Result<(), CtrlError> {
    for (k, c) in changes.iter().enumerate() {
        if !(c.at.is_finite() && c.at >= 0.0) || (k > 0 && c.at < changes[k - 1].at) {
            return Err(CtrlError::Parameter(
                "gait change times must be finite, ≥ 0 and in order".into(),
            ));
        }
    }
    Ok(())
}

impl MpcParams {
    /// The parameters for `model`: the leg layer of [`ForceDistributionParams::for_robot`]
    /// with a faster trot ([`MPC_TROT_PERIOD`] on Argos, half of it in swing, scaled by
    /// similarity), the MPC's defaults with F_min scaled with the mass, the horizon's step and
    /// the update period with time and the position error bound with length.
    pub fn for_robot(model: &RobotModel) -> Result<MpcParams, CtrlError> {
        let argos = RobotModel::argos().map_err(|e| CtrlError::Parameter(e.to_string()))?;
        let s = Similarity::between(&argos, model);
        let mut legs = ForceDistributionParams::for_robot(model)?;
        legs.gait = Gait::Trot.schedule(MPC_TROT_PERIOD * s.time())?;
        let d = ConvexMpcParams::default();
        let mpc = ConvexMpcParams {
            f_min: d.f_min * s.mass,
            dt: d.dt * s.time(),
            update_period: d.update_period * s.time(),
            max_position_error: d.max_position_error * s.length,
            ..d
        };
        mpc.validate()?;
        Ok(MpcParams {
            legs,
            mpc,
            gait_changes: Vec::new(),
        })
    }
}

impl Default for MpcParams {
    /// Argos's: [`MpcParams::for_robot`] of Argos.
    fn default() -> Self {
        let legs = ForceDistributionParams {
            gait: GaitSchedule {
                period: MPC_TROT_PERIOD,
                swing_duration: 0.5 * MPC_TROT_PERIOD,
                offsets: Gait::Trot.offsets(),
            },
            ..ForceDistributionParams::default()
        };
        MpcParams {
            legs,
            mpc: ConvexMpcParams::default(),
            gait_changes: Vec::new(),
        }
    }
}

/// The MPC walking controller (see the module documentation).
pub struct MpcController {
    inner: ForceDistributionController,
    /// The gait changes to come and the stride period they use.
    gait_changes: Vec<GaitChange>,
    next_change: usize,
    period: f64,
    t0: Option<f64>,
}

impl MpcController {
    /// The controller for `model` with `params`, commanded `command`.
    pub fn new(
        model: RobotModel,
        params: MpcParams,
        command: WalkCommand,
    ) -> Result<MpcController, CtrlError> {
        validate_changes(&params.gait_changes)?;
        let period = params.legs.gait.period;
        let inner = ForceDistributionController::with_mpc(model, params.legs, params.mpc, command)?;
        Ok(MpcController {
            inner,
            gait_changes: params.gait_changes,
            next_change: 0,
            period,
            t0: None,
        })
    }

    /// Changes the gait while walking (at the next stride boundary), keeping the stride
    /// period.
    pub fn set_gait(&mut self, gait: Gait) -> Result<(), CtrlError> {
        self.inner.set_gait(gait.schedule(self.period)?)
    }

    /// The gait schedule now.
    pub fn gait(&self) -> &GaitSchedule {
        self.inner.gait()
    }

    /// The current command.
    pub fn command(&self) -> WalkCommand {
        self.inner.command()
    }

    /// Changes the command while walking (takes effect at the next tick).
    pub fn set_command(&mut self, command: WalkCommand) -> Result<(), CtrlError> {
        self.inner.set_command(command)
    }

    /// The joint angles of the nominal stance for starting a run.
    pub fn initial_joint_angles(&self) -> [f64; NUM_JOINTS] {
        self.inner.initial_joint_angles()
    }

    /// The MPC with its last plan (predicted states and forces).
    pub fn mpc(&self) -> &ConvexMpc {
        self.inner.mpc_plan().expect("built with an MPC")
    }
}

impl Controller for MpcController {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn reset(&mut self, obs: &Observation) -> Result<(), CtrlError> {
        self.t0 = Some(obs.t);
        self.next_change = 0;
        self.inner.reset(obs)
    }

    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        if self.t0.is_none() {
            self.reset(obs)?;
        }
        let t_rel = t - self.t0.expect("set above");
        while let Some(c) = self.gait_changes.get(self.next_change)
            && c.at <= t_rel
        {
            let gait = c.gait;
            self.next_change += 1;
            self.set_gait(gait)?;
        }
        self.inner.update(t, obs)
    }

    fn telemetry(&self) -> Option<&Telemetry> {
        self.inner.telemetry()
    }

    fn faults(&self) -> FaultCounts {
        self.inner.faults()
    }

    fn prediction(&self) -> Option<&Prediction> {
        self.inner.mpc_prediction()
    }
}
