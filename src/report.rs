//! `argos report`: the thesis's figures from any recorded run, as PNGs, with an index.
//!
//! [`report`] reads an MCAP written by [`crate::record::Recorder`] (a walk of either framework, a
//! stand, a drop, a tracked plan) or by `argos optimize --out` (a plan alone) and writes, into a
//! directory:
//!
//! | file | content | thesis |
//! |---|---|---|
//! | `com_position.png` | CoM x, y, z: simulated, the controller's desired CoM, the plan | Fig. 4-4, 4-17, 4-35 |
//! | `com_velocity.png` | CoM velocity: simulated, commanded (4-37), planned | Fig. 4-5, 4-18 |
//! | `orientation.png` | roll, pitch, yaw: simulated, desired, planned | Fig. 4-6, 4-20, 4-36 |
//! | `joint_angles.png` | per joint, desired vs actual angle | Fig. 4-7, 4-22–4-24 |
//! | `joint_velocities.png` | per joint, desired vs actual speed | Fig. 4-25–4-27 |
//! | `joint_torques.png` | per joint, applied and feed-forward torque, the URDF's limits | Fig. 4-8, 4-31, 4-40 |
//! | `foot_trajectories.png` | per foot, height over forward position (world), planned feet | Fig. 4-21, 4-38 |
//! | `foot_forces.png` | per foot and axis, measured vs QP (virtual) vs planned force | Fig. 4-28, 4-39 |
//! | `body_wrench.png` | force and torque on the body about the CoM: the controller's virtual wrench (4-39) vs the wrench of the measured foot forces | Fig. 4-29, 4-30 |
//! | `top_view.png` | CoM path, footholds and the support polygons of the stance feet | Fig. 4-19 |
//! | `tracking_error.png` | planned minus simulated CoM (tracked plans) | 4.4.13 |
//!
//! Figures whose data the run does not have are left out and listed with the reason (e.g. a
//! plan alone has no joint angles; framework 1 has no QP forces, so its force figure shows the
//! measured forces only). `index.md` and `index.html` link the figures and show the run's
//! summary table.

use std::path::{Path, PathBuf};

use argos_kin::{JointId, LegId, NUM_JOINTS, NUM_LEGS, RobotModel};
use nalgebra::Vector3;
use serde_json::Value;
use thiserror::Error;

use crate::plot::{
    LEG_COLORS, LIMIT, OTHER, Outline, PLANNED, Panel, PlotError, SIMULATED, Series, write_grid,
    write_panels, write_xy,
};
use crate::record::{RecordError, RunData, read_run};

