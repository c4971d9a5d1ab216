//! Recording runs to MCAP with Foxglove's well-known JSON schemas, and reading them back.
//!
//! Channels (JSON encoding, each with its JSON Schema in the file):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | world → every link frame and foot frame |
//! | `/robot` | `foxglove.SceneUpdate` | the robot's URDF primitive visuals, frame-locked to the links (once) |
//! | `/contact_forces` | `foxglove.SceneUpdate` | one arrow per loaded foot, 1 m per 500 N |
//! | `/robot_description` | `argos.RobotDescription` | the URDF text (once; also an attachment) |
//! | `/joints` | `argos.JointStates` | per joint: q, qd, tau and the command q_des, qd_des, kp, kd, tau_ff |
//! | `/base` | `argos.BaseState` | trunk position, orientation, Euler angles, velocities |
//! | `/feet` | `argos.FootStates` | per foot: ground force, contact, position |
//! | `/controller` | `argos.ControllerState` | the controller's internals (framework 2: gait phase, leg modes, desired CoM and pose, virtual wrench, QP forces vs measured forces, footholds, QP solve) |
//! | `/controller_scene` | `foxglove.SceneUpdate` | footholds (yellow), desired CoM (red), QP forces (blue arrows, 1 m per 500 N) |
//!
//! Metadata records: `argos.config` (simulator TOML, controller, robot) at the start and
//! `argos.summary` (the run summary as JSON, with why it stopped) at the end. A run that is
//! interrupted still calls [`Recorder::finish`], so the file is complete and says why.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use argos_ctrl::{LegMode, Telemetry};
use argos_kin::{
    JointCommand, JointId, LegId, LinkVisual, NUM_JOINTS, NUM_LEGS, Observation, RobotModel,
    VisualShape,
};
use argos_sim::Sim;
use nalgebra::{UnitQuaternion, Vector3};
use serde_json::{Value, json};
use thiserror::Error;

/// Newtons per metre of drawn contact-force arrow.
pub const FORCE_ARROW_SCALE: f64 = 500.0;

/// Recording and reading errors.
#[derive(Debug, Error)]
pub enum RecordError {
    /// File system.
    #[error("cannot write or read `{path}`: {message}")]
    Io {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
    /// From the MCAP library.
    #[error("MCAP error: {0}")]
    Mcap(String),
    /// A file that is not an argos run.
    #[error("not an argos run: {0}")]
    Format(String),
}

impl From<mcap::McapError> for RecordError {
    fn from(e: mcap::McapError) -> Self {
        RecordError::Mcap(e.to_string())
    }
}

fn time(t: f64) -> Value {
    let ns = (t * 1e9).round() as u64;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn v3(v: &Vector3<f64>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat(q: &UnitQuaternion<f64>) -> Value {
    json!({"x": q.i, "y": q.j, "z": q.k, "w": q.w})
}

fn time_schema() -> Value {
    json!({"type": "object", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0}}, "required": ["sec", "nsec"]})
}

fn vec3_schema() -> Value {
    json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}, "required": ["x", "y", "z"]})
}

fn quat_schema() -> Value {
    json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}, "required": ["x", "y", "z", "w"]})
}

fn pose_schema() -> Value {
    json!({"type": "object", "properties": {"position": vec3_schema(), "orientation": quat_schema()}, "required": ["position", "orientation"]})
}

