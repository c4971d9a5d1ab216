//! Optimal-control problems and their direct transcriptions (thesis 3.3).
//!
//! An [`Ocp`]: dynamics ẋ = f(x, u), a running cost w(x, u), state and control bounds, a fixed
//! initial state and (optionally) a fixed final state, over a fixed or free final time.
//! [`Transcription`] turns it by trapezoidal collocation (3-6)–(3-12), Hermite–Simpson
//! collocation (3-13)–(3-15) (separated form) or RK4 multiple shooting (3-4)–(3-5) into an
//! [`Elements`] problem, i.e. a sparse NLP ([`ElementNlp`]) with exact derivatives.
//!
//! [`rk4`] is the one RK4 step of an [`Ocp`]'s dynamics, generic over the scalar: multiple
//! shooting here, [`crate::single_shooting`] and the NMPC plant ([`rk4_step`]) all call it.
//!
//! Variable layout, point-major (so the KKT matrix is banded in time): [x₀, u₀, (x_½, u_½,) x₁,
//! u₁, …, x_N, u_N, T], T only with a free final time.

use crate::ad::Scalar;

use crate::elements::{ElementNlp, Elements};
use crate::nlp::INF;

/// A continuous-time optimal-control problem.
pub trait Ocp {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// ẋ = f(x, u).
    fn dynamics<D: Scalar>(&self, x: &[D], u: &[D], xdot: &mut [D]);
    /// The running cost w(x, u).
    fn running_cost<D: Scalar>(&self, x: &[D], u: &[D]) -> D;
    /// Whether w is at most quadratic in (x, u): with a fixed final time its Hessian is then
    /// computed once ([`crate::elements::Elements::objective_hessian_is_constant`]).
    fn running_cost_is_quadratic(&self) -> bool {
        false
    }
    /// State bounds (lower, upper).
    fn state_bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Control bounds (lower, upper).
    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// The fixed initial state.
    fn initial_state(&self) -> Vec<f64>;
    /// The fixed final state, if any.
    fn final_state(&self) -> Option<Vec<f64>>;
}

/// The final time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum FinalTime {
    /// T fixed \[s\].
    Fixed(f64),
    /// T free within [min, max], starting from `guess` \[s\].
    Free {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
        /// Initial guess.
        guess: f64,
    },
}

/// How the running cost enters the objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Objective {
    /// ∫ w dt by the transcription's quadrature ((3-6) for trapezoidal collocation), e.g.
    /// (3-37)–(3-38).
    Integral,
    /// Σ_{k=1..N} w(x_k, u_k), the node sum of (3-49).
    NodeSum,
}

/// A collocation method (thesis 3.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Method {
    /// Trapezoidal collocation (3-6)–(3-12): points are the N + 1 nodes.
    Trapezoidal,
    /// Hermite–Simpson collocation, separated form (3-13)–(3-15): the midpoint states and
    /// controls are decision variables, 2N + 1 points.
    HermiteSimpson,
    /// Multiple shooting (3-4)–(3-5) with one RK4 step per segment: x_{k+1} = RK4(x_k, u_k, h),
    /// controls constant over each segment (u_N enters only a node-sum objective).
    MultipleShooting,
}

/// A direct transcription of an [`Ocp`] on N uniform segments. The initial guess is the linear
/// interpolation (3-43)–(3-46) from the initial to the final state, controls 0.
pub struct Transcription<P> {
    /// The problem.
    pub ocp: P,
    /// The method.
    pub method: Method,
    /// Number of segments N.
    pub segments: usize,
    /// The final time.
    pub final_time: FinalTime,
    /// The objective.
    pub objective: Objective,
}

impl<P: Ocp> Transcription<P> {
    /// The transcription as a sparse NLP.
    pub fn nlp(self) -> ElementNlp<Self> {
        ElementNlp::new(self)
    }

    fn node(&self) -> usize {
        self.ocp.nx() + self.ocp.nu()
    }

    /// Points per segment: 1 (trapezoidal) or 2 (node and midpoint).
    fn stride(&self) -> usize {
        match self.method {
            Method::Trapezoidal | Method::MultipleShooting => 1,
            Method::HermiteSimpson => 2,
        }
    }

