//! Forward-mode automatic differentiation for the elements of a sparse NLP.
//!
//! [`Scalar`] is the number type every element, dynamics and cost of argos-to is written
//! over: `f64` for values, [`First`] for a value and its gradient, [`Second`] for a value, its
//! gradient and its Hessian, all with respect to the `N` variables of one element. They are
//! plain `Copy` structs on the stack, with the Hessian's lower triangle only, so that one pass
//! over an element costs a few hundred flops and no copies beyond them. (num-dual's
//! `Dual2SVec64<N>` keeps its derivatives in `Option`al nalgebra matrices: on the trot and the
//! two-link problems about half of its time went into moving them.) num-dual's `Dual64` and
//! `HyperDual64` are [`Scalar`]s too: elements wider than
//! [`crate::elements::MAX_ONE_PASS`] and the single-shooting rollout use them.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_dual::{Dual64, DualNum, HyperDual64};

/// A real number type for generic element code: `f64`, or a forward-mode dual number.
pub trait Scalar:
    Copy
    + Debug
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + AddAssign<f64>
    + SubAssign<f64>
    + MulAssign<f64>
    + DivAssign<f64>
{
    /// The value (real part).
    fn re(&self) -> f64;
    /// sin x.
    fn sin(self) -> Self;
    /// cos x.
    fn cos(self) -> Self;
    /// eˣ.
    fn exp(self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// 1/x.
    fn recip(self) -> Self;
    /// xⁿ.
    fn powi(self, n: i32) -> Self;
}

impl Scalar for f64 {
    fn re(&self) -> f64 {
        *self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn recip(self) -> Self {
        f64::recip(self)
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
}

macro_rules! num_dual_scalar {
    ($($t:ty),*) => {$(
        impl Scalar for $t {
            fn re(&self) -> f64 {
                num_dual::DualStruct::re(self)
            }
            fn sin(self) -> Self {
                DualNum::sin(&self)
            }
            fn cos(self) -> Self {
                DualNum::cos(&self)
            }
            fn exp(self) -> Self {
                DualNum::exp(&self)
            }
            fn sqrt(self) -> Self {
                DualNum::sqrt(&self)
            }
            fn recip(self) -> Self {
                DualNum::recip(&self)
            }
            fn powi(self, n: i32) -> Self {
                DualNum::powi(&self, n)
            }
        }
    )*};
}

num_dual_scalar!(Dual64, HyperDual64);

/// A value and its gradient with respect to `N` variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct First<const N: usize> {
    /// The value.
    pub re: f64,
    /// The gradient.
    pub g: [f64; N],
}

/// A value, its gradient and its Hessian with respect to `N` variables; only the lower
/// triangle `h[i][j]`, `j ≤ i`, is computed (the upper one stays zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Second<const N: usize> {
    /// The value.
    pub re: f64,
    /// The gradient.
    pub g: [f64; N],
    /// The Hessian's lower triangle.
    pub h: [[f64; N]; N],
}

impl<const N: usize> First<N> {
    /// Variable `i` of `N` with value `re` (gradient eᵢ).
    pub fn variable(re: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        First { re, g }
    }

    /// f(self) from f, f′ at the value.
    #[inline(always)]
    fn chain(self, f: f64, d1: f64) -> Self {
        let mut g = self.g;
        g.iter_mut().for_each(|v| *v *= d1);
        First { re: f, g }
    }
}

impl<const N: usize> Second<N> {
    /// Variable `i` of `N` with value `re` (gradient eᵢ, Hessian 0).
    pub fn variable(re: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Second {
            re,
            g,
            h: [[0.0; N]; N],
        }
    }

    /// f(self) from f, f′, f″ at the value: ∇f = f′ ∇x, ∇²f = f′ ∇²x + f″ ∇x ∇xᵀ.
    #[inline(always)]
    fn chain(self, f: f64, d1: f64, d2: f64) -> Self {
        let mut out = self;
        out.re = f;
        for i in 0..N {
            let gi = d2 * self.g[i];
            for j in 0..=i {
                out.h[i][j] = d1 * self.h[i][j] + gi * self.g[j];
            }
            out.g[i] = d1 * self.g[i];
        }
        out
    }

    /// The full symmetric Hessian entry (i, j).
    pub fn hessian(&self, i: usize, j: usize) -> f64 {
        if j <= i { self.h[i][j] } else { self.h[j][i] }
    }
}

/// `a op= b` as `a = a op b`, for b of the type and for f64.
macro_rules! assign {
    ($t:ident, $tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for $t<N> {
            #[inline(always)]
            fn $f(&mut self, b: Self) {
                *self = *self $op b;
            }
        }
        impl<const N: usize> $tr<f64> for $t<N> {
            #[inline(always)]
            fn $f(&mut self, b: f64) {
                *self = *self $op b;
            }
        }
    };
}

macro_rules! common {
    ($t:ident) => {
        impl<const N: usize> From<f64> for $t<N> {
            fn from(re: f64) -> Self {
                let mut z = <Self as Zero>::zero();
                z.re = re;
                z
            }
        }
        impl<const N: usize> Add<f64> for $t<N> {
            type Output = Self;
            #[inline(always)]
            fn add(mut self, b: f64) -> Self {
                self.re += b;
                self
            }
        }
        impl<const N: usize> Sub<f64> for $t<N> {
            type Output = Self;
            #[inline(always)]
            fn sub(mut self, b: f64) -> Self {
                self.re -= b;
                self
            }
        }
        impl<const N: usize> Div<f64> for $t<N> {
            type Output = Self;
            #[inline(always)]
            #[allow(clippy::suspicious_arithmetic_impl)]
            fn div(self, b: f64) -> Self {
                self * (1.0 / b)
            }
        }
        impl<const N: usize> Div for $t<N> {
            type Output = Self;
            /// a / b = a · (1/b).
            #[inline(always)]
            #[allow(clippy::suspicious_arithmetic_impl)]
            fn div(self, b: Self) -> Self {
                self * b.recip()
            }
        }
        assign!($t, AddAssign, add_assign, +);
        assign!($t, SubAssign, sub_assign, -);
        assign!($t, MulAssign, mul_assign, *);
        assign!($t, DivAssign, div_assign, /);
        impl<const N: usize> Scalar for $t<N> {
            fn re(&self) -> f64 {
                self.re
            }
            fn sin(self) -> Self {
                let (s, c) = self.re.sin_cos();
                self.chain2(s, c, -s)
            }
            fn cos(self) -> Self {
                let (s, c) = self.re.sin_cos();
                self.chain2(c, -s, -c)
            }
            fn exp(self) -> Self {
                let e = self.re.exp();
                self.chain2(e, e, e)
            }
            fn sqrt(self) -> Self {
                let s = self.re.sqrt();
                self.chain2(s, 0.5 / s, -0.25 / (s * self.re))
            }
            fn recip(self) -> Self {
                let r = 1.0 / self.re;
                self.chain2(r, -r * r, 2.0 * r * r * r)
            }
            fn powi(self, n: i32) -> Self {
                match n {
                    0 => Self::from(1.0),
                    1 => self,
                    _ => {
                        let p2 = self.re.powi(n - 2);
                        let p1 = p2 * self.re;
                        let nf = n as f64;
                        self.chain2(p1 * self.re, nf * p1, nf * (nf - 1.0) * p2)
                    }
                }
            }
        }
    };
}

/// A zero of either type (every field 0).
trait Zero {
    fn zero() -> Self;
}

impl<const N: usize> Zero for First<N> {
    fn zero() -> Self {
        First {
            re: 0.0,
            g: [0.0; N],
        }
    }
}

impl<const N: usize> Zero for Second<N> {
    fn zero() -> Self {
        Second {
            re: 0.0,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
}

impl<const N: usize> First<N> {
    #[inline(always)]
    fn chain2(self, f: f64, d1: f64, _d2: f64) -> Self {
        self.chain(f, d1)
    }
}

impl<const N: usize> Second<N> {
    #[inline(always)]
    fn chain2(self, f: f64, d1: f64, d2: f64) -> Self {
        self.chain(f, d1, d2)
    }
}

common!(First);
common!(Second);

/// Addition and subtraction, entry by entry.
macro_rules! additive {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for First<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(mut self, b: Self) -> Self {
                self.re $op b.re;
                for i in 0..N {
                    self.g[i] $op b.g[i];
                }
                self
            }
        }
        impl<const N: usize> $tr for Second<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(mut self, b: Self) -> Self {
                self.re $op b.re;
                for i in 0..N {
                    self.g[i] $op b.g[i];
                    for j in 0..=i {
                        self.h[i][j] $op b.h[i][j];
                    }
                }
                self
            }
        }
    };
}

