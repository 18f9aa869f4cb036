//! `fig2`: the glassy phase diagram — τ_α (the first lag at which F_s(2π/σ̄, t) falls below ½,
//! drift removed) over the persistence time τ (with the thermal column, passive Brownian motion
//! at T = T_eff) and T_eff, for soft disks and the SPV model, as the paper's grey-scale map; and
//! ⟨v²⟩/v0² against ξ_T/a for every active run from the same merge. At `quick` scale the
//! built-in sweeps run here; at `paper` scale a finished sweep (`swirl sweep submit --slurm`) is
//! merged from `runs/sweeps/fig2-MODEL-paper`.

use crate::cli::CliError;
use std::path::{Path, PathBuf};

use super::report::{Row, Section, Tolerance, Value};
use super::{Scale, Writer};
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::cli::plot_map::{GreyMap, grey_map};
use crate::sweep::{
    Manifest, MergeReport, SweepSpec, default_root, merge, plan, run_local, status,
};

const TAU: &str = "dynamics.persistence_time";
const TEFF: &str = "dynamics.effective_temperature";
/// The merged columns the figure reads, in the specs' order.
const COLUMNS: [&str; 7] = [
    "tau_alpha.value",
    "tau_alpha.reached",
    "tau_alpha.last_above",
    "mean_square_velocity",
    "speed",
    "moduli.shear",
    "particles",
];

