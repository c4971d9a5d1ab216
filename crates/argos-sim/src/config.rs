//! Simulator parameters. Every `Default` is the thesis value, named in its doc comment.
//! All structs load from TOML (`SimConfig::from_toml_str`), missing fields taking their defaults.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::sensors::SensorConfig;
use crate::terrain::Terrain;

/// Friction law between foot and ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum FrictionModel {
    /// Stable at a 1 ms step (the default): a tangential spring-damper anchored where the foot
    /// touched down, capped at μs·F_N; beyond the cap the foot slides with μk·F_N and the anchor
    /// is dragged along (docs/simulator.md).
    StickSlipSpring {
        /// Tangential stiffness \[N/m\].
        stiffness: f64,
        /// Tangential damping \[N s/m\].
        damping: f64,
    },
    /// The thesis's continuous stick-slip law (2-42)–(2-43), regularised over the velocity
    /// threshold v_th. Stiff: stable only for physics steps of about 10 µs or less.
    Regularized,
}

impl Default for FrictionModel {
    fn default() -> Self {
        // k_t = 1e4 N/m matches the normal stiffness of 2.5.2. The tangential damping is explicit:
        // after a 5 cm drop at one 1 ms substep, b_t = 500 N s/m made the sliding feet chatter and
        // the robot creep forward at 0.2 m/s, b_t ≤ 200 N s/m settled (measured,
        // docs/simulator.md); 500 needs 2 substeps.
        FrictionModel::StickSlipSpring {
            stiffness: 1e4,
            damping: 2e2,
        }
    }
}

/// Foot–ground contact of section 2.5.2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactConfig {
    /// Normal stiffness k of (2-40) \[N/m\]: 1e4 for walking (2.5.2), 1e5 for the statics of 2.6.
    pub stiffness: f64,
    /// Normal damping b of (2-40) \[N s/m\]: 5e2 for walking, 1e4 for the statics of 2.6.
    pub damping: f64,
    /// Static friction coefficient μs (2.5.2: 0.9).
    pub mu_static: f64,
    /// Kinetic friction coefficient μk (2.5.2: 0.88).
    pub mu_kinetic: f64,
    /// Velocity threshold v_th of (2-43) \[m/s\] (2.5.2: 1e-3).
    pub velocity_threshold: f64,
    /// The friction law.
    pub friction: FrictionModel,
    /// Damp on rebound too. The thesis's (2-40) damps only while the penetration grows (false).
    pub damp_on_rebound: bool,
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig {
            stiffness: 1e4,
            damping: 5e2,
            mu_static: 0.9,
            mu_kinetic: 0.88,
            velocity_threshold: 1e-3,
            friction: FrictionModel::default(),
            damp_on_rebound: false,
        }
    }
}

impl ContactConfig {
    /// The stiff ground of the statics experiments of section 2.6 (k = 1e5, b = 1e4).
    pub fn statics_experiment() -> Self {
        ContactConfig {
            stiffness: 1e5,
            damping: 1e4,
            ..Default::default()
        }
    }
}

/// An external wrench on the trunk over a time window (a push).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Push {
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Force, world frame \[N\].
    pub force: [f64; 3],
    /// Torque, world frame \[N m\].
    pub torque: [f64; 3],
    /// Point of application in the trunk frame \[m\] (default: the trunk origin).
    pub point: [f64; 3],
}

impl Default for Push {
    fn default() -> Self {
        Push {
            start: 0.0,
            duration: 0.0,
            force: [0.0; 3],
            torque: [0.0; 3],
            point: [0.0; 3],
        }
    }
}

impl Push {
    /// True while the push acts at time `t` (start ≤ t < start + duration).
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && t < self.start + self.duration
    }
}

/// A rectangle of the ground with its own friction (ice, wet rock, a low-μ patch), the rest of
/// the contact law as everywhere.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionPatch {
    /// x range \[m\] (world).
    pub x: [f64; 2],
    /// y range \[m\] (world).
    pub y: [f64; 2],
    /// Static friction coefficient on the patch.
    pub mu_static: f64,
    /// Kinetic friction coefficient on the patch (≤ `mu_static`).
    pub mu_kinetic: f64,
}

impl FrictionPatch {
    /// Whether the point (x, y) lies on the patch.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x[0]..=self.x[1]).contains(&x) && (self.y[0]..=self.y[1]).contains(&y)
    }
}

/// Gaussian sensor noise (standard deviations; zero = noiseless, the default).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseConfig {
    /// Seed of the noise generator.
    pub seed: u64,
    /// Joint angle noise \[rad\].
    pub joint_position: f64,
    /// Joint speed noise \[rad/s\].
    pub joint_velocity: f64,
    /// Base position noise \[m\].
    pub base_position: f64,
    /// Base orientation noise (rotation vector) \[rad\].
    pub base_orientation: f64,
    /// Base linear velocity noise \[m/s\].
    pub base_linear_velocity: f64,
    /// Base angular velocity noise \[rad/s\].
    pub base_angular_velocity: f64,
    /// Foot force noise \[N\].
    pub foot_force: f64,
}