fn color_schema() -> Value {
    json!({"type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}, "required": ["r", "g", "b", "a"]})
}

/// JSON Schemas of every channel, by schema name.
pub fn schemas() -> Vec<(&'static str, Value)> {
    let frame_transform = json!({
        "type": "object",
        "properties": {
            "timestamp": time_schema(), "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
            "translation": vec3_schema(), "rotation": quat_schema()
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
    });
    let prim = |extra: Value, required: &[&str]| {
        let mut props = json!({"pose": pose_schema(), "color": color_schema()});
        for (k, v) in extra.as_object().unwrap() {
            props[k] = v.clone();
        }
        let mut req: Vec<&str> = vec!["pose", "color"];
        req.extend_from_slice(required);
        json!({"type": "object", "properties": props, "required": req})
    };
    let entity = json!({
        "type": "object",
        "properties": {
            "timestamp": time_schema(), "frame_id": {"type": "string"}, "id": {"type": "string"},
            "lifetime": time_schema(), "frame_locked": {"type": "boolean"},
            "metadata": {"type": "array", "items": {"type": "object", "properties": {"key": {"type": "string"}, "value": {"type": "string"}}}},
            "arrows": {"type": "array", "items": prim(json!({"shaft_length": {"type": "number"}, "shaft_diameter": {"type": "number"}, "head_length": {"type": "number"}, "head_diameter": {"type": "number"}}), &["shaft_length", "shaft_diameter", "head_length", "head_diameter"])},
            "cubes": {"type": "array", "items": prim(json!({"size": vec3_schema()}), &["size"])},
            "spheres": {"type": "array", "items": prim(json!({"size": vec3_schema()}), &["size"])},
            "cylinders": {"type": "array", "items": prim(json!({"size": vec3_schema(), "bottom_scale": {"type": "number"}, "top_scale": {"type": "number"}}), &["size", "bottom_scale", "top_scale"])},
            "lines": {"type": "array"}, "triangles": {"type": "array"}, "texts": {"type": "array"}, "models": {"type": "array"}
        },
        "required": ["timestamp", "frame_id", "id", "lifetime", "frame_locked"]
    });
    let joint = json!({"type": "object", "properties": {
        "q": {"type": "number"}, "qd": {"type": "number"}, "tau": {"type": "number"}, "q_des": {"type": "number"},
        "qd_des": {"type": "number"}, "kp": {"type": "number"}, "kd": {"type": "number"}, "tau_ff": {"type": "number"}},
        "required": ["q", "qd", "tau", "q_des", "qd_des", "kp", "kd", "tau_ff"]});
    let mut joint_props = json!({"timestamp": time_schema(), "t": {"type": "number"}});
    let mut joint_req = vec!["timestamp".to_string(), "t".to_string()];
    for i in 0..NUM_JOINTS {
        let n = JointId::from_index(i).unwrap().to_string();
        joint_props[&n] = joint.clone();
        joint_req.push(n);
    }
    let foot = json!({"type": "object", "properties": {"force": vec3_schema(), "contact": {"type": "boolean"}, "position": vec3_schema()}, "required": ["force", "contact", "position"]});
    let mut foot_props = json!({"timestamp": time_schema(), "t": {"type": "number"}});
    let mut foot_req = vec!["timestamp".to_string(), "t".to_string()];
    for leg in LegId::ALL {
        foot_props[leg.name()] = foot.clone();
        foot_req.push(leg.name().to_string());
    }
    vec![
        (
            "foxglove.FrameTransforms",
            json!({"title": "foxglove.FrameTransforms", "type": "object", "properties": {"transforms": {"type": "array", "items": frame_transform}}, "required": ["transforms"]}),
        ),
        (
            "foxglove.SceneUpdate",
            json!({"title": "foxglove.SceneUpdate", "type": "object", "properties": {
            "deletions": {"type": "array", "items": {"type": "object", "properties": {"timestamp": time_schema(), "type": {"type": "integer"}, "id": {"type": "string"}}}},
            "entities": {"type": "array", "items": entity}}, "required": ["deletions", "entities"]}),
        ),
        (
            "argos.RobotDescription",
            json!({"title": "argos.RobotDescription", "type": "object", "properties": {"data": {"type": "string"}}, "required": ["data"]}),
        ),
        (
            "argos.JointStates",
            json!({"title": "argos.JointStates", "type": "object", "properties": joint_props, "required": joint_req}),
        ),
        (
            "argos.BaseState",
            json!({"title": "argos.BaseState", "type": "object", "properties": {
            "timestamp": time_schema(), "t": {"type": "number"}, "position": vec3_schema(), "orientation": quat_schema(),
            "euler": {"type": "object", "properties": {"roll": {"type": "number"}, "pitch": {"type": "number"}, "yaw": {"type": "number"}}, "required": ["roll", "pitch", "yaw"]},
            "linear_velocity": vec3_schema(), "angular_velocity": vec3_schema()},
            "required": ["timestamp", "t", "position", "orientation", "euler", "linear_velocity", "angular_velocity"]}),
        ),
        (
            "argos.FootStates",
            json!({"title": "argos.FootStates", "type": "object", "properties": foot_props, "required": foot_req}),
        ),
        ("argos.ControllerState", controller_schema()),
        ("argos.PlanState", plan_schema()),
    ]
}

fn plan_schema() -> Value {
    let legs_v3 = per_leg_schema(vec3_schema());
    json!({"title": "argos.PlanState", "type": "object", "properties": {
        "timestamp": time_schema(), "t": {"type": "number"},
        "com": vec3_schema(), "velocity": vec3_schema(),
        "euler": {"type": "object", "properties": {"roll": {"type": "number"}, "pitch": {"type": "number"}, "yaw": {"type": "number"}}, "required": ["roll", "pitch", "yaw"]},
        "angular_velocity": vec3_schema(), "feet": legs_v3, "forces": legs_v3,
        "contact": per_leg_schema(json!({"type": "boolean"}))
    }, "required": ["timestamp", "t", "com", "velocity", "euler", "angular_velocity", "feet", "forces", "contact"]})
}

/// The `/plan` message (`argos.PlanState`) and the `/plan_scene` update of a plan at time `t`
/// (clamped to its horizon), shifted by `offset` \[m\]: the planned CoM and its whole path, the
/// planned footholds, the planned forces as arrows at the planned feet.
pub fn plan_messages(plan: &argos_to::trot::Plan, offset: &Vector3<f64>, t: f64) -> (Value, Value) {
    let s = plan.sample(t.clamp(0.0, plan.duration()));
    let x = &s.state;
    let at = |p: [f64; 3]| Vector3::from(p) + offset;
    let com = Vector3::new(x[0], x[1], x[2]) + offset;
    let mut feet = json!({});
    let mut forces = json!({});
    let mut contact = json!({});
    let mut arrows = Vec::new();
    for (i, leg) in LegId::ALL.iter().enumerate() {
        feet[leg.name()] = v3(&at(s.feet[i]));
        forces[leg.name()] = v3(&Vector3::from(s.forces[i]));
        contact[leg.name()] = json!(s.contact[i]);
        let f = Vector3::from(s.forces[i]);
        if f.norm() > 1e-6 {
            arrows.push(arrow(
                &at(s.feet[i]),
                &f,
                json!({"r": 1.0, "g": 0.5, "b": 0.0, "a": 0.9}),
            ));
        }
    }
    let msg = json!({"timestamp": time(t), "t": t, "com": v3(&com), "velocity": {"x": x[3], "y": x[4], "z": x[5]},
        "euler": {"roll": x[6], "pitch": x[7], "yaw": x[8]}, "angular_velocity": {"x": x[9], "y": x[10], "z": x[11]},
        "feet": feet, "forces": forces, "contact": contact});
    let sphere = |p: &Vector3<f64>, d: f64, color: Value| {
        json!({"pose": {"position": v3(p), "orientation": quat(&UnitQuaternion::identity())},
            "size": {"x": d, "y": d, "z": d}, "color": color})
    };
    let mut spheres = vec![sphere(
        &com,
        0.06,
        json!({"r": 0.9, "g": 0.1, "b": 0.9, "a": 0.9}),
    )];
    for p in &plan.feet {
        for f in p {
            spheres.push(sphere(
                &at(*f),
                0.03,
                json!({"r": 0.9, "g": 0.6, "b": 0.1, "a": 0.6}),
            ));
        }
    }
    let path: Vec<Value> = plan
        .samples(0.05)
        .iter()
        .map(|s| v3(&(Vector3::new(s.state[0], s.state[1], s.state[2]) + offset)))
        .collect();
    let mut sc = scene(t, "plan", arrows, spheres);
    sc["entities"][0]["lines"] = json!([{"type": 0, "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": quat(&UnitQuaternion::identity())},
        "thickness": 0.01, "scale_invariant": false, "points": path, "color": {"r": 0.9, "g": 0.1, "b": 0.9, "a": 0.8},
        "colors": [], "indices": []}]);
    (msg, sc)
}

fn per_leg_schema(item: Value) -> Value {
    let mut props = json!({});
    for leg in LegId::ALL {
        props[leg.name()] = item.clone();
    }
    let req: Vec<&str> = LegId::ALL.iter().map(|l| l.name()).collect();
    json!({"type": "object", "properties": props, "required": req})
}

fn controller_schema() -> Value {
    let legs_v3 = per_leg_schema(vec3_schema());
    json!({"title": "argos.ControllerState", "type": "object", "properties": {
        "timestamp": time_schema(), "t": {"type": "number"},
        "stride_phase": per_leg_schema(json!({"type": "number"})),
        "leg_mode": per_leg_schema(json!({"type": "string", "enum": ["swing", "stance", "recovery"]})),
        "desired_com": vec3_schema(), "com": vec3_schema(), "desired_euler": vec3_schema(),
        "desired_velocity": vec3_schema(),
        "wrench": {"type": "object", "properties": {"force": vec3_schema(), "torque": vec3_schema()}, "required": ["force", "torque"]},
        "qp_forces": legs_v3, "measured_forces": legs_v3, "footholds": legs_v3, "desired_feet": legs_v3,
        "qp": {"type": ["object", "null"], "properties": {"solved": {"type": "boolean"}, "iterations": {"type": "integer"}, "solve_time": {"type": "number"}}},
        "support_margin": {"type": ["number", "null"]}
    }, "required": ["timestamp", "t", "stride_phase", "leg_mode", "desired_com", "com", "desired_euler", "desired_velocity", "wrench", "qp_forces", "measured_forces", "footholds", "desired_feet", "qp"]})
}

fn mode_name(m: LegMode) -> &'static str {
    match m {
        LegMode::Swing => "swing",
        LegMode::Stance => "stance",
        LegMode::Recovery => "recovery",
    }
}

fn legs_v3(v: &[Vector3<f64>; NUM_LEGS]) -> Value {
    let mut o = json!({});
    for (i, leg) in LegId::ALL.iter().enumerate() {
        o[leg.name()] = v3(&v[i]);
    }
    o
}

fn arrow(point: &Vector3<f64>, f: &Vector3<f64>, color: Value) -> Value {
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), f).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
    });
    let len = f.norm() / FORCE_ARROW_SCALE;
    json!({"pose": {"position": v3(point), "orientation": quat(&rot)},
        "shaft_length": 0.8 * len, "shaft_diameter": 0.02, "head_length": 0.2 * len, "head_diameter": 0.05,
        "color": color})
}

