//! Pictures of a logged run: frames as PNG, particles coloured by speed from blue to red
//! (as in the paper's Fig. 1), bodies drawn from their samples, the containers' walls as
//! grey outlines, and a colour bar at the right edge whose range (0 to the largest speed,
//! m/s) is stated in the PNG's `Comment` text chunk. Plots of per-step statistics are in
//! [`crate::plot`].

use crate::reader::{Frame, LogReader};
use crate::{LogError, BODIES, SHAPES};
use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// An RGB image.
pub struct Image {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    /// Row-major RGB bytes, top row first.
    pub rgb: Vec<u8>,
}

impl Image {
    /// A white image.
    pub fn new(width: usize, height: usize) -> Self {
        Image {
            width,
            height,
            rgb: vec![255; width * height * 3],
        }
    }

    /// Colour of pixel `(x, y)` (`y` from the top).
    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let k = 3 * (y * self.width + x);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    fn disc(&mut self, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
        let (x0, x1) = (
            (cx - r).floor().max(0.0) as usize,
            ((cx + r).ceil() as usize).min(self.width.saturating_sub(1)),
        );
        let (y0, y1) = (
            (cy - r).floor().max(0.0) as usize,
            ((cy + r).ceil() as usize).min(self.height.saturating_sub(1)),
        );
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r.max(0.5) {
                    let k = 3 * (y * self.width + x);
                    self.rgb[k..k + 3].copy_from_slice(&c);
                }
            }
        }
    }

    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            self.disc(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, 0.8, c);
        }
    }

    /// Writes the image as PNG, with `comment` as its `Comment` text chunk.
    pub fn save(&self, path: &Path, comment: &str) -> Result<(), LogError> {
        let p = path.display().to_string();
        let file = std::fs::File::create(path).map_err(|source| LogError::Io {
            path: p.clone(),
            source,
        })?;
        let mut enc = png::Encoder::new(
            std::io::BufWriter::new(file),
            self.width as u32,
            self.height as u32,
        );
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let werr = |e: png::EncodingError| LogError::Write {
            path: p.clone(),
            message: e.to_string(),
        };
        enc.add_text_chunk("Comment".into(), comment.into())
            .map_err(werr)?;
        enc.write_header()
            .map_err(werr)?
            .write_image_data(&self.rgb)
            .map_err(werr)
    }
}

/// Width (px) kept free at the right edge of a frame for the colour bar.
const COLOUR_BAR: usize = 48;

impl Image {
    /// The speed scale as a vertical bar in the right margin: blue (0) at the bottom to red
    /// (the largest speed) at the top, framed in black.
    fn colour_bar(&mut self) {
        let (x0, x1) = (self.width - COLOUR_BAR + 18, self.width - 12);
        let (top, bottom) = (self.height / 10, self.height - self.height / 10);
        for y in top..=bottom {
            let c = speed_colour((bottom - y) as f64 / (bottom - top).max(1) as f64);
            for x in x0..=x1 {
                let frame = y == top || y == bottom || x == x0 || x == x1;
                let k = 3 * (y * self.width + x);
                self.rgb[k..k + 3].copy_from_slice(if frame { &[0, 0, 0] } else { &c });
            }
        }
    }
}

/// The scene's containers as (min, max) corners, `D` coordinates each; containers that do
/// not parse are left out (the scene was checked when the run was logged).
pub(crate) fn container_boxes(scene: &serde_json::Value) -> Vec<(Vec<f64>, Vec<f64>)> {
    let corner = |v: &serde_json::Value| -> Option<Vec<f64>> {
        Some(v.as_array()?.iter().filter_map(|x| x.as_f64()).collect())
    };
    scene["container"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|c| Some((corner(&c["min"])?, corner(&c["max"])?)))
        .filter(|(lo, hi)| lo.len() == hi.len() && (2..=3).contains(&lo.len()))
        .collect()
}