/// The built-in specs: (model, quick spec text, paper sweep name).
fn models() -> [(&'static str, &'static str, &'static str); 2] {
    [
        (
            "soft",
            include_str!("../../../sweeps/fig2-soft-quick.toml"),
            "fig2-soft-paper",
        ),
        (
            "spv",
            include_str!("../../../sweeps/fig2-spv-quick.toml"),
            "fig2-spv-paper",
        ),
    ]
}

/// The quick sweep run here (into the reproduce folder), or the paper sweep's manifest.
fn sweep(
    scale: Scale,
    w: &Writer,
    (model, quick, paper): (&str, &str, &str),
) -> Result<(Manifest, MergeReport), CliError> {
    let m = match scale {
        Scale::Quick => {
            let file = PathBuf::from(format!("sweeps/fig2-{model}-quick.toml"));
            let spec = SweepSpec::from_toml(quick, &file)?;
            // Priced from a 200-step trial per model and integrator, said before it runs.
            let m = plan(&spec, &w.dir.join(&spec.name), 200)?;
            m.write()?;
            let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
            eprintln!(
                "reproduce: fig2: {}: {} runs, about {} of stepping on {jobs} cores",
                spec.name,
                m.entries.len(),
                super::cost::human(3600.0 * m.core_hours() / jobs as f64)
            );
            run_local(&m, jobs, &|_| {})?;
            m
        }
        Scale::Paper => Manifest::read(&default_root(paper)).map_err(|e| {
            format!(
                "{e}: the paper-scale Fig. 2 merges a finished sweep; plan and submit it with \
                 `swirl sweep plan sweeps/{paper}.toml` and `swirl sweep submit sweeps/{paper}.toml --slurm`"
            )
        })?,
    };
    if m.columns != COLUMNS {
        return Err(format!(
            "{}: merges {:?}, fig2 reads {COLUMNS:?}",
            m.spec.display(),
            m.columns
        )
        .into());
    }
    let r = merge(&m, &status(&m, &|_| None))?;
    Ok((m, r))
}

/// A persistence-time label's place on the τ axis: the thermal column first (τ → 0).
fn tau_order(label: &str) -> f64 {
    label.parse().unwrap_or(0.0)
}

/// The axis labels of the merge in order: τ columns and T_eff rows.
fn grid(r: &MergeReport) -> (Vec<String>, Vec<String>) {
    let mut taus: Vec<String> = Vec::new();
    let mut temps: Vec<String> = Vec::new();
    for p in &r.points {
        for (key, list) in [(TAU, &mut taus), (TEFF, &mut temps)] {
            let v = p.axes[key].clone();
            if !list.contains(&v) {
                list.push(v);
            }
        }
    }
    taus.sort_by(|a, b| tau_order(a).total_cmp(&tau_order(b)));
    temps.sort_by(|a, b| {
        a.parse::<f64>()
            .unwrap_or(0.0)
            .total_cmp(&b.parse().unwrap_or(0.0))
    });
    (taus, temps)
}

/// τ_α (mean over replicas, its SE or 0, and what it is) at (τ, T_eff): a bound from below
/// unless every replica's `F_s` fell below ½, a bound from above when every replica's did so
/// at its first lag.
fn cell(r: &MergeReport, tau: &str, t: &str) -> Option<Cell> {
    let p = r
        .points
        .iter()
        .find(|p| p.axes[TAU] == tau && p.axes[TEFF] == t)?;
    let se = if p.standard_error[0].is_finite() {
        p.standard_error[0]
    } else {
        0.0
    };
    let kind = match (p.mean[1] == 1.0, p.mean[2] == 0.0) {
        (false, _) => Kind::AtLeast,
        (true, true) => Kind::AtMost,
        (true, false) => Kind::Measured,
    };
    p.mean[0].is_finite().then_some(Cell {
        value: p.mean[0],
        se,
        kind,
    })
}

fn map(model: &str, r: &MergeReport, scale: Scale) -> GreyMap {
    let (taus, temps) = grid(r);
    let at = |t: &str, tau: &str| cell(r, tau, t);
    let values = temps
        .iter()
        .map(|t| {
            taus.iter()
                .map(|tau| at(t, tau).map_or(f64::NAN, |c| c.value.log10()))
                .collect()
        })
        .collect();
    let text = temps
        .iter()
        .map(|t| {
            taus.iter()
                .map(|tau| match at(t, tau) {
                    Some(c) => match c.kind {
                        Kind::Measured => format!("{}", (c.value * 100.0).round() / 100.0),
                        Kind::AtLeast => format!("≥ {:.0}", c.value),
                        Kind::AtMost => format!("≤ {}", c.value),
                    },
                    None => "missing".into(),
                })
                .collect()
        })
        .collect();
    let bound = temps
        .iter()
        .map(|t| {
            taus.iter()
                .map(|tau| at(t, tau).is_some_and(|c| c.kind != Kind::Measured))
                .collect()
        })
        .collect();
    let incomplete = if r.incomplete {
        format!(", INCOMPLETE: {} runs missing", r.missing.len())
    } else {
        String::new()
    };
    GreyMap {
        title: format!("Fig. 2 ({model}, {scale:?} scale{incomplete}): τ_α over τ and T_eff"),
        x: ("persistence time τ (thermal: passive Brownian)".into(), taus.iter().map(|t| t.trim_end_matches(".0").to_string()).collect()),
        y: ("T_eff".into(), temps.iter().map(|t| short(t)).collect()),
        values,
        text,
        bound,
        shade: "grey: log10 τ_α, white fastest, black slowest; red outline: a bound (≥: F_s never fell below ½ within the longest lag; ≤: it had at the first lag)".into(),
    }
}

/// What a cell's τ_α is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Bracketed between two measured lags.
    Measured,
    /// `F_s` never fell below ½: τ_α is at least the longest lag.
    AtLeast,
    /// `F_s` was below ½ at the first lag: τ_α is at most that lag.
    AtMost,
}

/// An axis label in four significant figures (`3.162e-3`, `1e-2`).
fn short(label: &str) -> String {
    label.parse::<f64>().map_or(label.to_string(), |x| {
        format!("{x:.3e}").replace(".000e", "e").replace("00e", "e")
    })
}

/// One cell of the map: τ_α (mean over replicas), its standard error, and what it is.
#[derive(Debug, Clone, Copy)]
struct Cell {
    value: f64,
    se: f64,
    kind: Kind,
}

