//! The primal-dual KKT system of the interior point, as one sparse symmetric quasi-definite
//! matrix
//!
//! ```text
//! [ W + Σ + δ_w I    Jᵀ    ]
//! [ J              −δ_c I  ]
//! ```
//!
//! over z = (x, s) (variables, slacks of the inequality rows) and the constraint multipliers,
//! factored by LDLᵀ with an AMD fill-reducing ordering ([`crate::ldl`]: QDLDL's algorithm with
//! its symbolic work done once): the pattern, the ordering and the elimination tree are
//! computed once per problem, every iteration refactors the values. The
//! factorisation has no pivoting: static shifts of 1e-9 on both blocks (removed from the step
//! by iterative refinement) keep a positive semi-definite W + Σ from producing zero pivots,
//! and the inertia (the signs of D) tells whether W + Σ + δ_w I is positive definite on the
//! null space of J. Where some variables have no Hessian diagonal, each is paired with one of
//! its constraint rows and the matrix is factored by [`crate::supernodal`], which takes a pair
//! as a 2 × 2 pivot where its diagonal is small ([`Kkt::new`], [`Kkt::factor`]).

use crate::ldl::Ldl;
use crate::supernodal::Supernodal;

/// The factorisation of [`Kkt`]: QDLDL's up-looking one, or the supernodal one where some
/// variables are paired with a constraint row for 2 × 2 pivots.
enum Factor {
    UpLooking(Box<Ldl>),
    Supernodal(Box<Supernodal>),
}

impl Factor {
    fn factor(&mut self, values: &[f64]) -> Option<usize> {
        match self {
            Factor::UpLooking(f) => f.factor(values).ok(),
            Factor::Supernodal(f) => f.factor(values).ok(),
        }
    }

    fn solve(&mut self, b: &mut [f64]) {
        match self {
            Factor::UpLooking(f) => f.solve(b),
            Factor::Supernodal(f) => f.solve(b),
        }
    }
}

/// Static regularisations of the primal block tried in turn until no pivot is zero \[-\].
const STATIC_PRIMAL: [f64; 3] = [0.0, 1e-12, 1e-9];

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
    factor: Option<Factor>,
    /// Variables paired with a constraint row (KKT indices), eliminated together as possible
    /// 2 × 2 pivots.
    pairs: Vec<(usize, usize)>,
    /// Work space of [`Kkt::factor`] and [`Kkt::solve`], kept so that refactorisations and
    /// solves allocate nothing after the first call.
    work: Work,
    /// Symbolic (AMD ordering + elimination tree) and numeric factorisations so far.
    counts: (usize, usize),
    /// Index into [`STATIC_PRIMAL`] of the last successful factorisation.
    static_level: usize,
}

/// Scratch vectors of the factorisation and of the iterative refinement.
#[derive(Default)]
struct Work {
    /// Values with the diagonals of the factored matrix.
    factored: Vec<f64>,
    target: Vec<f64>,
    residual: Vec<f64>,
    product: Vec<f64>,
}

/// Triplet layout of the KKT values: Hessian entries first, then the Jacobian entries, then
/// the slack entries (value −1).
pub struct Layout {
    /// Number of Hessian entries (the first input values).
    pub hess: usize,
    /// Number of Jacobian entries (the next ones; the slack entries follow).
    pub jac: usize,
}

/// `items` stably sorted by `key` (< `keys`).
fn counting_sort(items: Vec<usize>, keys: usize, key: impl Fn(usize) -> usize) -> Vec<usize> {
    let mut start = vec![0usize; keys + 1];
    for &k in &items {
        start[key(k) + 1] += 1;
    }
    for i in 0..keys {
        start[i + 1] += start[i];
    }
    let mut out = vec![0usize; items.len()];
    for &k in &items {
        let slot = &mut start[key(k)];
        out[*slot] = k;
        *slot += 1;
    }
    out
}

