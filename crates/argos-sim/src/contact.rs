//! Compliant foot–ground forces of section 2.5.2: the normal spring-damper (2-40) and friction,
//! either the stable stick-slip spring (default) or the thesis's regularised law (2-42)–(2-43).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::config::{ContactConfig, FrictionModel};
use crate::terrain::ContactGeometry;

/// Friction memory of one foot: the tangential deflection of the stick spring.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FootContactState {
    /// Tangential deflection of the stick spring, world frame \[m\] (foot − anchor).
    pub deflection: Vector3<f64>,
    /// Whether the foot touched the ground at the last evaluation.
    pub in_contact: bool,
    /// Whether the foot was sliding (friction at its cap) at the last evaluation.
    pub sliding: bool,
}

/// The force on one foot at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FootForce {
    /// Ground reaction on the foot, world frame \[N\].
    pub force: Vector3<f64>,
    /// Point of application (deepest point of the foot sphere) \[m\].
    pub point: Vector3<f64>,
    /// Normal force magnitude F_N \[N\].
    pub normal_force: f64,
    /// Penetration depth \[m\] (0 without contact).
    pub depth: f64,
    /// Surface normal (zero without contact).
    pub normal: Vector3<f64>,
}

/// The thesis's friction coefficient (2-43) as a continuous function of the slip speed: linear
/// up to μs at v_th, then down to μk at 1.5 v_th, μk beyond. (The middle branch is printed as
/// μs − v (μs − μk)/(0.5 v_th), which jumps at v_th; the continuous reading
/// μs − (v − v_th)(μs − μk)/(0.5 v_th) is the law the Simscape block implements.)
pub fn regularized_mu(cfg: &ContactConfig, v: f64) -> f64 {
    let (ms, mk, vt) = (cfg.mu_static, cfg.mu_kinetic, cfg.velocity_threshold);
    if v < vt {
        v * ms / vt
    } else if v <= 1.5 * vt {
        ms - (v - vt) * (ms - mk) / (0.5 * vt)
    } else {
        mk
    }
}

/// Contact force on a foot with geometry `geom` (None: no contact) whose contact point moves
/// with `velocity` (world), updating the friction memory over the physics step `dt`.
pub fn foot_force(
    cfg: &ContactConfig,
    geom: Option<ContactGeometry>,
    velocity: &Vector3<f64>,
    state: &mut FootContactState,
    dt: f64,
) -> FootForce {
    let Some(g) = geom else {
        *state = FootContactState::default();
        return FootForce::default();
    };
    let n = g.normal;
    let v_n = velocity.dot(&n);
    let v_pen = -v_n; // > 0 while the foot sinks in.
    let mut f_n = cfg.stiffness * g.depth;
    if v_pen > 0.0 || cfg.damp_on_rebound {
        f_n += cfg.damping * v_pen;
    }
    let f_n = f_n.max(0.0);
    let v_t = velocity - n * v_n;
    let (f_t, sliding) = match cfg.friction {
        FrictionModel::StickSlipSpring { stiffness, damping } => {
            if !state.in_contact {
                state.deflection = Vector3::zeros();
            }
            let mut d = state.deflection + v_t * dt;
            d -= n * d.dot(&n);
            let trial = -d * stiffness - v_t * damping;
            let cap = cfg.mu_static * f_n;
            if trial.norm() <= cap {
                state.deflection = d;
                (trial, false)
            } else {
                // Slide at μk F_N along the trial direction; the anchor follows the foot.
                let dir = trial / trial.norm().max(1e-300);
                let f = dir * (cfg.mu_kinetic * f_n);
                state.deflection = -f / stiffness;
                (f, true)
            }
        }
        FrictionModel::Regularized => {
            let speed = v_t.norm();
            if speed > 0.0 {
                let mu = regularized_mu(cfg, speed);
                (-v_t * (mu * f_n / speed), speed > cfg.velocity_threshold)
            } else {
                (Vector3::zeros(), false)
            }
        }
    };
    state.in_contact = true;
    state.sliding = sliding;
    FootForce {
        force: n * f_n + f_t,
        point: g.point,
        normal_force: f_n,
        depth: g.depth,
        normal: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom(depth: f64) -> Option<ContactGeometry> {
        Some(ContactGeometry {
            depth,
            normal: Vector3::z(),
            point: Vector3::zeros(),
        })
    }

    #[test]
    fn normal_force_is_2_40() {
        let cfg = ContactConfig::default();
        let mut s = FootContactState::default();
        // Sinking at 0.1 m/s, 1 cm deep: k d + b v.
        let f = foot_force(
            &cfg,
            geom(0.01),
            &Vector3::new(0.0, 0.0, -0.1),
            &mut s,
            1e-3,
        );
        assert!((f.normal_force - (1e4 * 0.01 + 5e2 * 0.1)).abs() < 1e-9);
        // Rising: no damping.
        let f = foot_force(&cfg, geom(0.01), &Vector3::new(0.0, 0.0, 0.1), &mut s, 1e-3);
        assert!((f.normal_force - 1e4 * 0.01).abs() < 1e-9);
        // Leaving the ground resets the friction memory.
        let f = foot_force(&cfg, None, &Vector3::zeros(), &mut s, 1e-3);
        assert_eq!(f.force, Vector3::zeros());
        assert!(!s.in_contact);
    }

    #[test]
    fn stick_spring_holds_then_slides_at_mu_k() {
        let cfg = ContactConfig::default();
        let mut s = FootContactState::default();
        let dt = 1e-3;
        // Creep at 1 mm/s for 10 ms: the spring deflects 10 µm and holds.
        let mut f = FootForce::default();
        for _ in 0..10 {
            f = foot_force(&cfg, geom(0.02), &Vector3::new(1e-3, 0.0, 0.0), &mut s, dt);
        }
        assert!(!s.sliding);
        assert!((s.deflection.x - 1e-5).abs() < 1e-12);
        assert!(
            (f.force.x - (-1e4 * 1e-5 - 2e2 * 1e-3)).abs() < 1e-9,
            "{}",
            f.force.x
        );
        // Fast slip: friction capped at μk F_N, opposing the motion.
        let f = foot_force(&cfg, geom(0.02), &Vector3::new(1.0, 0.0, 0.0), &mut s, dt);
        assert!(s.sliding);
        assert!((f.force.x + 0.88 * f.normal_force).abs() < 1e-9);
    }

    #[test]
    fn regularized_law_is_continuous() {
        let cfg = ContactConfig::default();
        let vt = cfg.velocity_threshold;
        assert!((regularized_mu(&cfg, vt) - 0.9).abs() < 1e-12);
        assert!((regularized_mu(&cfg, vt * (1.0 - 1e-9)) - 0.9).abs() < 1e-6);
        assert!((regularized_mu(&cfg, 1.5 * vt) - 0.88).abs() < 1e-12);
        assert_eq!(regularized_mu(&cfg, 1.0), 0.88);
        let mut s = FootContactState::default();
        let cfg = ContactConfig {
            friction: FrictionModel::Regularized,
            ..cfg
        };
        let f = foot_force(
            &cfg,
            geom(0.01),
            &Vector3::new(0.0, -0.5, 0.0),
            &mut s,
            1e-3,
        );
        assert!((f.force.y - 0.88 * f.normal_force).abs() < 1e-9);
    }
}
