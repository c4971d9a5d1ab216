//! Test problems with known optima: Hock–Schittkowski problems (W. Hock, K. Schittkowski, *Test
//! Examples for Nonlinear Programming Codes*, 1981; optima from there), Rosenbrock, an
//! infeasible and a degenerate problem. Each is written once, generic over the number type;
//! [`AdNlp`] turns it into an [`Nlp`] with exact derivatives by forward-mode automatic
//! differentiation (num-dual: dual numbers for gradients and Jacobians, hyper-dual numbers for
//! the Hessian of the Lagrangian), dense structures.

use num_dual::{Dual64, DualNum, HyperDual64};

use crate::nlp::{EvalError, INF, Nlp};

/// A problem written once for any number type.
pub trait AdFunctions {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Number of constraints.
    fn m(&self) -> usize;
    /// Variable and constraint bounds.
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]);
    /// Starting point.
    fn x0(&self) -> Vec<f64>;
    /// f(x), and g(x) into `g`.
    fn eval<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D], g: &mut [D]) -> D;
}

/// An [`AdFunctions`] problem as an [`Nlp`] with dense AD derivatives.
pub struct AdNlp<P>(pub P);

impl<P: AdFunctions> Nlp for AdNlp<P> {
    fn num_variables(&self) -> usize {
        self.0.n()
    }
    fn num_constraints(&self) -> usize {
        self.0.m()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        self.0.bounds(x_l, x_u, g_l, g_u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.0.x0())
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let mut g = vec![0.0; self.0.m()];
        Ok(self.0.eval(x, &mut g))
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let mut g = vec![Dual64::from(0.0); self.0.m()];
        for j in 0..x.len() {
            let xd: Vec<Dual64> = (0..x.len())
                .map(|k| Dual64::new(x[k], if k == j { 1.0 } else { 0.0 }))
                .collect();
            grad[j] = self.0.eval(&xd, &mut g).eps;
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.0.eval(x, g);
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.0.n();
        (0..self.0.m())
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let (n, m) = (self.0.n(), self.0.m());
        let mut g = vec![Dual64::from(0.0); m];
        for j in 0..n {
            let xd: Vec<Dual64> = (0..n)
                .map(|k| Dual64::new(x[k], if k == j { 1.0 } else { 0.0 }))
                .collect();
            self.0.eval(&xd, &mut g);
            for r in 0..m {
                values[r * n + j] = g[r].eps;
            }
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.0.n();
        (0..n).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let (n, m) = (self.0.n(), self.0.m());
        let mut g = vec![HyperDual64::from(0.0); m];
        let mut k = 0;
        for r in 0..n {
            for c in 0..=r {
                let xd: Vec<HyperDual64> = (0..n)
                    .map(|i| {
                        HyperDual64::new(
                            x[i],
                            if i == r { 1.0 } else { 0.0 },
                            if i == c { 1.0 } else { 0.0 },
                            0.0,
                        )
                    })
                    .collect();
                let f = self.0.eval(&xd, &mut g);
                let mut h = obj_factor * f.eps1eps2;
                for i in 0..m {
                    h += lambda[i] * g[i].eps1eps2;
                }
                values[k] = h;
                k += 1;
            }
        }
        Ok(())
    }
}

/// A named test problem with its known optimal objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TestProblem {
    /// Rosenbrock's function from (−1.2, 1), unconstrained; f* = 0.
    Rosenbrock,
    /// HS1: Rosenbrock with x₂ ≥ −1.5; f* = 0.
    Hs001,
    /// HS3: f* = 0.
    Hs003,
    /// HS4: f* = 8/3.
    Hs004,
    /// HS5: f* = −√3/2 − π/3.
    Hs005,
    /// HS6: f* = 0.
    Hs006,
    /// HS7: f* = −√3.
    Hs007,
    /// HS9: f* = −0.5.
    Hs009,
    /// HS10: f* = −1.
    Hs010,
    /// HS11: f* = −8.498464223.
    Hs011,
    /// HS12: f* = −30.
    Hs012,
    /// HS14: f* = 9 − 2.875 √7.
    Hs014,
    /// HS21, from an infeasible start: f* = −99.96.
    Hs021,
    /// HS28: f* = 0.
    Hs028,
    /// HS35: f* = 1/9.
    Hs035,
    /// HS39: f* = −1.
    Hs039,
    /// HS40: f* = −0.25.
    Hs040,
    /// HS43: f* = −44.
    Hs043,
    /// HS48: f* = 0.
    Hs048,
    /// HS71: f* = 17.0140173.
    Hs071,
    /// HS76: f* = −4.681818181.
    Hs076,
    /// min x₁ + x₂ s.t. x₁ + x₂ ≥ 1 and 2x₁ + 2x₂ ≥ 2: both constraints active and linearly
    /// dependent at the optimum (multipliers not unique; LICQ fails); f* = 1.
    Degenerate,
    /// x₁² + x₂² ≤ 1 and x₁ + x₂ ≥ 3: no feasible point.
    Infeasible,
}

impl TestProblem {
    /// Every problem with a known optimum.
    pub const SOLVABLE: [TestProblem; 22] = [
        TestProblem::Rosenbrock,
        TestProblem::Hs001,
        TestProblem::Hs003,
        TestProblem::Hs004,
        TestProblem::Hs005,
        TestProblem::Hs006,
        TestProblem::Hs007,
        TestProblem::Hs009,
        TestProblem::Hs010,
        TestProblem::Hs011,
        TestProblem::Hs012,
        TestProblem::Hs014,
        TestProblem::Hs021,
        TestProblem::Hs028,
        TestProblem::Hs035,
        TestProblem::Hs039,
        TestProblem::Hs040,
        TestProblem::Hs043,
        TestProblem::Hs048,
        TestProblem::Hs071,
        TestProblem::Hs076,
        TestProblem::Degenerate,
    ];

