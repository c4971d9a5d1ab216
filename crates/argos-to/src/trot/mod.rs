//! The phase-based trajectory optimisation of the Argos trot (thesis 4.4, Appendix F).
//!
//! Single-rigid-body dynamics (4-52)–(4-53) with the Euler-rate map (2-29), state (4-55)
//! x = [r, ṙ, θ, ω] in argos axes (x forward, y left, z up; see docs/conventions.md), Hermite–
//! Simpson collocation (4-56)–(4-59) (separated form, midpoints as variables) on segments of
//! h. The feet are parameterised by phase (4.4.7), per leg and per phase of a
//! [`ContactSchedule`]:
//! - **stance**: one constant position, its height given by the terrain (4-62)–(4-63), so no
//!   slip holds by construction; forces are variables at the stance's collocation points (zero
//!   at its touch-down and lift-off points, as Appendix F sets them), interpolated by one
//!   quadratic per segment (4-70);
//! - **swing**: the interior collocation points' positions are variables; the swing is the
//!   Lagrange polynomial through them and the adjacent stance positions (a quartic for a swing
//!   of two segments, (4-73)–(4-82)); forces are zero (4-66).
//!
//! Constraints: the foot box around the nominal foot position (4-60)–(4-61) with Table 4-6's
//! offsets, in the body frame (the body rotation included) or, as Appendix F did, without the
//! rotation ([`TrotSetup::rotate_foot_box`]); unilateral normal force up to 3 m g (4-64); the
//! friction pyramid (4-65); the swing feet above the terrain; |v_z| ≤ 0.3 m/s and the CoM
//! height band of 4.4.12; the initial state fixed; v_x ≤ 0 at the end; optionally C¹ continuity
//! of the force between the quadratic pieces of a stance (4.4.13's suggestion).
//!
//! Objective (4-50) with Q (4-85) and R (4-86) as Appendix F sets them, integrated with
//! Simpson's rule. The initial guess is Appendix F's.
//!
//! **Free phase durations** (beyond the thesis, in the spirit of its ref. \[63\], TOWR):
//! with [`TrotSetup::phase_durations`] the duration of every phase of the whole robot
//! ([`ContactSchedule::phases`]: a maximal run of segments over which no leg changes between
//! stance and swing) is a decision variable within bounds, its segments sharing it equally.
//! The variables are the phase boundary times t_0 = 0 < t_1 < … < t_J = T (T fixed to the
//! schedule's horizon), so each term depends on the two or three boundaries around it; the
//! collocation defects, the Simpson weights of the objective, the reference x₀ + v t, the
//! swing reference's progress and the C¹ force condition use the real segment durations.
//!
//! The NLP is an [`Elements`] problem: every term depends on a handful of variables, so the
//! derivatives are exact (forward-mode AD per term) and the KKT matrix is banded in time.

mod plan;
mod schedule;

pub use plan::{Plan, PlanJoints, PlanSample};
pub use schedule::{ContactSchedule, GaitPhase, LEG_NAMES, LEGS, Phase, PhaseSpan};

use crate::ad::Scalar;
use serde::{Deserialize, Serialize};

use crate::elements::{ElementNlp, Elements};
use crate::ipm::{IpmOptions, SolveError, Status, solve};
use crate::nlp::INF;

/// Errors of the trajectory optimisation.
#[derive(Debug, thiserror::Error)]
pub enum TrotError {
    /// The setup is inconsistent (message says what).
    #[error("invalid trajectory-optimisation setup: {0}")]
    InvalidSetup(String),
    /// The solver could not start or run.
    #[error("solver error: {0}")]
    Solver(#[from] SolveError),
    /// The solver stopped without an optimal (or acceptable) point.
    #[error(
        "the trajectory optimisation did not converge: {status:?} after {iterations} iterations; violated constraint groups: {violated}"
    )]
    NotConverged {
        /// The solver's status.
        status: Status,
        /// Iterations taken.
        iterations: usize,
        /// The constraint groups violated at the last iterate, with their largest violation.
        violated: String,
        /// The last iterate's plan, for inspection.
        plan: Box<Plan>,
    },
}

/// A terrain height field z = h(x, y), smooth so that stance heights have derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Terrain {
    /// z = 0.
    Flat,
    /// A step of `height` at x = `x` (positive: up), smoothed over `width` by a logistic
    /// (z = height / (1 + exp(−(x − x_step)/width))).
    Step {
        /// Where the step is \[m\].
        x: f64,
        /// Its height \[m\].
        height: f64,
        /// Smoothing length \[m\].
        width: f64,
    },
}

impl Terrain {
    /// The height at (x, y).
    pub fn height<D: Scalar>(&self, x: D, _y: D) -> D {
        match *self {
            Terrain::Flat => D::from(0.0),
            Terrain::Step {
                x: xs,
                height,
                width,
            } => ((-(x - xs) / width).exp() + 1.0).recip() * height,
        }
    }

    fn is_flat(&self) -> bool {
        matches!(self, Terrain::Flat)
    }
}

/// The trajectory-optimisation problem (thesis 4.4, Appendix F).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrotSetup {
    /// Total mass m \[kg\] (Appendix F: 52.96).
    pub mass: f64,
    /// Inertia about the CoM, world-parallel axes, argos axes \[kg m²\] (Appendix F's, mapped
    /// with docs/conventions.md).
    pub inertia: [[f64; 3]; 3],
    /// Gravity \[m/s²\].
    pub gravity: f64,
    /// The contact schedule (and h).
    pub schedule: ContactSchedule,
    /// Nominal foot positions relative to the CoM, body frame, legs FL, FR, RL, RR \[m\].
    pub nominal_feet: [[f64; 3]; LEGS],
    /// Foot box (4-60): lower offsets from the nominal position, per leg (x, y, z) \[m\].
    pub box_lower: [[f64; 3]; LEGS],
    /// Upper offsets.
    pub box_upper: [[f64; 3]; LEGS],
    /// Whether the box is in the body frame, ᴮR_I (p − r) (the thesis's (4-60)); Appendix F left
    /// the rotation out (`false`).
    pub rotate_foot_box: bool,
    /// Friction coefficient μ (4-65).
    pub friction: f64,
    /// Largest normal force \[N\] (4.4.9: three times the body weight).
    pub max_normal_force: f64,
    /// Lower bound of the normal force of the legs in stance at the final point \[N\]
    /// (Appendix F: 200).
    pub final_normal_force: f64,
    /// |v_z| bound \[m/s\] (Appendix F: 0.3).
    pub max_vertical_speed: f64,
    /// CoM height band around the nominal height \[m\] (4.4.12; Appendix F leaves it to the foot
    /// box, which implies ±0.05 on flat ground).
    pub height_band: f64,
    /// Target mean forward velocity \[m/s\]: the reference x(t) = x₀ + v t and the initial
    /// velocity.
    pub vx: f64,
    /// Nominal CoM height \[m\] (Appendix F: 0.9231, hip −36°, knee 72°).
    pub com_height: f64,
    /// State weights Q (4-85), diagonal, argos state order [r, ṙ, θ, ω].
    pub q: [f64; 12],
    /// Normal-force weight R (4-86).
    pub r: f64,
    /// C¹ continuity of the force between the quadratic pieces of a stance (4.4.13).
    pub force_continuity: bool,
    /// Weight of the tangential forces f_x² + f_y² in the objective (Appendix F: 0). Appendix
    /// F's objective leaves them undetermined: +c at a stance's nodes and −c/2 at its
    /// midpoints changes no collocation row, so two solvers return the same J with tangential
    /// forces 100 N apart. A small weight makes them unique.
    pub tangential_force_weight: f64,
    /// Shaping of the swings (Appendix F: none, its swing points are undetermined apart from
    /// the foot box and z ≥ 0, so an interior-point solver leaves them at the centre of their
    /// box).
    pub swing: Option<SwingShaping>,
    /// The terrain.
    pub terrain: Terrain,
    /// The CoM must end at or beyond this x \[m\] (a hard target; Appendix F has the target
    /// only in the objective's reference, which can always be met by lagging behind it).
    pub final_x_min: Option<f64>,
    /// Free phase durations (`None`: every segment lasts the schedule's h, as the thesis).
    /// Absent from older JSON setups, and left out of the JSON when `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_durations: Option<PhaseDurationBounds>,
}

/// Bounds of the free phase durations, as factors of each phase's nominal duration (its
/// segments × h): min_factor · n h ≤ T_phase ≤ max_factor · n h. The sum of the phases stays
/// the schedule's horizon N h (a free horizon would shrink to cut the time-integrated
/// objective, and the reference x₀ + v t would no longer compare plans of the same length).
/// min_factor ≤ 1 ≤ max_factor, so the fixed-h plan is feasible for the free problem.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseDurationBounds {
    /// Shortest phase as a fraction of its nominal duration (0 < min_factor ≤ 1).
    pub min_factor: f64,
    /// Longest phase as a multiple of its nominal duration (max_factor ≥ 1).
    pub max_factor: f64,
}

