//! The stance forces of an [`crate::MpcController`]: framework 2's leg layer asks the convex
//! MPC ([`ConvexMpc`]) instead of the virtual model and the force QP.
//!
//! Every `update_period` the MPC is given the state now, the reference over its horizon (the
//! commanded velocities and yaw rate from the CoM now, the pose finder's height and attitude),
//! the gait schedule's stance feet at each step and their contact points: where a standing
//! foot is, the foothold of a swinging one, one stride ahead for a foot that lifts off and
//! lands again inside the horizon. Between solves the torque loop applies the plan's forces
//! of the current step (the "MRT" of OCS2). A failed solve keeps the previous plan while it
//! lasts, then the force QP takes over; both are counted as QP failures.

use argos_kin::{NUM_LEGS, SrbdState};
use nalgebra::{Vector2, Vector3};
use std::time::Instant;

use super::{Desired, ForceDistributionController, GaitNow, Trunk, wrap};
use crate::gait::LegPhase;
use crate::mpc::{ConvexMpc, MpcInput, Prediction};
use crate::telemetry::QpTick;

/// The MPC, its inputs' buffers and when its plan started.
pub(super) struct MpcForces {
    mpc: ConvexMpc,
    /// Controller time of the last successful solve \[s\].
    plan_t0: Option<f64>,
    /// The commanded CoM position in the ground plane, integrated from the commanded velocity
    /// and held within `max_position_error` of the CoM (Cheetah-Software's) \[m\].
    xy_des: Option<Vector2<f64>>,
    reference: Vec<SrbdState>,
    stance: Vec<[bool; NUM_LEGS]>,
    feet: Vec<[Vector3<f64>; NUM_LEGS]>,
    /// The last plan (storage made once), valid once a solve succeeded.
    prediction: Prediction,
    planned: bool,
}

impl MpcForces {
    pub(super) fn new(mpc: ConvexMpc) -> MpcForces {
        let n = mpc.params().horizon;
        MpcForces {
            plan_t0: None,
            xy_des: None,
            reference: vec![SrbdState::zeros(); n],
            stance: vec![[false; NUM_LEGS]; n],
            feet: vec![[Vector3::zeros(); NUM_LEGS]; n],
            prediction: Prediction {
                t: 0.0,
                dt: mpc.params().dt,
                states: vec![SrbdState::zeros(); n + 1],
                forces: vec![[Vector3::zeros(); NUM_LEGS]; n],
            },
            planned: false,
            mpc,
        }
    }

    /// The last plan, once there is one.
    pub(super) fn prediction(&self) -> Option<&Prediction> {
        self.planned.then_some(&self.prediction)
    }

    /// Copies the MPC's solution into the prediction, planned at time `t`.
    fn keep_plan(&mut self, t: f64) {
        self.prediction.t = t;
        for (k, x) in self.prediction.states.iter_mut().enumerate() {
            *x = self.mpc.predicted(k);
        }
        for (k, f) in self.prediction.forces.iter_mut().enumerate() {
            *f = self.mpc.forces(k);
        }
        self.planned = true;
    }

    pub(super) fn reset(&mut self) {
        self.plan_t0 = None;
        self.planned = false;
        self.xy_des = None;
        self.mpc.forget();
    }

    /// The MPC (its last plan).
    pub(super) fn mpc(&self) -> &ConvexMpc {
        &self.mpc
    }
}

