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

pub use convex::{ConvexMpc, ConvexMpcParams, MpcInput};

use argos_kin::{JointCommand, NUM_JOINTS, Observation, RobotModel};
use serde::{Deserialize, Serialize};

use crate::framework2::{ForceDistributionController, ForceDistributionParams, WalkCommand};
use crate::telemetry::{FaultCounts, Telemetry};
use crate::{Controller, CtrlError};

/// Parameters of an [`MpcController`]: its leg layer (framework 2's parameters; the virtual
/// model's gains only matter for the fallback) and the MPC.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcParams {
    /// Gait, swing, footholds, contact handling (and the fallback's gains).
    pub legs: ForceDistributionParams,
    /// The MPC.
    pub mpc: ConvexMpcParams,
}

impl MpcParams {
    /// The parameters for `model`: the leg layer of [`ForceDistributionParams::for_robot`],
    /// the MPC's defaults with the force bounds scaled with the robot's mass.
    pub fn for_robot(model: &RobotModel) -> Result<MpcParams, CtrlError> {
        let legs = ForceDistributionParams::for_robot(model)?;
        let d = ConvexMpcParams::default();
        let argos = RobotModel::argos().map_err(|e| CtrlError::Parameter(e.to_string()))?;
        let mu = model.total_mass() / argos.total_mass();
        let mpc = ConvexMpcParams {
            f_min: d.f_min * mu,
            ..d
        };
        mpc.validate()?;
        Ok(MpcParams { legs, mpc })
    }
}

/// The MPC walking controller (see the module documentation).
pub struct MpcController {
    inner: ForceDistributionController,
}

impl MpcController {
    /// The controller for `model` with `params`, commanded `command`.
    pub fn new(
        model: RobotModel,
        params: MpcParams,
        command: WalkCommand,
    ) -> Result<MpcController, CtrlError> {
        let inner = ForceDistributionController::with_mpc(model, params.legs, params.mpc, command)?;
        Ok(MpcController { inner })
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
        self.inner.reset(obs)
    }

    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        self.inner.update(t, obs)
    }

    fn telemetry(&self) -> Option<&Telemetry> {
        self.inner.telemetry()
    }

    fn faults(&self) -> FaultCounts {
        self.inner.faults()
    }
}