/// Why a report could not be made.
#[derive(Debug, Error)]
pub enum ReportError {
    /// The run file could not be read.
    #[error("cannot read the run: {0}")]
    Record(#[from] RecordError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The output directory or index could not be written.
    #[error("cannot write `{path}`: {message}")]
    Io {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
    /// The file holds neither robot states nor a plan.
    #[error("`{0}` has no robot states and no plan to plot")]
    Empty(String),
}

/// One written figure.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figure {
    /// The PNG's file name inside the report directory.
    pub file: String,
    /// What it shows.
    pub caption: String,
    /// The thesis figures it corresponds to.
    pub thesis: String,
}

/// What [`report`] wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    /// The report directory.
    pub dir: PathBuf,
    /// The figures written, in index order.
    pub figures: Vec<Figure>,
    /// Figures left out, with why.
    pub skipped: Vec<(String, String)>,
    /// The Markdown index.
    pub index_md: PathBuf,
    /// The HTML index.
    pub index_html: PathBuf,
    /// The title used on every figure.
    pub title: String,
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Time series of one scalar.
fn ts(t: &[f64], f: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    t.iter().enumerate().map(|(i, &t)| (t, f(i))).collect()
}

/// The run's title: the summary's controller and the file name.
fn default_title(run: &RunData, path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ctrl = run.summary.as_ref().and_then(|s| {
        s.get("controller")
            .and_then(Value::as_str)
            .map(str::to_string)
    });
    match ctrl {
        Some(c) => format!("{name} ({c})"),
        None if run.t.is_empty() => format!("{name} (plan)"),
        None => name,
    }
}

/// Writes the report of the run in `run_path` into `out_dir` (created if missing). `title`
/// defaults to the file name and the controller.
pub fn report(run_path: &Path, out_dir: &Path, title: Option<&str>) -> Result<Report, ReportError> {
    let run = read_run(run_path)?;
    if run.t.is_empty() && run.plan_t.is_empty() {
        return Err(ReportError::Empty(run_path.display().to_string()));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| ReportError::Io {
        path: out_dir.display().to_string(),
        message: e.to_string(),
    })?;
    let title = title.map_or_else(|| default_title(&run, run_path), str::to_string);
    let model = if run.robot_description.is_empty() {
        None
    } else {
        RobotModel::from_urdf_str(&run.robot_description).ok()
    };
    let model = match model {
        Some(m) => Some(m),
        None => RobotModel::argos().ok(),
    };
    let mut w = Writer {
        dir: out_dir.to_path_buf(),
        title: title.clone(),
        figures: Vec::new(),
        skipped: Vec::new(),
    };
    let has_sim = !run.t.is_empty();
    let has_ctrl = !run.controller_t.is_empty();
    let has_plan = !run.plan_t.is_empty();

    // CoM position, velocity, orientation.
    let mut pos = Vec::new();
    let mut vel = Vec::new();
    let mut ori = Vec::new();
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let mut p = Vec::new();
        let mut v = Vec::new();
        let mut o = Vec::new();
        if has_ctrl {
            p.push(Series::new(
                "simulated CoM",
                ts(&run.controller_t, |i| run.com[i][k]),
                SIMULATED,
            ));
            p.push(Series::new(
                "desired CoM (4-36)",
                ts(&run.controller_t, |i| run.desired_com[i][k]),
                OTHER,
            ));
            v.push(Series::new(
                "desired (4-37)",
                ts(&run.controller_t, |i| run.desired_velocity[i][k]),
                OTHER,
            ));
            o.push(Series::new(
                "desired",
                ts(&run.controller_t, |i| deg(run.desired_euler[i][k])),
                OTHER,
            ));
        } else if has_sim {
            p.push(Series::new(
                "simulated trunk origin",
                ts(&run.t, |i| run.base_position[i][k]),
                SIMULATED,
            ));
        }
        if has_sim {
            v.insert(
                0,
                Series::new(
                    "simulated trunk",
                    ts(&run.t, |i| run.base_linear_velocity[i][k]),
                    SIMULATED,
                ),
            );
            o.insert(
                0,
                Series::new(
                    "simulated",
                    ts(&run.t, |i| deg(run.base_euler[i][k])),
                    SIMULATED,
                ),
            );
        }
        if has_plan {
            p.push(Series::new(
                "planned",
                ts(&run.plan_t, |i| run.plan_com[i][k]),
                PLANNED,
            ));
            v.push(Series::new(
                "planned",
                ts(&run.plan_t, |i| run.plan_velocity[i][k]),
                PLANNED,
            ));
            o.push(Series::new(
                "planned",
                ts(&run.plan_t, |i| deg(run.plan_euler[i][k])),
                PLANNED,
            ));
        }
        pos.push(Panel {
            y_label: format!("CoM {axis} [m]"),
            series: p,
        });
        vel.push(Panel {
            y_label: format!("v_{axis} [m/s]"),
            series: v,
        });
        ori.push(Panel {
            y_label: format!("{} [deg]", ["roll", "pitch", "yaw"][k]),
            series: o,
        });
    }
    w.panels(
        "com_position.png",
        "CoM position",
        "Fig. 4-4, 4-17, 4-35",
        &pos,
        1,
    )?;
    w.panels(
        "com_velocity.png",
        "CoM velocity (world frame)",
        "Fig. 4-5, 4-18",
        &vel,
        1,
    )?;
    w.panels(
        "orientation.png",
        "Trunk orientation (Euler ZYX)",
        "Fig. 4-6, 4-20, 4-36",
        &ori,
        1,
    )?;

