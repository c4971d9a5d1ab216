//! `argos optimize`: the trajectory optimisation of the Argos trot (thesis 4.4) and, with
//! `--track`, the plan followed by the simulated robot ([`argos_ctrl::PlanTracker`]).

use std::path::Path;

use argos_ctrl::{
    Controller, EstimatedController, EstimatorParams, FaultCounts, PlanTracker, PlanTrackerParams,
};
use argos_kin::{LegId, Observation, RobotModel, leg_joints};
use argos_sim::{RobotState, Sim, SimConfig};
use argos_to::trot::{Plan, TrotSetup, TrotSolution};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::{Value, json};

use crate::Error;
use crate::progress::{Progress, with_progress};
use crate::record::Recorder;
use crate::scenario::{self, RunSummary};

/// Solves `setup` with argos's interior point (tolerance 1e-8), barrier strategy `barrier` and
/// the start's bound multipliers `bound_mult_init`.
pub fn optimize(
    setup: &TrotSetup,
    verbose: bool,
    barrier: argos_to::Barrier,
    bound_mult_init: argos_to::BoundMultInit,
) -> Result<TrotSolution, Error> {
    let options = argos_to::IpmOptions {
        verbose,
        barrier,
        bound_mult_init,
        ..Default::default()
    };
    Ok(setup.solve(&options)?)
}

