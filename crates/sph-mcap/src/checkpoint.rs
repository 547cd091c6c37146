//! Lossless checkpoints: a one-line JSON header, then little-endian arrays.
//!
//! Layout of a `splashdown.checkpoint.v1` message: the header (UTF-8 JSON, ending in `\n`)
//! holds `dimension`, `fluid`, `boundary`, `time`, `steps`, `reordered_at` and the bodies'
//! states; then `f64` arrays of fluid positions, velocities, accelerations (each
//! `fluid × dimension`), pressures (`fluid`), densities (`fluid`, when the header's
//! `densities` is true; older checkpoints have none), boundary positions and velocities
//! (`boundary × dimension`), and the fluid ids as `u32`. Every value of an `f32` run is
//! exact in `f64`, so the round trip is lossless in either precision.

use serde::{Deserialize, Serialize};
use sph_core::{real, to_f64, Real, SimulationState, Vector};

/// Pose and velocities of one rigid body (world frame).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyCheckpoint {
    /// Body name.
    pub name: String,
    /// Origin position (`D` values).
    pub translation: Vec<f64>,
    /// Orientation as a row-major `D x D` matrix.
    pub rotation: Vec<f64>,
    /// Linear velocity (`D` values).
    pub linear_velocity: Vec<f64>,
    /// Angular velocity (3 values; z only in 2D).
    pub angular_velocity: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct Header {
    dimension: usize,
    fluid: usize,
    boundary: usize,
    time: f64,
    steps: u64,
    reordered_at: u64,
    /// Whether a densities array follows the pressures (absent in older checkpoints).
    #[serde(default)]
    densities: bool,
    bodies: Vec<BodyCheckpoint>,
}

/// A decoded checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint<T: Real, const D: usize> {
    /// The fluid state.
    pub state: SimulationState<T, D>,
    /// The bodies' states.
    pub bodies: Vec<BodyCheckpoint>,
}

fn put_vectors<T: Real, const D: usize>(out: &mut Vec<u8>, v: &[Vector<T, D>]) {
    for x in v {
        for c in x.iter() {
            out.extend_from_slice(&to_f64(*c).to_le_bytes());
        }
    }
}

/// Encodes a state and body states.
pub fn encode<T: Real, const D: usize>(
    state: &SimulationState<T, D>,
    bodies: &[BodyCheckpoint],
) -> Vec<u8> {
    let header = Header {
        dimension: D,
        fluid: state.positions.len(),
        boundary: state.boundary_positions.len(),
        time: state.time,
        steps: state.steps,
        reordered_at: state.reordered_at,
        densities: !state.densities.is_empty(),
        bodies: bodies.to_vec(),
    };
    let mut out = serde_json::to_vec(&header).expect("a header always serialises");
    out.push(b'\n');
    put_vectors(&mut out, &state.positions);
    put_vectors(&mut out, &state.velocities);
    put_vectors(&mut out, &state.accelerations);
    for p in state.pressures.iter().chain(&state.densities) {
        out.extend_from_slice(&to_f64(*p).to_le_bytes());
    }
    put_vectors(&mut out, &state.boundary_positions);
    put_vectors(&mut out, &state.boundary_velocities);
    for id in &state.ids {
        out.extend_from_slice(&id.to_le_bytes());
    }
    out
}

/// Bytes of the arrays after the header: `8 (3 n D + s n + 2 b D) + 4 n` with `s` scalar
/// fields per fluid particle, or `None` on overflow.
fn array_bytes(fluid: usize, boundary: usize, dim: usize, scalars: usize) -> Option<usize> {
    let fluid_vectors = fluid.checked_mul(dim)?.checked_mul(3)?;
    let boundary_vectors = boundary.checked_mul(dim)?.checked_mul(2)?;
    let f64s = fluid_vectors
        .checked_add(fluid.checked_mul(scalars)?)?
        .checked_add(boundary_vectors)?;
    f64s.checked_mul(8)?.checked_add(fluid.checked_mul(4)?)
}

