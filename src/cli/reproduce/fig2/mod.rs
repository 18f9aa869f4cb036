//! `fig2`: the glassy phase diagram — τ_α (the first lag at which F_s(2π/σ̄, t) falls below ½,
//! drift removed) over the persistence time τ (with the thermal column, passive Brownian motion
//! at T = T_eff) and T_eff, for soft disks and the SPV model, as the paper's grey-scale map; and
//! ⟨v²⟩/v0² against ξ_T/a for every active run from the same merge. At `quick` scale the
//! built-in sweeps run here; at `paper` scale a finished sweep (`swirl sweep submit --slurm`) is
//! merged from `runs/sweeps/fig2-MODEL-paper`.

use crate::cli::CliError;
use std::path::{Path, PathBuf};

use super::report::Section;
use super::{Scale, Writer};
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::cli::plot_map::{GreyMap, grey_map};
mod claims;

use crate::sweep::{
    Manifest, MergeReport, SweepSpec, default_root, merge, plan, run_local, status,
};
use claims::{Cell, Kind, alike_row, glass_line, thermal_row, trend_rows};

const TAU: &str = "dynamics.persistence_time";
const TEFF: &str = "dynamics.effective_temperature";
/// The merged columns the figure reads, in the specs' order.
const COLUMNS: [&str; 7] = [
    "tau_alpha.value",
    "tau_alpha.reached",
    // Only runs whose F_s fell below ½ have it.
    "tau_alpha.last_above?",
    "mean_square_velocity",
    "speed",
    // The thermal column has no moduli.
    "moduli.shear?",
    "particles",
];

/// One model's built-in sweeps: its name, the quick spec's text, the paper sweep's name and
/// its spec's text (built in, so that committed runs are planned again wherever swirl runs).
struct Specs {
    model: &'static str,
    quick: &'static str,
    paper: &'static str,
    paper_text: &'static str,
}

fn models() -> [Specs; 2] {
    [
        Specs {
            model: "soft",
            quick: include_str!("../../../../sweeps/fig2-soft-quick.toml"),
            paper: "fig2-soft-paper",
            paper_text: include_str!("../../../../sweeps/fig2-soft-paper.toml"),
        },
        Specs {
            model: "spv",
            quick: include_str!("../../../../sweeps/fig2-spv-quick.toml"),
            paper: "fig2-spv-paper",
            paper_text: include_str!("../../../../sweeps/fig2-spv-paper.toml"),
        },
    ]
}

/// A paper sweep whose finished runs are committed beside the reproduction's own runs
/// (`RUNS/../sweeps/NAME/runs/NNNN-HASH/`, as `docs/reproduction` keeps them): planned again
/// into the reproduce folder without a timing trial, and those runs copied into it, so the
/// figure is made from them without a step; runs not committed are missing from the merge.
fn committed_sweep(w: &Writer, s: &Specs) -> Result<Option<Manifest>, CliError> {
    let Some(dir) = w
        .runs
        .parent()
        .map(|p| p.join("sweeps").join(s.paper).join("runs"))
    else {
        return Ok(None);
    };
    if !dir.is_dir() {
        return Ok(None);
    }
    let spec = SweepSpec::from_toml(s.paper_text, Path::new(&format!("sweeps/{}.toml", s.paper)))?;
    let m = plan(&spec, &w.dir.join(s.paper), 0)?;
    for e in &m.entries {
        let Some(folder) = e.out.file_name() else {
            continue;
        };
        let from = dir.join(folder);
        if from.is_dir() {
            copy_files(&from, &e.out)?;
        }
    }
    Ok(Some(m))
}

/// The files (not folders) of `from` copied into `to`, which is made.
fn copy_files(from: &Path, to: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(to).map_err(|e| CliError::file(to, e))?;
    for entry in std::fs::read_dir(from).map_err(|e| CliError::file(from, e))? {
        let p = entry.map_err(|e| CliError::file(from, e))?.path();
        if p.is_file() {
            let target = to.join(p.file_name().expect("a file has a name"));
            std::fs::copy(&p, &target).map_err(|e| CliError::file(&p, e))?;
        }
    }
    Ok(())
}

/// The quick sweep run here (into the reproduce folder), or the paper sweep: its committed runs
/// ([`committed_sweep`]), else the manifest of a sweep run on this machine or a cluster.
fn sweep(scale: Scale, w: &Writer, specs: &Specs) -> Result<(Manifest, MergeReport), CliError> {
    let (model, quick, paper) = (specs.model, specs.quick, specs.paper);
    let committed = match scale {
        Scale::Paper => committed_sweep(w, specs)?,
        Scale::Quick => None,
    };
    let m = match (scale, committed) {
        (_, Some(m)) => m,
        (Scale::Quick, None) => {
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
        (Scale::Paper, None) => Manifest::read(&default_root(paper)).map_err(|e| {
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

/// An axis label in four significant figures (`3.162e-3`, `1e-2`).
fn short(label: &str) -> String {
    label.parse::<f64>().map_or(label.to_string(), |x| {
        format!("{x:.3e}").replace(".000e", "e").replace("00e", "e")
    })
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
        let model = spec.model;
        let (m, r) = sweep(scale, w, &spec)?;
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
