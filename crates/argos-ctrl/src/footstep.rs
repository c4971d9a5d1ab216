//! The footstep planner of thesis 4.3.2, (4-13)–(4-17): the next foothold of a swing leg in its
//! hip frame, a feed-forward half-stride plus an inverted-pendulum feedback on the velocity error.

use nalgebra::Vector2;

use crate::CtrlError;

/// η of (4-16) (4.3.2: 1.2, as in the original work).
pub const DEFAULT_ETA: f64 = 1.2;

/// Foothold (x forward, y lateral) relative to the hip, in the world-aligned hip frame \[m\]:
/// r = ½ v_d Δt_st + η (v − v_d) √(h_hip / g), with v_d (4-17) the commanded and v the actual
/// horizontal trunk velocity \[m/s\], Δt_st the stance duration \[s\], h_hip the hip height above
/// the ground \[m\].
pub fn foothold(
    v_des: &Vector2<f64>,
    v: &Vector2<f64>,
    stance_duration: f64,
    hip_height: f64,
    eta: f64,
    gravity: f64,
) -> Result<Vector2<f64>, CtrlError> {
    let ok = v_des.iter().chain(v.iter()).all(|x| x.is_finite())
        && stance_duration.is_finite()
        && stance_duration > 0.0
        && hip_height.is_finite()
        && hip_height > 0.0
        && eta.is_finite()
        && gravity > 0.0;
    if !ok {
        return Err(CtrlError::Parameter(format!(
            "footstep planner inputs out of range (v_d {v_des:?}, v {v:?}, Δt_st {stance_duration}, h {hip_height})"
        )));
    }
    Ok(v_des * (0.5 * stance_duration) + (v - v_des) * (eta * (hip_height / gravity).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feed_forward_and_feedback_terms() {
        let vd = Vector2::new(0.4, 0.0);
        // At the commanded speed: half the distance travelled in a stance, ahead of the hip.
        let r = foothold(&vd, &vd, 0.5, 0.9, DEFAULT_ETA, 9.81).unwrap();
        assert!((r - Vector2::new(0.1, 0.0)).norm() < 1e-12);
        // Too fast: step further out to brake, by η (v − v_d) √(h/g).
        let r = foothold(&vd, &Vector2::new(0.6, -0.1), 0.5, 0.9, DEFAULT_ETA, 9.81).unwrap();
        let k = 1.2 * (0.9f64 / 9.81).sqrt();
        assert!((r - Vector2::new(0.1 + 0.2 * k, -0.1 * k)).norm() < 1e-12);
        assert!(foothold(&vd, &Vector2::new(f64::NAN, 0.0), 0.5, 0.9, 1.2, 9.81).is_err());
        assert!(foothold(&vd, &vd, 0.0, 0.9, 1.2, 9.81).is_err());
    }
}
