//! Distance tests of several candidates per instruction, through the portable lanes of the
//! `wide` crate (SSE, AVX, NEON or plain arrays, whatever the target has).
//!
//! The neighbour search gathers a cell's candidates by axis (one array of `x`, one of `y`,
//! ...) and asks, for up to 64 of them at a time, which lie within the support of a
//! particle: the answer is a bit mask, one bit per candidate. The squared distance is
//! summed axis by axis in the order of `nalgebra`'s `norm_squared` (`(Δx² + Δy²) + Δz²`,
//! no fused multiply-add), so a candidate is kept exactly when the scalar test keeps it.
//!
//! [`Lanes::kernel_mask`] evaluates the cubic spline's `W` and `∇W` of the same candidates
//! alongside the test, with the operations of
//! [`CubicSpline::w_and_grad`](crate::kernel::CubicSpline::w_and_grad) in their order, so
//! the kept pairs carry the values the scalar kernel gives them, bit for bit.

use wide::{f32x8, f64x4};

/// Entries the candidate arrays carry beyond their last candidate: a test reads whole
/// groups of lanes (8 in `f32`, 4 in `f64`), so the last group may read up to this many
/// entries past the end; their bits are cleared.
pub const PAD: usize = 8;

/// The cubic spline's constants as [`Lanes::kernel_mask`] uses them
/// ([`crate::kernel::CubicSpline::lane_constants`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplineConstants<T> {
    /// `1/h`.
    pub inv_h: T,
    /// `σ_D`.
    pub sigma: T,
    /// `σ_D/h`, the scale of `dW/dr`.
    pub slope: T,
    /// `ε h`: the gradient divides by `max(|r|, ε h)`.
    pub min_distance: T,
}

/// Kernel values and gradients of up to 64 candidates, by candidate and axis.
#[derive(Clone, Copy, Debug)]
pub struct KernelLanes<T, const D: usize> {
    /// `W` of candidate `k`.
    pub w: [T; 64],
    /// `∇_i W` of candidate `k`, component `a` at `grad[a][k]`.
    pub grad: [[T; 64]; D],
}

impl<T: Copy + Default, const D: usize> Default for KernelLanes<T, D> {
    fn default() -> Self {
        KernelLanes {
            w: [T::default(); 64],
            grad: [[T::default(); 64]; D],
        }
    }
}

/// Bit `k` of the result is set when `Σ_a (x_a − axes[a][k])² < r2max`, for `k < n`
/// (`n ≤ 64`); every `axes[a]` must hold at least `n` rounded up to [`PAD`] entries.
pub trait Lanes: Copy {
    /// The within-range mask of the first `n` candidates.
    fn within_mask<const D: usize>(x: &[Self; D], axes: [&[Self]; D], n: usize, r2max: Self)
        -> u64;

    /// [`Self::within_mask`] of the candidates `k < n` (`n ≤ 64`) whose coordinate `a` is
    /// `coordinate(a, k)`, and for every one of them its kernel value and gradient in `out`
    /// (`r = x − p_k`): those of the marked candidates are what
    /// [`CubicSpline::w_and_grad`](crate::kernel::CubicSpline::w_and_grad) gives, the others
    /// are not meaningful. `coordinate` is also asked for `k` up to `n` rounded up to a
    /// group of lanes; what it gives there is masked out.
    fn kernel_mask<const D: usize>(
        x: &[Self; D],
        n: usize,
        r2max: Self,
        spline: &SplineConstants<Self>,
        out: &mut KernelLanes<Self, D>,
        coordinate: impl Fn(usize, usize) -> Self,
    ) -> u64;
}