fn scene(t: f64, id: &str, arrows: Vec<Value>, spheres: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": [{"timestamp": time(t), "frame_id": "world", "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [], "arrows": arrows, "cubes": [], "spheres": spheres,
        "cylinders": [], "lines": [], "triangles": [], "texts": [], "models": []}]})
}

/// Topic → schema name of every channel argos writes.
pub const CHANNELS: [(&str, &str); 11] = [
    ("/tf", "foxglove.FrameTransforms"),
    ("/robot", "foxglove.SceneUpdate"),
    ("/contact_forces", "foxglove.SceneUpdate"),
    ("/robot_description", "argos.RobotDescription"),
    ("/joints", "argos.JointStates"),
    ("/base", "argos.BaseState"),
    ("/feet", "argos.FootStates"),
    ("/controller", "argos.ControllerState"),
    ("/controller_scene", "foxglove.SceneUpdate"),
    ("/plan", "argos.PlanState"),
    ("/plan_scene", "foxglove.SceneUpdate"),
];

fn visual_entities(visuals: &[LinkVisual], t: f64) -> Value {
    // Per link: cubes, cylinders, spheres.
    type Shapes = (Vec<Value>, Vec<Value>, Vec<Value>);
    let mut by_link: BTreeMap<&str, Shapes> = BTreeMap::new();
    for v in visuals {
        let pose = json!({
            "position": {"x": v.xyz[0], "y": v.xyz[1], "z": v.xyz[2]},
            "orientation": quat(&UnitQuaternion::from_euler_angles(v.rpy[0], v.rpy[1], v.rpy[2])),
        });
        let color = if v.link.ends_with("foot") {
            json!({"r": 0.15, "g": 0.15, "b": 0.15, "a": 1.0})
        } else if v.link.contains('_') {
            json!({"r": 0.85, "g": 0.45, "b": 0.1, "a": 1.0})
        } else {
            json!({"r": 0.3, "g": 0.45, "b": 0.7, "a": 1.0})
        };
        let e = by_link.entry(v.link.as_str()).or_default();
        match v.shape {
            VisualShape::Box { size } => e.0.push(json!({"pose": pose, "size": {"x": size[0], "y": size[1], "z": size[2]}, "color": color})),
            VisualShape::Cylinder { radius, length } => e.1.push(json!({"pose": pose, "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": length}, "bottom_scale": 1.0, "top_scale": 1.0, "color": color})),
            VisualShape::Sphere { radius } => e.2.push(json!({"pose": pose, "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": 2.0 * radius}, "color": color})),
        }
    }
    let entities: Vec<Value> = by_link
        .into_iter()
        .map(|(link, (cubes, cylinders, spheres))| {
            json!({"timestamp": time(t), "frame_id": link, "id": format!("robot/{link}"), "lifetime": {"sec": 0, "nsec": 0},
                   "frame_locked": true, "metadata": [], "arrows": [], "cubes": cubes, "spheres": spheres, "cylinders": cylinders,
                   "lines": [], "triangles": [], "texts": [], "models": []})
        })
        .collect();
    json!({"deletions": [], "entities": entities})
}