/// Decodes a checkpoint of dimension `D`; `Err` names what is wrong.
pub fn decode<T: Real, const D: usize>(bytes: &[u8]) -> Result<Checkpoint<T, D>, String> {
    let end = bytes
        .iter()
        .position(|&b| b == b'\n')
        .ok_or("checkpoint without header")?;
    let h: Header =
        serde_json::from_slice(&bytes[..end]).map_err(|e| format!("checkpoint header: {e}"))?;
    if h.dimension != D {
        return Err(format!("checkpoint is {}D, expected {D}D", h.dimension));
    }
    let body = &bytes[end + 1..];
    // Counts come from the file: the size they imply is computed without overflow, and
    // nothing is allocated before it matches the bytes present.
    let need = array_bytes(h.fluid, h.boundary, D, 1 + h.densities as usize).ok_or_else(|| {
        format!(
            "checkpoint header counts ({} fluid, {} boundary) are too large",
            h.fluid, h.boundary
        )
    })?;
    if body.len() != need {
        return Err(format!(
            "checkpoint holds {} bytes of arrays, expected {need} for {} fluid and {} \
             boundary particles",
            body.len(),
            h.fluid,
            h.boundary
        ));
    }
    if !(h.time.is_finite() && h.time >= 0.0) {
        return Err(format!("checkpoint time {} is not a finite time", h.time));
    }
    let mut at = 0usize;
    let mut f64s = |n: usize| -> Vec<f64> {
        let v = body[at..at + 8 * n]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        at += 8 * n;
        v
    };
    let vectors = |v: Vec<f64>| -> Vec<Vector<T, D>> {
        v.chunks_exact(D)
            .map(|c| Vector::<T, D>::from_fn(|a, _| real(c[a])))
            .collect()
    };
    let positions = vectors(f64s(h.fluid * D));
    let velocities = vectors(f64s(h.fluid * D));
    let accelerations = vectors(f64s(h.fluid * D));
    let pressures = f64s(h.fluid).into_iter().map(real).collect();
    let densities = if h.densities {
        f64s(h.fluid).into_iter().map(real).collect()
    } else {
        Vec::new()
    };
    let boundary_positions = vectors(f64s(h.boundary * D));
    let boundary_velocities = vectors(f64s(h.boundary * D));
    let ids = body[at..]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
        .collect();
    Ok(Checkpoint {
        state: SimulationState {
            time: h.time,
            steps: h.steps,
            reordered_at: h.reordered_at,
            positions,
            velocities,
            accelerations,
            pressures,
            densities,
            ids,
            boundary_positions,
            boundary_velocities,
        },
        bodies: h.bodies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let v = |k: usize| Vector::<f64, 2>::new(k as f64 * 0.1, 1.0 - k as f64 * 0.05);
        let state = SimulationState::<f64, 2> {
            time: 0.25,
            steps: 7,
            reordered_at: 5,
            positions: (0..4).map(v).collect(),
            velocities: (0..4).map(v).collect(),
            accelerations: (0..4).map(v).collect(),
            pressures: vec![1.0, 2.0, 3.0, 4.0],
            densities: vec![1000.0, 1001.0, 1002.0, 999.0],
            ids: vec![3, 0, 2, 1],
            boundary_positions: (0..3).map(v).collect(),
            boundary_velocities: (0..3).map(v).collect(),
        };
        let body = BodyCheckpoint {
            name: "box".into(),
            translation: vec![0.5, 0.5],
            rotation: vec![1.0, 0.0, 0.0, 1.0],
            linear_velocity: vec![0.0, -1.0],
            angular_velocity: vec![0.0, 0.0, 0.5],
        };
        encode(&state, &[body])
    }

    #[test]
    fn round_trip() {
        let bytes = sample();
        let c = decode::<f64, 2>(&bytes).unwrap();
        assert_eq!(encode(&c.state, &c.bodies), bytes);
    }

    /// A checkpoint written before densities were carried (no `densities` key, no array)
    /// still decodes, with no densities; one whose key claims an array it lacks is refused.
    #[test]
    fn checkpoints_without_densities() {
        let mut c = decode::<f64, 2>(&sample()).unwrap();
        c.state.densities.clear();
        let bytes = encode(&c.state, &c.bodies);
        let end = bytes.iter().position(|&b| b == b'\n').unwrap();
        let header = String::from_utf8_lossy(&bytes[..end]).replace(",\"densities\":false", "");
        assert!(!header.contains("densities"), "{header}");
        let old = [header.as_bytes(), &bytes[end..]].concat();
        assert_eq!(decode::<f64, 2>(&old).unwrap().state, c.state);
        let claimed = header.replace("\"bodies\"", "\"densities\":true,\"bodies\"");
        let e = decode::<f64, 2>(&[claimed.as_bytes(), &bytes[end..]].concat()).unwrap_err();
        assert!(e.contains("expected"), "{e}");
    }

    /// Counts whose byte size overflows `usize` are refused by name, not wrapped.
    #[test]
    fn huge_counts_are_refused() {
        let bytes = sample();
        let text =
            String::from_utf8_lossy(&bytes[..bytes.iter().position(|&b| b == b'\n').unwrap()])
                .replace("\"fluid\":4", &format!("\"fluid\":{}", usize::MAX / 3));
        let mut mutated = text.into_bytes();
        mutated.push(b'\n');
        let e = decode::<f64, 2>(&mutated).unwrap_err();
        assert!(e.contains("too large"), "{e}");
    }

    /// Every single-byte change and every truncation of a checkpoint decodes or fails with a
    /// message; none panics.
    #[test]
    fn damaged_checkpoints_never_panic() {
        let bytes = sample();
        for at in 0..bytes.len() {
            for x in [0u8, 0xff, b'9', b'"', b'-'] {
                let mut m = bytes.clone();
                m[at] = x;
                let _ = decode::<f64, 2>(&m);
                let _ = decode::<f32, 3>(&m);
            }
            let _ = decode::<f64, 2>(&bytes[..at]);
        }
    }
}
