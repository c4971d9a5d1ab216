//! The wire format of argos's MCAP files: the JSON Schema of every channel ([`schemas`],
//! [`CHANNELS`]; a plan alone's [`PLAN_CHANNELS`]; the two-link's [`two_link_schemas`] and
//! [`TWO_LINK_CHANNELS`]) and the builders of the messages (time stamps, vectors, quaternions,
//! force arrows, scene updates, the robot's visuals, a plan's `/plan` and `/plan_scene`
//! messages, the two-link's [`two_link_messages`]).

use std::collections::BTreeMap;

use argos_kin::{JointId, LegId, LinkVisual, NUM_JOINTS, NUM_LEGS, VisualShape};
use nalgebra::{UnitQuaternion, Vector3};
use serde_json::{Value, json};

use super::FORCE_ARROW_SCALE;

pub(crate) fn time(t: f64) -> Value {
    let ns = (t * 1e9).round() as u64;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

pub(crate) fn v3(v: &Vector3<f64>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

pub(crate) fn quat(q: &UnitQuaternion<f64>) -> Value {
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
        ("argos.BaseEstimate", estimate_schema()),
        ("argos.MpcPlan", mpc_schema()),
        (
            "argos.Imu",
            json!({"title": "argos.Imu", "type": "object", "properties": {
            "timestamp": time_schema(), "t": {"type": "number"}, "gyro": vec3_schema(), "accel": vec3_schema()},
            "required": ["timestamp", "t", "gyro", "accel"]}),
        ),
    ]
}

fn estimate_schema() -> Value {
    let count = json!({"type": "integer"});
    json!({"title": "argos.BaseEstimate", "type": "object", "properties": {
        "timestamp": time_schema(), "t": {"type": "number"}, "position": vec3_schema(), "orientation": quat_schema(),
        "euler": {"type": "object", "properties": {"roll": {"type": "number"}, "pitch": {"type": "number"}, "yaw": {"type": "number"}}, "required": ["roll", "pitch", "yaw"]},
        "linear_velocity": vec3_schema(), "angular_velocity": vec3_schema(), "gyro_bias": vec3_schema(),
        "position_sd": vec3_schema(), "velocity_sd": vec3_schema(),
        "foot_trust": per_leg_schema(json!({"type": "number"})),
        "slipping": per_leg_schema(json!({"type": "boolean"})),
        "faults": {"type": "object", "properties": {"imu_rejected": count, "imu_missing": count,
            "covariance_repairs": count, "slips": count, "update_failures": count}}
    }, "required": ["timestamp", "t", "position", "orientation", "euler", "linear_velocity", "angular_velocity",
        "position_sd", "velocity_sd", "foot_trust", "slipping", "faults"]})
}

fn mpc_schema() -> Value {
    let states = json!({"type": "array", "items": {"type": "object", "properties": {
        "com": vec3_schema(), "velocity": vec3_schema(), "euler": vec3_schema(), "angular_velocity": vec3_schema()},
        "required": ["com", "velocity", "euler", "angular_velocity"]}});
    let forces = json!({"type": "array", "items": per_leg_schema(vec3_schema())});
    json!({"title": "argos.MpcPlan", "type": "object", "properties": {
        "timestamp": time_schema(), "t": {"type": "number"}, "dt": {"type": "number"},
        "states": states, "forces": forces, "next": {"type": "object", "properties": {
            "com": vec3_schema(), "forces": per_leg_schema(vec3_schema())}}
    }, "required": ["timestamp", "t", "dt", "states", "forces", "next"]})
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

/// Topic → schema name of every channel argos writes.
pub const CHANNELS: [(&str, &str); 14] = [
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
    ("/imu", "argos.Imu"),
    ("/estimate", "argos.BaseEstimate"),
    ("/mpc", "argos.MpcPlan"),
];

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

pub(super) fn legs_v3(v: &[Vector3<f64>; NUM_LEGS]) -> Value {
    let mut o = json!({});
    for (i, leg) in LegId::ALL.iter().enumerate() {
        o[leg.name()] = v3(&v[i]);
    }
    o
}

pub(super) fn arrow(point: &Vector3<f64>, f: &Vector3<f64>, color: Value) -> Value {
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), f).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
    });
    let len = f.norm() / FORCE_ARROW_SCALE;
    json!({"pose": {"position": v3(point), "orientation": quat(&rot)},
        "shaft_length": 0.8 * len, "shaft_diameter": 0.02, "head_length": 0.2 * len, "head_diameter": 0.05,
        "color": color})
}

