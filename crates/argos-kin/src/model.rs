//! The robot model, loaded from a URDF: trunk and four legs with their geometry, inertia and limits.
//!
//! The model is the only place where argos reads robot dimensions; nothing else repeats a mass or
//! a length. The leg structure argos's analytic kinematics rely on (thesis Table 2-5, in argos
//! axes) is checked when the URDF is loaded, so that the analytic formulas and the URDF cannot
//! describe different robots:
//!
//! ```text
//! trunk ──{L}_abad_joint (revolute, origin = hip position, no rotation, axis = ±x: + left, − right)
//!   └ {L}_abad ──{L}_hip_joint (revolute, origin (0, ±l3, 0), axis −y)
//!       └ {L}_thigh ──{L}_knee_joint (revolute, origin (0, 0, −l1), rpy (0, θ, 0), axis −y)
//!           └ {L}_calf ──{L}_foot_joint (fixed, origin (0, 0, −l2))
//!               └ {L}_foot (collision sphere of radius r at its origin)
//! ```

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use crate::error::{KinError, Result};
use crate::ids::{JOINTS_PER_LEG, LegId, LegJoint, NUM_JOINTS, NUM_LEGS};

/// The Argos URDF shipped with argos (`assets/argos.urdf`), embedded at compile time.
pub const ARGOS_URDF: &str = include_str!("../../../assets/argos.urdf");

/// Tolerance on the structural zeros of the leg chain (metres, radians, unit-axis components).
const STRUCTURE_TOL: f64 = 1e-9;

/// Mass properties of one rigid body, in its link frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inertial {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the link frame \[m\].
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, link-frame axes \[kg m²\].
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// A body with no mass.
    pub fn zero() -> Self {
        Inertial {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// This body seen from a frame in which the link frame has rotation `rot` and origin `origin`.
    pub fn transformed(&self, rot: &Matrix3<f64>, origin: &Vector3<f64>) -> Inertial {
        Inertial {
            mass: self.mass,
            com: origin + rot * self.com,
            inertia: rot * self.inertia * rot.transpose(),
        }
    }

    /// Inertia tensor about the point `p` (parallel-axis theorem).
    pub fn inertia_about(&self, p: &Vector3<f64>) -> Matrix3<f64> {
        let d = self.com - p;
        self.inertia + self.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
    }

    /// The rigid union of two bodies expressed in the same frame.
    pub fn combined(&self, other: &Inertial) -> Inertial {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertial::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        Inertial {
            mass,
            com,
            inertia: self.inertia_about(&com) + other.inertia_about(&com),
        }
    }
}

/// Limits of one revolute joint, from the URDF `<limit>` element.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower position limit \[rad\].
    pub lower: f64,
    /// Upper position limit \[rad\].
    pub upper: f64,
    /// Torque limit \[N m\] (symmetric, ±effort).
    pub effort: f64,
    /// Speed limit \[rad/s\].
    pub velocity: f64,
}

impl JointLimits {
    /// True if `q` lies within [lower, upper] (with a 1e-12 rad rounding margin).
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower - 1e-12 && q <= self.upper + 1e-12
    }
}

/// One leg: the geometry of thesis Table 2-3 / Table 2-5, its links' mass properties and limits.
///
/// All kinematic quantities of a leg are expressed in its **hip frame**: origin at the
/// abduction joint (the thesis's CS₀), axes parallel to the trunk frame (x forward, y left, z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegModel {
    /// Which leg.
    pub id: LegId,
    /// Abduction-joint origin (the hip frame's origin) in the trunk frame \[m\].
    pub hip_position: Vector3<f64>,
    /// Upper segment (thigh) length l₁, hip joint to knee joint \[m\].
    pub l1: f64,
    /// Lower segment (calf) length l₂, knee joint to foot centre \[m\].
    pub l2: f64,
    /// Roll segment length l₃, abduction axis to the hip joint, lateral \[m\].
    pub l3: f64,
    /// Knee offset θ: th2eq = th2 − θ (Appendix D's `theta`) \[rad\].
    pub knee_offset: f64,
    /// Foot sphere radius \[m\].
    pub foot_radius: f64,
    /// Joint limits in chain order (abad, hip, knee).
    pub limits: [JointLimits; JOINTS_PER_LEG],
    /// Link mass properties in their own link frames: abad (roll segment), thigh, calf (with foot).
    pub links: [Inertial; JOINTS_PER_LEG],
}