/// A reference for the swing points: the straight line from lift-off to touch-down raised by
/// `height` · 4u(1 − u) (u the swing's progress), weighted by `weight`; and the vertical box
/// top of a swing foot (how much closer to the hip than nominal it may come).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SwingShaping {
    /// Apex height of the reference above the line \[m\].
    pub height: f64,
    /// Weight of ‖p − p_ref‖² \[1/m²\] (Simpson-weighted like the rest of (4-50)).
    pub weight: f64,
    /// Vertical box top of swing feet above the nominal foot height \[m\] (Table 4-6's 0.05 m
    /// leaves a swing only 3 cm of clearance).
    pub retraction: f64,
}

/// argos index of a state component.
const VX: usize = 3;
const VZ: usize = 5;
const Z: usize = 2;

impl TrotSetup {
    /// Appendix F's problem for a target velocity `vx`: 4 steps of the trot, h = 0.3 s, the
    /// robot's mass, inertia and nominal feet, Table 4-6's foot box (without the body rotation,
    /// as Appendix F), μ = 0.8, Q with 1e-4 on the height and 0 on v_x, R = 1e-3.
    pub fn appendix_f(vx: f64) -> TrotSetup {
        let mass = 52.96;
        let g = 9.81;
        // Thesis [3.7223 0.6859 0; 0.6859 8.1901 0; 0 0 8.8015] (x, y up, z right) in argos
        // axes: [Ixx −Ixz Ixy; · Izz −Iyz; · · Iyy].
        let inertia = [
            [3.7223, 0.0, 0.6859],
            [0.0, 8.8015, 0.0],
            [0.6859, 0.0, 8.1901],
        ];
        let h0 = 0.9231;
        // Appendix F's p_nom (x, y up, z right) → argos (x, −z, y).
        let nominal_feet = [
            [0.42, 0.23, -h0],
            [0.42, -0.23, -h0],
            [-0.44, 0.23, -h0],
            [-0.44, -0.23, -h0],
        ];
        // Table 4-6: x ±0.4, vertical ±0.05, lateral inner 0.03 / outer 0.2.
        let left_lo = [-0.4, -0.03, -0.05];
        let left_hi = [0.4, 0.2, 0.05];
        let right_lo = [-0.4, -0.2, -0.05];
        let right_hi = [0.4, 0.03, 0.05];
        let mut q = [1.0; 12];
        q[Z] = 1e-4;
        q[VX] = 0.0;
        TrotSetup {
            mass,
            inertia,
            gravity: g,
            schedule: ContactSchedule::trot(4, 0.3, 2, 1),
            nominal_feet,
            box_lower: [left_lo, right_lo, left_lo, right_lo],
            box_upper: [left_hi, right_hi, left_hi, right_hi],
            rotate_foot_box: false,
            friction: 0.8,
            max_normal_force: 3.0 * mass * g,
            final_normal_force: 200.0,
            max_vertical_speed: 0.3,
            height_band: 0.05,
            vx,
            com_height: h0,
            q,
            r: 1e-3,
            force_continuity: false,
            tangential_force_weight: 0.0,
            swing: None,
            terrain: Terrain::Flat,
            final_x_min: None,
            phase_durations: None,
        }
    }

    /// Appendix F's problem with the robot's own numbers instead of the thesis's: total mass,
    /// composite inertia and CoM at its walking posture ([`argos_kin::RobotModel::walking_stance`];
    /// Argos: hip −36°, knee 72°, Table 4-3), and the nominal feet as the contact points (foot
    /// centre minus the foot radius) relative to that CoM. This is the plan a simulated or real
    /// robot can track: its CoM height and footholds are the robot's. For a robot of another
    /// size than Argos, the durations, the foot box, the swing and the speed and height bounds
    /// are carried over by dynamic similarity ([`argos_kin::Similarity`]: lengths λ, times √λ,
    /// forces μ), so that it plans the trot Argos plans at the same Froude number.
    pub fn for_robot(model: &argos_kin::RobotModel, vx: f64) -> TrotSetup {
        let q = model.walking_stance;
        let c = model.composite_inertial(&q);
        let feet = model.foot_positions_body(&q);
        let mut setup = TrotSetup::appendix_f(vx);
        setup.mass = c.mass;
        setup.inertia = std::array::from_fn(|r| std::array::from_fn(|k| c.inertia[(r, k)]));
        setup.nominal_feet = std::array::from_fn(|leg| {
            let p =
                feet[leg] - c.com - nalgebra::Vector3::new(0.0, 0.0, model.legs[leg].foot_radius);
            [p.x, p.y, p.z]
        });
        setup.com_height = -setup.nominal_feet.iter().map(|f| f[2]).sum::<f64>() / LEGS as f64;
        setup.max_normal_force = 3.0 * c.mass * setup.gravity;
        // A plan to be tracked needs definite forces and swings: framework 2's 8 cm swing
        // apex (4.3.10) with room for it in the box, and tangential forces made unique.
        setup.tangential_force_weight = 1e-5;
        setup.swing = Some(SwingShaping {
            height: 0.08,
            weight: 100.0,
            retraction: 0.15,
        });
        // Argos's own ratios are exactly 1: its setup is unchanged bit for bit. (The embedded
        // Argos model always loads; argos-kin's tests read it.)
        if let Ok(argos) = argos_kin::RobotModel::argos() {
            setup.scale(argos_kin::Similarity::between(&argos, model));
        }
        setup
    }

    /// Carries the durations, lengths, speeds and forces of the setup over to a robot `s` from
    /// the one it was made for (the mass, inertia, nominal feet and height are the robot's own
    /// and are not touched; the weights neither).
    fn scale(&mut self, s: argos_kin::Similarity) {
        let (len, tau) = (s.length, s.time());
        self.schedule.h *= tau;
        for b in self.box_lower.iter_mut().chain(self.box_upper.iter_mut()) {
            for v in b.iter_mut() {
                *v *= len;
            }
        }
        self.final_normal_force *= s.force();
        self.max_vertical_speed *= s.speed();
        self.height_band *= len;
        if let Some(sw) = &mut self.swing {
            sw.height *= len;
            sw.retraction *= len;
        }
    }

    /// The initial state: at the origin, nominal height, level, moving at `vx`.
    pub fn initial_state(&self) -> [f64; 12] {
        let mut x = [0.0; 12];
        x[Z] = self.com_height;
        x[VX] = self.vx;
        x
    }

