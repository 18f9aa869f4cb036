//! A series' marks on a plot: points, error bars, lines and their legend entries.

use plotters::prelude::*;

use super::{COLOURS, LogChart, Mark, Placed, Series};
use crate::cli::CliError;

/// A legend entry for `drawn`, unless the label is empty.
macro_rules! legend {
    ($drawn:expr, $label:expr, $mark:expr) => {
        if !$label.is_empty() {
            $drawn.label($label).legend($mark);
        }
    };
}

/// One series' marks and its legend entry (none for an empty label).
fn draw_marks<'a, 'b>(
    chart: &mut LogChart<'a, 'b>,
    s: &Series,
    pts: &[Placed<'_>],
) -> Result<(), CliError>
where
    'b: 'a,
{
    let c = COLOURS[s.colour % COLOURS.len()];
    let grey = RGBColor(110, 110, 110);
    let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
    let err = |e: DrawingAreaErrorKind<std::io::Error>| CliError::drawing(e);
    let label = s.label.as_str();
    match s.mark {
        Mark::Circles | Mark::Triangles | Mark::Crosses => draw_points(chart, s, &line)?,
        Mark::Bars => {
            chart
                .draw_series(pts.iter().map(|&(x, lo, y, hi, _)| {
                    ErrorBar::new_vertical(x, lo, y, hi, c.stroke_width(1), 6)
                }))
                .map_err(err)?;
            let drawn = chart
                .draw_series(line.iter().map(|&p| Circle::new(p, 3, c.stroke_width(1))))
                .map_err(err)?;
            legend!(drawn, label, move |(x, y)| Circle::new(
                (x + 10, y),
                3,
                c.stroke_width(1)
            ));
        }
        Mark::Front => {
            chart
                .draw_series(DashedLineSeries::new(
                    line.clone(),
                    6,
                    4,
                    grey.stroke_width(2),
                ))
                .map_err(err)?;
            let drawn = chart
                .draw_series(
                    line.iter()
                        .map(|&p| Circle::new(p, 9, grey.stroke_width(2))),
                )
                .map_err(err)?;
            legend!(drawn, label, move |(x, y)| Circle::new(
                (x + 10, y),
                7,
                grey.stroke_width(2)
            ));
        }
        Mark::Line | Mark::Dashed | Mark::Dotted => draw_line(chart, s, line)?,
    }
    Ok(())
}

/// Filled circles or triangles joined by a line, or crosses alone, with the legend entry.
fn draw_points<'a, 'b>(
    chart: &mut LogChart<'a, 'b>,
    s: &Series,
    line: &[(f64, f64)],
) -> Result<(), CliError>
where
    'b: 'a,
{
    let c = COLOURS[s.colour % COLOURS.len()];
    let err = |e: DrawingAreaErrorKind<std::io::Error>| CliError::drawing(e);
    let label = s.label.as_str();
    match s.mark {
        Mark::Circles | Mark::Triangles => {
            chart
                .draw_series(LineSeries::new(line.to_vec(), c.stroke_width(2)))
                .map_err(err)?;
            if s.mark == Mark::Triangles {
                let drawn = chart
                    .draw_series(line.iter().map(|&p| TriangleMarker::new(p, 6, c.filled())))
                    .map_err(err)?;
                legend!(drawn, label, move |(x, y)| TriangleMarker::new(
                    (x + 10, y),
                    6,
                    c.filled()
                ));
            } else {
                let drawn = chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 4, c.filled())))
                    .map_err(err)?;
                legend!(drawn, label, move |(x, y)| Circle::new(
                    (x + 10, y),
                    4,
                    c.filled()
                ));
            }
        }
        Mark::Crosses => {
            let drawn = chart
                .draw_series(line.iter().map(|&p| Cross::new(p, 5, c.stroke_width(2))))
                .map_err(err)?;
            legend!(drawn, label, move |(x, y)| Cross::new(
                (x + 10, y),
                5,
                c.stroke_width(2)
            ));
        }
        _ => {}
    }
    Ok(())
}

/// A plain, dashed or dotted line through the points, with its legend entry.
fn draw_line<'a, 'b>(
    chart: &mut LogChart<'a, 'b>,
    s: &Series,
    line: Vec<(f64, f64)>,
) -> Result<(), CliError>
where
    'b: 'a,
{
    let style = COLOURS[s.colour % COLOURS.len()].stroke_width(2);
    let label = s.label.as_str();
    let err = |e: DrawingAreaErrorKind<std::io::Error>| CliError::drawing(e);
    // The legend draws the line's own style: solid, dashed (two dashes) or dotted (four dots).
    let segment = move |a: i32, b: i32| PathElement::new(vec![(a, 0), (b, 0)], style);
    match s.mark {
        Mark::Dashed => {
            let drawn = chart
                .draw_series(DashedLineSeries::new(line, 8, 5, style))
                .map_err(err)?;
            if !label.is_empty() {
                drawn.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x, y)) + segment(0, 8) + segment(12, 20)
                });
            }
        }
        Mark::Dotted => {
            let drawn = chart
                .draw_series(DashedLineSeries::new(line, 2, 4, style))
                .map_err(err)?;
            if !label.is_empty() {
                drawn.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + segment(0, 2)
                        + segment(6, 8)
                        + segment(12, 14)
                        + segment(18, 20)
                });
            }
        }
        _ => {
            let drawn = chart
                .draw_series(LineSeries::new(line, style))
                .map_err(err)?;
            if !label.is_empty() {
                drawn
                    .label(label)
                    .legend(move |(x, y)| EmptyElement::at((x, y)) + segment(0, 20));
            }
        }
    }
    Ok(())
}

/// One series: its marks, its legend entry, and the label beside each point.
pub(super) fn draw_series<'a, 'b>(
    chart: &mut LogChart<'a, 'b>,
    s: &Series,
    pts: &[Placed<'_>],
) -> Result<(), CliError>
where
    'b: 'a,
{
    draw_marks(chart, s, pts)?;
    let c = COLOURS[s.colour % COLOURS.len()];
    let err = |e: DrawingAreaErrorKind<std::io::Error>| CliError::drawing(e);
    let font = ("sans-serif", 11).into_font().color(&c);
    chart
        .draw_series(
            pts.iter()
                .filter(|p| !p.4.is_empty())
                .map(|&(x, _, y, _, label)| {
                    EmptyElement::at((x, y)) + Text::new(label.to_string(), (7, -12), font.clone())
                }),
        )
        .map_err(err)?;
    Ok(())
}
