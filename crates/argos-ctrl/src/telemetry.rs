//! What a controller did in its last tick, for recordings, summaries and tests: the internals an
//! engineer wants to see beside the robot (desired pose, virtual wrench, QP forces, gait phase,
//! footholds).

use nalgebra::Vector3;
use serde::Serialize;

use argos_kin::NUM_LEGS;

/// How a leg is controlled in this tick (thesis 4.3.6, Fig. 4-13).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LegMode {
    /// Swing by the schedule: position control along the swing trajectory (4.3.7).
    #[default]
    Swing,
    /// Stance with sensed contact: force control by the QP (4.3.8).
    Stance,
    /// Stance by the schedule without sensed force: moving straight down until contact (4.3.4).
    Recovery,
}

impl LegMode {
    /// The mode's name, as recordings and the Python binding write it (the serde name):
    /// `"swing"`, `"stance"` or `"recovery"`.
    pub fn name(self) -> &'static str {
        match self {
            LegMode::Swing => "swing",
            LegMode::Stance => "stance",
            LegMode::Recovery => "recovery",
        }
    }
}

/// One force-distribution solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QpTick {
    /// Clarabel reported `Solved` (false: fallback forces were used).
    pub solved: bool,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall-clock time of the solve (set-up update included) \[s\].
    pub solve_time: f64,
}

/// The internals of one control tick, world frame unless named otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Telemetry {
    /// Control time \[s\].
    pub t: f64,
    /// Stride phase φ ∈ [0, 1) of each leg, measured from its lift-off (4-12) (the plan
    /// tracker: each leg's fraction of its swing done, 0 in stance).
    pub stride_phase: [f64; NUM_LEGS],
    /// How each leg was controlled.
    pub leg_mode: [LegMode; NUM_LEGS],
    /// Desired CoM position (4-36) \[m\].
    pub desired_com: Vector3<f64>,
    /// Measured CoM position \[m\].
    pub com: Vector3<f64>,
    /// Desired trunk Euler angles (roll, pitch, yaw) \[rad\].
    pub desired_euler: Vector3<f64>,
    /// Desired CoM velocity (4-37) \[m/s\].
    pub desired_velocity: Vector3<f64>,
    /// Virtual wrench (4-39): force \[N\] and torque about the CoM \[N m\].
    pub wrench: [f64; 6],
    /// Ground reaction forces the QP asked of each foot \[N\] (zero off the stance set).
    pub qp_forces: [Vector3<f64>; NUM_LEGS],
    /// Foot forces measured by the foot sensors \[N\].
    pub measured_forces: [Vector3<f64>; NUM_LEGS],
    /// Current foothold target of each leg (swing: the planned touch-down point; stance: where
    /// the foot is) \[m\].
    pub footholds: [Vector3<f64>; NUM_LEGS],
    /// Desired foot positions \[m\] (swing and recovery legs; stance legs: the measured foot).
    pub desired_feet: [Vector3<f64>; NUM_LEGS],
    /// The QP solve of this tick, if one ran (at least one stance leg).
    pub qp: Option<QpTick>,
    /// Static stability margin of the CoM's ground projection in the support polygon of the
    /// force-controlled feet \[m\] (negative: outside, or off the support line of a trot).
    pub support_margin: Option<f64>,
}

impl Default for Telemetry {
    fn default() -> Self {
        Telemetry {
            t: 0.0,
            stride_phase: [0.0; NUM_LEGS],
            leg_mode: [LegMode::Swing; NUM_LEGS],
            desired_com: Vector3::zeros(),
            com: Vector3::zeros(),
            desired_euler: Vector3::zeros(),
            desired_velocity: Vector3::zeros(),
            wrench: [0.0; 6],
            qp_forces: [Vector3::zeros(); NUM_LEGS],
            measured_forces: [Vector3::zeros(); NUM_LEGS],
            footholds: [Vector3::zeros(); NUM_LEGS],
            desired_feet: [Vector3::zeros(); NUM_LEGS],
            qp: None,
            support_margin: None,
        }
    }
}

/// Recoverable faults a controller survived so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct FaultCounts {
    /// Position targets out of reach (the leg kept its last angles).
    pub ik: u64,
    /// Feet in stance by the schedule that sensed no force and were moved down (4.3.4).
    pub contact_recoveries: u64,
    /// QP solves that fell back to the last good or an even split of the forces.
    pub qp_failures: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_mode_names_are_the_serde_names() {
        for m in [LegMode::Swing, LegMode::Stance, LegMode::Recovery] {
            let serde_name = serde_json::to_value(m).unwrap();
            assert_eq!(serde_name.as_str(), Some(m.name()));
        }
        assert_eq!(LegMode::Recovery.name(), "recovery");
    }
}
