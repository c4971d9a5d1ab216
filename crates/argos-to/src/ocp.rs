//! Optimal-control problems and their direct transcriptions (thesis 3.3).
//!
//! An [`Ocp`]: dynamics ẋ = f(x, u), a running cost w(x, u), state and control bounds, a fixed
//! initial state and (optionally) a fixed final state, over a fixed or free final time.
//! [`Trapezoidal`] transcribes it by trapezoidal collocation (3-6)–(3-12) into an
//! [`Elements`] problem, i.e. a sparse NLP ([`ElementNlp`]) with exact derivatives.
//!
//! Variable layout, node-major (so the KKT matrix is banded in time): [x₀, u₀, x₁, u₁, …, x_N,
//! u_N, T], T only with a free final time.

use num_dual::DualNum;

use crate::elements::{ElementNlp, Elements};
use crate::nlp::INF;

/// A continuous-time optimal-control problem.
pub trait Ocp {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// ẋ = f(x, u).
    fn dynamics<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D], u: &[D], xdot: &mut [D]);
    /// The running cost w(x, u).
    fn running_cost<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D], u: &[D]) -> D;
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

/// Trapezoidal collocation (3-6)–(3-9) of an [`Ocp`] on N uniform segments; the initial guess
/// is the linear interpolation (3-43)–(3-46) from the initial to the final state, controls 0.
pub struct Trapezoidal<P> {
    /// The problem.
    pub ocp: P,
    /// Number of segments N.
    pub segments: usize,
    /// The final time.
    pub final_time: FinalTime,
    /// The objective.
    pub objective: Objective,
}

impl<P: Ocp> Trapezoidal<P> {
    /// The transcription as a sparse NLP.
    pub fn nlp(self) -> ElementNlp<Self> {
        ElementNlp::new(self)
    }

    fn node(&self) -> usize {
        self.ocp.nx() + self.ocp.nu()
    }

    fn time_var(&self) -> Option<usize> {
        matches!(self.final_time, FinalTime::Free { .. }).then(|| (self.segments + 1) * self.node())
    }

    /// The variables of node k: x_k, u_k.
    fn node_vars(&self, k: usize) -> Vec<usize> {
        (k * self.node()..(k + 1) * self.node()).collect()
    }

    /// State and control trajectories of a solution: (t, x per node, u per node).
    pub fn unpack(&self, z: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let (nx, nn) = (self.ocp.nx(), self.node());
        let t_f = match self.final_time {
            FinalTime::Fixed(t) => t,
            FinalTime::Free { .. } => z[self.time_var().expect("free time")],
        };
        let n = self.segments;
        let t = (0..=n).map(|k| t_f * k as f64 / n as f64).collect();
        let x = (0..=n).map(|k| z[k * nn..k * nn + nx].to_vec()).collect();
        let u = (0..=n)
            .map(|k| z[k * nn + nx..(k + 1) * nn].to_vec())
            .collect();
        (t, x, u)
    }

    fn horizon<D: DualNum<Primitive = f64> + Copy>(&self, v: &[D]) -> D {
        match self.final_time {
            FinalTime::Fixed(t) => D::from(t),
            FinalTime::Free { .. } => *v.last().expect("T is the last local variable"),
        }
    }
}

impl<P: Ocp> Elements for Trapezoidal<P> {
    fn num_variables(&self) -> usize {
        (self.segments + 1) * self.node() + usize::from(self.time_var().is_some())
    }

    fn variables(&self, x_l: &mut [f64], x_u: &mut [f64], x0: &mut [f64]) {
        let (nx, nn, n) = (self.ocp.nx(), self.node(), self.segments);
        let (sl, su) = self.ocp.state_bounds();
        let (ul, uu) = self.ocp.control_bounds();
        let xi = self.ocp.initial_state();
        let xf = self.ocp.final_state();
        for k in 0..=n {
            let o = k * nn;
            x_l[o..o + nx].copy_from_slice(&sl);
            x_u[o..o + nx].copy_from_slice(&su);
            x_l[o + nx..o + nn].copy_from_slice(&ul);
            x_u[o + nx..o + nn].copy_from_slice(&uu);
            let s = k as f64 / n as f64;
            for i in 0..nx {
                let end = xf.as_ref().map_or(xi[i], |f| f[i]);
                x0[o + i] = xi[i] + s * (end - xi[i]);
            }
            x0[o + nx..o + nn].iter_mut().for_each(|v| *v = 0.0);
        }
        x_l[..nx].copy_from_slice(&xi);
        x_u[..nx].copy_from_slice(&xi);
        if let Some(f) = xf {
            x_l[n * nn..n * nn + nx].copy_from_slice(&f);
            x_u[n * nn..n * nn + nx].copy_from_slice(&f);
        }
        if let (Some(i), FinalTime::Free { min, max, guess }) = (self.time_var(), self.final_time) {
            (x_l[i], x_u[i], x0[i]) = (min, max, guess);
        }
    }

    fn num_objective_elements(&self) -> usize {
        self.segments + 1
    }

    fn objective_vars(&self, e: usize) -> Vec<usize> {
        let mut v = self.node_vars(e);
        v.extend(self.time_var());
        v
    }

    fn objective_element<D: DualNum<Primitive = f64> + Copy>(&self, e: usize, v: &[D]) -> D {
        let nx = self.ocp.nx();
        let w = self.ocp.running_cost(&v[..nx], &v[nx..self.node()]);
        let n = self.segments;
        match self.objective {
            // (3-6): h/2 at the ends, h inside.
            Objective::Integral => {
                let h = self.horizon(v) / n as f64;
                let weight = if e == 0 || e == n { 0.5 } else { 1.0 };
                w * h * weight
            }
            Objective::NodeSum => {
                if e == 0 {
                    D::from(0.0)
                } else {
                    w
                }
            }
        }
    }

    fn num_constraint_elements(&self) -> usize {
        self.segments
    }

    fn constraint_vars(&self, e: usize) -> Vec<usize> {
        let mut v = self.node_vars(e);
        v.extend(self.node_vars(e + 1));
        v.extend(self.time_var());
        v
    }

    fn constraint_rows(&self, e: usize) -> (usize, usize) {
        (e * self.ocp.nx(), self.ocp.nx())
    }

    fn constraint_bounds(&self, _: usize, lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(0.0);
        hi.fill(0.0);
    }

    /// (3-9): x_{k+1} − x_k − h/2 (f_k + f_{k+1}) = 0.
    fn constraint_element<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _: usize,
        v: &[D],
        out: &mut [D],
    ) {
        let (nx, nn) = (self.ocp.nx(), self.node());
        let h = self.horizon(v) / self.segments as f64;
        let mut f0 = vec![D::from(0.0); nx];
        let mut f1 = vec![D::from(0.0); nx];
        self.ocp.dynamics(&v[..nx], &v[nx..nn], &mut f0);
        self.ocp
            .dynamics(&v[nn..nn + nx], &v[nn + nx..2 * nn], &mut f1);
        for i in 0..nx {
            out[i] = v[nn + i] - v[i] - h * 0.5 * (f0[i] + f1[i]);
        }
    }

    fn num_constraints(&self) -> usize {
        self.segments * self.ocp.nx()
    }
}

/// Bounds that are absent.
pub fn unbounded(n: usize) -> (Vec<f64>, Vec<f64>) {
    (vec![-INF; n], vec![INF; n])
}
