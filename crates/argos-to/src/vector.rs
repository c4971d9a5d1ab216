//! Small dense-vector helpers shared by the solvers ([`crate::ipm`], [`crate::sqp`]).

/// ‖v‖₁.
pub(crate) fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

/// ‖v‖∞ (0 for an empty vector).
pub(crate) fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// Whether every entry is finite (no NaN, no ±∞).
pub(crate) fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_and_finiteness() {
        let v = [1.0, -3.0, 2.0];
        assert_eq!(norm1(&v), 6.0);
        assert_eq!(norm_inf(&v), 3.0);
        assert_eq!(norm_inf(&[]), 0.0);
        assert!(finite(&v));
        assert!(!finite(&[1.0, f64::NAN]));
        assert!(!finite(&[f64::INFINITY]));
    }
}
