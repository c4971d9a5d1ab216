//! Small dense kernels the Riccati recursion needs in place (no allocation).

use nalgebra::DMatrix;

/// Overwrites the lower triangle of the symmetric `a` with its Cholesky factor L (a = L Lᵀ)
/// and zeroes the strict upper triangle. False if `a` is not positive definite.
pub(crate) fn cholesky_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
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
    fn cholesky_reproduces_the_matrix_and_refuses_an_indefinite_one() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, -1.0, 2.0, 5.0, 0.5, -1.0, 0.5, 3.0]);
        let mut l = m.clone();
        assert!(cholesky_in_place(&mut l));
        assert!((&l * l.transpose() - &m).norm() < 1e-12);
        assert!(l[(0, 1)] == 0.0 && l[(0, 2)] == 0.0 && l[(1, 2)] == 0.0);
        let mut bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!cholesky_in_place(&mut bad));
    }
}