/// Writes one run to MCAP.
pub struct Recorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    every: u64,
    ticks: u64,
    last_written: bool,
    model: RobotModel,
    urdf_sent: bool,
    urdf: String,
    plan: Option<(argos_to::trot::Plan, Vector3<f64>)>,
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
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(256 * 1024))
            .profile("")
            .library(format!("argos {}", env!("CARGO_PKG_VERSION")));
        let mut writer = opts.create(w)?;
        let mut schema_ids = BTreeMap::new();
        for (name, schema) in schemas() {
            let id = writer.add_schema(name, "jsonschema", schema.to_string().as_bytes())?;
            schema_ids.insert(name, id);
        }
        let mut channels = BTreeMap::new();
        for (topic, schema) in CHANNELS {
            let id = writer.add_channel(schema_ids[schema], topic, "json", &BTreeMap::new())?;
            channels.insert(topic, id);
        }
        let mut meta = BTreeMap::new();
        meta.insert("sim_config_toml".to_string(), sim.config().to_toml_string());
        meta.insert("controller".to_string(), controller.to_string());
        meta.insert("robot".to_string(), sim.model().name.clone());
        meta.insert(
            "argos_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        writer.write_metadata(&mcap::records::Metadata {
            name: "argos.config".into(),
            metadata: meta,
        })?;
        writer.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "argos.urdf".into(),
            media_type: "application/xml".into(),
            data: std::borrow::Cow::Borrowed(urdf.as_bytes()),
        })?;
        let period = sim.config().control_period;
        let every = if rate_hz.is_finite() && rate_hz > 0.0 {
            (1.0 / (rate_hz * period)).round().max(1.0) as u64
        } else {
            1
        };
        Ok(Recorder {
            writer,
            channels,
            sequence: 0,
            every,
            ticks: 0,
            last_written: false,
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
        let ns = (t * 1e9).round() as u64;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .write_to_known_channel(&header, msg.to_string().as_bytes())?;
        Ok(())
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
            modes[leg.name()] = json!(mode_name(tel.leg_mode[i]));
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

    /// Writes the summary (a [`crate::scenario::RunSummary`] or any JSON-serialisable value with at least a
    /// `stop` field) and closes the file.
    pub fn finish(mut self, summary: &impl serde::Serialize) -> Result<(), RecordError> {
        let mut meta = BTreeMap::new();
        meta.insert(
            "summary_json".to_string(),
            serde_json::to_string(summary).expect("summary serialises"),
        );
        self.writer.write_metadata(&mcap::records::Metadata {
            name: "argos.summary".into(),
            metadata: meta,
        })?;
        self.writer.finish()?;
        Ok(())
    }
}

/// A recorded run, channel by channel as arrays (one row per recorded control period).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct RunData {
    /// Time of each row \[s\].
    pub t: Vec<f64>,
    /// Joint angles \[rad\].
    pub q: Vec<[f64; NUM_JOINTS]>,
    /// Joint speeds \[rad/s\].
    pub qd: Vec<[f64; NUM_JOINTS]>,
    /// Applied joint torques \[N m\].
    pub tau: Vec<[f64; NUM_JOINTS]>,
    /// Commanded angles \[rad\].
    pub q_des: Vec<[f64; NUM_JOINTS]>,
    /// Commanded speeds \[rad/s\].
    pub qd_des: Vec<[f64; NUM_JOINTS]>,
    /// Commanded position gains.
    pub kp: Vec<[f64; NUM_JOINTS]>,
    /// Commanded velocity gains.
    pub kd: Vec<[f64; NUM_JOINTS]>,
    /// Commanded feed-forward torques \[N m\].
    pub tau_ff: Vec<[f64; NUM_JOINTS]>,
    /// Trunk position \[m\].
    pub base_position: Vec<[f64; 3]>,
    /// Trunk orientation quaternion (w, x, y, z).
    pub base_orientation: Vec<[f64; 4]>,
    /// Trunk roll, pitch, yaw \[rad\].
    pub base_euler: Vec<[f64; 3]>,
    /// Trunk linear velocity \[m/s\].
    pub base_linear_velocity: Vec<[f64; 3]>,
    /// Trunk angular velocity \[rad/s\].
    pub base_angular_velocity: Vec<[f64; 3]>,
    /// Foot forces \[N\].
    pub foot_forces: Vec<[[f64; 3]; NUM_LEGS]>,
    /// Foot contact flags.
    pub contact: Vec<[bool; NUM_LEGS]>,
    /// Foot positions \[m\].
    pub foot_positions: Vec<[[f64; 3]; NUM_LEGS]>,
    /// Controller rows (empty for controllers without telemetry), one per recorded period:
    /// time \[s\].
    pub controller_t: Vec<f64>,
    /// Stride phase of each leg.
    pub stride_phase: Vec<[f64; NUM_LEGS]>,
    /// Leg modes: 0 swing, 1 stance (force control), 2 contact-loss recovery.
    pub leg_mode: Vec<[u8; NUM_LEGS]>,
    /// Desired CoM \[m\].
    pub desired_com: Vec<[f64; 3]>,
    /// Measured CoM \[m\].
    pub com: Vec<[f64; 3]>,
    /// Virtual wrench (force \[N\], torque \[N m\]).
    pub wrench: Vec<[f64; 6]>,
    /// QP foot forces \[N\].
    pub qp_forces: Vec<[[f64; 3]; NUM_LEGS]>,
    /// Foothold targets \[m\].
    pub footholds: Vec<[[f64; 3]; NUM_LEGS]>,
    /// QP solve time \[s\] (NaN where no QP ran).
    pub qp_solve_time: Vec<f64>,
    /// Desired trunk roll, pitch, yaw \[rad\] (controller rows).
    pub desired_euler: Vec<[f64; 3]>,
    /// Desired CoM velocity \[m/s\] (controller rows).
    pub desired_velocity: Vec<[f64; 3]>,
    /// Plan rows (`/plan`, a tracked or a stand-alone plan), world frame: time \[s\].
    pub plan_t: Vec<f64>,
    /// Planned CoM \[m\].
    pub plan_com: Vec<[f64; 3]>,
    /// Planned CoM velocity \[m/s\].
    pub plan_velocity: Vec<[f64; 3]>,
    /// Planned roll, pitch, yaw \[rad\].
    pub plan_euler: Vec<[f64; 3]>,
    /// Planned foot positions \[m\].
    pub plan_feet: Vec<[[f64; 3]; NUM_LEGS]>,
    /// Planned foot forces \[N\].
    pub plan_forces: Vec<[[f64; 3]; NUM_LEGS]>,
    /// Planned contact flags.
    pub plan_contact: Vec<[bool; NUM_LEGS]>,
    /// The simulator configuration (TOML) the run used.
    pub config_toml: String,
    /// The URDF of the simulated robot (`/robot_description`; empty for a plan alone).
    pub robot_description: String,
    /// The run summary, if the file was finished.
    pub summary: Option<Value>,
}