impl Kkt {
    /// The pattern for a Hessian (lower triangle of the x block, (row, col) with row ≥ col),
    /// a Jacobian of g (row, col) and the inequality rows with their slack index.
    ///
    /// `unpivoted` lists variables whose diagonal of W + Σ may be zero or tiny (no Hessian
    /// diagonal: Σ alone, zero without bounds, tiny far from them): a factorisation without pivoting meets zero or tiny pivots on them
    /// when they are eliminated before their constraint rows, and the fill of a tiny pivot can
    /// flip the signs of others. Each is paired with the constraint row of fewest entries among
    /// its rows (not already taken), and the pair is eliminated together, as a 2 × 2 pivot where
    /// the diagonal is small ([`crate::supernodal`]); without such variables the factorisation
    /// is QDLDL's ([`crate::ldl`]).
    pub fn new(
        n: usize,
        n_slack: usize,
        m: usize,
        hess: &[(usize, usize)],
        jac: &[(usize, usize)],
        slack_rows: &[(usize, usize)],
        unpivoted: &[usize],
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
        // Sort by (col, row) (two stable counting sorts: by row, then by column), merge
        // duplicates.
        let by_row = counting_sort((0..trip.len()).collect(), dim, |k| trip[k].0);
        let order = counting_sort(by_row, dim, |k| trip[k].1);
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
        let mut row_len = vec![0usize; m];
        for &(r, _) in jac {
            row_len[r] += 1;
        }
        let mut candidate = vec![false; n];
        for &v in unpivoted {
            candidate[v] = true;
        }
        let mut rows_of: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(r, c) in jac {
            if candidate[c] {
                rows_of[c].push(r);
            }
        }
        let mut taken = vec![false; m];
        let mut pairs = Vec::new();
        for &v in unpivoted {
            let rows = &mut rows_of[v];
            rows.sort_by_key(|&r| (row_len[r], r));
            if let Some(&r) = rows.iter().find(|&&r| !taken[r]) {
                taken[r] = true;
                pairs.push((v, n_z + r));
            }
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
                pairs,
                work: Work::default(),
                counts: (0, 0),
                static_level: 0,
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

    /// The values with Σ + δ_w on the primal diagonal and −δ_c on the constraint diagonal, into
    /// `out` (resized once).
    fn with_diagonals_into(&self, sigma: &[f64], delta_w: f64, delta_c: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(&self.values);
        for i in 0..self.n_z {
            out[self.diag_z[i]] += sigma[i] + delta_w;
        }
        for i in 0..self.m {
            out[self.diag_c[i]] -= delta_c;
        }
    }

    /// The (variable, constraint row) pairs eliminated together (KKT indices).
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// How many symbolic factorisations (ordering and elimination tree: once per pattern) and
    /// numeric factorisations this matrix has had.
    pub fn factorisation_counts(&self) -> (usize, usize) {
        self.counts
    }

    /// The dimension n_z + m of the matrix.
    pub fn dim(&self) -> usize {
        self.n_z + self.m
    }

    /// Factors with Σ, δ_w, δ_c on the diagonals; returns the number of positive pivots, or
    /// None if a pivot was zero (singular).
    ///
    /// The factorisation has no pivoting, so a zero pivot can be an artefact of the elimination
    /// order (a free variable the objective is linear in, W + Σ with a zero on its diagonal,
    /// eliminated before its constraint rows) or of cancellation, not a singular matrix: the
    /// primal block is then shifted statically by the smallest of `STATIC_PRIMAL` (0, 1e-12, 1e-9) that gives
    /// non-zero pivots (iterative refinement in [`Kkt::solve`] removes the shift from the step).
    /// No shift at all is tried first: a shift of 1e-9 is not small next to the barrier terms
    /// Σᵢ = vᵢ/sᵢ ≈ μ/sᵢ² of the inactive bounds once μ ≈ 1e-9, and the refinement cannot remove
    /// a shift larger than the curvature it hides (it converges with the ratio δ/(λ + δ)); the
    /// Newton step then shrinks along those directions, which made the trot crawl for 15
    /// iterations with full steps.
    ///
    /// With variables to pair ([`Kkt::new`]) the factorisation is the supernodal one with
    /// 2 × 2 pivots, otherwise QDLDL's up-looking one. Without pivoting, a static shift leaves
    /// tiny pivots whose fill can flip the signs of others and report negative curvature that
    /// the matrix does not have, which the interior point then answers with a needlessly large
    /// δ_w (Appendix F's trot with force continuity: 102 iterations with the up-looking
    /// factorisation, 53 with pairs). Switching only once the up-looking one meets a zero
    /// pivot or a wrong inertia was measured too: one of the six force-continuity trots then
    /// ended locally infeasible.
    pub fn factor(&mut self, sigma: &[f64], delta_w: f64, delta_c: f64) -> Option<usize> {
        for (level, &shift) in STATIC_PRIMAL.iter().enumerate() {
            if let Some(pos) = self.factor_shifted(sigma, delta_w + shift, delta_c) {
                self.static_level = level;
                return Some(pos);
            }
        }
        None
    }

    /// Whether the factorisation with 2 × 2 pivots is in use.
    pub fn pivots_pairs(&self) -> bool {
        matches!(self.factor, Some(Factor::Supernodal(_)))
    }

    /// The static primal shift of the last successful factorisation.
    pub fn static_shift(&self) -> f64 {
        STATIC_PRIMAL[self.static_level]
    }

    /// One numeric factorisation with δ_w (static shift included) and δ_c.
    fn factor_shifted(&mut self, sigma: &[f64], delta_w: f64, delta_c: f64) -> Option<usize> {
        let mut v = std::mem::take(&mut self.work.factored);
        self.with_diagonals_into(sigma, delta_w, delta_c, &mut v);
        let dim = self.n_z + self.m;
        self.counts.1 += 1;
        if self.factor.is_none() {
            // The symbolic factorisation (AMD ordering, elimination tree, pattern of L) once
            // per pattern; a zero pivot of the first numeric factorisation must not repeat it.
            self.counts.0 += 1;
            self.factor = if self.pairs.is_empty() {
                Ldl::new(dim, &self.colptr, &self.rowval, &v)
                    .map(|f| Factor::UpLooking(Box::new(f)))
            } else {
                // A pairing that is not valid (not reached for those of `Kkt::new`) falls back
                // to the up-looking factorisation.
                Supernodal::new(dim, &self.colptr, &self.rowval, &self.pairs)
                    .map(|f| Factor::Supernodal(Box::new(f)))
                    .or_else(|| {
                        Ldl::new(dim, &self.colptr, &self.rowval, &v)
                            .map(|f| Factor::UpLooking(Box::new(f)))
                    })
            };
        }
        let r = match self.factor.as_mut() {
            Some(f) => f.factor(&v),
            None => None,
        };
        self.work.factored = v;
        r
    }

    /// y = K x for the symmetric matrix with Σ + δ_w on the primal diagonal (δ_c = 0), column
    /// by column over the stored upper triangle (the diagonal, the last entry of each column,
    /// shifted on the fly instead of in a copy of the values).
    fn multiply(&self, sigma: &[f64], delta_w: f64, x: &[f64], y: &mut [f64]) {
        let (vals, rows) = (&self.values, &self.rowval);
        let dim = self.n_z + self.m;
        // Every stored row is below dim by construction in `Kkt::new`.
        assert!(x.len() >= dim && y.len() >= dim);
        y[..dim].iter_mut().for_each(|v| *v = 0.0);
        for c in 0..dim {
            let (a, d) = (self.colptr[c], self.colptr[c + 1] - 1);
            let xc = x[c];
            let mut yc = 0.0;
            for k in a..d {
                let r = rows[k];
                // SAFETY: r < dim ≤ x.len(), y.len() (asserted above).
                unsafe {
                    *y.get_unchecked_mut(r) += vals[k] * xc;
                    yc += vals[k] * *x.get_unchecked(r);
                }
            }
            let mut dv = vals[d];
            if c < self.n_z {
                dv += sigma[c] + delta_w;
            }
            y[c] += yc + dv * xc;
        }
    }

    /// Solves K d = rhs in place with the last factorisation, refined iteratively against the
    /// matrix with δ_c = 0 (the regularisation of the constraint block is not part of the
    /// Newton step): until the residual is below 1e-14 of the right-hand side, at most 10
    /// steps (IPOPT's max_refinement_steps), and after the third only while each step at
    /// least halves the residual. Where the Schur complement J (W + Σ + δ_w)⁻¹ Jᵀ has
    /// eigenvalues near δ_c (huge δ_w, nearly dependent constraints) the refinement contracts
    /// slowly, and three steps left the step visibly different from IPOPT's.
    pub fn solve(&mut self, sigma: &[f64], delta_w: f64, rhs: &mut [f64]) -> f64 {
        let mut w = std::mem::take(&mut self.work);
        w.target.clear();
        w.target.extend_from_slice(rhs);
        let f = self.factor.as_mut().expect("factor before solve");
        f.solve(rhs);
        let dim = rhs.len();
        w.residual.resize(dim, 0.0);
        w.product.resize(dim, 0.0);
        let scale = w.target.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let mut last = f64::INFINITY;
        let mut norm = f64::INFINITY;
        for step in 0..=10 {
            self.multiply(sigma, delta_w, rhs, &mut w.product);
            norm = 0.0f64;
            for i in 0..dim {
                w.product[i] = w.target[i] - w.product[i];
                norm = norm.max(w.product[i].abs());
            }
            if norm > last {
                // The last correction made it worse (an unstable factorisation): undo it.
                for i in 0..dim {
                    rhs[i] -= w.residual[i];
                }
                norm = last;
                break;
            }
            if step == 10 || norm <= 1e-14 * scale || (step >= 3 && norm > 0.5 * last) {
                break;
            }
            last = norm;
            std::mem::swap(&mut w.residual, &mut w.product);
            let f = self.factor.as_mut().expect("factored");
            f.solve(&mut w.residual);
            for i in 0..dim {
                rhs[i] += w.residual[i];
            }
        }
        // IPOPT's residual ratio ‖r‖ / (min(‖x‖, 1e6 ‖b‖) + ‖b‖), max-norms.
        let (nb, nx) = (
            w.target.iter().fold(0.0f64, |a, v| a.max(v.abs())),
            rhs.iter().fold(0.0f64, |a, v| a.max(v.abs())),
        );
        self.work = w;
        if nb + nx == 0.0 {
            norm
        } else {
            norm / (nx.min(1e6 * nb) + nb)
        }
    }
}
