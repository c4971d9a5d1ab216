//! The two-link manipulator of thesis 3.6, (3-23)–(3-35): swing-up from hanging (q = 0) to
//! upright (q₁ = π), state x = (q₁, q₂, q̇₁, q̇₂) (3-30), controls the two joint torques.
//!
//! The thesis gives no masses or lengths. argos uses two uniform rods of 1 kg and 0.5 m (the
//! shared reference runs' "light links"): l_c = 0.25 m, I = m l²/12 about the CoM, g = 9.81.
//! Two typos of the thesis are corrected: (3-27) reads b₂₂ = (I₂ + m₂ l₂c²) q̈₂ (the q̈₂ is the
//! equation's, not the coefficient's), and (3-33) writes M q̈ = N − u where (3-23)–(3-24) give
//! u = M q̈ + N, i.e. q̈ = M⁻¹(u − N), which argos uses (with it q = 0 is the stable hanging
//! equilibrium, as the thesis says).
//!
//! The open-loop setups of Table 3-1 ([`Setup`]) have their one source here: objective, model,
//! and the rule for the final time ([`Setup::final_time`]), for every method (the CLI's `argos
//! two-link` and Python's `argos.nlp.two_link` pose them through [`SwingUp::new`]).

use thiserror::Error;

use crate::ad::Scalar;
use crate::ocp::{FinalTime, Method, Objective, Ocp, Transcription};

/// Parameters of the two-link manipulator.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TwoLink {
    /// Masses \[kg\].
    pub m: [f64; 2],
    /// Lengths \[m\].
    pub l: [f64; 2],
    /// Joint-to-CoM distances \[m\].
    pub lc: [f64; 2],
    /// Inertias about the CoMs \[kg m²\].
    pub inertia: [f64; 2],
    /// Gravity \[m/s²\].
    pub g: f64,
    /// Torque bound |u| ≤ u_max (3-42) \[N m\] (the thesis gives none; 20 N m is twice the
    /// largest static gravity torque of these links).
    pub u_max: f64,
    /// Running cost: (3-37) u² if None, else (3-49)'s (x − x_F)ᵀQ(x − x_F) + uᵀRu with
    /// diagonal Q and R.
    pub weights: Option<([f64; 4], [f64; 2])>,
    /// The initial state (3-39): hanging at rest by default; an NMPC step starts from the
    /// measured state.
    pub x0: [f64; 4],
    /// Whether the final state is constrained to the goal (3-39) (false for NMPC, where the
    /// goal enters only the objective (3-53)).
    pub terminal_constraint: bool,
}

impl Default for TwoLink {
    fn default() -> Self {
        let (m, l) = (1.0, 0.5);
        TwoLink {
            m: [m; 2],
            l: [l; 2],
            lc: [l / 2.0; 2],
            inertia: [m * l * l / 12.0; 2],
            g: 9.81,
            u_max: 20.0,
            weights: None,
            x0: [0.0; 4],
            terminal_constraint: true,
        }
    }
}

impl TwoLink {
    /// With the quadratic objective (3-49) and the weights of (3-50).
    pub fn with_tracking_cost(self) -> Self {
        TwoLink {
            weights: Some(([0.1, 0.01, 0.1, 0.1], [0.08, 0.08])),
            ..self
        }
    }

    /// With the NMPC weights (3-55) of Setup 4 and no terminal constraint, from `x0`.
    pub fn for_nmpc(self, x0: [f64; 4]) -> Self {
        TwoLink {
            weights: Some(([0.6, 0.06, 0.001, 0.01], [0.06, 0.006])),
            x0,
            terminal_constraint: false,
            ..self
        }
    }

    /// The goal x_F of (3-39).
    pub fn goal() -> [f64; 4] {
        [std::f64::consts::PI, 0.0, 0.0, 0.0]
    }
}

impl Ocp for TwoLink {
    fn nx(&self) -> usize {
        4
    }

    fn nu(&self) -> usize {
        2
    }