    /// Constraint element `e` (the order of [`Elements::num_constraint_elements`]).
    fn element(&self, e: usize) -> Part {
        if self.method == Method::MultipleShooting {
            return if e.is_multiple_of(2) {
                Part::State(e / 2)
            } else {
                Part::Step(e / 2)
            };
        }
        let s = self.stride();
        let (k, j) = (e / (s + 1), e % (s + 1));
        if k == self.segments {
            Part::Point(s * k)
        } else if j == 0 {
            Part::State(k)
        } else {
            Part::Point(s * k + j - 1)
        }
    }

    /// The segments point `p` belongs to, in order, with its position q in each (0 ..= s).
    fn segments_of(&self, p: usize) -> impl Iterator<Item = (usize, usize)> {
        let (s, n) = (self.stride(), self.segments);
        let before = (p.is_multiple_of(s) && p >= s).then(|| (p / s - 1, s));
        let own = (p / s < n).then(|| (p / s, p % s));
        before.into_iter().chain(own)
    }

    /// Number of points (nodes and, for Hermite–Simpson, midpoints).
    pub fn num_points(&self) -> usize {
        self.stride() * self.segments + 1
    }

    fn time_var(&self) -> Option<usize> {
        matches!(self.final_time, FinalTime::Free { .. }).then(|| self.num_points() * self.node())
    }

    fn point_vars(&self, p: usize) -> Vec<usize> {
        (p * self.node()..(p + 1) * self.node()).collect()
    }

    /// The final time of a solution \[s\].
    pub fn final_time_of(&self, z: &[f64]) -> f64 {
        match self.final_time {
            FinalTime::Fixed(t) => t,
            FinalTime::Free { .. } => z[self.time_var().expect("free time")],
        }
    }

    /// The trajectories at the nodes of a solution: (t, x per node, u per node).
    pub fn unpack(&self, z: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let (nx, nn, n) = (self.ocp.nx(), self.node(), self.segments);
        let t_f = self.final_time_of(z);
        let at = |k: usize| k * self.stride() * nn;
        let t = (0..=n).map(|k| t_f * k as f64 / n as f64).collect();
        let x = (0..=n).map(|k| z[at(k)..at(k) + nx].to_vec()).collect();
        let u = (0..=n)
            .map(|k| z[at(k) + nx..at(k) + nn].to_vec())
            .collect();
        (t, x, u)
    }

    /// The segment length h = T/N: a number when T is fixed (so that products with it stay
    /// products with a constant), the last local variable / N when it is free.
    fn step_length<D: Scalar>(&self, v: &[D]) -> SegmentLength<D> {
        match self.final_time {
            FinalTime::Fixed(t) => SegmentLength::Fixed(t / self.segments as f64),
            FinalTime::Free { .. } => SegmentLength::Free(
                *v.last().expect("T is the last local variable") / self.segments as f64,
            ),
        }
    }
}

/// A constraint element of a transcription.
#[derive(Clone, Copy)]
enum Part {
    /// The terms of segment k linear in the states.
    State(usize),
    /// The dynamics term of point p in the row blocks of its segments (collocation).
    Point(usize),
    /// The RK4 step of segment k (multiple shooting).
    Step(usize),
}

/// A segment length h, of a quadrature or of an [`rk4`] step.
#[derive(Debug, Clone, Copy)]
pub enum SegmentLength<D> {
    /// A number (a fixed final time): products with it stay products with a constant, which
    /// for dual numbers is the cheaper product.
    Fixed(f64),
    /// A scalar of the evaluation (a free final time, or single shooting's h = T/N).
    Free(D),
}

impl<D: Scalar> SegmentLength<D> {
    /// h x c.
    fn times(self, x: D, c: f64) -> D {
        match self {
            SegmentLength::Fixed(h) => x * (h * c),
            SegmentLength::Free(h) => h * x * c,
        }
    }

    /// h/6 · x, RK4's weight (3-2) in the thesis's order (h/6 rounded first, as the CasADi
    /// reference `benches/reference/two_link_vs_casadi.py` writes it).
    fn sixth_times(self, x: D) -> D {
        match self {
            SegmentLength::Fixed(h) => x * (h / 6.0),
            SegmentLength::Free(h) => h / 6.0 * x,
        }
    }
}

