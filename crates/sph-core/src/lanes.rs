//! Distance tests of several candidates per instruction, through the portable lanes of the
//! `wide` crate (SSE, AVX, NEON or plain arrays, whatever the target has).
//!
//! The neighbour search gathers a cell's candidates by axis (one array of `x`, one of `y`,
//! ...) and asks, for up to 64 of them at a time, which lie within the support of a
//! particle: the answer is a bit mask, one bit per candidate. The squared distance is
//! summed axis by axis in the order of `nalgebra`'s `norm_squared` (`(Δx² + Δy²) + Δz²`,
//! no fused multiply-add), so a candidate is kept exactly when the scalar test keeps it.

use wide::{f32x8, f64x4};

/// Entries the candidate arrays carry beyond their last candidate: a test reads whole
/// groups of lanes (8 in `f32`, 4 in `f64`), so the last group may read up to this many
/// entries past the end; their bits are cleared.
pub const PAD: usize = 8;

/// Bit `k` of the result is set when `Σ_a (x_a − axes[a][k])² < r2max`, for `k < n`
/// (`n ≤ 64`); every `axes[a]` must hold at least `n` rounded up to [`PAD`] entries.
pub trait Lanes: Copy {
    /// The within-range mask of the first `n` candidates.
    fn within_mask<const D: usize>(x: &[Self; D], axes: [&[Self]; D], n: usize, r2max: Self)
        -> u64;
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
                        let chunk = &axes[a][k..k + W];
                        let lane: [$t; W] = std::array::from_fn(|l| chunk[l]);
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
}