    /// Checks the numbers (finite, positive where they must be) and the schedule.
    pub fn validate(&self) -> Result<(), TrotError> {
        self.schedule.validate()?;
        let bad = |what: &str, v: f64| {
            Err(TrotError::InvalidSetup(format!(
                "{what} must be finite and positive, got {v}"
            )))
        };
        for (what, v) in [
            ("mass", self.mass),
            ("gravity", self.gravity),
            ("friction", self.friction),
            ("max_normal_force", self.max_normal_force),
            ("max_vertical_speed", self.max_vertical_speed),
            ("height_band", self.height_band),
            ("com_height", self.com_height),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(what, v);
            }
        }
        let all = self
            .inertia
            .iter()
            .flatten()
            .chain(self.nominal_feet.iter().flatten())
            .chain(self.box_lower.iter().flatten())
            .chain(self.box_upper.iter().flatten())
            .chain(&self.q)
            .chain([
                &self.r,
                &self.vx,
                &self.final_normal_force,
                &self.tangential_force_weight,
            ])
            .chain(self.final_x_min.as_ref());
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(TrotError::InvalidSetup(
                "a number of the setup is NaN or infinite".into(),
            ));
        }
        for leg in 0..LEGS {
            for i in 0..3 {
                if self.box_lower[leg][i] > self.box_upper[leg][i] {
                    return Err(TrotError::InvalidSetup(format!(
                        "foot box of leg {}: lower offset {} > upper {} on axis {i}",
                        LEG_NAMES[leg], self.box_lower[leg][i], self.box_upper[leg][i]
                    )));
                }
            }
        }
        if let Some(sw) = &self.swing
            && ![sw.height, sw.weight, sw.retraction]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0)
        {
            return Err(TrotError::InvalidSetup(
                "swing shaping: height, weight and retraction must be finite and ≥ 0".into(),
            ));
        }
        if let Terrain::Step { x, height, width } = self.terrain
            && !(x.is_finite() && height.is_finite() && width.is_finite() && width > 0.0)
        {
            return Err(TrotError::InvalidSetup(format!(
                "step terrain: x, height must be finite and width positive, got {x}, {height}, {width}"
            )));
        }
        if self.q.iter().any(|v| *v < 0.0) || self.r < 0.0 || self.tangential_force_weight < 0.0 {
            return Err(TrotError::InvalidSetup(
                "the weights Q and R must be ≥ 0".into(),
            ));
        }
        if let Some(b) = &self.phase_durations
            && !(b.min_factor.is_finite()
                && b.max_factor.is_finite()
                && b.min_factor > 0.0
                && b.min_factor <= 1.0
                && b.max_factor >= 1.0)
        {
            return Err(TrotError::InvalidSetup(format!(
                "phase durations: need 0 < min_factor ≤ 1 ≤ max_factor, got {} and {}",
                b.min_factor, b.max_factor
            )));
        }
        let i = nalgebra::Matrix3::from_fn(|r, c| self.inertia[r][c]);
        if (i - i.transpose()).norm() > 1e-12 * i.norm()
            || i.symmetric_eigenvalues().iter().any(|e| *e <= 0.0)
        {
            return Err(TrotError::InvalidSetup(
                "the inertia must be symmetric positive definite".into(),
            ));
        }
        if self.final_normal_force > self.max_normal_force {
            return Err(TrotError::InvalidSetup(format!(
                "final_normal_force {} exceeds max_normal_force {}",
                self.final_normal_force, self.max_normal_force
            )));
        }
        Ok(())
    }

    /// Builds the NLP.
    pub fn problem(&self) -> Result<TrotProblem, TrotError> {
        self.validate()?;
        Ok(TrotProblem::new(self.clone()))
    }

    /// Builds and solves the NLP; an optimal point becomes a [`Plan`].
    pub fn solve(&self, options: &IpmOptions) -> Result<TrotSolution, TrotError> {
        self.run(options, None)
    }

    /// [`TrotSetup::solve`] started at a plan of the same schedule (e.g. the fixed-h plan for
    /// the free-duration problem) instead of Appendix F's guess.
    pub fn solve_from(
        &self,
        options: &IpmOptions,
        start: &Plan,
    ) -> Result<TrotSolution, TrotError> {
        self.run(options, Some(start))
    }

    fn run(&self, options: &IpmOptions, start: Option<&Plan>) -> Result<TrotSolution, TrotError> {
        let problem = self.problem()?;
        let (n, m) = (problem.num_vars, problem.num_rows);
        let x0 = start.map(|p| problem.point(p)).transpose()?;
        let mut nlp = ElementNlp::new(problem);
        if let Some(x0) = x0 {
            nlp = nlp
                .with_initial_point(x0)
                .map_err(|e| TrotError::InvalidSetup(e.to_string()))?;
        }
        let sol = solve(&mut nlp, options)?;
        let problem = &nlp.elements;
        let plan = problem.plan(&sol.x);
        let violations = problem.violations(&sol.x, &sol.constraints);
        match sol.status {
            Status::Optimal | Status::TargetReached => {}
            status => {
                let violated = violations
                    .iter()
                    .filter(|(_, v)| *v > 1e-6)
                    .map(|(g, v)| format!("{g} ({v:.2e})"))
                    .collect::<Vec<_>>();
                return Err(TrotError::NotConverged {
                    status,
                    iterations: sol.iterations,
                    violated: if violated.is_empty() {
                        "none (the point is feasible but not optimal)".into()
                    } else {
                        violated.join(", ")
                    },
                    plan: Box::new(plan),
                });
            }
        }
        Ok(TrotSolution {
            num_variables: n,
            num_constraints: m,
            mean_vx: plan.mean_velocity(1000)[0],
            violations,
            plan,
            iterations: sol.iterations,
            objective: sol.objective,
            max_violation: sol.max_violation,
            solve_time: sol.solve_time,
            callback_time: sol.callback_time,
            linear_solver_time: sol.linear_solver_time,
            status: sol.status,
        })
    }
}

/// A solved trajectory optimisation.
#[derive(Debug, Clone, Serialize)]
pub struct TrotSolution {
    /// The plan.
    pub plan: Plan,
    /// Decision variables.
    pub num_variables: usize,
    /// Constraint rows.
    pub num_constraints: usize,
    /// Solver status.
    pub status: Status,
    /// Iterations.
    pub iterations: usize,
    /// Objective (4-50).
    pub objective: f64,
    /// Largest violation of a constraint or bound.
    pub max_violation: f64,
    /// Largest violation per constraint group.
    pub violations: Vec<(String, f64)>,
    /// Mean planned forward velocity: the mean of v_x of the state interpolant at 1000 uniform
    /// samples, as Appendix F computes it \[m/s\].
    pub mean_vx: f64,
    /// Solve time \[s\].
    pub solve_time: f64,
    /// Of which in callbacks \[s\].
    pub callback_time: f64,
    /// Of which in the linear solver \[s\].
    pub linear_solver_time: f64,
}

/// Where a foot's position at a collocation point comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FootVars {
    /// A stance position (x, y); z is the terrain's.
    Stance([usize; 2]),
    /// A free point (x, y, z) of a swing.
    Free([usize; 3]),
}

impl FootVars {
    fn vars(&self) -> Vec<usize> {
        match self {
            FootVars::Stance(v) => v.to_vec(),
            FootVars::Free(v) => v.to_vec(),
        }
    }
}

/// A term of the NLP.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Term {
    /// Per segment and state component: x_{k+1} − x_k (+ h g for v_z) and x_m − (x_k + x_{k+1})/2.
    StateDiff { seg: usize, comp: usize },
    /// Segment point q (0, 1, 2): the ṙ = v part of F.
    Velocity { seg: usize, q: usize },
    /// The force part Σf/m of v̇, one leg.
    Force { seg: usize, q: usize, leg: usize },
    /// θ̇ = E(θ) ω.
    EulerRate { seg: usize, q: usize },
    /// −I⁻¹ (ω × I ω).
    Gyro { seg: usize, q: usize },
    /// I⁻¹ (p − r) × f, one leg.
    Torque { seg: usize, q: usize, leg: usize },
    /// The foot box at a point (3 rows).
    FootBox { point: usize, leg: usize },
    /// The friction pyramid at a point (4 rows).
    Friction { point: usize, leg: usize },
    /// A swing point above non-flat terrain.
    Clearance { point: usize, leg: usize },
    /// C¹ force continuity at an inner stance node (3 rows).
    ForceSlope { point: usize, leg: usize },
    /// The CoM height above the terrain under it, on non-flat terrain (1 row).
    HeightBand { point: usize },
    /// Free durations: t_{j+1} − t_j of phase j within its bounds (1 row).
    PhaseDuration { phase: usize },
}

/// A term of the objective.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ObjTerm {
    /// Q_ii (x_i − x_ref,i)² at a point.
    State { point: usize, comp: usize },
    /// R f_z² of one leg at a point.
    NormalForce { point: usize },
    /// The tangential-force weight times f_x² + f_y².
    TangentialForce { point: usize },
    /// The swing reference at a swing point with progress u; the variables are the point's,
    /// then the lift-off and the touch-down point's (2 for a stance position, 3 for a free one).
    Swing {
        point: usize,
        u: f64,
        n_lift: usize,
        lift: usize,
        land: usize,
    },
}

/// The free phase durations: the phases, each segment's phase and the variables of the
/// boundary times t_0 … t_J.
struct Timing {
    phases: Vec<GaitPhase>,
    seg_phase: Vec<usize>,
    vars: Vec<usize>,
}

/// The boundary times an element depends on: `tail` holds the values of boundaries `bnd`
/// (the last variables of the element).
struct Clock<'a, D> {
    tail: &'a [D],
    bnd: &'a [usize],
}

impl<D: Copy> Clock<'_, D> {
    fn tau(&self, j: usize) -> D {
        let i = self
            .bnd
            .iter()
            .position(|&b| b == j)
            .expect("the element lists the boundary");
        self.tail[i]
    }
}

/// The transcribed problem: variable layout, terms and rows.
pub struct TrotProblem {
    /// The setup.
    pub setup: TrotSetup,
    n_seg: usize,
    num_vars: usize,
    num_rows: usize,
    feet: Vec<[FootVars; LEGS]>,
    forces: Vec<[Option<[usize; 3]>; LEGS]>,
    terms: Vec<(Term, Vec<usize>, Vec<usize>)>,
    objective_terms: Vec<(ObjTerm, Vec<usize>)>,
    inertia_inv: nalgebra::Matrix3<f64>,
    /// Constraint groups: (name, rows).
    groups: Vec<(String, Vec<usize>)>,
    /// Free phase durations.
    timing: Option<Timing>,
    /// Per constraint term, the boundaries (indices into `timing.vars`) appended to its
    /// variables.
    term_bnd: Vec<Vec<usize>>,
    /// The same per objective term.
    obj_bnd: Vec<Vec<usize>>,
}

/// Quadrature and Hermite coefficients of F at segment point q in the rows A (4-58) and B (4-59).
fn coefficients(q: usize) -> (f64, f64) {
    match q {
        0 => (-1.0 / 6.0, -1.0 / 8.0),
        1 => (-4.0 / 6.0, 0.0),
        _ => (-1.0 / 6.0, 1.0 / 8.0),
    }
}

