//! Reading a quadruped from its URDF: the trunk and four legs found in the kinematic tree, not
//! from names.
//!
//! - The **trunk** is the root link (below a floating joint, if the URDF has one) with every link
//!   fixed to it; its frame is the root link's.
//! - A **leg** is a chain of movable joints leaving the trunk; there must be exactly four, each of
//!   three revolute joints (ab/ad, hip, knee in chain order), without branches. The links fixed
//!   to a joint's child link are folded into that moving body (mass and shapes).
//! - The **foot** is in the last body: the collision sphere farthest from the knee joint (its
//!   centre and radius); else a link fixed to the calf and named like a foot (its origin; the
//!   radius of the solid ball of its mass and inertia where that inertia is a ball's, else 0: a
//!   point foot); else the fixed link farthest from the knee (radius 0); else an error. A data
//!   file can name the foot link and its radius.
//! - Legs are **named by where the hips sit**: the two ab/ad joints of largest x are the front
//!   legs, of those the one of larger y the left. A data file can assign the chains by name.
//! - The **knee's bend** (the inverse-kinematics branch) is the side of the stretched knee that
//!   its limits allow; where they allow both, the knees point towards the trunk's centre (front
//!   knees backward, rear knees forward, as ANYmal and Solo stand).

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::{HashMap, HashSet};

use crate::error::{KinError, Result};
use crate::ids::{JOINTS_PER_LEG, LegId, NUM_JOINTS, NUM_LEGS};
use crate::model::{
    Body, ChainJoint, Inertial, JointLimits, KneeBend, LegGeometry, LegModel, LinkVisual,
    RobotModel, VisualShape,
};
use crate::overrides::{RobotOverrides, StanceOverride};