fn num(v: &Value, what: &str) -> Result<f64, RecordError> {
    v.as_f64()
        .ok_or_else(|| RecordError::Format(format!("{what} is not a number")))
}

fn xyz(v: &Value, what: &str) -> Result<[f64; 3], RecordError> {
    Ok([
        num(&v["x"], what)?,
        num(&v["y"], what)?,
        num(&v["z"], what)?,
    ])
}

/// Per-leg x/y/z objects (`{"FL": {"x":…}, …}`) as arrays.
fn legs_xyz(v: &Value, what: &str) -> Result<[[f64; 3]; NUM_LEGS], RecordError> {
    let mut out = [[0.0; 3]; NUM_LEGS];
    for (i, leg) in LegId::ALL.iter().enumerate() {
        out[i] = xyz(&v[leg.name()], what)?;
    }
    Ok(out)
}

fn collect(
    channels: &BTreeMap<u16, String>,
    run: &mut RunData,
    base_rows: &mut Vec<Value>,
    foot_rows: &mut Vec<Value>,
    channel_id: u16,
    data: &[u8],
) -> Result<(), RecordError> {
    let Some(topic) = channels.get(&channel_id) else {
        return Ok(());
    };
    let v: Value = serde_json::from_slice(data).map_err(|e| RecordError::Format(e.to_string()))?;
    match topic.as_str() {
        "/joints" => {
            run.t.push(num(&v["t"], "t")?);
            let mut rows = [[0.0; NUM_JOINTS]; 8];
            for j in 0..NUM_JOINTS {
                let jv = &v[JointId::from_index(j).unwrap().to_string()];
                for (k, key) in ["q", "qd", "tau", "q_des", "qd_des", "kp", "kd", "tau_ff"]
                    .iter()
                    .enumerate()
                {
                    rows[k][j] = num(&jv[key], key)?;
                }
            }
            run.q.push(rows[0]);
            run.qd.push(rows[1]);
            run.tau.push(rows[2]);
            run.q_des.push(rows[3]);
            run.qd_des.push(rows[4]);
            run.kp.push(rows[5]);
            run.kd.push(rows[6]);
            run.tau_ff.push(rows[7]);
        }
        "/base" => base_rows.push(v),
        "/robot_description" => {
            run.robot_description = v["data"].as_str().unwrap_or_default().to_string()
        }
        "/feet" => foot_rows.push(v),
        "/controller" => {
            let legs3 = |key: &str| legs_xyz(&v[key], key);
            let mut phase = [0.0; NUM_LEGS];
            let mut mode = [0u8; NUM_LEGS];
            for (i, leg) in LegId::ALL.iter().enumerate() {
                phase[i] = num(&v["stride_phase"][leg.name()], "stride_phase")?;
                mode[i] = match v["leg_mode"][leg.name()].as_str() {
                    Some("swing") => 0,
                    Some("stance") => 1,
                    Some("recovery") => 2,
                    other => return Err(RecordError::Format(format!("leg mode {other:?}"))),
                };
            }
            let f = xyz(&v["wrench"]["force"], "wrench")?;
            let tq = xyz(&v["wrench"]["torque"], "wrench")?;
            run.controller_t.push(num(&v["t"], "t")?);
            run.stride_phase.push(phase);
            run.leg_mode.push(mode);
            run.desired_com.push(xyz(&v["desired_com"], "desired_com")?);
            run.com.push(xyz(&v["com"], "com")?);
            run.wrench.push([f[0], f[1], f[2], tq[0], tq[1], tq[2]]);
            run.qp_forces.push(legs3("qp_forces")?);
            run.footholds.push(legs3("footholds")?);
            run.qp_solve_time
                .push(v["qp"]["solve_time"].as_f64().unwrap_or(f64::NAN));
            run.desired_euler
                .push(xyz(&v["desired_euler"], "desired_euler")?);
            run.desired_velocity
                .push(xyz(&v["desired_velocity"], "desired_velocity")?);
        }
        "/plan" => {
            let legs3 = |key: &str| legs_xyz(&v[key], key);
            let mut contact = [false; NUM_LEGS];
            for (i, leg) in LegId::ALL.iter().enumerate() {
                contact[i] = v["contact"][leg.name()]
                    .as_bool()
                    .ok_or_else(|| RecordError::Format("plan contact is not a bool".into()))?;
            }
            let e = &v["euler"];
            run.plan_t.push(num(&v["t"], "t")?);
            run.plan_com.push(xyz(&v["com"], "com")?);
            run.plan_velocity.push(xyz(&v["velocity"], "velocity")?);
            run.plan_euler.push([
                num(&e["roll"], "roll")?,
                num(&e["pitch"], "pitch")?,
                num(&e["yaw"], "yaw")?,
            ]);
            run.plan_feet.push(legs3("feet")?);
            run.plan_forces.push(legs3("forces")?);
            run.plan_contact.push(contact);
        }
        _ => {}
    }
    Ok(())
}