/// Adjacent pairs `(should be slower, faster)` along one axis: (against the trend beyond 2 SE,
/// rising beyond 2 SE, compared). A bound counts only where it decides: a pair is against the
/// trend when `slow` is below `fast` and `slow` cannot be higher (measured or `≤`) nor `fast`
/// lower (measured or `≥`); it rises by the mirror rule.
fn trend(pairs: &[(Cell, Cell)]) -> (usize, usize, usize) {
    let (mut against, mut rises) = (0, 0);
    for &(slow, fast) in pairs {
        let se = (slow.se * slow.se + fast.se * fast.se).sqrt();
        // Whether the true τ_α can lie above (a `≥` bound) or below (a `≤` bound) the value.
        let not_higher = |c: Cell| c.kind != Kind::AtLeast;
        let not_lower = |c: Cell| c.kind != Kind::AtMost;
        if not_higher(slow) && not_lower(fast) && slow.value < fast.value - 2.0 * se {
            against += 1;
        }
        if not_lower(slow) && not_higher(fast) && slow.value > fast.value + 2.0 * se {
            rises += 1;
        }
    }
    (against, rises, pairs.len())
}

/// The two trends: at fixed τ, τ_α grows as T_eff falls; at fixed T_eff, it grows with τ.
fn trends(r: &MergeReport) -> [(usize, usize, usize); 2] {
    let (taus, temps) = grid(r);
    let mut cooling = Vec::new();
    for tau in &taus {
        for w in temps.windows(2) {
            if let (Some(lo), Some(hi)) = (cell(r, tau, &w[0]), cell(r, tau, &w[1])) {
                cooling.push((lo, hi));
            }
        }
    }
    let mut persistence = Vec::new();
    for t in &temps {
        for w in taus.windows(2) {
            if let (Some(short), Some(long)) = (cell(r, &w[0], t), cell(r, &w[1], t)) {
                persistence.push((long, short));
            }
        }
    }
    [trend(&cooling), trend(&persistence)]
}

/// `a = √(A/N)` of a run's scene: the box side over √N (soft disks), √π (SPV, mean A0 = π).
fn cell_size(scene: &str, particles: f64) -> Option<f64> {
    let t: toml::Table = toml::from_str(scene).ok()?;
    let model = t.get("model")?;
    match model.get("kind")?.as_str()? {
        "soft_disks" => Some(model.get("box_side")?.as_float()? / particles.sqrt()),
        _ => Some(std::f64::consts::PI.sqrt()),
    }
}

/// ⟨v²⟩/v0² against ξ_T/a = √(μτ/ζ)/a for every finished active run, a series per τ.
fn speeds(model: &str, m: &Manifest, r: &MergeReport) -> (Figure, String) {
    let mut series: Vec<Series> = Vec::new();
    let mut csv = String::from(
        "# <v²>/v0² against xi_T/a = sqrt(mu tau/zeta)/a per active run (mu from D(q) of its relaxed snapshot)\nindex,tau,T_eff,seed,xi_T_over_a,v2_over_v0sq\n",
    );
    for (row, e) in r.runs.iter().zip(&m.entries) {
        let [msv, v0, mu, n] = [row.values[3], row.values[4], row.values[5], row.values[6]];
        let tau = row.axes[TAU].parse::<f64>();
        let (Ok(tau), Some(a)) = (tau, cell_size(&e.scene, n)) else {
            continue;
        };
        if !(msv.is_finite() && v0 > 0.0 && mu > 0.0) {
            continue;
        }
        let (x, y) = ((mu * tau).sqrt() / a, msv / (v0 * v0));
        csv.push_str(&format!(
            "{},{tau:e},{},{},{x:e},{y:e}\n",
            row.index,
            row.axes[TEFF],
            row.axes.get("seed").map_or("", String::as_str)
        ));
        let label = format!("τ = {tau}");
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(Point::new(x, y, 0.0)),
            None => series.push(Series {
                label,
                colour: series.len(),
                mark: Mark::Bars,
                points: vec![Point::new(x, y, 0.0)],
            }),
        }
    }
    let fig = Figure {
        title: format!("Fig. 2 ({model}): <v²>/v0² against ξ_T/a, every active run"),
        x_label: "ξ_T/a".into(),
        y_label: "<v²>/v0²".into(),
        series,
        legend: Legend::LowerLeft,
        linear_y: false,
        linear_x: false,
    };
    (fig, csv)
}

