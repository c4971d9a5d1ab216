//! The robot interface (DESIGN.md "Data flow"): what a controller reads ([`Observation`]) and
//! what it sends ([`JointCommand`]), the same for the simulator and the real robot.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result, check_finite};
use crate::frames::euler_from_rotation;
use crate::ids::{JointId, NUM_JOINTS, NUM_LEGS};

/// Target of one joint's motor driver: τ = sat(kp (q_des − q) + kd (q̇_des − q̇) + τ_ff).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTarget {
    /// Desired angle \[rad\].
    pub q_des: f64,
    /// Desired speed \[rad/s\].
    pub qd_des: f64,
    /// Position gain \[N m/rad\], ≥ 0.
    pub kp: f64,
    /// Velocity gain \[N m s/rad\], ≥ 0.
    pub kd: f64,
    /// Feed-forward torque \[N m\].
    pub tau_ff: f64,
}

impl JointTarget {
    /// A pure torque command.
    pub fn torque(tau: f64) -> Self {
        JointTarget {
            tau_ff: tau,
            ..Default::default()
        }
    }

    /// A PD command holding `q_des` at rest.
    pub fn hold(q_des: f64, kp: f64, kd: f64) -> Self {
        JointTarget {
            q_des,
            kp,
            kd,
            ..Default::default()
        }
    }

    /// The driver's torque before saturation at state (q, q̇).
    pub fn raw_torque(&self, q: f64, qd: f64) -> f64 {
        self.kp * (self.q_des - q) + self.kd * (self.qd_des - qd) + self.tau_ff
    }
}

/// Commands for all 12 joints, index `3 * leg + joint`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct JointCommand {
    /// Per-joint targets.
    pub joints: [JointTarget; NUM_JOINTS],
}

impl JointCommand {
    /// Zero torque on every joint.
    pub fn zero() -> Self {
        Self::default()
    }

    /// The target of one joint.
    pub fn joint(&self, id: JointId) -> &JointTarget {
        &self.joints[id.index()]
    }

    /// Mutable target of one joint.
    pub fn joint_mut(&mut self, id: JointId) -> &mut JointTarget {
        &mut self.joints[id.index()]
    }

    /// Rejects NaN/infinite entries and negative gains, naming the joint.
    pub fn validate(&self) -> Result<()> {
        for (i, t) in self.joints.iter().enumerate() {
            let id = JointId::from_index(i).expect("12 joints");
            check_finite(
                &format!("joint command for {id}"),
                &[t.q_des, t.qd_des, t.kp, t.kd, t.tau_ff],
            )?;
            if t.kp < 0.0 || t.kd < 0.0 {
                return Err(KinError::InvalidParameter(format!(
                    "joint command for {id}: gains must be non-negative (kp = {}, kd = {})",
                    t.kp, t.kd
                )));
            }
        }
        Ok(())
    }
}

/// One sample of a trunk-mounted IMU, in the trunk frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImuSample {
    /// Angular velocity measured by the gyro \[rad/s\].
    pub gyro: Vector3<f64>,
    /// Specific force measured by the accelerometer (acceleration minus gravity; +g up at
    /// rest) \[m/s²\].
    pub accel: Vector3<f64>,
}

/// What the robot's sensors report at one instant (thesis 2.1: joint encoders, IMU/estimator,
/// foot pressure sensors).
///
/// The base pose and twist are what the controller is given: the simulator's truth in a
/// ground-truth run, or a state estimator's output when one is in the loop
/// (`argos_ctrl::EstimatedController` replaces them from [`Observation::imu`], the joint
/// encoders and the contact flags). The simulator's truth for evaluation is
/// `argos_sim::Sim::ground_truth`, out of a controller's reach.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Time \[s\].
    pub t: f64,
    /// Joint angles \[rad\], index `3 * leg + joint`.
    pub q: [f64; NUM_JOINTS],
    /// Joint speeds \[rad/s\].
    pub qd: [f64; NUM_JOINTS],
    /// Measured joint torques \[N m\] (what the drivers applied).
    pub tau: [f64; NUM_JOINTS],
    /// Trunk-frame origin in the world \[m\].
    pub base_position: Vector3<f64>,
    /// Trunk orientation, body → world.
    pub base_orientation: UnitQuaternion<f64>,
    /// Trunk linear velocity, world frame \[m/s\].
    pub base_linear_velocity: Vector3<f64>,
    /// Trunk angular velocity, world frame \[rad/s\].
    pub base_angular_velocity: Vector3<f64>,
    /// Ground reaction force on each foot, world frame \[N\] (the foot force sensors).
    pub foot_forces: [Vector3<f64>; NUM_LEGS],
    /// Whether each foot touches the ground (the foot sensor's reading).
    pub contact: [bool; NUM_LEGS],
    /// The IMU sample of this control period, if one arrived (the IMU may run slower than the
    /// control loop, or drop a sample).
    pub imu: Option<ImuSample>,
}

