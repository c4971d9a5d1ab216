//! The robot model: a trunk and four legs of three revolute joints each, with their geometry,
//! inertia and limits, read from a URDF (`urdf.rs` finds the legs in the kinematic tree).
//!
//! The model is the only place where argos reads robot dimensions; nothing else repeats a mass or
//! a length. A leg is kept as the URDF describes it, a chain of three joint frames (fixed links
//! between them folded in), so that any quadruped with 3-DoF legs is one [`LegModel`]; the
//! quantities the thesis names for Argos (l1, l2, l3, θ) are derived from the chain
//! ([`LegGeometry`]) and reproduce Table 2-5 for `assets/argos.urdf`.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::ids::{JOINTS_PER_LEG, LegId, NUM_JOINTS, NUM_LEGS};
use crate::overrides::RobotOverrides;

/// The Argos URDF shipped with argos (`assets/argos.urdf`), embedded at compile time.
pub const ARGOS_URDF: &str = include_str!("../../../assets/argos.urdf");

/// Argos's data beside its URDF (`assets/argos.toml`): the stance of the thesis statics.
pub const ARGOS_TOML: &str = include_str!("../../../assets/argos.toml");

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

/// One revolute joint of a leg chain at its zero angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainJoint {
    /// URDF joint name.
    pub name: String,
    /// URDF name of the joint's child link (the moving body the joint turns).
    pub link: String,
    /// Joint-frame origin in the previous moving body's frame (for the first joint: the hip
    /// frame, whose origin it is, so zero) \[m\].
    pub origin: Vector3<f64>,
    /// Rotation of the joint frame in that same frame (fixed links between folded in).
    pub rotation: Matrix3<f64>,
    /// Unit joint axis in the joint frame; a positive angle turns right-handedly about it.
    pub axis: Vector3<f64>,
}

/// Which way a knee bends, seen from the side: where the knee joint lies relative to the line
/// from the hip joint to the foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KneeBend {
    /// The knee behind the hip–foot line (Argos, Go1, A1, HyQ front legs).
    Backward,
    /// The knee in front of it.
    Forward,
}

/// One leg: a chain of three revolute joints (ab/ad, hip, knee) from the trunk to a foot
/// sphere, with its links' mass properties and limits.
///
/// All kinematic quantities of a leg are expressed in its **hip frame**: origin at the
/// ab/ad joint (the thesis's CS₀), axes parallel to the trunk frame (x forward, y left, z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegModel {
    /// Which leg (named by where its hip sits: front/rear by x, left/right by y).
    pub id: LegId,
    /// Ab/ad-joint origin (the hip frame's origin) in the trunk frame \[m\].
    pub hip_position: Vector3<f64>,
    /// The three joints in chain order (ab/ad, hip, knee).
    pub joints: [ChainJoint; JOINTS_PER_LEG],
    /// Foot-sphere centre in the knee joint's moving body (calf) frame \[m\].
    pub foot: Vector3<f64>,
    /// Foot sphere radius \[m\].
    pub foot_radius: f64,
    /// Joint limits in chain order (ab/ad, hip, knee).
    pub limits: [JointLimits; JOINTS_PER_LEG],
    /// Mass properties of the three moving bodies in their own frames (each body a joint's
    /// child link with every link fixed to it, the foot with the calf).
    pub links: [Inertial; JOINTS_PER_LEG],
    /// Which way the knee bends on the inverse-kinematics branch argos uses.
    pub knee_bend: KneeBend,
    /// Lengths and angles derived from the chain (and what the closed-form IK needs).
    pub geometry: LegGeometry,
}

/// What a leg chain's geometry reduces to: the thesis's l1, l2, l3 and θ for any leg, and the
/// zero-angle axes the closed-form inverse kinematics works with (all in the hip frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegGeometry {
    /// Distance between the hip and knee axes (thesis l1, the thigh) \[m\].
    pub l1: f64,
    /// Distance from the knee axis to the foot centre across the leg plane (thesis l2) \[m\].
    pub l2: f64,
    /// Offset of the leg plane from the ab/ad axis along the hip axis (thesis l3) \[m\].
    pub l3: f64,
    /// Knee angle at which the leg is stretched, thigh and calf in line (thesis θ) \[rad\].
    pub knee_straight: f64,
    /// Ab/ad axis (unit) through the hip-frame origin at zero angles.
    pub abad_axis: Vector3<f64>,
    /// Hip axis (unit) at zero angles; the knee axis is ±this one when `planar`.
    pub hip_axis: Vector3<f64>,
    /// A point on the hip axis at zero angles \[m\].
    pub hip_point: Vector3<f64>,
    /// A point on the knee axis at zero angles \[m\].
    pub knee_point: Vector3<f64>,
    /// +1 if the knee axis points along `hip_axis`, −1 if against it.
    pub knee_axis_sign: f64,
    /// Foot centre at zero angles \[m\].
    pub foot_zero: Vector3<f64>,
    /// True when the hip and knee axes are parallel and the ab/ad axis is not parallel to them:
    /// the ab/ad–hip–knee family that [`LegModel::inverse_kinematics`] solves in closed form
    /// (otherwise by damped Newton iterations).
    pub planar: bool,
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

