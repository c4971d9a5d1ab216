//! The form every problem of the collections takes: a [`Spec`] (starting point, bounds,
//! constraint rows, reference optimum) and a function generic over the number type, registered
//! under a name as a [`Problem`].

use num_dual::DualNum;

use super::AdFunctions;
use crate::nlp::INF;

/// The number types a problem is evaluated with: `f64` and num-dual's dual numbers.
pub trait Num: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> Num for D {}

/// `v` as a number of type `D` (for constants on the left of an operator).
pub(crate) fn c<D: Num>(v: f64) -> D {
    D::from(v)
}

/// What a solver should end with on a problem, from the literature and IPOPT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// A local minimum of value `optimum`, the one IPOPT reaches from the starting point;
    /// `published` is the literature's optimal value (equal to `optimum` to 1e-6 unless the
    /// problem's documentation says why not: a local minimum, or a published figure that the
    /// published data do not reproduce).
    Optimal {
        /// The value a solver should reach from the starting point.
        optimum: f64,
        /// The value published with the problem.
        published: f64,
    },
    /// No feasible point: IPOPT ends `Infeasible_Problem_Detected`.
    Infeasible,
}

/// Starting point, bounds, constraint rows and reference of one problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub(crate) x0: Vec<f64>,
    pub(crate) x_l: Vec<f64>,
    pub(crate) x_u: Vec<f64>,
    pub(crate) g_l: Vec<f64>,
    pub(crate) g_u: Vec<f64>,
    pub(crate) reference: Reference,
}

impl Spec {
    /// From `x0`, no bounds, no constraints, optimum 0.
    pub(crate) fn new(x0: &[f64]) -> Self {
        Spec {
            x0: x0.to_vec(),
            x_l: vec![-INF; x0.len()],
            x_u: vec![INF; x0.len()],
            g_l: Vec::new(),
            g_u: Vec::new(),
            reference: Reference::Optimal {
                optimum: 0.0,
                published: 0.0,
            },
        }
    }
    /// Lower bounds on x.
    pub(crate) fn lower(mut self, l: &[f64]) -> Self {
        self.x_l.copy_from_slice(l);
        self
    }
    /// Upper bounds on x.
    pub(crate) fn upper(mut self, u: &[f64]) -> Self {
        self.x_u.copy_from_slice(u);
        self
    }
    /// `k` more rows g = 0.
    pub(crate) fn eq(self, k: usize) -> Self {
        self.rows(&vec![0.0; k], &vec![0.0; k])
    }
    /// `k` more rows g ≥ 0.
    pub(crate) fn ge(self, k: usize) -> Self {
        self.rows(&vec![0.0; k], &vec![INF; k])
    }
    /// More rows lo ≤ g ≤ hi.
    pub(crate) fn rows(mut self, lo: &[f64], hi: &[f64]) -> Self {
        self.g_l.extend_from_slice(lo);
        self.g_u.extend_from_slice(hi);
        self
    }
    /// The published optimum, which IPOPT reaches from x0.
    pub(crate) fn optimum(self, f: f64) -> Self {
        self.reached(f, f)
    }
    /// The optimum IPOPT reaches from x0 and, apart, the published one (the problem's
    /// documentation says why they differ).
    pub(crate) fn reached(mut self, optimum: f64, published: f64) -> Self {
        self.reference = Reference::Optimal { optimum, published };
        self
    }
    /// No feasible point.
    pub(crate) fn infeasible(mut self) -> Self {
        self.reference = Reference::Infeasible;
        self
    }
}

/// One problem: its data and its functions.
pub(crate) trait Def {
    /// Starting point, bounds, rows, reference.
    fn spec() -> Spec;
    /// f(x), and g(x) into `g`.
    fn eval<D: Num>(x: &[D], g: &mut [D]) -> D;
}

/// Declares a problem: a unit type implementing [`Def`], `$spec` its data, `$body` its
/// functions (the objective's value; rows written into `$g`).
macro_rules! problem {
    ($(#[$doc:meta])* $name:ident, $spec:expr, |$x:ident, $g:ident| $body:expr) => {
        $(#[$doc])*
        #[allow(non_camel_case_types)]
        pub(crate) struct $name;
        impl $crate::problems::spec::Def for $name {
            fn spec() -> $crate::problems::spec::Spec {
                $spec
            }
            #[allow(unused_variables)]
            fn eval<D: $crate::problems::spec::Num>($x: &[D], $g: &mut [D]) -> D {
                $body
            }
        }
    };
}
pub(crate) use problem;

/// Declares the registry of every problem: the enum [`Id`] with one variant per problem,
/// dispatching to its [`Def`].
macro_rules! registry {
    ($($module:ident :: $name:ident),* $(,)?) => {
        /// Every problem of the collections.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(non_camel_case_types)]
        pub(crate) enum Id {
            $(
                #[allow(missing_docs)]
                $name
            ),*
        }
        impl Id {
            /// Every problem, in registry order.
            pub(crate) const ALL: &'static [Id] = &[$(Id::$name),*];
            /// The problem's name (its type's).
            pub(crate) fn name(self) -> &'static str {
                match self {
                    $(Id::$name => stringify!($name)),*
                }
            }
            pub(crate) fn spec(self) -> $crate::problems::spec::Spec {
                use $crate::problems::spec::Def;
                match self {
                    $(Id::$name => $module::$name::spec()),*
                }
            }
            pub(crate) fn eval<D: $crate::problems::spec::Num>(self, x: &[D], g: &mut [D]) -> D {
                use $crate::problems::spec::Def;
                match self {
                    $(Id::$name => $module::$name::eval(x, g)),*
                }
            }
        }
    };
}
pub(crate) use registry;

/// A problem of the collections under its name, with its data.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    id: super::Id,
    spec: Spec,
}

impl Problem {
    pub(crate) fn new(id: super::Id) -> Self {
        Problem {
            id,
            spec: id.spec(),
        }
    }
    /// The name ("hs071", "mpcc_corner", …).
    pub fn name(&self) -> &'static str {
        self.id.name()
    }
    /// What a solver should end with.
    pub fn reference(&self) -> Reference {
        self.spec.reference
    }
    /// The optimum a solver should reach from the starting point (None: infeasible).
    pub fn optimum(&self) -> Option<f64> {
        match self.spec.reference {
            Reference::Optimal { optimum, .. } => Some(optimum),
            Reference::Infeasible => None,
        }
    }
}

impl AdFunctions for Problem {
    fn n(&self) -> usize {
        self.spec.x0.len()
    }
    fn m(&self) -> usize {
        self.spec.g_l.len()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.copy_from_slice(&self.spec.x_l);
        x_u.copy_from_slice(&self.spec.x_u);
        g_l.copy_from_slice(&self.spec.g_l);
        g_u.copy_from_slice(&self.spec.g_u);
    }
    fn x0(&self) -> Vec<f64> {
        self.spec.x0.clone()
    }
    fn eval<D: DualNum<Primitive = f64> + Copy>(&self, x: &[D], g: &mut [D]) -> D {
        self.id.eval(x, g)
    }
}