pub(super) fn scene(t: f64, id: &str, arrows: Vec<Value>, spheres: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": [{"timestamp": time(t), "frame_id": "world", "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [], "arrows": arrows, "cubes": [], "spheres": spheres,
        "cylinders": [], "lines": [], "triangles": [], "texts": [], "models": []}]})
}

pub(super) fn visual_entities(visuals: &[LinkVisual], t: f64) -> Value {
    // Per link: cubes, cylinders, spheres.
    type Shapes = (Vec<Value>, Vec<Value>, Vec<Value>);
    let mut by_link: BTreeMap<&str, Shapes> = BTreeMap::new();
    for v in visuals {
        let pose = json!({
            "position": {"x": v.xyz[0], "y": v.xyz[1], "z": v.xyz[2]},
            "orientation": quat(&v.orientation()),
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

/// Topic → schema name of a plan written alone (`argos optimize --out` without `--track`).
pub const PLAN_CHANNELS: [(&str, &str); 2] = [
    ("/plan", "argos.PlanState"),
    ("/plan_scene", "foxglove.SceneUpdate"),
];

/// Topic → schema name of a two-link trajectory (`argos two-link --out`).
pub const TWO_LINK_CHANNELS: [(&str, &str); 2] = [
    ("/two_link", "argos.TwoLinkState"),
    ("/two_link_scene", "foxglove.SceneUpdate"),
];

/// JSON Schemas of the two-link's channels, by schema name: `argos.TwoLinkState` and the
/// scene update (declared as an object only).
pub fn two_link_schemas() -> Vec<(&'static str, Value)> {
    vec![
        (
            "argos.TwoLinkState",
            json!({"title": "argos.TwoLinkState", "type": "object", "properties": {
            "t": {"type": "number"}, "q": {"type": "array", "items": {"type": "number"}},
            "qd": {"type": "array", "items": {"type": "number"}}, "u": {"type": "array", "items": {"type": "number"}}},
            "required": ["t", "q", "qd", "u"]}),
        ),
        (
            "foxglove.SceneUpdate",
            json!({"title": "foxglove.SceneUpdate", "type": "object"}),
        ),
    ]
}

/// The `/two_link` message (`argos.TwoLinkState`) and the `/two_link_scene` update of the
/// two-link at time `t` in state `x` = (q₁, q₂, q̇₁, q̇₂) with controls `u` (empty at a node
/// without one): the two links of lengths `links` as lines in the x-z plane, y = 0; q = 0
/// hangs down.
pub fn two_link_messages(t: f64, x: &[f64], u: &[f64], links: [f64; 2]) -> (Value, Value) {
    let [l1, l2] = links;
    let msg = json!({"t": t, "q": [x[0], x[1]], "qd": [x[2], x[3]], "u": u});
    // Elbow and tip: q measured from hanging down, in the x-z plane.
    let elbow = (l1 * x[0].sin(), -l1 * x[0].cos());
    let tip = (
        elbow.0 + l2 * (x[0] + x[1]).sin(),
        elbow.1 - l2 * (x[0] + x[1]).cos(),
    );
    let p = |x: f64, z: f64| json!({"x": x, "y": 0.0, "z": z});
    let scene = json!({"deletions": [], "entities": [{"timestamp": time(t),
        "frame_id": "world", "id": "two_link", "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [],
        "lines": [{"type": 0, "pose": {"position": p(0.0, 0.0), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "thickness": 0.03, "scale_invariant": false, "points": [p(0.0, 0.0), p(elbow.0, elbow.1), p(tip.0, tip.1)],
            "color": {"r": 0.2, "g": 0.4, "b": 1.0, "a": 1.0}, "colors": [], "indices": []}],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": []}]});
    (msg, scene)
}