/// Blue (slow) to red (fast) through cyan, green and yellow.
fn speed_colour(s: f64) -> [u8; 3] {
    let s = s.clamp(0.0, 1.0) * 4.0;
    let (r, g, b) = match s as usize {
        0 => (0.0, s, 1.0),
        1 => (0.0, 1.0, 2.0 - s),
        2 => (s - 2.0, 1.0, 0.0),
        _ => (1.0, (4.0 - s).max(0.0), 0.0),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// How frames are drawn.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Image width (px); the height follows the scene's aspect.
    pub width: usize,
    /// 3D: the axis looked along (0, 1 or 2); the other two span the picture.
    pub axis: usize,
    /// Speed drawn red (m/s); `None`: the largest speed in the log.
    pub max_speed: Option<f64>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 800,
            axis: 1,
            max_speed: None,
        }
    }
}

/// A body's name, position and orientation.
type Placement = (String, Vector3<f64>, UnitQuaternion<f64>);

/// Body samples in their frames (from `/bodies/shapes`) and poses per log time.
pub(crate) struct Bodies {
    pub(crate) shapes: BTreeMap<String, Vec<Vector3<f64>>>,
    pub(crate) poses: BTreeMap<u64, Vec<Placement>>,
}

/// The bodies' samples and poses of a log (render and export share them).
pub(crate) fn bodies(reader: &LogReader) -> Result<Bodies, LogError> {
    let mut b = Bodies {
        shapes: BTreeMap::new(),
        poses: BTreeMap::new(),
    };
    reader.for_each_message(|topic, t, data| {
        if topic == SHAPES {
            if let Ok(u) = SceneUpdate::decode(data) {
                for e in u.entities {
                    let pts = e
                        .spheres
                        .iter()
                        .filter_map(|s| {
                            s.pose
                                .as_ref()?
                                .position
                                .as_ref()
                                .map(|p| Vector3::new(p.x, p.y, p.z))
                        })
                        .collect();
                    b.shapes.insert(e.frame_id, pts);
                }
            }
        } else if topic == BODIES {
            if let Ok(m) = FrameTransforms::decode(data) {
                let list = m
                    .transforms
                    .into_iter()
                    .filter_map(|tf| {
                        let (p, q) = (tf.translation?, tf.rotation?);
                        Some((
                            tf.child_frame_id,
                            Vector3::new(p.x, p.y, p.z),
                            UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)),
                        ))
                    })
                    .collect();
                b.poses.insert(t, list);
            }
        }
    })?;
    Ok(b)
}

/// The two picture axes of a `dim`-dimensional frame.
fn picture_axes(dim: usize, axis: usize) -> (usize, usize) {
    if dim == 2 {
        (0, 1)
    } else {
        match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        }
    }
}

