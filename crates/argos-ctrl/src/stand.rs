//! A joint PD holding a fixed stance (thesis (2-47), gains of Table 2-6).

use argos_kin::{
    JOINTS_PER_LEG, JointCommand, JointTarget, NUM_JOINTS, Observation, RobotModel, Similarity,
    check_finite, thesis_stance,
};
use serde::{Deserialize, Serialize};

use crate::{Controller, CtrlError};

/// τ_j = K_P (q_j^d − q_j) + K_D (q̇_j^d − q̇_j) (2-47) for every joint, with the motor driver
/// doing the PD at its own rate (the command carries q_des, kp, kd).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointPdStand {
    /// Desired joint angles \[rad\] (default: the thesis stance (2-44)–(2-46)).
    pub q_des: [f64; NUM_JOINTS],
    /// K_P per joint of a leg (abad, hip, knee) \[N m/rad\] (Table 2-6: 1e6).
    pub kp: [f64; JOINTS_PER_LEG],
    /// K_D per joint of a leg (abad, hip, knee) \[N m s/rad\] (Table 2-6: 1e4).
    pub kd: [f64; JOINTS_PER_LEG],
}

impl Default for JointPdStand {
    fn default() -> Self {
        JointPdStand {
            q_des: thesis_stance(),
            kp: [1e6; 3],
            kd: [1e4; 3],
        }
    }
}

impl JointPdStand {
    /// The stand controller for `model`: its standing posture ([`RobotModel::stance`]) held by
    /// Table 2-6's gains carried over from Argos by similarity (joint stiffness μ λ, damping
    /// μ λ √λ, [`Similarity`]); for Argos itself the defaults.
    pub fn for_robot(model: &RobotModel) -> Result<Self, CtrlError> {
        let argos = RobotModel::argos().map_err(|e| CtrlError::Parameter(e.to_string()))?;
        let s = Similarity::between(&argos, model);
        let d = JointPdStand::default();
        let c = JointPdStand {
            q_des: model.stance,
            kp: d.kp.map(|k| k * s.torque()),
            kd: d.kd.map(|k| k * s.rotational_damping()),
        };
        c.validate()?;
        Ok(c)
    }

    /// A stand controller for `q_des` with the same gains on every joint.
    pub fn new(q_des: [f64; NUM_JOINTS], kp: f64, kd: f64) -> Result<Self, CtrlError> {
        let c = JointPdStand {
            q_des,
            kp: [kp; 3],
            kd: [kd; 3],
        };
        c.validate()?;
        Ok(c)
    }

    /// Rejects non-finite targets and negative gains.
    pub fn validate(&self) -> Result<(), CtrlError> {
        check_finite("stand q_des", &self.q_des)
            .map_err(|e| CtrlError::Parameter(e.to_string()))?;
        for g in self.kp.iter().chain(&self.kd) {
            if !(g.is_finite() && *g >= 0.0) {
                return Err(CtrlError::Parameter(format!(
                    "gains must be finite and ≥ 0, got {g}"
                )));
            }
        }
        Ok(())
    }
}

impl Controller for JointPdStand {
    fn name(&self) -> &str {
        "joint_pd_stand"
    }

    fn reset(&mut self, _obs: &Observation) -> Result<(), CtrlError> {
        self.validate()
    }

    fn update(&mut self, _t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        obs.validate()
            .map_err(|e| CtrlError::Observation(e.to_string()))?;
        Ok(JointCommand {
            joints: std::array::from_fn(|j| {
                JointTarget::hold(
                    self.q_des[j],
                    self.kp[j % JOINTS_PER_LEG],
                    self.kd[j % JOINTS_PER_LEG],
                )
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn for_argos_is_the_default_and_scales_with_the_robot() {
        let argos = RobotModel::argos().unwrap();
        assert_eq!(
            JointPdStand::for_robot(&argos).unwrap(),
            JointPdStand::default()
        );
        let go1 = RobotModel::named("go1").unwrap();
        let c = JointPdStand::for_robot(&go1).unwrap();
        let s = Similarity::between(&argos, &go1);
        assert_eq!(c.q_des, go1.stance);
        assert!((c.kp[0] - 1e6 * s.mass * s.length).abs() < 1e-6);
        assert!((c.kd[0] - 1e4 * s.mass * s.length * s.length.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn holds_the_stance_with_table_2_6_gains() {
        let mut c = JointPdStand::default();
        let obs = Observation::at_rest();
        c.reset(&obs).unwrap();
        let cmd = c.update(0.0, &obs).unwrap();
        let q = thesis_stance();
        for j in 0..NUM_JOINTS {
            assert_eq!(cmd.joints[j].q_des, q[j]);
            assert_eq!((cmd.joints[j].kp, cmd.joints[j].kd), (1e6, 1e4));
        }
        // τ at q = 0 is kp (q_des − 0): the PD law (2-47).
        assert_eq!(cmd.joints[1].raw_torque(0.0, 0.0), 1e6 * q[1]);
    }

    #[test]
    fn bad_observations_and_parameters_are_errors() {
        let mut c = JointPdStand::default();
        let mut obs = Observation::at_rest();
        obs.qd[3] = f64::NAN;
        assert!(matches!(
            c.update(0.0, &obs),
            Err(CtrlError::Observation(_))
        ));
        assert!(JointPdStand::new(thesis_stance(), -1.0, 0.0).is_err());
    }
}
