//! Closed loop: a simulator, a controller and an observer stepped together ([`run`]), and the
//! same loop recorded to MCAP ([`run_recorded`]).

use std::io::{Seek, Write};
use std::time::Instant;

use argos_ctrl::Controller;
use argos_kin::{JointCommand, NUM_JOINTS, NUM_LEGS, Observation};
use argos_sim::Sim;
use nalgebra::Vector3;
use serde::Serialize;

use crate::Error;
use crate::record::Recorder;

/// After this many consecutive controller errors the run stops.
pub const MAX_CONSECUTIVE_CONTROLLER_FAULTS: usize = 50;

/// Why a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", content = "message", rename_all = "snake_case")]
pub enum StopReason {
    /// The requested duration was simulated.
    Completed,
    /// The controller failed too many times in a row.
    ControllerFailed(String),
    /// The simulator rejected a command or diverged.
    SimulatorFailed(String),
    /// The observer asked to stop (e.g. Ctrl-C, a fall detector).
    Stopped(String),
}

/// What a run did, for the CLI's summary and for tests.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Controller name.
    pub controller: String,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Control periods stepped.
    pub steps: u64,
    /// Why it ended.
    pub stop: StopReason,
    /// Controller errors survived by repeating the last good command.
    pub controller_faults: u64,
    /// Trunk-origin position at the end \[m\].
    pub final_base_position: [f64; 3],
    /// Trunk Euler angles (roll, pitch, yaw) at the end \[rad\].
    pub final_base_euler: [f64; 3],
    /// Largest horizontal slip of any foot while it was in contact, since its touch-down \[m\].
    pub max_foot_slip: f64,
    /// Horizontal trunk displacement from start to end \[m\].
    pub base_drift: f64,
    /// Joint torques at the end, index 3 × leg + joint \[N m\].
    pub final_torques: [f64; NUM_JOINTS],
    /// Normal foot forces at the end \[N\].
    pub final_foot_forces: [f64; NUM_LEGS],
    /// Mean trunk velocity, world frame \[m/s\].
    pub mean_base_velocity: [f64; 3],
    /// Mean trunk velocity over the last three quarters of the run (the steady state of a
    /// gait that starts from standing), world frame \[m/s\].
    pub steady_mean_base_velocity: [f64; 3],
    /// Largest |roll| and |pitch| over the last three quarters of the run \[rad\].
    pub steady_max_roll_pitch: [f64; 2],
    /// Lowest trunk height over the run \[m\] (a fall shows here).
    pub min_base_height: f64,
    /// Mean yaw rate over the last three quarters of the run \[rad/s\].
    pub steady_mean_yaw_rate: f64,
    /// The robot fell: the trunk sank below half its starting height above the ground or
    /// tilted beyond 45° at some point.
    pub fell: bool,
    /// Force-distribution QP statistics, for controllers that solve one.
    pub qp: Option<QpStats>,
    /// Wall-clock time \[s\].
    pub wall_time: f64,
    /// Simulated time per wall-clock time.
    pub real_time_factor: f64,
}

/// What the force-distribution QP did over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QpStats {
    /// Solves.
    pub solves: u64,
    /// Solves that did not report solved (the controller used fallback forces).
    pub failures: u64,
    /// Median solve time \[µs\].
    pub median_us: f64,
    /// 99th-percentile solve time \[µs\].
    pub p99_us: f64,
    /// Largest interior-point iteration count.
    pub max_iterations: u32,
}

impl QpStats {
    fn from_ticks(times: &mut [f64], failures: u64, max_iterations: u32) -> Option<QpStats> {
        if times.is_empty() {
            return None;
        }
        times.sort_by(f64::total_cmp);
        let pick = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize] * 1e6;
        Some(QpStats {
            solves: times.len() as u64,
            failures,
            median_us: pick(0.5),
            p99_us: pick(0.99),
            max_iterations,
        })
    }
}

/// Whether the observer wants the run to go on.
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop now, with a reason.
    Stop(String),
}

