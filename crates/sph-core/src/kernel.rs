//! The cubic spline kernel (Monaghan 1992), the paper's choice (Section 4).
//!
//! `W(r, h) = σ_D f(q)`, `q = |r|/h`, with
//! `f(q) = 1 − 3/2 q² + 3/4 q³` for `0 ≤ q < 1`, `f(q) = 1/4 (2 − q)³` for `1 ≤ q < 2`, and 0 beyond.
//! The support radius is `2h`; `σ_2 = 10 / (7π h²)` and `σ_3 = 1 / (π h³)` normalise it (eq. 5).
//! W is even in `r` and its gradient odd (eq. 6).

use crate::{real, Real, Vector};

/// Cubic spline kernel with smoothing length `h` in `D` dimensions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline<T: Real, const D: usize> {
    h: T,
    inv_h: T,
    sigma: T,
    support: T,
    support_sq: T,
}

impl<T: Real, const D: usize> CubicSpline<T, D> {
    /// A kernel with smoothing length `h` (support radius `2h`). `D` must be 2 or 3.
    pub fn new(h: T) -> Self {
        let pi = T::pi();
        let sigma = match D {
            1 => real::<T>(2.0 / 3.0) / h,
            2 => real::<T>(10.0 / 7.0) / (pi * h * h),
            _ => T::one() / (pi * h * h * h),
        };
        let support = h + h;
        CubicSpline {
            h,
            inv_h: T::one() / h,
            sigma,
            support,
            support_sq: support * support,
        }
    }

    /// Smoothing length `h`.
    pub fn h(&self) -> T {
        self.h
    }

    /// Support radius `r_supp = 2h` (eq. 5): `W = 0` beyond it.
    pub fn support(&self) -> T {
        self.support
    }

    /// Squared support radius.
    pub fn support_sq(&self) -> T {
        self.support_sq
    }

    /// The constants [`crate::lanes::Lanes::kernel_mask`] evaluates [`Self::w_and_grad`]
    /// with.
    pub fn lane_constants(&self) -> crate::lanes::SplineConstants<T> {
        crate::lanes::SplineConstants {
            inv_h: self.inv_h,
            sigma: self.sigma,
            slope: self.sigma * self.inv_h,
            min_distance: T::default_epsilon() * self.h,
        }
    }

    /// `W` at distance `r ≥ 0`.
    #[inline(always)]
    pub fn w_of_distance(&self, r: T) -> T {
        let q = r * self.inv_h;
        let one = T::one();
        let two = one + one;
        if q < one {
            self.sigma * (one - real::<T>(1.5) * q * q + real::<T>(0.75) * q * q * q)
        } else if q < two {
            let t = two - q;
            self.sigma * real::<T>(0.25) * t * t * t
        } else {
            T::zero()
        }
    }

    /// `dW/dr` at distance `r ≥ 0`.
    #[inline(always)]
    pub fn dw_dr(&self, r: T) -> T {
        let q = r * self.inv_h;
        let one = T::one();
        let two = one + one;
        let s = self.sigma * self.inv_h;
        if q < one {
            s * (real::<T>(-3.0) * q + real::<T>(2.25) * q * q)
        } else if q < two {
            let t = two - q;
            s * real::<T>(-0.75) * t * t
        } else {
            T::zero()
        }
    }

    /// `W` and `dW/dr` at distance `r ≥ 0` in one evaluation.
    #[inline(always)]
    pub fn w_and_dw_dr(&self, r: T) -> (T, T) {
        if r * self.inv_h < real::<T>(2.0) {
            self.inside_support(r)
        } else {
            (T::zero(), T::zero())
        }
    }

    /// `W` and `∇_i W` for `r = x_i − x_j` with `|r|² = r2 < (2h)²`, in one evaluation.
    /// Near `r = 0` the inner piece's `dW/dr` vanishes with `|r|`, and dividing by
    /// `max(|r|, ε h)` keeps the gradient zero there (the only place its direction is
    /// undefined).
    #[inline(always)]
    pub fn w_and_grad(&self, r: &Vector<T, D>, r2: T) -> (T, Vector<T, D>) {
        let d = r2.sqrt();
        let (w, dw) = self.inside_support(d);
        (w, r * (dw / d.max(T::default_epsilon() * self.h)))
    }

    /// `W` and `dW/dr` at `0 ≤ r < 2h`. Both pieces of the spline are evaluated and one is
    /// selected, without a branch: a pair sits inside `q < 1` or beyond it about equally
    /// often, so a branch would be mispredicted on every other pair of the neighbour search.
    #[inline(always)]
    fn inside_support(&self, r: T) -> (T, T) {
        let q = r * self.inv_h;
        let one = T::one();
        let two = one + one;
        let s = self.sigma * self.inv_h;
        let t = two - q;
        let w_inner = self.sigma * (one - real::<T>(1.5) * q * q + real::<T>(0.75) * q * q * q);
        let w_outer = self.sigma * real::<T>(0.25) * t * t * t;
        let dw_inner = s * (real::<T>(-3.0) * q + real::<T>(2.25) * q * q);
        let dw_outer = s * real::<T>(-0.75) * t * t;
        if q < one {
            (w_inner, dw_inner)
        } else {
            (w_outer, dw_outer)
        }
    }

    /// `r · (dW/dr)/|r|`, zero at `r = 0` (the only place the direction is undefined).
    #[inline(always)]
    fn radial(&self, r: &Vector<T, D>, d: T, dw: T) -> Vector<T, D> {
        if d <= T::default_epsilon() * self.h {
            Vector::<T, D>::zeros()
        } else {
            r * (dw / d)
        }
    }

    /// `W(r)` for the separation vector `r = x_i − x_j`.
    #[inline(always)]
    pub fn w(&self, r: &Vector<T, D>) -> T {
        self.w_of_distance(r.norm())
    }

    /// `∇_i W(x_i − x_j)`; zero at `r = 0`. Odd in `r` (eq. 6).
    #[inline(always)]
    pub fn grad_w(&self, r: &Vector<T, D>) -> Vector<T, D> {
        let d = r.norm();
        self.grad_w_with_distance(r, d)
    }

    /// `∇W` when the distance `|r|` is already known.
    #[inline(always)]
    pub fn grad_w_with_distance(&self, r: &Vector<T, D>, d: T) -> Vector<T, D> {
        self.radial(r, d, self.dw_dr(d))
    }
}
