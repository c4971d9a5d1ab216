//! RK4 single shooting (thesis 3.3.1, (3-1)–(3-3)): the controls are the only decision
//! variables (piecewise constant over N uniform segments, plus the final time T if it is
//! free); the states follow from the fixed initial state by one RK4 step per segment,
//! x_{k+1} = F(x_k, u_k, h), h = T / N (3-2). The NLP's constraints are the final state
//! x_N = x_F (if the [`Ocp`] has one, the "defect constraint" of 3.3.1) and the finite state
//! bounds at the nodes 1 … N as inequality rows (x_N only if it is not fixed).
//!
//! The objective is the one of the multiple-shooting transcription of [`crate::ocp`] with the
//! states eliminated: [`Objective::Integral`] is the rectangle rule h Σ_{k<N} w(x_k, u_k), and
//! [`Objective::NodeSum`] is Σ_{k=1..N} w(x_k, u_k) where the terminal node's control (a free
//! variable of multiple shooting that enters only w(x_N, u_N)) is the point of the control box
//! nearest to 0: for costs separable in x and u with their minimum in u at 0, as (3-49), that is
//! multiple shooting's optimal u_N, so both transcriptions have the same optima.
//!
//! Derivatives are exact, never finite differences: the step Jacobians G_k = ∂F/∂(x_k, u_k, T)
//! by forward-mode AD (dual numbers through the RK4 step) propagate the forward sensitivities
//! S_{k+1} = G_k [S_k; E_{u_k}; e_T] of the states to the variables (a lower-triangular,
//! dense-in-the-past Jacobian). The exact Hessian of the Lagrangian σ f + λᵀg is
//! Σ_k J_kᵀ ∇²ψ_k J_k, ψ_k = σ ℓ_k + p_{k+1}ᵀ F(x_k, u_k, T) with the discrete adjoints
//! p_k = σ ∂ℓ_k/∂x_k + λ_k + G_{k,x}ᵀ p_{k+1} (the constraints are linear in the states), J_k
//! the sensitivity of step k's inputs and ∇²ψ_k by hyper-dual numbers: forward-over-forward on
//! the small step inputs, O(N) step Hessians and O(N³) for the products. With
//! [`SingleShooting::exact_hessian`] false the problem has no Hessian and the interior point
//! uses L-BFGS ([`crate::ipm::Hessian::LimitedMemory`]).

use num_dual::{Dual64, HyperDual64};

use crate::ad::Scalar;
use thiserror::Error;

use crate::nlp::{EvalError, INF, Nlp};
use crate::ocp::{FinalTime, Objective, Ocp, SegmentLength, rk4};

/// Why a single-shooting problem cannot be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ShootingError {
    /// N = 0.
    #[error("single shooting needs at least one segment")]
    Segments,
    /// A final time that is not positive and finite, or free bounds out of order.
    #[error("final time: {0}")]
    FinalTime(String),
    /// The problem's vectors do not have its dimensions, or are not finite.
    #[error("problem data: {0}")]
    Data(String),
}

/// An [`Ocp`] by RK4 single shooting as an [`Nlp`]. Variables: [u_0, …, u_{N−1}, T], T only
/// with a free final time.
pub struct SingleShooting<P> {
    ocp: P,
    segments: usize,
    final_time: FinalTime,
    objective: Objective,
    /// Whether the problem gives its exact Hessian (true, the default) or none, so that the
    /// interior point approximates it by L-BFGS.
    pub exact_hessian: bool,
    nx: usize,
    nu: usize,
    x_init: Vec<f64>,
    x_final: Option<Vec<f64>>,
    u_bounds: (Vec<f64>, Vec<f64>),
    u_terminal: Vec<f64>,
    /// Inequality rows: (node, state component, lower, upper).
    bound_rows: Vec<(usize, usize, f64, f64)>,
    /// The states at the nodes of `values_at`.
    values_at: Option<Vec<f64>>,
    xs: Vec<Vec<f64>>,
    /// A starting point given by [`SingleShooting::with_initial_guess`].
    guess: Option<Vec<f64>>,
    /// The sensitivities (row-major nx × n per node) and step Jacobians (nx × nl per segment)
    /// at `sens_at`.
    sens_at: Option<Vec<f64>>,
    sens: Vec<Vec<f64>>,
    step_jac: Vec<Vec<f64>>,
}

