//! Framework 1 of the thesis (section 4.2): toe-level trajectory tracking. A trot schedule,
//! sixth-order swing polynomials (4-1)–(4-4) and a linear stance segment (4-3) for every foot in
//! its hip frame, inverse kinematics (2-15)–(2-18) to joint angles, the 2-D Jacobian (4-7)–(4-8)
//! to joint speeds, and the joint PD (4-9)–(4-11) with the gains of Table 4-1 (run by the motor
//! drivers, saturated at ±120 N m).

use argos_kin::{
    JOINTS_PER_LEG, JointCommand, JointTarget, LegId, NUM_JOINTS, NUM_LEGS, Observation,
    RobotModel, same_on_all_legs,
};
use nalgebra::{Matrix2, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::gait::{GaitSchedule, LegPhase};
use crate::swing::Sextic;
use crate::{Controller, CtrlError};

/// Parameters of framework 1; defaults from section 4.2.3 and Tables 4-1 and 4-3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToeTrajectoryParams {
    /// Stride period T \[s\] (4.2.3: 0.75 s); swing and stance last T/2 each.
    pub period: f64,
    /// Distance from one foothold to the next \[m\] (4.2.3: 0.2 m).
    pub step_length: f64,
    /// Apex height of the swing above the stance height \[m\] (4.2.3: 0.07 m).
    pub swing_height: f64,
    /// K_P of (abad, hip, knee) \[N m/rad\] (Table 4-1: 2000, 1000, 2000).
    pub kp: [f64; JOINTS_PER_LEG],
    /// K_D of (abad, hip, knee) \[N m s/rad\] (Table 4-1: 100, 300, 300).
    pub kd: [f64; JOINTS_PER_LEG],
    /// Hip angle of the nominal stance \[rad\] (Table 4-3: −36°).
    pub nominal_hip: f64,
    /// Knee angle of the nominal stance \[rad\] (Table 4-3: 72°).
    pub nominal_knee: f64,
}

impl Default for ToeTrajectoryParams {
    fn default() -> Self {
        ToeTrajectoryParams {
            period: 0.75,
            step_length: 0.2,
            swing_height: 0.07,
            kp: [2000.0, 1000.0, 2000.0],
            kd: [100.0, 300.0, 300.0],
            nominal_hip: (-36f64).to_radians(),
            nominal_knee: 72f64.to_radians(),
        }
    }
}

/// The toe-trajectory controller of thesis 4.2.
#[derive(Debug, Clone)]
pub struct ToeTrajectoryController {
    params: ToeTrajectoryParams,
    model: RobotModel,
    gait: GaitSchedule,
    x_swing: Sextic,
    z_swing: Sextic,
    /// Nominal foot (x, z) in each hip frame: the centre of the stride.
    nominal: [Vector2<f64>; NUM_LEGS],
    stance_speed: f64,
    last_q: [f64; NUM_JOINTS],
    ik_faults: u64,
}