impl Observation {
    /// An observation of a robot at rest at the origin with all joints at zero.
    pub fn at_rest() -> Self {
        Observation {
            t: 0.0,
            q: [0.0; NUM_JOINTS],
            qd: [0.0; NUM_JOINTS],
            tau: [0.0; NUM_JOINTS],
            base_position: Vector3::zeros(),
            base_orientation: UnitQuaternion::identity(),
            base_linear_velocity: Vector3::zeros(),
            base_angular_velocity: Vector3::zeros(),
            foot_forces: [Vector3::zeros(); NUM_LEGS],
            contact: [false; NUM_LEGS],
            imu: None,
        }
    }

    /// Trunk Euler ZYX angles `[roll, pitch, yaw]`.
    pub fn base_euler(&self) -> Vector3<f64> {
        euler_from_rotation(self.base_orientation.to_rotation_matrix().matrix())
    }

    /// Trunk angular velocity in the trunk frame (what a body-mounted gyro measures).
    pub fn base_angular_velocity_body(&self) -> Vector3<f64> {
        self.base_orientation
            .inverse_transform_vector(&self.base_angular_velocity)
    }

    /// Rejects observations with NaN or infinite entries (a faulty estimator or sensor).
    pub fn validate(&self) -> Result<()> {
        check_finite("observation joint angles", &self.q)?;
        check_finite("observation joint speeds", &self.qd)?;
        check_finite("observation joint torques", &self.tau)?;
        check_finite("observation base position", self.base_position.as_slice())?;
        check_finite(
            "observation base orientation",
            self.base_orientation.coords.as_slice(),
        )?;
        check_finite(
            "observation base velocity",
            self.base_linear_velocity.as_slice(),
        )?;
        check_finite(
            "observation base angular velocity",
            self.base_angular_velocity.as_slice(),
        )?;
        for f in &self.foot_forces {
            check_finite("observation foot forces", f.as_slice())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::{LegId, LegJoint};

    #[test]
    fn command_validation_names_the_joint() {
        let mut cmd = JointCommand::zero();
        assert!(cmd.validate().is_ok());
        let joint = JointId {
            leg: LegId::RL,
            joint: LegJoint::Hip,
        };
        cmd.joint_mut(joint).q_des = f64::NAN;
        let err = cmd.validate().unwrap_err();
        // The error names the joint by its id.
        assert!(err.to_string().contains(&joint.to_string()), "{err}");
        let mut cmd = JointCommand::zero();
        cmd.joints[0].kd = -1.0;
        assert!(matches!(cmd.validate(), Err(KinError::InvalidParameter(_))));
        let t = JointTarget {
            q_des: 1.0,
            qd_des: 0.5,
            kp: 10.0,
            kd: 2.0,
            tau_ff: 3.0,
        };
        assert_eq!(t.raw_torque(0.5, 0.0), 10.0 * 0.5 + 2.0 * 0.5 + 3.0);
    }

    #[test]
    fn observation_frames_and_validation() {
        let mut obs = Observation::at_rest();
        obs.base_orientation =
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        obs.base_angular_velocity = Vector3::new(1.0, 0.0, 0.0);
        let wb = obs.base_angular_velocity_body();
        assert!((wb - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((obs.base_euler().z - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(obs.validate().is_ok());
        obs.foot_forces[2].x = f64::INFINITY;
        assert!(obs.validate().is_err());
    }
}