impl ForceDistributionController {
    /// The stance forces of this tick from the MPC: the net wrench about the CoM, the forces,
    /// the solve (if one ran this tick).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn mpc_forces(
        &mut self,
        obs: &argos_kin::Observation,
        trunk: &Trunk,
        feet_w: &[Vector3<f64>; NUM_LEGS],
        gait: &GaitNow,
        desired: &Desired,
        stance: [bool; NUM_LEGS],
        dt: f64,
    ) -> ([f64; 6], [Vector3<f64>; NUM_LEGS], Option<QpTick>) {
        let mut m = self.mpc.take().expect("called with an MPC");
        let (horizon, step) = (m.mpc.params().horizon, m.mpc.params().dt);
        let t_rel = gait.t_rel;
        let max_err = m.mpc.params().max_position_error;
        let xy = m.xy_des.map_or(trunk.com.xy(), |p| p + desired.v.xy() * dt);
        let err = xy - trunk.com.xy();
        m.xy_des = Some(trunk.com.xy() + err.map(|e| e.clamp(-max_err, max_err)));
        let due = m
            .plan_t0
            .is_none_or(|t0| t_rel - t0 >= m.mpc.params().update_period - 1e-9);
        let mut tick = None;
        if due {
            self.mpc_input(&mut m, obs, trunk, feet_w, gait, desired, stance);
            let input = MpcInput {
                x0: srbd_state(trunk, obs),
                reference: &m.reference,
                stance: &m.stance,
                feet: &m.feet,
            };
            let start = Instant::now();
            let sol = m.mpc.solve(&input);
            let solved = matches!(&sol, Ok(s) if s.status == argos_to::ocp_qp::QpStatus::Solved);
            tick = Some(QpTick {
                solved,
                iterations: sol.as_ref().map_or(0, |s| s.iterations as u32),
                solve_time: start.elapsed().as_secs_f64(),
            });
            self.qp_solves += 1;
            if solved {
                m.plan_t0 = Some(t_rel);
                m.keep_plan(self.last_t);
            } else {
                self.qp_failures += 1;
                m.mpc.forget();
            }
        }
        let plan_step = m
            .plan_t0
            .map(|t0| ((t_rel - t0) / step + 1e-9).floor() as usize)
            .filter(|k| *k < horizon);
        let forces = match plan_step {
            Some(k) => {
                let f = m.mpc.forces(k);
                std::array::from_fn(|i| if stance[i] { f[i] } else { Vector3::zeros() })
            }
            None => {
                // No plan: the virtual model and the force QP.
                let wrench = self.wrench(desired, trunk, t_rel, dt);
                self.distribute(stance, feet_w, &trunk.com, &wrench).0
            }
        };
        self.mpc = Some(m);
        (
            net_wrench(feet_w, &trunk.com, &forces, &self.model),
            forces,
            tick,
        )
    }

    /// The MPC's reference, stance table and contact points over its horizon.
    #[allow(clippy::too_many_arguments)]
    fn mpc_input(
        &self,
        m: &mut MpcForces,
        obs: &argos_kin::Observation,
        trunk: &Trunk,
        feet_w: &[Vector3<f64>; NUM_LEGS],
        gait: &GaitNow,
        desired: &Desired,
        stance: [bool; NUM_LEGS],
    ) {
        let (horizon, step) = (m.mpc.params().horizon, m.mpc.params().dt);
        let yaw_rate = self.command.yaw_rate;
        let yaw0 = trunk.euler.z + wrap(desired.euler.z - trunk.euler.z);
        let xy0 = m.xy_des.unwrap_or(trunk.com.xy());
        for k in 0..horizon {
            let t = (k + 1) as f64 * step;
            let x = &mut m.reference[k];
            x.fixed_rows_mut::<3>(0).copy_from(&Vector3::new(
                xy0.x + desired.v.x * t,
                xy0.y + desired.v.y * t,
                desired.com.z,
            ));
            x.fixed_rows_mut::<3>(3).copy_from(&desired.v);
            x.fixed_rows_mut::<3>(6).copy_from(&Vector3::new(
                desired.euler.x,
                desired.euler.y,
                yaw0 + yaw_rate * t,
            ));
            x.fixed_rows_mut::<3>(9)
                .copy_from(&Vector3::new(0.0, 0.0, yaw_rate));
        }
        for i in 0..NUM_LEGS {
            let radius = Vector3::new(0.0, 0.0, self.model.legs[i].foot_radius);
            let now = feet_w[i] - radius;
            // Where a swinging foot lands: its foothold (world contact point).
            let landing = if gait.phases[i].is_swing() {
                let hip_w = obs.base_position + trunk.rot * self.model.legs[i].hip_position;
                self.swing_foot(i, &gait.phases[i], &hip_w, trunk, desired)
                    .map(|f| hip_w + trunk.r_yaw * f.target - radius)
                    .unwrap_or(now)
            } else {
                now + desired.v * self.gait.period
            };
            let mut swung = !stance[i];
            for k in 0..horizon {
                let on = if k == 0 {
                    stance[i]
                } else {
                    let ph = self.leg_phase(i, gait.t_rel + k as f64 * step);
                    swung |= matches!(ph, LegPhase::Swing { .. });
                    !ph.is_swing()
                };
                m.stance[k][i] = on;
                m.feet[k][i] = if swung { landing } else { now };
            }
        }
    }
}

/// The MPC's state x_0 from the trunk: CoM position and velocity, Euler angles, ω (world).
fn srbd_state(trunk: &Trunk, obs: &argos_kin::Observation) -> SrbdState {
    let v_com = trunk.v + trunk.w.cross(&(trunk.com - obs.base_position));
    let mut x = SrbdState::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&trunk.com);
    x.fixed_rows_mut::<3>(3).copy_from(&v_com);
    x.fixed_rows_mut::<3>(6).copy_from(&trunk.euler);
    x.fixed_rows_mut::<3>(9).copy_from(&trunk.w);
    x
}

/// Σ f and Σ (p − c) × f of the forces at the feet's contact points about the CoM `com`.
fn net_wrench(
    feet_w: &[Vector3<f64>; NUM_LEGS],
    com: &Vector3<f64>,
    forces: &[Vector3<f64>; NUM_LEGS],
    model: &argos_kin::RobotModel,
) -> [f64; 6] {
    let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
    for i in 0..NUM_LEGS {
        let p = feet_w[i] - Vector3::new(0.0, 0.0, model.legs[i].foot_radius);
        f += forces[i];
        t += (p - com).cross(&forces[i]);
    }
    [f.x, f.y, f.z, t.x, t.y, t.z]
}