macro_rules! lanes_impl {
    ($t:ty, $v:ty, $w:expr) => {
        impl Lanes for $t {
            #[inline(always)]
            fn within_mask<const D: usize>(
                x: &[$t; D],
                axes: [&[$t]; D],
                n: usize,
                r2max: $t,
            ) -> u64 {
                const W: usize = $w;
                debug_assert!(n <= 64 && axes.iter().all(|s| s.len() >= n.div_ceil(PAD) * PAD));
                let centre: [$v; D] = std::array::from_fn(|a| <$v>::splat(x[a]));
                let limit = <$v>::splat(r2max);
                let groups = n.div_ceil(W);
                let mut mask = 0u64;
                for g in 0..groups {
                    let k = g * W;
                    let mut d2 = <$v>::splat(0.0);
                    for a in 0..D {
                        let mut lane = [0.0; W];
                        lane.copy_from_slice(&axes[a][k..k + W]);
                        let e = centre[a] - <$v>::new(lane);
                        d2 = if a == 0 { e * e } else { d2 + e * e };
                    }
                    mask |= (d2.simd_lt(limit).to_bitmask() as u64) << k;
                }
                if n < 64 {
                    mask &= (1u64 << n) - 1;
                }
                mask
            }

            #[inline(always)]
            fn kernel_mask<const D: usize>(
                x: &[$t; D],
                n: usize,
                r2max: $t,
                spline: &SplineConstants<$t>,
                out: &mut KernelLanes<$t, D>,
                coordinate: impl Fn(usize, usize) -> $t,
            ) -> u64 {
                const W: usize = $w;
                debug_assert!(n <= 64);
                let centre: [$v; D] = std::array::from_fn(|a| <$v>::splat(x[a]));
                let limit = <$v>::splat(r2max);
                let splat = <$v>::splat;
                let (one, two) = (splat(1.0), splat(2.0));
                let (inv_h, sigma, slope) = (
                    splat(spline.inv_h),
                    splat(spline.sigma),
                    splat(spline.slope),
                );
                let min_distance = splat(spline.min_distance);
                let mut mask = 0u64;
                for g in 0..n.div_ceil(W) {
                    let k = g * W;
                    // Loops rather than `array::from_fn`, which the compiler does not
                    // always inline here (then a call per group of lanes, a sixth of a
                    // WCSPH step).
                    let mut e = [<$v>::splat(0.0); D];
                    for a in 0..D {
                        let mut c = [0.0; W];
                        for (l, c) in c.iter_mut().enumerate() {
                            *c = coordinate(a, k + l);
                        }
                        e[a] = centre[a] - <$v>::new(c);
                    }
                    let mut d2 = e[0] * e[0];
                    for ea in &e[1..] {
                        d2 += *ea * *ea;
                    }
                    mask |= (d2.simd_lt(limit).to_bitmask() as u64) << k;
                    // `CubicSpline::inside_support`, operation for operation.
                    let d = d2.sqrt();
                    let q = d * inv_h;
                    let t = two - q;
                    let w_inner = sigma * (one - splat(1.5) * q * q + splat(0.75) * q * q * q);
                    let w_outer = sigma * splat(0.25) * t * t * t;
                    let dw_inner = slope * (splat(-3.0) * q + splat(2.25) * q * q);
                    let dw_outer = slope * splat(-0.75) * t * t;
                    let inner = q.simd_lt(one);
                    let w = inner.select(w_inner, w_outer);
                    let f = inner.select(dw_inner, dw_outer) / d.max(min_distance);
                    out.w[k..k + W].copy_from_slice(&w.to_array());
                    for a in 0..D {
                        out.grad[a][k..k + W].copy_from_slice(&(e[a] * f).to_array());
                    }
                }
                if n < 64 {
                    mask &= (1u64 << n) - 1;
                }
                mask
            }
        }
    };
}

lanes_impl!(f32, f32x8, 8);
lanes_impl!(f64, f64x4, 4);

#[cfg(test)]
mod tests {
    use super::*;

