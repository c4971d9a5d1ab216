//! `assets/foxglove-layout.json`, the Foxglove layout for a recorded run: the mosaic tree and the
//! panel configs match one to one, and every topic, frame and message path the panels use exists
//! in a real recording (a framework 2 walk, decoded message by message) and in the channel's JSON
//! Schema, so renaming a recorded field or frame fails here instead of leaving an empty plot.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use argos::ctrl::WalkCommand;
use argos::kin::RobotModel;
use argos::record::{CHANNELS, schemas};
use argos::scenario::Flow;
use argos::walk::{WalkSetup, walk};
use serde_json::Value;

const LAYOUT: &str = include_str!("../assets/foxglove-layout.json");

/// Topics a walk does not write (they carry a plan: `optimize --out`, `--track`); their paths are
/// checked against the channel's schema alone.
const PLAN_TOPICS: [&str; 2] = ["/plan", "/plan_scene"];

/// Panel types the layout may use (Foxglove's built-in panels).
const PANEL_TYPES: [&str; 5] = ["3D", "Plot", "StateTransitions", "RawMessages", "Tab"];

fn layout() -> Value {
    serde_json::from_str(LAYOUT).expect("assets/foxglove-layout.json is valid JSON")
}

fn panel_type(id: &str) -> &str {
    id.split_once('!')
        .unwrap_or_else(|| panic!("panel id `{id}` is not `Type!name`"))
        .0
}

/// The panel ids at the leaves of a mosaic node (a panel id, or a split with `first`/`second`).
fn mosaic_leaves(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(split) => {
            let dir = split["direction"].as_str();
            assert!(
                matches!(dir, Some("row" | "column")),
                "mosaic split without direction row/column: {node}"
            );
            if let Some(p) = split.get("splitPercentage") {
                let p = p.as_f64().expect("splitPercentage is a number");
                assert!(p > 0.0 && p < 100.0, "splitPercentage {p}");
            }
            for side in ["first", "second"] {
                mosaic_leaves(
                    split
                        .get(side)
                        .unwrap_or_else(|| panic!("split without `{side}`: {node}")),
                    out,
                );
            }
        }
        _ => panic!("not a mosaic node: {node}"),
    }
}

/// Every panel of the layout: the root mosaic's leaves and, through Tab panels, their tabs'.
fn panels_in_tree(doc: &Value) -> Vec<String> {
    let configs = doc["configById"].as_object().unwrap();
    let mut found = Vec::new();
    let mut todo = Vec::new();
    mosaic_leaves(&doc["layout"], &mut todo);
    while let Some(id) = todo.pop() {
        if panel_type(&id) == "Tab" {
            let tab = configs
                .get(&id)
                .unwrap_or_else(|| panic!("`{id}` has no config"));
            let tabs = tab["tabs"].as_array().expect("Tab config has `tabs`");
            let active = tab["activeTabIdx"].as_i64().expect("activeTabIdx");
            assert!(
                active >= 0 && (active as usize) < tabs.len(),
                "{id}: activeTabIdx {active}"
            );
            for t in tabs {
                assert!(t["title"].is_string(), "{id}: a tab without title");
                mosaic_leaves(&t["layout"], &mut todo);
            }
        }
        found.push(id);
    }
    found
}

#[test]
fn every_panel_in_the_tree_has_a_config_and_every_config_is_in_the_tree() {
    let doc = layout();
    for key in ["configById", "globalVariables", "userNodes"] {
        assert!(doc[key].is_object(), "top-level `{key}` is an object");
    }
    assert!(!doc["layout"].is_null(), "top-level `layout`");
    let in_tree = panels_in_tree(&doc);
    let unique: BTreeSet<&String> = in_tree.iter().collect();
    assert_eq!(
        unique.len(),
        in_tree.len(),
        "a panel appears twice: {in_tree:?}"
    );
    let configs: BTreeSet<&String> = doc["configById"].as_object().unwrap().keys().collect();
    let missing: Vec<_> = unique.difference(&configs).collect();
    let orphans: Vec<_> = configs.difference(&unique).collect();
    assert!(missing.is_empty(), "panels without a config: {missing:?}");
    assert!(
        orphans.is_empty(),
        "configs of no panel in the tree: {orphans:?}"
    );
    for id in &in_tree {
        assert!(
            PANEL_TYPES.contains(&panel_type(id)),
            "unknown panel type in `{id}`"
        );
    }
    // The panels the README promises.
    let count = |t: &str| in_tree.iter().filter(|id| panel_type(id) == t).count();
    assert_eq!(count("3D"), 1);
    assert!(count("Plot") >= 8, "{in_tree:?}");
    assert!(count("StateTransitions") >= 1 && count("RawMessages") >= 1);
    // The 3D view is the left half of the root split.
    assert_eq!(doc["layout"]["direction"], "row");
    assert_eq!(doc["layout"]["first"], "3D!argos3d");
}