    // Joints.
    if has_sim {
        let name =
            |j: usize| JointId::from_index(j).map_or(format!("joint {j}"), |id| id.to_string());
        let limits = model.as_ref().map(|m| m.joint_limits());
        let mut angles = Vec::new();
        let mut speeds = Vec::new();
        let mut torques = Vec::new();
        for j in 0..NUM_JOINTS {
            angles.push(Panel {
                y_label: format!("{} [deg]", name(j)),
                series: vec![
                    Series::new("actual", ts(&run.t, |i| deg(run.q[i][j])), SIMULATED),
                    Series::new("desired", ts(&run.t, |i| deg(run.q_des[i][j])), OTHER),
                ],
            });
            speeds.push(Panel {
                y_label: format!("{} [rad/s]", name(j)),
                series: vec![
                    Series::new("actual", ts(&run.t, |i| run.qd[i][j]), SIMULATED),
                    Series::new("desired", ts(&run.t, |i| run.qd_des[i][j]), OTHER),
                ],
            });
            let mut s = vec![
                Series::new("applied", ts(&run.t, |i| run.tau[i][j]), SIMULATED),
                Series::new("feed-forward", ts(&run.t, |i| run.tau_ff[i][j]), OTHER),
            ];
            if let Some(l) = &limits {
                let (t0, t1) = (run.t[0], run.t[run.t.len() - 1]);
                let e = l[j].effort;
                s.push(Series::new("limit", vec![(t0, e), (t1, e)], LIMIT));
                s.push(Series::new("", vec![(t0, -e), (t1, -e)], LIMIT));
            }
            torques.push(Panel {
                y_label: format!("{} [N m]", name(j)),
                series: s,
            });
        }
        w.panels(
            "joint_angles.png",
            "Joint angles: desired vs actual",
            "Fig. 4-7, 4-22–4-24",
            &angles,
            3,
        )?;
        w.panels(
            "joint_velocities.png",
            "Joint speeds: desired vs actual",
            "Fig. 4-25–4-27",
            &speeds,
            3,
        )?;
        w.panels(
            "joint_torques.png",
            "Joint torques (limits from the URDF)",
            "Fig. 4-8, 4-31, 4-40",
            &torques,
            3,
        )?;
    } else {
        for f in [
            "joint_angles.png",
            "joint_velocities.png",
            "joint_torques.png",
        ] {
            w.skip(f, "a plan alone has no joint states");
        }
    }