    /// (3-35): q̈ = M⁻¹ (u − N).
    fn dynamics<D: Scalar>(&self, x: &[D], u: &[D], xdot: &mut [D]) {
        let [m1, m2] = self.m;
        let [l1, _] = self.l;
        let [c1, c2] = self.lc;
        let [i1, i2] = self.inertia;
        let (q1, q2, w1, w2) = (x[0], x[1], x[2], x[3]);
        let (s2, co2) = (q2.sin(), q2.cos());
        let b11 = co2 * (2.0 * m2 * l1 * c2) + (i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2));
        let b12 = co2 * (m2 * l1 * c2) + (i2 + m2 * c2 * c2);
        let b22 = D::from(i2 + m2 * c2 * c2);
        let h = m2 * l1 * c2;
        let n1 = s2 * w1 * w2 * (-2.0 * h) - s2 * w2 * w2 * h
            + (q1.sin() * (m1 * c1 + m2 * l1) + (q1 + q2).sin() * (m2 * c2)) * self.g;
        let n2 = s2 * w1 * w1 * h + (q1 + q2).sin() * (m2 * c2 * self.g);
        let det = b11 * b22 - b12 * b12;
        let (r1, r2) = (u[0] - n1, u[1] - n2);
        xdot[0] = w1;
        xdot[1] = w2;
        xdot[2] = (b22 * r1 - b12 * r2) / det;
        xdot[3] = (b11 * r2 - b12 * r1) / det;
    }

    fn running_cost<D: Scalar>(&self, x: &[D], u: &[D]) -> D {
        match self.weights {
            None => u[0] * u[0] + u[1] * u[1],
            Some((q, r)) => {
                let goal = Self::goal();
                let mut c = u[0] * u[0] * r[0] + u[1] * u[1] * r[1];
                for i in 0..4 {
                    let e = x[i] - goal[i];
                    c += e * e * q[i];
                }
                c
            }
        }
    }

    fn running_cost_is_quadratic(&self) -> bool {
        true
    }

    /// (3-40)–(3-41); the speeds are free.
    fn state_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let pi = std::f64::consts::PI;
        (
            vec![-1.5 * pi, -pi, -crate::INF, -crate::INF],
            vec![1.5 * pi, pi, crate::INF, crate::INF],
        )
    }

    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-self.u_max; 2], vec![self.u_max; 2])
    }

    fn initial_state(&self) -> Vec<f64> {
        self.x0.to_vec()
    }

    fn final_state(&self) -> Option<Vec<f64>> {
        self.terminal_constraint.then(|| Self::goal().to_vec())
    }
}

/// The final time free in [t_FL, t_FU] = [1, 6] s (3.6.1, 3.6.2), from a guess of 4 s.
pub const FREE_FINAL_TIME: FinalTime = FinalTime::Free {
    min: 1.0,
    max: 6.0,
    guess: 4.0,
};

/// Setup 2's fixed final time \[s\]: both bounds set equal to 6 s (3.6.2, Table 3-3).
pub const SETUP_2_FIXED_FINAL_TIME: f64 = 6.0;

/// Why a two-link setup cannot be posed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetupError {
    /// A setup other than 1 or 2.
    #[error("setup must be 1 or 2, got {0}")]
    Setup(i64),
    /// Fewer than one segment.
    #[error("segments must be at least 1, got {0}: a transcription needs at least one segment")]
    Segments(i64),
    /// A given final time that is not positive and finite.
    #[error("final_time must be positive and finite, got {0}")]
    FinalTime(f64),
    /// Setup 1 with a fixed final time and no value for it.
    #[error(
        "setup 1 (Table 3-2) has a free final time only; give a final time to fix it (the \
         shared CasADi reference fixes it at 4 s)"
    )]
    Setup1Fixed,
}

/// The open-loop setups of Table 3-1: the problems of 3.6.1 and 3.6.2, by any method (setups 3
/// and 4 are single shooting and NMPC with setup 2's objective).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setup {
    /// Setup 1 (3.6.1): objective (3-37), the final time free in [1, 6] s (Table 3-2).
    One,
    /// Setup 2 (3.6.2): objective (3-49) with the weights (3-50), the final time free in
    /// [1, 6] s or fixed at 6 s (Table 3-3).
    Two,
}

impl Setup {
    /// Setup `n` (1 or 2).
    pub fn from_number(n: i64) -> Result<Setup, SetupError> {
        match n {
            1 => Ok(Setup::One),
            2 => Ok(Setup::Two),
            _ => Err(SetupError::Setup(n)),
        }
    }

    /// The setup's number in Table 3-1.
    pub fn number(self) -> u8 {
        match self {
            Setup::One => 1,
            Setup::Two => 2,
        }
    }

    /// The objective: (3-37) ∫u² by the method's quadrature (setup 1), or (3-49)'s node sum
    /// (setup 2).
    pub fn objective(self) -> Objective {
        match self {
            Setup::One => Objective::Integral,
            Setup::Two => Objective::NodeSum,
        }
    }

    /// The manipulator with the setup's running cost.
    pub fn model(self) -> TwoLink {
        match self {
            Setup::One => TwoLink::default(),
            Setup::Two => TwoLink::default().with_tracking_cost(),
        }
    }