/// What a panel reads at a message path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Leaf {
    /// A plotted number.
    Number,
    /// A state (string or boolean) for StateTransitions.
    State,
    /// A whole message or sub-message (RawMessages).
    Any,
}

/// Every (panel, message path, what is read there) of the layout's Plot, StateTransitions and
/// RawMessages panels.
fn message_paths(doc: &Value) -> Vec<(String, String, Leaf)> {
    let mut out = Vec::new();
    for (id, cfg) in doc["configById"].as_object().unwrap() {
        let leaf = match panel_type(id) {
            "Plot" => Leaf::Number,
            "StateTransitions" => Leaf::State,
            "RawMessages" => {
                let p = cfg["topicPath"].as_str().expect("RawMessages topicPath");
                out.push((id.clone(), p.to_string(), Leaf::Any));
                continue;
            }
            _ => continue,
        };
        let paths = cfg["paths"]
            .as_array()
            .unwrap_or_else(|| panic!("{id}: paths"));
        assert!(!paths.is_empty(), "{id}: no paths");
        if leaf == Leaf::Number {
            assert_eq!(cfg["xAxisVal"], "timestamp", "{id}");
        }
        for p in paths {
            let value = p["value"].as_str().unwrap_or_else(|| panic!("{id}: {p}"));
            assert_eq!(p["enabled"], true, "{id}: {value} disabled");
            assert!(
                matches!(
                    p["timestampMethod"].as_str(),
                    Some("receiveTime" | "publishTime")
                ),
                "{id}: {value}: timestampMethod"
            );
            out.push((id.clone(), value.to_string(), leaf));
        }
    }
    out
}

/// `/feet.FL.force.z` → (`/feet`, [`FL`, `force`, `z`]). Only plain field access: no indices,
/// filters or modifiers.
fn split_path(path: &str) -> (&str, Vec<&str>) {
    assert!(
        path.starts_with('/'),
        "`{path}` does not start with a topic"
    );
    let (topic, fields) = match path.split_once('.') {
        Some((t, f)) => (t, f.split('.').collect()),
        None => (path, vec![]),
    };
    for f in &fields {
        assert!(
            !f.is_empty() && f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
            "`{path}`: field `{f}` is not a plain field name"
        );
    }
    (topic, fields)
}

fn resolve<'a>(msg: &'a Value, fields: &[&str]) -> Option<&'a Value> {
    fields.iter().try_fold(msg, |v, f| v.as_object()?.get(*f))
}

/// The schema node of `fields` inside a JSON Schema, through `properties`.
fn resolve_schema<'a>(schema: &'a Value, fields: &[&str]) -> Option<&'a Value> {
    fields
        .iter()
        .try_fold(schema, |s, f| s.get("properties")?.get(*f))
}

fn schema_types(node: &Value) -> Vec<&str> {
    match &node["type"] {
        Value::String(t) => vec![t.as_str()],
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
        _ => vec![],
    }
}

fn leaf_ok(v: &Value, leaf: Leaf) -> bool {
    match leaf {
        Leaf::Number => v.is_number(),
        Leaf::State => v.is_string() || v.is_boolean(),
        Leaf::Any => v.is_object(),
    }
}

fn schema_leaf_ok(node: &Value, leaf: Leaf) -> bool {
    let types = schema_types(node);
    match leaf {
        Leaf::Number => types.iter().any(|t| matches!(*t, "number" | "integer")),
        Leaf::State => types.iter().any(|t| matches!(*t, "string" | "boolean")),
        Leaf::Any => types.contains(&"object"),
    }
}

