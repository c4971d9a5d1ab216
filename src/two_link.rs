//! `argos two-link`: the swing-up benchmarks of thesis 3.6 solved by argos's NLP solver, with
//! the trajectory written as CSV and MCAP.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use argos_to::IpmOptions;
use argos_to::ocp::{FinalTime, Method};
use argos_to::two_link::{SwingUp, SwingUpResult};
use serde_json::json;

use crate::cli::CliError;
use crate::record::RecordError;

fn io_err(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The setup the CLI names: Table 3-1's setup 1 or 2, the method, free or fixed final time.
pub fn setup(method: Method, setup: u8, free_time: bool, segments: usize) -> SwingUp {
    let mut s = match setup {
        1 => SwingUp::setup1(method),
        _ => SwingUp::setup2(method, free_time),
    };
    if setup == 1 && !free_time {
        s.final_time = FinalTime::Fixed(4.0);
    }
    s.segments = segments;
    s
}

/// Solves it.
pub fn solve(s: &SwingUp) -> Result<SwingUpResult, CliError> {
    if s.segments == 0 {
        return Err(CliError::Nlp(
            "the transcription needs at least one segment".into(),
        ));
    }
    s.solve(&IpmOptions::default())
        .map_err(|e| CliError::Nlp(e.to_string()))
}

/// Writes the node trajectory as CSV: t, q1, q2, qd1, qd2, u1, u2.
pub fn write_csv(r: &SwingUpResult, path: &Path) -> Result<(), CliError> {
    let mut f = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let mut s = String::from("t,q1,q2,qd1,qd2,u1,u2\n");
    for k in 0..r.t.len() {
        let (x, u) = (&r.x[k], &r.u[k]);
        s.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.t[k], x[0], x[1], x[2], x[3], u[0], u[1]
        ));
    }
    f.write_all(s.as_bytes()).map_err(|e| io_err(path, e))
}

/// Writes the trajectory to MCAP: `/two_link` (`argos.TwoLinkState`: t, q, q̇, u per node) and
/// `/two_link_scene` (`foxglove.SceneUpdate`: the two links as lines, in the x-z plane, y = 0;
/// q = 0 hangs down), with the summary as metadata.
pub fn write_mcap(r: &SwingUpResult, path: &Path) -> Result<(), CliError> {
    let f = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let run = || -> Result<(), mcap::McapError> {
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(std::io::BufWriter::new(f))?;
        let state_schema = json!({"title": "argos.TwoLinkState", "type": "object", "properties": {
            "t": {"type": "number"}, "q": {"type": "array", "items": {"type": "number"}},
            "qd": {"type": "array", "items": {"type": "number"}}, "u": {"type": "array", "items": {"type": "number"}}},
            "required": ["t", "q", "qd", "u"]});
        let sid = w.add_schema(
            "argos.TwoLinkState",
            "jsonschema",
            state_schema.to_string().as_bytes(),
        )?;
        let scene_sid = w.add_schema(
            "foxglove.SceneUpdate",
            "jsonschema",
            json!({"title": "foxglove.SceneUpdate", "type": "object"})
                .to_string()
                .as_bytes(),
        )?;
        let c_state = w.add_channel(sid, "/two_link", "json", &BTreeMap::new())?;
        let c_scene = w.add_channel(scene_sid, "/two_link_scene", "json", &BTreeMap::new())?;
        let [l1, l2] = r.model.l;
        for k in 0..r.t.len() {
            let (x, u, t) = (&r.x[k], &r.u[k], r.t[k]);
            let ns = (t * 1e9).round() as u64;
            let header = |ch, seq| mcap::records::MessageHeader {
                channel_id: ch,
                sequence: seq,
                log_time: ns,
                publish_time: ns,
            };
            let msg = json!({"t": t, "q": [x[0], x[1]], "qd": [x[2], x[3]], "u": [u[0], u[1]]});
            w.write_to_known_channel(&header(c_state, 2 * k as u32), msg.to_string().as_bytes())?;
            // Elbow and tip: q measured from hanging down, in the x-z plane.
            let elbow = (l1 * x[0].sin(), -l1 * x[0].cos());
            let tip = (
                elbow.0 + l2 * (x[0] + x[1]).sin(),
                elbow.1 - l2 * (x[0] + x[1]).cos(),
            );
            let p = |x: f64, z: f64| json!({"x": x, "y": 0.0, "z": z});
            let scene = json!({"deletions": [], "entities": [{"timestamp": {"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000},
                "frame_id": "world", "id": "two_link", "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [],
                "lines": [{"type": 0, "pose": {"position": p(0.0, 0.0), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                    "thickness": 0.03, "scale_invariant": false, "points": [p(0.0, 0.0), p(elbow.0, elbow.1), p(tip.0, tip.1)],
                    "color": {"r": 0.2, "g": 0.4, "b": 1.0, "a": 1.0}, "colors": [], "indices": []}],
                "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": []}]});
            w.write_to_known_channel(
                &header(c_scene, 2 * k as u32 + 1),
                scene.to_string().as_bytes(),
            )?;
        }
        let mut meta = BTreeMap::new();
        meta.insert(
            "summary_json".to_string(),
            serde_json::to_string(&summary(r)).expect("serialisable"),
        );
        w.write_metadata(&mcap::records::Metadata {
            name: "argos.summary".into(),
            metadata: meta,
        })?;
        w.finish()?;
        Ok(())
    };
    run().map_err(|e| CliError::Record(RecordError::from(e)))
}

/// What `--json` prints: the setup, the solver's statistics and the final time.
pub fn summary(r: &SwingUpResult) -> serde_json::Value {
    let s = &r.solution;
    json!({
        "method": r.setup.method,
        "segments": r.setup.segments,
        "final_time_setting": r.setup.final_time,
        "objective_kind": r.setup.objective,
        "model": r.model,
        "status": s.status,
        "iterations": s.iterations,
        "objective": s.objective,
        "max_constraint_violation": s.max_violation,
        "final_time": r.t.last(),
        "solve_time": s.solve_time,
        "callback_time": s.callback_time,
        "linear_solver_time": s.linear_solver_time,
        "variables": s.x.len(),
        "constraints": s.constraints.len(),
    })
}
