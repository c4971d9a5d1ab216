//! Sparse LDLᵀ factorisation without pivoting for the KKT matrices of [`crate::kkt`], with the
//! symbolic work done once per pattern.
//!
//! The elimination order is AMD's (the `amd` crate, as Clarabel's QDLDL orders), and
//! the numeric algorithm is QDLDL's up-looking one with the same order of operations, so the
//! factors are the same to the last bit. What differs is that everything that depends on the
//! pattern only is computed once in [`Ldl::new`]: the permuted matrix and where each input value
//! goes in it, the elimination tree, and for every row k of L the columns that update it, in the
//! order the up-looking algorithm visits them. QDLDL repeats that traversal of the elimination
//! tree (with its markers and index writes) in every refactorisation. Indices are `u32` to halve
//! the index traffic of the inner loops.

/// A pivot was exactly zero (or not finite) at this position of the elimination order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ZeroPivot(pub usize);

/// The symbolic and numeric LDLᵀ factorisation of a symmetric matrix with a fixed pattern.
pub struct Ldl {
    n: usize,
    /// Elimination order: position k eliminates original index `perm[k]`.
    perm: Vec<usize>,
    /// Permuted upper triangle, column by column (strictly upper entries, in QDLDL's order):
    /// the row and the index of the input value.
    a_colptr: Vec<usize>,
    a_row: Vec<u32>,
    a_src: Vec<u32>,
    /// Input value index of each permuted diagonal entry (`u32::MAX`: structurally zero).
    a_diag: Vec<u32>,
    /// The columns of L: start of each and row indices (increasing).
    l_colptr: Vec<usize>,
    l_row: Vec<u32>,
    l_val: Vec<f64>,
    /// For each row k of L, the columns j < k with L(k, j) ≠ 0 in the order of elimination.
    r_ptr: Vec<usize>,
    r_col: Vec<u32>,
    d: Vec<f64>,
    d_inv: Vec<f64>,
    y: Vec<f64>,
    next: Vec<usize>,
    work: Vec<f64>,
    positive: usize,
}