/// What `argos optimize --json` prints about a solve.
pub fn solve_summary(setup: &TrotSetup, sol: &TrotSolution) -> Value {
    let max_abs = |i: usize| {
        sol.plan
            .states
            .iter()
            .map(|x| x[i].abs())
            .fold(0.0, f64::max)
    };
    json!({
        "target_vx": setup.vx,
        "steps": setup.schedule.legs[0].iter().filter(|p| !p.contact).count(),
        "h": setup.schedule.h,
        "horizon": sol.plan.duration(),
        "variables": sol.num_variables,
        "constraints": sol.num_constraints,
        "status": sol.status,
        "iterations": sol.iterations,
        "solve_time": sol.solve_time,
        "callback_time": sol.callback_time,
        "linear_solver_time": sol.linear_solver_time,
        "objective": sol.objective,
        "max_constraint_violation": sol.max_violation,
        "violations": sol.violations.iter().map(|(g, v)| (g.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "mean_planned_vx": sol.mean_vx,
        "final_state": sol.plan.state(sol.plan.duration()).to_vec(),
        "final_x_min": setup.final_x_min,
        "phase_durations": sol.plan.phase_durations(),
        "max_abs_roll": max_abs(6),
        "max_abs_pitch": max_abs(7),
        "max_abs_yaw": max_abs(8),
        "rotate_foot_box": setup.rotate_foot_box,
        "force_continuity": setup.force_continuity,
        "terrain": setup.terrain,
    })
}

/// Writes a plan to MCAP: `/plan` (`argos.PlanState`) and `/plan_scene` (planned CoM and path,
/// footholds, force arrows) every 10 ms, and `summary` as metadata.
pub fn write_plan_mcap(plan: &Plan, summary: &Value, path: &Path) -> Result<(), Error> {
    Ok(crate::record::write_plan(plan, summary, path)?)
}

/// A tracked plan.
#[derive(Debug, Clone, Serialize)]
pub struct TrackResult {
    /// The simulated run.
    pub summary: RunSummary,
    /// Planned CoM at the plan's end (in the world, shifted to the robot's start) \[m\].
    pub final_planned: [f64; 3],
    /// Simulated CoM at the plan's end \[m\].
    pub final_actual: [f64; 3],
    /// |planned − simulated| of the CoM at the plan's end, horizontal \[m\].
    pub final_error: f64,
    /// Largest horizontal CoM error over the plan \[m\].
    pub max_error: f64,
    /// |planned final − simulated| of the CoM at the end of the hold after the plan,
    /// horizontal \[m\] (standing still, the robot should not drift from where the plan ended).
    pub hold_error: f64,
    /// Mean simulated forward CoM velocity over the plan \[m/s\].
    pub mean_vx: f64,
    /// Faults the tracker survived.
    pub faults: FaultCounts,
    /// The run beside the plan, every control period of the plan's horizon.
    pub trace: Vec<TrackSample>,
}

/// The simulated robot beside the plan at one control tick.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TrackSample {
    /// Time from the plan's start \[s\].
    pub t: f64,
    /// The plan's state [r, ṙ, θ, ω] at t, r shifted to the robot's start.
    pub planned: [f64; 12],
    /// Simulated CoM \[m\].
    pub com: [f64; 3],
    /// Simulated trunk Euler angles \[rad\].
    pub euler: [f64; 3],
    /// Simulated CoM velocity (trunk-origin velocity) \[m/s\].
    pub velocity: [f64; 3],
    /// Simulated contact points (foot centres minus the radius) \[m\].
    pub feet: [[f64; 3]; 4],
    /// Measured foot forces \[N\].
    pub forces: [[f64; 3]; 4],
    /// Measured joint torques \[N m\].
    pub tau: [f64; 12],
}

/// Runs the simulator with a [`PlanTracker`] following `plan` for its horizon plus `hold`
/// seconds, from the plan's initial velocity (stance feet at rest on the ground). The plan is
/// shifted so that its initial CoM is the robot's; a step of the plan's terrain is put into
/// the simulator's terrain at the shifted place. With `estimator`, the tracker runs on the state
/// estimate ([`EstimatedController`]); the errors are the truth's either way.
#[allow(clippy::too_many_arguments)]
pub fn track(
    model: &RobotModel,
    plan: &Plan,
    terrain: &argos_to::trot::Terrain,
    params: PlanTrackerParams,
    estimator: Option<EstimatorParams>,
    mut sim_config: SimConfig,
    hold: f64,
    urdf: &str,
    out: Option<&Path>,
    record_rate: f64,
    progress: Progress,
) -> Result<TrackResult, Error> {
    let tracker = PlanTracker::new(model.clone(), plan.clone(), params)?;
    let q0 = tracker.initial_joint_angles();
    let mut ctrl: Box<dyn Controller + Send> = match estimator {
        Some(p) => Box::new(EstimatedController::new(model, p, Box::new(tracker))?),
        None => Box::new(tracker),
    };
    let ground = sim_config.terrain.height(0.0, 0.0);
    let mut state = RobotState::standing(model, q0, ground, 0.0);
    let x0 = &plan.states[0];
    // Where the tracker will put the plan: shifted so that its initial CoM is the robot's.
    let com0 = state.base_position + state.base_orientation * model.com_body(&q0);
    let offset = Vector3::new(com0.x - x0[0], com0.y - x0[1], 0.0);
    if let argos_to::trot::Terrain::Step { x, height, .. } = *terrain {
        sim_config.terrain = argos_sim::Terrain::Steps {
            heading: 0.0,
            edges: vec![x + offset.x],
            heights: vec![0.0, height],
        };
    }
    let mut sim = Sim::new(model.clone(), sim_config)?;
    // Moving at the plan's initial velocity with the feet at rest: q̇ = −J⁻¹ v per leg.
    let v0 = Vector3::new(x0[3], x0[4], x0[5]);
    state.base_linear_velocity = v0;
    for (i, lm) in model.legs.iter().enumerate() {
        let q = leg_joints(&q0, LegId::ALL[i]);
        if let Some(ji) = lm.jacobian(&q).try_inverse() {
            let qd = ji * (-(state.base_orientation.inverse_transform_vector(&v0)));
            state.qd[3 * i..3 * i + 3].copy_from_slice(qd.as_slice());
        }
    }
    sim.reset(&state)?;
    let recorder = match out {
        Some(path) => {
            let mut r = Recorder::create(path, &sim, urdf, ctrl.name(), record_rate)?;
            r.set_plan(plan.clone(), offset);
            Some(r)
        }
        None => None,
    };
    let t_end = plan.duration();
    let mut trace = Vec::new();
    let mut final_actual = None;
    let mut vx_sum = (0.0, 0usize);
    let mut max_error: f64 = 0.0;
    let mut t_start = None;
    let mut last = None;
    // The true CoM at the controller's tick: of the observation before the step.
    let com_of = |o: &Observation| {
        o.base_position + *o.base_orientation.to_rotation_matrix().matrix() * model.com_body(&o.q)
    };
    let mut tick_com = com_of(&sim.observe());
    let summary = scenario::run_recorded(
        &mut sim,
        ctrl.as_mut(),
        t_end + hold,
        recorder,
        |sim, obs, _, ctrl| {
            let c = std::mem::replace(&mut tick_com, com_of(obs));
            if let Some(tel) = ctrl.telemetry() {
                // The controller's tick time, from the plan's start.
                let t_plan = tel.t - *t_start.get_or_insert(tel.t);
                let mut planned = plan.state(t_plan.min(t_end));
                planned[0] += offset.x;
                planned[1] += offset.y;
                let p = Vector3::new(planned[0], planned[1], planned[2]);
                last = Some((p, c));
                if t_plan <= t_end {
                    max_error = max_error.max((p - c).xy().norm());
                    vx_sum = (vx_sum.0 + obs.base_linear_velocity.x, vx_sum.1 + 1);
                    let e = obs.base_euler();
                    let v = obs.base_linear_velocity;
                    let feet = sim.foot_positions();
                    trace.push(TrackSample {
                        t: t_plan,
                        planned,
                        com: [c.x, c.y, c.z],
                        euler: [e.x, e.y, e.z],
                        velocity: [v.x, v.y, v.z],
                        feet: std::array::from_fn(|i| {
                            let r = model.legs[i].foot_radius;
                            [feet[i].x, feet[i].y, feet[i].z - r]
                        }),
                        forces: std::array::from_fn(|i| {
                            let f = obs.foot_forces[i];
                            [f.x, f.y, f.z]
                        }),
                        tau: obs.tau,
                    });
                }
                if t_plan >= t_end && final_actual.is_none() {
                    final_actual = Some((p, c));
                }
            }
            progress(obs.t)
        },
    )?;
    let (p, c) = final_actual.unwrap_or_else(|| {
        trace
            .last()
            .map_or((Vector3::zeros(), Vector3::zeros()), |s| {
                (
                    Vector3::new(s.planned[0], s.planned[1], s.planned[2]),
                    Vector3::from(s.com),
                )
            })
    });
    Ok(TrackResult {
        final_planned: [p.x, p.y, p.z],
        final_actual: [c.x, c.y, c.z],
        final_error: (p - c).xy().norm(),
        max_error,
        hold_error: last.map_or(f64::NAN, |(p, c): (Vector3<f64>, Vector3<f64>)| {
            (p - c).xy().norm()
        }),
        mean_vx: if vx_sum.1 > 0 {
            vx_sum.0 / vx_sum.1 as f64
        } else {
            0.0
        },
        faults: ctrl.faults(),
        summary,
        trace,
    })
}

/// The arguments of `argos optimize`.
#[derive(Debug, Clone)]
pub struct OptimizeArgs {
    /// Target mean forward velocity \[m/s\].
    pub vx: f64,
    /// Gait cycles.
    pub steps: usize,
    /// Segment duration \[s\] (None: the setup's, Appendix F's 0.3 s for Argos, carried over by
    /// similarity for another robot).
    pub h: Option<f64>,
    /// Appendix F's numbers instead of the model's.
    pub thesis: bool,
    /// Foot box in the body frame.
    pub rotate_foot_box: bool,
    /// C¹ stance forces.
    pub force_continuity: bool,
    /// Height of a step at x = 1.2 m \[m\] (0: flat).
    pub step_height: f64,
    /// Hard lower bound on the final CoM x \[m\].
    pub final_x: Option<f64>,
    /// Free phase durations: bounds as factors of the nominal durations.
    pub free_phases: Option<[f64; 2]>,
    /// Track the plan in the simulator.
    pub track: bool,
    /// Track it on the state estimate instead of the simulator's truth.
    pub estimator: bool,
    /// Standing time after the plan \[s\].
    pub hold: f64,
    /// Plan JSON output.
    pub plan_json: Option<std::path::PathBuf>,
    /// MCAP output.
    pub out: Option<std::path::PathBuf>,
    /// Directory for the report of the MCAP output (`argos report`).
    pub report: Option<std::path::PathBuf>,
    /// Directory for the PNG figures.
    pub plots: Option<std::path::PathBuf>,
    /// Print the iterations.
    pub verbose: bool,
    /// The interior point's barrier strategy.
    pub barrier: argos_to::Barrier,
    /// The start's bound multipliers.
    pub bound_mult_init: argos_to::BoundMultInit,
    /// Print JSON.
    pub json: bool,
}

impl OptimizeArgs {
    /// The problem these arguments pose.
    pub fn setup(&self, model: &RobotModel) -> Result<TrotSetup, Error> {
        if self.steps == 0 {
            return Err(argos_to::trot::TrotError::InvalidSetup("steps must be ≥ 1".into()).into());
        }
        if !self.vx.is_finite()
            || !self.step_height.is_finite()
            || self.final_x.is_some_and(|x| !x.is_finite())
        {
            return Err(argos_to::trot::TrotError::InvalidSetup(format!(
                "vx, step height and final x must be finite, got {}, {} and {}",
                self.vx,
                self.step_height,
                self.final_x.map_or("none".to_string(), |x| x.to_string())
            ))
            .into());
        }
        let mut s = if self.thesis && !self.track {
            TrotSetup::appendix_f(self.vx)
        } else {
            TrotSetup::for_robot(model, self.vx)
        };
        let h = self.h.unwrap_or(s.schedule.h);
        s.schedule = argos_to::trot::ContactSchedule::trot(self.steps, h, 2, 1);
        s.rotate_foot_box = self.rotate_foot_box;
        s.force_continuity = self.force_continuity;
        s.final_x_min = self.final_x;
        s.phase_durations =
            self.free_phases.map(
                |[min_factor, max_factor]| argos_to::trot::PhaseDurationBounds {
                    min_factor,
                    max_factor,
                },
            );
        if self.step_height != 0.0 {
            s.terrain = argos_to::trot::Terrain::Step {
                x: 1.2,
                height: self.step_height,
                width: 0.01,
            };
        }
        Ok(s)
    }
}

/// Runs `argos optimize` and returns what it prints: the solve, the plan's joint torques and,
/// with `track`, the tracked run (with a progress bar); writes the plan JSON, MCAP, figures
/// and report the arguments ask for.
pub fn command(model: &RobotModel, args: &OptimizeArgs, urdf: &str) -> Result<String, Error> {
    let setup = args.setup(model)?;
    let sol = optimize(&setup, args.verbose, args.barrier, args.bound_mult_init)?;
    let mut summary = solve_summary(&setup, &sol);
    summary["barrier"] = serde_json::to_value(args.barrier)?;
    summary["bound_mult_init"] = serde_json::to_value(args.bound_mult_init)?;
    if let Some(p) = &args.plan_json {
        std::fs::write(p, serde_json::to_string_pretty(&sol.plan)?).map_err(|e| Error::io(p, e))?;
    }
    let mut text = format!(
        "trajectory optimisation of the trot (thesis 4.4): target v_x {} m/s, {} steps, h = {} s, T = {:.2} s\n\
         {} variables, {} constraints: {:?} after {} iterations in {:.1} ms ({:.1} ms callbacks, {:.1} ms linear solver)\n\
         objective {:.6}, max constraint violation {:.1e}, mean planned v_x {:.4} m/s\n",
        setup.vx,
        args.steps,
        setup.schedule.h,
        sol.plan.duration(),
        sol.num_variables,
        sol.num_constraints,
        sol.status,
        sol.iterations,
        sol.solve_time * 1e3,
        sol.callback_time * 1e3,
        sol.linear_solver_time * 1e3,
        sol.objective,
        sol.max_violation,
        sol.mean_vx
    );
    let (_, torque_ratio, unreachable) = sol.plan.joint_trajectory(model, 0.01);
    summary["max_torque_ratio"] = json!(torque_ratio);
    summary["unreachable_instants"] = json!(unreachable.len());
    text.push_str(&format!(
        "joint torques of the plan (4-88): at most {:.0} % of the motors' limits; {} of {} instants (every 10 ms) with a foot out of reach\n",
        100.0 * torque_ratio,
        unreachable.len(),
        (sol.plan.duration() / 0.01).round() as usize + 1
    ));
    let title = format!("argos optimize --vx {}", setup.vx);
    let mut tracked = None;
    if args.track {
        let sim_config = SimConfig::default();
        let r = with_progress(sol.plan.duration() + args.hold, |progress| {
            track(
                model,
                &sol.plan,
                &setup.terrain,
                PlanTrackerParams::default(),
                args.estimator.then(EstimatorParams::default),
                sim_config,
                args.hold,
                urdf,
                args.out.as_deref(),
                250.0,
                progress,
            )
        })?;
        summary["track"] = json!({
            "final_planned": r.final_planned, "final_actual": r.final_actual,
            "final_position_error": r.final_error, "max_position_error": r.max_error,
            "hold_position_error": r.hold_error,
            "mean_vx": r.mean_vx, "fell": r.summary.fell, "faults": r.faults,
            "stop": r.summary.stop, "qp": r.summary.qp,
        });
        text.push_str(&format!(
            "tracked in the simulator: final CoM error {:.3} m (max {:.3} m; {:.3} m after the {} s hold), mean v_x {:.4} m/s, {}\n",
            r.final_error,
            r.max_error,
            r.hold_error,
            args.hold,
            r.mean_vx,
            if r.summary.fell { "FELL" } else { "did not fall" }
        ));
        tracked = Some(r);
    } else if let Some(p) = &args.out {
        write_plan_mcap(&sol.plan, &summary, p)?;
    }
    if let Some(dir) = &args.plots {
        let files = write_plots(dir, &title, model, &sol.plan, tracked.as_ref())?;
        text.push_str(&format!("{} figures in {}\n", files.len(), dir.display()));
        summary["plots"] = json!(files);
    }
    if let (Some(dir), Some(path)) = (&args.report, &args.out) {
        let rep = crate::report::report(path, dir, None)?;
        text.push_str(&rep.line());
        summary["report"] = serde_json::to_value(&rep)?;
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&summary)? + "\n");
    }
    Ok(text)
}

