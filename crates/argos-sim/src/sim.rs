//! The simulator: Argos as a Rapier floating-base multibody, stepped at a fixed control period.
//!
//! Per physics substep (`SimConfig::substeps` per control period):
//! 1. contact forces from the current state (terrain query, (2-40), friction) on every foot;
//! 2. motor drivers: τ = sat(kp (q_des − q) + kd (q̇_des − q̇) + τ_ff, ±τ_max). Unsaturated, the PD
//!    part is **implicit**: kp and kd go into Rapier's implicit joint spring and damping (dt²·kp
//!    and dt·kd on the mass-matrix diagonal, backward Euler at q⁺ = q + dt q̇⁺), kd q̇_des + τ_ff is
//!    applied as an explicit torque pair. This keeps Table 2-6's kp = 1e6, kd = 1e4 stable at
//!    1 ms. A joint whose explicitly predicted torque exceeds τ_max gets the constant saturated
//!    torque instead (docs/simulator.md);
//! 3. pushes on the trunk; one Rapier step.
//!
//! The applied torque is reconstructed from the end-of-substep state exactly as the implicit
//! integrator applied it.

use argos_kin::{
    JOINTS_PER_LEG, JointCommand, NUM_JOINTS, NUM_LEGS, Observation, RobotModel, leg_joints,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::SimConfig;
use crate::contact::{FootContactState, FootForce, foot_force};
use crate::error::{Result, SimError};
use crate::sensors::{Imu, SensorConfig};

fn g2n(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}
fn n2g(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}
fn quat_g2n(q: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
}
fn quat_n2g(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize()
}

/// A full state of the robot to reset to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Trunk-frame origin in the world \[m\].
    pub base_position: Vector3<f64>,
    /// Trunk orientation, body → world.
    pub base_orientation: UnitQuaternion<f64>,
    /// Trunk-origin velocity, world frame \[m/s\].
    pub base_linear_velocity: Vector3<f64>,
    /// Trunk angular velocity, world frame \[rad/s\].
    pub base_angular_velocity: Vector3<f64>,
    /// Joint angles \[rad\].
    pub q: [f64; NUM_JOINTS],
    /// Joint speeds \[rad/s\].
    pub qd: [f64; NUM_JOINTS],
}

impl RobotState {
    /// At rest at joint angles `q` with the trunk level, its feet `clearance` above flat
    /// ground of height `ground`.
    pub fn standing(
        model: &RobotModel,
        q: [f64; NUM_JOINTS],
        ground: f64,
        clearance: f64,
    ) -> RobotState {
        let feet = model.foot_positions_body(&q);
        let lowest = (0..NUM_LEGS)
            .map(|i| feet[i].z - model.legs[i].foot_radius)
            .fold(f64::INFINITY, f64::min);
        RobotState {
            base_position: Vector3::new(0.0, 0.0, ground + clearance - lowest),
            base_orientation: UnitQuaternion::identity(),
            base_linear_velocity: Vector3::zeros(),
            base_angular_velocity: Vector3::zeros(),
            q,
            qd: [0.0; NUM_JOINTS],
        }
    }

    fn validate(&self, model: &RobotModel) -> Result<()> {
        let finite = self
            .base_position
            .iter()
            .chain(self.base_orientation.coords.iter())
            .chain(self.base_linear_velocity.iter())
            .chain(self.base_angular_velocity.iter())
            .chain(&self.q)
            .chain(&self.qd)
            .all(|v| v.is_finite());
        if !finite {
            return Err(SimError::State("contains NaN or infinity".into()));
        }
        for leg in &model.legs {
            leg.check_limits(&leg_joints(&self.q, leg.id))
                .map_err(|e| SimError::State(e.to_string()))?;
        }
        Ok(())
    }
}

/// A contact sphere of the trunk or a leg link (a collision shape's corner, rim point or
/// sphere), in the frame of its Rapier body.
#[derive(Debug, Clone, Copy)]
struct BodySphere {
    body: RigidBodyHandle,
    link_id: usize,
    centre: Vector3<f64>,
    radius: f64,
}

/// Points on a cylinder's rim per end: its lowest point on a plane is on a rim, so the contact
/// with a plane is found to within r (1 − cos(π/6)) = 0.13 r.
const RIM_POINTS: usize = 6;