impl ToeTrajectoryController {
    /// The controller for `model` with `params`.
    pub fn new(model: RobotModel, params: ToeTrajectoryParams) -> Result<Self, CtrlError> {
        // Its trajectories, IK and Jacobians are the thesis's planar formulas (4-3)–(4-11) with
        // Argos's dimensions and joint signs.
        if model != RobotModel::argos().map_err(|e| CtrlError::Parameter(e.to_string()))? {
            return Err(CtrlError::UnsupportedRobot {
                controller: "framework 1 (toe trajectories, 4.2)".into(),
                supported: "the thesis's Argos".into(),
                robot: model.name.clone(),
            });
        }
        let finite = [
            params.period,
            params.step_length,
            params.swing_height,
            params.nominal_hip,
            params.nominal_knee,
        ]
        .iter()
        .chain(&params.kp)
        .chain(&params.kd)
        .all(|v| v.is_finite());
        if !finite || params.kp.iter().chain(&params.kd).any(|g| *g < 0.0) {
            return Err(CtrlError::Parameter(
                "toe-trajectory parameters must be finite, gains ≥ 0".into(),
            ));
        }
        if params.swing_height < 0.0 {
            return Err(CtrlError::Parameter("swing height must be ≥ 0".into()));
        }
        let gait = GaitSchedule::trot(params.period)?;
        let (t_sw, t_st) = (gait.swing_duration, gait.stance_duration());
        let half = 0.5 * params.step_length;
        // Stance (4-3): from x2 = +half back to x0 = −half (relative to the stride centre).
        let stance_speed = -params.step_length / t_st;
        let x_swing = Sextic::through(-half, 0.0, half, stance_speed, stance_speed, t_sw)?;
        let z_swing = Sextic::through(0.0, params.swing_height, 0.0, 0.0, 0.0, t_sw)?;
        let q0 = same_on_all_legs(0.0, params.nominal_hip, params.nominal_knee);
        let nominal = std::array::from_fn(|i| {
            let p = model.legs[i].foot_position(&argos_kin::leg_joints(&q0, LegId::ALL[i]));
            Vector2::new(p.x, p.z)
        });
        let mut c = ToeTrajectoryController {
            params,
            model,
            gait,
            x_swing,
            z_swing,
            nominal,
            stance_speed,
            last_q: q0,
            ik_faults: 0,
        };
        // Every reference point must be reachable: check the whole cycle once.
        for k in 0..=100 {
            let t = c.params.period * k as f64 / 100.0;
            for leg in 0..NUM_LEGS {
                let (p, _) = c.foot_reference(leg, t);
                c.model.legs[leg].inverse_kinematics(&p).map_err(|e| {
                    CtrlError::Parameter(format!("foot trajectory leaves the workspace: {e}"))
                })?;
            }
        }
        c.last_q = c.joint_reference(0.0).0;
        Ok(c)
    }

    /// The parameters.
    pub fn params(&self) -> &ToeTrajectoryParams {
        &self.params
    }

    /// The gait schedule.
    pub fn gait(&self) -> &GaitSchedule {
        &self.gait
    }

    /// Times an IK target could not be reached and the last good angles were kept.
    pub fn ik_faults(&self) -> u64 {
        self.ik_faults
    }

    /// Desired foot centre and velocity of `leg` in its hip frame at time `t`.
    pub fn foot_reference(&self, leg: usize, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let c = self.nominal[leg];
        let y = self.model.legs[leg].side() * self.model.legs[leg].l3();
        let half = 0.5 * self.params.step_length;
        match self.gait.phase(leg, t) {
            LegPhase::Swing { elapsed, .. } => (
                Vector3::new(
                    c.x + self.x_swing.position(elapsed),
                    y,
                    c.y + self.z_swing.position(elapsed),
                ),
                Vector3::new(
                    self.x_swing.velocity(elapsed),
                    0.0,
                    self.z_swing.velocity(elapsed),
                ),
            ),
            LegPhase::Stance { elapsed, .. } => (
                Vector3::new(c.x + half + self.stance_speed * elapsed, y, c.y),
                Vector3::new(self.stance_speed, 0.0, 0.0),
            ),
        }
    }

    /// Desired joint angles and speeds at `t` (IK and the 2-D Jacobian (4-7)); a leg whose
    /// target is unreachable keeps its last angles (counted in `ik_faults`).
    pub fn joint_reference(&mut self, t: f64) -> ([f64; NUM_JOINTS], [f64; NUM_JOINTS]) {
        let mut q = self.last_q;
        let mut qd = [0.0; NUM_JOINTS];
        for leg in 0..NUM_LEGS {
            let (p, v) = self.foot_reference(leg, t);
            let model = &self.model.legs[leg];
            match model.inverse_kinematics(&p) {
                Ok(ql) => {
                    let j = model.jacobian(&ql);
                    // (4-8): rows x and z (thesis x, y), columns hip and knee; abad speed 0.
                    let j2 = Matrix2::new(j[(0, 1)], j[(0, 2)], j[(2, 1)], j[(2, 2)]);
                    let rates = j2
                        .try_inverse()
                        .map(|ji| ji * Vector2::new(v.x, v.z))
                        .unwrap_or_else(Vector2::zeros);
                    q[3 * leg..3 * leg + 3].copy_from_slice(ql.as_slice());
                    qd[3 * leg + 1] = rates.x;
                    qd[3 * leg + 2] = rates.y;
                }
                Err(_) => self.ik_faults += 1,
            }
        }
        self.last_q = q;
        (q, qd)
    }