/// An MPC walk of `robot` (framework 2's leg layer: every framework-2 channel, and `/mpc`)
/// recorded to MCAP, decoded: topic → its JSON messages.
fn recorded_walk(robot: &str) -> BTreeMap<String, Vec<Value>> {
    let dir = std::env::temp_dir().join(format!("argos-foxglove-{robot}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join("walk.mcap");
    let model = RobotModel::named(robot).unwrap();
    // On the state estimate, so that `/estimate` is recorded beside the truth.
    let setup = WalkSetup::mpc_for(&model, WalkCommand::forward(0.4), 1.0)
        .unwrap()
        .estimated(argos::ctrl::EstimatorParams::default());
    let r = walk(&model, &setup, &model.urdf, Some(&path), 100.0, &mut |_| {
        Flow::Continue
    })
    .unwrap();
    assert_eq!(
        r.summary.stop,
        argos::scenario::StopReason::Completed,
        "{:?}",
        r.summary
    );
    let bytes = std::fs::read(&path).unwrap();
    let mut by_topic: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "json");
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        by_topic.entry(m.channel.topic.clone()).or_default().push(v);
    }
    let _ = std::fs::remove_dir_all(&dir);
    by_topic
}

#[test]
fn every_topic_frame_and_message_path_of_the_layout_is_in_a_recorded_run() {
    let doc = layout();
    let run = recorded_walk("argos");
    let schema_of: BTreeMap<&str, Value> = schemas().into_iter().collect();
    let channel_schema: BTreeMap<&str, &str> = CHANNELS.into_iter().collect();
    let schema_for = |topic: &str| -> &Value {
        let name = channel_schema
            .get(topic)
            .unwrap_or_else(|| panic!("`{topic}` is not a channel argos records"));
        &schema_of[name]
    };
    // Every topic argos records, except the plan's, has messages in a walk.
    for (topic, _) in CHANNELS {
        assert!(
            run.contains_key(topic) != PLAN_TOPICS.contains(&topic),
            "{topic}: present in a walk = {}",
            run.contains_key(topic)
        );
    }

    let uses = message_paths(&doc);
    assert!(uses.len() >= 30, "{} message paths", uses.len());
    let mut schema_only = BTreeSet::new();
    for (panel, path, leaf) in &uses {
        let (topic, fields) = split_path(path);
        // In the channel's JSON Schema (what Foxglove's path completion offers)...
        let node = resolve_schema(schema_for(topic), &fields)
            .unwrap_or_else(|| panic!("{panel}: `{path}` is not in the schema of {topic}"));
        assert!(
            schema_leaf_ok(node, *leaf),
            "{panel}: `{path}` has schema type {:?}, the panel wants {leaf:?}",
            schema_types(node)
        );
        // ...and in every recorded message of the topic.
        match run.get(topic) {
            Some(msgs) => {
                for (i, m) in msgs.iter().enumerate() {
                    let v = resolve(m, &fields).unwrap_or_else(|| {
                        panic!("{panel}: `{path}` is missing from message {i} of {topic}: {m}")
                    });
                    assert!(
                        leaf_ok(v, *leaf),
                        "{panel}: `{path}` is {v} in message {i}, the panel wants {leaf:?}"
                    );
                }
            }
            None => {
                assert!(
                    PLAN_TOPICS.contains(&topic),
                    "{panel}: no messages on {topic}"
                );
                schema_only.insert(topic);
            }
        }
    }
    // The plan's paths were checked (against the schema) too.
    assert!(schema_only.contains("/plan"), "no /plan path in the layout");

    // The 3D panel: its topics are recorded scene/transform channels, the ones the README names
    // are visible, its display frame is the trunk link and its grid lies in a frame on /tf.
    let three_d = &doc["configById"]["3D!argos3d"];
    let topics = three_d["topics"].as_object().unwrap();
    for (topic, settings) in topics {
        let schema = channel_schema
            .get(topic.as_str())
            .unwrap_or_else(|| panic!("3D topic `{topic}` is not recorded"));
        assert!(
            matches!(*schema, "foxglove.SceneUpdate" | "foxglove.FrameTransforms"),
            "3D topic {topic} has schema {schema}"
        );
        if !PLAN_TOPICS.contains(&topic.as_str()) {
            assert!(run.contains_key(topic.as_str()), "no messages on {topic}");
        }
        assert!(settings.is_object(), "{topic}: {settings}");
    }
    for topic in [
        "/tf",
        "/robot",
        "/contact_forces",
        "/controller_scene",
        "/plan_scene",
    ] {
        assert_eq!(
            topics.get(topic).map(|s| &s["visible"]),
            Some(&Value::Bool(true)),
            "3D: {topic} not visible"
        );
    }
    let mut frames = BTreeSet::new();
    for m in &run["/tf"] {
        for t in m["transforms"].as_array().unwrap() {
            frames.insert(t["parent_frame_id"].as_str().unwrap().to_string());
            frames.insert(t["child_frame_id"].as_str().unwrap().to_string());
        }
    }
    let follow = three_d["followTf"].as_str().expect("followTf");
    assert_eq!(follow, argos::record::TRUNK_FRAME);
    assert!(frames.contains(follow), "{follow} not on /tf: {frames:?}");
    assert!(matches!(
        three_d["followMode"].as_str(),
        Some("follow-pose" | "follow-position")
    ));
    for (name, layer) in three_d["layers"].as_object().unwrap() {
        if let Some(frame) = layer.get("frameId").and_then(Value::as_str) {
            assert!(
                frames.contains(frame),
                "layer {name}: frame {frame} not on /tf"
            );
        }
    }
    // The scenes' entities are in frames that exist too (the robot locked to its links).
    for topic in ["/robot", "/contact_forces", "/controller_scene"] {
        for m in &run[topic] {
            for e in m["entities"].as_array().unwrap() {
                let f = e["frame_id"].as_str().unwrap();
                assert!(frames.contains(f), "{topic}: entity in unknown frame {f}");
            }
        }
    }
}

