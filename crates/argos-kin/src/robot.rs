//! Whole-robot kinematics: all feet, the robot's centre of mass and composite inertia, gravity
//! torques of all joints. Joint vectors are `[f64; 12]` indexed `3 * leg + joint`.

use nalgebra::{Matrix3, Vector3};

use crate::frames::BasePose;
use crate::ids::{JOINTS_PER_LEG, LegId, NUM_JOINTS, NUM_LEGS};
use crate::model::{Inertial, RobotModel};

/// Standard gravity \[m/s²\] used throughout argos (thesis (2-26): g = 9.81).
pub const GRAVITY: f64 = 9.81;

/// Gravity vector in the world frame (z up).
pub fn gravity_world() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -GRAVITY)
}

/// The three joint angles of `leg` from a 12-vector.
pub fn leg_joints(q: &[f64; NUM_JOINTS], leg: LegId) -> Vector3<f64> {
    let i = leg.index() * JOINTS_PER_LEG;
    Vector3::new(q[i], q[i + 1], q[i + 2])
}

/// A 12-vector with the same three joint values on every leg (e.g. the thesis stance).
pub fn same_on_all_legs(abad: f64, hip: f64, knee: f64) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| [abad, hip, knee][i % JOINTS_PER_LEG])
}

impl RobotModel {
    /// Foot centres in the trunk frame.
    pub fn foot_positions_body(&self, q: &[f64; NUM_JOINTS]) -> [Vector3<f64>; NUM_LEGS] {
        std::array::from_fn(|i| self.legs[i].foot_position_body(&leg_joints(q, LegId::ALL[i])))
    }

    /// Foot Jacobians ∂p/∂q of every leg (columns abad, hip, knee), trunk-frame axes.
    pub fn foot_jacobians(&self, q: &[f64; NUM_JOINTS]) -> [Matrix3<f64>; NUM_LEGS] {
        std::array::from_fn(|i| self.legs[i].jacobian(&leg_joints(q, LegId::ALL[i])))
    }

    /// Foot centres in the hip frames of their legs.
    pub fn foot_positions_hip(&self, q: &[f64; NUM_JOINTS]) -> [Vector3<f64>; NUM_LEGS] {
        std::array::from_fn(|i| self.legs[i].foot_position(&leg_joints(q, LegId::ALL[i])))
    }

    /// Foot centres in the world frame for a trunk pose.
    pub fn foot_positions_world(
        &self,
        pose: &BasePose,
        q: &[f64; NUM_JOINTS],
    ) -> [Vector3<f64>; NUM_LEGS] {
        let r = pose.rotation();
        let body = self.foot_positions_body(q);
        std::array::from_fn(|i| pose.position + r * body[i])
    }

    /// Every link's mass properties in the trunk frame at `q` (trunk first, then per leg
    /// abad, thigh, calf).
    pub fn link_inertials_body(&self, q: &[f64; NUM_JOINTS]) -> Vec<Inertial> {
        let mut out = Vec::with_capacity(1 + NUM_JOINTS);
        out.push(self.trunk);
        for leg in &self.legs {
            let f = leg.frames(&leg_joints(q, leg.id));
            for k in 0..JOINTS_PER_LEG {
                let origin = leg.hip_position + f.joint_origins[k];
                out.push(leg.links[k].transformed(&f.link_rotations[k], &origin));
            }
        }
        out
    }

    /// The whole robot as one rigid body at `q`, in the trunk frame: total mass, CoM and
    /// composite inertia about the CoM (what the SRBD model (2-25)–(2-27) uses).
    pub fn composite_inertial(&self, q: &[f64; NUM_JOINTS]) -> Inertial {
        self.link_inertials_body(q)
            .iter()
            .fold(Inertial::zero(), |acc, i| acc.combined(i))
    }

    /// Centre of mass of the whole robot in the trunk frame.
    pub fn com_body(&self, q: &[f64; NUM_JOINTS]) -> Vector3<f64> {
        self.composite_inertial(q).com
    }

    /// Gravity torques G(q) of all 12 joints for a trunk orientation (rotation body → world).
    pub fn gravity_torques(
        &self,
        q: &[f64; NUM_JOINTS],
        rotation: &Matrix3<f64>,
    ) -> [f64; NUM_JOINTS] {
        let g_body = rotation.transpose() * gravity_world();
        let mut tau = [0.0; NUM_JOINTS];
        for leg in &self.legs {
            let t = leg.gravity_torques(&leg_joints(q, leg.id), &g_body);
            tau[leg.id.index() * 3..leg.id.index() * 3 + 3].copy_from_slice(t.as_slice());
        }
        tau
    }
}
