//! A per-step statistic of one or more logs against simulated time, as an SVG chart with
//! axes, units and a legend naming each log (`splashdown replay --plot FILE.svg`), drawn
//! with the `plotters` crate. SVG keeps the labels as text, so no font files are needed.

use crate::reader::LogReader;
use crate::LogError;
use plotters::prelude::*;
use std::path::Path;

/// The axis label of a `/stats` field (its meaning and unit, `sph_core::StepStats`); other
/// numeric fields are labelled by name.
pub fn field_label(field: &str) -> String {
    let label = match field {
        "dt" => "step size Δt (s)",
        "iterations" => "pressure iterations per step",
        "divergence_iterations" => "divergence-solve iterations per step",
        "solver_density_error" => "solver's density error at its last iteration (1)",
        "divergence_error" => "divergence error at its last iteration (1)",
        "fluid_fluid_pairs" => "fluid-fluid pairs per step",
        "fluid_boundary_pairs" => "fluid-boundary pairs per step",
        "active_boundary" => "active boundary particles",
        "max_density_error" => "max density error max(ρ/ρ0 − 1, 0)",
        "mean_density_error" => "mean density error max(ρ/ρ0 − 1, 0)",
        "near_wall_density_error" => "near-wall density error ρ/ρ0 − 1 (signed)",
        "near_wall_particles" => "submerged near-wall particles",
        "kinetic_energy" => "fluid kinetic energy (J; J/m in 2D)",
        "escaped_particles" => "escaped particles",
        "penetrating_particles" => "particles behind a wall",
        _ => return field.to_string(),
    };
    label.to_string()
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(30, 80, 220),
    RGBColor(220, 40, 40),
    RGBColor(30, 160, 60),
    RGBColor(150, 60, 180),
    RGBColor(230, 140, 20),
    RGBColor(20, 160, 170),
];

/// Plots `field` of every `/stats` message against time, one line per log (labelled with
/// the log's file name), into the SVG file `path` (`width` x `height` pixels). An unknown
/// field, or one no log has, is an error naming it.
pub fn plot_field(
    logs: &[&LogReader],
    field: &str,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<(), LogError> {
    let content = |message: String| LogError::Content {
        path: path.display().to_string(),
        message,
    };
    if path.extension().and_then(|e| e.to_str()) != Some("svg") {
        return Err(content(
            "plots are written as SVG (their labels need no font files): name the file .svg".into(),
        ));
    }
    let mut series = Vec::new();
    for r in logs {
        let points: Vec<(f64, f64)> = r
            .stats()?
            .iter()
            .filter_map(|s| Some((s.get("time")?.as_f64()?, s.get(field)?.as_f64()?)))
            .collect();
        let name = Path::new(r.path())
            .file_name()
            .map_or_else(|| r.path().to_string(), |n| n.to_string_lossy().into());
        series.push((name, points));
    }
    if series.iter().all(|(_, p)| p.is_empty()) {
        return Err(content(format!(
            "no `/stats` message has a numeric `{field}` (fields: step, time, dt, iterations, \
             fluid_fluid_pairs, fluid_boundary_pairs, max_density_error, mean_density_error, \
             kinetic_energy, ...)"
        )));
    }
    let all = || series.iter().flat_map(|(_, p)| p.iter());
    let t_max = all().map(|p| p.0).fold(1e-12, f64::max);
    let (lo, hi) = all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (y_lo, y_hi) = if lo >= 0.0 {
        (0.0, if hi > 0.0 { 1.1 * hi } else { 1.0 })
    } else {
        let pad = 0.1 * (hi - lo).max(lo.abs() * 1e-3);
        (lo - pad, hi + pad)
    };
    let drawn = (|| -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(field_label(field), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_max, y_lo..y_hi)?;
        chart
            .configure_mesh()
            .x_desc("simulated time (s)")
            .y_desc(field_label(field))
            .draw()?;
        for (k, (name, points)) in series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    colour.stroke_width(2),
                ))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
        Ok(())
    })();
    drawn.map_err(|e| content(format!("could not draw the plot: {e}")))
}