    // Feet: height over forward position; forces.
    let mut feet = Vec::new();
    let mut forces = Vec::new();
    for (l, leg) in LegId::ALL.iter().enumerate() {
        let mut s = Vec::new();
        if has_sim {
            s.push(Series::new(
                "simulated",
                run.foot_positions
                    .iter()
                    .map(|p| (p[l][0], p[l][2]))
                    .collect(),
                SIMULATED,
            ));
        }
        if has_plan {
            s.push(Series::new(
                "planned",
                run.plan_feet.iter().map(|p| (p[l][0], p[l][2])).collect(),
                PLANNED,
            ));
        }
        feet.push(Panel {
            y_label: format!("{} foot z [m]", leg.name()),
            series: s,
        });
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let mut s = Vec::new();
            if has_sim {
                s.push(Series::new(
                    "measured",
                    ts(&run.t, |i| run.foot_forces[i][l][k]),
                    SIMULATED,
                ));
            }
            if has_ctrl {
                s.push(Series::new(
                    "QP (virtual)",
                    ts(&run.controller_t, |i| run.qp_forces[i][l][k]),
                    OTHER,
                ));
            }
            if has_plan {
                s.push(Series::new(
                    "planned",
                    ts(&run.plan_t, |i| run.plan_forces[i][l][k]),
                    PLANNED,
                ));
            }
            forces.push(Panel {
                y_label: format!("{} f_{axis} [N]", leg.name()),
                series: s,
            });
        }
    }
    w.panels_x(
        "foot_trajectories.png",
        "Foot trajectories: height over forward position (world)",
        "Fig. 4-21, 4-38",
        "foot x [m]",
        &feet,
        2,
    )?;
    w.panels(
        "foot_forces.png",
        if has_ctrl {
            "Foot forces: measured vs QP (virtual)"
        } else {
            "Foot forces"
        },
        "Fig. 4-28, 4-39",
        &forces,
        3,
    )?;

    // Body wrench about the CoM.
    if has_sim {
        let actual = measured_wrench(&run);
        let labels = [
            "F_x [N]",
            "F_y [N]",
            "F_z [N]",
            "τ_x [N m]",
            "τ_y [N m]",
            "τ_z [N m]",
        ];
        let panels: Vec<Panel> = (0..6)
            .map(|k| {
                let mut s = vec![Series::new(
                    "of the measured foot forces",
                    ts(&run.t, |i| actual[i][k]),
                    SIMULATED,
                )];
                if has_ctrl {
                    s.push(Series::new(
                        "virtual (4-39)",
                        ts(&run.controller_t, |i| run.wrench[i][k]),
                        OTHER,
                    ));
                }
                Panel {
                    y_label: labels[k].to_string(),
                    series: s,
                }
            })
            .collect();
        w.panels(
            "body_wrench.png",
            "Body wrench about the CoM (world frame)",
            "Fig. 4-29, 4-30",
            &panels,
            3,
        )?;
    } else {
        w.skip("body_wrench.png", "a plan alone has no measured forces");
    }

    // Top view with support polygons.
    {
        let mut series = Vec::new();
        let mut outlines = Vec::new();
        let mut points = Vec::new();
        type Feet<'a> = &'a [[[f64; 3]; NUM_LEGS]];
        type Contacts<'a> = &'a [[bool; NUM_LEGS]];
        let (tt, com, feet, contact): (&[f64], Vec<[f64; 3]>, Feet, Contacts) = if has_sim {
            let com = if has_ctrl {
                (0..run.t.len())
                    .map(|i| run.com[nearest(&run.controller_t, run.t[i])])
                    .collect()
            } else {
                run.base_position.clone()
            };
            (&run.t, com, &run.foot_positions, &run.contact)
        } else {
            (
                &run.plan_t,
                run.plan_com.clone(),
                &run.plan_feet,
                &run.plan_contact,
            )
        };
        series.push(Series::new(
            if has_sim {
                "CoM (simulated)"
            } else {
                "CoM (planned)"
            },
            com.iter().map(|c| (c[0], c[1])).collect(),
            SIMULATED,
        ));
        if has_sim && has_plan {
            series.push(Series::new(
                "CoM (planned)",
                run.plan_com.iter().map(|c| (c[0], c[1])).collect(),
                PLANNED,
            ));
        }
        // The support polygon of each new set of stance feet (Fig. 4-19), with the CoM then.
        let mut last: Option<[bool; NUM_LEGS]> = None;
        for i in 0..tt.len() {
            if last == Some(contact[i]) {
                continue;
            }
            last = Some(contact[i]);
            let corners: Vec<(f64, f64)> = support_polygon(&feet[i], &contact[i]);
            if corners.len() >= 2 {
                outlines.push(Outline {
                    corners,
                    color: LIMIT,
                });
            }
            points.push(((com[i][0], com[i][1]), plotters::style::BLACK));
            for l in 0..NUM_LEGS {
                if contact[i][l] {
                    points.push(((feet[i][l][0], feet[i][l][1]), LEG_COLORS[l]));
                }
            }
        }
        w.xy(
            "top_view.png",
            "Top view: CoM path, the support polygon of each new stance set (grey) with the CoM then (black), stance feet (FL red, FR blue, RL green, RR orange)",
            "Fig. 4-19",
            &series,
            &outlines,
            &points,
        )?;
    }

    // Tracking error.
    if has_sim && has_plan {
        let err: Vec<(f64, [f64; 3])> = run
            .plan_t
            .iter()
            .enumerate()
            .filter_map(|(i, &t)| {
                let k = nearest(&run.controller_t, t);
                (has_ctrl && (run.controller_t[k] - t).abs() < 0.01).then(|| {
                    let d = Vector3::from(run.plan_com[i]) - Vector3::from(run.com[k]);
                    (t, [d.x, d.y, d.z])
                })
            })
            .collect();
        if err.is_empty() {
            w.skip("tracking_error.png", "no controller CoM beside the plan");
        } else {
            let panels: Vec<Panel> = ["x", "y", "z"]
                .iter()
                .enumerate()
                .map(|(k, a)| Panel {
                    y_label: format!("planned − simulated CoM {a} [m]"),
                    series: vec![Series::new(
                        "error",
                        err.iter().map(|(t, d)| (*t, d[k])).collect(),
                        SIMULATED,
                    )],
                })
                .collect();
            w.panels(
                "tracking_error.png",
                "Plan tracking error",
                "4.4.13",
                &panels,
                1,
            )?;
        }
    } else if has_plan {
        w.skip("tracking_error.png", "a plan alone: nothing tracked it");
    } else {
        w.skip("tracking_error.png", "no plan in the run");
    }

    let (index_md, index_html) = write_index(&w, &run)?;
    Ok(Report {
        dir: w.dir,
        figures: w.figures,
        skipped: w.skipped,
        index_md,
        index_html,
        title,
    })
}

