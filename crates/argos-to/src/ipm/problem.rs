//! The problem in the interior point's form: every inequality row g_L ≤ g(x) ≤ g_U gets a slack
//! s with g(x) − s = 0 and g_L ≤ s ≤ g_U, so the variables are z = (x, s), the constraints
//! c(z) = 0 and every bound is a bound on z; IPOPT's bound relaxation; fixed variables
//! (x_L = x_U) carry no barrier and never move. The callbacks at a point, the residual c(z)
//! and the barrier function φ_μ.

use std::time::Instant;

use crate::nlp::{Checked, EvalError, INF, Nlp};
use crate::vector::{finite, norm1};

/// Everything the callbacks give at one point.
#[derive(Clone)]
pub(super) struct Point {
    pub f: f64,
    pub grad: Vec<f64>,
    pub g: Vec<f64>,
}

pub(super) struct Problem<'a> {
    pub nlp: &'a mut dyn Nlp,
    pub n: usize,
    pub m: usize,
    /// Inequality rows: (row, slack index).
    pub ineq: Vec<(usize, usize)>,
    /// Bounds of z = (x, s), relaxed; ±INF for the fixed variables.
    pub l: Vec<f64>,
    pub u: Vec<f64>,
    /// Right-hand side of the equality rows (g_L), 0 for inequality rows.
    pub b: Vec<f64>,
    pub slack_of_row: Vec<Option<usize>>,
    /// Values of the fixed variables (x_L = x_U): they carry no barrier and never move.
    pub fixed_value: Vec<Option<f64>>,
    pub fixed: Vec<bool>,
    /// Which entries of z have a finite lower / upper bound.
    pub has_l: Vec<bool>,
    pub has_u: Vec<bool>,
    /// Number of finite bounds.
    pub n_bounds: usize,
    pub callback_time: f64,
}

impl<'a> Problem<'a> {
    /// The slack formulation of the checked problem `c`, its bounds relaxed by IPOPT's
    /// `bound_relax_factor` `relax`.
    pub fn new(nlp: &'a mut dyn Nlp, c: &Checked, relax: f64) -> Self {
        let (n, m) = (c.n, c.m);
        let (ineq, slack_of_row) = c.slack_rows();
        let nz = n + ineq.len();
        let mut l = c.x_l.clone();
        let mut u = c.x_u.clone();
        for &(row, _) in &ineq {
            l.push(c.g_l[row]);
            u.push(c.g_u[row]);
        }
        let fixed: Vec<bool> = (0..nz).map(|i| l[i] == u[i]).collect();
        // IPOPT's bound relaxation: every finite bound of a variable that is not fixed, and of
        // an inequality row, moves outwards by bound_relax_factor × max(1, |bound|), at most
        // 1e-4 (IPOPT's constr_viol_tol).
        for i in 0..nz {
            if fixed[i] || relax == 0.0 {
                continue;
            }
            if l[i] > -INF {
                l[i] -= (relax * l[i].abs().max(1.0)).min(1e-4);
            }
            if u[i] < INF {
                u[i] += (relax * u[i].abs().max(1.0)).min(1e-4);
            }
        }
        let fixed_value = (0..nz).map(|i| fixed[i].then_some(l[i])).collect();
        let l: Vec<f64> = l
            .iter()
            .zip(&fixed)
            .map(|(v, f)| if *f { -INF } else { *v })
            .collect();
        let u: Vec<f64> = u
            .iter()
            .zip(&fixed)
            .map(|(v, f)| if *f { INF } else { *v })
            .collect();
        let has_l: Vec<bool> = l.iter().map(|v| *v > -INF).collect();
        let has_u: Vec<bool> = u.iter().map(|v| *v < INF).collect();
        let n_bounds = has_l.iter().chain(&has_u).filter(|h| **h).count();
        Problem {
            nlp,
            n,
            m,
            ineq,
            l,
            u,
            b: c.g_l.clone(),
            slack_of_row,
            fixed_value,
            fixed,
            has_l,
            has_u,
            n_bounds,
            callback_time: 0.0,
        }
    }

    /// Number of entries of z = (x, s).
    pub fn nz(&self) -> usize {
        self.l.len()
    }

    /// The callbacks at z (f, ∇f, g), timed; an error for a failed callback or a non-finite
    /// value.
    pub fn eval(&mut self, z: &[f64]) -> Result<Point, String> {
        let t = Instant::now();
        let x = &z[..self.n];
        let f = self.nlp.objective(x).map_err(|e: EvalError| e.0)?;
        let mut grad = vec![0.0; self.n];
        self.nlp.gradient(x, &mut grad).map_err(|e| e.0)?;
        let mut g = vec![0.0; self.m];
        self.nlp.constraints(x, &mut g).map_err(|e| e.0)?;
        self.callback_time += t.elapsed().as_secs_f64();
        if !f.is_finite() || !finite(&grad) || !finite(&g) {
            return Err("non-finite objective, gradient or constraint value".into());
        }
        Ok(Point { f, grad, g })
    }