    /// The final time, the one rule for every interface. A given `final_time` \[s\] fixes it
    /// at that value (it must be positive and finite), for either setup. Otherwise, with
    /// `free_time` Some(true), it is free in [1, 6] s ([`FREE_FINAL_TIME`]); with Some(false)
    /// fixed: at 6 s for setup 2 (Table 3-3), and an error for setup 1, which the thesis poses
    /// with a free final time only (3.6.1, Table 3-2: no fixed value to take); with None the
    /// setup's own: free for setup 1, fixed at 6 s for setup 2.
    pub fn final_time(
        self,
        free_time: Option<bool>,
        final_time: Option<f64>,
    ) -> Result<FinalTime, SetupError> {
        match (final_time, free_time, self) {
            (Some(t), _, _) if !(t.is_finite() && t > 0.0) => Err(SetupError::FinalTime(t)),
            (Some(t), _, _) => Ok(FinalTime::Fixed(t)),
            (None, Some(true), _) | (None, None, Setup::One) => Ok(FREE_FINAL_TIME),
            (None, Some(false), Setup::One) => Err(SetupError::Setup1Fixed),
            (None, _, Setup::Two) => Ok(FinalTime::Fixed(SETUP_2_FIXED_FINAL_TIME)),
        }
    }
}

/// `segments` if it is at least 1.
pub fn check_segments(segments: usize) -> Result<usize, SetupError> {
    if segments == 0 {
        return Err(SetupError::Segments(0));
    }
    Ok(segments)
}

/// A two-link swing-up as the thesis's setups pose it (Table 3-1), transcribed and solved.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SwingUp {
    /// The method.
    pub method: Method,
    /// Segments N.
    pub segments: usize,
    /// Final time.
    pub final_time: FinalTime,
    /// Objective: (3-37) ∫u² (`Integral`, with `TwoLink::weights` None) or (3-49) node sum with
    /// the weights (3-50).
    pub objective: Objective,
}

/// The solved swing-up: the solver's result and the node trajectories.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SwingUpResult {
    /// The setup.
    pub setup: SwingUp,
    /// The model.
    pub model: TwoLink,
    /// The solver's result (status, iterations, objective, violation, timings).
    pub solution: crate::ipm::Solution,
    /// Node times \[s\].
    pub t: Vec<f64>,
    /// Node states (q₁, q₂, q̇₁, q̇₂).
    pub x: Vec<Vec<f64>>,
    /// Node controls (u₁, u₂) \[N m\].
    pub u: Vec<Vec<f64>>,
}

impl SwingUp {
    /// `setup` of Table 3-1 by `method` on `segments` segments (at least 1), its final time by
    /// the one rule [`Setup::final_time`]. For single shooting
    /// ([`crate::single_shooting::SingleShooting`]) the method is not used: take the segments,
    /// final time, objective and [`SwingUp::model`].
    pub fn new(
        method: Method,
        setup: Setup,
        segments: usize,
        free_time: Option<bool>,
        final_time: Option<f64>,
    ) -> Result<Self, SetupError> {
        Ok(SwingUp {
            method,
            segments: check_segments(segments)?,
            final_time: setup.final_time(free_time, final_time)?,
            objective: setup.objective(),
        })
    }

    /// Setup 1 of Table 3-1 for `method`: objective (3-37), final time free in [1, 6] s
    /// (Table 3-2), N = 40 ([`SwingUp::new`] with the setup's own final time).
    pub fn setup1(method: Method) -> Self {
        Self::new(method, Setup::One, 40, None, None)
            .expect("setup 1 on 40 segments with its own final time is valid")
    }

    /// Setup 2 of Table 3-1: objective (3-49) with (3-50), final time free in [1, 6] s or fixed
    /// at 6 s (Table 3-3), N = 40 ([`SwingUp::new`]).
    pub fn setup2(method: Method, free_time: bool) -> Self {
        Self::new(method, Setup::Two, 40, Some(free_time), None)
            .expect("setup 2 on 40 segments without a given final time is valid")
    }

    /// The setup, from the objective: (3-37) is setup 1's, (3-49) setup 2's.
    pub fn setup(&self) -> Setup {
        match self.objective {
            Objective::Integral => Setup::One,
            Objective::NodeSum => Setup::Two,
        }
    }

    /// The manipulator with the setup's running cost ([`Setup::model`]).
    pub fn model(&self) -> TwoLink {
        self.setup().model()
    }

    /// The transcription that [`SwingUp::solve`] solves.
    pub fn transcription(&self) -> Transcription<TwoLink> {
        Transcription {
            ocp: self.model(),
            method: self.method,
            segments: self.segments,
            final_time: self.final_time,
            objective: self.objective,
        }
    }

    /// Transcribes and solves it with `options`.
    pub fn solve(
        &self,
        options: &crate::ipm::IpmOptions,
    ) -> Result<SwingUpResult, crate::ipm::SolveError> {
        let model = self.model();
        let mut nlp = self.transcription().nlp();
        let solution = crate::ipm::solve(&mut nlp, options)?;
        let (t, x, u) = nlp.elements.unpack(&solution.x);
        Ok(SwingUpResult {
            setup: self.clone(),
            model,
            solution,
            t,
            x,
            u,
        })
    }
}