    /// The optimal objective (None for the infeasible problem).
    pub fn optimum(&self) -> Option<f64> {
        use TestProblem::*;
        Some(match self {
            Rosenbrock | Hs001 | Hs003 | Hs006 | Hs028 | Hs048 => 0.0,
            Hs004 => 8.0 / 3.0,
            Hs005 => -(3f64.sqrt()) / 2.0 - std::f64::consts::PI / 3.0,
            Hs007 => -(3f64.sqrt()),
            Hs009 => -0.5,
            Hs010 => -1.0,
            Hs011 => -8.498464223,
            Hs012 => -30.0,
            Hs014 => 9.0 - 2.875 * 7f64.sqrt(),
            Hs021 => -99.96,
            Hs035 => 1.0 / 9.0,
            Hs039 => -1.0,
            Hs040 => -0.25,
            Hs043 => -44.0,
            Hs071 => 17.014017289,
            Hs076 => -4.681818181,
            Degenerate => 1.0,
            Infeasible => return None,
        })
    }
}

impl AdFunctions for TestProblem {
    fn n(&self) -> usize {
        use TestProblem::*;
        match self {
            Rosenbrock | Hs001 | Hs003 | Hs004 | Hs005 | Hs006 | Hs007 | Hs009 | Hs010 | Hs011
            | Hs012 | Hs014 | Hs021 | Degenerate | Infeasible => 2,
            Hs028 | Hs035 => 3,
            Hs039 | Hs040 | Hs043 | Hs071 | Hs076 => 4,
            Hs048 => 5,
        }
    }