/// A primitive shape of a link's URDF `<visual>` (meshes are skipped).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum VisualShape {
    /// A box of the given edge lengths \[m\].
    Box {
        /// Edge lengths along the visual frame's x, y, z.
        size: [f64; 3],
    },
    /// A cylinder along the visual frame's z.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
}

/// One primitive visual of a link, for drawing the robot (e.g. in a Foxglove 3D panel).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkVisual {
    /// URDF link name (the frame it is drawn in).
    pub link: String,
    /// Origin of the shape in the link frame \[m\].
    pub xyz: [f64; 3],
    /// Orientation of the shape in the link frame, URDF roll-pitch-yaw \[rad\].
    pub rpy: [f64; 3],
    /// The shape.
    pub shape: VisualShape,
}

/// The whole robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotModel {
    /// URDF robot name.
    pub name: String,
    /// URDF name of the trunk (root) link.
    pub trunk_link: String,
    /// Trunk mass properties in the trunk frame (fixed children merged in).
    pub trunk: Inertial,
    /// The legs in order FL, FR, RL, RR.
    pub legs: [LegModel; NUM_LEGS],
    /// Primitive visuals of all links (for drawing only).
    pub visuals: Vec<LinkVisual>,
}

fn vec3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn rpy_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    // URDF rpy: fixed-axis roll, pitch, yaw = Rz(y) Ry(p) Rx(r), nalgebra's from_euler_angles.
    *Rotation3::from_euler_angles(v[0], v[1], v[2]).matrix()
}

fn all_finite(vals: &[f64]) -> bool {
    vals.iter().all(|v| v.is_finite())
}

fn geometry_err(element: &str, reason: impl Into<String>) -> KinError {
    KinError::UrdfGeometry {
        element: element.to_string(),
        reason: reason.into(),
    }
}

fn value_err(element: &str, reason: impl Into<String>) -> KinError {
    KinError::UrdfValue {
        element: element.to_string(),
        reason: reason.into(),
    }
}

fn inertial_of(link: &urdf_rs::Link) -> Result<Inertial> {
    let i = &link.inertial;
    let raw = [
        i.mass.value,
        i.inertia.ixx,
        i.inertia.ixy,
        i.inertia.ixz,
        i.inertia.iyy,
        i.inertia.iyz,
        i.inertia.izz,
        i.origin.xyz[0],
        i.origin.xyz[1],
        i.origin.xyz[2],
        i.origin.rpy[0],
        i.origin.rpy[1],
        i.origin.rpy[2],
    ];
    if !all_finite(&raw) {
        return Err(value_err(&link.name, "inertial contains NaN or infinity"));
    }
    if i.mass.value < 0.0 {
        return Err(value_err(
            &link.name,
            format!("negative mass {}", i.mass.value),
        ));
    }
    let t = &i.inertia;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if i.mass.value > 0.0 {
        let eig = local.symmetric_eigenvalues();
        if eig.iter().any(|&e| e <= 0.0) {
            return Err(value_err(
                &link.name,
                format!("inertia tensor is not positive definite (eigenvalues {eig:?})"),
            ));
        }
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let tol = 1e-9 * (a + b + c);
        if a + b < c - tol || a + c < b - tol || b + c < a - tol {
            return Err(value_err(
                &link.name,
                format!("principal moments {eig:?} violate the triangle inequality"),
            ));
        }
    }
    let rot = rpy_matrix(&vec3(&i.origin.rpy));
    Ok(Inertial {
        mass: i.mass.value,
        com: vec3(&i.origin.xyz),
        inertia: rot * local * rot.transpose(),
    })
}