/// The wrench of the measured foot forces on the body at each robot state (world frame):
/// force Σ fᵢ \[N\] and torque Σ (pᵢ − c) × fᵢ \[N m\] about c, the controller's measured CoM
/// where the run has controller rows, else the trunk origin. In a stand it balances gravity
/// (F_z = m g); over a steady gait its mean does.
pub fn measured_wrench(run: &RunData) -> Vec<[f64; 6]> {
    let has_ctrl = !run.controller_t.is_empty();
    (0..run.t.len().min(run.foot_forces.len()))
        .map(|i| {
            let c = if has_ctrl {
                Vector3::from(run.com[nearest(&run.controller_t, run.t[i])])
            } else {
                Vector3::from(run.base_position[i])
            };
            let mut f = Vector3::zeros();
            let mut m = Vector3::zeros();
            for l in 0..NUM_LEGS {
                let fl = Vector3::from(run.foot_forces[i][l]);
                f += fl;
                m += (Vector3::from(run.foot_positions[i][l]) - c).cross(&fl);
            }
            [f.x, f.y, f.z, m.x, m.y, m.z]
        })
        .collect()
}

/// Index of the sample of `t` (sorted) nearest to `x`.
fn nearest(t: &[f64], x: f64) -> usize {
    match t.binary_search_by(|v| v.total_cmp(&x)) {
        Ok(i) => i,
        Err(0) => 0,
        Err(i) if i >= t.len() => t.len() - 1,
        Err(i) => {
            if (t[i] - x).abs() < (x - t[i - 1]).abs() {
                i
            } else {
                i - 1
            }
        }
    }
}

/// The convex hull (x, y) of the feet in contact, counter-clockwise.
fn support_polygon(feet: &[[f64; 3]; NUM_LEGS], contact: &[bool; NUM_LEGS]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = (0..NUM_LEGS)
        .filter(|&l| contact[l])
        .map(|l| (feet[l][0], feet[l][1]))
        .collect();
    if p.len() <= 2 {
        return p;
    }
    let c = p.iter().fold((0.0, 0.0), |a, q| (a.0 + q.0, a.1 + q.1));
    let c = (c.0 / p.len() as f64, c.1 / p.len() as f64);
    p.sort_by(|a, b| {
        let aa = (a.1 - c.1).atan2(a.0 - c.0);
        let bb = (b.1 - c.1).atan2(b.0 - c.0);
        aa.total_cmp(&bb)
    });
    p
}

struct Writer {
    dir: PathBuf,
    title: String,
    figures: Vec<Figure>,
    skipped: Vec<(String, String)>,
}

impl Writer {
    fn panels(
        &mut self,
        file: &str,
        caption: &str,
        thesis: &str,
        panels: &[Panel],
        cols: usize,
    ) -> Result<(), ReportError> {
        self.panels_x(file, caption, thesis, "t [s]", panels, cols)
    }

    fn panels_x(
        &mut self,
        file: &str,
        caption: &str,
        thesis: &str,
        x_label: &str,
        panels: &[Panel],
        cols: usize,
    ) -> Result<(), ReportError> {
        if panels
            .iter()
            .all(|p| p.series.iter().all(|s| s.points.is_empty()))
        {
            self.skip(file, "no data for it in the run");
            return Ok(());
        }
        let title = format!("{} — {}", self.title, caption);
        if cols == 1 {
            write_panels(&self.dir.join(file), &title, x_label, panels)?;
        } else {
            write_grid(&self.dir.join(file), &title, x_label, panels, cols)?;
        }
        self.done(file, caption, thesis);
        Ok(())
    }

    fn xy(
        &mut self,
        file: &str,
        caption: &str,
        thesis: &str,
        series: &[Series],
        outlines: &[Outline],
        points: &[((f64, f64), plotters::style::RGBColor)],
    ) -> Result<(), ReportError> {
        let title = format!("{} — top view", self.title);
        write_xy(
            &self.dir.join(file),
            &title,
            ("x [m]", "y [m]"),
            series,
            outlines,
            points,
        )?;
        self.done(file, caption, thesis);
        Ok(())
    }