    fn m(&self) -> usize {
        use TestProblem::*;
        match self {
            Rosenbrock | Hs001 | Hs003 | Hs004 | Hs005 => 0,
            Hs006 | Hs007 | Hs009 | Hs010 | Hs011 | Hs012 | Hs021 | Hs028 | Hs035 => 1,
            Hs014 | Hs039 | Hs048 | Hs071 | Degenerate | Infeasible => 2,
            Hs040 | Hs043 | Hs076 => 3,
        }
    }

    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        use TestProblem::*;
        x_l.fill(-INF);
        x_u.fill(INF);
        // Default: equality constraints g = 0; "≥ 0" rows set below.
        g_l.fill(0.0);
        g_u.fill(0.0);
        let ge0 = |g_u: &mut [f64]| g_u.fill(INF);
        match self {
            Hs001 => x_l[1] = -1.5,
            Hs003 => x_l[1] = 0.0,
            Hs004 => {
                x_l[0] = 1.0;
                x_l[1] = 0.0;
            }
            Hs005 => {
                (x_l[0], x_u[0], x_l[1], x_u[1]) = (-1.5, 4.0, -3.0, 3.0);
            }
            Hs010 | Hs011 | Hs012 | Hs043 | Degenerate => ge0(g_u),
            Hs014 => g_u[1] = INF,
            Hs021 => {
                ge0(g_u);
                (x_l[0], x_u[0], x_l[1], x_u[1]) = (2.0, 50.0, -50.0, 50.0);
            }
            Hs035 | Hs076 => {
                ge0(g_u);
                x_l.fill(0.0);
            }
            Hs071 => {
                x_l.fill(1.0);
                x_u.fill(5.0);
                g_l[0] = 25.0;
                g_u[0] = INF;
                g_l[1] = 40.0;
                g_u[1] = 40.0;
            }
            Infeasible => {
                (g_l[0], g_u[0]) = (-INF, 1.0);
                (g_l[1], g_u[1]) = (3.0, INF);
            }
            _ => {}
        }
    }

    fn x0(&self) -> Vec<f64> {
        use TestProblem::*;
        match self {
            Rosenbrock | Hs006 => vec![-1.2, 1.0],
            Hs001 => vec![-2.0, 1.0],
            Hs003 => vec![10.0, 1.0],
            Hs004 => vec![1.125, 0.125],
            Hs005 | Hs009 | Hs012 => vec![0.0, 0.0],
            Hs007 | Hs014 => vec![2.0, 2.0],
            Hs010 => vec![-10.0, 10.0],
            Hs011 => vec![4.9, 0.1],
            Hs021 => vec![-1.0, -1.0],
            Hs028 => vec![-4.0, 1.0, 1.0],
            Hs035 => vec![0.5, 0.5, 0.5],
            Hs039 => vec![2.0; 4],
            Hs040 => vec![0.8; 4],
            Hs043 => vec![0.0; 4],
            Hs048 => vec![3.0, 5.0, -3.0, 2.0, -2.0],
            Hs071 => vec![1.0, 5.0, 5.0, 1.0],
            Hs076 => vec![0.5; 4],
            Degenerate => vec![3.0, -1.0],
            Infeasible => vec![0.0, 0.0],
        }
    }

