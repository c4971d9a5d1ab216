//! A regression trace of the walking controllers: framework 2 and the plan tracker run open
//! loop on a fixed, synthetic sequence of observations (a trunk moving, rolling, pitching and
//! turning; joints swaying; foot forces that come and go, so that legs land early, lose contact
//! and recover), and every joint command and telemetry value they produce is hashed bit for bit.
//!
//! The hashes were recorded before `update` of both controllers was split into named steps;
//! the split had to reproduce them exactly. They change whenever a controller's arithmetic
//! changes: a deliberate change of behaviour records new ones (run with `--nocapture` to see
//! them), an unintended one is caught here.

// Numeric loops index several arrays at once (as in the crate).
#![allow(clippy::needless_range_loop)]

use argos_ctrl::{
    Controller, ForceDistributionController, ForceDistributionParams, PlanTracker,
    PlanTrackerParams, Telemetry, WalkCommand,
};
use argos_kin::{JointCommand, NUM_LEGS, Observation, RobotModel};
use argos_to::trot::TrotSetup;
use nalgebra::{UnitQuaternion, Vector3};

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f(&mut self, v: f64) {
        self.word(v.to_bits());
    }
    fn v3(&mut self, v: &Vector3<f64>) {
        v.iter().for_each(|x| self.f(*x));
    }
    fn command(&mut self, c: &JointCommand) {
        for j in &c.joints {
            for v in [j.q_des, j.qd_des, j.kp, j.kd, j.tau_ff] {
                self.f(v);
            }
        }
    }
    /// Everything but the QP's wall-clock solve time.
    fn telemetry(&mut self, t: &Telemetry) {
        self.f(t.t);
        t.stride_phase.iter().for_each(|x| self.f(*x));
        t.leg_mode.iter().for_each(|m| self.word(*m as u64));
        for v in [
            &t.desired_com,
            &t.com,
            &t.desired_euler,
            &t.desired_velocity,
        ] {
            self.v3(v);
        }
        t.wrench.iter().for_each(|x| self.f(*x));
        for vs in [
            &t.qp_forces,
            &t.measured_forces,
            &t.footholds,
            &t.desired_feet,
        ] {
            vs.iter().for_each(|v| self.v3(v));
        }
        match t.qp {
            Some(q) => {
                self.word(u64::from(q.solved));
                self.word(u64::from(q.iterations));
            }
            None => self.word(u64::MAX),
        }
        self.f(t.support_margin.unwrap_or(f64::NAN));
    }
}

/// A small deterministic generator for the force dropouts.
fn mix(a: u64, b: u64) -> u64 {
    let mut x = a.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ b.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 31;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 29)
}

/// The observation at tick `k` (1 ms apart): around `q0` and `base`, moving forward at 0.4 m/s.
fn observation(k: u64, q0: &[f64; 12], base: &Vector3<f64>) -> Observation {
    let t = k as f64 * 1e-3;
    let mut obs = Observation::at_rest();
    obs.t = t;
    for j in 0..12 {
        let a = 0.08 * (j % 3 + 1) as f64 / 3.0;
        obs.q[j] = q0[j] + a * (2.0 * t + j as f64).sin();
        obs.qd[j] = 2.0 * a * (2.0 * t + j as f64).cos();
    }
    obs.base_position =
        base + Vector3::new(0.4 * t, 0.02 * (1.3 * t).sin(), 0.01 * (9.0 * t).sin());
    let (roll, pitch, yaw) = (0.03 * (2.0 * t).sin(), 0.02 * (3.0 * t).sin(), 0.15 * t);
    obs.base_orientation = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
    obs.base_linear_velocity = Vector3::new(0.4, 0.026 * (1.3 * t).cos(), 0.09 * (9.0 * t).cos());
    obs.base_angular_velocity = Vector3::new(0.06 * (2.0 * t).cos(), 0.06 * (3.0 * t).cos(), 0.15);
    for i in 0..NUM_LEGS {
        // Blocks of 20 ms; a quarter of them without force.
        let on = !mix(k / 20, i as u64).is_multiple_of(4);
        let fz = if on {
            130.0 + 40.0 * (5.0 * t + i as f64).sin()
        } else {
            0.0
        };
        obs.foot_forces[i] = Vector3::new(0.1 * fz, -0.05 * fz, fz);
        obs.contact[i] = on;
    }
    obs
}