/// Everything the simulator needs besides the robot model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Control period: the time one [`crate::Sim::step`] advances \[s\] (default 1 ms, the
    /// design card's 1 kHz control rate; the thesis states no control rate: it ran Simscape with
    /// the variable-step solver ode15s, maximum step 1e-2 s, section 2.5.3).
    pub control_period: f64,
    /// Physics substeps per control period. The motor drivers and the contact are evaluated at
    /// every substep (the physics rate).
    pub substeps: usize,
    /// Gravity, world frame \[m/s²\] ((2-26) in argos axes).
    pub gravity: [f64; 3],
    /// Foot contact.
    pub contact: ContactConfig,
    /// The ground.
    pub terrain: Terrain,
    /// Override of the URDF torque limits \[N m\] (None: the URDF's `effort`, ±120 N m).
    pub torque_limit: Option<f64>,
    /// Pushes on the trunk.
    pub pushes: Vec<Push>,
    /// Patches of the ground with other friction coefficients (the first that contains a
    /// contact point applies).
    pub friction_patches: Vec<FrictionPatch>,
    /// Gaussian noise on the observation's joint and base fields.
    pub noise: NoiseConfig,
    /// The robot's own sensors: IMU, encoder resolution, contact threshold.
    pub sensors: SensorConfig,
    /// Correct the trunk twist after every substep so that the robot's total momentum changes by
    /// exactly the impulse of the external forces (docs/simulator.md). On by default.
    pub momentum_correction: bool,
    /// Stop every joint at its URDF position limits (a rigid one-sided constraint in the
    /// multibody solver). On by default.
    pub joint_hard_stops: bool,
    /// Ground contact for the trunk and the leg links as well as the feet, from the URDF's
    /// collision shapes ([`argos_kin::RobotModel::collisions`]), with the feet's contact law.
    /// On by default.
    pub body_contacts: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            control_period: 1e-3,
            substeps: 1,
            gravity: [0.0, 0.0, -argos_kin::GRAVITY],
            contact: ContactConfig::default(),
            terrain: Terrain::default(),
            torque_limit: None,
            pushes: Vec::new(),
            friction_patches: Vec::new(),
            noise: NoiseConfig::default(),
            sensors: SensorConfig::default(),
            momentum_correction: true,
            joint_hard_stops: true,
            body_contacts: true,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::Config {
            field: field.into(),
            reason: format!("must be positive and finite, got {v}"),
        })
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(SimError::Config {
            field: field.into(),
            reason: format!("must be non-negative and finite, got {v}"),
        })
    }
}

impl SimConfig {
    /// The contact law at the ground point (x, y): [`SimConfig::contact`] with the friction of
    /// the first patch there.
    pub fn contact_at(&self, x: f64, y: f64) -> ContactConfig {
        match self.friction_patches.iter().find(|p| p.contains(x, y)) {
            Some(p) => ContactConfig {
                mu_static: p.mu_static,
                mu_kinetic: p.mu_kinetic,
                ..self.contact
            },
            None => self.contact,
        }
    }

    /// The defaults with enough physics substeps for `model`'s feet: the contact force of a
    /// foot is explicit in the step, and its damping b acts on the calf (with the foot, mass
    /// m) as an explicit rate b h / m, which must stay below 2 (stability) and is kept ≤ 1
    /// here: substeps = ⌈control period · b / m⌉ for the lightest calf. Argos and HyQ need one;
    /// Go1, Go2 and A1 (calves of 0.2 kg) three; Solo12 (0.038 kg) fourteen (measured with
    /// framework 2: with one substep Solo12's force-controlled stance legs chatter and it falls
    /// standing, with ten it trots at 0.5 m/s; Go2 falls at 0.6 m/s with one and trots with
    /// three).
    pub fn for_robot(model: &argos_kin::RobotModel) -> SimConfig {
        let c = SimConfig::default();
        let lightest = model
            .legs
            .iter()
            .map(|l| l.links[argos_kin::JOINTS_PER_LEG - 1].mass)
            .fold(f64::INFINITY, f64::min);
        let rate = c.control_period * c.contact.damping / lightest;
        SimConfig {
            substeps: (rate.ceil() as usize).max(1),
            ..c
        }
    }

    /// Parses a TOML configuration; missing fields take their defaults. The result is validated.
    pub fn from_toml_str(text: &str) -> Result<SimConfig> {
        let c: SimConfig =
            toml::from_str(text).map_err(|e| SimError::ConfigParse(e.to_string()))?;
        c.validate()?;
        Ok(c)
    }