impl<P: Ocp> SingleShooting<P> {
    /// Single shooting of `ocp` over `segments` uniform segments; the controls start at 0 (as
    /// in thesis 3.6.3), clamped into their bounds, T at its guess.
    pub fn new(
        ocp: P,
        segments: usize,
        final_time: FinalTime,
        objective: Objective,
    ) -> Result<Self, ShootingError> {
        if segments == 0 {
            return Err(ShootingError::Segments);
        }
        match final_time {
            FinalTime::Fixed(t) if !(t.is_finite() && t > 0.0) => {
                return Err(ShootingError::FinalTime(format!(
                    "fixed T = {t} must be positive and finite"
                )));
            }
            FinalTime::Free { min, max, guess }
                if !(min.is_finite()
                    && max.is_finite()
                    && min > 0.0
                    && min <= guess
                    && guess <= max) =>
            {
                return Err(ShootingError::FinalTime(format!(
                    "free T needs 0 < min ≤ guess ≤ max, finite (got {min}, {guess}, {max})"
                )));
            }
            _ => {}
        }
        let (nx, nu) = (ocp.nx(), ocp.nu());
        let x_init = ocp.initial_state();
        let x_final = ocp.final_state();
        let (sl, su) = ocp.state_bounds();
        let (ul, uu) = ocp.control_bounds();
        let dims = [
            ("initial state", x_init.len(), nx),
            ("final state", x_final.as_ref().map_or(nx, Vec::len), nx),
            ("state lower bounds", sl.len(), nx),
            ("state upper bounds", su.len(), nx),
            ("control lower bounds", ul.len(), nu),
            ("control upper bounds", uu.len(), nu),
        ];
        if let Some((what, got, want)) = dims.iter().find(|d| d.1 != d.2) {
            return Err(ShootingError::Data(format!(
                "{what} has length {got}, expected {want}"
            )));
        }
        if x_init
            .iter()
            .chain(x_final.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(ShootingError::Data(
                "the initial and final states must be finite".into(),
            ));
        }
        for (lo, hi) in [(&sl, &su), (&ul, &uu)] {
            if lo
                .iter()
                .zip(hi.iter())
                .any(|(l, h)| l.is_nan() || h.is_nan() || l > h)
            {
                return Err(ShootingError::Data(format!(
                    "bounds out of order or NaN: {lo:?} > {hi:?}"
                )));
            }
        }
        let u_terminal: Vec<f64> = (0..nu).map(|i| 0f64.clamp(ul[i], uu[i])).collect();
        let last_bounded = if x_final.is_some() {
            segments - 1
        } else {
            segments
        };
        let mut bound_rows = Vec::new();
        for k in 1..=last_bounded {
            for i in 0..nx {
                if sl[i] > -INF || su[i] < INF {
                    bound_rows.push((k, i, sl[i], su[i]));
                }
            }
        }
        Ok(SingleShooting {
            ocp,
            segments,
            final_time,
            objective,
            exact_hessian: true,
            nx,
            nu,
            x_init,
            x_final,
            u_bounds: (ul, uu),
            u_terminal,
            bound_rows,
            guess: None,
            values_at: None,
            xs: Vec::new(),
            sens_at: None,
            sens: Vec::new(),
            step_jac: Vec::new(),
        })
    }

    /// Starts from `z` = [u_0, …, u_{N−1}, (T)] instead of zero controls, e.g. the controls of
    /// a collocation solution: single shooting of an unstable system from u = 0 rarely
    /// converges (thesis 3.3.1; IPOPT fails on three of the four two-link setups from there
    /// too). The point is clamped into the bounds.
    pub fn with_initial_guess(mut self, z: &[f64]) -> Result<Self, ShootingError> {
        if z.len() != self.n() {
            return Err(ShootingError::Data(format!(
                "initial guess has length {}, expected {}",
                z.len(),
                self.n()
            )));
        }
        if z.iter().any(|v| !v.is_finite()) {
            return Err(ShootingError::Data("initial guess is not finite".into()));
        }
        self.guess = Some(z.to_vec());
        Ok(self)
    }

