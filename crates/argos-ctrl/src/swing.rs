//! The sixth-order swing polynomial of thesis 4.2.1, (4-1)–(4-4): position at start, middle and
//! end of the swing, and matching velocity and zero acceleration at both ends.

use nalgebra::{SMatrix, SVector};

use crate::CtrlError;

/// p(t) = c₆ t⁶ + … + c₁ t + c₀ on [0, T].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sextic {
    /// Coefficients c₀ … c₆.
    pub coeffs: [f64; 7],
    /// Duration T \[s\].
    pub duration: f64,
}

impl Sextic {
    /// The polynomial with p(0) = p0, p(T/2) = p_mid, p(T) = p1, ṗ(0) = v0, ṗ(T) = v1,
    /// p̈(0) = p̈(T) = 0 (the seven conditions (4-4)).
    pub fn through(
        p0: f64,
        p_mid: f64,
        p1: f64,
        v0: f64,
        v1: f64,
        duration: f64,
    ) -> Result<Sextic, CtrlError> {
        if !(duration.is_finite()
            && duration > 0.0
            && [p0, p_mid, p1, v0, v1].iter().all(|v| v.is_finite()))
        {
            return Err(CtrlError::Parameter(
                "swing polynomial needs finite values and a positive duration".into(),
            ));
        }
        let t = duration;
        let row = |tt: f64, d: usize| -> [f64; 7] {
            std::array::from_fn(|k| {
                if k < d {
                    0.0
                } else {
                    let fall: f64 = (0..d).map(|i| (k - i) as f64).product();
                    fall * tt.powi((k - d) as i32)
                }
            })
        };
        let rows = [
            row(0.0, 0),
            row(0.5 * t, 0),
            row(t, 0),
            row(0.0, 1),
            row(t, 1),
            row(0.0, 2),
            row(t, 2),
        ];
        let a = SMatrix::<f64, 7, 7>::from_fn(|r, c| rows[r][c]);
        let b = SVector::<f64, 7>::from_column_slice(&[p0, p_mid, p1, v0, v1, 0.0, 0.0]);
        let c = a
            .lu()
            .solve(&b)
            .ok_or_else(|| CtrlError::Parameter("singular swing conditions".into()))?;
        Ok(Sextic {
            coeffs: std::array::from_fn(|k| c[k]),
            duration,
        })
    }

    /// Position at t.
    pub fn position(&self, t: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, c| acc * t + c)
    }

    /// Velocity at t.
    pub fn velocity(&self, t: f64) -> f64 {
        (1..7)
            .rev()
            .fold(0.0, |acc, k| acc * t + k as f64 * self.coeffs[k])
    }

    /// Acceleration at t.
    pub fn acceleration(&self, t: f64) -> f64 {
        (2..7).rev().fold(0.0, |acc, k| {
            acc * t + (k * (k - 1)) as f64 * self.coeffs[k]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meets_the_seven_conditions_of_4_4() {
        let t = 0.375;
        let x = Sextic::through(-0.1, 0.0, 0.1, -0.53, -0.53, t).unwrap();
        assert!((x.position(0.0) + 0.1).abs() < 1e-12);
        assert!(x.position(t / 2.0).abs() < 1e-12);
        assert!((x.position(t) - 0.1).abs() < 1e-12);
        assert!((x.velocity(0.0) + 0.53).abs() < 1e-10 && (x.velocity(t) + 0.53).abs() < 1e-10);
        assert!(x.acceleration(0.0).abs() < 1e-8 && x.acceleration(t).abs() < 1e-8);
        // Derivatives agree with finite differences.
        let h = 1e-6;
        for k in 1..10 {
            let s = t * k as f64 / 10.0;
            assert!(
                ((x.position(s + h) - x.position(s - h)) / (2.0 * h) - x.velocity(s)).abs() < 1e-6
            );
            assert!(
                ((x.velocity(s + h) - x.velocity(s - h)) / (2.0 * h) - x.acceleration(s)).abs()
                    < 1e-4
            );
        }
        let y = Sextic::through(0.0, 0.07, 0.0, 0.0, 0.0, t).unwrap();
        assert!((y.position(t / 2.0) - 0.07).abs() < 1e-12);
        assert!(Sextic::through(0.0, 0.0, 0.0, 0.0, 0.0, 0.0).is_err());
    }
}
