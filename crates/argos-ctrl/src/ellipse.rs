//! The swing foot trajectory of thesis 4.3.3: a semi-ellipse in the sagittal plane (4-18)–(4-23)
//! and a triangular velocity profile laterally (4-26)–(4-33).

use nalgebra::Vector3;

use crate::CtrlError;

/// One swing from `start` to `target` (hip frame, x forward, y lateral, z up) of duration
/// `duration`, lifting the foot by `height` (b_ellipse; 4.3.10: 0.08 m).
///
/// Sagittal: x = x_c + a cos φ, z = z_c − b sin φ (4-18)–(4-19), with φ from Δφ = π to 2π over
/// the swing, a = (x_target − x_start)/2 and x_c = x_start + a (4-22)–(4-23). (4-21) writes
/// ω = 2π/T; with T the stride period this would not end the ellipse at the foothold, so argos
/// reads T as the duration of the full ellipse, 2 T_sw, i.e. ω = π/T_sw. The start and the
/// target heights may differ (steps): z_c interpolates them linearly.
/// Lateral: constant acceleration to the midpoint and constant deceleration after (the
/// triangular profile, (4-31)–(4-33)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipseSwing {
    /// Start of the swing \[m\].
    pub start: Vector3<f64>,
    /// Foothold \[m\].
    pub target: Vector3<f64>,
    /// Swing duration T_sw \[s\].
    pub duration: f64,
    /// Semi-minor axis b_ellipse \[m\].
    pub height: f64,
}

impl EllipseSwing {
    /// A swing, checked.
    pub fn new(
        start: Vector3<f64>,
        target: Vector3<f64>,
        duration: f64,
        height: f64,
    ) -> Result<Self, CtrlError> {
        let ok = start.iter().chain(target.iter()).all(|v| v.is_finite())
            && duration.is_finite()
            && duration > 0.0
            && height.is_finite()
            && height >= 0.0;
        if !ok {
            return Err(CtrlError::Parameter(
                "swing needs finite points, positive duration, height ≥ 0".into(),
            ));
        }
        Ok(EllipseSwing {
            start,
            target,
            duration,
            height,
        })
    }

    /// Position and velocity at time `t` since lift-off (clamped to the swing).
    pub fn sample(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let t = t.clamp(0.0, self.duration);
        let big_t = self.duration;
        let w = std::f64::consts::PI / big_t;
        let phi = std::f64::consts::PI + w * t;
        let a = 0.5 * (self.target.x - self.start.x);
        let xc = self.start.x + a;
        let (sp, cp) = phi.sin_cos();
        let s = t / big_t;
        let zc = self.start.z + (self.target.z - self.start.z) * s;
        let zc_dot = (self.target.z - self.start.z) / big_t;
        let x = xc + a * cp;
        let xd = -a * sp * w;
        let z = zc - self.height * sp;
        let zd = zc_dot - self.height * cp * w;
        // Lateral triangular profile (4-31)–(4-33).
        let (y0, y1) = (self.start.y, self.target.y);
        let acc = 4.0 * (y1 - y0) / (big_t * big_t);
        let tb = 0.5 * big_t;
        let (y, yd) = if t <= tb {
            (y0 + 0.5 * acc * t * t, acc * t)
        } else {
            (y1 - 0.5 * acc * (big_t - t).powi(2), acc * (big_t - t))
        };
        (Vector3::new(x, y, z), Vector3::new(xd, yd, zd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_and_ends_on_the_footholds_and_peaks_at_b() {
        let s = EllipseSwing::new(
            Vector3::new(-0.1, 0.23, -0.9),
            Vector3::new(0.15, 0.26, -0.9),
            0.3,
            0.08,
        )
        .unwrap();
        let (p0, _) = s.sample(0.0);
        let (p1, v1) = s.sample(0.3);
        assert!((p0 - s.start).norm() < 1e-12 && (p1 - s.target).norm() < 1e-12);
        assert!(v1.y.abs() < 1e-12, "lateral speed ends at zero");
        let (pm, _) = s.sample(0.15);
        assert!((pm.z - (-0.9 + 0.08)).abs() < 1e-12 && (pm.x - 0.025).abs() < 1e-12);
        assert!((pm.y - 0.245).abs() < 1e-12);
        // Velocities are the derivatives of the positions.
        let h = 1e-6;
        for k in 1..30 {
            let t = 0.01 * k as f64;
            let fd = (s.sample(t + h).0 - s.sample(t - h).0) / (2.0 * h);
            assert!((fd - s.sample(t).1).norm() < 1e-6, "t = {t}");
        }
        assert!(EllipseSwing::new(s.start, s.target, 0.0, 0.08).is_err());
    }
}
