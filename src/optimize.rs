//! `argos optimize`: the trajectory optimisation of the Argos trot (thesis 4.4) and, with
//! `--track`, the plan followed by the simulated robot ([`argos_ctrl::PlanTracker`]).

use std::collections::BTreeMap;
use std::path::Path;

use argos_ctrl::{Controller, FaultCounts, PlanTracker, PlanTrackerParams};
use argos_kin::{LegId, RobotModel, leg_joints};
use argos_sim::{RobotState, Sim, SimConfig};
use argos_to::trot::{Plan, TrotSetup, TrotSolution};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::{Value, json};

use crate::cli::CliError;
use crate::record::{Recorder, plan_messages, schemas};
use crate::scenario::{self, Flow, RunSummary};
use crate::walk::Progress;

/// Solves `setup` with argos's interior point (tolerance 1e-8).
pub fn optimize(setup: &TrotSetup, verbose: bool) -> Result<TrotSolution, CliError> {
    let options = argos_to::IpmOptions {
        verbose,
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
pub fn write_plan_mcap(plan: &Plan, summary: &Value, path: &Path) -> Result<(), CliError> {
    let f = std::fs::File::create(path).map_err(|e| CliError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let run = || -> Result<(), mcap::McapError> {
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(std::io::BufWriter::new(f))?;
        let all = schemas();
        let schema = |name: &str| all.iter().find(|(n, _)| *n == name).expect("known").1.to_string();
        let plan_sid = w.add_schema("argos.PlanState", "jsonschema", schema("argos.PlanState").as_bytes())?;
        let scene_sid = w.add_schema(
            "foxglove.SceneUpdate",
            "jsonschema",
            schema("foxglove.SceneUpdate").as_bytes(),
        )?;
        let c_plan = w.add_channel(plan_sid, "/plan", "json", &BTreeMap::new())?;
        let c_scene = w.add_channel(scene_sid, "/plan_scene", "json", &BTreeMap::new())?;
        let offset = Vector3::zeros();
        let n = (plan.duration() / 0.01).round() as u32;
        for k in 0..=n {
            let t = (k as f64 * 0.01).min(plan.duration());
            let (msg, sc) = plan_messages(plan, &offset, t);
            let ns = (t * 1e9).round() as u64;
            for (ch, seq, m) in [(c_plan, 2 * k, msg), (c_scene, 2 * k + 1, sc)] {
                w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: ch,
                        sequence: seq,
                        log_time: ns,
                        publish_time: ns,
                    },
                    m.to_string().as_bytes(),
                )?;
            }
        }
        let mut meta = BTreeMap::new();
        meta.insert("summary_json".to_string(), summary.to_string());
        meta.insert(
            "plan_json".to_string(),
            serde_json::to_string(plan).expect("serialisable"),
        );
        w.write_metadata(&mcap::records::Metadata {
            name: "argos.summary".into(),
            metadata: meta,
        })?;
        w.finish()?;
        Ok(())
    };
    run().map_err(|e| CliError::Record(e.into()))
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
    /// Mean simulated forward CoM velocity over the plan \[m/s\].
    pub mean_vx: f64,
    /// Faults the tracker survived.
    pub faults: FaultCounts,
    /// Time series for plots: t, planned and simulated CoM (x, y, z).
    pub trace: Vec<[f64; 7]>,
}

/// Runs the simulator with a [`PlanTracker`] following `plan` for its horizon plus `hold`
/// seconds, from the plan's initial velocity (stance feet at rest on the ground). The plan is
/// shifted so that its initial CoM is the robot's; a step of the plan's terrain is put into
/// the simulator's terrain at the shifted place.
#[allow(clippy::too_many_arguments)]
pub fn track(
    model: &RobotModel,
    plan: &Plan,
    terrain: &argos_to::trot::Terrain,
    params: PlanTrackerParams,
    mut sim_config: SimConfig,
    hold: f64,
    urdf: &str,
    out: Option<&Path>,
    record_rate: f64,
    progress: Progress,
) -> Result<TrackResult, CliError> {
    let mut ctrl = PlanTracker::new(model.clone(), plan.clone(), params)?;
    let q0 = ctrl.initial_joint_angles();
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
    let mut recorder = match out {
        Some(path) => {
            let mut r = Recorder::create(path, &sim, urdf, ctrl.name(), record_rate)?;
            r.set_plan(plan.clone(), offset);
            Some(r)
        }
        None => None,
    };
    let t_end = plan.duration();
    let mut record_error = None;
    let mut trace = Vec::new();
    let mut final_actual = None;
    let mut vx_sum = (0.0, 0usize);
    let mut max_error: f64 = 0.0;
    let mut t_start = None;
    let summary = scenario::run(&mut sim, &mut ctrl, t_end + hold, |sim, obs, cmd, tel| {
        if let Some(tel) = tel {
            // The controller's tick time, from the plan's start.
            let t_plan = tel.t - *t_start.get_or_insert(tel.t);
            let planned = plan.state(t_plan.min(t_end));
            let p = Vector3::new(planned[0], planned[1], planned[2]) + offset;
            let c = tel.com;
            if t_plan <= t_end {
                max_error = max_error.max((p - c).xy().norm());
                vx_sum = (vx_sum.0 + obs.base_linear_velocity.x, vx_sum.1 + 1);
                trace.push([t_plan, p.x, p.y, p.z, c.x, c.y, c.z]);
            }
            if t_plan >= t_end && final_actual.is_none() {
                final_actual = Some((p, c));
            }
        }
        if let Some(r) = recorder.as_mut() {
            let res = r
                .record(sim, obs, cmd)
                .and_then(|_| tel.map_or(Ok(()), |t| r.record_controller(t)));
            if let Err(e) = res {
                record_error = Some(e);
                return Flow::Stop("recording failed".into());
            }
        }
        progress(obs.t)
    });
    if let Some(r) = recorder {
        r.finish(&summary)?;
    }
    if let Some(e) = record_error {
        return Err(e.into());
    }
    let (p, c) = final_actual.unwrap_or_else(|| {
        let last = trace.last().copied().unwrap_or([0.0; 7]);
        (
            Vector3::new(last[1], last[2], last[3]),
            Vector3::new(last[4], last[5], last[6]),
        )
    });
    Ok(TrackResult {
        final_planned: [p.x, p.y, p.z],
        final_actual: [c.x, c.y, c.z],
        final_error: (p - c).xy().norm(),
        max_error,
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
    /// Segment duration \[s\].
    pub h: f64,
    /// Appendix F's numbers instead of the model's.
    pub thesis: bool,
    /// Foot box in the body frame.
    pub rotate_foot_box: bool,
    /// C¹ stance forces.
    pub force_continuity: bool,
    /// Height of a step at x = 1.2 m \[m\] (0: flat).
    pub step_height: f64,
    /// Track the plan in the simulator.
    pub track: bool,
    /// Standing time after the plan \[s\].
    pub hold: f64,
    /// Plan JSON output.
    pub plan_json: Option<std::path::PathBuf>,
    /// MCAP output.
    pub out: Option<std::path::PathBuf>,
    /// Print the iterations.
    pub verbose: bool,
    /// Print JSON.
    pub json: bool,
}

impl OptimizeArgs {
    /// The problem these arguments pose.
    pub fn setup(&self, model: &RobotModel) -> Result<TrotSetup, CliError> {
        if self.steps == 0 {
            return Err(argos_to::trot::TrotError::InvalidSetup("steps must be ≥ 1".into()).into());
        }
        if !self.vx.is_finite() || !self.step_height.is_finite() {
            return Err(argos_to::trot::TrotError::InvalidSetup(format!(
                "vx and step height must be finite, got {} and {}",
                self.vx, self.step_height
            ))
            .into());
        }
        let mut s = if self.thesis && !self.track {
            TrotSetup::appendix_f(self.vx)
        } else {
            TrotSetup::for_robot(model, self.vx)
        };
        s.schedule = argos_to::trot::ContactSchedule::trot(self.steps, self.h, 2, 1);
        s.rotate_foot_box = self.rotate_foot_box;
        s.force_continuity = self.force_continuity;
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

/// Runs `argos optimize`; `progress` is called during a tracked run.
pub fn command(
    model: &RobotModel,
    args: &OptimizeArgs,
    urdf: &str,
) -> Result<String, CliError> {
    let setup = args.setup(model)?;
    let sol = optimize(&setup, args.verbose)?;
    let mut summary = solve_summary(&setup, &sol);
    if let Some(p) = &args.plan_json {
        std::fs::write(p, serde_json::to_string_pretty(&sol.plan)?).map_err(|e| CliError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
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
    if args.track {
        let sim_config = SimConfig::default();
        let r = crate::cli::with_progress(sol.plan.duration() + args.hold, |progress| {
            track(
                model,
                &sol.plan,
                &setup.terrain,
                PlanTrackerParams::default(),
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
            "mean_vx": r.mean_vx, "fell": r.summary.fell, "faults": r.faults,
            "stop": r.summary.stop, "qp": r.summary.qp,
        });
        text.push_str(&format!(
            "tracked in the simulator: final CoM error {:.3} m (max {:.3} m), mean v_x {:.4} m/s, {}\n",
            r.final_error,
            r.max_error,
            r.mean_vx,
            if r.summary.fell { "FELL" } else { "did not fall" }
        ));
    } else if let Some(p) = &args.out {
        write_plan_mcap(&sol.plan, &summary, p)?;
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&summary)? + "\n");
    }
    Ok(text)
}