additive!(Add, add, +=);
additive!(Sub, sub, -=);

impl<const N: usize> Neg for First<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        self.g.iter_mut().for_each(|v| *v = -*v);
        self
    }
}

impl<const N: usize> Mul for First<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        let mut g = [0.0; N];
        for (i, gi) in g.iter_mut().enumerate() {
            *gi = self.re * b.g[i] + b.re * self.g[i];
        }
        First {
            re: self.re * b.re,
            g,
        }
    }
}

impl<const N: usize> Mul<f64> for First<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, b: f64) -> Self {
        self.re *= b;
        self.g.iter_mut().for_each(|v| *v *= b);
        self
    }
}

impl<const N: usize> Neg for Second<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl<const N: usize> Mul for Second<N> {
    type Output = Self;
    /// (a b)″ = a b″ + b a″ + a′ b′ᵀ + b′ a′ᵀ.
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        let mut out = self;
        out.re = self.re * b.re;
        for i in 0..N {
            let (ai, bi) = (self.g[i], b.g[i]);
            for j in 0..=i {
                out.h[i][j] =
                    self.re * b.h[i][j] + b.re * self.h[i][j] + ai * b.g[j] + bi * self.g[j];
            }
            out.g[i] = self.re * bi + b.re * ai;
        }
        out
    }
}

