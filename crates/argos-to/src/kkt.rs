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
//! as a 2 × 2 pivot where its diagonal is small, and so is each equality row with one of its
//! variables ([`Kkt::new`], [`Kkt::factor`]). The interior
//! point condenses the slacks out before factoring ([`KktOptions::condense_slacks`]): the
//! factored matrix is then over (x, y) only, and the slacks' steps follow from the rows'.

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
    /// Number of variables (the slacks follow them in the primal block).
    n: usize,
    /// Size of the primal block of the factored matrix: n_z, or n with the slacks condensed.
    nf: usize,
    /// Whether the slacks are eliminated before factoring ([`KktOptions::condense_slacks`]).
    condensed: bool,
    /// [`KktOptions::refinement_tol`].
    refinement_tol: f64,
    /// The slack entries (constraint row, slack index) in input order, and their values.
    slacks: Vec<(usize, usize)>,
    slack_val: Vec<f64>,
    /// Number of Hessian and Jacobian input values (the slack entries follow).
    n_main: usize,
    /// Whether every position of the values receives at most one input value (no duplicate
    /// triplets) and those without one stay zero: [`Kkt::set`] then writes instead of summing.
    injective: bool,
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
    /// With condensed slacks: the reduced right-hand side and solution, and the constraint
    /// block's diagonal −Σ v²/(Σ_s + δ_w) of the matrix the refinement is against.
    reduced: Vec<f64>,
    row_diag: Vec<f64>,
}

/// How [`Kkt::new`] sets up the factorisation.
#[derive(Debug, Clone, Default)]
pub struct KktOptions {
    /// Variables whose diagonal of W + Σ may be zero or tiny: each is paired with one of its
    /// constraint rows for a possible 2 × 2 pivot ([`Kkt::new`]).
    pub unpivoted: Vec<usize>,
    /// Eliminate the slacks before factoring (where the factorisation is the supernodal one,
    /// i.e. some variables are paired: see [`Kkt::new`]). A slack s of inequality row i has the diagonal
    /// Σ_s + δ_w and one entry v = −1 in row i, so it is a leaf of the elimination tree that any
    /// fill-reducing order takes first, at the cost of a front of its own: condensed, its pivot
    /// Σ_s + δ_w > 0 leaves −v²/(Σ_s + δ_w) on the diagonal of row i, the factored matrix has
    /// dimension n + m instead of n + n_s + m, and the slack's step follows from the row's
    /// multiplier, ds = (r_s − v dy_i)/(Σ_s + δ_w). The same arithmetic as the slack eliminated
    /// first. Only where every slack has Σ_s + δ_w > 0 at each factorisation (the interior
    /// point: a slack always has a bound); a slack with Σ_s + δ_w = 0 is reported as a zero
    /// pivot.
    pub condense_slacks: bool,
    /// The iterative refinement of [`Kkt::solve`] stops once the residual's max-norm is below
    /// this fraction of the right-hand side's (None: [`REFINEMENT_TOL`]).
    pub refinement_tol: Option<f64>,
}