/// One RK4 step (3-2) of `ocp`'s dynamics from `x` over the segment length `h` with the control
/// `u` held: x⁺ = x + h/6 (k₁ + 2k₂ + 2k₃ + k₄), k₁ = f(x, u), k₂ = f(x + h/2 k₁, u),
/// k₃ = f(x + h/2 k₂, u), k₄ = f(x + h k₃, u). Generic over the scalar: f64 for a plant
/// ([`rk4_step`]), dual numbers for the derivatives of multiple shooting ([`Transcription`]) and
/// single shooting ([`crate::single_shooting`]). x⁺ is written to `out` (nx); `scratch` holds at
/// least 5·nx scalars (the four stages and the stage point), so that a caller that keeps it
/// allocates nothing.
pub fn rk4<P: Ocp, D: Scalar>(
    ocp: &P,
    x: &[D],
    u: &[D],
    h: SegmentLength<D>,
    scratch: &mut [D],
    out: &mut [D],
) {
    let nx = x.len();
    let (k1, rest) = scratch.split_at_mut(nx);
    let (k2, rest) = rest.split_at_mut(nx);
    let (k3, rest) = rest.split_at_mut(nx);
    let (k4, rest) = rest.split_at_mut(nx);
    let xs = &mut rest[..nx];
    ocp.dynamics(x, u, k1);
    for i in 0..nx {
        xs[i] = x[i] + h.times(k1[i], 0.5);
    }
    ocp.dynamics(xs, u, k2);
    for i in 0..nx {
        xs[i] = x[i] + h.times(k2[i], 0.5);
    }
    ocp.dynamics(xs, u, k3);
    for i in 0..nx {
        xs[i] = x[i] + h.times(k3[i], 1.0);
    }
    ocp.dynamics(xs, u, k4);
    for i in 0..nx {
        out[i] = x[i] + h.sixth_times(k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]);
    }
}

/// One RK4 step ([`rk4`]) of `ocp`'s dynamics over `dt` with constant `u`, in f64: the plant of
/// an NMPC run ([`crate::nmpc`]), a re-simulation of a plan.
pub fn rk4_step<P: Ocp>(ocp: &P, x: &[f64], u: &[f64], dt: f64) -> Vec<f64> {
    let mut scratch = vec![0.0; 5 * x.len()];
    let mut out = vec![0.0; x.len()];
    rk4(ocp, x, u, SegmentLength::Fixed(dt), &mut scratch, &mut out);
    out
}

impl<P: Ocp> Elements for Transcription<P> {
    fn num_variables(&self) -> usize {
        self.num_points() * self.node() + usize::from(self.time_var().is_some())
    }

    fn variables(&self, x_l: &mut [f64], x_u: &mut [f64], x0: &mut [f64]) {
        let (nx, nn) = (self.ocp.nx(), self.node());
        let np = self.num_points();
        let (sl, su) = self.ocp.state_bounds();
        let (ul, uu) = self.ocp.control_bounds();
        let xi = self.ocp.initial_state();
        let xf = self.ocp.final_state();
        for p in 0..np {
            let o = p * nn;
            x_l[o..o + nx].copy_from_slice(&sl);
            x_u[o..o + nx].copy_from_slice(&su);
            x_l[o + nx..o + nn].copy_from_slice(&ul);
            x_u[o + nx..o + nn].copy_from_slice(&uu);
            let s = p as f64 / (np - 1) as f64;
            for i in 0..nx {
                let end = xf.as_ref().map_or(xi[i], |f| f[i]);
                x0[o + i] = xi[i] + s * (end - xi[i]);
            }
            x0[o + nx..o + nn].iter_mut().for_each(|v| *v = 0.0);
        }
        x_l[..nx].copy_from_slice(&xi);
        x_u[..nx].copy_from_slice(&xi);
        if let Some(f) = xf {
            let o = (np - 1) * nn;
            x_l[o..o + nx].copy_from_slice(&f);
            x_u[o..o + nx].copy_from_slice(&f);
        }
        if let (Some(i), FinalTime::Free { min, max, guess }) = (self.time_var(), self.final_time) {
            (x_l[i], x_u[i], x0[i]) = (min, max, guess);
        }
    }

    fn num_objective_elements(&self) -> usize {
        self.num_points()
    }

    fn objective_vars(&self, e: usize) -> Vec<usize> {
        let mut v = self.point_vars(e);
        v.extend(self.time_var());
        v
    }

