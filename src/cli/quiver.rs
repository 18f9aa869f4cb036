//! Panel A of the experiment: one PIV frame as arrows over the field of view, masked vectors
//! marked with a red cross. Arrows are scaled so that the median speed draws 0.8 grid spacings;
//! the caption states the scale in the data's units.

use crate::cli::CliError;
use std::path::Path;

use plotters::prelude::*;
use swirl_analysis::VelocityField;

/// Draws `field` to `path` (SVG; temporary name, then renamed), lengths in `length`, velocities
/// in `length/time`.
pub(crate) fn quiver(
    field: &VelocityField,
    title: &str,
    (length, time): (&str, &str),
    path: &Path,
) -> Result<(), CliError> {
    let pos = field.positions();
    let [dx, dy] = field.spacing();
    let (nx, ny) = field.shape();
    let valid: Vec<usize> = (0..pos.len()).filter(|&k| field.is_valid(k)).collect();
    let mut speeds: Vec<f64> = valid.iter().map(|&k| field.velocity()[k].norm()).collect();
    speeds.sort_by(f64::total_cmp);
    let median = speeds.get(speeds.len() / 2).copied().unwrap_or(0.0);
    let scale = if median > 0.0 {
        0.8 * dx.min(dy) / median
    } else {
        0.0
    };
    let o = field.origin();
    let (x0, x1) = (o.x - dx, o.x + nx as f64 * dx);
    let (y0, y1) = (o.y - dy, o.y + ny as f64 * dy);
    // The picture keeps the field's aspect ratio.
    let width = 900u32;
    let height =
        ((width as f64 - 120.0) * (y1 - y0) / (x1 - x0) + 140.0).clamp(200.0, 1400.0) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let caption = format!(
            "{title} (arrow of one grid spacing {:.3} {length}: {:.3} {length}/{time})",
            dx.min(dy),
            if scale > 0.0 { dx.min(dy) / scale } else { 0.0 }
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(format!("x ({length})"))
            .y_desc(format!("y ({length})"))
            .draw()?;
        let arrows = valid.iter().map(|&k| {
            let (p, v) = (pos[k], field.velocity()[k] * scale);
            let tip = (p.x + v.x, p.y + v.y);
            // A head of two strokes at ±25° back from the tip, a third of the arrow long.
            let back = |a: f64| {
                let (c, s) = (a.cos(), a.sin());
                (
                    tip.0 - (c * v.x - s * v.y) / 3.0,
                    tip.1 - (s * v.x + c * v.y) / 3.0,
                )
            };
            let head = [back(0.44), tip, back(-0.44)];
            [
                PathElement::new(vec![(p.x, p.y), tip], BLACK.stroke_width(1)),
                PathElement::new(head.to_vec(), BLACK.stroke_width(1)),
            ]
        });
        chart.draw_series(arrows.flatten())?;
        let masked = (0..pos.len()).filter(|&k| !field.is_valid(k));
        chart.draw_series(
            masked.map(|k| Cross::new((pos[k].x, pos[k].y), 3, RED.stroke_width(1))),
        )?;
        root.present()?;
    }
    super::plot::write_svg(path, svg)
}