impl Ldl {
    /// The symbolic factorisation of the symmetric matrix whose upper triangle has the CSC
    /// pattern (`colptr`, `rowval`, rows sorted or not, no duplicates); `values` only serve the
    /// ordering call. None if the pattern has an empty column.
    pub fn new(n: usize, colptr: &[usize], rowval: &[usize], values: &[f64]) -> Option<Ldl> {
        // AMD with default parameters on the upper triangle, as Clarabel's QDLDL orders.
        let _ = values;
        let (perm, _, _) = amd::order(n, colptr, rowval, &amd::Control::default()).ok()?;
        let mut iperm = vec![0usize; n];
        for (k, &p) in perm.iter().enumerate() {
            iperm[p] = k;
        }
        // The permuted upper triangle, entries in the order QDLDL's permutation produces them
        // (which fixes the order of its elimination-tree traversal, hence of its operations).
        let mut count = vec![0usize; n + 1];
        for c in 0..n {
            for k in colptr[c]..colptr[c + 1] {
                let r = rowval[k];
                if r <= c {
                    count[iperm[r].max(iperm[c]) + 1] += 1;
                }
            }
        }
        for c in 0..n {
            count[c + 1] += count[c];
        }
        let nnz = count[n];
        let mut start = count[..n].to_vec();
        let (mut p_row, mut p_src) = (vec![0u32; nnz], vec![0u32; nnz]);
        for c in 0..n {
            for k in colptr[c]..colptr[c + 1] {
                let r = rowval[k];
                if r <= c {
                    let (pr, pc) = (iperm[r], iperm[c]);
                    let col = pr.max(pc);
                    p_row[start[col]] = pr.min(pc) as u32;
                    p_src[start[col]] = k as u32;
                    start[col] += 1;
                }
            }
        }
        // Split off the diagonal.
        let mut a_colptr = vec![0usize; n + 1];
        let (mut a_row, mut a_src) = (Vec::with_capacity(nnz), Vec::with_capacity(nnz));
        let mut a_diag = vec![u32::MAX; n];
        for k in 0..n {
            for p in count[k]..count[k + 1] {
                if p_row[p] as usize == k {
                    a_diag[k] = p_src[p];
                } else {
                    a_row.push(p_row[p]);
                    a_src.push(p_src[p]);
                }
            }
            a_colptr[k + 1] = a_row.len();
        }
        // Elimination tree and column counts (QDLDL's _etree).
        const UNKNOWN: usize = usize::MAX;
        let mut etree = vec![UNKNOWN; n];
        let mut l_nz = vec![0usize; n];
        let mut mark = vec![0usize; n];
        for j in 0..n {
            mark[j] = j;
            for p in count[j]..count[j + 1] {
                let mut i = p_row[p] as usize;
                while mark[i] != j {
                    if etree[i] == UNKNOWN {
                        etree[i] = j;
                    }
                    l_nz[i] += 1;
                    mark[i] = j;
                    i = etree[i];
                }
            }
        }
        let mut l_colptr = vec![0usize; n + 1];
        for j in 0..n {
            l_colptr[j + 1] = l_colptr[j] + l_nz[j];
        }
        // Row patterns in QDLDL's visiting order, and the row indices of L.
        let total = l_colptr[n];
        let mut l_row = vec![0u32; total];
        let mut next = l_colptr[..n].to_vec();
        let mut r_ptr = vec![0usize; n + 1];
        let mut r_col = Vec::with_capacity(total);
        let mut used = vec![false; n];
        let (mut y_idx, mut buffer) = (vec![0usize; n], vec![0usize; n]);
        for k in 0..n {
            let mut nnz_y = 0;
            for p in count[k]..count[k + 1] {
                let b = p_row[p] as usize;
                if b == k || used[b] {
                    continue;
                }
                used[b] = true;
                buffer[0] = b;
                let mut len = 1;
                let mut i = etree[b];
                while i != UNKNOWN && i < k {
                    if used[i] {
                        break;
                    }
                    used[i] = true;
                    buffer[len] = i;
                    len += 1;
                    i = etree[i];
                }
                while len != 0 {
                    len -= 1;
                    y_idx[nnz_y] = buffer[len];
                    nnz_y += 1;
                }
            }
            for i in (0..nnz_y).rev() {
                let c = y_idx[i];
                r_col.push(c as u32);
                l_row[next[c]] = k as u32;
                next[c] += 1;
                used[c] = false;
            }
            r_ptr[k + 1] = r_col.len();
        }
        Some(Ldl {
            n,
            perm,
            a_colptr,
            a_row,
            a_src,
            a_diag,
            l_colptr,
            l_row,
            l_val: vec![0.0; total],
            r_ptr,
            r_col,
            d: vec![0.0; n],
            d_inv: vec![0.0; n],
            y: vec![0.0; n],
            next: vec![0; n],
            work: vec![0.0; n],
            positive: 0,
        })
    }

    /// Number of entries of L below the diagonal.
    pub fn nnz_l(&self) -> usize {
        self.l_row.len()
    }

    /// Number of positive pivots of the last successful factorisation.
    pub fn positive(&self) -> usize {
        self.positive
    }

    /// The pivots D in elimination order.
    pub fn pivots(&self) -> &[f64] {
        &self.d
    }

    /// Factors the matrix with these values of the pattern given to [`Ldl::new`]; the number
    /// of positive pivots, or the position of a zero one.
    pub fn factor(&mut self, values: &[f64]) -> Result<usize, ZeroPivot> {
        let n = self.n;
        self.next.copy_from_slice(&self.l_colptr[..n]);
        let mut positive = 0;
        let (lp, li, lx) = (&self.l_colptr, &self.l_row, &mut self.l_val);
        let (y, next) = (&mut self.y, &mut self.next);
        for k in 0..n {
            let mut dk = match self.a_diag[k] {
                u32::MAX => 0.0,
                s => values[s as usize],
            };
            for p in self.a_colptr[k]..self.a_colptr[k + 1] {
                y[self.a_row[p] as usize] = values[self.a_src[p] as usize];
            }
            for &c in &self.r_col[self.r_ptr[k]..self.r_ptr[k + 1]] {
                let c = c as usize;
                let yc = y[c];
                let (f, l) = (lp[c], next[c]);
                for (&v, &r) in lx[f..l].iter().zip(&li[f..l]) {
                    debug_assert!((r as usize) < n);
                    // SAFETY: every row index of L is below n by construction in `new`, and
                    // `y` has length n.
                    unsafe { *y.get_unchecked_mut(r as usize) -= v * yc };
                }
                let lkc = yc * self.d_inv[c];
                lx[l] = lkc;
                dk -= yc * lkc;
                next[c] = l + 1;
                y[c] = 0.0;
            }
            if dk == 0.0 || !dk.is_finite() {
                return Err(ZeroPivot(k));
            }
            if dk > 0.0 {
                positive += 1;
            }
            self.d[k] = dk;
            self.d_inv[k] = 1.0 / dk;
        }
        self.positive = positive;
        Ok(positive)
    }