struct UrdfIndex<'a> {
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    joints: HashMap<&'a str, &'a urdf_rs::Joint>,
    children_of: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
}

impl<'a> UrdfIndex<'a> {
    fn new(robot: &'a urdf_rs::Robot) -> Result<Self> {
        let mut links = HashMap::new();
        for l in &robot.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(geometry_err(&l.name, "link name appears twice"));
            }
        }
        let mut joints = HashMap::new();
        let mut children_of: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            if joints.insert(j.name.as_str(), j).is_some() {
                return Err(geometry_err(&j.name, "joint name appears twice"));
            }
            for end in [&j.parent.link, &j.child.link] {
                if !links.contains_key(end.as_str()) {
                    return Err(geometry_err(
                        &j.name,
                        format!("refers to unknown link `{end}`"),
                    ));
                }
            }
            children_of
                .entry(j.parent.link.as_str())
                .or_default()
                .push(j);
        }
        Ok(UrdfIndex {
            links,
            joints,
            children_of,
        })
    }

    fn root(&self, robot: &'a urdf_rs::Robot) -> Result<&'a str> {
        let children: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !children.contains(n))
            .collect();
        match roots.as_slice() {
            [one] => Ok(one),
            [] => Err(KinError::UrdfParse(
                "the URDF has no root link (a cycle?)".into(),
            )),
            many => Err(KinError::UrdfParse(format!(
                "the URDF has {} root links ({}); expected one trunk",
                many.len(),
                many.join(", ")
            ))),
        }
    }
}

fn expect_axis(joint: &urdf_rs::Joint, expected: Vector3<f64>, meaning: &str) -> Result<()> {
    let a = vec3(&joint.axis.xyz);
    if !all_finite(a.as_slice()) || a.norm() < 1e-12 {
        return Err(value_err(&joint.name, "axis is zero or not finite"));
    }
    if (a.normalize() - expected).norm() > STRUCTURE_TOL {
        return Err(geometry_err(
            &joint.name,
            format!(
                "axis must be [{} {} {}] ({meaning}), found [{} {} {}]",
                expected.x, expected.y, expected.z, a.x, a.y, a.z
            ),
        ));
    }
    Ok(())
}

fn expect_revolute(joint: &urdf_rs::Joint) -> Result<JointLimits> {
    if joint.joint_type != urdf_rs::JointType::Revolute {
        return Err(geometry_err(
            &joint.name,
            format!("must be a revolute joint, found {:?}", joint.joint_type),
        ));
    }
    let l = &joint.limit;
    if l.lower.is_nan() || l.upper.is_nan() || !l.effort.is_finite() || l.velocity.is_nan() {
        return Err(value_err(
            &joint.name,
            "limit contains NaN or infinite effort",
        ));
    }
    if l.lower >= l.upper {
        return Err(value_err(
            &joint.name,
            format!(
                "lower limit {} is not below upper limit {}",
                l.lower, l.upper
            ),
        ));
    }
    if l.effort <= 0.0 || l.velocity <= 0.0 {
        return Err(value_err(
            &joint.name,
            "effort and velocity limits must be positive",
        ));
    }
    Ok(JointLimits {
        lower: l.lower,
        upper: l.upper,
        effort: l.effort,
        velocity: l.velocity,
    })
}

fn origin_parts(joint: &urdf_rs::Joint) -> Result<(Vector3<f64>, Vector3<f64>)> {
    let xyz = vec3(&joint.origin.xyz);
    let rpy = vec3(&joint.origin.rpy);
    if !all_finite(xyz.as_slice()) || !all_finite(rpy.as_slice()) {
        return Err(value_err(&joint.name, "origin contains NaN or infinity"));
    }
    Ok((xyz, rpy))
}

