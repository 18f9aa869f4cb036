//! SVG plots (plotters) of a measured curve with its error bars beside its predictions.

use std::path::Path;

use crate::cli::CliError;
use crate::scene::Curve;
use plotters::prelude::*;

mod marks;
use marks::draw_series;

/// Okabe–Ito colours, distinguishable with the common colour-vision deficiencies.
const COLOURS: [RGBColor; 7] = [
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// A point's coordinate on an axis: `log10` on a log axis (where only positive values can be
/// drawn), the value itself on a linear one.
fn axis(v: f64, log: bool) -> Option<f64> {
    match log {
        true if v > 0.0 && v.is_finite() => Some(v.log10()),
        true => None,
        false => v.is_finite().then_some(v),
    }
}

/// A tick label that can be read at every scale: `10^v` on a log axis (two figures); on a linear one, plain
/// decimals with as many places as the axis span needs, scientific notation for very small or
/// large values.
fn tick(v: f64, log: bool, span: f64) -> String {
    if log {
        return two_figures(10f64.powf(v));
    }
    let big = v.abs().max(span);
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&big) {
        format!("{v:.2e}")
    } else {
        // Ticks can be as fine as a twentieth of the span (0.45 beside 0.5 must not read 0.4):
        // places for that, trailing zeros dropped.
        let places = (-(span / 20.0).log10().floor()).clamp(0.0, 6.0) as usize;
        fixed(v, places)
    }
}

/// `x > 0` to two significant figures: `0.32`, `6.3`, `1`, `16`, and `3.2e-5` outside
/// `[0.001, 10⁴)`.
fn two_figures(x: f64) -> String {
    let e = x.log10().floor();
    if !(-3.0..4.0).contains(&e) {
        return format!("{x:.1e}").replace(".0e", "e");
    }
    fixed(x, (1.0 - e).max(0.0) as usize)
}

/// `v` with `places` decimals, trailing zeros (and a bare point) dropped.
fn fixed(v: f64, places: usize) -> String {
    let s = format!("{v:.places$}");
    match s.contains('.') {
        true => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        false => s,
    }
}

/// A point with its error bar: `(x, low, y, high)`.
type Bar = (f64, f64, f64, f64);
/// A prediction's label and its points.
type Line<'a> = (&'a str, Vec<(f64, f64)>);

/// The curve's points `(x, y − SE, y, y + SE)` and its predictions' lines, in axis
/// coordinates; what a log axis cannot show is left off.
fn on_axes(curve: &Curve) -> (Vec<Bar>, Vec<Line<'_>>) {
    let [lx, ly] = curve.log_axes;
    let pts = (0..curve.x.len())
        .filter_map(|k| {
            let (y, e) = (curve.y[k], curve.se[k].max(0.0));
            let x = axis(curve.x[k], lx)?;
            let mid = axis(y, ly)?;
            // A log axis cannot show a bar below zero: it stops at the point.
            let lo = axis(y - e, ly).unwrap_or(mid);
            let hi = axis(y + e, ly).unwrap_or(mid);
            Some((x, lo, mid, hi))
        })
        .collect();
    let lines = curve
        .predictions
        .iter()
        .map(|pred| {
            let (label, p) = (&pred.label, &pred.values);
            let line = curve
                .x
                .iter()
                .zip(p)
                .filter_map(|(&x, &y)| Some((axis(x, lx)?, axis(y, ly)?)))
                .collect();
            (label.as_str(), line)
        })
        .collect();
    (pts, lines)
}