    /// Without the exact Hessian (the interior point then uses L-BFGS).
    pub fn without_hessian(mut self) -> Self {
        self.exact_hessian = false;
        self
    }

    /// The problem.
    pub fn ocp(&self) -> &P {
        &self.ocp
    }

    /// Number of segments N.
    pub fn segments(&self) -> usize {
        self.segments
    }

    fn free_time(&self) -> bool {
        matches!(self.final_time, FinalTime::Free { .. })
    }

    /// Number of variables n = N·n_u (+ 1).
    fn n(&self) -> usize {
        self.segments * self.nu + usize::from(self.free_time())
    }

    /// Size of a step's local inputs (x_k, u_k, T).
    fn nl(&self) -> usize {
        self.nx + self.nu + usize::from(self.free_time())
    }

    /// The final time of a point \[s\].
    pub fn final_time_of(&self, z: &[f64]) -> f64 {
        match self.final_time {
            FinalTime::Fixed(t) => t,
            FinalTime::Free { .. } => z[self.n() - 1],
        }
    }

    fn control(&self, z: &[f64], k: usize) -> Vec<f64> {
        if k < self.segments {
            z[k * self.nu..(k + 1) * self.nu].to_vec()
        } else {
            self.u_terminal.clone()
        }
    }

    /// Step k's local inputs (x_k, u_k, T) at z with the states `xs`.
    fn local(&self, z: &[f64], xs: &[Vec<f64>], k: usize) -> Vec<f64> {
        let mut v = xs[k].clone();
        v.extend(self.control(z, k));
        if self.free_time() {
            v.push(z[self.n() - 1]);
        }
        v
    }

    fn horizon<D: Scalar>(&self, v: &[D]) -> D {
        match self.final_time {
            FinalTime::Fixed(t) => D::from(t),
            FinalTime::Free { .. } => v[self.nx + self.nu],
        }
    }

    /// (3-2): x_{k+1} = RK4(x_k, u_k, h) ([`rk4`]), u_k held over the segment, h = T/N.
    fn step<D: Scalar>(&self, v: &[D]) -> Vec<D> {
        let nx = self.nx;
        let h = match self.final_time {
            FinalTime::Fixed(t) => SegmentLength::Fixed(t / self.segments as f64),
            FinalTime::Free { .. } => SegmentLength::Free(self.horizon(v) / self.segments as f64),
        };
        let mut scratch = vec![D::from(0.0); 5 * nx];
        let mut out = vec![D::from(0.0); nx];
        rk4(
            &self.ocp,
            &v[..nx],
            &v[nx..nx + self.nu],
            h,
            &mut scratch,
            &mut out,
        );
        out
    }

    /// ℓ_k: node k's share of the objective.
    fn stage_cost<D: Scalar>(&self, k: usize, v: &[D]) -> D {
        let (nx, nu) = (self.nx, self.nu);
        match self.objective {
            Objective::Integral if k < self.segments => {
                let h = self.horizon(v) / self.segments as f64;
                self.ocp.running_cost(&v[..nx], &v[nx..nx + nu]) * h
            }
            Objective::NodeSum if k > 0 => self.ocp.running_cost(&v[..nx], &v[nx..nx + nu]),
            _ => D::from(0.0),
        }
    }

    /// The states at the nodes (3-1), by forward simulation.
    fn simulate(&self, z: &[f64]) -> Vec<Vec<f64>> {
        let mut xs = vec![self.x_init.clone()];
        for k in 0..self.segments {
            let v = self.local(z, &xs, k);
            xs.push(self.step(&v));
        }
        xs
    }

    fn ensure_values(&mut self, z: &[f64]) {
        if self.values_at.as_deref() != Some(z) {
            self.xs = self.simulate(z);
            self.values_at = Some(z.to_vec());
        }
    }