/// Reads a run written by [`Recorder`]. A file cut short (the process was killed) is read up to
/// its last complete record; `summary` is then `None`.
pub fn read_run(path: &Path) -> Result<RunData, RecordError> {
    let bytes = std::fs::read(path).map_err(|e| RecordError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let mut run = RunData::default();
    let mut base_rows = Vec::new();
    let mut foot_rows = Vec::new();
    let mut channels: BTreeMap<u16, String> = BTreeMap::new();
    let reader = mcap::read::LinearReader::new_with_options(
        &bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    )?;
    let mut chunk_err = None;
    for record in reader {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                chunk_err = Some(e);
                break;
            }
        };
        match record {
            mcap::records::Record::Channel(c) => {
                channels.insert(c.id, c.topic.clone());
            }
            mcap::records::Record::Message { header, data } => collect(
                &channels,
                &mut run,
                &mut base_rows,
                &mut foot_rows,
                header.channel_id,
                &data,
            )?,
            mcap::records::Record::Chunk { header, data } => {
                let chunk = mcap::read::ChunkReader::new(header, &data);
                match chunk {
                    Ok(records) => {
                        for r in records {
                            match r {
                                Ok(mcap::records::Record::Channel(c)) => {
                                    channels.insert(c.id, c.topic.clone());
                                }
                                Ok(mcap::records::Record::Message { header, data }) => collect(
                                    &channels,
                                    &mut run,
                                    &mut base_rows,
                                    &mut foot_rows,
                                    header.channel_id,
                                    &data,
                                )?,
                                Ok(_) => {}
                                Err(e) => {
                                    chunk_err = Some(e);
                                    break;
                                }
                            }
                        }
                    }
                    Err(e) => chunk_err = Some(e),
                }
            }
            mcap::records::Record::Metadata(m) => match m.name.as_str() {
                "argos.config" => {
                    run.config_toml = m
                        .metadata
                        .get("sim_config_toml")
                        .cloned()
                        .unwrap_or_default()
                }
                "argos.summary" => {
                    let s = m.metadata.get("summary_json").cloned().unwrap_or_default();
                    run.summary = Some(
                        serde_json::from_str(&s).map_err(|e| RecordError::Format(e.to_string()))?,
                    );
                }
                _ => {}
            },
            _ => {}
        }
        if chunk_err.is_some() {
            break;
        }
    }
    if run.t.is_empty() && run.plan_t.is_empty() && run.config_toml.is_empty() {
        return Err(RecordError::Format(match chunk_err {
            Some(e) => format!("no argos records ({e})"),
            None => "no argos records".into(),
        }));
    }
    for v in &base_rows {
        run.base_position.push(xyz(&v["position"], "position")?);
        let o = &v["orientation"];
        run.base_orientation.push([
            num(&o["w"], "w")?,
            num(&o["x"], "x")?,
            num(&o["y"], "y")?,
            num(&o["z"], "z")?,
        ]);
        let e = &v["euler"];
        run.base_euler.push([
            num(&e["roll"], "roll")?,
            num(&e["pitch"], "pitch")?,
            num(&e["yaw"], "yaw")?,
        ]);
        run.base_linear_velocity
            .push(xyz(&v["linear_velocity"], "linear_velocity")?);
        run.base_angular_velocity
            .push(xyz(&v["angular_velocity"], "angular_velocity")?);
    }
    for v in &foot_rows {
        let mut f = [[0.0; 3]; NUM_LEGS];
        let mut c = [false; NUM_LEGS];
        let mut p = [[0.0; 3]; NUM_LEGS];
        for (i, leg) in LegId::ALL.iter().enumerate() {
            let fv = &v[leg.name()];
            f[i] = xyz(&fv["force"], "force")?;
            p[i] = xyz(&fv["position"], "position")?;
            c[i] = fv["contact"]
                .as_bool()
                .ok_or_else(|| RecordError::Format("contact is not a bool".into()))?;
        }
        run.foot_forces.push(f);
        run.contact.push(c);
        run.foot_positions.push(p);
    }
    // Rows of the three channels are written together; a cut file may end between them.
    let n = run
        .t
        .len()
        .min(run.base_position.len())
        .min(run.foot_forces.len());
    run.t.truncate(n);
    for v in [
        &mut run.q,
        &mut run.qd,
        &mut run.tau,
        &mut run.q_des,
        &mut run.qd_des,
        &mut run.kp,
        &mut run.kd,
        &mut run.tau_ff,
    ] {
        v.truncate(n);
    }
    run.base_position.truncate(n);
    run.base_orientation.truncate(n);
    run.base_euler.truncate(n);
    run.base_linear_velocity.truncate(n);
    run.base_angular_velocity.truncate(n);
    run.foot_forces.truncate(n);
    run.contact.truncate(n);
    run.foot_positions.truncate(n);
    Ok(run)
}