/// The figure at `scale`: both models' maps, speed plots, and the two trends as rows.
pub(crate) fn run(scale: Scale, w: &Writer) -> Result<Section, CliError> {
    let (mut rows, mut files, mut notes) = (Vec::new(), Vec::new(), Vec::new());
    let mut lines = Vec::new();
    for spec in models() {
        let model = spec.0;
        let (m, r) = sweep(scale, w, spec)?;
        let name = format!("fig2_{model}_tau_alpha");
        grey_map(&map(model, &r, scale), &w.dir.join(format!("{name}.svg")))?;
        files.push(format!("{name}.svg"));
        let (fig, csv) = speeds(model, &m, &r);
        files.push(w.figure(&fig, &format!("fig2_{model}_v2"))?);
        files.push(w.text(&format!("fig2_{model}_v2.csv"), &csv)?);
        files.extend(r.files.iter().map(|f| relative(f, &w.dir)));
        trend_rows(model, &r, (&mut rows, &mut notes))?;
        thermal_row(model, &r, (&mut rows, &mut notes));
        lines.push((model, glass_line(model, &r, scale, (&mut rows, &mut notes))));
        if r.incomplete {
            notes.push(format!(
                "{model}: INCOMPLETE, {} runs missing or failed",
                r.missing.len()
            ));
        }
    }
    alike_row(&lines, &mut rows);
    Ok(Section {
        figure: "fig2",
        title: "τ_α over persistence time and effective temperature (soft disks, SPV p0 = 3.6)",
        protocol: format!(
            "{}: the sweeps sweeps/fig2-soft-{s}.toml and sweeps/fig2-spv-{s}.toml (τ ∈ {{thermal, 0.2, 2, 20, 200, 2000}} × 5 T_eff from 1e-3 to 1e-1, two replicas); τ_α at |q| = 2π/σ̄, drift removed",
            scale.describe(),
            s = if scale == Scale::Quick {
                "quick"
            } else {
                "paper"
            }
        ),
        rows,
        files,
        notes,
    })
}

fn relative(path: &Path, dir: &Path) -> String {
    path.strip_prefix(dir).unwrap_or(path).display().to_string()
}

/// Rows and notes being gathered for the section.
type Gathered<'a> = (&'a mut Vec<Row>, &'a mut Vec<String>);

/// The two trends as counts: adjacent pairs against each beyond 2 SE (the paper: none), and
/// those rising beyond 2 SE in the notes. A trend that no pair shows fails the figure: a grid of
/// bounds alone shows nothing.
fn trend_rows(model: &str, r: &MergeReport, (rows, notes): Gathered<'_>) -> Result<(), CliError> {
    let [cool, persist] = trends(r);
    for (what, (against, rises, n)) in [
        ("at fixed τ, τ_α grows as T_eff falls", cool),
        ("at fixed T_eff, τ_α grows with τ", persist),
    ] {
        rows.push(Row::new(
            format!("{model}: {what} (adjacent pairs against it by more than 2 SE)"),
            (Value::count(0, n), "the paper's Fig. 2"),
            Some(Value::count(against, n)),
            Tolerance::AtMost(0.0),
            format!("{against} of {n} pairs go against the trend"),
        ));
        notes.push(format!(
            "{model}: {what}: {rises} of {n} adjacent pairs rise by more than 2 SE, {against} fall"
        ));
        if against > 0 || rises == 0 {
            return Err(format!(
                "{model}: the paper's trend '{what}' is not shown: {against} of {n} adjacent pairs against it, {rises} rising beyond 2 SE"
            ).into());
        }
    }
    Ok(())
}

