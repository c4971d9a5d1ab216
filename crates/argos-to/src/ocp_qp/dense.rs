//! Small kernels the Riccati recursion needs in place (no allocation): a dense Cholesky
//! factorisation, and products with the inequality matrices C_k, D_k by their non-zeros (MPC
//! constraints are bounds and friction pyramids: two non-zeros in a row of 12).

use nalgebra::{DMatrix, DVector, Dyn, Matrix, StorageMut};

/// The non-zeros of a matrix row by row, found once per solve in storage reserved for all of
/// them (no allocation after [`SparseRows::with_capacity`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct SparseRows {
    /// (column, value) of the non-zeros, row after row.
    entries: Vec<(usize, f64)>,
    /// Row r's entries are `entries[starts[r]..starts[r + 1]]`.
    starts: Vec<usize>,
}

impl SparseRows {
    /// Storage for an `rows` × `cols` matrix.
    pub(crate) fn with_capacity(rows: usize, cols: usize) -> SparseRows {
        SparseRows {
            entries: Vec::with_capacity(rows * cols),
            starts: Vec::with_capacity(rows + 1),
        }
    }

    /// Reads the non-zeros of the columns `cols` of `m`, renumbered 0, 1, … in that order.
    pub(crate) fn load_columns(&mut self, m: &DMatrix<f64>, cols: &[usize]) {
        self.entries.clear();
        self.starts.clear();
        self.starts.push(0);
        for r in 0..m.nrows() {
            for (c, &j) in cols.iter().enumerate() {
                let v = m[(r, j)];
                if v != 0.0 {
                    self.entries.push((c, v));
                }
            }
            self.starts.push(self.entries.len());
        }
    }

    /// Reads the non-zeros of `m`.
    pub(crate) fn load(&mut self, m: &DMatrix<f64>) {
        self.entries.clear();
        self.starts.clear();
        self.starts.push(0);
        for r in 0..m.nrows() {
            for c in 0..m.ncols() {
                let v = m[(r, c)];
                if v != 0.0 {
                    self.entries.push((c, v));
                }
            }
            self.starts.push(self.entries.len());
        }
    }

    fn row(&self, r: usize) -> &[(usize, f64)] {
        &self.entries[self.starts[r]..self.starts[r + 1]]
    }

    fn rows(&self) -> usize {
        self.starts.len() - 1
    }

    /// out += alpha M x.
    pub(crate) fn mul_add(&self, alpha: f64, x: &DVector<f64>, out: &mut DVector<f64>) {
        for r in 0..self.rows() {
            let dot: f64 = self.row(r).iter().map(|(c, v)| v * x[*c]).sum();
            out[r] += alpha * dot;
        }
    }

    /// out += Mᵀ y.
    pub(crate) fn tr_mul_add(&self, y: &DVector<f64>, out: &mut DVector<f64>) {
        for r in 0..self.rows() {
            let yr = y[r];
            for (c, v) in self.row(r) {
                out[*c] += v * yr;
            }
        }
    }

    /// out = X M for a dense X (X's columns combined by M's non-zeros).
    pub(crate) fn right_mul(&self, x: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        out.fill(0.0);
        for r in 0..self.rows() {
            for (c, v) in self.row(r) {
                out.column_mut(*c).axpy(*v, &x.column(r), 1.0);
            }
        }
    }

    /// out += Mᵀ X for a dense X.
    pub(crate) fn tr_left_mul_add(&self, x: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        for col in 0..x.ncols() {
            for r in 0..self.rows() {
                let xr = x[(r, col)];
                for (c, v) in self.row(r) {
                    out[(*c, col)] += v * xr;
                }
            }
        }
    }

    /// out += Mᵀ diag(w) N for the matrix `n` of `other`'s non-zeros (same number of rows).
    pub(crate) fn add_weighted_cross<S: StorageMut<f64, Dyn, Dyn>>(
        &self,
        w: &DVector<f64>,
        other: &SparseRows,
        out: &mut Matrix<f64, Dyn, Dyn, S>,
    ) {
        for r in 0..self.rows() {
            let wr = w[r];
            for (i, a) in self.row(r) {
                let wa = wr * a;
                for (j, b) in other.row(r) {
                    out[(*i, *j)] += wa * b;
                }
            }
        }
    }
}