    /// Gradient of f: [f64] → f64 at v by forward-mode AD, one dual pass per input.
    fn dual_gradient(v: &[f64], f: impl Fn(&[Dual64]) -> Dual64) -> Vec<f64> {
        (0..v.len())
            .map(|d| {
                let vd: Vec<Dual64> = (0..v.len())
                    .map(|i| Dual64::new(v[i], if i == d { 1.0 } else { 0.0 }))
                    .collect();
                f(&vd).eps
            })
            .collect()
    }

    /// The forward sensitivities S_k = ∂x_k/∂z and the step Jacobians.
    fn ensure_sensitivities(&mut self, z: &[f64]) {
        // The states first: a trial point's evaluation may have replaced them since.
        self.ensure_values(z);
        if self.sens_at.as_deref() == Some(z) {
            return;
        }
        let (nx, nu, n, nl) = (self.nx, self.nu, self.n(), self.nl());
        let mut sens = vec![vec![0.0; nx * n]];
        let mut step_jac = Vec::with_capacity(self.segments);
        for k in 0..self.segments {
            let v = self.local(z, &self.xs, k);
            // G_k (nx × nl, row-major), one dual pass per local input.
            let mut g = vec![0.0; nx * nl];
            for d in 0..nl {
                let vd: Vec<Dual64> = (0..nl)
                    .map(|i| Dual64::new(v[i], if i == d { 1.0 } else { 0.0 }))
                    .collect();
                let out = self.step(&vd);
                for i in 0..nx {
                    g[i * nl + d] = out[i].eps;
                }
            }
            let s = &sens[k];
            let mut next = vec![0.0; nx * n];
            // Columns that S_k can have nonzero: u_0 … u_{k−1} and T.
            let active = k * nu;
            for i in 0..nx {
                let row = &mut next[i * n..(i + 1) * n];
                for a in 0..nx {
                    let gia = g[i * nl + a];
                    if gia != 0.0 {
                        let sa = &s[a * n..(a + 1) * n];
                        for j in 0..active {
                            row[j] += gia * sa[j];
                        }
                        if self.free_time() {
                            row[n - 1] += gia * sa[n - 1];
                        }
                    }
                }
                for b in 0..nu {
                    row[k * nu + b] += g[i * nl + nx + b];
                }
                if self.free_time() {
                    row[n - 1] += g[i * nl + nx + nu];
                }
            }
            sens.push(next);
            step_jac.push(g);
        }
        self.sens = sens;
        self.step_jac = step_jac;
        self.sens_at = Some(z.to_vec());
    }

    /// The variables that node k's state depends on: u_0 … u_{k−1} (and T).
    fn state_columns(&self, k: usize) -> Vec<usize> {
        let mut c: Vec<usize> = (0..k.min(self.segments) * self.nu).collect();
        if self.free_time() {
            c.push(self.n() - 1);
        }
        c
    }

    /// The variables that step k's local inputs (x_k, u_k, T) depend on, ascending.
    fn local_columns(&self, k: usize) -> Vec<usize> {
        let mut c: Vec<usize> = (0..(k + 1).min(self.segments) * self.nu).collect();
        if self.free_time() {
            c.push(self.n() - 1);
        }
        c
    }

    /// J_k = ∂(x_k, u_k, T)/∂z restricted to `local_columns(k)` (nl × a, row-major).
    fn local_jacobian(&self, k: usize, cols: &[usize]) -> Vec<f64> {
        let (nx, nu, n, nl) = (self.nx, self.nu, self.n(), self.nl());
        let a = cols.len();
        let mut j = vec![0.0; nl * a];
        for (c, &col) in cols.iter().enumerate() {
            for i in 0..nx {
                j[i * a + c] = self.sens[k][i * n + col];
            }
            if k < self.segments && col >= k * nu && col < (k + 1) * nu {
                j[(nx + col - k * nu) * a + c] = 1.0;
            }
            if self.free_time() && col == n - 1 {
                j[(nl - 1) * a + c] = 1.0;
            }
        }
        j
    }

    /// The trajectories at the nodes of a solution: (t, x per node, u per node); the controls
    /// act piecewise constant on the segments, the last node's is the one of its cost (the
    /// control box's point nearest 0).
    pub fn unpack(&self, z: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let n = self.segments;
        let t_f = self.final_time_of(z);
        let t = (0..=n).map(|k| t_f * k as f64 / n as f64).collect();
        let x = self.simulate(z);
        let u = (0..=n).map(|k| self.control(z, k)).collect();
        (t, x, u)
    }
}