/// "Nearly indistinguishable": at each T_eff where both are measured, the ratio of the thermal
/// column's τ_α to τ = 0.2's, with its SE (independent replicas); the row counts the T_eff whose
/// ratio lies outside [½, 2] by more than 2 SE.
fn thermal_row(model: &str, r: &MergeReport, (rows, notes): Gathered<'_>) {
    let (_, temps) = grid(r);
    let (mut outside, mut compared, mut ratios) = (0, 0, Vec::new());
    for t in &temps {
        let (Some(a), Some(b)) = (cell(r, "thermal", t), cell(r, "0.2", t)) else {
            continue;
        };
        if a.kind != Kind::Measured || b.kind != Kind::Measured {
            continue;
        }
        let ratio = a.value / b.value;
        let se = ratio * ((a.se / a.value).powi(2) + (b.se / b.value).powi(2)).sqrt();
        compared += 1;
        if ratio - 2.0 * se > 2.0 || ratio + 2.0 * se < 0.5 {
            outside += 1;
        }
        let ratio = super::report::value_text(Value::new(ratio, se));
        ratios.push(format!("{ratio} at T_eff = {}", short(t)));
    }
    rows.push(Row::new(
        format!("{model}: the thermal column is nearly indistinguishable from τ = 0.2 (T_eff where τ_α(thermal)/τ_α(0.2) lies outside [½, 2] by more than 2 SE)"),
        (Value::count(0, compared), "the paper's Fig. 2 text"),
        Some(Value::count(outside, compared)),
        Tolerance::AtMost(0.0),
        format!("ratios {}", ratios.join(", ")),
    ));
    notes.push(format!(
        "{model}: τ_α(thermal)/τ_α(τ = 0.2), where both are measured: {}",
        if ratios.is_empty() {
            "none".into()
        } else {
            ratios.join("; ")
        }
    ));
}

/// τ_α* of the glass line: a fifth of the sweeps' longest lag (500 quick, 25000 paper), so that
/// a crossing is measured rather than bounded.
fn threshold(scale: Scale) -> f64 {
    match scale {
        Scale::Quick => 100.0,
        Scale::Paper => 5000.0,
    }
}

/// Where τ_α crosses τ_α* in each τ column: the index of the first T_eff row (coolest first)
/// below it (the number of rows when none is), per column in τ order, with the notes' text.
fn glass_line(
    model: &str,
    r: &MergeReport,
    scale: Scale,
    (rows, notes): Gathered<'_>,
) -> Vec<usize> {
    let (taus, temps) = grid(r);
    let star = threshold(scale);
    let mut at = Vec::new();
    let mut text = Vec::new();
    for tau in &taus {
        let below =
            |t: &String| cell(r, tau, t).is_some_and(|c| c.value < star && c.kind != Kind::AtLeast);
        let i = temps.iter().position(below).unwrap_or(temps.len());
        text.push(match i {
            0 => format!("τ = {tau}: T_g < {}", short(&temps[0])),
            i if i == temps.len() => format!("τ = {tau}: T_g > {}", short(&temps[i - 1])),
            i => format!(
                "τ = {tau}: T_g in ({}, {}]",
                short(&temps[i - 1]),
                short(&temps[i])
            ),
        });
        at.push(i);
    }
    notes.push(format!(
        "{model}: glass line, where τ_α falls below {star}: {}",
        text.join("; ")
    ));
    let moderate: Vec<usize> = taus
        .iter()
        .zip(&at)
        .filter(|(t, _)| tau_order(t) <= 20.0)
        .map(|(_, &i)| i)
        .collect();
    let reference = moderate.first().copied().unwrap_or(0);
    let off = moderate
        .iter()
        .filter(|&&i| i.abs_diff(reference) > 1)
        .count();
    rows.push(Row::new(
        format!("{model}: the glass line lies at about constant T_eff for moderate τ (columns τ ≤ 20 whose crossing of τ_α = {star} is more than one T_eff row from the thermal column's)"),
        (Value::count(0, moderate.len()), "the paper's Fig. 2 text"),
        Some(Value::count(off, moderate.len())),
        Tolerance::AtMost(0.0),
        text.join("; "),
    ));
    let top = moderate.iter().copied().max().unwrap_or(0);
    let large: Vec<usize> = taus
        .iter()
        .zip(&at)
        .filter(|(t, _)| tau_order(t) > 20.0)
        .map(|(_, &i)| i)
        .collect();
    let stays = large.iter().filter(|&&i| i <= top).count();
    rows.push(Row::new(
        format!("{model}: the glass line moves to higher T_eff at large τ (columns τ > 20 whose crossing is not above every moderate column's)"),
        (Value::count(0, large.len()), "the paper's Fig. 2 text"),
        Some(Value::count(stays, large.len())),
        Tolerance::AtMost(0.0),
        text.join("; "),
    ));
    at
}