impl TrotProblem {
    fn new(setup: TrotSetup) -> TrotProblem {
        let n_seg = setup.schedule.segments();
        let n_pts = 2 * n_seg + 1;
        let mut next = 12 * n_pts;
        let mut alloc = |k: usize| {
            let v: Vec<usize> = (next..next + k).collect();
            next += k;
            v
        };
        let mut feet: Vec<[Option<FootVars>; LEGS]> = vec![[None; LEGS]; n_pts];
        let mut forces: Vec<[Option<[usize; 3]>; LEGS]> = vec![[None; LEGS]; n_pts];
        for leg in 0..LEGS {
            for span in setup.schedule.spans(leg) {
                let (a, b) = (2 * span.first, 2 * span.end);
                if span.contact {
                    let v = alloc(2);
                    for p in a..=b {
                        feet[p][leg] = Some(FootVars::Stance([v[0], v[1]]));
                    }
                    let lo = if span.first > 0 { a + 1 } else { a };
                    let hi = if span.end < n_seg { b - 1 } else { b };
                    for p in lo..=hi {
                        let f = alloc(3);
                        forces[p][leg] = Some([f[0], f[1], f[2]]);
                    }
                }
            }
            for p in 0..n_pts {
                if feet[p][leg].is_none() {
                    let v = alloc(3);
                    feet[p][leg] = Some(FootVars::Free([v[0], v[1], v[2]]));
                }
            }
        }
        let timing = setup.phase_durations.map(|_| {
            let phases = setup.schedule.phases();
            let vars = alloc(phases.len() + 1);
            let mut seg_phase = vec![0; n_seg];
            for (j, ph) in phases.iter().enumerate() {
                seg_phase[ph.first..ph.end].fill(j);
            }
            Timing {
                phases,
                seg_phase,
                vars,
            }
        });
        let feet: Vec<[FootVars; LEGS]> = feet
            .into_iter()
            .map(|f| f.map(|v| v.expect("every point has a foot")))
            .collect();
        let num_vars = next;
        let sv = |p: usize, i: usize| 12 * p + i;
        let mut terms = Vec::new();
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        // Dynamics rows: segment k has A rows 24k..24k+12 and B rows 24k+12..24k+24.
        let rows_of = |k: usize, q: usize, comps: std::ops::Range<usize>| -> Vec<usize> {
            let mut r: Vec<usize> = comps.clone().map(|i| 24 * k + i).collect();
            if q != 1 {
                r.extend(comps.map(|i| 24 * k + 12 + i));
            }
            r
        };
        for k in 0..n_seg {
            let pts = [2 * k, 2 * k + 1, 2 * k + 2];
            for comp in 0..12 {
                terms.push((
                    Term::StateDiff { seg: k, comp },
                    pts.iter().map(|&p| sv(p, comp)).collect(),
                    vec![24 * k + comp, 24 * k + 12 + comp],
                ));
            }
            for (q, &p) in pts.iter().enumerate() {
                terms.push((
                    Term::Velocity { seg: k, q },
                    (3..6).map(|i| sv(p, i)).collect(),
                    rows_of(k, q, 0..3),
                ));
                terms.push((
                    Term::EulerRate { seg: k, q },
                    (6..12).map(|i| sv(p, i)).collect(),
                    rows_of(k, q, 6..9),
                ));
                terms.push((
                    Term::Gyro { seg: k, q },
                    (9..12).map(|i| sv(p, i)).collect(),
                    rows_of(k, q, 9..12),
                ));
                for leg in 0..LEGS {
                    if let Some(f) = forces[p][leg] {
                        terms.push((
                            Term::Force { seg: k, q, leg },
                            f.to_vec(),
                            rows_of(k, q, 3..6),
                        ));
                        let mut v: Vec<usize> = (0..3).map(|i| sv(p, i)).collect();
                        v.extend(feet[p][leg].vars());
                        v.extend(f);
                        terms.push((Term::Torque { seg: k, q, leg }, v, rows_of(k, q, 9..12)));
                    }
                }
            }
        }
        groups.push(("dynamics (4-58)-(4-59)".into(), (0..24 * n_seg).collect()));
        let mut row = 24 * n_seg;
        let mut group = |name: &str,
                         terms: &mut Vec<(Term, Vec<usize>, Vec<usize>)>,
                         items: Vec<(Term, Vec<usize>)>,
                         rows_per: usize| {
            let first = row;
            for (t, v) in items {
                terms.push((t, v, (row..row + rows_per).collect()));
                row += rows_per;
            }
            groups.push((name.to_string(), (first..row).collect()));
        };
        let mut boxes = Vec::new();
        let mut friction = Vec::new();
        let mut clearance = Vec::new();
        let mut slopes = Vec::new();
        let mut heights = Vec::new();
        for p in 0..n_pts {
            if !setup.terrain.is_flat() {
                heights.push((
                    Term::HeightBand { point: p },
                    (0..3).map(|i| sv(p, i)).collect(),
                ));
            }
            for leg in 0..LEGS {
                let mut v: Vec<usize> = Vec::new();
                if setup.rotate_foot_box {
                    v.extend((6..9).map(|i| sv(p, i)));
                }
                v.extend((0..3).map(|i| sv(p, i)));
                v.extend(feet[p][leg].vars());
                boxes.push((Term::FootBox { point: p, leg }, v));
                if let Some(f) = forces[p][leg] {
                    friction.push((Term::Friction { point: p, leg }, f.to_vec()));
                }
                if let (FootVars::Free(f), false) = (feet[p][leg], setup.terrain.is_flat()) {
                    clearance.push((Term::Clearance { point: p, leg }, f.to_vec()));
                }
                // C¹ at an even (node) point inside a stance whose neighbours two points away
                // are in the same stance.
                if setup.force_continuity
                    && p % 2 == 0
                    && p >= 2
                    && p + 2 < n_pts
                    && forces[p][leg].is_some()
                    && matches!((feet[p - 2][leg], feet[p + 2][leg]), (FootVars::Stance(a), FootVars::Stance(b)) if a == b && FootVars::Stance(a) == feet[p][leg])
                {
                    let v: Vec<usize> = (p - 2..=p + 2)
                        .filter_map(|j| forces[j][leg])
                        .flatten()
                        .collect();
                    slopes.push((Term::ForceSlope { point: p, leg }, v));
                }
            }
        }
        group("foot box (4-60)", &mut terms, boxes, 3);
        group("friction pyramid (4-65)", &mut terms, friction, 4);
        group("swing clearance", &mut terms, clearance, 1);
        group("force continuity", &mut terms, slopes, 3);
        group("CoM height above the terrain", &mut terms, heights, 1);
        if let Some(t) = &timing {
            let items = (0..t.phases.len())
                .map(|j| {
                    (
                        Term::PhaseDuration { phase: j },
                        vec![t.vars[j], t.vars[j + 1]],
                    )
                })
                .collect();
            group("phase durations", &mut terms, items, 1);
        }
        let num_rows = row;
        let mut objective_terms = Vec::new();
        for p in 0..n_pts {
            for comp in 0..12 {
                if setup.q[comp] != 0.0 {
                    objective_terms.push((ObjTerm::State { point: p, comp }, vec![sv(p, comp)]));
                }
            }
            for leg in 0..LEGS {
                if let Some(f) = forces[p][leg] {
                    objective_terms.push((ObjTerm::NormalForce { point: p }, vec![f[2]]));
                    if setup.tangential_force_weight > 0.0 {
                        objective_terms
                            .push((ObjTerm::TangentialForce { point: p }, vec![f[0], f[1]]));
                    }
                }
            }
        }
        if let Some(sw) = &setup.swing
            && sw.weight > 0.0
        {
            for leg in 0..LEGS {
                for span in setup.schedule.spans(leg).iter().filter(|s| !s.contact) {
                    let (a, b) = (2 * span.first, 2 * span.end);
                    for p in a + 1..b {
                        let lift = feet[a][leg].vars();
                        let mut v = feet[p][leg].vars();
                        let n_lift = lift.len();
                        v.extend(lift);
                        v.extend(feet[b][leg].vars());
                        let u = (p - a) as f64 / (b - a) as f64;
                        objective_terms.push((
                            ObjTerm::Swing {
                                point: p,
                                u,
                                n_lift,
                                lift: a,
                                land: b,
                            },
                            v,
                        ));
                    }
                }
            }
        }
        let inertia = nalgebra::Matrix3::from_fn(|r, c| setup.inertia[r][c]);
        let terms: Vec<_> = terms
            .into_iter()
            .filter(|(_, _, r)| !r.is_empty())
            .collect();
        let mut problem = TrotProblem {
            inertia_inv: inertia.try_inverse().expect("validated positive definite"),
            setup,
            n_seg,
            num_vars,
            num_rows,
            feet,
            forces,
            term_bnd: vec![Vec::new(); terms.len()],
            obj_bnd: vec![Vec::new(); objective_terms.len()],
            terms,
            groups,
            objective_terms,
            timing: None,
        };
        if let Some(t) = timing {
            problem.timing = Some(t);
            problem.attach_times();
        }
        problem
    }