/// Runs `ctrl` for `ticks` ticks; the hash of all commands, telemetry, errors and faults.
fn trace(ctrl: &mut dyn Controller, ticks: u64, q0: &[f64; 12], base: &Vector3<f64>) -> u64 {
    let mut h = Fnv::new();
    ctrl.reset(&observation(0, q0, base)).unwrap();
    for k in 0..ticks {
        let obs = observation(k, q0, base);
        match ctrl.update(obs.t, &obs) {
            Ok(cmd) => h.command(&cmd),
            Err(e) => e.to_string().bytes().for_each(|b| h.word(u64::from(b))),
        }
        h.telemetry(ctrl.telemetry().expect("both controllers report"));
    }
    let f = ctrl.faults();
    for v in [f.ik, f.contact_recoveries, f.qp_failures] {
        h.word(v);
    }
    println!("{}: faults {f:?}, hash {:#018x}", ctrl.name(), h.0);
    h.0
}

#[test]
fn framework_2_commands_are_unchanged() {
    let model = RobotModel::argos().unwrap();
    let command = WalkCommand {
        vx: 0.4,
        vy: 0.1,
        yaw_rate: 0.15,
    };
    let mut hashes = Vec::new();
    for params in [
        ForceDistributionParams::default(),
        ForceDistributionParams::thesis(),
    ] {
        let mut c = ForceDistributionController::new(model.clone(), params, command).unwrap();
        let q0 = c.initial_joint_angles();
        hashes.push(trace(&mut c, 3000, &q0, &Vector3::new(0.0, 0.0, 0.9)));
    }
    assert_eq!(hashes, FRAMEWORK_2);
}

#[test]
fn plan_tracker_commands_are_unchanged() {
    let model = RobotModel::argos().unwrap();
    // The trot problem's starting point as the plan (no solve: the solver's own changes stay
    // out of this trace).
    let problem = TrotSetup::for_robot(&model, 0.4).problem().unwrap();
    let n = argos_to::elements::Elements::num_variables(&problem);
    let (mut lo, mut hi, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    argos_to::elements::Elements::variables(&problem, &mut lo, &mut hi, &mut z);
    let plan = problem.plan(&z);
    let ticks = ((plan.duration() + 1.0) * 1e3) as u64;
    let x0 = plan.states[0];
    let mut c = PlanTracker::new(model, plan, PlanTrackerParams::default()).unwrap();
    let q0 = c.initial_joint_angles();
    let h = trace(
        &mut c,
        ticks,
        &q0,
        &Vector3::new(x0[0], x0[1], x0[2] + 0.05),
    );
    assert_eq!(h, PLAN_TRACKER);
}

/// Recorded with the controllers before their split into named steps; recorded again when the
/// Argos model began to be read by the general URDF loader (argos-kin's `urdf` and `leg`: any
/// quadruped's chain), whose forward kinematics, Jacobians and IK round differently in the last
/// bits from the thesis formulas (2-6)–(2-18) it replaced (they agree to 1e-12,
/// argos_kin::thesis); the fault counts (86 and 73 contact recoveries, 0 for the tracker) are
/// those of the earlier hashes' runs.
const FRAMEWORK_2: [u64; 2] = [0xb3ea_5896_5421_bcc1, 0x8308_c9f6_5611_65d4];
const PLAN_TRACKER: u64 = 0x87f0_cc96_d547_9dc9;
