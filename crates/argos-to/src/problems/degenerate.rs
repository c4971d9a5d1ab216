//! Degenerate and infeasible problems beside the Hock–Schittkowski collection, each with
//! IPOPT's answer (IPOPT through CasADi, tol 1e-8, from the same start) as its reference,
//! under its name (each problem's notes are its documentation in the source):
//!
//! - complementarity: "mpcc_corner" (x₁, x₂ ≥ 0, x₁x₂ ≤ 0: no constraint qualification
//!   holds at any feasible point; at the solution the multipliers form an unbounded set) and
//!   "mpcc_equality" (x₁x₂ = 0, its Jacobian vanishes at the origin);
//! - "dependent_equalities": three consistent equalities of rank two (LICQ fails
//!   everywhere, the multipliers are not unique);
//! - "singular_hessian": a quartic whose Hessian vanishes at the solution (no second-order
//!   sufficiency; convergence is linear at best);
//! - infeasible: "infeasible_linear" (two parallel half-planes that do not meet),
//!   "infeasible_box" (a linear equality that misses the bound box) and
//!   "infeasible_nonconvex" (a parabola and a line that do not meet: two nonconvex
//!   equalities).

use super::Problem;
use super::spec::{Spec, problem};
use crate::nlp::INF;

problem!(
    /// min (x₁ − 1)² + (x₂ − 2)² s.t. x ≥ 0, x₁x₂ ≤ 0 (the feasible set: the two half-axes);
    /// the minimum is 1 at (0, 2) (the other local minimum, 4 at (1, 0)).
    mpcc_corner,
    Spec::new(&[0.5, 1.0])
        .lower(&[0.0, 0.0])
        .rows(&[-INF], &[0.0])
        .optimum(1.0),
    |x, g| {
        g[0] = x[0] * x[1];
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2)
    }
);
problem!(
    /// min (x₁ − 1)² + (x₂ − 2)² s.t. x₁x₂ = 0, from (2, 0.5): the minimum is 1 at (0, 2) (the
    /// other local minimum, 4 at (1, 0)), which IPOPT reaches.
    mpcc_equality,
    Spec::new(&[2.0, 0.5]).eq(1).optimum(1.0),
    |x, g| {
        g[0] = x[0] * x[1];
        (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2)
    }
);
problem!(
    /// min |x|² s.t. x₁ + x₂ + x₃ = 3, 2x₁ + 2x₂ + 2x₃ = 6, x₁ − x₂ = 0: f* = 3 at (1, 1, 1).
    dependent_equalities,
    Spec::new(&[3.0, 0.0, -1.0]).eq(3).optimum(3.0),
    |x, g| {
        g[0] = x[0] + x[1] + x[2] - 3.0;
        g[1] = (x[0] + x[1] + x[2]) * 2.0 - 6.0;
        g[2] = x[0] - x[1];
        x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
    }
);
problem!(
    /// min (x₁ − 1)⁴ + (x₂ − 2)⁴ s.t. x₁ + x₂ = 3: f* = 0 at (1, 2), where the Hessian of the
    /// Lagrangian is zero.
    singular_hessian,
    Spec::new(&[3.0, -1.0]).eq(1).optimum(0.0),
    |x, g| {
        g[0] = x[0] + x[1] - 3.0;
        (x[0] - 1.0).powi(4) + (x[1] - 2.0).powi(4)
    }
);
problem!(
    /// x₁ + x₂ ≥ 2 and x₁ + x₂ ≤ 1: no feasible point (linear).
    infeasible_linear,
    Spec::new(&[0.0, 0.0])
        .rows(&[2.0, -INF], &[INF, 1.0])
        .infeasible(),
    |x, g| {
        g[0] = x[0] + x[1];
        g[1] = x[0] + x[1];
        x[0] * x[0] + x[1] * x[1]
    }
);
problem!(
    /// 0 ≤ x ≤ 1 and x₁ + x₂ = 3: no feasible point (a linear equality outside the box).
    infeasible_box,
    Spec::new(&[0.5, 0.5])
        .lower(&[0.0, 0.0])
        .upper(&[1.0, 1.0])
        .eq(1)
        .infeasible(),
    |x, g| {
        g[0] = x[0] + x[1] - 3.0;
        x[0] - x[1]
    }
);
problem!(
    /// x₂ = x₁² and x₂ = x₁ − 1: no feasible point (x₁² − x₁ + 1 > 0; nonconvex equalities).
    infeasible_nonconvex,
    Spec::new(&[1.0, 1.0]).eq(2).infeasible(),
    |x, g| {
        g[0] = x[1] - x[0] * x[0];
        g[1] = x[1] - x[0] + 1.0;
        x[0] * x[0] + x[1] * x[1]
    }
);

/// Every problem of this module, in the order above.
pub fn collection() -> Vec<Problem> {
    super::all()
        .into_iter()
        .filter(|p| !p.name().starts_with("hs"))
        .collect()
}