/// The contact spheres of a collision shape at `xyz`, `rpy` in a body frame: a sphere itself,
/// a box's eight corners, a cylinder's rim points (all of radius 0 but the sphere).
fn contact_spheres(shape: &argos_kin::LinkVisual) -> Vec<(Vector3<f64>, f64)> {
    let r = shape.orientation();
    let p = Vector3::from(shape.xyz);
    match shape.shape {
        argos_kin::VisualShape::Sphere { radius } => vec![(p, radius)],
        argos_kin::VisualShape::Box { size } => (0..8)
            .map(|c| {
                let s = |k: usize| if c & (1 << k) == 0 { -0.5 } else { 0.5 };
                let corner = Vector3::new(s(0) * size[0], s(1) * size[1], s(2) * size[2]);
                (p + r * corner, 0.0)
            })
            .collect(),
        argos_kin::VisualShape::Cylinder { radius, length } => (0..2 * RIM_POINTS)
            .map(|i| {
                let a = std::f64::consts::TAU * (i % RIM_POINTS) as f64 / RIM_POINTS as f64;
                let z = if i < RIM_POINTS { -0.5 } else { 0.5 } * length;
                (
                    p + r * Vector3::new(radius * a.cos(), radius * a.sin(), z),
                    0.0,
                )
            })
            .collect(),
    }
}

/// Whether a contact force acts (the point touches the ground).
fn touches(f: &FootForce) -> bool {
    f.normal_force > 0.0 || f.force.norm() > 0.0
}

/// Drive mode of one joint in the last substep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drive {
    Implicit,
    Saturated,
}

struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse: ImpulseJointSet,
    multibodies: MultibodyJointSet,
    soft: SoftBodySet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
}

