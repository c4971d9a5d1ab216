//! The pose finder of thesis 4.3.5: the desired trunk position as a phase-weighted mean of the
//! feet (4-34) with the trot weights (4-35). The desired pose and twist (4-36)–(4-37) built
//! from it are assembled in [`crate::framework2`] (the `ForceDistributionController`'s tick).

use nalgebra::Vector2;

use crate::gait::LegPhase;
use argos_kin::NUM_LEGS;

/// The leg weight w_i(φ) of (4-35): 1 through 70 % of the stance, falling linearly to 0.15 at
/// lift-off; 0.15 through 70 % of the swing, rising linearly back to 1 at touch-down.
pub fn leg_weight(phase: &LegPhase) -> f64 {
    match *phase {
        LegPhase::Stance { s, .. } => {
            if s <= 0.7 {
                1.0
            } else {
                (0.895 - 0.85 * s) / 0.3
            }
        }
        LegPhase::Swing { s, .. } => {
            if s <= 0.7 {
                0.15
            } else {
                (-0.55 + 0.85 * s) / 0.3
            }
        }
    }
}

/// (4-34): the weighted mean of the feet's horizontal positions (world frame) \[m\].
pub fn desired_trunk_position(
    feet: &[Vector2<f64>; NUM_LEGS],
    phases: &[LegPhase; NUM_LEGS],
) -> Vector2<f64> {
    let mut sum = Vector2::zeros();
    let mut wsum = 0.0;
    for i in 0..NUM_LEGS {
        let w = leg_weight(&phases[i]);
        sum += feet[i] * w;
        wsum += w;
    }
    sum / wsum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_continuous_and_bounded() {
        let st = |s| LegPhase::Stance { s, elapsed: 0.0 };
        let sw = |s| LegPhase::Swing { s, elapsed: 0.0 };
        assert_eq!(leg_weight(&st(0.0)), 1.0);
        assert!((leg_weight(&st(0.7)) - 1.0).abs() < 1e-12);
        assert!((leg_weight(&st(1.0)) - 0.15).abs() < 1e-12);
        assert!((leg_weight(&sw(0.0)) - 0.15).abs() < 1e-12);
        assert!((leg_weight(&sw(0.7)) - 0.15).abs() < 1e-12);
        assert!((leg_weight(&sw(1.0)) - 1.0).abs() < 1e-12);
        let feet = [
            Vector2::new(0.5, 0.2),
            Vector2::new(0.5, -0.2),
            Vector2::new(-0.3, 0.2),
            Vector2::new(-0.3, -0.2),
        ];
        let all = [st(0.1); 4];
        assert!((desired_trunk_position(&feet, &all) - Vector2::new(0.1, 0.0)).norm() < 1e-12);
        // Leaning towards the legs that just landed.
        let mixed = [st(0.1), sw(0.2), sw(0.2), st(0.1)];
        let p = desired_trunk_position(&feet, &mixed);
        assert!(p.y > 0.0 - 1e-12 && (p.x - (0.5 + -0.3 + 0.15 * (0.5 - 0.3)) / 2.3).abs() < 1e-12);
    }
}