    fn eval<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D], g: &mut [D]) -> D {
        use TestProblem::*;
        let c = D::from;
        match self {
            Rosenbrock | Hs001 => (x[1] - x[0] * x[0]).powi(2) * 100.0 + (c(1.0) - x[0]).powi(2),
            Hs003 => x[1] + (x[1] - x[0]).powi(2) * 1e-5,
            Hs004 => (x[0] + 1.0).powi(3) / 3.0 + x[1],
            Hs005 => (x[0] + x[1]).sin() + (x[0] - x[1]).powi(2) - x[0] * 1.5 + x[1] * 2.5 + 1.0,
            Hs006 => {
                g[0] = (x[1] - x[0] * x[0]) * 10.0;
                (c(1.0) - x[0]).powi(2)
            }
            Hs007 => {
                g[0] = (x[0] * x[0] + 1.0).powi(2) + x[1] * x[1] - 4.0;
                (x[0] * x[0] + 1.0).ln() - x[1]
            }
            Hs009 => {
                g[0] = x[0] * 4.0 - x[1] * 3.0;
                let pi = std::f64::consts::PI;
                (x[0] * (pi / 12.0)).sin() * (x[1] * (pi / 16.0)).cos()
            }
            Hs010 => {
                g[0] = x[0] * x[0] * -3.0 + x[0] * x[1] * 2.0 - x[1] * x[1] + 1.0;
                x[0] - x[1]
            }
            Hs011 => {
                g[0] = -x[0] * x[0] + x[1];
                (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0
            }
            Hs012 => {
                g[0] = c(25.0) - x[0] * x[0] * 4.0 - x[1] * x[1];
                x[0] * x[0] * 0.5 + x[1] * x[1] - x[0] * x[1] - x[0] * 7.0 - x[1] * 7.0
            }
            Hs014 => {
                g[0] = x[0] - x[1] * 2.0 + 1.0;
                g[1] = -x[0] * x[0] / 4.0 - x[1] * x[1] + 1.0;
                (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)
            }
            Hs021 => {
                g[0] = x[0] * 10.0 - x[1] - 10.0;
                x[0] * x[0] * 0.01 + x[1] * x[1] - 100.0
            }
            Hs028 => {
                g[0] = x[0] + x[1] * 2.0 + x[2] * 3.0 - 1.0;
                (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2)
            }
            Hs035 => {
                g[0] = c(3.0) - x[0] - x[1] - x[2] * 2.0;
                c(9.0) - x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
                    + x[0] * x[0] * 2.0
                    + x[1] * x[1] * 2.0
                    + x[2] * x[2]
                    + x[0] * x[1] * 2.0
                    + x[0] * x[2] * 2.0
            }
            Hs039 => {
                g[0] = x[1] - x[0].powi(3) - x[2] * x[2];
                g[1] = x[0] * x[0] - x[1] - x[3] * x[3];
                -x[0]
            }
            Hs040 => {
                g[0] = x[0].powi(3) + x[1] * x[1] - 1.0;
                g[1] = x[0] * x[0] * x[3] - x[2];
                g[2] = x[3] * x[3] - x[1];
                -(x[0] * x[1] * x[2] * x[3])
            }
            Hs043 => {
                let sq = |v: D| v * v;
                g[0] =
                    c(8.0) - sq(x[0]) - sq(x[1]) - sq(x[2]) - sq(x[3]) - x[0] + x[1] - x[2] + x[3];
                g[1] =
                    c(10.0) - sq(x[0]) - sq(x[1]) * 2.0 - sq(x[2]) - sq(x[3]) * 2.0 + x[0] + x[3];
                g[2] = c(5.0) - sq(x[0]) * 2.0 - sq(x[1]) - sq(x[2]) - x[0] * 2.0 + x[1] + x[3];
                sq(x[0]) + sq(x[1]) + sq(x[2]) * 2.0 + sq(x[3])
                    - x[0] * 5.0
                    - x[1] * 5.0
                    - x[2] * 21.0
                    + x[3] * 7.0
            }
            Hs048 => {
                g[0] = x[0] + x[1] + x[2] + x[3] + x[4] - 5.0;
                g[1] = x[2] - (x[3] + x[4]) * 2.0 + 3.0;
                (x[0] - 1.0).powi(2) + (x[1] - x[2]).powi(2) + (x[3] - x[4]).powi(2)
            }
            Hs071 => {
                g[0] = x[0] * x[1] * x[2] * x[3];
                g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
                x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
            }
            Hs076 => {
                g[0] = c(5.0) - x[0] - x[1] * 2.0 - x[2] - x[3];
                g[1] = c(4.0) - x[0] * 3.0 - x[1] - x[2] * 2.0 + x[3];
                g[2] = x[1] + x[2] * 4.0 - 1.5;
                x[0] * x[0] + x[1] * x[1] * 0.5 + x[2] * x[2] + x[3] * x[3] * 0.5 - x[0] * x[2]
                    + x[2] * x[3]
                    - x[0]
                    - x[1] * 3.0
                    + x[2]
                    - x[3]
            }
            Degenerate => {
                g[0] = x[0] + x[1] - 1.0;
                g[1] = (x[0] + x[1]) * 2.0 - 2.0;
                x[0] + x[1]
            }
            Infeasible => {
                g[0] = x[0] * x[0] + x[1] * x[1];
                g[1] = x[0] + x[1];
                x[0] * x[0] + x[1]
            }
        }
    }
}
