//! The linear inverted pendulum (2-30): r̈ = g/h (r − p_c) in x and y, with the centre of pressure
//! p_c of the vertical foot forces, constant CoM height h and no angular motion.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{KinError, Result, check_finite};
use crate::robot::GRAVITY;

/// A linear inverted pendulum of CoM height `height`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lipm {
    /// CoM height above the ground h \[m\].
    pub height: f64,
    /// Gravity g \[m/s²\].
    pub gravity: f64,
}

impl Lipm {
    /// A pendulum of height `height` > 0 under standard gravity.
    pub fn new(height: f64) -> Result<Lipm> {
        if !(height.is_finite() && height > 0.0) {
            return Err(KinError::InvalidParameter(format!(
                "LIPM height must be positive, got {height}"
            )));
        }
        Ok(Lipm {
            height,
            gravity: GRAVITY,
        })
    }

    /// Natural frequency ω₀ = √(g/h) \[1/s\].
    pub fn omega(&self) -> f64 {
        (self.gravity / self.height).sqrt()
    }

    /// Horizontal CoM acceleration (2-30) for CoM position `r` and centre of pressure `cop`.
    pub fn acceleration(&self, r: &Vector2<f64>, cop: &Vector2<f64>) -> Vector2<f64> {
        (r - cop) * (self.gravity / self.height)
    }

    /// Exact solution of (2-30) after time `t` with a constant centre of pressure:
    /// r(t) = p + (r₀ − p) cosh ω₀t + v₀/ω₀ sinh ω₀t. Returns (position, velocity).
    pub fn propagate(
        &self,
        r0: &Vector2<f64>,
        v0: &Vector2<f64>,
        cop: &Vector2<f64>,
        t: f64,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let w = self.omega();
        let (ch, sh) = ((w * t).cosh(), (w * t).sinh());
        let d = r0 - cop;
        (cop + d * ch + v0 * (sh / w), d * (w * sh) + v0 * ch)
    }

    /// Centre of pressure of vertical forces `fz` at contact points `points` (x, y used).
    pub fn center_of_pressure(points: &[Vector3<f64>], fz: &[f64]) -> Result<Vector2<f64>> {
        if points.len() != fz.len() {
            return Err(KinError::WrongLength {
                what: "vertical forces".into(),
                expected: points.len(),
                got: fz.len(),
            });
        }
        check_finite("vertical forces", fz)?;
        if fz.iter().any(|&f| f < 0.0) {
            return Err(KinError::InvalidParameter(
                "vertical foot forces must be non-negative".into(),
            ));
        }
        let total: f64 = fz.iter().sum();
        if total <= 0.0 {
            return Err(KinError::InvalidParameter(
                "no vertical force: the centre of pressure is undefined".into(),
            ));
        }
        let mut c = Vector2::zeros();
        for (p, &f) in points.iter().zip(fz) {
            c += Vector2::new(p.x, p.y) * f;
        }
        Ok(c / total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_solves_the_ode() {
        let lipm = Lipm::new(0.9).unwrap();
        let (r0, v0, p) = (
            Vector2::new(0.05, -0.02),
            Vector2::new(0.4, 0.1),
            Vector2::new(0.1, 0.0),
        );
        // RK4 integration of (2-30) against the closed form.
        let (mut r, mut v) = (r0, v0);
        let dt = 1e-3;
        for _ in 0..500 {
            let f = |r: &Vector2<f64>, v: &Vector2<f64>| (*v, lipm.acceleration(r, &p));
            let (k1r, k1v) = f(&r, &v);
            let (k2r, k2v) = f(&(r + k1r * dt / 2.0), &(v + k1v * dt / 2.0));
            let (k3r, k3v) = f(&(r + k2r * dt / 2.0), &(v + k2v * dt / 2.0));
            let (k4r, k4v) = f(&(r + k3r * dt), &(v + k3v * dt));
            r += (k1r + k2r * 2.0 + k3r * 2.0 + k4r) * dt / 6.0;
            v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * dt / 6.0;
        }
        let (rc, vc) = lipm.propagate(&r0, &v0, &p, 0.5);
        assert!((r - rc).norm() < 1e-10 && (v - vc).norm() < 1e-10);
        // Orbital energy v²/2 − ω²(r−p)²/2 is conserved.
        let e = |r: Vector2<f64>, v: Vector2<f64>| {
            v.x * v.x / 2.0 - lipm.omega().powi(2) * (r.x - p.x).powi(2) / 2.0
        };
        assert!((e(r0, v0) - e(rc, vc)).abs() < 1e-10);
    }

    #[test]
    fn center_of_pressure_and_errors() {
        let pts = [Vector3::new(0.5, 0.2, 0.0), Vector3::new(-0.5, -0.2, 0.0)];
        let c = Lipm::center_of_pressure(&pts, &[100.0, 300.0]).unwrap();
        assert!((c - Vector2::new(-0.25, -0.1)).norm() < 1e-12);
        assert!(Lipm::center_of_pressure(&pts, &[0.0, 0.0]).is_err());
        assert!(Lipm::center_of_pressure(&pts, &[1.0]).is_err());
        assert!(Lipm::center_of_pressure(&pts, &[f64::NAN, 1.0]).is_err());
        assert!(Lipm::new(0.0).is_err());
    }
}