    /// The Jacobian's values at x into `out`: all of them (`full`, once per solve) or those
    /// that vary ([`Nlp::jacobian_values_varying`](crate::nlp::Nlp::jacobian_values_varying)), timed; an error for a failed callback or
    /// a non-finite value.
    pub fn jacobian(&mut self, x: &[f64], out: &mut [f64], full: bool) -> Result<(), String> {
        let t = Instant::now();
        if full {
            self.nlp.jacobian_values(x, out).map_err(|e| e.0)?;
        } else {
            self.nlp.jacobian_values_varying(x, out).map_err(|e| e.0)?;
        }
        self.callback_time += t.elapsed().as_secs_f64();
        if finite(out) {
            Ok(())
        } else {
            Err("non-finite Jacobian value".into())
        }
    }

    /// c(z): g − g_L on equality rows, g − s on inequality rows.
    pub fn residual(&self, p: &Point, z: &[f64]) -> Vec<f64> {
        (0..self.m)
            .map(|i| match self.slack_of_row[i] {
                Some(k) => p.g[i] - z[self.n + k],
                None => p.g[i] - self.b[i],
            })
            .collect()
    }

    /// The barrier function φ_μ(z) = f − μ Σ ln(gaps to the finite bounds).
    pub fn barrier(&self, p: &Point, z: &[f64], mu: f64) -> f64 {
        let mut phi = p.f;
        for i in 0..z.len() {
            if self.l[i] > -INF {
                phi -= mu * (z[i] - self.l[i]).ln();
            }
            if self.u[i] < INF {
                phi -= mu * (self.u[i] - z[i]).ln();
            }
        }
        phi
    }

    /// A trial point of the line search: its evaluation, θ = ‖c‖₁ and φ_μ; None where a
    /// callback fails or φ_μ is not finite (the step is then cut).
    pub fn trial(&mut self, z: &[f64], mu: f64) -> Option<(Point, f64, f64)> {
        let pt = self.eval(z).ok()?;
        let th = norm1(&self.residual(&pt, z));
        let ph = self.barrier(&pt, z, mu);
        ph.is_finite().then_some((pt, th, ph))
    }

    /// The primal-dual error of the barrier problem at (z, ∇L, c, v_L, v_U) for the barrier
    /// parameter `mu`: mean |∇L| over the free variables + mean |c| + mean complementarity
    /// error (the soft restoration phase's measure).
    pub fn primal_dual_error(
        &self,
        z: &[f64],
        grad_l: &[f64],
        c: &[f64],
        vl: &[f64],
        vu: &[f64],
        mu: f64,
    ) -> f64 {
        let nz = self.nz();
        let dual: f64 = (0..nz)
            .filter(|&i| !self.fixed[i])
            .map(|i| grad_l[i].abs())
            .sum();
        let mut compl_sum = 0.0;
        for i in 0..nz {
            if self.has_l[i] {
                compl_sum += ((z[i] - self.l[i]) * vl[i] - mu).abs();
            }
            if self.has_u[i] {
                compl_sum += ((self.u[i] - z[i]) * vu[i] - mu).abs();
            }
        }
        let n_free = (0..nz).filter(|&i| !self.fixed[i]).count().max(1);
        dual / n_free as f64
            + norm1(c) / self.m.max(1) as f64
            + compl_sum / self.n_bounds.max(1) as f64
    }
}

/// Pushes `v` into the interior of [l, u] (each bound taken where its flag says it is finite)
/// by `push` (IPOPT's bound_push and bound_frac, 1e-2 at a cold start): at least
/// push · max(1, |bound|) from each bound, and at most a fraction push of the interval.
pub(crate) fn push_inside(v: f64, l: f64, u: f64, has_l: bool, has_u: bool, push: f64) -> f64 {
    let (k1, k2) = (push, push);
    let mut v = v;
    if has_l && has_u && l == u {
        return l;
    }
    if has_l {
        let p = if has_u {
            (k1 * l.abs().max(1.0)).min(k2 * (u - l))
        } else {
            k1 * l.abs().max(1.0)
        };
        v = v.max(l + p);
    }
    if has_u {
        let p = if has_l {
            (k1 * u.abs().max(1.0)).min(k2 * (u - l))
        } else {
            k1 * u.abs().max(1.0)
        };
        v = v.min(u - p);
    }
    v
}