/// Overwrites the lower triangle of the symmetric leading n × n block of `a` with its Cholesky
/// factor L (a = L Lᵀ) and zeroes the block's strict upper triangle. False if the block is not
/// positive definite.
pub(crate) fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> bool {
    for j in 0..n {
        let mut djj = a[(j, j)];
        for k in 0..j {
            djj -= a[(j, k)] * a[(j, k)];
        }
        if !(djj > 0.0 && djj.is_finite()) {
            return false;
        }
        let ljj = djj.sqrt();
        a[(j, j)] = ljj;
        for i in j + 1..n {
            let mut v = a[(i, j)];
            for k in 0..j {
                v -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = v / ljj;
        }
        for i in 0..j {
            a[(i, j)] = 0.0;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_row_products_are_the_dense_ones() {
        let m = DMatrix::from_row_slice(
            3,
            4,
            &[1.0, 0.0, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 3.0, 0.0, -1.0],
        );
        let n = DMatrix::from_row_slice(3, 2, &[0.0, 2.0, 1.0, 0.0, -1.0, 4.0]);
        let (mut sm, mut sn) = (
            SparseRows::with_capacity(3, 4),
            SparseRows::with_capacity(3, 2),
        );
        sm.load(&m);
        sn.load(&n);
        let x = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]);
        let y = DVector::from_vec(vec![0.3, -1.0, 2.0]);
        let w = DVector::from_vec(vec![2.0, 0.5, 1.5]);
        let mut out = DVector::from_element(3, 1.0);
        sm.mul_add(-2.0, &x, &mut out);
        assert!((out - (DVector::from_element(3, 1.0) - &m * &x * 2.0)).amax() < 1e-14);
        let mut out = DVector::zeros(4);
        sm.tr_mul_add(&y, &mut out);
        assert!((out - m.transpose() * &y).amax() < 1e-14);
        let xd = DMatrix::from_fn(5, 3, |i, j| (i as f64 - j as f64) * 0.7 + 0.1);
        let mut out = DMatrix::zeros(5, 4);
        sm.right_mul(&xd, &mut out);
        assert!((&out - &xd * &m).amax() < 1e-14);
        let x3 = DMatrix::from_fn(3, 2, |i, j| i as f64 + 2.0 * j as f64 - 1.0);
        let mut out = DMatrix::from_element(4, 2, 1.0);
        sm.tr_left_mul_add(&x3, &mut out);
        assert!((&out - (DMatrix::from_element(4, 2, 1.0) + m.transpose() * &x3)).amax() < 1e-14);
        let mut out = DMatrix::from_element(4, 2, 1.0);
        sm.add_weighted_cross(&w, &sn, &mut out);
        let want =
            DMatrix::from_element(4, 2, 1.0) + m.transpose() * DMatrix::from_diagonal(&w) * &n;
        assert!((out - want).amax() < 1e-14);
    }

    #[test]
    fn cholesky_reproduces_the_matrix_and_refuses_an_indefinite_one() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, -1.0, 2.0, 5.0, 0.5, -1.0, 0.5, 3.0]);
        let mut l = m.clone();
        assert!(cholesky_in_place(&mut l, 3));
        assert!((&l * l.transpose() - &m).norm() < 1e-12);
        assert!(l[(0, 1)] == 0.0 && l[(0, 2)] == 0.0 && l[(1, 2)] == 0.0);
        let mut bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!cholesky_in_place(&mut bad, 2));
        // The leading block alone.
        let mut big = DMatrix::from_element(4, 4, 7.0);
        big.view_mut((0, 0), (3, 3)).copy_from(&m);
        assert!(cholesky_in_place(&mut big, 3));
        let l3 = big.view((0, 0), (3, 3)).into_owned();
        assert!((&l3 * l3.transpose() - &m).norm() < 1e-12 && big[(3, 3)] == 7.0);
    }
}
