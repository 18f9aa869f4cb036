//! The merged table of a sweep drawn: one figure per merged column against the first axis (log
//! axes, as the field draws τ_α, T_eff and τ), one series per value of the second axis, replica
//! means with their standard errors; an incomplete merge says so in the title.

use super::plot::{Figure, Legend, Mark, Point, Series, figure};
use crate::cli::CliError;
use crate::sweep::{Manifest, MergeReport};

/// `ROOT/plots/COLUMN.svg` for each column of `m`, when the first axis is numeric.
pub(crate) fn draw(m: &Manifest, r: &MergeReport) -> Result<(), CliError> {
    let axes: Vec<&String> = m.keys.iter().filter(|k| *k != "seed").collect();
    let Some(x_key) = axes.first() else {
        return Ok(());
    };
    let group_key = axes.get(1);
    let dir = m.root.join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| CliError::file(&dir, e))?;
    for (c, column) in m.columns.iter().enumerate() {
        let mut groups: Vec<(String, Vec<Point>)> = Vec::new();
        for p in &r.points {
            let Some(x) = p.axes.get(*x_key).and_then(|v| v.parse::<f64>().ok()) else {
                continue;
            };
            let g = group_key
                .and_then(|k| p.axes.get(*k))
                .cloned()
                .unwrap_or_default();
            let se = if p.standard_error[c].is_finite() {
                p.standard_error[c]
            } else {
                0.0
            };
            if !p.mean[c].is_finite() {
                continue;
            }
            let point = Point::new(x, p.mean[c], se);
            match groups.iter_mut().find(|(label, _)| *label == g) {
                Some((_, pts)) => pts.push(point),
                None => groups.push((g, vec![point])),
            }
        }
        let linear_y = groups.iter().flat_map(|g| &g.1).any(|p| p.y <= 0.0);
        let series = groups
            .into_iter()
            .enumerate()
            .map(|(k, (label, points))| Series {
                label: group_key.map_or(String::new(), |g| format!("{} = {label}", short(g))),
                colour: k,
                mark: Mark::Circles,
                points,
            })
            .collect();
        let incomplete = if r.incomplete {
            format!(" (INCOMPLETE: {} runs missing)", r.missing.len())
        } else {
            String::new()
        };
        let fig = Figure {
            title: format!("{}: {column}{incomplete}", m.name),
            x_label: short(x_key).to_string(),
            y_label: column.clone(),
            series,
            legend: Legend::UpperLeft,
            linear_y,
            linear_x: false,
        };
        let name = column.replace(['.', '/'], "_");
        figure(&fig, &dir.join(format!("{name}.svg")))?;
    }
    Ok(())
}

fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}