fn small(v: f64) -> bool {
    v.abs() <= STRUCTURE_TOL
}

impl RobotModel {
    /// The Argos robot of the thesis, from the embedded `assets/argos.urdf`.
    pub fn argos() -> Result<RobotModel> {
        Self::from_urdf_str(ARGOS_URDF)
    }

    /// Loads a robot from a URDF file.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<RobotModel> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| KinError::UrdfIo {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text)
    }

    /// Loads a robot from URDF text, checking that it has the leg structure of the module docs.
    pub fn from_urdf_str(text: &str) -> Result<RobotModel> {
        let robot =
            urdf_rs::read_from_string(text).map_err(|e| KinError::UrdfParse(e.to_string()))?;
        let idx = UrdfIndex::new(&robot)?;
        // A missing leg joint is reported as such before it shows up as a second root link.
        for leg in LegId::ALL {
            for joint in ["abad", "hip", "knee", "foot"] {
                let name = format!("{leg}_{joint}_joint");
                if !idx.joints.contains_key(name.as_str()) {
                    return Err(KinError::UrdfMissingLeg {
                        leg,
                        what: format!("joint `{name}`"),
                    });
                }
            }
        }
        let root = idx.root(&robot)?;
        let legs_vec = LegId::ALL
            .iter()
            .map(|&leg| Self::leg_from_urdf(&idx, root, leg))
            .collect::<Result<Vec<_>>>()?;
        let legs: [LegModel; NUM_LEGS] = legs_vec.try_into().expect("exactly four legs were built");

        // Trunk: the root link plus any rigidly (fixed-joint) attached sub-tree that is not a leg.
        let mut trunk = inertial_of(idx.links[root])?;
        let leg_joints: Vec<String> = LegId::ALL
            .iter()
            .map(|l| format!("{}_{}_joint", l.name(), LegJoint::Abad.name()))
            .collect();
        let mut stack: Vec<(&str, Matrix3<f64>, Vector3<f64>)> =
            vec![(root, Matrix3::identity(), Vector3::zeros())];
        while let Some((link, rot, pos)) = stack.pop() {
            for j in idx
                .children_of
                .get(link)
                .map(|v| v.as_slice())
                .unwrap_or(&[])
            {
                if link == root && leg_joints.iter().any(|n| n == &j.name) {
                    continue;
                }
                if j.joint_type != urdf_rs::JointType::Fixed {
                    return Err(geometry_err(
                        &j.name,
                        "movable joint outside the four legs (argos models a trunk and four 3-DoF legs)",
                    ));
                }
                let (xyz, rpy) = origin_parts(j)?;
                let child_rot = rot * rpy_matrix(&rpy);
                let child_pos = pos + rot * xyz;
                let child = inertial_of(idx.links[j.child.link.as_str()])?;
                trunk = trunk.combined(&child.transformed(&child_rot, &child_pos));
                stack.push((j.child.link.as_str(), child_rot, child_pos));
            }
        }
        if trunk.mass <= 0.0 {
            return Err(value_err(root, "the trunk must have a positive mass"));
        }
        let visuals = robot
            .links
            .iter()
            .flat_map(|l| l.visual.iter().map(move |v| (l, v)))
            .filter_map(|(l, v)| {
                let shape = match &v.geometry {
                    urdf_rs::Geometry::Box { size } => VisualShape::Box {
                        size: [size[0], size[1], size[2]],
                    },
                    urdf_rs::Geometry::Cylinder { radius, length } => VisualShape::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Sphere { radius } => VisualShape::Sphere { radius: *radius },
                    _ => return None,
                };
                Some(LinkVisual {
                    link: l.name.clone(),
                    xyz: [v.origin.xyz[0], v.origin.xyz[1], v.origin.xyz[2]],
                    rpy: [v.origin.rpy[0], v.origin.rpy[1], v.origin.rpy[2]],
                    shape,
                })
            })
            .collect();
        Ok(RobotModel {
            name: robot.name.clone(),
            trunk_link: root.to_string(),
            trunk,
            legs,
            visuals,
        })
    }

    fn leg_from_urdf(idx: &UrdfIndex<'_>, root: &str, leg: LegId) -> Result<LegModel> {
        let s = leg.side_sign();
        let find = |name: String| -> Result<&urdf_rs::Joint> {
            idx.joints
                .get(name.as_str())
                .copied()
                .ok_or(KinError::UrdfMissingLeg {
                    leg,
                    what: format!("joint `{name}`"),
                })
        };
        let abad = find(format!("{leg}_abad_joint"))?;
        let hip = find(format!("{leg}_hip_joint"))?;
        let knee = find(format!("{leg}_knee_joint"))?;
        let foot = find(format!("{leg}_foot_joint"))?;

        // The chain must be connected in order.
        if abad.parent.link != root {
            return Err(geometry_err(
                &abad.name,
                format!(
                    "parent must be the trunk `{root}`, found `{}`",
                    abad.parent.link
                ),
            ));
        }
        for (prev, next) in [(abad, hip), (hip, knee), (knee, foot)] {
            if next.parent.link != prev.child.link {
                return Err(geometry_err(
                    &next.name,
                    format!(
                        "parent must be `{}` (child of {}), found `{}`",
                        prev.child.link, prev.name, next.parent.link
                    ),
                ));
            }
        }

        // Abduction: origin = hip position, no rotation, axis s·x.
        let lim_abad = expect_revolute(abad)?;
        let (hip_pos, rpy) = origin_parts(abad)?;
        if rpy.iter().any(|v| !small(*v)) {
            return Err(geometry_err(
                &abad.name,
                "origin must have rpy = 0 (hip frame parallel to the trunk)",
            ));
        }
        if (hip_pos.x > 0.0) != leg.is_front() || small(hip_pos.x) {
            return Err(geometry_err(
                &abad.name,
                format!(
                    "origin x = {} must be {} for a {} leg",
                    hip_pos.x,
                    if leg.is_front() { "> 0" } else { "< 0" },
                    if leg.is_front() { "front" } else { "rear" }
                ),
            ));
        }
        expect_axis(
            abad,
            Vector3::new(s, 0.0, 0.0),
            "+x for left legs, −x for right legs",
        )?;

        // Hip: origin (0, s·l3, 0), axis −y.
        let lim_hip = expect_revolute(hip)?;
        let (xyz, rpy) = origin_parts(hip)?;
        let l3 = s * xyz.y;
        if !small(xyz.x) || !small(xyz.z) || rpy.iter().any(|v| !small(*v)) || l3 <= 0.0 {
            return Err(geometry_err(
                &hip.name,
                format!(
                    "origin must be (0, {}l3, 0) with l3 > 0 and rpy = 0",
                    if s > 0.0 { "+" } else { "−" }
                ),
            ));
        }
        expect_axis(hip, Vector3::new(0.0, -1.0, 0.0), "−y")?;

        // Knee: origin (0, 0, −l1), rpy (0, θ, 0), axis −y.
        let lim_knee = expect_revolute(knee)?;
        let (xyz, rpy) = origin_parts(knee)?;
        let l1 = -xyz.z;
        if !small(xyz.x) || !small(xyz.y) || !small(rpy.x) || !small(rpy.z) || l1 <= 0.0 {
            return Err(geometry_err(
                &knee.name,
                "origin must be (0, 0, −l1) with l1 > 0 and rpy = (0, θ, 0)",
            ));
        }
        let knee_offset = rpy.y;
        expect_axis(knee, Vector3::new(0.0, -1.0, 0.0), "−y")?;

        // Foot: fixed, origin (0, 0, −l2).
        if foot.joint_type != urdf_rs::JointType::Fixed {
            return Err(geometry_err(&foot.name, "must be a fixed joint"));
        }
        let (xyz, rpy) = origin_parts(foot)?;
        let l2 = -xyz.z;
        if !small(xyz.x) || !small(xyz.y) || rpy.iter().any(|v| !small(*v)) || l2 <= 0.0 {
            return Err(geometry_err(
                &foot.name,
                "origin must be (0, 0, −l2) with l2 > 0 and rpy = 0",
            ));
        }
        let foot_link = idx.links[foot.child.link.as_str()];
        let foot_radius = foot_link
            .collision
            .iter()
            .find_map(|c| match c.geometry {
                urdf_rs::Geometry::Sphere { radius }
                    if vec3(&c.origin.xyz).norm() <= STRUCTURE_TOL =>
                {
                    Some(radius)
                }
                _ => None,
            })
            .ok_or_else(|| {
                geometry_err(
                    &foot_link.name,
                    "needs a collision sphere centred at the link origin",
                )
            })?;
        if !(foot_radius.is_finite() && foot_radius > 0.0) {
            return Err(value_err(&foot_link.name, "foot radius must be positive"));
        }

        let roll = inertial_of(idx.links[abad.child.link.as_str()])?;
        let thigh = inertial_of(idx.links[hip.child.link.as_str()])?;
        let calf = inertial_of(idx.links[knee.child.link.as_str()])?;
        let foot_inertial = inertial_of(foot_link)?;
        let calf = calf.combined(
            &foot_inertial.transformed(&Matrix3::identity(), &Vector3::new(0.0, 0.0, -l2)),
        );
        if idx.children_of.contains_key(foot_link.name.as_str()) {
            return Err(geometry_err(
                &foot_link.name,
                "the foot link must be the end of the leg",
            ));
        }
        for (link, j) in [
            (abad.child.link.as_str(), hip),
            (hip.child.link.as_str(), knee),
            (knee.child.link.as_str(), foot),
        ] {
            if idx.children_of.get(link).map(|c| c.len()).unwrap_or(0) != 1 {
                return Err(geometry_err(
                    link,
                    format!("must have exactly one child joint (`{}`)", j.name),
                ));
            }
        }
        for l in [&lim_abad, &lim_hip, &lim_knee] {
            if !(l.lower.is_finite() && l.upper.is_finite()) {
                return Err(value_err(
                    &leg.to_string(),
                    "leg joints need finite position limits",
                ));
            }
        }
        // The valid IK branch has th2eq = knee − θ in (0, π): the knee bends backward.
        if lim_knee.lower < knee_offset - STRUCTURE_TOL
            || lim_knee.upper > knee_offset + std::f64::consts::PI
        {
            return Err(value_err(
                &knee.name,
                format!(
                    "knee limits [{}, {}] must lie within [θ, θ + π] = [{}, {}] so that one IK branch is valid",
                    lim_knee.lower,
                    lim_knee.upper,
                    knee_offset,
                    knee_offset + std::f64::consts::PI
                ),
            ));
        }

        Ok(LegModel {
            id: leg,
            hip_position: hip_pos,
            l1,
            l2,
            l3,
            knee_offset,
            foot_radius,
            limits: [lim_abad, lim_hip, lim_knee],
            links: [roll, thigh, calf],
        })
    }

    /// The leg `leg`.
    pub fn leg(&self, leg: LegId) -> &LegModel {
        &self.legs[leg.index()]
    }

    /// Total mass \[kg\] (thesis Table 2-1: 52.96 kg).
    pub fn total_mass(&self) -> f64 {
        self.trunk.mass
            + self
                .legs
                .iter()
                .flat_map(|l| l.links.iter())
                .map(|i| i.mass)
                .sum::<f64>()
    }

    /// Joint limits of all 12 joints, index `3 * leg + joint`.
    pub fn joint_limits(&self) -> [JointLimits; NUM_JOINTS] {
        std::array::from_fn(|i| self.legs[i / JOINTS_PER_LEG].limits[i % JOINTS_PER_LEG])
    }
}