impl<const N: usize> Mul<f64> for Second<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, b: f64) -> Self {
        self.re *= b;
        for i in 0..N {
            self.g[i] *= b;
            for j in 0..=i {
                self.h[i][j] *= b;
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A function of three variables with every operation, generic.
    fn f<D: Scalar>(x: &[D; 3]) -> D {
        let a = x[0] * x[1] - x[2] / x[0] + 2.0;
        let b = (x[1] * 0.5).sin() * x[2].cos() + (x[0] * 0.3).exp();
        let c = (x[0] * x[0] + 1.0).sqrt() - x[2].powi(3) * 0.1 + (x[1] + 3.0).recip();
        let mut d = a * b - c;
        d += x[0];
        d -= x[1] * 2.0;
        d *= x[2] + 1.5;
        d /= x[1] + 4.0;
        -d
    }

    #[test]
    fn first_and_second_derivatives_match_hyper_duals() {
        let p = [0.7, -0.4, 1.3];
        let g1 = f(&std::array::from_fn(|i| First::<3>::variable(p[i], i)));
        let g2 = f(&std::array::from_fn(|i| Second::<3>::variable(p[i], i)));
        assert!((g1.re - f(&p)).abs() < 1e-15 && (g2.re - f(&p)).abs() < 1e-15);
        for i in 0..3 {
            let d = f(&std::array::from_fn(|k| {
                Dual64::new(p[k], if k == i { 1.0 } else { 0.0 })
            }));
            assert!((d.eps - g1.g[i]).abs() < 1e-13, "g{i}");
            assert!((d.eps - g2.g[i]).abs() < 1e-13, "g{i}");
            for j in 0..3 {
                let h = f(&std::array::from_fn(|k| {
                    HyperDual64::new(
                        p[k],
                        if k == i { 1.0 } else { 0.0 },
                        if k == j { 1.0 } else { 0.0 },
                        0.0,
                    )
                }));
                assert!((h.eps1eps2 - g2.hessian(i, j)).abs() < 1e-12, "h{i}{j}");
            }
        }
        // The upper triangle is never written.
        assert_eq!(g2.h[0][2], 0.0);
    }
}
