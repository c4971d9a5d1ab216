//! The two-link manipulator of thesis 3.6, (3-23)–(3-35): swing-up from hanging (q = 0) to
//! upright (q₁ = π), state x = (q₁, q₂, q̇₁, q̇₂) (3-30), controls the two joint torques.
//!
//! The thesis gives no masses or lengths. argos uses two uniform rods of 1 kg and 0.5 m (the
//! shared reference runs' "light links"): l_c = 0.25 m, I = m l²/12 about the CoM, g = 9.81.
//! Two typos of the thesis are corrected: (3-27) reads b₂₂ = (I₂ + m₂ l₂c²) q̈₂ (the q̈₂ is the
//! equation's, not the coefficient's), and (3-33) writes M q̈ = N − u where (3-23)–(3-24) give
//! u = M q̈ + N, i.e. q̈ = M⁻¹(u − N), which argos uses (with it q = 0 is the stable hanging
//! equilibrium, as the thesis says).

use crate::ad::Scalar;

use crate::ocp::Ocp;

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

/// A two-link swing-up as the thesis's setups pose it (Table 3-1), transcribed and solved.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SwingUp {
    /// The method.
    pub method: crate::ocp::Method,
    /// Segments N.
    pub segments: usize,
    /// Final time.
    pub final_time: crate::ocp::FinalTime,
    /// Objective: (3-37) ∫u² (`Integral`, with `TwoLink::weights` None) or (3-49) node sum with
    /// the weights (3-50).
    pub objective: crate::ocp::Objective,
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
    /// Setup 1 of Table 3-1 for `method`: objective (3-37), final time free in [1, 6] s
    /// (Table 3-2), N = 40.
    pub fn setup1(method: crate::ocp::Method) -> Self {
        SwingUp {
            method,
            segments: 40,
            final_time: crate::ocp::FinalTime::Free {
                min: 1.0,
                max: 6.0,
                guess: 4.0,
            },
            objective: crate::ocp::Objective::Integral,
        }
    }

    /// Setup 2 of Table 3-1: objective (3-49) with (3-50), final time free in [1, 6] s or fixed
    /// at 6 s (Table 3-3), N = 40.
    pub fn setup2(method: crate::ocp::Method, free_time: bool) -> Self {
        SwingUp {
            method,
            segments: 40,
            final_time: if free_time {
                crate::ocp::FinalTime::Free {
                    min: 1.0,
                    max: 6.0,
                    guess: 4.0,
                }
            } else {
                crate::ocp::FinalTime::Fixed(6.0)
            },
            objective: crate::ocp::Objective::NodeSum,
        }
    }

    /// Transcribes and solves it with `options`.
    pub fn solve(
        &self,
        options: &crate::ipm::IpmOptions,
    ) -> Result<SwingUpResult, crate::ipm::SolveError> {
        let model = match self.objective {
            crate::ocp::Objective::Integral => TwoLink::default(),
            crate::ocp::Objective::NodeSum => TwoLink::default().with_tracking_cost(),
        };
        let mut nlp = crate::ocp::Transcription {
            ocp: model,
            method: self.method,
            segments: self.segments,
            final_time: self.final_time,
            objective: self.objective,
        }
        .nlp();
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