    /// The mask keeps exactly the candidates the scalar test `|x − p|² < r²` keeps,
    /// including those at the boundary of the range, for every count up to 64.
    #[test]
    fn mask_matches_scalar_test() {
        let mut rnd = crate::neighbors::tests::uniform(5);
        for n in 0..=64 {
            let pts: Vec<[f64; 3]> = (0..n).map(|_| [rnd(), rnd(), rnd()]).collect();
            let x = [0.5, 0.5, 0.5];
            // A range through one of the points, to test the strict comparison.
            let r2 = pts.first().map_or(0.2, |p| {
                (x[0] - p[0]) * (x[0] - p[0])
                    + (x[1] - p[1]) * (x[1] - p[1])
                    + (x[2] - p[2]) * (x[2] - p[2])
            });
            let axes: [Vec<f64>; 3] = std::array::from_fn(|a| {
                let mut v: Vec<f64> = pts.iter().map(|p| p[a]).collect();
                v.resize(n + PAD, 0.5);
                v
            });
            let mask = f64::within_mask(&x, [&axes[0], &axes[1], &axes[2]], n, r2);
            let axes32: [Vec<f32>; 3] =
                std::array::from_fn(|a| axes[a].iter().map(|&v| v as f32).collect());
            let x32 = x.map(|v| v as f32);
            let mask32 = f32::within_mask(&x32, [&axes32[0], &axes32[1], &axes32[2]], n, r2 as f32);
            for (k, p) in pts.iter().enumerate() {
                let scalar = nalgebra::Vector3::from(x) - nalgebra::Vector3::from(*p);
                assert_eq!(
                    mask >> k & 1 == 1,
                    scalar.norm_squared() < r2,
                    "f64 {n} {k}"
                );
                let p32 = p.map(|v| v as f32);
                let s32 = nalgebra::Vector3::from(x32) - nalgebra::Vector3::from(p32);
                assert_eq!(
                    mask32 >> k & 1 == 1,
                    s32.norm_squared() < r2 as f32,
                    "f32 {n} {k}"
                );
            }
            if n < 64 {
                assert_eq!(mask >> n, 0, "bits beyond {n}");
                assert_eq!(mask32 >> n, 0, "f32 bits beyond {n}");
            }
        }
    }

    /// The lanes' kernel values and gradients are the scalar kernel's to the last bit, for
    /// pairs in both pieces of the spline, at the piece boundary, and at zero distance.
    #[test]
    fn kernel_matches_scalar_kernel() {
        fn check<T: crate::Real, const D: usize>(h: f64) {
            let mut rnd = crate::neighbors::tests::uniform(11);
            let kernel = crate::kernel::CubicSpline::<T, D>::new(crate::real(h));
            let x: [T; D] = std::array::from_fn(|_| crate::real(0.3));
            let mut pts: Vec<[T; D]> = (0..64)
                .map(|_| std::array::from_fn(|a| x[a] + crate::real((rnd() - 0.5) * 5.0 * h)))
                .collect();
            // The particle itself, and a partner exactly `h` away (`q = 1`).
            pts[0] = x;
            pts[1] = std::array::from_fn(|a| if a == 0 { x[0] + kernel.h() } else { x[a] });
            for n in [1, 7, 9, 64] {
                let mut out = KernelLanes::<T, D>::default();
                let spline = kernel.lane_constants();
                let coordinate = |a: usize, k: usize| pts[k.min(n - 1)][a];
                let r2max = kernel.support_sq();
                let mask = T::kernel_mask(&x, n, r2max, &spline, &mut out, coordinate);
                for (k, p) in pts[..n].iter().enumerate() {
                    let r = crate::Vector::<T, D>::from_fn(|a, _| x[a] - p[a]);
                    let r2 = r.norm_squared();
                    assert_eq!(mask >> k & 1 == 1, r2 < r2max, "{n} {k}");
                    if r2 < r2max {
                        let (w, g) = kernel.w_and_grad(&r, r2);
                        assert_eq!(out.w[k], w, "W, {n} {k}");
                        for a in 0..D {
                            assert_eq!(out.grad[a][k], g[a], "grad {a}, {n} {k}");
                        }
                    }
                }
                if n < 64 {
                    assert_eq!(mask >> n, 0, "bits beyond {n}");
                }
            }
        }
        check::<f32, 2>(0.01);
        check::<f64, 2>(0.01);
        check::<f32, 3>(0.025);
        check::<f64, 3>(0.025);
    }
}
