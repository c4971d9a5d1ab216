//! The report's figures, one function each, in the order of the index: each draws what the
//! run has (simulated states, controller rows, a plan) or says why it is left out.

use std::path::{Path, PathBuf};

use argos_kin::{JointId, LegId, NUM_JOINTS, NUM_LEGS, RobotModel};
use nalgebra::Vector3;

use super::{Figure, ReportError};
use crate::plot::{
    LEG_COLORS, LIMIT, OTHER, Outline, PLANNED, Panel, SIMULATED, Series, write_grid, write_panels,
    write_xy,
};
use crate::record::RunData;

/// Which parts a run has: robot states, controller rows, a plan, a state estimate.
#[derive(Debug, Clone, Copy)]
pub(super) struct Has {
    sim: bool,
    ctrl: bool,
    plan: bool,
    estimate: bool,
}

impl Has {
    pub(super) fn of(run: &RunData) -> Self {
        Has {
            sim: !run.t.is_empty(),
            ctrl: !run.controller_t.is_empty(),
            plan: !run.plan_t.is_empty(),
            estimate: !run.estimate_t.is_empty(),
        }
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Time series of one scalar.
fn ts(t: &[f64], f: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    t.iter().enumerate().map(|(i, &t)| (t, f(i))).collect()
}

/// `com_position.png`: the controller's measured and desired CoM (or, without controller
/// rows, the simulated trunk origin) and the planned CoM.
pub(super) fn com_position(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    let panels: Vec<Panel> = AXES
        .iter()
        .enumerate()
        .map(|(k, axis)| {
            let mut p = Vec::new();
            if has.ctrl {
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
            } else if has.sim {
                p.push(Series::new(
                    "simulated trunk origin",
                    ts(&run.t, |i| run.base_position[i][k]),
                    SIMULATED,
                ));
            }
            if has.plan {
                p.push(Series::new(
                    "planned",
                    ts(&run.plan_t, |i| run.plan_com[i][k]),
                    PLANNED,
                ));
            }
            Panel {
                y_label: format!("CoM {axis} [m]"),
                series: p,
            }
        })
        .collect();
    w.panels(
        "com_position.png",
        "CoM position",
        "Fig. 4-4, 4-17, 4-35",
        &panels,
        1,
    )
}

/// `com_velocity.png`: the simulated trunk velocity, the controller's desired velocity (4-37)
/// and the planned one.
pub(super) fn com_velocity(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    let panels: Vec<Panel> = AXES
        .iter()
        .enumerate()
        .map(|(k, axis)| {
            let mut v = Vec::new();
            if has.sim {
                v.push(Series::new(
                    "simulated trunk",
                    ts(&run.t, |i| run.base_linear_velocity[i][k]),
                    SIMULATED,
                ));
            }
            if has.ctrl {
                v.push(Series::new(
                    "desired (4-37)",
                    ts(&run.controller_t, |i| run.desired_velocity[i][k]),
                    OTHER,
                ));
            }
            if has.plan {
                v.push(Series::new(
                    "planned",
                    ts(&run.plan_t, |i| run.plan_velocity[i][k]),
                    PLANNED,
                ));
            }
            Panel {
                y_label: format!("v_{axis} [m/s]"),
                series: v,
            }
        })
        .collect();
    w.panels(
        "com_velocity.png",
        "CoM velocity (world frame)",
        "Fig. 4-5, 4-18",
        &panels,
        1,
    )
}

/// `orientation.png`: simulated, desired and planned roll, pitch, yaw.
pub(super) fn orientation(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    let panels: Vec<Panel> = ["roll", "pitch", "yaw"]
        .iter()
        .enumerate()
        .map(|(k, angle)| {
            let mut o = Vec::new();
            if has.sim {
                o.push(Series::new(
                    "simulated",
                    ts(&run.t, |i| deg(run.base_euler[i][k])),
                    SIMULATED,
                ));
            }
            if has.ctrl {
                o.push(Series::new(
                    "desired",
                    ts(&run.controller_t, |i| deg(run.desired_euler[i][k])),
                    OTHER,
                ));
            }
            if has.plan {
                o.push(Series::new(
                    "planned",
                    ts(&run.plan_t, |i| deg(run.plan_euler[i][k])),
                    PLANNED,
                ));
            }
            Panel {
                y_label: format!("{angle} [deg]"),
                series: o,
            }
        })
        .collect();
    w.panels(
        "orientation.png",
        "Trunk orientation (Euler ZYX)",
        "Fig. 4-6, 4-20, 4-36",
        &panels,
        1,
    )
}

const JOINT_FIGURES: [&str; 3] = [
    "joint_angles.png",
    "joint_velocities.png",
    "joint_torques.png",
];

/// The name of joint `j` on a panel.
/// `estimate.png`: the state estimate the controller ran on against the simulator's truth:
/// velocity, height, roll and pitch, each with the estimate's ±2σ where it has one.
pub(super) fn estimate(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    const FILE: &str = "estimate.png";
    if !has.sim {
        w.skip(FILE, "no simulated run");
        return Ok(());
    }
    if !has.estimate {
        w.skip(
            FILE,
            "the run is on the simulator's truth (no state estimate)",
        );
        return Ok(());
    }
    let (te, tt) = (&run.estimate_t, &run.t);
    let mut panels = Vec::new();
    for (k, axis) in AXES.iter().enumerate() {
        panels.push(Panel {
            y_label: format!("v_{axis} [m/s]"),
            series: vec![
                Series::new(
                    "truth",
                    ts(tt, |i| run.base_linear_velocity[i][k]),
                    SIMULATED,
                ),
                Series::new(
                    "estimate",
                    ts(te, |i| run.estimate_linear_velocity[i][k]),
                    OTHER,
                ),
                Series::new(
                    "estimate + 2σ",
                    ts(te, |i| {
                        run.estimate_linear_velocity[i][k] + 2.0 * run.estimate_velocity_sd[i][k]
                    }),
                    LIMIT,
                ),
            ],
        });
    }
    panels.push(Panel {
        y_label: "trunk z [m]".into(),
        series: vec![
            Series::new("truth", ts(tt, |i| run.base_position[i][2]), SIMULATED),
            Series::new("estimate", ts(te, |i| run.estimate_position[i][2]), OTHER),
        ],
    });
    for (k, name) in [(0, "roll"), (1, "pitch")] {
        panels.push(Panel {
            y_label: format!("{name} [deg]"),
            series: vec![
                Series::new("truth", ts(tt, |i| deg(run.base_euler[i][k])), SIMULATED),
                Series::new("estimate", ts(te, |i| deg(run.estimate_euler[i][k])), OTHER),
            ],
        });
    }
    w.panels(
        FILE,
        "State estimate against the truth",
        "docs/estimation.md",
        &panels,
        2,
    )
}

fn joint_name(j: usize) -> String {
    JointId::from_index(j).map_or(format!("joint {j}"), |id| id.to_string())
}

/// `joint_angles.png`, `joint_velocities.png` and `joint_torques.png` (with the limits of
/// `model`), or why a run without robot states has none.
pub(super) fn joints(
    w: &mut Writer,
    run: &RunData,
    has: Has,
    model: Option<&RobotModel>,
) -> Result<(), ReportError> {
    if !has.sim {
        for f in JOINT_FIGURES {
            w.skip(f, "a plan alone has no joint states");
        }
        return Ok(());
    }
    joint_angles(w, run)?;
    joint_velocities(w, run)?;
    joint_torques(w, run, model)
}

/// `joint_angles.png`: per joint, desired vs actual angle.
fn joint_angles(w: &mut Writer, run: &RunData) -> Result<(), ReportError> {
    let panels: Vec<Panel> = (0..NUM_JOINTS)
        .map(|j| Panel {
            y_label: format!("{} [deg]", joint_name(j)),
            series: vec![
                Series::new("actual", ts(&run.t, |i| deg(run.q[i][j])), SIMULATED),
                Series::new("desired", ts(&run.t, |i| deg(run.q_des[i][j])), OTHER),
            ],
        })
        .collect();
    w.panels(
        JOINT_FIGURES[0],
        "Joint angles: desired vs actual",
        "Fig. 4-7, 4-22–4-24",
        &panels,
        3,
    )
}

/// `joint_velocities.png`: per joint, desired vs actual speed.
fn joint_velocities(w: &mut Writer, run: &RunData) -> Result<(), ReportError> {
    let panels: Vec<Panel> = (0..NUM_JOINTS)
        .map(|j| Panel {
            y_label: format!("{} [rad/s]", joint_name(j)),
            series: vec![
                Series::new("actual", ts(&run.t, |i| run.qd[i][j]), SIMULATED),
                Series::new("desired", ts(&run.t, |i| run.qd_des[i][j]), OTHER),
            ],
        })
        .collect();
    w.panels(
        JOINT_FIGURES[1],
        "Joint speeds: desired vs actual",
        "Fig. 4-25–4-27",
        &panels,
        3,
    )
}

/// `joint_torques.png`: per joint, applied and feed-forward torque and the URDF's limits.
fn joint_torques(
    w: &mut Writer,
    run: &RunData,
    model: Option<&RobotModel>,
) -> Result<(), ReportError> {
    let limits = model.map(|m| m.joint_limits());
    let panels: Vec<Panel> = (0..NUM_JOINTS)
        .map(|j| {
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
            Panel {
                y_label: format!("{} [N m]", joint_name(j)),
                series: s,
            }
        })
        .collect();
    w.panels(
        JOINT_FIGURES[2],
        "Joint torques (limits from the URDF)",
        "Fig. 4-8, 4-31, 4-40",
        &panels,
        3,
    )
}

/// `foot_trajectories.png`: per foot, height over forward position, simulated and planned.
pub(super) fn foot_trajectories(
    w: &mut Writer,
    run: &RunData,
    has: Has,
) -> Result<(), ReportError> {
    let panels: Vec<Panel> = LegId::ALL
        .iter()
        .enumerate()
        .map(|(l, leg)| {
            let mut s = Vec::new();
            if has.sim {
                s.push(Series::new(
                    "simulated",
                    run.foot_positions
                        .iter()
                        .map(|p| (p[l][0], p[l][2]))
                        .collect(),
                    SIMULATED,
                ));
            }
            if has.plan {
                s.push(Series::new(
                    "planned",
                    run.plan_feet.iter().map(|p| (p[l][0], p[l][2])).collect(),
                    PLANNED,
                ));
            }
            Panel {
                y_label: format!("{} foot z [m]", leg.name()),
                series: s,
            }
        })
        .collect();
    w.panels_x(
        "foot_trajectories.png",
        "Foot trajectories: height over forward position (world)",
        "Fig. 4-21, 4-38",
        "foot x [m]",
        &panels,
        2,
    )
}

/// `foot_forces.png`: per foot and axis, the measured, the QP's (virtual) and the planned
/// force.
pub(super) fn foot_forces(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    let mut panels = Vec::new();
    for (l, leg) in LegId::ALL.iter().enumerate() {
        for (k, axis) in AXES.iter().enumerate() {
            let mut s = Vec::new();
            if has.sim {
                s.push(Series::new(
                    "measured",
                    ts(&run.t, |i| run.foot_forces[i][l][k]),
                    SIMULATED,
                ));
            }
            if has.ctrl {
                s.push(Series::new(
                    "QP (virtual)",
                    ts(&run.controller_t, |i| run.qp_forces[i][l][k]),
                    OTHER,
                ));
            }
            if has.plan {
                s.push(Series::new(
                    "planned",
                    ts(&run.plan_t, |i| run.plan_forces[i][l][k]),
                    PLANNED,
                ));
            }
            panels.push(Panel {
                y_label: format!("{} f_{axis} [N]", leg.name()),
                series: s,
            });
        }
    }
    w.panels(
        "foot_forces.png",
        if has.ctrl {
            "Foot forces: measured vs QP (virtual)"
        } else {
            "Foot forces"
        },
        "Fig. 4-28, 4-39",
        &panels,
        3,
    )
}

/// `body_wrench.png`: the wrench of the measured foot forces about the CoM
/// ([`measured_wrench`]) beside the controller's virtual wrench (4-39).
pub(super) fn body_wrench(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    if !has.sim {
        w.skip("body_wrench.png", "a plan alone has no measured forces");
        return Ok(());
    }
    let actual = measured_wrench(run);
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
            if has.ctrl {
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
    )
}

/// `top_view.png`: the CoM path (simulated, or planned for a plan alone; planned beside a
/// tracked one) and, at each new set of stance feet, its support polygon, the CoM then and the
/// stance feet (Fig. 4-19).
pub(super) fn top_view(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    type Feet<'a> = &'a [[[f64; 3]; NUM_LEGS]];
    type Contacts<'a> = &'a [[bool; NUM_LEGS]];
    let (tt, com, feet, contact): (&[f64], Vec<[f64; 3]>, Feet, Contacts) = if has.sim {
        let com = if has.ctrl {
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
    let mut series = vec![Series::new(
        if has.sim {
            "CoM (simulated)"
        } else {
            "CoM (planned)"
        },
        com.iter().map(|c| (c[0], c[1])).collect(),
        SIMULATED,
    )];
    if has.sim && has.plan {
        series.push(Series::new(
            "CoM (planned)",
            run.plan_com.iter().map(|c| (c[0], c[1])).collect(),
            PLANNED,
        ));
    }
    let mut outlines = Vec::new();
    let mut points = Vec::new();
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
    )
}

/// `tracking_error.png`: planned minus simulated CoM of a tracked plan, or why there is none.
pub(super) fn tracking_error(w: &mut Writer, run: &RunData, has: Has) -> Result<(), ReportError> {
    const FILE: &str = "tracking_error.png";
    if !has.plan {
        w.skip(FILE, "no plan in the run");
        return Ok(());
    }
    if !has.sim {
        w.skip(FILE, "a plan alone: nothing tracked it");
        return Ok(());
    }
    let err: Vec<(f64, [f64; 3])> = run
        .plan_t
        .iter()
        .enumerate()
        .filter_map(|(i, &t)| {
            let k = nearest(&run.controller_t, t);
            (has.ctrl && (run.controller_t[k] - t).abs() < 0.01).then(|| {
                let d = Vector3::from(run.plan_com[i]) - Vector3::from(run.com[k]);
                (t, [d.x, d.y, d.z])
            })
        })
        .collect();
    if err.is_empty() {
        w.skip(FILE, "no controller CoM beside the plan");
        return Ok(());
    }
    let panels: Vec<Panel> = AXES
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
    w.panels(FILE, "Plan tracking error", "4.4.13", &panels, 1)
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

/// The support polygon (x, y) of the feet in contact, counter-clockwise
/// ([`argos_ctrl::gait::support_polygon_ccw`]).
fn support_polygon(feet: &[[f64; 3]; NUM_LEGS], contact: &[bool; NUM_LEGS]) -> Vec<(f64, f64)> {
    let xy = feet.map(|f| nalgebra::Vector2::new(f[0], f[1]));
    let (vertices, n) = argos_ctrl::gait::support_polygon_ccw(&xy, contact);
    vertices[..n].iter().map(|v| (v.x, v.y)).collect()
}

/// Writes the figures into the report directory and keeps the list of those written and
/// those left out.
pub(super) struct Writer {
    pub(super) dir: PathBuf,
    pub(super) title: String,
    pub(super) figures: Vec<Figure>,
    pub(super) skipped: Vec<(String, String)>,
}

impl Writer {
    /// A writer into `dir` with `title` on every figure.
    pub(super) fn new(dir: &Path, title: &str) -> Self {
        Writer {
            dir: dir.to_path_buf(),
            title: title.to_string(),
            figures: Vec::new(),
            skipped: Vec::new(),
        }
    }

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