/// Writes the thesis's figures of a plan (Fig. 4-35 to 4-40) as PNGs into `dir`, with the
/// simulated run beside the plan when `track` is given: base position, orientation and
/// velocity, the rear-left foot's trajectory and force, and the rear-left joint torques (the
/// plan's by (4-88) through the robot's leg Jacobians). Returns the files written.
pub fn write_plots(
    dir: &Path,
    title: &str,
    model: &RobotModel,
    plan: &Plan,
    track: Option<&TrackResult>,
) -> Result<Vec<std::path::PathBuf>, Error> {
    use crate::plot::{OTHER, PLANNED, Panel, SIMULATED, Series, write_panels};
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let dt = 0.01;
    let samples = plan.samples(dt);
    // The plan in the simulated run's frame.
    let off = track.map_or([0.0; 2], |r| {
        r.trace.first().map_or([0.0; 2], |s| {
            let x0 = plan.state(0.0);
            [s.planned[0] - x0[0], s.planned[1] - x0[1]]
        })
    });
    let planned = |f: &dyn Fn(&argos_to::trot::PlanSample) -> f64| -> Series {
        Series {
            name: "planned".into(),
            points: samples.iter().map(|s| (s.t, f(s))).collect(),
            color: PLANNED,
        }
    };
    let simulated = |f: &dyn Fn(&TrackSample) -> f64| -> Option<Series> {
        track.map(|r| Series {
            name: "simulated".into(),
            points: r.trace.iter().step_by(5).map(|s| (s.t, f(s))).collect(),
            color: SIMULATED,
        })
    };
    let panel = |y: &str, p: Series, s: Option<Series>| Panel {
        y_label: y.into(),
        series: std::iter::once(p).chain(s).collect(),
    };
    let mut files = Vec::new();
    let mut write = |name: &str, what: &str, panels: Vec<Panel>| -> Result<(), Error> {
        let path = dir.join(name);
        write_panels(&path, &format!("{title}: {what}"), "t [s]", &panels)?;
        files.push(path);
        Ok(())
    };
    let axes = ["x", "y", "z"];
    write(
        "base_position.png",
        "CoM position (Fig. 4-35)",
        (0..3)
            .map(|i| {
                let o = if i < 2 { off[i] } else { 0.0 };
                panel(
                    &format!("CoM {} [m]", axes[i]),
                    planned(&|s| s.state[i] + o),
                    simulated(&|s| s.com[i]),
                )
            })
            .collect(),
    )?;
    let angles = ["roll", "pitch", "yaw"];
    write(
        "base_orientation.png",
        "trunk orientation (Fig. 4-36)",
        (0..3)
            .map(|i| {
                panel(
                    &format!("{} [rad]", angles[i]),
                    planned(&|s| s.state[6 + i]),
                    simulated(&|s| s.euler[i]),
                )
            })
            .collect(),
    )?;
    write(
        "base_velocity.png",
        "CoM velocity (Fig. 4-37)",
        (0..3)
            .map(|i| {
                panel(
                    &format!("v_{} [m/s]", axes[i]),
                    planned(&|s| s.state[3 + i]),
                    simulated(&|s| s.velocity[i]),
                )
            })
            .collect(),
    )?;
    let rl = 2;
    write(
        "foot_RL.png",
        "rear-left foot (Fig. 4-38)",
        [0usize, 2]
            .iter()
            .map(|&i| {
                let o = if i < 2 { off[i] } else { 0.0 };
                panel(
                    &format!("foot {} [m]", axes[i]),
                    planned(&|s| s.feet[rl][i] + o),
                    simulated(&|s| s.feet[rl][i]),
                )
            })
            .collect(),
    )?;
    write(
        "forces_RL.png",
        "rear-left foot force (Fig. 4-39)",
        (0..3)
            .map(|i| {
                panel(
                    &format!("F_{} [N]", axes[i]),
                    planned(&|s| s.forces[rl][i]),
                    simulated(&|s| s.forces[rl][i]),
                )
            })
            .collect(),
    )?;
    let (joints, _, _) = plan.joint_trajectory(model, dt);
    let names = ["abad", "hip", "knee"];
    write(
        "torques_RL.png",
        "rear-left joint torques (Fig. 4-40; planned: (4-88) −JᵀF)",
        (0..3)
            .map(|j| Panel {
                y_label: format!("{} torque [N m]", names[j]),
                series: std::iter::once(Series {
                    name: "planned (4-88)".into(),
                    points: joints.iter().map(|p| (p.t, p.tau[3 * rl + j])).collect(),
                    color: PLANNED,
                })
                .chain(track.map(|r| {
                    Series {
                        name: "simulated".into(),
                        points: r
                            .trace
                            .iter()
                            .step_by(5)
                            .map(|s| (s.t, s.tau[3 * rl + j]))
                            .collect(),
                        color: OTHER,
                    }
                }))
                .collect(),
            })
            .collect(),
    )?;
    Ok(files)
}