    /// Appends to every term the boundary times it depends on.
    fn attach_times(&mut self) {
        let tb: Vec<Vec<usize>> = self
            .terms
            .iter()
            .map(|t| self.term_boundaries(&t.0))
            .collect();
        let ob: Vec<Vec<usize>> = self
            .objective_terms
            .iter()
            .map(|t| self.objective_boundaries(&t.0))
            .collect();
        let vars = self.timing.as_ref().expect("free durations").vars.clone();
        for (t, b) in self.terms.iter_mut().zip(&tb) {
            t.1.extend(b.iter().map(|&j| vars[j]));
        }
        for (t, b) in self.objective_terms.iter_mut().zip(&ob) {
            t.1.extend(b.iter().map(|&j| vars[j]));
        }
        self.term_bnd = tb;
        self.obj_bnd = ob;
    }

    fn timing(&self) -> &Timing {
        self.timing.as_ref().expect("free durations")
    }

    /// Boundaries of segment k's duration.
    fn seg_bnd(&self, k: usize) -> Vec<usize> {
        let j = self.timing().seg_phase[k];
        vec![j, j + 1]
    }

    /// Boundaries of point p's time.
    fn point_bnd(&self, p: usize) -> Vec<usize> {
        let t = self.timing();
        if p == 2 * self.n_seg {
            return vec![t.phases.len()];
        }
        let j = t.seg_phase[p / 2];
        if p == 2 * t.phases[j].first {
            vec![j]
        } else {
            vec![j, j + 1]
        }
    }

    /// The segments whose Simpson rule weighs point p.
    fn adjacent_segments(&self, p: usize) -> Vec<usize> {
        if p % 2 == 1 {
            vec![p / 2]
        } else {
            let k = p / 2;
            let mut v = Vec::new();
            if k > 0 {
                v.push(k - 1);
            }
            if k < self.n_seg {
                v.push(k);
            }
            v
        }
    }

    fn weight_bnd(&self, p: usize) -> Vec<usize> {
        merge(
            self.adjacent_segments(p)
                .into_iter()
                .map(|k| self.seg_bnd(k)),
        )
    }

    fn term_boundaries(&self, term: &Term) -> Vec<usize> {
        match *term {
            Term::StateDiff { seg, comp } if comp == VZ => self.seg_bnd(seg),
            Term::Velocity { seg, .. }
            | Term::Force { seg, .. }
            | Term::EulerRate { seg, .. }
            | Term::Gyro { seg, .. }
            | Term::Torque { seg, .. } => self.seg_bnd(seg),
            Term::ForceSlope { point, .. } => {
                merge([self.seg_bnd(point / 2 - 1), self.seg_bnd(point / 2)].into_iter())
            }
            _ => Vec::new(),
        }
    }

    fn objective_boundaries(&self, term: &ObjTerm) -> Vec<usize> {
        match *term {
            ObjTerm::State { point, comp } => {
                let mut b = vec![self.weight_bnd(point)];
                if self.reference_moves(comp) {
                    b.push(self.point_bnd(point));
                }
                merge(b.into_iter())
            }
            ObjTerm::NormalForce { point } | ObjTerm::TangentialForce { point } => {
                self.weight_bnd(point)
            }
            ObjTerm::Swing {
                point, lift, land, ..
            } => merge(
                [
                    self.weight_bnd(point),
                    self.point_bnd(point),
                    self.point_bnd(lift),
                    self.point_bnd(land),
                ]
                .into_iter(),
            ),
        }
    }

    /// Whether the reference of state component `comp` depends on time.
    fn reference_moves(&self, comp: usize) -> bool {
        comp == 0 || (comp == Z && !self.setup.terrain.is_flat())
    }

    /// Segment k's duration from the boundary times.
    fn seg_h<D: Scalar>(&self, k: usize, c: &Clock<D>) -> D {
        let t = self.timing();
        let j = t.seg_phase[k];
        (c.tau(j + 1) - c.tau(j)) / t.phases[j].segments() as f64
    }

    /// Point p's time from the boundary times.
    fn point_t<D: Scalar>(&self, p: usize, c: &Clock<D>) -> D {
        let t = self.timing();
        if p == 2 * self.n_seg {
            return c.tau(t.phases.len());
        }
        let j = t.seg_phase[p / 2];
        let ph = &t.phases[j];
        if p == 2 * ph.first {
            return c.tau(j);
        }
        let frac = (p - 2 * ph.first) as f64 / (2 * ph.segments()) as f64;
        c.tau(j) + (c.tau(j + 1) - c.tau(j)) * frac
    }

    /// Simpson weight of point p with the real segment durations.
    fn weight<D: Scalar>(&self, p: usize, c: &Clock<D>) -> D {
        let segs = self.adjacent_segments(p);
        if p % 2 == 1 {
            return self.seg_h(segs[0], c) * (4.0 / 6.0);
        }
        let mut w = self.seg_h(segs[0], c);
        if let Some(&k) = segs.get(1) {
            w += self.seg_h(k, c);
        }
        w / 6.0
    }

    /// The reference of component `comp` at point p (free durations).
    fn reference_at<D: Scalar>(&self, p: usize, comp: usize, c: &Clock<D>) -> D {
        if !self.reference_moves(comp) {
            return D::from(self.reference(p)[comp]);
        }
        let x = self.point_t(p, c) * self.setup.vx;
        if comp == 0 {
            x
        } else {
            self.setup.terrain.height(x, D::from(0.0)) + self.setup.com_height
        }
    }

    /// Number of collocation points 2N + 1.
    pub fn num_points(&self) -> usize {
        2 * self.n_seg + 1
    }

    fn point_time(&self, p: usize) -> f64 {
        p as f64 * self.setup.schedule.h / 2.0
    }

    /// The reference state at point p: x linear at v_x, the nominal height above the terrain
    /// there, the rest 0.
    fn reference(&self, p: usize) -> [f64; 12] {
        let mut r = [0.0; 12];
        r[0] = self.setup.vx * self.point_time(p);
        r[Z] = self.setup.com_height + self.setup.terrain.height(r[0], 0.0);
        r
    }

    /// Simpson weight of point p in ∫ (4-50) dt: h/6 · (1 | 4 | 2).
    fn simpson_weight(&self, p: usize) -> f64 {
        let h = self.setup.schedule.h;
        let last = self.num_points() - 1;
        h / 6.0
            * if p == 0 || p == last {
                1.0
            } else if p % 2 == 1 {
                4.0
            } else {
                2.0
            }
    }

    /// A foot's world position at a point from a solution vector.
    fn foot_at(&self, z: &[f64], p: usize, leg: usize) -> [f64; 3] {
        match self.feet[p][leg] {
            FootVars::Stance([a, b]) => [z[a], z[b], self.setup.terrain.height(z[a], z[b])],
            FootVars::Free([a, b, c]) => [z[a], z[b], z[c]],
        }
    }

    fn force_at(&self, z: &[f64], p: usize, leg: usize) -> [f64; 3] {
        self.forces[p][leg].map_or([0.0; 3], |f| [z[f[0]], z[f[1]], z[f[2]]])
    }

    /// The plan of a solution vector.
    pub fn plan(&self, z: &[f64]) -> Plan {
        let np = self.num_points();
        let states: Vec<[f64; 12]> = (0..np)
            .map(|p| std::array::from_fn(|i| z[12 * p + i]))
            .collect();
        let feet: Vec<[[f64; 3]; LEGS]> = (0..np)
            .map(|p| std::array::from_fn(|leg| self.foot_at(z, p, leg)))
            .collect();
        let forces: Vec<[[f64; 3]; LEGS]> = (0..np)
            .map(|p| std::array::from_fn(|leg| self.force_at(z, p, leg)))
            .collect();
        let derivatives = (0..np)
            .map(|p| {
                srbd_rhs(
                    &self.setup,
                    &self.inertia_inv,
                    &states[p],
                    &feet[p],
                    &forces[p],
                )
            })
            .collect();
        let segment_durations = self.timing.as_ref().map(|t| {
            (0..self.n_seg)
                .map(|k| {
                    let j = t.seg_phase[k];
                    (z[t.vars[j + 1]] - z[t.vars[j]]) / t.phases[j].segments() as f64
                })
                .collect()
        });
        Plan {
            schedule: self.setup.schedule.clone(),
            states,
            derivatives,
            feet,
            forces,
            segment_durations,
        }
    }