    fn objective_element<D: Scalar>(&self, e: usize, v: &[D]) -> D {
        let nx = self.ocp.nx();
        let w = self.ocp.running_cost(&v[..nx], &v[nx..self.node()]);
        let last = self.num_points() - 1;
        let is_node = e.is_multiple_of(self.stride());
        match self.objective {
            Objective::Integral => {
                let h = self.step_length(v);
                // Trapezoid (3-6) or Simpson (3-13) weights.
                let weight = match (self.method, is_node, e == 0 || e == last) {
                    // Controls constant over a segment: the rectangle rule.
                    (Method::MultipleShooting, _, _) => {
                        if e == last {
                            0.0
                        } else {
                            1.0
                        }
                    }
                    (Method::Trapezoidal, _, true) => 0.5,
                    (Method::Trapezoidal, _, false) => 1.0,
                    (Method::HermiteSimpson, true, true) => 1.0 / 6.0,
                    (Method::HermiteSimpson, true, false) => 2.0 / 6.0,
                    (Method::HermiteSimpson, false, _) => 4.0 / 6.0,
                };
                h.times(w, weight)
            }
            Objective::NodeSum => {
                if e == 0 || !is_node {
                    D::from(0.0)
                } else {
                    w
                }
            }
        }
    }

    /// Per segment, one element for the terms linear in the states; for collocation one
    /// element per point for its dynamics term in every row block it appears in (a node in
    /// the blocks of both its segments, so its dynamics is evaluated once per pass, not twice),
    /// for shooting one per segment for its RK4 step. The elements are ordered so that every
    /// value, Jacobian and Hessian entry is summed in the same order as with one dynamics
    /// element per (segment, point): point-major, each segment's state element before its
    /// first point.
    fn num_constraint_elements(&self) -> usize {
        match self.method {
            Method::MultipleShooting => 2 * self.segments,
            _ => self.segments + self.num_points(),
        }
    }

    fn constraint_vars(&self, e: usize) -> Vec<usize> {
        let (s, nx) = (self.stride(), self.ocp.nx());
        match self.element(e) {
            Part::State(k) => (s * k..=s * k + s)
                .flat_map(|p| self.point_vars(p).into_iter().take(nx))
                .collect(),
            Part::Point(p) | Part::Step(p) => {
                let mut v = self.point_vars(p);
                v.extend(self.time_var());
                v
            }
        }
    }

    fn constraint_rows(&self, e: usize) -> Vec<usize> {
        let rows = self.stride() * self.ocp.nx();
        let block = |k: usize| k * rows..(k + 1) * rows;
        match self.element(e) {
            Part::State(k) | Part::Step(k) => block(k).collect(),
            Part::Point(p) => self.segments_of(p).flat_map(|(k, _)| block(k)).collect(),
        }
    }

    fn constraint_row_block(&self, e: usize) -> Option<usize> {
        matches!(self.element(e), Part::Point(_)).then(|| self.stride() * self.ocp.nx())
    }

    fn constraint_is_linear(&self, e: usize) -> bool {
        matches!(self.element(e), Part::State(_))
    }

    fn objective_hessian_is_constant(&self, _: usize) -> bool {
        self.time_var().is_none() && self.ocp.running_cost_is_quadratic()
    }

    fn constraint_bounds(&self, _: usize, lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(0.0);
        hi.fill(0.0);
    }