impl<P: Ocp> Nlp for SingleShooting<P> {
    fn num_variables(&self) -> usize {
        self.n()
    }

    fn num_constraints(&self) -> usize {
        self.x_final.as_ref().map_or(0, Vec::len) + self.bound_rows.len()
    }

    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        let nu = self.nu;
        for k in 0..self.segments {
            x_l[k * nu..(k + 1) * nu].copy_from_slice(&self.u_bounds.0);
            x_u[k * nu..(k + 1) * nu].copy_from_slice(&self.u_bounds.1);
        }
        if let FinalTime::Free { min, max, .. } = self.final_time {
            (x_l[self.n() - 1], x_u[self.n() - 1]) = (min, max);
        }
        let mut r = 0;
        if let Some(f) = &self.x_final {
            g_l[..f.len()].copy_from_slice(f);
            g_u[..f.len()].copy_from_slice(f);
            r = f.len();
        }
        for (q, &(_, _, lo, hi)) in self.bound_rows.iter().enumerate() {
            (g_l[r + q], g_u[r + q]) = (lo, hi);
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        let nu = self.nu;
        for k in 0..self.segments {
            for b in 0..nu {
                let u = self.guess.as_ref().map_or(0.0, |g| g[k * nu + b]);
                x[k * nu + b] = u.clamp(self.u_bounds.0[b], self.u_bounds.1[b]);
            }
        }
        if let FinalTime::Free { guess, min, max } = self.final_time {
            let t = self.guess.as_ref().map_or(guess, |g| g[self.n() - 1]);
            x[self.n() - 1] = t.clamp(min, max);
        }
    }

    fn objective(&mut self, z: &[f64]) -> Result<f64, EvalError> {
        self.ensure_values(z);
        Ok((0..=self.segments)
            .map(|k| self.stage_cost(k, &self.local(z, &self.xs, k)))
            .sum())
    }

    fn gradient(&mut self, z: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_sensitivities(z);
        grad.iter_mut().for_each(|g| *g = 0.0);
        for k in 0..=self.segments {
            let v = self.local(z, &self.xs, k);
            let dl = Self::dual_gradient(&v, |vd| self.stage_cost(k, vd));
            let cols = self.local_columns(k);
            let j = self.local_jacobian(k, &cols);
            let a = cols.len();
            for (r, d) in dl.iter().enumerate() {
                if *d != 0.0 {
                    for c in 0..a {
                        grad[cols[c]] += d * j[r * a + c];
                    }
                }
            }
        }
        Ok(())
    }

    fn constraints(&mut self, z: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(z);
        let mut r = 0;
        if self.x_final.is_some() {
            g[..self.nx].copy_from_slice(&self.xs[self.segments]);
            r = self.nx;
        }
        for (q, &(k, i, _, _)) in self.bound_rows.iter().enumerate() {
            g[r + q] = self.xs[k][i];
        }
        Ok(())
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = Vec::new();
        let mut r = 0;
        if self.x_final.is_some() {
            for i in 0..self.nx {
                s.extend(
                    self.state_columns(self.segments)
                        .into_iter()
                        .map(|c| (i, c)),
                );
            }
            r = self.nx;
        }
        for (q, &(k, _, _, _)) in self.bound_rows.iter().enumerate() {
            s.extend(self.state_columns(k).into_iter().map(|c| (r + q, c)));
        }
        s
    }

    fn jacobian_values(&mut self, z: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_sensitivities(z);
        let n = self.n();
        let mut e = 0;
        let mut put = |sens: &[f64], i: usize, cols: &[usize]| {
            for &c in cols {
                values[e] = sens[i * n + c];
                e += 1;
            }
        };
        if self.x_final.is_some() {
            let cols = self.state_columns(self.segments);
            for i in 0..self.nx {
                put(&self.sens[self.segments], i, &cols);
            }
        }
        for &(k, i, _, _) in &self.bound_rows {
            put(&self.sens[k], i, &self.state_columns(k));
        }
        Ok(())
    }