    /// The variable vector of a plan of the same schedule (for a warm start, or to evaluate a
    /// plan in this problem: the fixed-h plan is a point of the free-duration problem).
    pub fn point(&self, plan: &Plan) -> Result<Vec<f64>, TrotError> {
        let np = self.num_points();
        if plan.schedule.legs != self.setup.schedule.legs
            || plan.states.len() != np
            || plan.feet.len() != np
            || plan.forces.len() != np
        {
            return Err(TrotError::InvalidSetup(
                "the plan is not of this problem's contact schedule".into(),
            ));
        }
        let mut z = vec![0.0; self.num_vars];
        for p in 0..np {
            z[12 * p..12 * p + 12].copy_from_slice(&plan.states[p]);
            for leg in 0..LEGS {
                let q = plan.feet[p][leg];
                match self.feet[p][leg] {
                    FootVars::Stance([a, b]) => (z[a], z[b]) = (q[0], q[1]),
                    FootVars::Free([a, b, c]) => (z[a], z[b], z[c]) = (q[0], q[1], q[2]),
                }
                if let Some(f) = self.forces[p][leg] {
                    for i in 0..3 {
                        z[f[i]] = plan.forces[p][leg][i];
                    }
                }
            }
        }
        if let Some(t) = &self.timing {
            let last = t.phases.len();
            for (j, &v) in t.vars.iter().enumerate() {
                z[v] = if j == last {
                    plan.duration()
                } else {
                    plan.segment_start(t.phases[j].first)
                };
            }
        }
        Ok(z)
    }

    /// An objective term with free durations: the Simpson weights, the reference and the swing
    /// progress from the boundary times.
    fn objective_free<D: Scalar>(&self, e: usize, v: &[D]) -> D {
        let s = &self.setup;
        let bnd = &self.obj_bnd[e];
        let (v, tail) = v.split_at(v.len() - bnd.len());
        let c = Clock { tail, bnd };
        match self.objective_terms[e].0 {
            ObjTerm::State { point, comp } => {
                let d = v[0] - self.reference_at(point, comp, &c);
                d * d * self.weight(point, &c) * s.q[comp]
            }
            ObjTerm::NormalForce { point } => v[0] * v[0] * self.weight(point, &c) * s.r,
            ObjTerm::TangentialForce { point } => {
                (v[0] * v[0] + v[1] * v[1]) * self.weight(point, &c) * s.tangential_force_weight
            }
            ObjTerm::Swing {
                point,
                n_lift,
                lift,
                land,
                ..
            } => {
                let sw = s.swing.expect("swing terms only with shaping");
                let t_a = self.point_t(lift, &c);
                let u = (self.point_t(point, &c) - t_a) / (self.point_t(land, &c) - t_a);
                let p = self.foot_local(&v[..3]);
                let a = self.foot_local(&v[3..3 + n_lift]);
                let b = self.foot_local(&v[3 + n_lift..]);
                let mut sum = D::from(0.0);
                for i in 0..3 {
                    let mut r = a[i] * (-u + 1.0) + b[i] * u;
                    if i == 2 {
                        r += u * (-u + 1.0) * (4.0 * sw.height);
                    }
                    let d = p[i] - r;
                    sum += d * d;
                }
                sum * self.weight(point, &c) * sw.weight
            }
        }
    }