    /// Solves A x = b in place with the last factorisation.
    pub fn solve(&mut self, b: &mut [f64]) {
        let n = self.n;
        let x = &mut self.work;
        for k in 0..n {
            x[k] = b[self.perm[k]];
        }
        let (lp, li, lx) = (&self.l_colptr, &self.l_row, &self.l_val);
        // SAFETY (both loops): every row index of L is below n by construction in `new`, and
        // `x` has length n.
        for i in 0..n {
            let xi = x[i];
            for (&v, &r) in lx[lp[i]..lp[i + 1]].iter().zip(&li[lp[i]..lp[i + 1]]) {
                unsafe { *x.get_unchecked_mut(r as usize) -= v * xi };
            }
        }
        for i in (0..n).rev() {
            let mut s = 0.0;
            for (&v, &r) in lx[lp[i]..lp[i + 1]].iter().zip(&li[lp[i]..lp[i + 1]]) {
                s += v * unsafe { *x.get_unchecked(r as usize) };
            }
            x[i] *= self.d_inv[i];
            x[i] -= s;
        }
        for k in 0..n {
            b[self.perm[k]] = x[k];
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Upper-triangle CSC of a dense symmetric matrix (entries that are exactly zero off the
    /// diagonal left out, the diagonal always stored).
    pub(crate) fn csc<R: AsRef<[f64]>>(a: &[R]) -> (usize, Vec<usize>, Vec<usize>, Vec<f64>) {
        let n = a.len();
        let (mut colptr, mut rowval, mut vals) = (vec![0], Vec::new(), Vec::new());
        for c in 0..n {
            for r in 0..=c {
                let v = a[r].as_ref()[c];
                if r == c || v != 0.0 {
                    rowval.push(r);
                    vals.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        (n, colptr, rowval, vals)
    }

    #[test]
    fn solves_a_quasi_definite_matrix_and_counts_its_inertia() {
        // [H Jᵀ; J −δ I] with H positive definite and two constraint rows (δ = 0.1: without
        // pivoting a tiny δ eliminated first costs accuracy, which the KKT solve refines away).
        let a: [&[f64]; 5] = [
            &[2.0, 0.0, 0.5, 1.0, 0.0],
            &[0.0, 3.0, 0.0, 1.0, 2.0],
            &[0.5, 0.0, 1.0, 0.0, -1.0],
            &[1.0, 1.0, 0.0, -0.1, 0.0],
            &[0.0, 2.0, -1.0, 0.0, -0.1],
        ];
        let (n, colptr, rowval, vals) = csc(&a);
        let mut l = Ldl::new(n, &colptr, &rowval, &vals).unwrap();
        assert_eq!(l.factor(&vals), Ok(3));
        assert_eq!(l.positive(), 3);
        let b = [1.0, -2.0, 0.5, 3.0, -1.0];
        let mut x = b;
        l.solve(&mut x);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i][j] * x[j]).sum();
            assert!((ax - b[i]).abs() < 1e-9, "row {i}: {ax} vs {}", b[i]);
        }
        // Refactoring with other values of the same pattern.
        let scaled: Vec<f64> = vals.iter().map(|v| 2.0 * v).collect();
        assert_eq!(l.factor(&scaled), Ok(3));
        let mut y = b;
        l.solve(&mut y);
        for i in 0..n {
            assert!((y[i] - x[i] / 2.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_zero_pivot_is_reported() {
        let a: [&[f64]; 2] = [&[0.0, 1.0], &[1.0, 0.0]];
        let (n, colptr, rowval, vals) = csc(&a);
        let mut l = Ldl::new(n, &colptr, &rowval, &vals).unwrap();
        assert!(l.factor(&vals).is_err());
        // With a diagonal it factors: inertia (1, 1).
        let shifted = [1e-3, 1.0, -1e-3];
        assert_eq!(l.factor(&shifted), Ok(1));
    }
}