/// "Soft disks and SPV are alike": τ columns whose glass-line crossings lie more than one T_eff
/// row apart between the two models.
fn alike_row(lines: &[(&str, Vec<usize>)], rows: &mut Vec<Row>) {
    let [(_, a), (_, b)] = lines else {
        return;
    };
    let apart = a.iter().zip(b).filter(|(x, y)| x.abs_diff(**y) > 1).count();
    let n = a.len().min(b.len());
    rows.push(Row::new(
        "soft disks and SPV are alike (τ columns whose glass-line crossings lie more than one T_eff row apart)",
        (Value::count(0, n), "the paper's Fig. 2 text"),
        Some(Value::count(apart, n)),
        Tolerance::AtMost(0.0),
        format!("{apart} of {n} columns apart"),
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::PointRow;
    use std::collections::BTreeMap;

    /// A grid written by hand: columns thermal, 0.2, 200 over T_eff 1e-3, 1e-2, 1e-1, with
    /// (τ_α, reached, last_above) per cell and no scatter.
    fn grid_of(cells: &[(&str, &str, f64, bool, f64)]) -> MergeReport {
        let points = cells
            .iter()
            .map(|&(tau, t, v, reached, above)| PointRow {
                axes: BTreeMap::from([(TAU.to_string(), tau.into()), (TEFF.to_string(), t.into())]),
                replicas: 2,
                mean: vec![v, f64::from(u8::from(reached)), above, 0.0, 0.0, 0.0, 0.0],
                standard_error: vec![0.0; 7],
            })
            .collect();
        MergeReport {
            incomplete: false,
            missing: Vec::new(),
            runs: Vec::new(),
            points,
            files: Vec::new(),
        }
    }

    #[test]
    fn bounds_count_only_where_they_decide_and_the_glass_line_is_found() {
        let nan = f64::NAN;
        let r = grid_of(&[
            ("thermal", "1e-3", 500.0, false, nan),
            ("thermal", "1e-2", 40.0, true, 30.0),
            ("thermal", "1e-1", 0.5, true, 0.0),
            ("0.2", "1e-3", 500.0, false, nan),
            ("0.2", "1e-2", 80.0, true, 70.0),
            ("0.2", "1e-1", 2.0, true, 1.5),
            ("200.0", "1e-3", 500.0, false, nan),
            ("200.0", "1e-2", 500.0, false, nan),
            ("200.0", "1e-1", 300.0, true, 290.0),
        ]);
        assert_eq!(cell(&r, "thermal", "1e-1").unwrap().kind, Kind::AtMost);
        assert_eq!(cell(&r, "0.2", "1e-3").unwrap().kind, Kind::AtLeast);
        // Cooling pairs (6): each column rises twice, except 200's ≥ 500 over ≥ 500, which
        // decides nothing; none is against the trend.
        // Persistence pairs (6): at 1e-1, 0.2's 2 over thermal's ≤ 0.5 rises (a ≤ bound on the
        // faster side decides), and 200's 300 over 2 rises.
        let [cool, persist] = trends(&r);
        assert_eq!(cool, (0, 5, 6));
        assert_eq!(persist, (0, 4, 6));
        // A ≤ bound on the slower side can neither rise nor go against the trend: the same
        // pair turned round is not counted.
        let low = Cell {
            value: 0.5,
            se: 0.0,
            kind: Kind::AtMost,
        };
        let high = Cell {
            value: 2.0,
            se: 0.0,
            kind: Kind::Measured,
        };
        assert_eq!(trend(&[(low, high)]), (1, 0, 1));
        assert_eq!(trend(&[(high, low)]), (0, 1, 1));
        // τ_α* = 100: thermal and 0.2 cross between 1e-3 and 1e-2 (row 1), τ = 200 above 1e-1.
        let (mut rows, mut notes) = (Vec::new(), Vec::new());
        let at = glass_line("soft", &r, Scale::Quick, (&mut rows, &mut notes));
        assert_eq!(at, vec![1, 1, 3]);
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|r| r.swirl.unwrap().value == 0.0));
        // The ratio at 1e-2 is 0.5, inside [½, 2]; 1e-1 has a bound and is not compared.
        thermal_row("soft", &r, (&mut rows, &mut notes));
        assert_eq!(rows[2].swirl, Some(Value::count(0, 1)));
    }
}
