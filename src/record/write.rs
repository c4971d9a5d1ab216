//! Writing MCAP: [`McapWriter`], the one writer of every file argos writes (JSON channels, zstd
//! chunks, metadata records), and on it [`Recorder`] (a simulated run, tick by tick),
//! [`write_plan`] (a plan alone) and [`write_two_link`] (a two-link trajectory).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use argos_ctrl::{BaseEstimate, Prediction, Telemetry};
use argos_kin::{JointCommand, JointId, LegId, NUM_JOINTS, NUM_LEGS, Observation, RobotModel};
use argos_sim::Sim;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::{Value, json};

use super::RecordError;
use super::schema::{
    CHANNELS, PLAN_CHANNELS, TWO_LINK_CHANNELS, arrow, legs_v3, plan_messages, quat, scene,
    schemas, time, two_link_messages, two_link_schemas, v3, visual_entities,
};

/// An MCAP file of JSON channels, each with its JSON Schema: messages by topic
/// ([`McapWriter::put`]), metadata records, attachments, and at the end the `argos.summary`
/// metadata ([`McapWriter::finish`]).
pub struct McapWriter<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
}

impl McapWriter<BufWriter<File>> {
    /// Creates `path` with `channels` (topic, schema name), each schema from `schemas`
    /// (schema name, JSON Schema).
    pub fn create(
        path: &Path,
        channels: &[(&'static str, &'static str)],
        schemas: &[(&'static str, Value)],
    ) -> Result<Self, RecordError> {
        let f = File::create(path).map_err(|e| RecordError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::new(BufWriter::new(f), channels, schemas)
    }
}

impl<W: Write + Seek> McapWriter<W> {
    /// A writer to `w` with `channels` (topic, schema name), each schema taken from `schemas`
    /// (schema name, JSON Schema) and written once, before its first channel.
    pub fn new(
        w: W,
        channels: &[(&'static str, &'static str)],
        schemas: &[(&'static str, Value)],
    ) -> Result<Self, RecordError> {
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(256 * 1024))
            .profile("")
            .library(format!("argos {}", env!("CARGO_PKG_VERSION")));
        let mut writer = opts.create(w)?;
        let mut schema_ids: BTreeMap<&str, u16> = BTreeMap::new();
        let mut ids = BTreeMap::new();
        for &(topic, schema) in channels {
            let sid = match schema_ids.get(schema) {
                Some(&id) => id,
                None => {
                    let (_, json) =
                        schemas.iter().find(|(n, _)| *n == schema).ok_or_else(|| {
                            RecordError::Format(format!("{topic}: no schema {schema}"))
                        })?;
                    let id =
                        writer.add_schema(schema, "jsonschema", json.to_string().as_bytes())?;
                    schema_ids.insert(schema, id);
                    id
                }
            };
            let id = writer.add_channel(sid, topic, "json", &BTreeMap::new())?;
            ids.insert(topic, id);
        }
        Ok(McapWriter {
            writer,
            channels: ids,
            sequence: 0,
        })
    }

    /// Writes `msg` on `topic` (one of the writer's channels) at time `t` \[s\].
    pub fn put(&mut self, topic: &str, t: f64, msg: &Value) -> Result<(), RecordError> {
        let channel_id = *self
            .channels
            .get(topic)
            .ok_or_else(|| RecordError::Format(format!("no channel {topic}")))?;
        let ns = (t * 1e9).round() as u64;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .write_to_known_channel(&header, msg.to_string().as_bytes())?;
        Ok(())
    }

    /// Writes a metadata record.
    pub fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        self.writer.write_metadata(&mcap::records::Metadata {
            name: name.into(),
            metadata,
        })?;
        Ok(())
    }

    /// Attaches a file (`name`, `media_type`) at time 0.
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<(), RecordError> {
        self.writer.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: media_type.into(),
            data: std::borrow::Cow::Borrowed(data),
        })?;
        Ok(())
    }

    /// Writes the metadata record `argos.summary` (`summary` as JSON under `summary_json`, and
    /// the `extra` entries) and closes the file.
    pub fn finish(
        mut self,
        summary: &impl Serialize,
        extra: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let mut meta = extra;
        meta.insert(
            "summary_json".to_string(),
            serde_json::to_string(summary).map_err(|e| RecordError::Format(e.to_string()))?,
        );
        self.metadata("argos.summary", meta)?;
        self.writer.finish()?;
        Ok(())
    }
}

/// Writes a plan alone to `path`: `/plan` (`argos.PlanState`) and `/plan_scene` (planned CoM
/// and path, footholds, force arrows) every 10 ms, and `summary` with the plan as JSON
/// (`plan_json`) as the metadata `argos.summary`.
pub fn write_plan(
    plan: &argos_to::trot::Plan,
    summary: &Value,
    path: &Path,
) -> Result<(), RecordError> {
    let mut w = McapWriter::create(path, &PLAN_CHANNELS, &schemas())?;
    let offset = Vector3::zeros();
    let n = (plan.duration() / 0.01).round() as u32;
    for k in 0..=n {
        let t = (k as f64 * 0.01).min(plan.duration());
        let (msg, sc) = plan_messages(plan, &offset, t);
        w.put("/plan", t, &msg)?;
        w.put("/plan_scene", t, &sc)?;
    }
    let plan_json = serde_json::to_string(plan).map_err(|e| RecordError::Format(e.to_string()))?;
    w.finish(
        summary,
        BTreeMap::from([("plan_json".to_string(), plan_json)]),
    )
}

/// Writes a two-link trajectory to `path`: per node at times `t`, the state `x` and the
/// control `u` (none at a node past the end of `u`) on `/two_link` and `/two_link_scene` (see
/// [`two_link_messages`]), with `summary` as the metadata
/// `argos.summary`.
pub fn write_two_link(
    t: &[f64],
    x: &[Vec<f64>],
    u: &[Vec<f64>],
    links: [f64; 2],
    summary: &Value,
    path: &Path,
) -> Result<(), RecordError> {
    let mut w = McapWriter::create(path, &TWO_LINK_CHANNELS, &two_link_schemas())?;
    for (k, &tk) in t.iter().enumerate() {
        let uk: &[f64] = u.get(k).map_or(&[], |u| u.as_slice());
        let (msg, sc) = two_link_messages(tk, &x[k], uk, links);
        w.put("/two_link", tk, &msg)?;
        w.put("/two_link_scene", tk, &sc)?;
    }
    w.finish(summary, BTreeMap::new())
}

/// Writes one run to MCAP.
pub struct Recorder<W: Write + Seek> {
    writer: McapWriter<W>,
    every: u64,
    ticks: u64,
    last_written: bool,
    model: RobotModel,
    urdf_sent: bool,
    urdf: String,
    plan: Option<(argos_to::trot::Plan, Vector3<f64>)>,
    /// Time of the last MPC plan written (each plan once).
    last_prediction: Option<f64>,
}

impl Recorder<BufWriter<File>> {
    /// Creates `path`; `rate_hz` is the recording rate (every k-th control period is written,
    /// k = round(1 / (rate · control period)), at least 1).
    pub fn create(
        path: &Path,
        sim: &Sim,
        urdf: &str,
        controller: &str,
        rate_hz: f64,
    ) -> Result<Self, RecordError> {
        let f = File::create(path).map_err(|e| RecordError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::new(BufWriter::new(f), sim, urdf, controller, rate_hz)
    }
}

impl<W: Write + Seek> Recorder<W> {
    /// A recorder writing to `w`.
    pub fn new(
        w: W,
        sim: &Sim,
        urdf: &str,
        controller: &str,
        rate_hz: f64,
    ) -> Result<Self, RecordError> {
        let mut writer = McapWriter::new(w, &CHANNELS, &schemas())?;
        let mut meta = BTreeMap::new();
        meta.insert("sim_config_toml".to_string(), sim.config().to_toml_string());
        meta.insert("controller".to_string(), controller.to_string());
        meta.insert("robot".to_string(), sim.model().name.clone());
        meta.insert(
            "argos_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        writer.metadata("argos.config", meta)?;
        writer.attach("argos.urdf", "application/xml", urdf.as_bytes())?;
        let period = sim.config().control_period;
        let every = if rate_hz.is_finite() && rate_hz > 0.0 {
            (1.0 / (rate_hz * period)).round().max(1.0) as u64
        } else {
            1
        };
        Ok(Recorder {
            writer,
            every,
            ticks: 0,
            last_written: false,
            last_prediction: None,
            model: sim.model().clone(),
            urdf_sent: false,
            urdf: urdf.to_string(),
            plan: None,
        })
    }

    /// Also records `plan` (shifted by `offset`) at the recording rate on `/plan` and
    /// `/plan_scene`, beside the simulated run.
    pub fn set_plan(&mut self, plan: argos_to::trot::Plan, offset: Vector3<f64>) {
        self.plan = Some((plan, offset));
    }

    /// Writes the plan at `t` on `/plan` and `/plan_scene` (what [`Recorder::record`] does each
    /// recorded tick when a plan is set).
    pub fn record_plan(&mut self, t: f64) -> Result<(), RecordError> {
        if let Some((plan, offset)) = &self.plan {
            let (msg, sc) = plan_messages(plan, offset, t);
            self.put("/plan", t, &msg)?;
            self.put("/plan_scene", t, &sc)?;
        }
        Ok(())
    }

    fn put(&mut self, topic: &str, t: f64, msg: &Value) -> Result<(), RecordError> {
        self.writer.put(topic, t, msg)
    }

    /// Records the state of `sim` with the observation and the command that produced it; only
    /// every k-th call is written (the recording rate). The first call also writes the robot.
    pub fn record(
        &mut self,
        sim: &Sim,
        obs: &Observation,
        cmd: &JointCommand,
    ) -> Result<(), RecordError> {
        let write = self.ticks.is_multiple_of(self.every);
        self.ticks += 1;
        self.last_written = write;
        if !write {
            return Ok(());
        }
        let t = obs.t;
        if !self.urdf_sent {
            self.urdf_sent = true;
            let description = json!({"data": self.urdf});
            self.put("/robot_description", t, &description)?;
            let robot = visual_entities(&self.model.visuals, t);
            self.put("/robot", t, &robot)?;
        }
        let feet = sim.foot_positions();
        let mut transforms: Vec<Value> = sim
            .link_poses()
            .into_iter()
            .map(|(name, p, q)| {
                json!({"timestamp": time(t), "parent_frame_id": "world", "child_frame_id": name, "translation": v3(&p), "rotation": quat(&q)})
            })
            .collect();
        if self.model.trunk_link != super::TRUNK_FRAME {
            transforms.push(
                json!({"timestamp": time(t), "parent_frame_id": self.model.trunk_link,
                "child_frame_id": super::TRUNK_FRAME, "translation": v3(&Vector3::zeros()),
                "rotation": quat(&UnitQuaternion::identity())}),
            );
        }
        for (i, leg) in LegId::ALL.iter().enumerate() {
            transforms.push(json!({"timestamp": time(t), "parent_frame_id": "world", "child_frame_id": format!("{leg}_foot"),
                "translation": v3(&feet[i]), "rotation": quat(&UnitQuaternion::identity())}));
        }
        self.put("/tf", t, &json!({ "transforms": transforms }))?;

        let mut joints = json!({"timestamp": time(t), "t": t});
        for j in 0..NUM_JOINTS {
            let c = &cmd.joints[j];
            joints[JointId::from_index(j).unwrap().to_string()] = json!({"q": obs.q[j], "qd": obs.qd[j], "tau": obs.tau[j],
                "q_des": c.q_des, "qd_des": c.qd_des, "kp": c.kp, "kd": c.kd, "tau_ff": c.tau_ff});
        }
        self.put("/joints", t, &joints)?;
        let e = obs.base_euler();
        let base = json!({"timestamp": time(t), "t": t, "position": v3(&obs.base_position), "orientation": quat(&obs.base_orientation),
            "euler": {"roll": e.x, "pitch": e.y, "yaw": e.z}, "linear_velocity": v3(&obs.base_linear_velocity),
            "angular_velocity": v3(&obs.base_angular_velocity)});
        self.put("/base", t, &base)?;
        if let Some(imu) = &obs.imu {
            let msg = json!({"timestamp": time(t), "t": t, "gyro": v3(&imu.gyro), "accel": v3(&imu.accel)});
            self.put("/imu", t, &msg)?;
        }
        let mut foot_msg = json!({"timestamp": time(t), "t": t});
        let forces = sim.foot_forces();
        let mut arrows = Vec::new();
        for (i, leg) in LegId::ALL.iter().enumerate() {
            foot_msg[leg.name()] = json!({"force": v3(&obs.foot_forces[i]), "contact": obs.contact[i], "position": v3(&feet[i])});
            let f = forces[i].force;
            if f.norm() > 1e-6 {
                arrows.push(arrow(
                    &forces[i].point,
                    &f,
                    json!({"r": 0.1, "g": 0.8, "b": 0.2, "a": 1.0}),
                ));
            }
        }
        self.put("/feet", t, &foot_msg)?;
        self.put(
            "/contact_forces",
            t,
            &scene(t, "contact_forces", arrows, vec![]),
        )?;
        self.record_plan(t)?;
        Ok(())
    }

    /// Records a controller's internals for the control period just passed to
    /// [`Recorder::record`] (written at the same rate).
    pub fn record_controller(&mut self, tel: &Telemetry) -> Result<(), RecordError> {
        if !self.last_written {
            return Ok(());
        }
        let t = tel.t;
        let mut phase = json!({});
        let mut modes = json!({});
        for (i, leg) in LegId::ALL.iter().enumerate() {
            phase[leg.name()] = json!(tel.stride_phase[i]);
            modes[leg.name()] = json!(tel.leg_mode[i].name());
        }
        let w = &tel.wrench;
        let msg = json!({"timestamp": time(t), "t": t, "stride_phase": phase, "leg_mode": modes,
            "desired_com": v3(&tel.desired_com), "com": v3(&tel.com), "desired_euler": v3(&tel.desired_euler),
            "desired_velocity": v3(&tel.desired_velocity),
            "wrench": {"force": {"x": w[0], "y": w[1], "z": w[2]}, "torque": {"x": w[3], "y": w[4], "z": w[5]}},
            "qp_forces": legs_v3(&tel.qp_forces), "measured_forces": legs_v3(&tel.measured_forces),
            "footholds": legs_v3(&tel.footholds), "desired_feet": legs_v3(&tel.desired_feet),
            "qp": tel.qp.map(|q| json!({"solved": q.solved, "iterations": q.iterations, "solve_time": q.solve_time})),
            "support_margin": tel.support_margin});
        self.put("/controller", t, &msg)?;
        let mut arrows = Vec::new();
        let mut spheres = Vec::new();
        let sphere = |p: &Vector3<f64>, d: f64, color: Value| {
            json!({"pose": {"position": v3(p), "orientation": quat(&UnitQuaternion::identity())},
                "size": {"x": d, "y": d, "z": d}, "color": color})
        };
        for i in 0..NUM_LEGS {
            spheres.push(sphere(
                &tel.footholds[i],
                0.05,
                json!({"r": 1.0, "g": 0.85, "b": 0.0, "a": 0.9}),
            ));
            if tel.qp_forces[i].norm() > 1e-6 {
                arrows.push(arrow(
                    &tel.desired_feet[i],
                    &tel.qp_forces[i],
                    json!({"r": 0.2, "g": 0.3, "b": 1.0, "a": 0.8}),
                ));
            }
        }
        spheres.push(sphere(
            &tel.desired_com,
            0.06,
            json!({"r": 1.0, "g": 0.1, "b": 0.1, "a": 0.9}),
        ));
        self.put(
            "/controller_scene",
            t,
            &scene(t, "controller", arrows, spheres),
        )?;
        Ok(())
    }

    /// Records a predictive controller's plan ([`Prediction`]) on `/mpc`, each plan once, at
    /// the first recorded period after it was made.
    pub fn record_prediction(&mut self, p: &Prediction) -> Result<(), RecordError> {
        if !self.last_written || self.last_prediction == Some(p.t) {
            return Ok(());
        }
        self.last_prediction = Some(p.t);
        let state = |x: &argos_kin::SrbdState| {
            json!({"com": {"x": x[0], "y": x[1], "z": x[2]}, "velocity": {"x": x[3], "y": x[4], "z": x[5]},
                "euler": {"x": x[6], "y": x[7], "z": x[8]}, "angular_velocity": {"x": x[9], "y": x[10], "z": x[11]}})
        };
        let states: Vec<Value> = p.states.iter().map(state).collect();
        let forces: Vec<Value> = p.forces.iter().map(legs_v3).collect();
        let next = json!({"com": states.get(1).map_or(json!(null), |s| s["com"].clone()),
            "forces": forces.first().cloned().unwrap_or(json!(null))});
        let msg = json!({"timestamp": time(p.t), "t": p.t, "dt": p.dt, "states": states,
            "forces": forces, "next": next});
        self.put("/mpc", p.t, &msg)
    }

    /// Records the state estimate a controller ran on, for the control period just passed to
    /// [`Recorder::record`] (written at the same rate), beside the truth on `/base`.
    pub fn record_estimate(&mut self, est: &BaseEstimate) -> Result<(), RecordError> {
        if !self.last_written {
            return Ok(());
        }
        let t = est.t;
        let e =
            argos_kin::frames::euler_from_rotation(est.orientation.to_rotation_matrix().matrix());
        let mut trust = json!({});
        let mut slipping = json!({});
        for (i, leg) in LegId::ALL.iter().enumerate() {
            trust[leg.name()] = json!(est.foot_trust[i]);
            slipping[leg.name()] = json!(est.slipping[i]);
        }
        let msg = json!({"timestamp": time(t), "t": t, "position": v3(&est.position),
            "orientation": quat(&est.orientation), "euler": {"roll": e.x, "pitch": e.y, "yaw": e.z},
            "linear_velocity": v3(&est.linear_velocity), "angular_velocity": v3(&est.angular_velocity),
            "gyro_bias": v3(&est.gyro_bias), "position_sd": v3(&est.position_sd),
            "velocity_sd": v3(&est.velocity_sd), "foot_trust": trust, "slipping": slipping,
            "faults": est.faults});
        self.put("/estimate", t, &msg)
    }

    /// Writes the summary (a [`crate::scenario::RunSummary`] or any JSON-serialisable value with at least a
    /// `stop` field) and closes the file.
    pub fn finish(self, summary: &impl Serialize) -> Result<(), RecordError> {
        self.writer.finish(summary, BTreeMap::new())
    }
}