/// Renders every frame of the log into `dir` as `frame_00000.png`, ...; `progress` is
/// called after each frame with (done, total).
pub fn render_frames(
    reader: &LogReader,
    dir: &Path,
    opts: &RenderOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<PathBuf>, LogError> {
    let frames = reader.frames()?;
    let (_, scene) = reader.metadata()?;
    let scene: serde_json::Value = serde_json::from_str(&scene).unwrap_or_default();
    let spacing = scene["spacing"].as_f64().unwrap_or(0.01);
    let dim = if frames[0].fields.contains_key("z") {
        3
    } else {
        2
    };
    if opts.axis > 2 || opts.width < 16 + COLOUR_BAR {
        return Err(LogError::Content {
            path: dir.display().to_string(),
            message: format!(
                "axis {} / width {}: need axis 0-2 and width >= 64",
                opts.axis, opts.width
            ),
        });
    }
    let (ax, ay) = picture_axes(dim, opts.axis);
    let names = ["x", "y", "z"];
    for (k, f) in frames.iter().enumerate() {
        if let Some(missing) = names[..dim].iter().find(|n| !f.fields.contains_key(**n)) {
            return Err(LogError::Content {
                path: dir.display().to_string(),
                message: format!(
                    "frame {k} (t = {} s) has no `{missing}` field: positions are needed to \
                     render",
                    f.time
                ),
            });
        }
    }
    let col = |f: &Frame, a: usize| f.fields.get(names[a]).cloned().unwrap_or_default();
    let bodies = bodies(reader)?;
    // A fixed view: the box of every frame and body sample, plus a margin.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut grow = |x: f64, y: f64| {
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    };
    for f in &frames {
        for (x, y) in col(f, ax).iter().zip(col(f, ay).iter()) {
            if x.is_finite() && y.is_finite() {
                grow(*x, *y);
            }
        }
    }
    let world = |name: &str, p: &Vector3<f64>, t: u64| -> Option<Vector3<f64>> {
        let (_, list) = bodies.poses.range(..=t).next_back()?;
        let (_, tr, q) = list.iter().find(|(n, _, _)| n == name)?;
        Some(tr + q * p)
    };
    for (&t, list) in &bodies.poses {
        for (name, _, _) in list {
            for p in bodies.shapes.get(name).into_iter().flatten() {
                if let Some(w) = world(name, p, t).filter(|w| w.iter().all(|c| c.is_finite())) {
                    grow(w[ax], w[ay]);
                }
            }
        }
    }
    // The walls in 3D coordinates (z = 0 in 2D), so the picture axes index them.
    let pad = |c: &[f64]| [c[0], c[1], c.get(2).copied().unwrap_or(0.0)];
    let walls: Vec<([f64; 3], [f64; 3])> = container_boxes(&scene)
        .iter()
        .map(|(lo, hi)| (pad(lo), pad(hi)))
        .collect();
    for (a, b) in &walls {
        grow(a[ax], a[ay]);
        grow(b[ax], b[ay]);
    }
    let margin = 2.0 * spacing;
    let (lo, hi) = (
        [lo[0] - margin, lo[1] - margin],
        [hi[0] + margin, hi[1] + margin],
    );
    let scale = (opts.width - COLOUR_BAR) as f64 / (hi[0] - lo[0]);
    let height = (((hi[1] - lo[1]) * scale).ceil() as usize).clamp(16, 8 * opts.width);
    let to_px = |x: f64, y: f64| ((x - lo[0]) * scale, height as f64 - (y - lo[1]) * scale);
    let speed = |f: &Frame, i: usize| {
        (0..dim)
            .map(|a| {
                f.fields
                    .get(&format!("v{}", names[a]))
                    .map_or(0.0, |v| v[i] * v[i])
            })
            .sum::<f64>()
            .sqrt()
    };
    let vmax = opts.max_speed.unwrap_or_else(|| {
        frames
            .iter()
            .flat_map(|f| (0..f.len()).map(move |i| speed(f, i)))
            .fold(1e-9, f64::max)
    });
    std::fs::create_dir_all(dir).map_err(|source| LogError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let r = (0.5 * spacing * scale).max(1.0);
    let mut out = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let mut img = Image::new(opts.width, height);
        let (xs, ys) = (col(f, ax), col(f, ay));
        for i in 0..f.len() {
            let (px, py) = to_px(xs[i], ys[i]);
            img.disc(px, py, r, speed_colour(speed(f, i) / vmax));
        }
        for (a, b) in &walls {
            let (x0, y0) = to_px(a[ax], a[ay]);
            let (x1, y1) = to_px(b[ax], b[ay]);
            for (p, q) in [
                ((x0, y0), (x1, y0)),
                ((x1, y0), (x1, y1)),
                ((x1, y1), (x0, y1)),
                ((x0, y1), (x0, y0)),
            ] {
                img.line(p, q, [110, 110, 110]);
            }
        }
        img.colour_bar();
        let t = (f.time * 1e9).round() as u64;
        for (name, pts) in &bodies.shapes {
            for p in pts {
                if let Some(w) = world(name, p, t) {
                    let (px, py) = to_px(w[ax], w[ay]);
                    img.disc(px, py, r, [60, 60, 60]);
                }
            }
        }
        let path = dir.join(format!("frame_{k:05}.png"));
        img.save(
            &path,
            &format!(
                "splashdown frame {k}, t = {} s; colour: speed from 0 (blue, bottom of the bar) \
                 to {vmax} m/s (red, top)",
                f.time
            ),
        )?;
        out.push(path);
        progress(k + 1, frames.len());
    }
    Ok(out)
}