/// Draws `curve` to `path` (its folder created if missing; written to a temporary name, then
/// renamed), on the axes its [`Curve::log_axes`] asks for.
pub fn curve(curve: &Curve, title: &str, path: &Path) -> Result<(), CliError> {
    let [lx, ly] = curve.log_axes;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(CliError::drawing)?;
        let (pts, lines) = on_axes(curve);
        let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let mut ys: Vec<f64> = pts.iter().map(|p| p.2).collect();
        ys.extend(lines.iter().flat_map(|(_, l)| l.iter().map(|q| q.1)));
        let (x0, x1) = bounds(&xs);
        let (y0, y1) = bounds(&ys);
        let axes = Axes {
            title,
            labels: [curve.x_label.as_str(), curve.y_label.as_str()],
            ranges: [(x0, x1), (y0, y1)],
            log: [lx, ly],
        };
        let mut chart = axes.draw(&root)?;
        chart
            .draw_series(
                pts.iter()
                    .map(|&(x, lo, y, hi)| ErrorBar::new_vertical(x, lo, y, hi, BLACK.filled(), 4)),
            )
            .map_err(CliError::drawing)?
            .label("measured")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
        for (k, (label, line)) in lines.into_iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(line, c.stroke_width(2)))
                .map_err(CliError::drawing)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(CliError::drawing)?;
        root.present().map_err(CliError::drawing)?;
    }
    write_svg(path, svg)
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Filled circles joined by a line.
    Circles,
    /// Filled triangles joined by a line.
    Triangles,
    /// Open circles with error bars, not joined (measurements).
    Bars,
    /// Crosses, not joined: a prediction made at each point's own inputs.
    Crosses,
    /// A dashed grey line with open rings on its points (a Pareto front).
    Front,
    /// A plain line (a prediction).
    Line,
    /// A dashed line.
    Dashed,
    /// A dotted line.
    Dotted,
}

/// One point of a [`Series`]: `y` with its error bar `[lo, hi]` (equal to `y` for none) and a
/// label written beside it (the knob's setting), in data units.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Lower end of the error bar.
    pub lo: f64,
    /// Upper end of the error bar.
    pub hi: f64,
    /// Text beside the point (empty for none).
    pub label: String,
}

impl Point {
    /// An unlabelled point `y ± se` at `x`.
    pub fn new(x: f64, y: f64, se: f64) -> Self {
        Self {
            x,
            y,
            lo: y - se,
            hi: y + se,
            label: String::new(),
        }
    }

    /// The points `(x[k], y(k) ± se(k))` that a figure's logarithmic x axis can show: those
    /// with `x > 0` and a finite `y`.
    pub fn along(x: &[f64], y: &dyn Fn(usize) -> (f64, f64)) -> Vec<Self> {
        (0..x.len())
            .filter(|&k| x[k] > 0.0 && y(k).0.is_finite())
            .map(|k| {
                let (v, se) = y(k);
                Self::new(x[k], v, se)
            })
            .collect()
    }

    /// The point with `label` written beside it.
    pub fn labelled(self, label: String) -> Self {
        Self { label, ..self }
    }
}

/// A labelled set of points on a [`Figure`]; `colour` indexes the palette. An empty label
/// leaves the series out of the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Palette index.
    pub colour: usize,
    /// How the points are drawn.
    pub mark: Mark,
    /// The points.
    pub points: Vec<Point>,
}

/// Several series on one pair of log–log axes: the bench's error-against-cost pictures.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Abscissa label, with units.
    pub x_label: String,
    /// Ordinate label, with units.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Where the legend goes (where the data leave room).
    pub legend: Legend,
    /// A linear ordinate (for values that change sign).
    pub linear_y: bool,
    /// A linear abscissa (times of a series, speeds of a distribution); logarithmic otherwise.
    pub linear_x: bool,
}

/// A corner of the plotting area for a [`Figure`]'s legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right.
    #[default]
    UpperRight,
    /// Lower left.
    LowerLeft,
    /// Upper left.
    UpperLeft,
}

/// A point in axis coordinates (log10 on a log axis, `None` where it cannot be shown); its bar
/// clipped to what a log axis can show.
fn log_point(p: &Point, [log_x, log_y]: [bool; 2]) -> Option<(f64, f64, f64, f64)> {
    let (x, y) = (axis(p.x, log_x)?, axis(p.y, log_y)?);
    let lo = axis(p.lo, log_y).unwrap_or(y).min(y);
    let hi = axis(p.hi, log_y).unwrap_or(y).max(y);
    Some((x, lo, y, hi))
}

/// A point placed on log axes, `(x, lo, y, hi, label)`.
type Placed<'a> = (f64, f64, f64, f64, &'a str);