#[test]
fn another_robot_is_drawn_in_its_own_link_frames_and_followed_by_the_layout() {
    // ANYmal C: its links are named LF_HIP, LF_THIGH, …, its trunk `base`.
    let run = recorded_walk("anymal_c");
    let mut frames = BTreeSet::new();
    for m in &run["/tf"] {
        for t in m["transforms"].as_array().unwrap() {
            frames.insert(t["child_frame_id"].as_str().unwrap().to_string());
        }
    }
    let follow = layout()["configById"]["3D!argos3d"]["followTf"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(frames.contains(&follow), "{follow} not on /tf: {frames:?}");
    let mut drawn = 0;
    for m in &run["/robot"] {
        for e in m["entities"].as_array().unwrap() {
            let f = e["frame_id"].as_str().unwrap();
            assert!(
                frames.contains(f),
                "/robot: entity in unknown frame {f}: {frames:?}"
            );
            drawn += 1;
        }
    }
    assert!(drawn > 4, "the robot is drawn ({drawn} entities)");
    let description = run["/robot_description"][0]["data"].as_str().unwrap();
    assert!(
        description.contains("<robot name=\"anymal\""),
        "/robot_description is its URDF"
    );
}

#[test]
fn the_layout_has_the_plots_the_docs_describe() {
    let doc = layout();
    let paths: BTreeSet<String> = message_paths(&doc).into_iter().map(|(_, p, _)| p).collect();
    let mut expected = vec![
        "/base.position.x".to_string(),
        "/controller.desired_velocity.x".into(),
        "/plan.velocity.x".into(),
        "/base.linear_velocity.x".into(),
        "/base.position.z".into(),
        "/base.euler.roll".into(),
        "/base.euler.pitch".into(),
        "/joints.FL_hip.q".into(),
        "/joints.FL_hip.q_des".into(),
        "/controller".into(),
    ];
    for leg in ["FL", "FR", "RL", "RR"] {
        expected.push(format!("/feet.{leg}.force.z"));
        expected.push(format!("/controller.qp_forces.{leg}.z"));
        expected.push(format!("/controller.leg_mode.{leg}"));
    }
    for j in ["abad", "hip", "knee"] {
        expected.push(format!("/joints.FL_{j}.tau"));
    }
    let missing: Vec<_> = expected.iter().filter(|p| !paths.contains(*p)).collect();
    assert!(missing.is_empty(), "the layout lacks {missing:?}");
}
