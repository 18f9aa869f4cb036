//! A grey-scale map over two categorical axes (the paper's Fig. 2: log τ_α over τ and T_eff),
//! each cell shaded by its value between the map's smallest (white) and largest (black), its
//! value written in it, and cells at a bound (`≥`) outlined and marked.

use std::path::Path;

use crate::cli::CliError;
use plotters::prelude::*;

/// One map.
#[derive(Debug, Clone, PartialEq)]
pub struct GreyMap {
    /// Title.
    pub title: String,
    /// Abscissa name and the labels of its columns, left to right.
    pub x: (String, Vec<String>),
    /// Ordinate name and the labels of its rows, bottom to top.
    pub y: (String, Vec<String>),
    /// `values[row][column]`: the shade's value (e.g. log10 τ_α), NaN for none.
    pub values: Vec<Vec<f64>>,
    /// The text of each cell (e.g. `≥ 500`).
    pub text: Vec<Vec<String>>,
    /// Cells whose value is only a bound (outlined in red).
    pub bound: Vec<Vec<bool>>,
    /// What the shade means, for the caption line under the title.
    pub shade: String,
}

/// Draws `map` to `path` (SVG, written to a temporary name, then renamed).
pub fn grey_map(map: &GreyMap, path: &Path) -> Result<(), CliError> {
    let (nx, ny) = (map.x.1.len(), map.y.1.len());
    let finite: Vec<f64> = map
        .values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (160 + 110 * nx as u32, 150 + 60 * ny as u32))
            .into_drawing_area();
        let err = |e: DrawingAreaErrorKind<std::io::Error>| CliError::drawing(e);
        root.fill(&WHITE).map_err(err)?;
        let (_, h) = root.dim_in_pixel();
        let note = ("sans-serif", 12).into_font().color(&BLACK);
        root.draw_text(&map.shade, &note, (12, h as i32 - 16))
            .map_err(err)?;
        let root = root.margin(0, 18, 0, 0);
        let mut chart = ChartBuilder::on(&root)
            .caption(map.title.as_str(), ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(CliError::drawing)?;
        let label = |labels: &[String], v: f64| {
            let k = (v - 0.5).round();
            if (v - 0.5 - k).abs() < 1e-9 && k >= 0.0 && (k as usize) < labels.len() {
                labels[k as usize].clone()
            } else {
                String::new()
            }
        };
        let (xl, yl) = (&map.x.1, &map.y.1);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(2 * nx + 1)
            .y_labels(2 * ny + 1)
            .x_label_formatter(&|v| label(xl, *v))
            .y_label_formatter(&|v| label(yl, *v))
            .x_desc(map.x.0.as_str())
            .y_desc(map.y.0.as_str())
            .draw()
            .map_err(CliError::drawing)?;
        for r in 0..ny {
            for c in 0..nx {
                draw_cell(&mut chart, map, (r, c), (lo, hi))?;
            }
        }
        root.present().map_err(err)?;
    }
    super::plot::write_svg(path, svg)
}

type MapChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Cell `(row, column)`: its grey (the value between `lo` and `hi`), a red outline when it is a
/// bound, and its text.
fn draw_cell(
    chart: &mut MapChart<'_, '_>,
    map: &GreyMap,
    (r, c): (usize, usize),
    (lo, hi): (f64, f64),
) -> Result<(), CliError> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let err = |e: DrawingAreaErrorKind<std::io::Error>| CliError::drawing(e);
    let v = map.values[r][c];
    let shade = if v.is_finite() && hi > lo {
        (v - lo) / (hi - lo)
    } else {
        0.0
    };
    let g = (255.0 * (1.0 - shade)).round() as u8;
    let fill = if v.is_finite() {
        RGBColor(g, g, g)
    } else {
        RGBColor(230, 200, 200)
    };
    let (x0, y0) = (c as f64, r as f64);
    let rect = Rectangle::new([(x0, y0), (x0 + 1.0, y0 + 1.0)], fill.filled());
    chart.draw_series(std::iter::once(rect)).map_err(err)?;
    if map.bound[r][c] {
        let red = RGBColor(200, 30, 30).stroke_width(3);
        let outline = Rectangle::new([(x0 + 0.04, y0 + 0.04), (x0 + 0.96, y0 + 0.96)], red);
        chart.draw_series(std::iter::once(outline)).map_err(err)?;
    }
    let ink = if shade > 0.55 { WHITE } else { BLACK };
    let style = ("sans-serif", 13)
        .into_font()
        .color(&ink)
        .pos(Pos::new(HPos::Center, VPos::Center));
    let text = Text::new(map.text[r][c].clone(), (x0 + 0.5, y0 + 0.5), style);
    chart.draw_series(std::iter::once(text)).map_err(err)?;
    Ok(())
}
