//! The limited-memory BFGS approximation of the Hessian of the Lagrangian in compact form
//! (see the module documentation of [`crate::ipm`]) and the Sherman–Morrison–Woodbury
//! correction that solves with it.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector};

use crate::vector::finite;

/// The limited-memory BFGS approximation of the Hessian of the Lagrangian in compact form (see
/// the module documentation): B = ξ I − V M⁻¹ Vᵀ.
pub(super) struct Lbfgs {
    memory: usize,
    s: VecDeque<Vec<f64>>,
    y: VecDeque<Vec<f64>>,
    /// The scaling ξ of the initial matrix ξ I.
    pub(super) xi: f64,
    /// V = [ξ S, Y] (n × 2k).
    pub(super) v: DMatrix<f64>,
    /// M = [ξ SᵀS, L; Lᵀ, −D] (2k × 2k).
    pub(super) m: DMatrix<f64>,
    /// M⁻¹.
    m_inv: DMatrix<f64>,
    /// Positive eigenvalues of M (k for well-posed pairs).
    pub(super) m_positive: usize,
}

impl Lbfgs {
    pub(super) fn new(memory: usize) -> Self {
        Lbfgs {
            memory,
            s: VecDeque::new(),
            y: VecDeque::new(),
            // IPOPT's limited_memory_init_val.
            xi: 1.0,
            v: DMatrix::zeros(0, 0),
            m: DMatrix::zeros(0, 0),
            m_inv: DMatrix::zeros(0, 0),
            m_positive: 0,
        }
    }

    /// Number of stored pairs.
    pub(super) fn pairs(&self) -> usize {
        self.s.len()
    }

    /// Forgets the pairs (ξ stays).
    pub(super) fn reset(&mut self) {
        self.s.clear();
        self.y.clear();
        self.v = DMatrix::zeros(0, 0);
        self.m = DMatrix::zeros(0, 0);
        self.m_inv = DMatrix::zeros(0, 0);
        self.m_positive = 0;
    }

    /// B x.
    fn times(&self, x: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = x.iter().map(|v| self.xi * v).collect();
        if self.pairs() > 0 {
            let vt_x = self.v.tr_mul(&DVector::from_column_slice(x));
            let w = &self.v * (&self.m_inv * vt_x);
            for i in 0..out.len() {
                out[i] -= w[i];
            }
        }
        out
    }

    /// Adds the pair (s, y), damped (Powell) so that sᵀy ≥ 0.2 sᵀBs, or skips it if the step
    /// is negligible.
    pub(super) fn update(&mut self, s: &[f64], y: &[f64]) {
        let ss: f64 = s.iter().map(|v| v * v).sum();
        let s_norm = s.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if ss.is_nan() || ss <= 0.0 || s_norm < 1e-14 {
            return;
        }
        let bs = self.times(s);
        let sbs: f64 = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
        let sy: f64 = s.iter().zip(y).map(|(a, b)| a * b).sum();
        let y: Vec<f64> = if sy < 0.2 * sbs {
            let theta = 0.8 * sbs / (sbs - sy);
            (0..y.len())
                .map(|i| theta * y[i] + (1.0 - theta) * bs[i])
                .collect()
        } else {
            y.to_vec()
        };
        let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
        if sy.is_nan() || sy <= 1e-16 * ss || !finite(&y) {
            return;
        }
        self.s.push_back(s.to_vec());
        self.y.push_back(y);
        if self.s.len() > self.memory {
            self.s.pop_front();
            self.y.pop_front();
        }
        self.xi = (sy / ss).clamp(1e-8, 1e8);
        if !self.rebuild() {
            // Numerically dependent pairs: keep only the newest.
            let (s, y) = (self.s.pop_back(), self.y.pop_back());
            self.reset();
            if let (Some(s), Some(y)) = (s, y) {
                self.s.push_back(s);
                self.y.push_back(y);
                if !self.rebuild() {
                    self.reset();
                }
            }
        }
    }

    /// Recomputes V, M and M⁻¹; false if M is numerically singular.
    fn rebuild(&mut self) -> bool {
        let (k, n) = (self.pairs(), self.s[0].len());
        let mut v = DMatrix::zeros(n, 2 * k);
        for j in 0..k {
            for i in 0..n {
                v[(i, j)] = self.xi * self.s[j][i];
                v[(i, k + j)] = self.y[j][i];
            }
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut m = DMatrix::zeros(2 * k, 2 * k);
        for i in 0..k {
            for j in 0..k {
                m[(i, j)] = self.xi * dot(&self.s[i], &self.s[j]);
            }
            for j in 0..i {
                // L = strictly lower part of SᵀY.
                let l = dot(&self.s[i], &self.y[j]);
                m[(i, k + j)] = l;
                m[(k + j, i)] = l;
            }
            m[(k + i, k + i)] = -dot(&self.s[i], &self.y[i]);
        }
        let eig = m.clone().symmetric_eigen();
        let scale = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !(scale.is_finite() && scale > 0.0)
            || eig.eigenvalues.iter().any(|l| l.abs() <= 1e-13 * scale)
        {
            return false;
        }
        let Some(m_inv) = m.clone().try_inverse() else {
            return false;
        };
        self.m_positive = eig.eigenvalues.iter().filter(|l| **l > 0.0).count();
        self.v = v;
        self.m = m;
        self.m_inv = m_inv;
        true
    }
}

/// The Sherman–Morrison–Woodbury correction of the factored K₀ for the low-rank part of an
/// L-BFGS Hessian.
pub(super) struct LowRank {
    /// Z = K₀⁻¹ U, U = [V; 0] ((n_z + m) × 2k).
    pub(super) z: DMatrix<f64>,
    /// (Vᵀ Zₓ − M)⁻¹.
    pub(super) cap_inv: DMatrix<f64>,
}