/// Draws `fig` on its axes (log–log unless `linear_x`/`linear_y`) to `path` (an SVG, written to a temporary name, then renamed).
pub fn figure(fig: &Figure, path: &Path) -> Result<(), CliError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(CliError::drawing)?;
        let pts: Vec<Vec<Placed<'_>>> = fig
            .series
            .iter()
            .map(|s| {
                s.points
                    .iter()
                    .filter_map(|p| {
                        log_point(p, [!fig.linear_x, !fig.linear_y])
                            .map(|(x, lo, y, hi)| (x, lo, y, hi, p.label.as_str()))
                    })
                    .collect()
            })
            .collect();
        let xs: Vec<f64> = pts.iter().flatten().map(|p| p.0).collect();
        let ys: Vec<f64> = pts.iter().flatten().flat_map(|p| [p.1, p.3]).collect();
        // At least half a decade on each log axis, so that ticks are distinct around one point.
        let (x0, x1) = match fig.linear_x {
            true => bounds(&xs),
            false => widened(bounds(&xs), 0.5),
        };
        let (y0, y1) = match fig.linear_y {
            true => bounds(&ys),
            false => widened(bounds(&ys), 0.5),
        };
        // Room on the right for the labels of the last points.
        let x1 = x1 + 0.08 * (x1 - x0);
        let axes = Axes {
            title: fig.title.as_str(),
            labels: [fig.x_label.as_str(), fig.y_label.as_str()],
            ranges: [(x0, x1), (y0, y1)],
            log: [!fig.linear_x, !fig.linear_y],
        };
        let mut chart = axes.draw(&root)?;
        for (s, p) in fig.series.iter().zip(&pts) {
            draw_series(&mut chart, s, p)?;
        }
        let corner = match fig.legend {
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        };
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(CliError::drawing)?;
        root.present().map_err(CliError::drawing)?;
    }
    write_svg(path, svg)
}

type LogChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The frame of a picture: title, axis labels, ranges in axis coordinates (log10 on a log axis)
/// and readable tick labels ([`tick`]).
struct Axes<'t> {
    title: &'t str,
    labels: [&'t str; 2],
    ranges: [(f64, f64); 2],
    log: [bool; 2],
}

impl Axes<'_> {
    /// The chart with its mesh and labelled ticks drawn on `root`.
    fn draw<'a, 'b>(
        &self,
        root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    ) -> Result<LogChart<'a, 'b>, CliError> {
        let [(x0, x1), (y0, y1)] = self.ranges;
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(CliError::drawing)?;
        let [lx, ly] = self.log;
        let (xf, yf) = (
            |v: &f64| tick(*v, lx, x1 - x0),
            |v: &f64| tick(*v, ly, y1 - y0),
        );
        chart
            .configure_mesh()
            .x_desc(self.labels[0])
            .y_desc(self.labels[1])
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .draw()
            .map_err(CliError::drawing)?;
        Ok(chart)
    }
}

/// Writes `svg` to `path` (its folder created if missing) under a temporary name, then renames.
pub(crate) fn write_svg(path: &Path, svg: String) -> Result<(), CliError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| CliError::file(dir, e))?;
    }
    swirl_io::atomic::write(path, svg.as_bytes()).map_err(|e| CliError::file(path, e))
}

/// `(lo, hi)` widened symmetrically to a span of at least `span`.
fn widened((lo, hi): (f64, f64), span: f64) -> (f64, f64) {
    let extra = 0.5 * (span - (hi - lo)).max(0.0);
    (lo - extra, hi + extra)
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_readable_at_every_scale() {
        // Log axes: 10^v to two figures.
        let log: Vec<String> = [-5.0, -0.5, 0.0, 0.8, 1.2, 4.5]
            .iter()
            .map(|&v| tick(v, true, 1.0))
            .collect();
        assert_eq!(log, ["1e-5", "0.32", "1", "6.3", "16", "3.2e4"]);
        // Linear axes: scientific for tiny values (the C_vv of a glass, ~1e-6), else decimals
        // as fine as the span needs.
        assert_eq!(tick(1.2e-6, false, 2e-6), "1.20e-6");
        assert_eq!(tick(0.985, false, 0.02), "0.985");
        assert_eq!(tick(250.0, false, 1000.0), "250");
        assert_eq!(tick(0.0, false, 1.0), "0");
        // Ticks every 0.05 over a span of 0.5 (the PIV C_vv) stay distinct.
        let labels: Vec<String> = (1..10).map(|k| tick(0.05 * k as f64, false, 0.5)).collect();
        assert_eq!(
            labels,
            [
                "0.05", "0.1", "0.15", "0.2", "0.25", "0.3", "0.35", "0.4", "0.45"
            ]
        );
    }
}