/// Which moving body of the robot a shape is fixed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Body {
    /// The trunk (the root link and every link fixed to it).
    Trunk,
    /// A leg's moving body `k` (0 ab/ad, 1 thigh, 2 calf with the foot).
    Leg(LegId, usize),
}

/// One primitive shape of the robot (a visual for drawing, e.g. in a Foxglove 3D panel, or a
/// collision shape for the simulator's contacts), in the frame of the moving body it is fixed to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkVisual {
    /// URDF name of the moving body's link (the frame it is drawn in).
    pub link: String,
    /// The moving body.
    pub body: Body,
    /// Origin of the shape in the body's link frame \[m\].
    pub xyz: [f64; 3],
    /// Orientation of the shape in the body's link frame, URDF roll-pitch-yaw \[rad\].
    pub rpy: [f64; 3],
    /// The shape.
    pub shape: VisualShape,
}

impl LinkVisual {
    /// The shape's orientation in the body's link frame (URDF fixed-axis roll, pitch, yaw:
    /// Rz(yaw) Ry(pitch) Rx(roll)).
    pub fn orientation(&self) -> nalgebra::UnitQuaternion<f64> {
        nalgebra::UnitQuaternion::from_euler_angles(self.rpy[0], self.rpy[1], self.rpy[2])
    }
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
    /// The standing posture (joint angles, index `3 * leg + joint`) the controllers and the
    /// simulator start from: the override file's, or feet below the hips at
    /// [`RobotOverrides::DEFAULT_EXTENSION`] of the stretched leg.
    pub stance: [f64; NUM_JOINTS],
    /// The nominal posture of a gait (framework 2's neutral footholds and trunk height, the
    /// trot plan's nominal feet): the data file's `[walking_stance]`, else the standing posture.
    pub walking_stance: [f64; NUM_JOINTS],
    /// Primitive visuals of all links (for drawing only; a mesh drawn as its link's
    /// inertia-equivalent box).
    pub visuals: Vec<LinkVisual>,
    /// Primitive collision shapes of the trunk and the legs (feet excluded: they are
    /// `LegModel::foot`), each collision mesh replaced by its link's inertia-equivalent box.
    pub collisions: Vec<LinkVisual>,
    /// The URDF text the model was read from (what a recording stores as `/robot_description`).
    #[serde(skip)]
    pub urdf: String,
}

impl RobotModel {
    /// The Argos robot of the thesis, from the embedded `assets/argos.urdf` and its data file
    /// `assets/argos.toml` (the thesis stance).
    pub fn argos() -> Result<RobotModel> {
        Self::from_urdf_str_with(ARGOS_URDF, &RobotOverrides::from_toml_str(ARGOS_TOML)?)
    }

    /// Loads a robot from a URDF file, with the overrides of a TOML file beside it
    /// (`robot.urdf` → `robot.toml`) when there is one.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<RobotModel> {
        let path = path.as_ref();
        let text = crate::urdf::read_file(path)?;
        let beside = path.with_extension("toml");
        let overrides = if beside.is_file() {
            RobotOverrides::from_toml_file(&beside)?
        } else {
            RobotOverrides::default()
        };
        Self::from_urdf_str_with(&text, &overrides)
    }

    /// Loads a robot from URDF text, finding the trunk and the four legs in its kinematic tree.
    pub fn from_urdf_str(text: &str) -> Result<RobotModel> {
        Self::from_urdf_str_with(text, &RobotOverrides::default())
    }

    /// Loads a robot from URDF text with overrides of what is detected (docs/robots.md).
    pub fn from_urdf_str_with(text: &str, overrides: &RobotOverrides) -> Result<RobotModel> {
        crate::urdf::load(text, overrides)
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