    /// The joint angles at t = 0 (a robot started in them has its feet where the trot begins).
    pub fn initial_joint_angles(&self) -> [f64; NUM_JOINTS] {
        let mut c = self.clone();
        c.joint_reference(0.0).0
    }
}

impl Controller for ToeTrajectoryController {
    fn name(&self) -> &str {
        "toe_trajectory"
    }

    fn faults(&self) -> crate::FaultCounts {
        crate::FaultCounts {
            ik: self.ik_faults,
            ..Default::default()
        }
    }

    fn update(&mut self, t: f64, obs: &Observation) -> Result<JointCommand, CtrlError> {
        if !t.is_finite() {
            return Err(CtrlError::Observation("time is not finite".into()));
        }
        obs.validate()
            .map_err(|e| CtrlError::Observation(e.to_string()))?;
        let (q, qd) = self.joint_reference(t);
        Ok(JointCommand {
            joints: std::array::from_fn(|j| JointTarget {
                q_des: q[j],
                qd_des: qd[j],
                kp: self.params.kp[j % 3],
                kd: self.params.kd[j % 3],
                tau_ff: 0.0,
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_are_continuous_and_reach_the_footholds() {
        let c = ToeTrajectoryController::new(
            RobotModel::argos().unwrap(),
            ToeTrajectoryParams::default(),
        )
        .unwrap();
        let dt = 1e-3;
        for leg in 0..NUM_LEGS {
            let mut prev = c.foot_reference(leg, 0.0);
            for k in 1..1500 {
                let cur = c.foot_reference(leg, k as f64 * dt);
                // Position continuous; the velocity matches the position's change.
                assert!((cur.0 - prev.0).norm() < 2e-3, "jump at step {k}");
                let fd = (cur.0 - prev.0) / dt;
                assert!(
                    (fd - 0.5 * (cur.1 + prev.1)).norm() < 0.05,
                    "velocity mismatch at {k}: {fd:?} vs {:?}",
                    cur.1
                );
                prev = cur;
            }
        }
        // Swing apex 0.07 m above the stance height, stride 0.2 m.
        let (p_apex, _) = c.foot_reference(0, 0.75 / 4.0);
        let (p_st, _) = c.foot_reference(0, 0.5);
        assert!((p_apex.z - p_st.z - 0.07).abs() < 1e-12);
        let (a, _) = c.foot_reference(0, 0.0);
        let (b, _) = c.foot_reference(0, 0.375 - 1e-9);
        assert!((b.x - a.x - 0.2).abs() < 1e-6);
    }

    #[test]
    fn joint_speeds_map_to_the_foot_velocity() {
        let mut c = ToeTrajectoryController::new(
            RobotModel::argos().unwrap(),
            ToeTrajectoryParams::default(),
        )
        .unwrap();
        let model = RobotModel::argos().unwrap();
        for k in 0..50 {
            let t = 0.013 * k as f64;
            let (q, qd) = c.joint_reference(t);
            for leg in 0..NUM_LEGS {
                let ql = Vector3::new(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]);
                let qdl = Vector3::new(qd[3 * leg], qd[3 * leg + 1], qd[3 * leg + 2]);
                let v = model.legs[leg].jacobian(&ql) * qdl;
                let (p, v_ref) = c.foot_reference(leg, t);
                assert!((model.legs[leg].foot_position(&ql) - p).norm() < 1e-9);
                assert!((v - v_ref).norm() < 1e-9, "{v:?} vs {v_ref:?}");
            }
        }
    }

    #[test]
    fn unreachable_parameters_are_rejected() {
        let p = ToeTrajectoryParams {
            step_length: 3.0,
            ..Default::default()
        };
        assert!(matches!(
            ToeTrajectoryController::new(RobotModel::argos().unwrap(), p),
            Err(CtrlError::Parameter(_))
        ));
        let p = ToeTrajectoryParams {
            period: f64::NAN,
            ..Default::default()
        };
        assert!(ToeTrajectoryController::new(RobotModel::argos().unwrap(), p).is_err());
        let go1 = RobotModel::named("go1").unwrap();
        let e = ToeTrajectoryController::new(go1, ToeTrajectoryParams::default()).unwrap_err();
        assert!(matches!(e, CtrlError::UnsupportedRobot { .. }), "{e}");
    }
}
