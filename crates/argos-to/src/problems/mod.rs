//! Test problems with known optima: the Hock–Schittkowski collection ([`hs`]: every smooth
//! problem of HS1–HS119), degenerate and infeasible problems with IPOPT's answers
//! ([`degenerate`]), and [`TestProblem`], the short named set used across the crate's tests
//! (Rosenbrock, 20 HS problems delegating to the collection, a degenerate and an infeasible
//! problem). Each problem is written once, generic over the number type; [`AdNlp`] turns it
//! into an [`Nlp`] with exact derivatives by forward-mode automatic differentiation
//! (num-dual: dual numbers for gradients and Jacobians, hyper-dual numbers for the Hessian of
//! the Lagrangian), dense structures.

use num_dual::{Dual64, DualNum, HyperDual64};

use crate::nlp::{EvalError, INF, Nlp};

pub mod degenerate;
pub mod hs;
mod hs_a;
mod hs_b;
mod spec;

pub use spec::{Num, Problem, Reference};

spec::registry! {
    hs_a::hs001, hs_a::hs002, hs_a::hs003, hs_a::hs004, hs_a::hs005, hs_a::hs006, hs_a::hs007,
    hs_a::hs008, hs_a::hs009, hs_a::hs010, hs_a::hs011, hs_a::hs012, hs_a::hs013, hs_a::hs014,
    hs_a::hs015, hs_a::hs016, hs_a::hs017, hs_a::hs018, hs_a::hs019, hs_a::hs020, hs_a::hs021,
    hs_a::hs022, hs_a::hs023, hs_a::hs024, hs_a::hs025, hs_a::hs026, hs_a::hs027, hs_a::hs028,
    hs_a::hs029, hs_a::hs030, hs_a::hs031, hs_a::hs032, hs_a::hs033, hs_a::hs034, hs_a::hs035,
    hs_a::hs036, hs_a::hs037, hs_a::hs038, hs_a::hs039, hs_a::hs040, hs_a::hs041, hs_a::hs042,
    hs_a::hs043, hs_a::hs044, hs_a::hs045, hs_a::hs046, hs_a::hs047, hs_a::hs048, hs_a::hs049,
    hs_a::hs050, hs_b::hs051, hs_b::hs052, hs_b::hs053, hs_b::hs054, hs_b::hs055, hs_b::hs056,
    hs_b::hs057, hs_a::hs058, hs_b::hs059, hs_b::hs060, hs_b::hs061, hs_b::hs062, hs_b::hs063,
    hs_b::hs064, hs_b::hs065, hs_b::hs066, hs_b::hs070, hs_b::hs071, hs_b::hs072, hs_b::hs073,
    hs_b::hs074, hs_b::hs075, hs_b::hs076, hs_b::hs077, hs_b::hs078, hs_b::hs079, hs_b::hs080,
    hs_b::hs081, hs_b::hs083, hs_b::hs084, hs_b::hs086, hs_b::hs093, hs_b::hs095, hs_b::hs096,
    hs_b::hs097, hs_b::hs098, hs_b::hs099, hs_b::hs100, hs_b::hs101, hs_b::hs102, hs_b::hs103,
    hs_b::hs104, hs_b::hs105, hs_b::hs106, hs_b::hs107, hs_b::hs108, hs_b::hs109, hs_b::hs110,
    hs_b::hs111, hs_b::hs112, hs_b::hs113, hs_b::hs114, hs_b::hs116, hs_b::hs117, hs_b::hs118,
    hs_b::hs119,
    degenerate::mpcc_corner, degenerate::mpcc_equality, degenerate::dependent_equalities,
    degenerate::singular_hessian, degenerate::infeasible_linear, degenerate::infeasible_box,
    degenerate::infeasible_nonconvex,
}

/// Every problem of the collections, built once, in registry order.
fn registry() -> &'static [Problem] {
    static ALL: std::sync::OnceLock<Vec<Problem>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| Id::ALL.iter().map(|&id| Problem::new(id)).collect())
}

/// The problem `id` of the registry.
fn entry(id: Id) -> &'static Problem {
    &registry()[id as usize]
}

/// Every problem of the collections ([`hs::collection`], then [`degenerate::collection`]).
pub fn all() -> Vec<Problem> {
    registry().to_vec()
}

/// The problem of the collections named `name` (any case), if there is one.
pub fn get(name: &str) -> Option<Problem> {
    registry()
        .iter()
        .find(|p| p.name().eq_ignore_ascii_case(name))
        .cloned()
}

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

    /// The optimal objective (None for the infeasible problem); the collection's for the HS
    /// problems.
    pub fn optimum(&self) -> Option<f64> {
        use TestProblem::*;
        match (self, self.hs()) {
            (_, Some(id)) => entry(id).optimum(),
            (Rosenbrock, _) => Some(0.0),
            (Degenerate, _) => Some(1.0),
            _ => None,
        }
    }
}

impl TestProblem {
    /// The collection's problem behind an HS variant.
    fn hs(&self) -> Option<Id> {
        use TestProblem::*;
        Some(match self {
            Hs001 => Id::hs001,
            Hs003 => Id::hs003,
            Hs004 => Id::hs004,
            Hs005 => Id::hs005,
            Hs006 => Id::hs006,
            Hs007 => Id::hs007,
            Hs009 => Id::hs009,
            Hs010 => Id::hs010,
            Hs011 => Id::hs011,
            Hs012 => Id::hs012,
            Hs014 => Id::hs014,
            Hs021 => Id::hs021,
            Hs028 => Id::hs028,
            Hs035 => Id::hs035,
            Hs039 => Id::hs039,
            Hs040 => Id::hs040,
            Hs043 => Id::hs043,
            Hs048 => Id::hs048,
            Hs071 => Id::hs071,
            Hs076 => Id::hs076,
            Rosenbrock | Degenerate | Infeasible => return None,
        })
    }
}

impl AdFunctions for TestProblem {
    fn n(&self) -> usize {
        match self.hs() {
            Some(id) => entry(id).n(),
            None => 2,
        }
    }

    fn m(&self) -> usize {
        use TestProblem::*;
        match (self, self.hs()) {
            (_, Some(id)) => entry(id).m(),
            (Rosenbrock, _) => 0,
            _ => 2,
        }
    }

    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        use TestProblem::*;
        if let Some(id) = self.hs() {
            return entry(id).bounds(x_l, x_u, g_l, g_u);
        }
        x_l.fill(-INF);
        x_u.fill(INF);
        match self {
            Degenerate => {
                g_l.fill(0.0);
                g_u.fill(INF);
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
        match (self, self.hs()) {
            (_, Some(id)) => entry(id).x0(),
            (Rosenbrock, _) => vec![-1.2, 1.0],
            (Degenerate, _) => vec![3.0, -1.0],
            _ => vec![0.0, 0.0],
        }
    }

    fn eval<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D], g: &mut [D]) -> D {
        use TestProblem::*;
        match (self, self.hs()) {
            (_, Some(id)) => id.eval(x, g),
            (Rosenbrock, _) => Id::hs001.eval(x, g),
            (Degenerate, _) => {
                g[0] = x[0] + x[1] - 1.0;
                g[1] = (x[0] + x[1]) * 2.0 - 2.0;
                x[0] + x[1]
            }
            _ => {
                g[0] = x[0] * x[0] + x[1] * x[1];
                g[1] = x[0] + x[1];
                x[0] * x[0] + x[1]
            }
        }
    }
}
