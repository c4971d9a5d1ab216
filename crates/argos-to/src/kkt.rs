//! The primal-dual KKT system of the interior point, as one sparse symmetric quasi-definite
//! matrix
//!
//! ```text
//! [ W + Σ + δ_w I    Jᵀ    ]
//! [ J              −δ_c I  ]
//! ```
//!
//! over z = (x, s) (variables, slacks of the inequality rows) and the constraint multipliers,
//! factored by LDLᵀ with an AMD fill-reducing ordering (Clarabel's QDLDL): the pattern and
//! the ordering are computed once per problem, every iteration refactors the values. The
//! factorisation has no pivoting: static shifts of 1e-9 on both blocks (removed from the step
//! by iterative refinement) keep a positive semi-definite W + Σ from producing zero pivots,
//! and the inertia (the signs of D) tells whether W + Σ + δ_w I is positive definite on the
//! null space of J.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

/// Static regularisation of the primal block in the factorisation \[-\].
const STATIC_PRIMAL: f64 = 1e-9;

/// The KKT matrix pattern, its values and its factorisation.
pub struct Kkt {
    /// Size of the primal block N = n + slacks.
    pub n_z: usize,
    /// Number of constraints.
    pub m: usize,
    /// For every input triplet, its position in the CSC values.
    map: Vec<usize>,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    /// Current values (without δ_w, δ_c, Σ: added at factorisation).
    pub values: Vec<f64>,
    /// Positions of the diagonal entries of the primal block and of the constraint block.
    diag_z: Vec<usize>,
    diag_c: Vec<usize>,
    factor: Option<QDLDLFactorisation<f64>>,
    all: Vec<usize>,
}

/// Triplet layout of the KKT values: Hessian entries first, then the Jacobian entries, then
/// the slack entries (value −1).
pub struct Layout {
    /// Number of Hessian entries (the first input values).
    pub hess: usize,
    /// Number of Jacobian entries (the next ones; the slack entries follow).
    pub jac: usize,
}

impl Kkt {
    /// The pattern for a Hessian (lower triangle of the x block, (row, col) with row ≥ col),
    /// a Jacobian of g (row, col) and the inequality rows with their slack index.
    pub fn new(
        n: usize,
        n_slack: usize,
        m: usize,
        hess: &[(usize, usize)],
        jac: &[(usize, usize)],
        slack_rows: &[(usize, usize)],
    ) -> (Kkt, Layout) {
        let n_z = n + n_slack;
        let dim = n_z + m;
        // Upper-triangle (row ≤ col) triplets.
        let mut trip: Vec<(usize, usize)> = Vec::new();
        trip.extend(hess.iter().map(|&(r, c)| (c, r)));
        trip.extend(jac.iter().map(|&(r, c)| (c, n_z + r)));
        trip.extend(slack_rows.iter().map(|&(row, k)| (n + k, n_z + row)));
        let n_input = trip.len();
        trip.extend((0..dim).map(|i| (i, i)));
        // Sort by (col, row), merge duplicates.
        let mut order: Vec<usize> = (0..trip.len()).collect();
        order.sort_by_key(|&k| (trip[k].1, trip[k].0));
        let mut map = vec![0; trip.len()];
        let (mut colptr, mut rowval) = (vec![0usize; dim + 1], Vec::new());
        let mut last: Option<(usize, usize)> = None;
        for &k in &order {
            if last != Some(trip[k]) {
                rowval.push(trip[k].0);
                colptr[trip[k].1 + 1] += 1;
                last = Some(trip[k]);
            }
            map[k] = rowval.len() - 1;
        }
        for c in 0..dim {
            colptr[c + 1] += colptr[c];
        }
        let diag_z = (0..n_z).map(|i| map[n_input + i]).collect();
        let diag_c = (0..m).map(|i| map[n_input + n_z + i]).collect();
        let nnz = rowval.len();
        (
            Kkt {
                n_z,
                m,
                map: map[..n_input].to_vec(),
                colptr,
                rowval,
                values: vec![0.0; nnz],
                diag_z,
                diag_c,
                factor: None,
                all: (0..nnz).collect(),
            },
            Layout {
                hess: hess.len(),
                jac: jac.len(),
            },
        )
    }