/// The default stopping tolerance of the iterative refinement, relative to the right-hand
/// side's max-norm ([`KktOptions::refinement_tol`]): so tight that in practice every solve
/// takes at least one refinement step, as IPOPT's (`min_refinement_steps` 1).
pub const REFINEMENT_TOL: f64 = 1e-14;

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
    /// `options.unpivoted` lists variables whose diagonal of W + Σ may be zero or tiny (no Hessian
    /// diagonal: Σ alone, zero without bounds, tiny far from them): a factorisation without pivoting meets zero or tiny pivots on them
    /// when they are eliminated before their constraint rows, and the fill of a tiny pivot can
    /// flip the signs of others. Each is paired with the constraint row of fewest entries among
    /// its rows (not already taken), and the pair is eliminated together, as a 2 × 2 pivot where
    /// the diagonal is small ([`crate::supernodal`]); without such variables the factorisation
    /// is QDLDL's ([`crate::ldl`]). With such pairs, every equality row not yet taken is then
    /// paired with one of its untaken variables, so that no equality row is eliminated before
    /// all of its variables (see the comment in the code).
    pub fn new(
        n: usize,
        n_slack: usize,
        m: usize,
        hess: &[(usize, usize)],
        jac: &[(usize, usize)],
        slack_rows: &[(usize, usize)],
        options: &KktOptions,
    ) -> (Kkt, Layout) {
        let unpivoted = &options.unpivoted[..];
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
                pairs.push((v, r));
            }
        }
        // With pairs (the supernodal factorisation), every equality row not yet taken is
        // paired too, with the variable of fewest Jacobian entries among its untaken ones: a
        // row eliminated before all of its variables has the pivot −δ_c = −1e-9, and its fill
        // (a²/δ_c ≈ 1e9) leaves rounding errors of about 1e-7 in the pivots after it, larger
        // than the smallest true ones (Appendix F's force-continuity trot: 284 such rows, and
        // 9–12 primal pivots of −1e-7 … −2e-5 where the matrix has exactly the inertia the
        // step needs, dense check without the fixed variables). Paired, the row is eliminated
        // together with one of its variables.
        if !pairs.is_empty() {
            let mut var_taken = vec![false; n];
            for &(v, _) in &pairs {
                var_taken[v] = true;
            }
            let mut is_ineq = vec![false; m];
            for &(row, _) in slack_rows {
                is_ineq[row] = true;
            }
            let mut col_len = vec![0usize; n];
            for &(_, c) in jac {
                col_len[c] += 1;
            }
            let mut vars_of: Vec<Vec<usize>> = vec![Vec::new(); m];
            for &(r, c) in jac {
                vars_of[r].push(c);
            }
            let mut rows_order: Vec<usize> = (0..m).filter(|&r| !is_ineq[r] && !taken[r]).collect();
            rows_order.sort_by_key(|&r| (vars_of[r].len(), r));
            for r in rows_order {
                let best = vars_of[r]
                    .iter()
                    .copied()
                    .filter(|&c| !var_taken[c])
                    .min_by_key(|&c| (col_len[c], c));
                if let Some(c) = best {
                    var_taken[c] = true;
                    taken[r] = true;
                    pairs.push((c, r));
                }
            }
        }
        // Condensed only where the factorisation is the supernodal one: there a slack costs a
        // front of its own, while the up-looking factorisation eliminates a slack column for
        // about the same cost either way (the same multiply-adds, measured) and its iterates
        // stay bit for bit as before.
        let condensed = options.condense_slacks && !slack_rows.is_empty() && !pairs.is_empty();
        let n_z = n + n_slack;
        let nf = if condensed { n } else { n_z };
        let dim = nf + m;
        // Upper-triangle (row ≤ col) triplets.
        let mut trip: Vec<(usize, usize)> = Vec::new();
        trip.extend(hess.iter().map(|&(r, c)| (c, r)));
        trip.extend(jac.iter().map(|&(r, c)| (c, nf + r)));
        if !condensed {
            trip.extend(slack_rows.iter().map(|&(row, k)| (n + k, n_z + row)));
        }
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
        for p in &mut pairs {
            p.1 += nf;
        }
        let injective = {
            let mut hit = vec![false; rowval.len()];
            map[..n_input]
                .iter()
                .all(|&p| !std::mem::replace(&mut hit[p], true))
        };
        let diag_z = (0..nf).map(|i| map[n_input + i]).collect();
        let diag_c = (0..m).map(|i| map[n_input + nf + i]).collect();
        let nnz = rowval.len();
        (
            Kkt {
                n_z,
                m,
                n,
                nf,
                condensed,
                refinement_tol: options.refinement_tol.unwrap_or(REFINEMENT_TOL),
                slacks: slack_rows.to_vec(),
                slack_val: vec![-1.0; slack_rows.len()],
                n_main: hess.len() + jac.len(),
                injective,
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
        let main = if self.condensed {
            self.n_main
        } else {
            input.len()
        };
        if self.injective {
            // One input per position at most: written, not zeroed and summed into (`+ 0.0`
            // keeps the sums' bits: a −0 input is stored as +0, as 0 + (−0) was).
            for (k, v) in input[..main].iter().enumerate() {
                self.values[self.map[k]] = v + 0.0;
            }
        } else {
            self.values.iter_mut().for_each(|v| *v = 0.0);
            for (k, v) in input[..main].iter().enumerate() {
                self.values[self.map[k]] += v;
            }
        }
        if self.condensed {
            self.slack_val.copy_from_slice(&input[self.n_main..]);
        }
    }

    /// The values with Σ + δ_w on the primal diagonal and −δ_c on the constraint diagonal (and
    /// the condensed slacks' −v²/(Σ_s + δ_w)), into `out` (resized once); false if a condensed
    /// slack's pivot Σ_s + δ_w is zero or not finite. The number of those pivots that are
    /// positive goes to `positive`.
    fn with_diagonals_into(
        &self,
        sigma: &[f64],
        delta_w: f64,
        delta_c: f64,
        out: &mut Vec<f64>,
        positive: &mut usize,
    ) -> bool {
        out.clear();
        out.extend_from_slice(&self.values);
        for i in 0..self.nf {
            out[self.diag_z[i]] += sigma[i] + delta_w;
        }
        for i in 0..self.m {
            out[self.diag_c[i]] -= delta_c;
        }
        *positive = 0;
        if self.condensed {
            for (&(row, k), &v) in self.slacks.iter().zip(&self.slack_val) {
                let d = sigma[self.n + k] + delta_w;
                if d == 0.0 || !d.is_finite() {
                    return false;
                }
                if d > 0.0 {
                    *positive += 1;
                }
                out[self.diag_c[row]] -= v * v / d;
            }
        }
        true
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

    /// Whether the slacks are eliminated before factoring ([`KktOptions::condense_slacks`]).
    pub fn condensed(&self) -> bool {
        self.condensed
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
        let mut slacks_positive = 0;
        if !self.with_diagonals_into(sigma, delta_w, delta_c, &mut v, &mut slacks_positive) {
            self.work.factored = v;
            return None;
        }
        let dim = self.nf + self.m;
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
        r.map(|p| p + slacks_positive)
    }

    /// y = K x for the factored matrix with Σ + δ_w on the primal diagonal and `row_diag` on
    /// the constraint diagonal (δ_c = 0; with condensed slacks their −v²/(Σ_s + δ_w), empty
    /// otherwise), column by column over the stored upper triangle (the diagonal, the last
    /// entry of each column, shifted on the fly instead of in a copy of the values).
    fn multiply(&self, sigma: &[f64], delta_w: f64, row_diag: &[f64], x: &[f64], y: &mut [f64]) {
        let (vals, rows) = (&self.values, &self.rowval);
        let dim = self.nf + self.m;
        // Every stored row is below dim by construction in `Kkt::new`.
        assert!(x.len() >= dim && y.len() >= dim);
        y[..dim].iter_mut().for_each(|v| *v = 0.0);
        for c in 0..dim {
            let (a, d) = (self.colptr[c], self.colptr[c + 1] - 1);
            let xc = x[c];
            let mut yc = 0.0;
            for (&r, &v) in rows[a..d].iter().zip(&vals[a..d]) {
                // SAFETY: r < dim ≤ x.len(), y.len() (asserted above).
                unsafe {
                    *y.get_unchecked_mut(r) += v * xc;
                    yc += v * *x.get_unchecked(r);
                }
            }
            let mut dv = vals[d];
            if c < self.nf {
                dv += sigma[c] + delta_w;
            } else if let Some(&rd) = row_diag.get(c - self.nf) {
                dv += rd;
            }
            y[c] += yc + dv * xc;
        }
    }

    /// Solves K d = rhs in place with the last factorisation, refined iteratively against the
    /// matrix with δ_c = 0 (the regularisation of the constraint block is not part of the
    /// Newton step): until the residual is below [`KktOptions::refinement_tol`] (default
    /// 1e-14) of the right-hand side, at most 10
    /// steps (IPOPT's max_refinement_steps), and after the third only while each step at
    /// least halves the residual. Where the Schur complement J (W + Σ + δ_w)⁻¹ Jᵀ has
    /// eigenvalues near δ_c (huge δ_w, nearly dependent constraints) the refinement contracts
    /// slowly, and three steps left the step visibly different from IPOPT's.
    ///
    /// With condensed slacks the refinement runs on the reduced system (dimension n + m), and
    /// the slacks' steps follow from it exactly.
    pub fn solve(&mut self, sigma: &[f64], delta_w: f64, rhs: &mut [f64]) -> f64 {
        self.solve_to(sigma, delta_w, rhs, self.refinement_tol)
    }

    /// [`Kkt::solve`] refined only until the residual is below `tol` of the right-hand side
    /// (at least one triangular solve; none more where the first is already that close): for
    /// steps that need a few digits only, such as the adaptive barrier's affine-scaling probe.
    pub fn solve_to(&mut self, sigma: &[f64], delta_w: f64, rhs: &mut [f64], tol: f64) -> f64 {
        if !self.condensed {
            let mut w = std::mem::take(&mut self.work);
            w.row_diag.clear();
            let scale = rhs.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            let ratio = self.refined_solve(sigma, delta_w, rhs, scale, tol, &mut w);
            self.work = w;
            return ratio;
        }
        let (n, n_z) = (self.n, self.n_z);
        let mut w = std::mem::take(&mut self.work);
        let mut red = std::mem::take(&mut w.reduced);
        red.clear();
        red.extend_from_slice(&rhs[..n]);
        red.extend_from_slice(&rhs[n_z..]);
        w.row_diag.clear();
        w.row_diag.resize(self.m, 0.0);
        for (&(row, k), &v) in self.slacks.iter().zip(&self.slack_val) {
            let d = sigma[n + k] + delta_w;
            red[n + row] -= v * rhs[n + k] / d;
            w.row_diag[row] -= v * v / d;
        }
        // The refinement's target: 1e-14 of the full right-hand side, not of the reduced one,
        // which a slack with a tiny Σ_s inflates by v r_s/(Σ_s + δ_w).
        let scale = rhs.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let ratio = self.refined_solve(sigma, delta_w, &mut red, scale, tol, &mut w);
        rhs[..n].copy_from_slice(&red[..n]);
        rhs[n_z..].copy_from_slice(&red[n..]);
        for (&(row, k), &v) in self.slacks.iter().zip(&self.slack_val) {
            let d = sigma[n + k] + delta_w;
            rhs[n + k] = (rhs[n + k] - v * red[n + row]) / d;
        }
        w.reduced = red;
        self.work = w;
        ratio
    }

    /// The solve and iterative refinement of [`Kkt::solve`] on the factored matrix (`rhs` of
    /// its dimension), refined to `tol` of `scale`, with the work space `w`.
    #[allow(clippy::too_many_arguments)]
    fn refined_solve(
        &mut self,
        sigma: &[f64],
        delta_w: f64,
        rhs: &mut [f64],
        scale: f64,
        tol: f64,
        w: &mut Work,
    ) -> f64 {
        w.target.clear();
        w.target.extend_from_slice(rhs);
        let f = self.factor.as_mut().expect("factor before solve");
        f.solve(rhs);
        let dim = rhs.len();
        w.residual.resize(dim, 0.0);
        w.product.resize(dim, 0.0);
        let mut last = f64::INFINITY;
        let mut norm = f64::INFINITY;
        for step in 0..=10 {
            self.multiply(sigma, delta_w, &w.row_diag, rhs, &mut w.product);
            norm = 0.0f64;
            for (p, &t) in w.product[..dim].iter_mut().zip(&w.target[..dim]) {
                *p = t - *p;
                norm = norm.max(p.abs());
            }
            if norm > last {
                // The last correction made it worse (an unstable factorisation): undo it.
                for i in 0..dim {
                    rhs[i] -= w.residual[i];
                }
                norm = last;
                break;
            }
            if step == 10 || norm <= tol * scale || (step >= 3 && norm > 0.5 * last) {
                break;
            }
            last = norm;
            std::mem::swap(&mut w.residual, &mut w.product);
            let f = self.factor.as_mut().expect("factored");
            f.solve(&mut w.residual);
            for (x, &r) in rhs[..dim].iter_mut().zip(&w.residual[..dim]) {
                *x += r;
            }
        }
        // IPOPT's residual ratio ‖r‖ / (min(‖x‖, 1e6 ‖b‖) + ‖b‖), max-norms.
        let (nb, nx) = (
            w.target.iter().fold(0.0f64, |a, v| a.max(v.abs())),
            rhs.iter().fold(0.0f64, |a, v| a.max(v.abs())),
        );
        if nb + nx == 0.0 {
            norm
        } else {
            norm / (nx.min(1e6 * nb) + nb)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    type Pattern = Vec<(usize, usize)>;

    /// A small KKT system: 6 variables (a dense positive semi-definite Hessian with one zero
    /// diagonal), 4 constraints of which rows 1 and 3 are inequalities with slacks 0 and 1.
    fn system() -> (Pattern, Pattern, Pattern, Vec<f64>) {
        let hess: Vec<(usize, usize)> = (0..6)
            .flat_map(|c| (c..6).map(move |r| (r, c)))
            .filter(|&(r, c)| !(r == 5 && c == 5))
            .collect();
        let jac = vec![
            (0, 0),
            (0, 1),
            (0, 5),
            (1, 1),
            (1, 2),
            (2, 3),
            (2, 4),
            (3, 0),
            (3, 4),
            (3, 5),
        ];
        let slacks = vec![(1, 0), (3, 1)];
        let mut input: Vec<f64> = hess
            .iter()
            .map(|&(r, c)| {
                if r == c {
                    2.0 + r as f64
                } else {
                    0.1 * ((r * 7 + c) % 5) as f64 - 0.2
                }
            })
            .collect();
        input.extend(
            jac.iter()
                .enumerate()
                .map(|(k, _)| 1.0 + 0.3 * (k as f64).sin()),
        );
        input.extend([-1.0, -1.0]);
        (hess, jac, slacks, input)
    }

    /// The full matrix (x, s, y) with Σ + δ_w on the primal diagonal and δ_c = 0, dense.
    fn dense(
        hess: &[(usize, usize)],
        jac: &[(usize, usize)],
        slacks: &[(usize, usize)],
        input: &[f64],
        sigma: &[f64],
        delta_w: f64,
    ) -> DMatrix<f64> {
        let (n, ns, m) = (6, slacks.len(), 4);
        let nz = n + ns;
        let mut a = DMatrix::zeros(nz + m, nz + m);
        let mut k = 0;
        for &(r, c) in hess {
            a[(r, c)] += input[k];
            if r != c {
                a[(c, r)] += input[k];
            }
            k += 1;
        }
        for &(r, c) in jac {
            a[(nz + r, c)] += input[k];
            a[(c, nz + r)] += input[k];
            k += 1;
        }
        for &(row, s) in slacks {
            a[(nz + row, n + s)] += input[k];
            a[(n + s, nz + row)] += input[k];
            k += 1;
        }
        for i in 0..nz {
            a[(i, i)] += sigma[i] + delta_w;
        }
        a
    }

    /// The KKT matrix of [`system`] with its values set. Variable 5 has no Hessian diagonal:
    /// paired, so the factorisation is the supernodal one, which condenses if asked to.
    fn loaded(
        hess: &Pattern,
        jac: &Pattern,
        slacks: &Pattern,
        input: &[f64],
        condense: bool,
    ) -> Kkt {
        let options = KktOptions {
            unpivoted: vec![5],
            condense_slacks: condense,
            ..Default::default()
        };
        let (mut kkt, layout) = Kkt::new(6, 2, 4, hess, jac, slacks, &options);
        assert_eq!(layout.hess + layout.jac + 2, input.len());
        kkt.set(input);
        kkt
    }

    #[test]
    fn condensed_slacks_give_the_full_systems_step_and_inertia() {
        let (hess, jac, slacks, input) = system();
        let sigma = [0.5, 0.0, 1e-3, 2.0, 0.0, 0.0, 3.0, 1e-6];
        let rhs0: Vec<f64> = (0..12).map(|i| (i as f64 * 0.77).cos()).collect();
        let mut steps = Vec::new();
        for condense in [false, true] {
            let mut kkt = loaded(&hess, &jac, &slacks, &input, condense);
            assert_eq!(kkt.condensed(), condense);
            for delta_w in [0.0, 0.7] {
                let positive = kkt.factor(&sigma, delta_w, 1e-9).expect("factors");
                let a = dense(&hess, &jac, &slacks, &input, &sigma, delta_w);
                let eig = a.clone().symmetric_eigenvalues();
                let expected = eig.iter().filter(|&&v| v > 0.0).count();
                assert_eq!(positive, expected, "condense {condense}, δ_w {delta_w}");
                let mut x = rhs0.clone();
                let ratio = kkt.solve(&sigma, delta_w, &mut x);
                assert!(ratio < 1e-12, "residual ratio {ratio}");
                let xv = DVector::from_column_slice(&x);
                let r = &a * &xv - DVector::from_column_slice(&rhs0);
                // Relative to the scale of the factored matrix: condensed, the slack with
                // Σ_s = 1e-6 puts −1/(Σ_s + δ_w) ≈ −1e6 on its row.
                let reduced = if condense {
                    1.0 / (1e-6 + delta_w)
                } else {
                    0.0
                };
                let scale = (a.amax() + reduced) * xv.amax() + 1.0;
                assert!(
                    r.amax() < 1e-13 * scale,
                    "condense {condense}: residual {} of {scale}",
                    r.amax()
                );
                // Refined to a looser tolerance only: the step within it of the exact one.
                let mut y = rhs0.clone();
                let coarse = kkt.solve_to(&sigma, delta_w, &mut y, 1e-8);
                assert!(coarse.is_finite() && coarse < 1e-6, "coarse ratio {coarse}");
                let ry = &a * DVector::from_column_slice(&y) - DVector::from_column_slice(&rhs0);
                assert!(ry.amax() < 1e-8 * scale, "coarse residual {}", ry.amax());
                steps.push(x);
            }
        }
        for (a, b) in steps[..2].iter().zip(&steps[2..]) {
            for (u, v) in a.iter().zip(b) {
                assert!((u - v).abs() < 1e-10 * (1.0 + u.abs()), "{u} vs {v}");
            }
        }
    }

    #[test]
    fn duplicate_triplets_are_summed() {
        // Every Hessian and Jacobian triplet given twice with half its value: the same matrix,
        // so the same step as the original (whose positions each take one input, written).
        let (hess, jac, slacks, input) = system();
        let (nh, nj) = (hess.len(), jac.len());
        let hess2: Pattern = hess.iter().chain(&hess).copied().collect();
        let jac2: Pattern = jac.iter().chain(&jac).copied().collect();
        let half = |v: &[f64]| v.iter().map(|x| 0.5 * x).collect::<Vec<_>>();
        let mut input2 = half(&input[..nh]);
        input2.extend(half(&input[..nh]));
        input2.extend(half(&input[nh..nh + nj]));
        input2.extend(half(&input[nh..nh + nj]));
        input2.extend_from_slice(&input[nh + nj..]);
        let sigma = [0.5, 0.0, 1e-3, 2.0, 0.0, 0.0, 3.0, 1e-6];
        let rhs0: Vec<f64> = (0..12).map(|i| (i as f64 * 0.31).sin()).collect();
        let mut steps = Vec::new();
        for (h, j, inp) in [(&hess, &jac, &input), (&hess2, &jac2, &input2)] {
            let mut kkt = loaded(h, j, &slacks, inp, true);
            // Set twice: the second call must not add to the first one's values.
            kkt.set(inp);
            kkt.factor(&sigma, 0.0, 1e-9).expect("factors");
            let mut x = rhs0.clone();
            kkt.solve(&sigma, 0.0, &mut x);
            steps.push(x);
        }
        let a = dense(&hess, &jac, &slacks, &input, &sigma, 0.0);
        let r = &a * DVector::from_column_slice(&steps[0]) - DVector::from_column_slice(&rhs0);
        assert!(r.amax() < 1e-8, "residual {}", r.amax());
        for (u, v) in steps[0].iter().zip(&steps[1]) {
            assert!((u - v).abs() < 1e-10 * (1.0 + u.abs()), "{u} vs {v}");
        }
    }

    #[test]
    fn a_condensed_slack_without_curvature_takes_the_full_systems_static_shift() {
        let (hess, jac, slacks, input) = system();
        let mut counts = Vec::new();
        for condense in [false, true] {
            let mut kkt = loaded(&hess, &jac, &slacks, &input, condense);
            // Σ_s + δ_w = 0 for slack 1: a zero pivot, so the static shift 1e-12 ...
            let sigma = [0.5, 0.0, 1e-3, 2.0, 0.0, 0.0, 3.0, 0.0];
            let zero = kkt.factor(&sigma, 0.0, 1e-9);
            assert_eq!(kkt.static_shift(), 1e-12, "condense {condense}");
            // ... and a negative Σ_s + δ_w is a negative pivot (Sylvester: the inertia is the
            // full matrix's).
            let sigma = [0.5, 0.0, 1e-3, 2.0, 0.0, 0.0, 3.0, -1.0];
            let negative = kkt.factor(&sigma, 0.0, 1e-9);
            assert_eq!(kkt.static_shift(), 0.0);
            counts.push((zero, negative));
        }
        assert_eq!(counts[0], counts[1]);
        let sigma = [0.5, 0.0, 1e-3, 2.0, 0.0, 0.0, 3.0, -1.0];
        let mut a = dense(&hess, &jac, &slacks, &input, &sigma, 0.0);
        for i in 8..12 {
            a[(i, i)] = -1e-9;
        }
        let eig = a.symmetric_eigenvalues();
        assert_eq!(counts[0].1, Some(eig.iter().filter(|&&v| v > 0.0).count()));
    }
}