    fn has_hessian(&self) -> bool {
        self.exact_hessian
    }

    /// The dense lower triangle, row by row.
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        if !self.exact_hessian {
            return Vec::new();
        }
        let n = self.n();
        (0..n).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
    }

    fn hessian_values(
        &mut self,
        z: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        if !self.exact_hessian {
            return Err(EvalError(
                "this single-shooting problem was built without its Hessian".into(),
            ));
        }
        self.ensure_sensitivities(z);
        let (nx, nl, big_n) = (self.nx, self.nl(), self.segments);
        values.iter_mut().for_each(|v| *v = 0.0);
        // λ_k: the multipliers of the (linear) state rows, per node.
        let mut lam_x = vec![vec![0.0; nx]; big_n + 1];
        let mut r = 0;
        if self.x_final.is_some() {
            lam_x[big_n].copy_from_slice(&lambda[..nx]);
            r = nx;
        }
        for (q, &(k, i, _, _)) in self.bound_rows.iter().enumerate() {
            lam_x[k][i] += lambda[r + q];
        }
        let add_local = |values: &mut [f64], k: usize, q: &[f64]| {
            // values += J_kᵀ Q J_k over the local columns.
            let cols = self.local_columns(k);
            let a = cols.len();
            let j = self.local_jacobian(k, &cols);
            let mut qj = vec![0.0; nl * a];
            for p in 0..nl {
                for s in 0..nl {
                    let qps = q[p * nl + s];
                    if qps != 0.0 {
                        for c in 0..a {
                            qj[p * a + c] += qps * j[s * a + c];
                        }
                    }
                }
            }
            for c1 in 0..a {
                for c2 in 0..=c1 {
                    let mut h = 0.0;
                    for p in 0..nl {
                        h += j[p * a + c1] * qj[p * a + c2];
                    }
                    let (gr, gc) = (cols[c1], cols[c2]);
                    values[gr * (gr + 1) / 2 + gc] += h;
                }
            }
        };
        // Node N: its cost only (its control is no variable: J_N has no u rows).
        let v_n = self.local(z, &self.xs, big_n);
        let q_n = local_hessian(&v_n, |vd| self.stage_cost(big_n, vd) * obj_factor);
        add_local(values, big_n, &q_n);
        let dl_n = Self::dual_gradient(&v_n, |vd| self.stage_cost(big_n, vd));
        let mut p: Vec<f64> = (0..nx)
            .map(|i| obj_factor * dl_n[i] + lam_x[big_n][i])
            .collect();
        for k in (0..big_n).rev() {
            let v = self.local(z, &self.xs, k);
            let q = local_hessian(&v, |vd| {
                let out = self.step(vd);
                let mut psi = self.stage_cost(k, vd) * obj_factor;
                for i in 0..nx {
                    psi += out[i] * p[i];
                }
                psi
            });
            add_local(values, k, &q);
            if k > 0 {
                let dl = Self::dual_gradient(&v, |vd| self.stage_cost(k, vd));
                let g = &self.step_jac[k];
                p = (0..nx)
                    .map(|a| {
                        obj_factor * dl[a]
                            + lam_x[k][a]
                            + (0..nx).map(|i| g[i * nl + a] * p[i]).sum::<f64>()
                    })
                    .collect();
            }
        }
        Ok(())
    }
}

/// The Hessian (row-major, full) of f: [f64] → f64 at v by hyper-dual numbers, one pass per
/// pair of inputs.
fn local_hessian(v: &[f64], f: impl Fn(&[HyperDual64]) -> HyperDual64) -> Vec<f64> {
    let nl = v.len();
    let mut h = vec![0.0; nl * nl];
    for a in 0..nl {
        for b in 0..=a {
            let vd: Vec<HyperDual64> = (0..nl)
                .map(|i| {
                    HyperDual64::new(
                        v[i],
                        if i == a { 1.0 } else { 0.0 },
                        if i == b { 1.0 } else { 0.0 },
                        0.0,
                    )
                })
                .collect();
            let e = f(&vd).eps1eps2;
            h[a * nl + b] = e;
            h[b * nl + a] = e;
        }
    }
    h
}