    /// Sets the values of the input triplets (Hessian, Jacobian, slacks in the order of
    /// [`Kkt::new`]); the diagonals are set by [`Kkt::factor`].
    pub fn set(&mut self, input: &[f64]) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (k, v) in input.iter().enumerate() {
            self.values[self.map[k]] += v;
        }
    }

    fn with_diagonals(&self, sigma: &[f64], delta_w: f64, delta_c: f64) -> Vec<f64> {
        let mut v = self.values.clone();
        for i in 0..self.n_z {
            v[self.diag_z[i]] += sigma[i] + delta_w;
        }
        for i in 0..self.m {
            v[self.diag_c[i]] -= delta_c;
        }
        v
    }

    /// Factors with Σ, δ_w, δ_c on the diagonals; returns the number of positive pivots, or
    /// None if a pivot was zero (singular).
    pub fn factor(&mut self, sigma: &[f64], delta_w: f64, delta_c: f64) -> Option<usize> {
        // A static δ = 1e-9 on the primal block as well: without pivoting, a positive
        // semi-definite W + Σ with a zero on its diagonal (a free variable the objective is
        // linear in) would give a zero pivot and a needless inertia correction. Iterative
        // refinement in `solve` removes both static shifts from the step.
        let v = self.with_diagonals(sigma, delta_w + STATIC_PRIMAL, delta_c);
        let dim = self.n_z + self.m;
        match self.factor.as_mut() {
            Some(f) => {
                f.update_values(&self.all, &v);
                f.refactor().ok()?;
            }
            None => {
                let a = CscMatrix::new(dim, dim, self.colptr.clone(), self.rowval.clone(), v);
                let settings = QDLDLSettings {
                    regularize_enable: false,
                    ..Default::default()
                };
                self.factor = Some(QDLDLFactorisation::new(&a, Some(settings)).ok()?);
            }
        }
        let f = self.factor.as_ref().expect("factored");
        if f.D.iter().any(|d| !d.is_finite() || *d == 0.0) {
            return None;
        }
        Some(f.positive_inertia())
    }

    /// y = K x for the symmetric matrix with the given diagonals (upper triangle stored).
    fn multiply(&self, vals: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.n_z + self.m {
            for k in self.colptr[c]..self.colptr[c + 1] {
                let r = self.rowval[k];
                y[r] += vals[k] * x[c];
                if r != c {
                    y[c] += vals[k] * x[r];
                }
            }
        }
    }

    /// Solves K d = rhs in place with the last factorisation, refined iteratively against the
    /// matrix with δ_c = 0 (the regularisation of the constraint block is not part of the
    /// Newton step).
    pub fn solve(&mut self, sigma: &[f64], delta_w: f64, rhs: &mut [f64]) {
        let target = rhs.to_vec();
        let f = self.factor.as_mut().expect("factor before solve");
        f.solve(rhs);
        let exact = self.with_diagonals(sigma, delta_w, 0.0);
        let mut r = vec![0.0; rhs.len()];
        for _ in 0..3 {
            let mut kx = vec![0.0; rhs.len()];
            self.multiply(&exact, rhs, &mut kx);
            let mut norm = 0.0f64;
            for i in 0..rhs.len() {
                r[i] = target[i] - kx[i];
                norm = norm.max(r[i].abs());
            }
            let scale = target.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            if norm <= 1e-14 * scale {
                break;
            }
            let f = self.factor.as_mut().expect("factored");
            f.solve(&mut r);
            for i in 0..rhs.len() {
                rhs[i] += r[i];
            }
        }
    }
}