/// Reads a URDF file's text.
pub(crate) fn read_file(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| KinError::UrdfIo {
        path: path.display().to_string(),
        message: e.to_string(),
    })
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
        // A link may be a point mass (a foot frame's 1e-6 kg): positive semi-definite is enough
        // here; the moving body it is fixed to must be definite (`Group::body_inertial`).
        let eig = local.symmetric_eigenvalues();
        let scale = eig.iter().map(|e| e.abs()).sum::<f64>();
        if eig.iter().any(|&e| e < -1e-9 * scale) {
            return Err(value_err(
                &link.name,
                format!("inertia tensor is not positive semi-definite (eigenvalues {eig:?})"),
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
        let mut joints = HashSet::new();
        let mut children_of: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            if !joints.insert(j.name.as_str()) {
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
        Ok(UrdfIndex { links, children_of })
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

/// A rigid group: a link and every link fixed to it (poses in the first link's frame), and the
/// movable joints that leave it (with the pose of their parent link in that frame).
struct Group<'a> {
    members: Vec<(&'a urdf_rs::Link, Matrix3<f64>, Vector3<f64>)>,
    exits: Vec<(&'a urdf_rs::Joint, Matrix3<f64>, Vector3<f64>)>,
}

impl<'a> UrdfIndex<'a> {
    fn group(&self, link: &'a str) -> Result<Group<'a>> {
        let mut g = Group {
            members: Vec::new(),
            exits: Vec::new(),
        };
        let mut stack = vec![(link, Matrix3::identity(), Vector3::zeros())];
        let mut seen = HashSet::new();
        while let Some((name, rot, pos)) = stack.pop() {
            if !seen.insert(name) {
                return Err(geometry_err(
                    name,
                    "is reached twice: the URDF is not a tree",
                ));
            }
            g.members.push((self.links[name], rot, pos));
            for j in self
                .children_of
                .get(name)
                .map(|v| v.as_slice())
                .unwrap_or(&[])
            {
                if j.joint_type == urdf_rs::JointType::Fixed {
                    let (xyz, rpy) = origin_parts(j)?;
                    stack.push((
                        j.child.link.as_str(),
                        rot * rpy_matrix(&rpy),
                        pos + rot * xyz,
                    ));
                } else {
                    g.exits.push((j, rot, pos));
                }
            }
        }
        Ok(g)
    }
}

impl Group<'_> {
    /// The group's mass properties in its frame.
    fn inertial(&self) -> Result<Inertial> {
        let mut total = Inertial::zero();
        for (link, rot, pos) in &self.members {
            total = total.combined(&inertial_of(link)?.transformed(rot, pos));
        }
        Ok(total)
    }

    /// The group's mass properties as one moving body: a positive mass and a positive definite
    /// inertia (what a simulator's body needs).
    fn body_inertial(&self, what: &str) -> Result<Inertial> {
        let i = self.inertial()?;
        let name = &self.members[0].0.name;
        if i.mass <= 0.0 {
            return Err(value_err(
                name,
                format!("{what} has no mass (missing or zero <inertial>)"),
            ));
        }
        let eig = i.inertia.symmetric_eigenvalues();
        if eig.iter().any(|&e| e <= 0.0) {
            return Err(value_err(
                name,
                format!(
                    "{what} has an inertia tensor that is not positive definite (eigenvalues {eig:?})"
                ),
            ));
        }
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let tol = 1e-9 * (a + b + c);
        if a + b < c - tol || a + c < b - tol || b + c < a - tol {
            return Err(value_err(
                name,
                format!(
                    "{what} has principal moments {eig:?} that violate the triangle inequality"
                ),
            ));
        }
        Ok(i)
    }

    /// The primitive shapes of the group's links, in its frame (`visual` or collision).
    ///
    /// A mesh (argos reads no mesh files) is replaced by its link's inertia-equivalent box
    /// (`inertia_box`) for the first `mesh_links` members of the group
    /// (the calf's fixed children are its foot, which is `LegModel::foot`, not a box); these
    /// boxes come after the primitives, so the primitives keep their order.
    fn shapes(&self, visual: bool, frame: &str, body: Body, mesh_links: usize) -> Vec<LinkVisual> {
        let mut out = Vec::new();
        let mut boxes = Vec::new();
        for (m, (link, rot, pos)) in self.members.iter().enumerate() {
            let has_mesh = if visual {
                link.visual
                    .iter()
                    .any(|v| matches!(v.geometry, urdf_rs::Geometry::Mesh { .. }))
            } else {
                link.collision
                    .iter()
                    .any(|c| matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }))
            };
            if has_mesh
                && m < mesh_links
                && let Some(b) = inertia_box(link, rot, pos, frame, body)
            {
                boxes.push(b);
            }
            let items: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry)> = if visual {
                link.visual
                    .iter()
                    .map(|v| (&v.origin, &v.geometry))
                    .collect()
            } else {
                link.collision
                    .iter()
                    .map(|c| (&c.origin, &c.geometry))
                    .collect()
            };
            for (origin, geometry) in items {
                let shape = match geometry {
                    urdf_rs::Geometry::Box { size } => VisualShape::Box {
                        size: [size[0], size[1], size[2]],
                    },
                    urdf_rs::Geometry::Cylinder { radius, length } => VisualShape::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Sphere { radius } => VisualShape::Sphere { radius: *radius },
                    _ => continue,
                };
                let r = rot * rpy_matrix(&vec3(&origin.rpy));
                let p = pos + rot * vec3(&origin.xyz);
                let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(r).euler_angles();
                out.push(LinkVisual {
                    link: frame.to_string(),
                    body,
                    xyz: [p.x, p.y, p.z],
                    rpy: [roll, pitch, yaw],
                    shape,
                });
            }
        }
        out.extend(boxes);
        out
    }
}

/// The box of uniform density with a link's mass and principal moments of inertia, centred at
/// its centre of mass along its principal axes, in the group frame given by (`rot`, `pos`):
/// edge a_i = √(6 (I_j + I_k − I_i) / m). None for a link without mass or with moments that no
/// box has.
fn inertia_box(
    link: &urdf_rs::Link,
    rot: &Matrix3<f64>,
    pos: &Vector3<f64>,
    frame: &str,
    body: Body,
) -> Option<LinkVisual> {
    let i = inertial_of(link).ok()?;
    if i.mass <= 0.0 {
        return None;
    }
    let eig = nalgebra::SymmetricEigen::new(i.inertia);
    let e = eig.eigenvalues;
    let total = e.sum();
    let size: Vec<f64> = (0..3)
        .map(|k| (6.0 * (total - 2.0 * e[k]) / i.mass).sqrt())
        .collect();
    if !size.iter().all(|a| a.is_finite() && *a > 0.0) {
        return None;
    }
    let mut axes = eig.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let r = rot * axes;
    let p = pos + rot * i.com;
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(r).euler_angles();
    Some(LinkVisual {
        link: frame.to_string(),
        body,
        xyz: [p.x, p.y, p.z],
        rpy: [roll, pitch, yaw],
        shape: VisualShape::Box {
            size: [size[0], size[1], size[2]],
        },
    })
}

/// A chain of movable joints from the trunk: each joint with the pose of its parent link in
/// the previous body, and the body it moves.
struct Chain<'a> {
    joints: Vec<(&'a urdf_rs::Joint, Matrix3<f64>, Vector3<f64>)>,
    bodies: Vec<Group<'a>>,
}

fn follow_chain<'a>(
    idx: &UrdfIndex<'a>,
    first: (&'a urdf_rs::Joint, Matrix3<f64>, Vector3<f64>),
) -> Result<Chain<'a>> {
    let mut chain = Chain {
        joints: Vec::new(),
        bodies: Vec::new(),
    };
    let mut next = Some(first);
    while let Some((joint, rot, pos)) = next {
        if chain.joints.len() > JOINTS_PER_LEG + 8 {
            break;
        }
        let body = idx.group(joint.child.link.as_str())?;
        next = match body.exits.as_slice() {
            [] => None,
            [one] => Some(*one),
            many => {
                return Err(KinError::NotAQuadruped(format!(
                    "the chain from joint `{}` branches at link `{}` into {} movable joints ({})",
                    first.0.name,
                    joint.child.link,
                    many.len(),
                    many.iter()
                        .map(|e| e.0.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        };
        chain.joints.push((joint, rot, pos));
        chain.bodies.push(body);
    }
    Ok(chain)
}

fn joint_type_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

/// Loads the robot (see the module docs).
pub(crate) fn load(text: &str, overrides: &RobotOverrides) -> Result<RobotModel> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| KinError::UrdfParse(e.to_string()))?;
    let idx = UrdfIndex::new(&robot)?;
    let mut root = idx.root(&robot)?;
    // A floating joint from a world link: the trunk is its child.
    if let Some([j]) = idx.children_of.get(root).map(|v| v.as_slice())
        && j.joint_type == urdf_rs::JointType::Floating
    {
        root = j.child.link.as_str();
    }
    let trunk_group = idx.group(root)?;
    let chains = trunk_group
        .exits
        .iter()
        .map(|e| follow_chain(&idx, *e))
        .collect::<Result<Vec<_>>>()?;
    let found = || {
        chains
            .iter()
            .map(|c| {
                format!(
                    "`{}` ({} joint{})",
                    c.joints[0].0.name,
                    c.joints.len(),
                    if c.joints.len() == 1 { "" } else { "s" }
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    if chains.len() != NUM_LEGS || chains.iter().any(|c| c.joints.len() != JOINTS_PER_LEG) {
        return Err(KinError::NotAQuadruped(format!(
            "argos needs four chains of three revolute joints from the trunk `{root}`; found {} chain{}{}{}",
            chains.len(),
            if chains.len() == 1 { "" } else { "s" },
            if chains.is_empty() { "" } else { ": " },
            found()
        )));
    }
    for c in &chains {
        for (j, _, _) in &c.joints {
            if !matches!(j.joint_type, urdf_rs::JointType::Revolute) {
                return Err(KinError::NotAQuadruped(format!(
                    "leg joint `{}` is {}; argos's legs have revolute joints with limits",
                    j.name,
                    joint_type_name(&j.joint_type)
                )));
            }
        }
    }
    let order = assign_legs(&chains, overrides)?;
    let mut legs = Vec::with_capacity(NUM_LEGS);
    let mut visuals = trunk_group.shapes(true, root, Body::Trunk, usize::MAX);
    let mut collisions = trunk_group.shapes(false, root, Body::Trunk, usize::MAX);
    for (leg, &ci) in LegId::ALL.iter().zip(order.iter()) {
        let chain = &chains[ci];
        let (model, foot_shape) = leg_from_chain(*leg, chain, overrides)?;
        for (k, body) in chain.bodies.iter().enumerate() {
            let frame = model.joints[k].link.as_str();
            visuals.extend(body.shapes(true, frame, Body::Leg(*leg, k), usize::MAX));
            let mesh_links = if k == JOINTS_PER_LEG - 1 {
                1
            } else {
                usize::MAX
            };
            collisions.extend(
                body.shapes(false, frame, Body::Leg(*leg, k), mesh_links)
                    .into_iter()
                    .enumerate()
                    .filter(|(i, _)| k != JOINTS_PER_LEG - 1 || Some(*i) != foot_shape)
                    .map(|(_, s)| s),
            );
        }
        legs.push(model);
    }
    let legs: [LegModel; NUM_LEGS] = legs.try_into().expect("four legs were built");
    let trunk = trunk_group.body_inertial("the trunk (with the links fixed to it)")?;
    let stance = posture(&legs, &overrides.stance)?;
    let walking_stance = if overrides.walking_stance.is_set() {
        posture(&legs, &overrides.walking_stance)?
    } else {
        stance
    };
    Ok(RobotModel {
        name: robot.name.clone(),
        trunk_link: root.to_string(),
        trunk,
        legs,
        stance,
        walking_stance,
        visuals,
        collisions,
        urdf: text.to_string(),
    })
}

/// Which chain is which leg: by the data file's first joints, else by where the hips sit.
fn assign_legs(chains: &[Chain<'_>], overrides: &RobotOverrides) -> Result<[usize; NUM_LEGS]> {
    let named: Vec<(LegId, &str)> = LegId::ALL
        .iter()
        .filter_map(|l| overrides.leg(*l)?.first_joint.as_deref().map(|n| (*l, n)))
        .collect();
    if !named.is_empty() {
        if named.len() != NUM_LEGS {
            return Err(KinError::InvalidParameter(
                "robot data file: give first_joint for all four legs or for none".into(),
            ));
        }
        let mut order = [usize::MAX; NUM_LEGS];
        for (leg, name) in named {
            let ci = chains
                .iter()
                .position(|c| c.joints[0].0.name == name)
                .ok_or_else(|| KinError::UrdfMissingLeg {
                    leg,
                    what: format!(
                        "first joint `{name}` (not the first joint of a chain from the trunk)"
                    ),
                })?;
            if order.contains(&ci) {
                return Err(KinError::InvalidParameter(format!(
                    "robot data file: joint `{name}` is given for two legs"
                )));
            }
            order[leg.index()] = ci;
        }
        return Ok(order);
    }
    // Where a hip sits: the hip (second) joint at zero angles, in the trunk frame (an ab/ad
    // joint may sit on the centre line, as Argos's do).
    let hips: Vec<Vector3<f64>> = chains
        .iter()
        .map(|c| {
            let (j0, rot0, pos0) = &c.joints[0];
            let (j1, rot1, pos1) = &c.joints[1];
            let frame0 = rot0 * rpy_matrix(&vec3(&j0.origin.rpy));
            pos0 + rot0 * vec3(&j0.origin.xyz) + frame0 * (pos1 + rot1 * vec3(&j1.origin.xyz))
        })
        .collect();
    let mut by_x: Vec<usize> = (0..NUM_LEGS).collect();
    by_x.sort_by(|a, b| hips[*b].x.total_cmp(&hips[*a].x));
    let describe = || {
        chains
            .iter()
            .zip(&hips)
            .map(|(c, h)| {
                format!(
                    "`{}` at ({:.3}, {:.3}, {:.3})",
                    c.joints[0].0.name, h.x, h.y, h.z
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    const APART: f64 = 1e-6;
    if hips[by_x[1]].x - hips[by_x[2]].x < APART {
        return Err(KinError::NotAQuadruped(format!(
            "cannot tell the front legs from the rear ones by the x of their hip joints: {}",
            describe()
        )));
    }
    let mut order = [0; NUM_LEGS];
    for (pair, legs) in [
        (&by_x[0..2], [LegId::FL, LegId::FR]),
        (&by_x[2..4], [LegId::RL, LegId::RR]),
    ] {
        let (a, b) = (pair[0], pair[1]);
        let (left, right) = if hips[a].y > hips[b].y {
            (a, b)
        } else {
            (b, a)
        };
        if hips[left].y - hips[right].y < APART {
            return Err(KinError::NotAQuadruped(format!(
                "cannot tell the left leg from the right one by the y of their hip joints: {}",
                describe()
            )));
        }
        order[legs[0].index()] = left;
        order[legs[1].index()] = right;
    }
    Ok(order)
}

/// The foot in the last body: its centre, radius and which of the body's collision shapes
/// it is (so that the shape is not also a collision body).
fn find_foot(
    leg: LegId,
    calf: &Group<'_>,
    overrides: &RobotOverrides,
) -> Result<(Vector3<f64>, f64, Option<usize>)> {
    let o = overrides.leg(leg);
    let radius_override = o.and_then(|o| o.foot_radius);
    if let Some(name) = o.and_then(|o| o.foot_link.as_deref()) {
        let (_, _, pos) = calf
            .members
            .iter()
            .find(|(l, _, _)| l.name == name)
            .ok_or_else(|| KinError::UrdfMissingLeg {
                leg,
                what: format!(
                    "foot link `{name}` (not a link fixed to the leg's last moving link)"
                ),
            })?;
        return Ok((*pos, radius_override.unwrap_or(0.0), None));
    }
    // Collision spheres, in the order `shapes(false, ..)` lists the body's collision shapes.
    let mut spheres = Vec::new();
    let mut index = 0;
    for (link, rot, pos) in &calf.members {
        for c in &link.collision {
            match c.geometry {
                urdf_rs::Geometry::Box { .. } | urdf_rs::Geometry::Cylinder { .. } => index += 1,
                urdf_rs::Geometry::Sphere { radius } => {
                    spheres.push((pos + rot * vec3(&c.origin.xyz), radius, index));
                    index += 1;
                }
                _ => {}
            }
        }
    }
    if let Some((centre, radius, i)) = spheres
        .into_iter()
        .max_by(|a, b| a.0.norm().total_cmp(&b.0.norm()))
    {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(value_err(
                &calf.members[0].0.name,
                "the foot sphere's radius must be positive",
            ));
        }
        return Ok((centre, radius_override.unwrap_or(radius), Some(i)));
    }
    let farthest = |members: Vec<&(&urdf_rs::Link, Matrix3<f64>, Vector3<f64>)>| {
        members
            .into_iter()
            .max_by(|a, b| a.2.norm().total_cmp(&b.2.norm()))
            .map(|m| m.2)
    };
    let named: Vec<_> = calf
        .members
        .iter()
        .skip(1)
        .filter(|(l, _, _)| l.name.to_ascii_lowercase().contains("foot"))
        .collect();
    if let Some(p) = farthest(named.clone()) {
        let link = named.iter().find(|m| m.2 == p).map(|m| m.0);
        let radius = radius_override
            .or_else(|| link.and_then(sphere_radius))
            .unwrap_or(0.0);
        return Ok((p, radius, None));
    }
    if let Some(p) = farthest(calf.members.iter().skip(1).collect()) {
        return Ok((p, radius_override.unwrap_or(0.0), None));
    }
    Err(geometry_err(
        &calf.members[0].0.name,
        format!(
            "no foot found for leg {leg}: the last link has no collision sphere and no fixed child link; \
             name one in the robot's data file ([legs.{leg}] foot_link)"
        ),
    ))
}

/// The radius of a solid sphere with a link's mass and inertia (I = 2/5 m r²), if the link's
/// inertia is that of a sphere centred at its origin (equal principal moments within 1 %): how
/// a foot modelled as a ball shows its size when its collision shape is a mesh.
fn sphere_radius(link: &urdf_rs::Link) -> Option<f64> {
    let i = inertial_of(link).ok()?;
    let eig = i.inertia.symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    (i.mass > 0.0 && lo > 0.0 && hi - lo <= 0.01 * hi && i.com.norm() < 1e-9)
        .then(|| (2.5 * (lo + hi) / 2.0 / i.mass).sqrt())
}

fn leg_from_chain(
    leg: LegId,
    chain: &Chain<'_>,
    overrides: &RobotOverrides,
) -> Result<(LegModel, Option<usize>)> {
    let mut joints = Vec::with_capacity(JOINTS_PER_LEG);
    let mut limits = [JointLimits {
        lower: 0.0,
        upper: 0.0,
        effort: 0.0,
        velocity: 0.0,
    }; JOINTS_PER_LEG];
    let mut hip_position = Vector3::zeros();
    for (k, (j, rot, pos)) in chain.joints.iter().enumerate() {
        limits[k] = expect_revolute(j)?;
        if !(limits[k].lower.is_finite() && limits[k].upper.is_finite()) {
            return Err(value_err(&j.name, "leg joints need finite position limits"));
        }
        let (xyz, rpy) = origin_parts(j)?;
        let axis = vec3(&j.axis.xyz);
        if !all_finite(axis.as_slice()) || axis.norm() < 1e-12 {
            return Err(value_err(&j.name, "axis is zero or not finite"));
        }
        let origin = pos + rot * xyz;
        let (origin, rotation) = if k == 0 {
            hip_position = origin;
            (Vector3::zeros(), rot * rpy_matrix(&rpy))
        } else {
            (origin, rot * rpy_matrix(&rpy))
        };
        joints.push(ChainJoint {
            name: j.name.clone(),
            link: j.child.link.clone(),
            origin,
            rotation,
            axis: axis.normalize(),
        });
    }
    let joints: [ChainJoint; JOINTS_PER_LEG] = joints.try_into().expect("three joints");
    let mut links = [Inertial::zero(); JOINTS_PER_LEG];
    for (k, body) in chain.bodies.iter().enumerate() {
        links[k] = body.body_inertial(&format!("the body moved by joint `{}`", joints[k].name))?;
    }
    let (foot, foot_radius, foot_shape) =
        find_foot(leg, &chain.bodies[JOINTS_PER_LEG - 1], overrides)?;
    let geometry = LegGeometry::of(&joints, &foot);
    if geometry.l1 < 1e-6 || geometry.l2 < 1e-6 {
        return Err(geometry_err(
            &joints[2].name,
            format!(
                "leg {leg}'s thigh ({:.4} m) or calf ({:.4} m) has no length: the hip, knee and foot must be apart",
                geometry.l1, geometry.l2
            ),
        ));
    }
    let mut model = LegModel {
        id: leg,
        hip_position,
        joints,
        foot,
        foot_radius,
        limits,
        links,
        knee_bend: KneeBend::Backward,
        geometry,
    };
    model.knee_bend = match overrides.leg(leg).and_then(|o| o.knee) {
        Some(b) => b,
        None => model.knee_bend_from_limits().unwrap_or(if leg.is_front() {
            KneeBend::Backward
        } else {
            KneeBend::Forward
        }),
    };
    Ok((model, foot_shape))
}

/// The standing posture: the data file's angles, or feet below the hips at the extension.
/// The posture `given` (joint angles, or feet below the hips at its extension, by default
/// [`RobotOverrides::DEFAULT_EXTENSION`]), checked against the joint limits.
fn posture(legs: &[LegModel; NUM_LEGS], given: &StanceOverride) -> Result<[f64; NUM_JOINTS]> {
    let q = match given.joints() {
        Some(q) => q,
        None => {
            let extension = given.extension.unwrap_or(RobotOverrides::DEFAULT_EXTENSION);
            let mut q = [0.0; NUM_JOINTS];
            for leg in legs {
                let angles = leg.inverse_kinematics(&leg.standing_foot(extension))?;
                q[leg.id.index() * JOINTS_PER_LEG..][..JOINTS_PER_LEG]
                    .copy_from_slice(angles.as_slice());
            }
            q
        }
    };
    for leg in legs {
        leg.check_limits(&crate::robot::leg_joints(&q, leg.id))?;
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ARGOS_URDF;

    #[test]
    fn argos_legs_are_found_whatever_the_names() {
        let renamed = ARGOS_URDF
            .replace("FL_", "alpha_")
            .replace("FR_", "beta_")
            .replace("RL_", "gamma_")
            .replace("RR_", "delta_");
        let a = RobotModel::argos().unwrap();
        let b = RobotModel::from_urdf_str(&renamed).unwrap();
        for (la, lb) in a.legs.iter().zip(&b.legs) {
            assert_eq!(la.id, lb.id);
            assert_eq!(la.hip_position, lb.hip_position);
            assert_eq!(la.geometry, lb.geometry);
            assert_eq!(la.links, lb.links);
        }
        assert!(b.legs[0].joints[0].name.starts_with("alpha_"));
    }
}