impl World {
    fn step(&mut self, gravity: Vector) {
        self.pipeline.step(
            gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse,
            &mut self.multibodies,
            &mut self.soft,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}

/// The Argos simulator.
pub struct Sim {
    model: RobotModel,
    config: SimConfig,
    world: World,
    trunk: RigidBodyHandle,
    /// Rapier bodies of each leg: abad, thigh, calf.
    links: [[RigidBodyHandle; JOINTS_PER_LEG]; NUM_LEGS],
    /// Multibody link ids (for body_jacobian) of each leg's links.
    link_ids: [[usize; JOINTS_PER_LEG]; NUM_LEGS],
    /// Generalized-velocity index of each joint.
    dofs: [usize; NUM_JOINTS],
    /// Joint axis in the child link frame.
    axes: [Vector3<f64>; NUM_JOINTS],
    multibody: MultibodyIndex,
    trunk_com: Vector3<f64>,
    torque_limits: [f64; NUM_JOINTS],
    contact: [FootContactState; NUM_LEGS],
    foot_forces: [FootForce; NUM_LEGS],
    /// Contact spheres of the trunk and leg links (none with `body_contacts` off).
    body_spheres: Vec<BodySphere>,
    body_contact: Vec<FootContactState>,
    body_forces: Vec<FootForce>,
    /// `body_contact` and `body_forces` at the start of the current step (put back if it
    /// diverges); allocated once.
    body_saved: (Vec<FootContactState>, Vec<FootForce>),
    tau: [f64; NUM_JOINTS],
    drive: [Drive; NUM_JOINTS],
    t: f64,
    steps: u64,
    rng: StdRng,
    imu: Imu,
}

impl Sim {
    /// Builds the simulator for `model` with `config`, the robot at rest in its standing posture
    /// ([`RobotModel::stance`]; for Argos the thesis stance (2-44)–(2-46)) with the trunk level above the world origin and its lowest foot just
    /// touching a level plane at the terrain's height under the origin
    /// (`config.terrain.height(0, 0)`; on sloped or stepped terrain the other feet may float
    /// or penetrate: use [`Sim::reset`] with a [`RobotState`] to start elsewhere).
    ///
    /// Errors: [`SimError::Config`] for an invalid `config`, [`SimError::State`] if the standing
    /// posture violates the model's joint limits.
    pub fn new(model: RobotModel, config: SimConfig) -> Result<Sim> {
        config.validate()?;
        let params = IntegrationParameters {
            dt: config.physics_dt(),
            num_solver_iterations: 1,
            ..Default::default()
        };
        let mut world = World {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse: ImpulseJointSet::new(),
            multibodies: MultibodyJointSet::new(),
            soft: SoftBodySet::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            params,
        };
        let body = |mass: f64, com: &Vector3<f64>, inertia: &Matrix3<f64>| {
            let mp = MassProperties::with_inertia_matrix(
                n2g(com),
                mass,
                rapier3d_f64::math::Matrix::from(*inertia),
            );
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(mp)
                .can_sleep(false)
                .build()
        };
        // The floating root's frame must be its centre of mass (Rapier's free joint rotates
        // about the frame origin): the trunk body is the trunk link frame shifted to its CoM.
        let trunk_com = model.trunk.com;
        let trunk = world.bodies.insert(body(
            model.trunk.mass,
            &Vector3::zeros(),
            &model.trunk.inertia,
        ));
        let mut links = [[trunk; 3]; 4];
        let mut axes = [Vector3::zeros(); NUM_JOINTS];
        for leg in &model.legs {
            // Joint k's frame in its parent body's frame: the trunk body sits at the trunk's CoM.
            let origins: [(Vector3<f64>, Matrix3<f64>); JOINTS_PER_LEG] =
                std::array::from_fn(|k| {
                    let j = &leg.joints[k];
                    let origin = if k == 0 {
                        leg.hip_position - trunk_com
                    } else {
                        j.origin
                    };
                    (origin, j.rotation)
                });
            let leg_axes: [Vector3<f64>; JOINTS_PER_LEG] =
                std::array::from_fn(|k| leg.joints[k].axis);
            let mut parent = trunk;
            for k in 0..JOINTS_PER_LEG {
                let inertial = &leg.links[k];
                let child =
                    world
                        .bodies
                        .insert(body(inertial.mass, &inertial.com, &inertial.inertia));
                let q_axis = Rotation::from_rotation_arc(Vector::X, n2g(&leg_axes[k]));
                let r_origin = quat_n2g(&UnitQuaternion::from_matrix(&origins[k].1));
                let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(Pose::from_parts(n2g(&origins[k].0), r_origin * q_axis))
                    .local_frame2(Pose::from_parts(Vector::ZERO, q_axis));
                if config.joint_hard_stops {
                    let l = &leg.limits[k];
                    joint = joint.limits(JointAxis::AngX, [l.lower, l.upper]);
                }
                let joint = joint.build();
                world
                    .multibodies
                    .insert(parent, child, joint, true)
                    .expect("a tree: every link has one parent");
                links[leg.id.index()][k] = child;
                axes[leg.id.index() * 3 + k] = leg_axes[k];
                parent = child;
            }
        }
        let multibody = world
            .multibodies
            .rigid_body_link(trunk)
            .expect("trunk is in the multibody")
            .multibody;
        // Initialise mass properties (a step with dt = 0 only applies changes).
        world.params.dt = 0.0;
        world.step(n2g(&config.gravity_vector()));
        world.params.dt = config.physics_dt();

        let mut link_ids = [[0usize; 3]; 4];
        let mut dofs = [0usize; NUM_JOINTS];
        {
            let mb = world
                .multibodies
                .get_multibody(multibody)
                .expect("multibody");
            for i in 0..NUM_LEGS {
                for k in 0..3 {
                    let id = world
                        .multibodies
                        .rigid_body_link(links[i][k])
                        .expect("link")
                        .id;
                    link_ids[i][k] = id;
                    dofs[i * 3 + k] = mb.link(id).expect("link").assembly_id();
                }
            }
        }
        let trunk_link = world
            .multibodies
            .rigid_body_link(trunk)
            .expect("trunk is in the multibody")
            .id;
        let body_spheres: Vec<BodySphere> = if config.body_contacts {
            model
                .collisions
                .iter()
                .flat_map(|shape| {
                    let (body, link_id, offset) = match shape.body {
                        argos_kin::Body::Trunk => (trunk, trunk_link, trunk_com),
                        argos_kin::Body::Leg(leg, k) => (
                            links[leg.index()][k],
                            link_ids[leg.index()][k],
                            Vector3::zeros(),
                        ),
                    };
                    // The foot is the end of the calf: a calf shape's points beyond the top of
                    // the foot sphere along the knee-to-foot line are the foot's (a URDF's calf
                    // shape often reaches into the foot, an inertia box past it).
                    let foot = match shape.body {
                        argos_kin::Body::Leg(leg, k) if k == JOINTS_PER_LEG - 1 => {
                            let l = &model.legs[leg.index()];
                            Some((l.foot.normalize(), l.foot.norm() - l.foot_radius))
                        }
                        _ => None,
                    };
                    contact_spheres(shape)
                        .into_iter()
                        .filter(move |(c, r)| foot.is_none_or(|(dir, top)| c.dot(&dir) + r < top))
                        .map(move |(centre, radius)| BodySphere {
                            body,
                            link_id,
                            centre: centre - offset,
                            radius,
                        })
                })
                .collect()
        } else {
            Vec::new()
        };
        let n_spheres = body_spheres.len();
        let limits = model.joint_limits();
        let torque_limits =
            std::array::from_fn(|i| config.torque_limit.unwrap_or(limits[i].effort));
        let rng = StdRng::seed_from_u64(config.noise.seed);
        let stand =
            RobotState::standing(&model, model.stance, config.terrain.height(0.0, 0.0), 0.0);
        let mut sim = Sim {
            model,
            config,
            world,
            trunk,
            links,
            link_ids,
            dofs,
            axes,
            multibody,
            trunk_com,
            torque_limits,
            contact: [FootContactState::default(); NUM_LEGS],
            foot_forces: [FootForce::default(); NUM_LEGS],
            body_spheres,
            body_contact: vec![FootContactState::default(); n_spheres],
            body_forces: vec![FootForce::default(); n_spheres],
            body_saved: (
                vec![FootContactState::default(); n_spheres],
                vec![FootForce::default(); n_spheres],
            ),
            tau: [0.0; NUM_JOINTS],
            drive: [Drive::Implicit; NUM_JOINTS],
            t: 0.0,
            steps: 0,
            rng,
            imu: Imu::new(&SensorConfig::default(), 0.0, Vector3::zeros()),
        };
        sim.reset(&stand)?;
        Ok(sim)
    }

    /// The robot model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }

    fn mb(&self) -> &Multibody {
        self.world
            .multibodies
            .get_multibody(self.multibody)
            .expect("multibody")
    }

    /// Puts the robot in `state` at time 0 and clears contact memory and applied torques.
    pub fn reset(&mut self, state: &RobotState) -> Result<()> {
        state.validate(&self.model)?;
        self.set_multibody_state(state);
        self.contact = [FootContactState::default(); NUM_LEGS];
        self.foot_forces = [FootForce::default(); NUM_LEGS];
        self.body_contact.fill(FootContactState::default());
        self.body_forces.fill(FootForce::default());
        self.tau = [0.0; NUM_JOINTS];
        self.t = 0.0;
        self.steps = 0;
        self.rng = StdRng::seed_from_u64(self.config.noise.seed);
        self.imu = Imu::new(&self.config.sensors, 0.0, state.base_linear_velocity);
        self.imu
            .sample_at_rest(&state.base_orientation, &Vector3::from(self.config.gravity));
        // Contact forces of the new state, so that the first observation is consistent.
        self.update_contacts(0.0);
        Ok(())
    }

    /// Joint speeds and trunk speeds beyond which a state is taken as a diverged integration
    /// (no part of a 53 kg robot driven by 120 N m motors gets near them) \[rad/s, m/s\].
    pub const DIVERGED_JOINT_SPEED: f64 = 1e3;
    /// See [`Sim::DIVERGED_JOINT_SPEED`] \[m/s\].
    pub const DIVERGED_BASE_SPEED: f64 = 1e2;

    /// Why `state` cannot be the result of a sound integration step, if it cannot.
    fn implausible(state: &RobotState) -> Option<String> {
        let finite = state
            .q
            .iter()
            .chain(&state.qd)
            .chain(state.base_position.iter())
            .chain(state.base_linear_velocity.iter())
            .chain(state.base_angular_velocity.iter())
            .all(|v| v.is_finite());
        if !finite {
            return Some("non-finite robot state".into());
        }
        if let Some(j) = state
            .qd
            .iter()
            .position(|v| v.abs() > Self::DIVERGED_JOINT_SPEED)
        {
            return Some(format!("joint {j} at {:.3e} rad/s", state.qd[j]));
        }
        let v = state
            .base_linear_velocity
            .norm()
            .max(state.base_angular_velocity.norm());
        if v > Self::DIVERGED_BASE_SPEED {
            return Some(format!("trunk speed {v:.3e}"));
        }
        None
    }

    /// Puts the multibody (trunk pose and twist, joint angles and speeds) in `state`.
    fn set_multibody_state(&mut self, state: &RobotState) {
        let rot = state.base_orientation;
        let com_world = state.base_position + rot * self.trunk_com;
        self.world.bodies[self.trunk]
            .set_position(Pose::from_parts(n2g(&com_world), quat_n2g(&rot)), true);
        let dofs = self.dofs;
        let links = self.link_ids;
        let omega = state.base_angular_velocity;
        let v_com = state.base_linear_velocity + omega.cross(&(rot * self.trunk_com));
        {
            let World {
                bodies,
                multibodies,
                ..
            } = &mut self.world;
            let mb = multibodies
                .get_multibody_mut(self.multibody)
                .expect("multibody");
            mb.forward_kinematics(bodies, true);
            let mut disp = vec![0.0; mb.ndofs()];
            for i in 0..NUM_LEGS {
                for k in 0..3 {
                    let current = mb.link(links[i][k]).expect("link").joint().coords()[3];
                    disp[dofs[i * 3 + k]] = state.q[i * 3 + k] - current;
                }
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(bodies, false);
            mb.update_rigid_bodies(bodies, true);
            let mut v = mb.generalized_velocity_mut();
            v.fill(0.0);
            for a in 0..3 {
                v[a] = v_com[a];
                v[3 + a] = omega[a];
            }
            for j in 0..NUM_JOINTS {
                v[dofs[j]] = state.qd[j];
            }
            mb.damping_mut().fill(0.0);
        }
    }

    /// The current state (exact, noiseless).
    pub fn state(&self) -> RobotState {
        let mb = self.mb();
        let rb = &self.world.bodies[self.trunk];
        let rot = quat_g2n(&rb.position().rotation);
        let com = g2n(rb.position().translation);
        let v = mb.generalized_velocity();
        let omega = Vector3::new(v[3], v[4], v[5]);
        let v_com = Vector3::new(v[0], v[1], v[2]);
        let r = rot * self.trunk_com;
        let mut q = [0.0; NUM_JOINTS];
        let mut qd = [0.0; NUM_JOINTS];
        for i in 0..NUM_LEGS {
            for k in 0..3 {
                q[i * 3 + k] = mb.link(self.link_ids[i][k]).expect("link").joint().coords()[3];
                qd[i * 3 + k] = v[self.dofs[i * 3 + k]];
            }
        }
        RobotState {
            base_position: com - r,
            base_orientation: rot,
            base_linear_velocity: v_com - omega.cross(&r),
            base_angular_velocity: omega,
            q,
            qd,
        }
    }

    /// World pose of a Rapier link body (link frame, CoM for the trunk's body).
    fn body_pose(&self, h: RigidBodyHandle) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let p = self.world.bodies[h].position();
        (g2n(p.translation), quat_g2n(&p.rotation))
    }

    /// Foot centre position and the velocity of the foot's contact point at `point`.
    fn foot_kinematics(&self, leg: usize) -> (Vector3<f64>, RigidBodyHandle) {
        let calf = self.links[leg][2];
        let (pos, rot) = self.body_pose(calf);
        (pos + rot * self.model.legs[leg].foot, calf)
    }

    /// World velocity of `point` fixed to the Rapier body `body` (multibody link `link_id`).
    fn point_velocity(
        &self,
        body: RigidBodyHandle,
        link_id: usize,
        point: &Vector3<f64>,
    ) -> Vector3<f64> {
        let mb = self.mb();
        let twist = mb.body_jacobian(link_id) * mb.generalized_velocity();
        let com = g2n(self.world.bodies[body].mass_properties().world_com);
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        v + w.cross(&(point - com))
    }

    fn update_contacts(&mut self, dt: f64) {
        for i in 0..NUM_LEGS {
            let (centre, _) = self.foot_kinematics(i);
            let r = self.model.legs[i].foot_radius;
            let geom = self.config.terrain.contact(&centre, r);
            let vel = match geom {
                Some(g) => self.point_velocity(self.links[i][2], self.link_ids[i][2], &g.point),
                None => Vector3::zeros(),
            };
            let law = match geom {
                Some(g) if !self.config.friction_patches.is_empty() => {
                    self.config.contact_at(g.point.x, g.point.y)
                }
                _ => self.config.contact,
            };
            self.foot_forces[i] = foot_force(&law, geom, &vel, &mut self.contact[i], dt);
        }
        for s in 0..self.body_spheres.len() {
            let b = self.body_spheres[s];
            let (pos, rot) = self.body_pose(b.body);
            let geom = self
                .config
                .terrain
                .contact(&(pos + rot * b.centre), b.radius);
            let vel = match geom {
                Some(g) => self.point_velocity(b.body, b.link_id, &g.point),
                None => Vector3::zeros(),
            };
            self.body_forces[s] = foot_force(
                &self.config.contact,
                geom,
                &vel,
                &mut self.body_contact[s],
                dt,
            );
        }
    }

    /// The contact forces on the trunk and leg links (not the feet) of the last substep, with
    /// the Rapier body each acts on.
    fn body_contact_forces(&self) -> impl Iterator<Item = (RigidBodyHandle, &FootForce)> {
        self.body_spheres
            .iter()
            .zip(&self.body_forces)
            .filter(|(_, f)| touches(f))
            .map(|(s, f)| (s.body, f))
    }

    /// The total ground force on the trunk and leg links (their collision shapes, not the
    /// feet) of the last substep, world frame \[N\]: zero for a robot on its feet.
    pub fn body_contact_force(&self) -> Vector3<f64> {
        self.body_contact_forces().map(|(_, f)| f.force).sum()
    }

    /// How many of the trunk's and leg links' contact points touch the ground.
    pub fn body_contact_points(&self) -> usize {
        self.body_contact_forces().count()
    }

    /// Advances one control period with `command` and returns the observation at its end.
    /// A rejected command or a diverging step leaves the state as it was.
    pub fn step(&mut self, command: &JointCommand) -> Result<Observation> {
        command
            .validate()
            .map_err(|e| SimError::Command(e.to_string()))?;
        let before = self.state();
        let saved = (self.contact, self.foot_forces, self.tau, self.t, self.steps);
        self.body_saved.0.copy_from_slice(&self.body_contact);
        self.body_saved.1.copy_from_slice(&self.body_forces);
        let h = self.config.physics_dt();
        for _ in 0..self.config.substeps {
            self.substep(command, h);
            self.t += h;
        }
        self.steps += 1;
        self.t = self.steps as f64 * self.config.control_period;
        let after = self.state();
        if let Some(what) = Self::implausible(&after) {
            let t = self.t;
            // Restore the state, its contact memory and the noise generator's position. The state
            // before the step may lie outside the joint limits (hard stops can be off, and a stop
            // is reached from outside its limit by a constraint), so it is put back directly,
            // not through `reset`'s validation.
            self.set_multibody_state(&before);
            (self.contact, self.foot_forces, self.tau, self.t, self.steps) = saved;
            self.body_contact.copy_from_slice(&self.body_saved.0);
            self.body_forces.copy_from_slice(&self.body_saved.1);
            return Err(SimError::Diverged { t, what });
        }
        let g = Vector3::from(self.config.gravity);
        self.imu.advance(
            self.t,
            &after.base_orientation,
            &after.base_angular_velocity,
            &after.base_linear_velocity,
            &g,
        );
        Ok(self.observe())
    }

    fn substep(&mut self, command: &JointCommand, h: f64) {
        self.update_contacts(h);
        let state = self.state();
        // Drive mode per joint: saturated (with its sign) if the explicitly predicted torque is
        // beyond the limit. If the implicit PD of a joint then applies more than the limit (an
        // impact), the substep is redone with that joint saturated too.
        let mut saturated: [Option<f64>; NUM_JOINTS] = std::array::from_fn(|j| {
            let predicted = command.joints[j].raw_torque(state.q[j], state.qd[j]);
            (predicted.abs() > self.torque_limits[j]).then(|| predicted.signum())
        });
        for attempt in 0..3 {
            let explicit = self.apply_substep_inputs(command, &saturated);
            let ext = self.external_wrench();
            let before = self
                .config
                .momentum_correction
                .then(|| self.momentum_and_com());
            self.world.step(n2g(&self.config.gravity_vector()));
            if let Some((p0, l0, c0)) = before {
                self.correct_momentum(h, p0, l0, c0, ext.0, ext.1);
            }
            // The torque each driver applied over the substep.
            let after = self.state();
            let mut redo = false;
            for j in 0..NUM_JOINTS {
                let c = &command.joints[j];
                self.tau[j] = match self.drive[j] {
                    Drive::Implicit => c.raw_torque(after.q[j], after.qd[j]),
                    Drive::Saturated => explicit[j],
                };
                if self.drive[j] == Drive::Implicit
                    && self.tau[j].abs() > self.torque_limits[j] * (1.0 + 1e-9)
                {
                    saturated[j] = Some(self.tau[j].signum());
                    redo = true;
                }
            }
            if !redo || attempt == 2 {
                break;
            }
            self.set_multibody_state(&state);
        }
    }

    /// Sets the drivers (implicit PD or saturated torque), joint torque pairs, contact forces
    /// and pushes for one substep; returns the explicit joint torques.
    fn apply_substep_inputs(
        &mut self,
        command: &JointCommand,
        saturated: &[Option<f64>; NUM_JOINTS],
    ) -> [f64; NUM_JOINTS] {
        for (_, rb) in self.world.bodies.iter_mut() {
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        let mut explicit = [0.0; NUM_JOINTS];
        {
            let World { multibodies, .. } = &mut self.world;
            let mb = multibodies
                .get_multibody_mut(self.multibody)
                .expect("multibody");
            for j in 0..NUM_JOINTS {
                let c = &command.joints[j];
                let (leg, k) = (j / 3, j % 3);
                let link = mb.link_mut(self.link_ids[leg][k]).expect("link");
                match saturated[j] {
                    None => {
                        self.drive[j] = Drive::Implicit;
                        link.joint.set_spring(3, c.kp, c.q_des);
                        explicit[j] = c.kd * c.qd_des + c.tau_ff;
                    }
                    Some(sign) => {
                        self.drive[j] = Drive::Saturated;
                        link.joint.set_spring(3, 0.0, 0.0);
                        explicit[j] = sign * self.torque_limits[j];
                    }
                }
            }
            let damping = mb.damping_mut();
            for j in 0..NUM_JOINTS {
                damping[self.dofs[j]] = if self.drive[j] == Drive::Implicit {
                    command.joints[j].kd
                } else {
                    0.0
                };
            }
        }
        for j in 0..NUM_JOINTS {
            let (leg, k) = (j / 3, j % 3);
            let child = self.links[leg][k];
            let parent = if k == 0 {
                self.trunk
            } else {
                self.links[leg][k - 1]
            };
            let (_, rot) = self.body_pose(child);
            let axis = n2g(&(rot * self.axes[j] * explicit[j]));
            self.world.bodies[child].add_torque(axis, false);
            self.world.bodies[parent].add_torque(-axis, false);
        }
        for i in 0..NUM_LEGS {
            let f = self.foot_forces[i];
            if touches(&f) {
                let calf = self.links[i][2];
                self.world.bodies[calf].add_force_at_point(n2g(&f.force), n2g(&f.point), false);
            }
        }
        for (sphere, f) in self.body_spheres.iter().zip(&self.body_forces) {
            if touches(f) {
                self.world.bodies[sphere.body].add_force_at_point(
                    n2g(&f.force),
                    n2g(&f.point),
                    false,
                );
            }
        }
        let (trunk_com, trunk_rot) = self.body_pose(self.trunk);
        for p in &self.config.pushes {
            if p.active(self.t) {
                let point = trunk_com + trunk_rot * (Vector3::from(p.point) - self.trunk_com);
                let rb = &mut self.world.bodies[self.trunk];
                rb.add_force_at_point(n2g(&Vector3::from(p.force)), n2g(&point), false);
                rb.add_torque(n2g(&Vector3::from(p.torque)), false);
            }
        }
        explicit
    }

    /// The external force and its torque about the world origin (contacts and pushes) of the
    /// current substep, for the momentum balance.
    fn external_wrench(&self) -> (Vector3<f64>, Vector3<f64>) {
        let (mut f_sum, mut t_sum) = (Vector3::zeros(), Vector3::zeros());
        for f in self
            .foot_forces
            .iter()
            .chain(self.body_contact_forces().map(|(_, f)| f))
        {
            f_sum += f.force;
            t_sum += f.point.cross(&f.force);
        }
        let (trunk_com, trunk_rot) = self.body_pose(self.trunk);
        for p in &self.config.pushes {
            if p.active(self.t) {
                let point = trunk_com + trunk_rot * (Vector3::from(p.point) - self.trunk_com);
                f_sum += Vector3::from(p.force);
                t_sum += point.cross(&Vector3::from(p.force)) + Vector3::from(p.torque);
            }
        }
        (f_sum, t_sum)
    }

    /// The observation of the current state: the sensors ([`crate::SensorConfig`]: encoders,
    /// contact switches, the IMU sample of this control period) and the base state as the
    /// truth (with [`crate::NoiseConfig`]'s noise if configured).
    pub fn observe(&mut self) -> Observation {
        let s = self.state();
        let sensors = self.config.sensors;
        let mut obs = Observation {
            t: self.t,
            q: s.q.map(|q| sensors.encoder(q)),
            qd: s.qd,
            tau: self.tau,
            base_position: s.base_position,
            base_orientation: s.base_orientation,
            base_linear_velocity: s.base_linear_velocity,
            base_angular_velocity: s.base_angular_velocity,
            foot_forces: std::array::from_fn(|i| self.foot_forces[i].force),
            contact: std::array::from_fn(|i| {
                self.foot_forces[i].normal_force > sensors.contact_threshold
            }),
            imu: self.imu.sample(),
        };
        let n = self.config.noise;
        let rng = &mut self.rng;
        let mut noisy = |x: &mut f64, sd: f64| {
            if sd > 0.0 {
                *x += Normal::new(0.0, sd).expect("sd > 0").sample(rng);
            }
        };
        for j in 0..NUM_JOINTS {
            noisy(&mut obs.q[j], n.joint_position);
            noisy(&mut obs.qd[j], n.joint_velocity);
        }
        for a in 0..3 {
            noisy(&mut obs.base_position[a], n.base_position);
            noisy(&mut obs.base_linear_velocity[a], n.base_linear_velocity);
            noisy(&mut obs.base_angular_velocity[a], n.base_angular_velocity);
            for f in obs.foot_forces.iter_mut() {
                noisy(&mut f[a], n.foot_force);
            }
        }
        if n.base_orientation > 0.0 {
            let mut rv = Vector3::zeros();
            for a in 0..3 {
                noisy(&mut rv[a], n.base_orientation);
            }
            obs.base_orientation = UnitQuaternion::from_scaled_axis(rv) * obs.base_orientation;
        }
        obs
    }

    /// The simulator's true base state (and joints), for evaluation and recording: what a
    /// state estimator's output is compared with. The same as [`Sim::state`].
    pub fn ground_truth(&self) -> RobotState {
        self.state()
    }

    /// The IMU's current gyro and accelerometer biases \[rad/s, m/s²\] (trunk frame).
    pub fn imu_biases(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.imu.biases()
    }

    /// Per foot: the contact force of the last substep.
    pub fn foot_forces(&self) -> &[FootForce; NUM_LEGS] {
        &self.foot_forces
    }

    /// Per foot: the friction memory (deflection, contact, sliding).
    pub fn foot_contacts(&self) -> &[FootContactState; NUM_LEGS] {
        &self.contact
    }

    /// Foot-sphere centres in the world \[m\].
    pub fn foot_positions(&self) -> [Vector3<f64>; NUM_LEGS] {
        std::array::from_fn(|i| self.foot_kinematics(i).0)
    }

    /// World poses of the trunk frame and every leg link frame (the links moved by the ab/ad,
    /// hip and knee joints, per leg), for visualisation: `(name, position, orientation)` with the
    /// URDF link names (the frames `RobotModel::visuals` are drawn in).
    pub fn link_poses(&self) -> Vec<(String, Vector3<f64>, UnitQuaternion<f64>)> {
        let s = self.state();
        let mut out = vec![(
            self.model.trunk_link.clone(),
            s.base_position,
            s.base_orientation,
        )];
        for leg in &self.model.legs {
            for (k, joint) in leg.joints.iter().enumerate() {
                let (p, r) = self.body_pose(self.links[leg.id.index()][k]);
                out.push((joint.link.clone(), p, r));
            }
        }
        out
    }

    /// Linear momentum \[kg m/s\] and angular momentum about the world origin \[kg m²/s\] of the
    /// whole robot.
    pub fn momentum(&self) -> (Vector3<f64>, Vector3<f64>) {
        let mb = self.mb();
        let v = mb.generalized_velocity();
        let (mut p, mut l) = (Vector3::zeros(), Vector3::zeros());
        for link in mb.links() {
            let rb = &self.world.bodies[link.rigid_body_handle()];
            let twist = mb.body_jacobian(link.link_id()) * v;
            let vc = Vector3::new(twist[0], twist[1], twist[2]);
            let w = Vector3::new(twist[3], twist[4], twist[5]);
            let m = rb.mass();
            let com = g2n(rb.mass_properties().world_com);
            let rot = quat_g2n(&rb.position().rotation);
            let i_local = Matrix3::from(
                rb.mass_properties()
                    .local_mprops
                    .reconstruct_inertia_matrix(),
            );
            let i_world = rot.to_rotation_matrix().matrix()
                * i_local
                * rot.to_rotation_matrix().matrix().transpose();
            p += vc * m;
            l += com.cross(&(vc * m)) + i_world * w;
        }
        (p, l)
    }

    /// Linear momentum, angular momentum about the world origin and the CoM of the robot.
    fn momentum_and_com(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (p, l) = self.momentum();
        (p, l, self.center_of_mass())
    }

    /// Whole-robot centre of mass in the world \[m\].
    pub fn center_of_mass(&self) -> Vector3<f64> {
        let mut c = Vector3::zeros();
        let mut m = 0.0;
        for link in self.mb().links() {
            let rb = &self.world.bodies[link.rigid_body_handle()];
            c += g2n(rb.mass_properties().world_com) * rb.mass();
            m += rb.mass();
        }
        c / m
    }

    /// Makes the step's change of total momentum equal the impulse of the external forces.
    ///
    /// Rapier's semi-implicit integration of the Coriolis terms lets the momentum of a free
    /// multibody drift at first order in the step (2e-3 relative over 1 s with legs swinging at
    /// 2 rad/s, measured). After each substep the trunk twist is corrected by the rigid motion of
    /// the whole robot whose momentum is the discrepancy, δ = I_locked⁻¹ (h* − h), so that
    /// Newton–Euler holds for the robot as a whole; the joint velocities are untouched.
    fn correct_momentum(
        &mut self,
        h: f64,
        p0: Vector3<f64>,
        l0: Vector3<f64>,
        c0: Vector3<f64>,
        ext_force: Vector3<f64>,
        ext_torque: Vector3<f64>,
    ) {
        let (p1, l1, c1) = self.momentum_and_com();
        let m = self.total_mass();
        let g = self.config.gravity_vector();
        let p_star = p0 + (ext_force + g * m) * h;
        let l_star = l0 + (ext_torque + (0.5 * (c0 + c1)).cross(&(g * m))) * h;
        let e_p = p_star - p1;
        let e_lc = (l_star - l1) - c1.cross(&e_p);
        // Locked (composite) inertia about the CoM.
        let mut i_c = Matrix3::zeros();
        for link in self.mb().links() {
            let rb = &self.world.bodies[link.rigid_body_handle()];
            let rot = quat_g2n(&rb.position().rotation);
            let r = rot.to_rotation_matrix();
            let i_local = Matrix3::from(
                rb.mass_properties()
                    .local_mprops
                    .reconstruct_inertia_matrix(),
            );
            let d = g2n(rb.mass_properties().world_com) - c1;
            i_c += r.matrix() * i_local * r.matrix().transpose()
                + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * rb.mass();
        }
        let Some(i_inv) = i_c.try_inverse() else {
            return;
        };
        let d_omega = i_inv * e_lc;
        let o = g2n(self.world.bodies[self.trunk].mass_properties().world_com);
        let d_v = (e_p + (c1 - o).cross(&d_omega) * m) / m;
        let World { multibodies, .. } = &mut self.world;
        let mb = multibodies
            .get_multibody_mut(self.multibody)
            .expect("multibody");
        let mut v = mb.generalized_velocity_mut();
        for a in 0..3 {
            v[a] += d_v[a];
            v[3 + a] += d_omega[a];
        }
    }

    /// Total mass in the simulation \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.mb()
            .links()
            .map(|l| self.world.bodies[l.rigid_body_handle()].mass())
            .sum()
    }
}
