//! Reading MCAP back: [`read_run`] turns a file written by [`Recorder`](super::Recorder) (or a
//! plan written alone) into [`RunData`], channel by channel as arrays.

use std::collections::BTreeMap;
use std::path::Path;

use argos_kin::{JointId, LegId, NUM_JOINTS, NUM_LEGS};
use serde_json::Value;

use super::RecordError;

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
    /// State-estimate rows (`/estimate`, a run on the estimate; empty otherwise): time \[s\].
    pub estimate_t: Vec<f64>,
    /// Estimated trunk position \[m\].
    pub estimate_position: Vec<[f64; 3]>,
    /// Estimated trunk roll, pitch, yaw \[rad\].
    pub estimate_euler: Vec<[f64; 3]>,
    /// Estimated trunk velocity \[m/s\].
    pub estimate_linear_velocity: Vec<[f64; 3]>,
    /// Standard deviations of the estimated position \[m\].
    pub estimate_position_sd: Vec<[f64; 3]>,
    /// Standard deviations of the estimated velocity \[m/s\].
    pub estimate_velocity_sd: Vec<[f64; 3]>,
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
        "/estimate" => {
            let e = &v["euler"];
            run.estimate_t.push(num(&v["t"], "t")?);
            run.estimate_position.push(xyz(&v["position"], "position")?);
            run.estimate_euler.push([
                num(&e["roll"], "roll")?,
                num(&e["pitch"], "pitch")?,
                num(&e["yaw"], "yaw")?,
            ]);
            run.estimate_linear_velocity
                .push(xyz(&v["linear_velocity"], "linear_velocity")?);
            run.estimate_position_sd
                .push(xyz(&v["position_sd"], "position_sd")?);
            run.estimate_velocity_sd
                .push(xyz(&v["velocity_sd"], "velocity_sd")?);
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

/// Reads a run written by [`Recorder`](super::Recorder). A file cut short (the process was killed) is read up to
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