/// Runs `controller` on `sim` for `duration` seconds. `observer` sees every observation (the
/// simulator's, its base state the truth: a controller behind an estimator sees its own),
/// command and the controller after its tick (its telemetry and estimate: recording, progress,
/// fall detection) and may stop the run. A controller error is
/// survived by repeating the last good command (or the zero command at the start), up to
/// [`MAX_CONSECUTIVE_CONTROLLER_FAULTS`] in a row; a simulator error ends the run. The summary
/// always describes what happened up to the end.
pub fn run(
    sim: &mut Sim,
    controller: &mut dyn Controller,
    duration: f64,
    mut observer: impl FnMut(&Sim, &Observation, &JointCommand, &dyn Controller) -> Flow,
) -> RunSummary {
    let start = Instant::now();
    let mut obs = sim.observe();
    let p0 = obs.base_position;
    let t0 = obs.t;
    let steps_wanted = (duration / sim.config().control_period).round().max(0.0) as u64;
    let mut last_cmd = JointCommand::zero();
    let mut faults = 0u64;
    let mut consecutive = 0usize;
    let mut touchdown: [Option<Vector3<f64>>; NUM_LEGS] = [None; NUM_LEGS];
    let mut max_slip: f64 = 0.0;
    let mut steps = 0u64;
    let mut stop = StopReason::Completed;
    let steady_from = t0 + 0.25 * duration;
    let mut steady_start: Option<(f64, Vector3<f64>)> = None;
    let mut max_rp = [0.0f64; 2];
    let mut min_z = obs.base_position.z;
    let ground0 = sim.config().terrain.height(p0.x, p0.y);
    let mut fell = false;
    let mut yaw_prev = obs.base_euler().z;
    let mut yaw_unwrapped = 0.0;
    let mut steady_yaw0: Option<(f64, f64)> = None;
    let mut qp_times: Vec<f64> = Vec::new();
    let (mut qp_failures, mut qp_max_iter) = (0u64, 0u32);
    if let Err(e) = controller.reset(&obs) {
        stop = StopReason::ControllerFailed(e.to_string());
    } else {
        while steps < steps_wanted {
            let cmd = match controller.update(obs.t, &obs) {
                Ok(c) => {
                    consecutive = 0;
                    c
                }
                Err(e) => {
                    faults += 1;
                    consecutive += 1;
                    if consecutive >= MAX_CONSECUTIVE_CONTROLLER_FAULTS {
                        stop = StopReason::ControllerFailed(format!(
                            "{consecutive} errors in a row, last: {e}"
                        ));
                        break;
                    }
                    last_cmd
                }
            };
            match sim.step(&cmd) {
                Ok(o) => obs = o,
                Err(e) => {
                    stop = StopReason::SimulatorFailed(e.to_string());
                    break;
                }
            }
            last_cmd = cmd;
            steps += 1;
            min_z = min_z.min(obs.base_position.z);
            let e = obs.base_euler();
            let ground = sim
                .config()
                .terrain
                .height(obs.base_position.x, obs.base_position.y);
            if obs.base_position.z - ground < 0.5 * (p0.z - ground0)
                || e.x.abs() > std::f64::consts::FRAC_PI_4
                || e.y.abs() > std::f64::consts::FRAC_PI_4
            {
                fell = true;
            }
            let d = (e.z - yaw_prev + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            yaw_unwrapped += d;
            yaw_prev = e.z;
            if obs.t >= steady_from {
                steady_start.get_or_insert((obs.t, obs.base_position));
                steady_yaw0.get_or_insert((obs.t, yaw_unwrapped));
                max_rp = [max_rp[0].max(e.x.abs()), max_rp[1].max(e.y.abs())];
            }
            if let Some(qp) = controller.telemetry().and_then(|t| t.qp) {
                qp_times.push(qp.solve_time);
                qp_failures += u64::from(!qp.solved);
                qp_max_iter = qp_max_iter.max(qp.iterations);
            }
            let feet = sim.foot_positions();
            for i in 0..NUM_LEGS {
                if obs.contact[i] {
                    let td = *touchdown[i].get_or_insert(feet[i]);
                    max_slip = max_slip.max((feet[i] - td).xy().norm());
                } else {
                    touchdown[i] = None;
                }
            }
            if let Flow::Stop(why) = observer(sim, &obs, &cmd, &*controller) {
                stop = StopReason::Stopped(why);
                break;
            }
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let simulated = obs.t - t0;
    let e = obs.base_euler();
    let v = if simulated > 0.0 {
        (obs.base_position - p0) / simulated
    } else {
        Vector3::zeros()
    };
    RunSummary {
        controller: controller.name().to_string(),
        simulated_time: simulated,
        steps,
        stop,
        controller_faults: faults,
        final_base_position: obs.base_position.into(),
        final_base_euler: e.into(),
        max_foot_slip: max_slip,
        base_drift: (obs.base_position - p0).xy().norm(),
        final_torques: obs.tau,
        final_foot_forces: std::array::from_fn(|i| obs.foot_forces[i].z),
        mean_base_velocity: v.into(),
        steady_mean_base_velocity: match steady_start {
            Some((ts, ps)) if obs.t > ts => ((obs.base_position - ps) / (obs.t - ts)).into(),
            _ => [0.0; 3],
        },
        steady_max_roll_pitch: max_rp,
        min_base_height: min_z,
        steady_mean_yaw_rate: match steady_yaw0 {
            Some((ts, y0)) if obs.t > ts => (yaw_unwrapped - y0) / (obs.t - ts),
            _ => 0.0,
        },
        fell,
        qp: QpStats::from_ticks(&mut qp_times, qp_failures, qp_max_iter),
        wall_time: wall,
        real_time_factor: if wall > 0.0 {
            simulated / wall
        } else {
            f64::INFINITY
        },
    }
}

/// [`run`] with `recorder`, if given, writing every tick (the state and, where the controller
/// has it, its telemetry, at the recorder's rate) before `observer` sees it. A recording error
/// stops the run; the file is finished with the summary either way and the error returned.
pub fn run_recorded<W: Write + Seek>(
    sim: &mut Sim,
    controller: &mut dyn Controller,
    duration: f64,
    mut recorder: Option<Recorder<W>>,
    mut observer: impl FnMut(&Sim, &Observation, &JointCommand, &dyn Controller) -> Flow,
) -> Result<RunSummary, Error> {
    let mut record_error = None;
    let summary = run(sim, controller, duration, |sim, obs, cmd, ctrl| {
        if let Some(r) = recorder.as_mut() {
            let res = r
                .record(sim, obs, cmd)
                .and_then(|_| ctrl.telemetry().map_or(Ok(()), |t| r.record_controller(t)))
                .and_then(|_| ctrl.estimate().map_or(Ok(()), |e| r.record_estimate(e)))
                .and_then(|_| ctrl.prediction().map_or(Ok(()), |p| r.record_prediction(p)));
            if let Err(e) = res {
                record_error = Some(e);
                return Flow::Stop("recording failed".into());
            }
        }
        observer(sim, obs, cmd, ctrl)
    });
    if let Some(r) = recorder {
        r.finish(&summary)?;
    }
    if let Some(e) = record_error {
        return Err(e.into());
    }
    Ok(summary)
}