    /// Trapezoidal (3-9): x_{k+1} − x_k − h/2 (f_k + f_{k+1}) = 0. Hermite–Simpson, separated:
    /// (3-14) x_{k+1} − x_k − h/6 (f_k + 4 f_{k+½} + f_{k+1}) = 0 and (3-15)
    /// x_{k+½} − ½ (x_k + x_{k+1}) − h/8 (f_k − f_{k+1}) = 0. Element 0 of a segment holds the
    /// state terms, element 1 + q the dynamics terms of the segment's point q.
    fn constraint_element<D: Scalar>(&self, e: usize, v: &[D], out: &mut [D]) {
        let (nx, nn, s) = (self.ocp.nx(), self.node(), self.stride());
        let p = match self.element(e) {
            Part::State(_) => {
                // v holds the states of the segment's points in order.
                let x = |p: usize, i: usize| v[p * nx + i];
                for i in 0..nx {
                    match self.method {
                        Method::Trapezoidal => out[i] = x(1, i) - x(0, i),
                        Method::MultipleShooting => out[i] = x(1, i),
                        Method::HermiteSimpson => {
                            out[i] = x(2, i) - x(0, i);
                            out[nx + i] = x(1, i) - (x(0, i) + x(2, i)) * 0.5;
                        }
                    }
                }
                return;
            }
            Part::Point(p) => p,
            Part::Step(_) => {
                // (3-4)–(3-5): −RK4(x_k, u_k, h).
                let h = self.step_length(v);
                // One scratch allocation for the four stages and the stage point.
                let mut scratch = vec![D::from(0.0); 5 * nx];
                rk4(&self.ocp, &v[..nx], &v[nx..nn], h, &mut scratch, out);
                out[..nx].iter_mut().for_each(|o| *o = -*o);
                return;
            }
        };
        let h = self.step_length(v);
        let mut f = vec![D::from(0.0); nx];
        self.ocp.dynamics(&v[..nx], &v[nx..nn], &mut f);
        // In the block of each of its segments, the point's (position q's) coefficients of f
        // in the quadrature rows and in the Hermite-interpolation rows.
        for (b, (_, q)) in self.segments_of(p).enumerate() {
            let (quad, hermite) = match (self.method, q) {
                (Method::Trapezoidal | Method::MultipleShooting, _) => (-0.5, 0.0),
                (Method::HermiteSimpson, 0) => (-1.0 / 6.0, -1.0 / 8.0),
                (Method::HermiteSimpson, 1) => (-4.0 / 6.0, 0.0),
                (Method::HermiteSimpson, _) => (-1.0 / 6.0, 1.0 / 8.0),
            };
            let o = b * s * nx;
            for i in 0..nx {
                out[o + i] = h.times(f[i], quad);
                if s == 2 {
                    out[o + nx + i] = h.times(f[i], hermite);
                }
            }
        }
    }

    fn num_constraints(&self) -> usize {
        self.segments * self.stride() * self.ocp.nx()
    }
}

/// Bounds that are absent.
pub fn unbounded(n: usize) -> (Vec<f64>, Vec<f64>) {
    (vec![-INF; n], vec![INF; n])
}

impl<P: Ocp + Clone> Transcription<P> {
    /// The state and control of a solution `z` at time `t` by the method's own interpolant
    /// (Kelly 2017, the thesis's refs. for 3.3):
    /// - trapezoidal: controls linear, states quadratic, x(τ) = x_k + f_k τ + (f_{k+1} − f_k) τ²/(2h);
    /// - Hermite–Simpson: controls quadratic through (u_k, u_{k+½}, u_{k+1}), states cubic,
    ///   x(τ) = x_k + f_k τ + (−3f_k + 4f_{k+½} − f_{k+1}) τ²/(2h) + (2f_k − 4f_{k+½} + 2f_{k+1}) τ³/(3h²);
    /// - multiple shooting: controls constant, states by one RK4 step of length τ from x_k.
    ///
    /// `t` is clamped to [0, T].
    pub fn interpolate(&self, z: &[f64], t: f64) -> (Vec<f64>, Vec<f64>) {
        let (nx, nn, s) = (self.ocp.nx(), self.node(), self.stride());
        let t_f = self.final_time_of(z);
        let n = self.segments;
        let h = t_f / n as f64;
        let t = t.clamp(0.0, t_f);
        // A node time computed as T·p/N may land a rounding error below its node.
        let k = ((t / h + 1e-9).floor() as usize).min(n - 1);
        let tau = (t - k as f64 * h).max(0.0);
        let point = |p: usize| (&z[p * nn..p * nn + nx], &z[p * nn + nx..p * nn + nn]);
        let f = |x: &[f64], u: &[f64]| {
            let mut d = vec![0.0; nx];
            self.ocp.dynamics(x, u, &mut d);
            d
        };
        let (x0, u0) = point(s * k);
        let (x1, u1) = point(s * k + s);
        match self.method {
            Method::Trapezoidal => {
                let (f0, f1) = (f(x0, u0), f(x1, u1));
                let x = (0..nx)
                    .map(|i| x0[i] + f0[i] * tau + (f1[i] - f0[i]) * tau * tau / (2.0 * h))
                    .collect();
                let u = (0..u0.len())
                    .map(|i| u0[i] + (u1[i] - u0[i]) * tau / h)
                    .collect();
                (x, u)
            }
            Method::HermiteSimpson => {
                let (xm, um) = point(2 * k + 1);
                let (f0, fm, f1) = (f(x0, u0), f(xm, um), f(x1, u1));
                let x = (0..nx)
                    .map(|i| {
                        x0[i]
                            + f0[i] * tau
                            + (-3.0 * f0[i] + 4.0 * fm[i] - f1[i]) * tau * tau / (2.0 * h)
                            + (2.0 * f0[i] - 4.0 * fm[i] + 2.0 * f1[i]) * tau.powi(3)
                                / (3.0 * h * h)
                    })
                    .collect();
                let r = tau / h;
                let u = (0..u0.len())
                    .map(|i| {
                        (2.0 * u0[i] - 4.0 * um[i] + 2.0 * u1[i]) * r * r
                            + (-3.0 * u0[i] + 4.0 * um[i] - u1[i]) * r
                            + u0[i]
                    })
                    .collect();
                (x, u)
            }
            Method::MultipleShooting => (rk4_step(&self.ocp, x0, u0, tau), u0.to_vec()),
        }
    }