    /// The configuration as TOML (what a run records in its metadata).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a SimConfig always serialises")
    }

    /// Gravity as a vector.
    pub fn gravity_vector(&self) -> Vector3<f64> {
        Vector3::from(self.gravity)
    }

    /// Physics step \[s\].
    pub fn physics_dt(&self) -> f64 {
        self.control_period / self.substeps as f64
    }

    /// Rejects values outside their physical domain, naming the field.
    pub fn validate(&self) -> Result<()> {
        positive("control_period", self.control_period)?;
        if self.substeps == 0 || self.substeps > 10_000 {
            return Err(SimError::Config {
                field: "substeps".into(),
                reason: format!("must be in 1..=10000, got {}", self.substeps),
            });
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(SimError::Config {
                field: "gravity".into(),
                reason: "must be finite".into(),
            });
        }
        let c = &self.contact;
        positive("contact.stiffness", c.stiffness)?;
        non_negative("contact.damping", c.damping)?;
        non_negative("contact.mu_static", c.mu_static)?;
        non_negative("contact.mu_kinetic", c.mu_kinetic)?;
        if c.mu_kinetic > c.mu_static {
            return Err(SimError::Config {
                field: "contact.mu_kinetic".into(),
                reason: format!(
                    "kinetic friction {} exceeds static friction {}",
                    c.mu_kinetic, c.mu_static
                ),
            });
        }
        positive("contact.velocity_threshold", c.velocity_threshold)?;
        if let FrictionModel::StickSlipSpring { stiffness, damping } = c.friction {
            positive("contact.friction.stiffness", stiffness)?;
            non_negative("contact.friction.damping", damping)?;
        }
        if let Some(t) = self.torque_limit {
            positive("torque_limit", t)?;
        }
        for (i, p) in self.pushes.iter().enumerate() {
            let vals = [p.start, p.duration]
                .iter()
                .chain(&p.force)
                .chain(&p.torque)
                .chain(&p.point)
                .all(|v| v.is_finite());
            if !vals || p.duration < 0.0 {
                return Err(SimError::Config {
                    field: format!("pushes[{i}]"),
                    reason: "values must be finite, duration ≥ 0".into(),
                });
            }
        }
        for (i, p) in self.friction_patches.iter().enumerate() {
            let finite = p.x.iter().chain(&p.y).all(|v| v.is_finite());
            if !finite || p.x[0] > p.x[1] || p.y[0] > p.y[1] {
                return Err(SimError::Config {
                    field: format!("friction_patches[{i}]"),
                    reason: "ranges must be finite with min ≤ max".into(),
                });
            }
            non_negative(&format!("friction_patches[{i}].mu_static"), p.mu_static)?;
            non_negative(&format!("friction_patches[{i}].mu_kinetic"), p.mu_kinetic)?;
            if p.mu_kinetic > p.mu_static {
                return Err(SimError::Config {
                    field: format!("friction_patches[{i}].mu_kinetic"),
                    reason: "must not exceed mu_static".into(),
                });
            }
        }
        let n = &self.noise;
        for (f, v) in [
            ("noise.joint_position", n.joint_position),
            ("noise.joint_velocity", n.joint_velocity),
            ("noise.base_position", n.base_position),
            ("noise.base_orientation", n.base_orientation),
            ("noise.base_linear_velocity", n.base_linear_velocity),
            ("noise.base_angular_velocity", n.base_angular_velocity),
            ("noise.foot_force", n.foot_force),
        ] {
            non_negative(f, v)?;
        }
        self.sensors.validate()?;
        self.terrain.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_round_trip_and_defaults() {
        let c = SimConfig::default();
        let back = SimConfig::from_toml_str(&c.to_toml_string()).unwrap();
        assert_eq!(back, c);
        let partial =
            SimConfig::from_toml_str("substeps = 4\n[contact]\nstiffness = 1e5\ndamping = 1e4\n")
                .unwrap();
        assert_eq!(partial.substeps, 4);
        assert_eq!(partial.contact.stiffness, 1e5);
        assert_eq!(partial.contact.mu_static, 0.9);
    }

    #[test]
    fn a_robot_gets_substeps_for_its_lightest_calf() {
        let argos = argos_kin::RobotModel::argos().unwrap();
        assert_eq!(SimConfig::for_robot(&argos), SimConfig::default());
        for (name, want) in [("go1", 3), ("solo12", 14), ("hyq", 1)] {
            let m = argos_kin::RobotModel::named(name).unwrap();
            let calf = m
                .legs
                .iter()
                .map(|l| l.links[2].mass)
                .fold(f64::INFINITY, f64::min);
            let c = SimConfig::for_robot(&m);
            println!("{name}: calf {calf:.3} kg, {} substeps", c.substeps);
            assert_eq!(c.substeps, want, "{name}");
            assert!(c.control_period * c.contact.damping / c.substeps as f64 / calf <= 1.0);
        }
    }

    #[test]
    fn invalid_configs_are_typed_errors() {
        let e = SimConfig::from_toml_str("[contact]\nstiffness = -1.0\n").unwrap_err();
        assert!(
            matches!(&e, SimError::Config { field, .. } if field == "contact.stiffness"),
            "{e}"
        );
        assert!(matches!(
            SimConfig::from_toml_str("substeps = 0"),
            Err(SimError::Config { .. })
        ));
        assert!(matches!(
            SimConfig::from_toml_str("no_such_field = 1"),
            Err(SimError::ConfigParse(_))
        ));
        assert!(matches!(
            SimConfig::from_toml_str("[contact]\nmu_static = 0.5\nmu_kinetic = 0.8\n"),
            Err(SimError::Config { .. })
        ));
    }
}