    /// Largest violation per constraint group at a solution (constraint values `g`).
    pub fn violations(&self, z: &[f64], g: &[f64]) -> Vec<(String, f64)> {
        let n = self.num_vars;
        let m = self.num_rows;
        let (mut xl, mut xu, mut x0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.variables(&mut xl, &mut xu, &mut x0);
        let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
        for (e, (_, _, rows)) in self.terms.iter().enumerate() {
            let (mut lo, mut hi) = (vec![0.0; rows.len()], vec![0.0; rows.len()]);
            self.constraint_bounds(e, &mut lo, &mut hi);
            for (k, &r) in rows.iter().enumerate() {
                (gl[r], gu[r]) = (lo[k], hi[k]);
            }
        }
        let mut out: Vec<(String, f64)> = self
            .groups
            .iter()
            .map(|(name, rows)| {
                let v = rows
                    .iter()
                    .map(|&r| (gl[r] - g[r]).max(g[r] - gu[r]).max(0.0))
                    .fold(0.0, f64::max);
                (name.clone(), v)
            })
            .collect();
        let bound = (0..n)
            .map(|i| (xl[i] - z[i]).max(z[i] - xu[i]).max(0.0))
            .fold(0.0, f64::max);
        out.push((
            "variable bounds (forces, v_z, height, final v_x)".into(),
            bound,
        ));
        out
    }
}

/// The SRBD right-hand side (4-52)–(4-53), (2-29) in f64, for interpolation.
fn srbd_rhs(
    setup: &TrotSetup,
    inertia_inv: &nalgebra::Matrix3<f64>,
    x: &[f64; 12],
    feet: &[[f64; 3]; LEGS],
    forces: &[[f64; 3]; LEGS],
) -> [f64; 12] {
    use nalgebra::Vector3;
    let r = Vector3::new(x[0], x[1], x[2]);
    let w = Vector3::new(x[9], x[10], x[11]);
    let inertia = nalgebra::Matrix3::from_fn(|a, b| setup.inertia[a][b]);
    let mut f_sum = Vector3::zeros();
    let mut tau = Vector3::zeros();
    for leg in 0..LEGS {
        let f = Vector3::from(forces[leg]);
        f_sum += f;
        tau += (Vector3::from(feet[leg]) - r).cross(&f);
    }
    let e = euler_rate(&[x[6], x[7], x[8]], &[x[9], x[10], x[11]]);
    let wdot = inertia_inv * (tau - w.cross(&(inertia * w)));
    let mut out = [0.0; 12];
    out[..3].copy_from_slice(&x[3..6]);
    out[3] = f_sum.x / setup.mass;
    out[4] = f_sum.y / setup.mass;
    out[5] = f_sum.z / setup.mass - setup.gravity;
    out[6..9].copy_from_slice(&e);
    out[9..12].copy_from_slice(wdot.as_slice());
    out
}

/// θ̇ = E(θ) ω of (2-29), θ = [roll, pitch, yaw], ω in the world frame.
fn euler_rate<D: Scalar>(th: &[D; 3], w: &[D; 3]) -> [D; 3] {
    let (sp, cp) = (th[1].sin(), th[1].cos());
    let (sy, cy) = (th[2].sin(), th[2].cos());
    let tp = sp / cp;
    [
        (cy * w[0] + sy * w[1]) / cp,
        -sy * w[0] + cy * w[1],
        (cy * w[0] + sy * w[1]) * tp + w[2],
    ]
}

/// The Jacobian of [`euler_rate`] with respect to (θ, ω), rows F_i, columns θ₀ θ₁ θ₂ ω₀ ω₁ ω₂.
/// With a = c_y ω₀ + s_y ω₁, b = −s_y ω₀ + c_y ω₁ (∂a/∂y = b, ∂b/∂y = −a), sec p = 1/c_p and
/// tan p: F = [a sec p, b, a tan p + ω₂].
fn euler_rate_jacobian(th: &[f64; 3], w: &[f64; 3]) -> [[f64; 6]; 3] {
    let (sp, cp) = th[1].sin_cos();
    let (sy, cy) = th[2].sin_cos();
    let (sec, tan) = (1.0 / cp, sp / cp);
    let a = cy * w[0] + sy * w[1];
    let b = -sy * w[0] + cy * w[1];
    [
        [0.0, a * sec * tan, b * sec, cy * sec, sy * sec, 0.0],
        [0.0, 0.0, -a, -sy, cy, 0.0],
        [0.0, a * sec * sec, b * tan, cy * tan, sy * tan, 1.0],
    ]
}

/// The Hessian of Σ_i W_i F_i for F of [`euler_rate`], lower triangle of (θ, ω) a-major into
/// `out` (21 entries). L = a φ(p) + W₁ b + W₂ ω₂ with φ = W₀ sec p + W₂ tan p; roll and ω₂ do
/// not enter it, and ω only linearly, so seven entries are non-zero.
fn euler_rate_hessian(th: &[f64; 3], w: &[f64; 3], wt: &[f64; 3], out: &mut [f64]) {
    let (sp, cp) = th[1].sin_cos();
    let (sy, cy) = th[2].sin_cos();
    let (sec, tan) = (1.0 / cp, sp / cp);
    let a = cy * w[0] + sy * w[1];
    let b = -sy * w[0] + cy * w[1];
    let phi = wt[0] * sec + wt[2] * tan;
    // d sec/dp = sec tan, d tan/dp = sec².
    let dphi = wt[0] * sec * tan + wt[2] * sec * sec;
    let ddphi = wt[0] * (sec * tan * tan + sec * sec * sec) + wt[2] * 2.0 * sec * sec * tan;
    out[..21].fill(0.0);
    // Index of (a, c), c ≤ a: a(a + 1)/2 + c; variables θ₀ θ₁ θ₂ ω₀ ω₁ ω₂ = 0 … 5.
    out[2] = a * ddphi; // (1, 1)
    out[4] = b * dphi; // (2, 1)
    out[5] = -a * phi - wt[1] * b; // (2, 2)
    out[7] = cy * dphi; // (3, 1)
    out[8] = -sy * phi - wt[1] * cy; // (3, 2)
    out[11] = sy * dphi; // (4, 1)
    out[12] = cy * phi - wt[1] * sy; // (4, 2)
}

/// ᴮR_I v = R(θ)ᵀ v for ZYX angles θ = [roll, pitch, yaw] (R = Rz Ry Rx body → world).
fn to_body<D: Scalar>(th: &[D; 3], v: &[D; 3]) -> [D; 3] {
    let (sr, cr) = (th[0].sin(), th[0].cos());
    let (sp, cp) = (th[1].sin(), th[1].cos());
    let (sy, cy) = (th[2].sin(), th[2].cos());
    // Rows of Rᵀ are the columns of R.
    let r = [
        [cy * cp, sy * cp, -sp],
        [cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr],
        [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr],
    ];
    std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

impl TrotProblem {
    /// For an Euler-rate element with fixed durations: its coefficients (c_A, c_B) and its
    /// number of rows (3 at a midpoint, 6 otherwise).
    fn euler_rate_rows(&self, e: usize) -> Option<(f64, f64, usize)> {
        match self.terms[e].0 {
            Term::EulerRate { q, .. } if self.timing.is_none() => {
                let (ca, cb) = coefficients(q);
                Some((ca, cb, if q == 1 { 3 } else { 6 }))
            }
            _ => None,
        }
    }

    fn foot_local<D: Scalar>(&self, v: &[D]) -> [D; 3] {
        if v.len() == 2 {
            [v[0], v[1], self.setup.terrain.height(v[0], v[1])]
        } else {
            [v[0], v[1], v[2]]
        }
    }
}

impl Elements for TrotProblem {
    fn num_variables(&self) -> usize {
        self.num_vars
    }

    fn variables(&self, x_l: &mut [f64], x_u: &mut [f64], x0: &mut [f64]) {
        let s = &self.setup;
        let np = self.num_points();
        x_l.fill(-INF);
        x_u.fill(INF);
        let init = s.initial_state();
        for p in 0..np {
            let o = 12 * p;
            // Appendix F's guess: the initial state, x on the reference line.
            x0[o..o + 12].copy_from_slice(&init);
            x0[o] = self.reference(p)[0];
            (x_l[o + VZ], x_u[o + VZ]) = (-s.max_vertical_speed, s.max_vertical_speed);
            x0[o + Z] = self.reference(p)[Z];
            if s.terrain.is_flat() {
                (x_l[o + Z], x_u[o + Z]) =
                    (s.com_height - s.height_band, s.com_height + s.height_band);
            }
        }
        x_l[..12].copy_from_slice(&init);
        x_u[..12].copy_from_slice(&init);
        x_u[12 * (np - 1) + VX] = 0.0;
        if let Some(x) = s.final_x_min {
            x_l[12 * (np - 1)] = x;
        }
        let t_end = s.schedule.duration();
        for leg in 0..LEGS {
            let nom = s.nominal_feet[leg];
            // Guess: the foot under its nominal position along the reference line.
            let guess_x = |t: f64| s.vx * t + nom[0];
            for span in s.schedule.spans(leg) {
                let (a, b) = (2 * span.first, 2 * span.end);
                if span.contact {
                    if let FootVars::Stance([vx, vy]) = self.feet[a][leg] {
                        let t_mid = 0.5 * (self.point_time(a) + self.point_time(b));
                        x0[vx] = guess_x(t_mid);
                        x0[vy] = nom[1];
                    }
                } else {
                    for p in a..=b {
                        if let FootVars::Free([fx, fy, fz]) = self.feet[p][leg] {
                            x0[fx] = guess_x(self.point_time(p).min(t_end));
                            x0[fy] = nom[1];
                            // Appendix F's swing heights: 0.1, 0.2, 0.1 m over a swing
                            // of two segments (a tent of 0.2 m).
                            let u = (p - a) as f64 / (b - a) as f64;
                            x0[fz] = 0.4 * u.min(1.0 - u);
                            if s.terrain.is_flat() {
                                x_l[fz] = 0.0;
                            }
                        }
                    }
                }
            }
            let last_contact_end: Vec<usize> = s
                .schedule
                .spans(leg)
                .iter()
                .filter(|sp| sp.contact && sp.end == self.n_seg)
                .map(|sp| sp.end)
                .collect();
            for p in 0..np {
                if let Some(f) = self.forces[p][leg] {
                    (x_l[f[2]], x_u[f[2]]) = (0.0, s.max_normal_force);
                    // Appendix F's guess: 200 N at the ends of a stance, 300 N inside.
                    let inner = self.forces[p.saturating_sub(1)][leg].is_some()
                        && p + 1 < np
                        && self.forces[p + 1][leg].is_some();
                    x0[f[2]] = if inner { 300.0 } else { 200.0 };
                    x0[f[0]] = 0.0;
                    x0[f[1]] = 0.0;
                    if p == np - 1 && !last_contact_end.is_empty() {
                        x_l[f[2]] = s.final_normal_force;
                    }
                }
            }
        }
        if let Some(t) = &self.timing {
            // The boundaries start at the nominal times; t_0 = 0 and t_J = T are fixed.
            let last = t.phases.len();
            for (j, &v) in t.vars.iter().enumerate() {
                let seg = if j == last {
                    self.n_seg
                } else {
                    t.phases[j].first
                };
                x0[v] = seg as f64 * s.schedule.h;
                (x_l[v], x_u[v]) = if j == 0 || j == last {
                    (x0[v], x0[v])
                } else {
                    (0.0, t_end)
                };
            }
        }
    }

    fn num_objective_elements(&self) -> usize {
        self.objective_terms.len()
    }

    fn objective_vars(&self, e: usize) -> Vec<usize> {
        self.objective_terms[e].1.clone()
    }

    fn objective_element<D: Scalar>(&self, e: usize, v: &[D]) -> D {
        if self.timing.is_some() {
            return self.objective_free(e, v);
        }
        let s = &self.setup;
        match self.objective_terms[e].0 {
            ObjTerm::State { point, comp } => {
                let d = v[0] - self.reference(point)[comp];
                d * d * (self.simpson_weight(point) * s.q[comp])
            }
            ObjTerm::NormalForce { point } => v[0] * v[0] * (self.simpson_weight(point) * s.r),
            ObjTerm::TangentialForce { point } => {
                (v[0] * v[0] + v[1] * v[1])
                    * (self.simpson_weight(point) * s.tangential_force_weight)
            }
            ObjTerm::Swing {
                point, u, n_lift, ..
            } => {
                let sw = s.swing.expect("swing terms only with shaping");
                let p = self.foot_local(&v[..3]);
                let a = self.foot_local(&v[3..3 + n_lift]);
                let b = self.foot_local(&v[3 + n_lift..]);
                let mut sum = D::from(0.0);
                for i in 0..3 {
                    let mut r = a[i] * (1.0 - u) + b[i] * u;
                    if i == 2 {
                        r += 4.0 * sw.height * u * (1.0 - u);
                    }
                    let d = p[i] - r;
                    sum += d * d;
                }
                sum * (self.simpson_weight(point) * sw.weight)
            }
        }
    }

    fn num_constraint_elements(&self) -> usize {
        self.terms.len()
    }

    fn constraint_vars(&self, e: usize) -> Vec<usize> {
        self.terms[e].1.clone()
    }

    fn constraint_rows(&self, e: usize) -> Vec<usize> {
        self.terms[e].2.clone()
    }

    fn constraint_is_linear(&self, e: usize) -> bool {
        let free = self.timing.is_some();
        match self.terms[e].0 {
            Term::StateDiff { .. } | Term::Friction { .. } | Term::PhaseDuration { .. } => true,
            Term::Velocity { .. } | Term::Force { .. } | Term::ForceSlope { .. } => !free,
            Term::FootBox { .. } => !self.setup.rotate_foot_box && self.setup.terrain.is_flat(),
            _ => false,
        }
    }

    /// With fixed durations on flat ground every term but the Euler-rate map (and the rotated
    /// foot box) is at most quadratic: ω × Iω, (p − r) × f and the objective.
    fn constraint_hessian_is_constant(&self, e: usize) -> bool {
        if self.timing.is_some() || !self.setup.terrain.is_flat() {
            return false;
        }
        match self.terms[e].0 {
            Term::EulerRate { .. } => false,
            Term::FootBox { .. } => !self.setup.rotate_foot_box,
            _ => true,
        }
    }

    fn objective_hessian_is_constant(&self, _: usize) -> bool {
        self.timing.is_none() && self.setup.terrain.is_flat()
    }

    /// The Euler-rate map c h E(θ) ω analytically (fixed durations): the only element whose
    /// Hessian varies, and the costliest AD pass of the problem.
    fn constraint_jacobian(&self, e: usize, v: &[f64], jac: &mut [f64]) -> bool {
        let Some((ca, cb, rows)) = self.euler_rate_rows(e) else {
            return false;
        };
        let d = euler_rate_jacobian(&[v[0], v[1], v[2]], &[v[3], v[4], v[5]]);
        let h = self.setup.schedule.h;
        for (i, di) in d.iter().enumerate() {
            for j in 0..6 {
                jac[i * 6 + j] = di[j] * (ca * h);
                if rows == 6 {
                    jac[(3 + i) * 6 + j] = di[j] * (cb * h);
                }
            }
        }
        true
    }

    fn constraint_hessian(&self, e: usize, v: &[f64], w: &[f64], hess: &mut [f64]) -> bool {
        let Some((ca, cb, rows)) = self.euler_rate_rows(e) else {
            return false;
        };
        let h = self.setup.schedule.h;
        let wt: [f64; 3] = std::array::from_fn(|i| {
            let a = w[i] * (ca * h);
            if rows == 6 {
                a + w[3 + i] * (cb * h)
            } else {
                a
            }
        });
        euler_rate_hessian(&[v[0], v[1], v[2]], &[v[3], v[4], v[5]], &wt, hess);
        true
    }

    fn constraint_bounds(&self, e: usize, lo: &mut [f64], hi: &mut [f64]) {
        match self.terms[e].0 {
            Term::FootBox { leg, point } => {
                let s = &self.setup;
                for i in 0..3 {
                    lo[i] = s.nominal_feet[leg][i] + s.box_lower[leg][i];
                    hi[i] = s.nominal_feet[leg][i] + s.box_upper[leg][i];
                }
                if let (Some(sw), FootVars::Free(_)) = (&s.swing, self.feet[point][leg]) {
                    hi[2] = hi[2].max(s.nominal_feet[leg][2] + sw.retraction);
                }
            }
            Term::Friction { .. } => {
                lo.fill(-INF);
                hi.fill(0.0);
            }
            Term::Clearance { .. } => {
                lo.fill(0.0);
                hi.fill(INF);
            }
            Term::HeightBand { .. } => {
                let s = &self.setup;
                lo[0] = s.com_height - s.height_band;
                hi[0] = s.com_height + s.height_band;
            }
            Term::PhaseDuration { phase } => {
                let s = &self.setup;
                let b = s.phase_durations.expect("free durations");
                let nominal = self.timing().phases[phase].segments() as f64 * s.schedule.h;
                lo[0] = b.min_factor * nominal;
                hi[0] = b.max_factor * nominal;
            }
            _ => {
                lo.fill(0.0);
                hi.fill(0.0);
            }
        }
    }

    fn constraint_element<D: Scalar>(&self, e: usize, v: &[D], out: &mut [D]) {
        let s = &self.setup;
        let h = s.schedule.h;
        let bnd = &self.term_bnd[e];
        let (v, tail) = v.split_at(v.len() - bnd.len());
        let clock = Clock { tail, bnd };
        // Free durations: the segment's duration as a function of the boundary times.
        let h_free = |seg: usize| self.timing.as_ref().map(|_| self.seg_h(seg, &clock));
        // Writes a 3-vector term c·h·F into the A rows and, off the midpoint, the B rows.
        let put = |out: &mut [D], seg: usize, q: usize, f: [D; 3]| {
            let (ca, cb) = coefficients(q);
            match h_free(seg) {
                None => {
                    for i in 0..3 {
                        out[i] = f[i] * (ca * h);
                        if q != 1 {
                            out[3 + i] = f[i] * (cb * h);
                        }
                    }
                }
                Some(hk) => {
                    for i in 0..3 {
                        let fh = f[i] * hk;
                        out[i] = fh * ca;
                        if q != 1 {
                            out[3 + i] = fh * cb;
                        }
                    }
                }
            }
        };
        match self.terms[e].0 {
            Term::StateDiff { comp, seg } => {
                out[0] = v[2] - v[0];
                if comp == VZ {
                    // −h/6 (1 + 4 + 1)(−g): gravity's share of (4-58).
                    match h_free(seg) {
                        None => out[0] += h * s.gravity,
                        Some(hk) => out[0] += hk * s.gravity,
                    }
                }
                out[1] = v[1] - (v[0] + v[2]) * 0.5;
            }
            Term::Velocity { seg, q } => put(out, seg, q, [v[0], v[1], v[2]]),
            Term::Force { seg, q, .. } => {
                let m = s.mass;
                put(out, seg, q, [v[0] / m, v[1] / m, v[2] / m]);
            }
            Term::EulerRate { seg, q } => put(
                out,
                seg,
                q,
                euler_rate(&[v[0], v[1], v[2]], &[v[3], v[4], v[5]]),
            ),
            Term::Gyro { seg, q } => {
                let w = [v[0], v[1], v[2]];
                let i = &s.inertia;
                let iw: [D; 3] =
                    std::array::from_fn(|a| w[0] * i[a][0] + w[1] * i[a][1] + w[2] * i[a][2]);
                let c = cross(&w, &iw);
                put(out, seg, q, self.apply_inv(&c).map(|x| -x));
            }
            Term::Torque { seg, q, .. } => {
                let n = v.len();
                let r = [v[0], v[1], v[2]];
                let p = self.foot_local(&v[3..n - 3]);
                let f = [v[n - 3], v[n - 2], v[n - 1]];
                let d = [p[0] - r[0], p[1] - r[1], p[2] - r[2]];
                put(out, seg, q, self.apply_inv(&cross(&d, &f)));
            }
            Term::FootBox { .. } => {
                let (th, rest) = if s.rotate_foot_box {
                    (Some([v[0], v[1], v[2]]), &v[3..])
                } else {
                    (None, v)
                };
                let r = [rest[0], rest[1], rest[2]];
                let p = self.foot_local(&rest[3..]);
                let d = [p[0] - r[0], p[1] - r[1], p[2] - r[2]];
                let b = match th {
                    Some(th) => to_body(&th, &d),
                    None => d,
                };
                out.copy_from_slice(&b);
            }
            Term::Friction { .. } => {
                let mu = s.friction;
                out[0] = v[0] - v[2] * mu;
                out[1] = -v[0] - v[2] * mu;
                out[2] = v[1] - v[2] * mu;
                out[3] = -v[1] - v[2] * mu;
            }
            Term::Clearance { .. } | Term::HeightBand { .. } => {
                out[0] = v[2] - s.terrain.height(v[0], v[1]);
            }
            Term::ForceSlope { point, leg } => {
                // Slope at the end of the left piece = slope at the start of the right one:
                // (f_{p−2} − 4 f_{p−1} + 3 f_p) − (−3 f_p + 4 f_{p+1} − f_{p+2}) = 0, with a
                // zero force where the point has none (touch-down / lift-off).
                let mut k = 0;
                let mut f = [[D::from(0.0); 3]; 5];
                for (j, fj) in f.iter_mut().enumerate() {
                    if self.forces[point - 2 + j][leg].is_some() {
                        *fj = [v[k], v[k + 1], v[k + 2]];
                        k += 3;
                    }
                }
                match (h_free(point / 2 - 1), h_free(point / 2)) {
                    (Some(hl), Some(hr)) => {
                        // Free durations: slopes left / h_L = right / h_R, times h_L h_R / h.
                        for i in 0..3 {
                            let left = f[0][i] - f[1][i] * 4.0 + f[2][i] * 3.0;
                            let right = f[2][i] * -3.0 + f[3][i] * 4.0 - f[4][i];
                            out[i] = (left * hr - right * hl) / h;
                        }
                    }
                    _ => {
                        for i in 0..3 {
                            out[i] =
                                f[0][i] - f[1][i] * 4.0 + f[2][i] * 6.0 - f[3][i] * 4.0 + f[4][i];
                        }
                    }
                }
            }
            Term::PhaseDuration { .. } => out[0] = v[1] - v[0],
        }
    }

    fn num_constraints(&self) -> usize {
        self.num_rows
    }
}

/// The sorted union of index lists.
fn merge(lists: impl Iterator<Item = Vec<usize>>) -> Vec<usize> {
    let mut v: Vec<usize> = lists.flatten().collect();
    v.sort_unstable();
    v.dedup();
    v
}

fn cross<D: Scalar>(a: &[D; 3], b: &[D; 3]) -> [D; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl TrotProblem {
    fn apply_inv<D: Scalar>(&self, v: &[D; 3]) -> [D; 3] {
        let m = &self.inertia_inv;
        std::array::from_fn(|a| v[0] * m[(a, 0)] + v[1] * m[(a, 1)] + v[2] * m[(a, 2)])
    }
}