    /// A start for `self` from waypoints of the state: (time fraction in [0, 1], state), the
    /// initial and final states included implicitly, interpolated linearly between them, controls
    /// 0 ((3-47)–(3-48): a piecewise-linear guess through intermediate states, e.g. the
    /// pendulum passing horizontal). Waypoint fractions must increase strictly inside (0, 1).
    pub fn piecewise_linear_guess(
        &self,
        waypoints: &[(f64, Vec<f64>)],
    ) -> Result<Vec<f64>, crate::nlp::ProblemError> {
        let nx = self.ocp.nx();
        let xi = self.ocp.initial_state();
        let xf = self.ocp.final_state().unwrap_or_else(|| xi.clone());
        let mut pts = vec![(0.0, xi)];
        for (s, x) in waypoints {
            if !(s.is_finite() && *s > pts.last().expect("one").0 && *s < 1.0) || x.len() != nx {
                return Err(crate::nlp::ProblemError::Start(format!(
                    "waypoint at {s}: fractions must increase strictly inside (0, 1) and states have {nx} entries"
                )));
            }
            pts.push((*s, x.clone()));
        }
        pts.push((1.0, xf));
        let nlp_vars = self.num_variables();
        let (mut l, mut u, mut z) = (
            vec![0.0; nlp_vars],
            vec![0.0; nlp_vars],
            vec![0.0; nlp_vars],
        );
        self.variables(&mut l, &mut u, &mut z);
        let np = self.num_points();
        for p in 0..np {
            let s = p as f64 / (np - 1) as f64;
            let j = pts
                .windows(2)
                .position(|w| s <= w[1].0)
                .unwrap_or(pts.len() - 2);
            let (a, b) = (&pts[j], &pts[j + 1]);
            let r = (s - a.0) / (b.0 - a.0);
            for i in 0..nx {
                z[p * self.node() + i] = a.1[i] + r * (b.1[i] - a.1[i]);
            }
        }
        Ok(z)
    }

    /// Mesh refinement: the same problem on `factor` times as many segments, and the start for
    /// it interpolated from the solution `z` of `self` by [`Transcription::interpolate`] (the
    /// final time carried over when free). Solve the returned transcription from the returned
    /// point, e.g. `t.nlp().with_initial_point(z0)`.
    pub fn refine(&self, z: &[f64], factor: usize) -> (Transcription<P>, Vec<f64>) {
        let fine = Transcription {
            ocp: self.ocp.clone(),
            method: self.method,
            segments: self.segments * factor.max(1),
            final_time: self.final_time,
            objective: self.objective,
        };
        let n = fine.num_variables();
        let (mut l, mut u, mut z0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        fine.variables(&mut l, &mut u, &mut z0);
        let t_f = self.final_time_of(z);
        if let Some(i) = fine.time_var() {
            z0[i] = t_f;
        }
        let np = fine.num_points();
        let nx = self.ocp.nx();
        for p in 0..np {
            let t = t_f * p as f64 / (np - 1) as f64;
            let (x, uu) = self.interpolate(z, t);
            let o = p * fine.node();
            z0[o..o + nx].copy_from_slice(&x);
            z0[o + nx..o + fine.node()].copy_from_slice(&uu);
        }
        (fine, z0)
    }
}
