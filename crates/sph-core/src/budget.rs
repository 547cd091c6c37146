//! The particle budget: counts and memory estimated before a scene is generated, so that a
//! tiny spacing or a huge body is an error, not a hang or an abort.

use crate::error::SphError;
use crate::params::SolverParams;
use crate::{to_f64, Real};

/// Refuses particle counts (estimated, as `f64`, before anything is generated) beyond the
/// `u32` index range or whose [`memory_estimate`] exceeds
/// [`SolverParams::memory_limit_bytes`]. Callers that generate particles themselves (turned
/// lattices, sampled bodies) call it first, so that a tiny spacing is an error, not a hang.
pub fn check_particle_budget<T: Real, const D: usize>(
    p: &SolverParams<T, D>,
    n_fluid: f64,
    n_boundary: f64,
) -> Result<(), SphError> {
    let max = (u32::MAX - 1) as f64;
    for count in [n_fluid, n_boundary] {
        // A NaN estimate is refused too.
        if count.is_nan() || count > max {
            return Err(SphError::TooManyParticles {
                count: if count.is_nan() {
                    usize::MAX
                } else {
                    count.min(usize::MAX as f64) as usize
                },
                max: max as usize,
            });
        }
    }
    if let Some(limit) = p.memory_limit_bytes {
        let needed = memory_estimate::<T, D>(
            n_fluid as usize,
            n_boundary as usize,
            to_f64(p.smoothing_ratio),
        );
        if needed > limit {
            return Err(SphError::OutOfMemory {
                needed_mib: needed >> 20,
                limit_mib: limit >> 20,
                fluid: n_fluid as usize,
                boundary: n_boundary as usize,
            });
        }
    }
    Ok(())
}

/// Memory the machine has available, from `/proc/meminfo` (None where unknown): the
/// default bound of [`check_particle_budget`] and of what a log reader may allocate.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Estimated peak memory (bytes) for `n_fluid` and `n_boundary` particles: per-particle
/// fields and grid entries plus the stored pairs and candidate lists (neighbours per
/// particle from the kernel support volume at spacing `d`, with a 30% margin).
pub fn memory_estimate<T: Real, const D: usize>(
    n_fluid: usize,
    n_boundary: usize,
    smoothing_ratio: f64,
) -> u64 {
    let t = T::BYTES as f64;
    let r = 2.0 * smoothing_ratio;
    let neighbours = if D == 2 {
        std::f64::consts::PI * r * r
    } else {
        4.0 / 3.0 * std::f64::consts::PI * r * r * r
    };
    // Index, W and ∇W per pair, plus the candidate-list index (lists reach 1.5x as far out).
    let per_pair = 4.0 + t + D as f64 * t + 1.5 * 4.0;
    let per_fluid = (7.0 * D as f64 + 5.0) * t + 32.0 + 1.3 * (neighbours + 2.0) * per_pair;
    let per_boundary = (3.0 * D as f64 + 2.0) * t + 24.0;
    (n_fluid as f64 * per_fluid + n_boundary as f64 * per_boundary) as u64
}