    fn done(&mut self, file: &str, caption: &str, thesis: &str) {
        self.figures.push(Figure {
            file: file.to_string(),
            caption: caption.to_string(),
            thesis: thesis.to_string(),
        });
    }

    fn skip(&mut self, file: &str, why: &str) {
        self.skipped.push((file.to_string(), why.to_string()));
    }
}

/// The summary as (key, value) rows: nested objects flattened with dots, numbers with 4
/// significant digits, arrays of numbers in brackets.
pub fn summary_rows(summary: &Value) -> Vec<(String, String)> {
    fn fmt_num(x: f64) -> String {
        if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e5) {
            let s = format!("{x:.4}");
            let s = s.trim_end_matches('0').trim_end_matches('.');
            if s.is_empty() || s == "-" {
                "0".into()
            } else {
                s.to_string()
            }
        } else {
            format!("{x:.3e}")
        }
    }
    fn fmt(v: &Value) -> String {
        match v {
            Value::Number(n) => n.as_f64().map_or(n.to_string(), fmt_num),
            Value::Array(a) => format!("[{}]", a.iter().map(fmt).collect::<Vec<_>>().join(", ")),
            Value::String(s) => s.clone(),
            Value::Null => "–".into(),
            other => other.to_string(),
        }
    }
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
        match v {
            Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, v, out);
                }
            }
            other => out.push((prefix.to_string(), fmt(other))),
        }
    }
    let mut out = Vec::new();
    walk("", summary, &mut out);
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn write_index(w: &Writer, run: &RunData) -> Result<(PathBuf, PathBuf), ReportError> {
    let rows = run.summary.as_ref().map(summary_rows).unwrap_or_default();
    let mut md = format!("# {}\n\n", w.title);
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}td,th{{padding:2px 8px;text-align:left}}\
tr:nth-child(even){{background:#f3f3f3}}img{{max-width:100%;border:1px solid #ddd}}</style></head><body>\n<h1>{0}</h1>\n",
        html_escape(&w.title)
    );
    let span = |t: &[f64]| t.first().zip(t.last()).map(|(a, b)| b - a).unwrap_or(0.0);
    let facts = format!(
        "{} robot states over {:.2} s, {} controller rows, {} plan rows.",
        run.t.len(),
        span(&run.t),
        run.controller_t.len(),
        run.plan_t.len()
    );
    md.push_str(&format!("{facts}\n\n## Summary\n\n"));
    html.push_str(&format!("<p>{facts}</p>\n<h2>Summary</h2>\n"));
    if rows.is_empty() {
        md.push_str("The file has no summary (the run was cut short).\n\n");
        html.push_str("<p>The file has no summary (the run was cut short).</p>\n");
    } else {
        md.push_str("| quantity | value |\n|---|---|\n");
        html.push_str("<table><tr><th>quantity</th><th>value</th></tr>\n");
        for (k, v) in &rows {
            md.push_str(&format!("| `{k}` | {} |\n", v.replace('|', "\\|")));
            html.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td></tr>\n",
                html_escape(k),
                html_escape(v)
            ));
        }
        md.push('\n');
        html.push_str("</table>\n");
    }
    md.push_str("## Figures\n\n");
    html.push_str("<h2>Figures</h2>\n");
    for f in &w.figures {
        md.push_str(&format!(
            "### {} ({})\n\n![{}]({})\n\n",
            f.caption, f.thesis, f.caption, f.file
        ));
        html.push_str(&format!(
            "<h3>{} ({})</h3>\n<p><a href=\"{2}\"><img src=\"{2}\" alt=\"{0}\"></a></p>\n",
            html_escape(&f.caption),
            html_escape(&f.thesis),
            f.file
        ));
    }
    if !w.skipped.is_empty() {
        md.push_str("## Not drawn\n\n");
        html.push_str("<h2>Not drawn</h2>\n<ul>\n");
        for (f, why) in &w.skipped {
            md.push_str(&format!("- `{f}`: {why}\n"));
            html.push_str(&format!(
                "<li><code>{f}</code>: {}</li>\n",
                html_escape(why)
            ));
        }
        html.push_str("</ul>\n");
    }
    html.push_str("</body></html>\n");
    let md_path = w.dir.join("index.md");
    let html_path = w.dir.join("index.html");
    for (p, text) in [(&md_path, &md), (&html_path, &html)] {
        std::fs::write(p, text).map_err(|e| ReportError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok((md_path, html_path))
}
