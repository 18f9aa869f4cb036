//! `swirl bench` (also `cargo xtask bench`): error against run time for each numerical knob, as
//! tables (Markdown and JSON under `runs/bench/`, the machine's core count in the header) and one
//! log–log picture per question, every point labelled by its setting.

mod numpy;
mod packing;
mod present;
mod step_profile;

use crate::cli::CliError;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use serde::Serialize;

use crate::analysis::TrajectoryObservable as _;
use swirl_continuum::velocity_autocorrelation_with;

use crate::cli::plot::{Figure, Legend, Mark, Point, Series, figure};
use crate::cli::report::{output_root, write_atomic};
use crate::cli::validate::reference::autocorrelation_cases;

/// `swirl bench [--quick | --numpy | --profile]`: error against run time for each numerical knob, tables in
/// `runs/bench/`.
#[derive(Debug, Default, clap::Args)]
pub struct BenchArgs {
    /// A short run of each table (seconds).
    #[arg(long, conflicts_with = "numpy")]
    pub quick: bool,
    /// The dense eigendecomposition at N = 3183 against numpy's `eigh` (needs python3 with
    /// numpy; minutes).
    #[arg(long)]
    pub numpy: bool,
    /// Only where a soft-disk step's time goes, phase by phase, at the paper's N = 3183.
    #[arg(long, conflicts_with_all = ["quick", "numpy"])]
    pub profile: bool,
}

/// One measured setting of a knob.
#[derive(Debug, Clone, Serialize)]
struct TableRow {
    knob: String,
    setting: f64,
    error: f64,
    standard_error: f64,
    seconds: f64,
}

/// Median of `repeats` timings of `f`, in seconds per call (`calls` calls per timing).
fn median_seconds(mut f: impl FnMut(), calls: usize, repeats: usize) -> f64 {
    let mut times: Vec<f64> = (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..calls {
                f();
            }
            t0.elapsed().as_secs_f64() / calls as f64
        })
        .collect();
    times.sort_unstable_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Continuum quadrature: relative tolerance → max relative error over the 18 reference values →
/// median time per evaluation.
fn continuum(quick: bool) -> Result<Vec<TableRow>, CliError> {
    let cases = autocorrelation_cases()?;
    let tols: &[f64] = if quick {
        &[1e-6, 1e-10]
    } else {
        &[1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-13]
    };
    let mut rows = Vec::new();
    for &tol in tols {
        let mut worst: f64 = 0.0;
        for (p, t, want) in &cases {
            let got = velocity_autocorrelation_with(p, *t, tol).map_err(|e| e.to_string())?;
            worst = worst.max(((got.value - want) / want).abs());
        }
        let evaluate = || {
            for (p, t, _) in &cases {
                std::hint::black_box(velocity_autocorrelation_with(p, *t, tol).ok());
            }
        };
        let seconds = median_seconds(evaluate, if quick { 5 } else { 50 }, 7) / cases.len() as f64;
        rows.push(TableRow {
            knob: "autocorrelation rel_tol".into(),
            setting: tol,
            error: worst,
            standard_error: 0.0,
            seconds,
        });
    }
    Ok(rows)
}

/// The mode-prediction paths against N on soft-disk packings at φ = 1, τ = 20: the dense
/// eigendecomposition (G(q) and ⟨|v|²⟩ together; only while it takes seconds), the sparse
/// solves for G(q) at q ≤ 1, the exact sparse trace for ⟨|v|²⟩ and Hutchinson's stochastic
/// trace with 64 probes. Error: the sparse G's max relative difference from the dense one; the
/// stochastic trace's relative difference from the exact one, with its own standard error.
fn modes(quick: bool) -> Result<Vec<TableRow>, CliError> {
    use crate::dynamics::soft_disk_packing;
    use crate::geometry::QLattice;
    use crate::models::{Potential, SoftDisks};
    use crate::modes::{Chain, Drive, ModePredictor, Solver, stochastic_mean_square_velocity};
    let sides: &[f64] = if quick {
        &[20.0]
    } else {
        &[20.0, 40.0, 56.0, 80.0, 100.0, 177.0]
    };
    let act = Drive::new(1.0, 1.0, 20.0)?;
    let predictor = |solver| ModePredictor::new(act, Chain::Continuous, solver);
    let (sparse_path, dense_path) = (predictor(Solver::Sparse)?, predictor(Solver::Dense)?);
    let mut rows = Vec::new();
    let mut row = |knob: &str, n: usize, error: f64, standard_error: f64, seconds: f64| {
        rows.push(TableRow {
            knob: knob.into(),
            setting: n as f64,
            error,
            standard_error,
            seconds,
        })
    };
    for &l in sides {
        let p = soft_disk_packing(l, 1.0, 0.3, 1.0, 5, 1e-10)?;
        let n = p.radii.len();
        let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0)?;
        let h = disks.hessian(&p.positions)?;
        let lat = QLattice::new(&p.domain, 1.0)?;
        let timed = |f: &mut dyn FnMut() -> Result<Vec<f64>, CliError>| {
            let t0 = Instant::now();
            f().map(|v| (v, t0.elapsed().as_secs_f64()))
        };
        let (sparse, ts) = timed(&mut || {
            sparse_path
                .structure(&h, &lat, &p.domain, &p.positions)
                .map_err(CliError::from)
        })?;
        let (exact, tt) = timed(&mut || {
            sparse_path
                .mean_square_velocity(&h)
                .map(|v| vec![v])
                .map_err(CliError::from)
        })?;
        let (est, th) = timed(&mut || {
            let t = stochastic_mean_square_velocity(&h, &act, 64, 9)?;
            Ok(vec![t.value, t.standard_error])
        })?;
        let mut error = f64::NAN;
        if n <= 1500 {
            let (dense, td) = timed(&mut || {
                dense_path
                    .structure(&h, &lat, &p.domain, &p.positions)
                    .map_err(CliError::from)
            })?;
            error = sparse
                .iter()
                .zip(&dense)
                .map(|(a, b)| ((a - b) / b).abs())
                .fold(0.0, f64::max);
            row("dense eigen", n, 0.0, 0.0, td);
        }
        row("sparse Cholesky G(q)", n, error, 0.0, ts);
        row("sparse exact trace <|v|²>", n, 0.0, 0.0, tt);
        let rel = |x: f64| x / exact[0];
        row(
            "stochastic trace <|v|²>",
            n,
            rel(est[0] - exact[0]).abs(),
            rel(est[1]),
            th,
        );
    }
    Ok(rows)
}

/// Statistics: standard error of G(q) at the lowest shell against the number of snapshots, for
/// 286 soft disks at T_eff = 5e-4, τ = 20, a snapshot every time unit (time: simulated wall time
/// to produce them); 10 blocks.
fn statistics(quick: bool) -> Result<Vec<TableRow>, CliError> {
    use crate::analysis::{VelocityStructure, block_mean_se};
    use crate::dynamics::{Drive, Integrator, Scheme, State, soft_disk_packing};
    use crate::models::SoftDisks;
    let p = soft_disk_packing(30.0, 1.0, 0.3, 1.0, 3, 1e-10)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).map_err(|x| x.to_string())?;
    let drive = Drive::from_effective_temperature(1.0, 5e-4, 20.0).map_err(|e| e.to_string())?;
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 3)?;
    let mut state = State::new(p.positions.clone(), 3)?;
    let mut g = VelocityStructure::new(p.domain, 0.5).map_err(|x| x.to_string())?;
    let counts: &[usize] = if quick {
        &[100, 200]
    } else {
        &[100, 200, 400, 800, 1600, 3200]
    };
    let total = *counts.last().expect("non-empty");
    let mut series = Vec::new();
    let mut v = Vec::new();
    let t0 = Instant::now();
    for _ in 0..20_000 {
        integ.step(&mut state, &mut disks)?;
    }
    let mut rows = Vec::new();
    for k in 1..=total {
        for _ in 0..100 {
            integ.step(&mut state, &mut disks)?;
        }
        integ.velocities(&mut disks, &state, &mut v)?;
        g.accumulate(&crate::analysis::Snapshot::new(&state.positions, &v))
            .map_err(|x| x.to_string())?;
        series.push(g.last().expect("accumulated")[0]);
        if counts.contains(&k) {
            let (m, se) = block_mean_se(&series, 10).map_err(|x| x.to_string())?;
            rows.push(TableRow {
                knob: "snapshots".into(),
                setting: k as f64,
                error: se / m,
                standard_error: 0.0,
                seconds: t0.elapsed().as_secs_f64(),
            });
        }
    }
    Ok(rows)
}

/// A Markdown table of `rows` under `## title` and its note.
fn table(md: &mut String, title: &str, note: &str, setting: &str, rows: &[TableRow]) {
    md.push_str(&format!(
        "\n## {title}\n\n{note}\n\n| knob | {setting} | rel. error | SE | wall time / s |\n|---|---|---|---|---|\n"
    ));
    for r in rows {
        md.push_str(&format!(
            "| {} | {} | {} | {:.1e} | {:.3e} |\n",
            r.knob,
            match r.setting < 1e-3 {
                true => format!("{:.0e}", r.setting),
                false => r.setting.to_string(),
            },
            match r.error.is_nan() {
                true => "— (no dense reference)".to_string(),
                false => format!("{:.2e}", r.error),
            },
            r.standard_error,
            r.seconds
        ));
    }
}

/// How a table's rows are drawn: which value on each axis, and how a point is labelled.
struct Axes {
    x_label: &'static str,
    y_label: &'static str,
    x: fn(&TableRow) -> f64,
    y: fn(&TableRow) -> (f64, f64),
    label: fn(&TableRow) -> String,
    legend: Legend,
}

/// One picture of a table, a series per knob, on log–log axes.
fn plot_table(title: &str, rows: &[TableRow], axes: &Axes, path: &Path) -> Result<(), CliError> {
    // Each knob once, in the order first seen (rows of different knobs interleave).
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows {
        if !knobs.contains(&r.knob.as_str()) {
            knobs.push(&r.knob);
        }
    }
    let series = knobs
        .iter()
        .enumerate()
        .map(|(c, k)| Series {
            label: k.to_string(),
            colour: c,
            mark: if c % 2 == 0 {
                Mark::Circles
            } else {
                Mark::Triangles
            },
            points: rows
                .iter()
                .filter(|r| r.knob == *k)
                .map(|r| {
                    let (y, se) = (axes.y)(r);
                    Point::new((axes.x)(r), y, se).labelled((axes.label)(r))
                })
                .collect(),
        })
        .collect();
    let fig = Figure {
        title: title.into(),
        x_label: axes.x_label.into(),
        y_label: axes.y_label.into(),
        series,
        legend: axes.legend,
        linear_y: false,
        linear_x: false,
    };
    figure(&fig, path)
}

/// Runs the benchmark tables; `--quick` runs a smoke subset; `--numpy` only compares the dense
/// eigendecomposition with numpy's (minutes).
pub fn run(args: &BenchArgs) -> ExitCode {
    let done = if args.numpy {
        numpy::against_numpy(2).map(|md| print!("{md}"))
    } else if args.profile {
        step_profile::soft_disks(false).map(|md| print!("{md}"))
    } else {
        all_tables(args.quick)
    };
    match done {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// A table of the report: its key in `bench.json`, its rows, its Markdown title and note, the
/// name of its setting, and how its picture is drawn.
struct Section {
    name: &'static str,
    rows: Vec<TableRow>,
    title: &'static str,
    note: &'static str,
    setting: &'static str,
    axes: Axes,
}

/// The continuum, modes and statistics tables.
fn sections(quick: bool) -> Result<Vec<Section>, CliError> {
    let err = |r: &TableRow| (r.error, r.standard_error);
    Ok(vec![
        Section {
            name: "continuum",
            rows: continuum(quick)?,
            title: "Continuum: velocity autocorrelation quadrature",
            note: "Error: max relative error against the 20-digit reference values (18 cases); time per evaluation.",
            setting: "rel_tol",
            axes: Axes {
                x_label: "wall time per evaluation / s",
                y_label: "max relative error",
                x: |r| r.seconds,
                y: err,
                label: |r| format!("tol {:.0e}", r.setting),
                legend: Legend::UpperRight,
            },
        },
        Section {
            name: "modes",
            rows: modes(quick)?,
            title: "Mode predictions: dense vs sparse vs stochastic trace, against N",
            note: "Soft disks at φ = 1, τ = 20, one thread for the dense path. Error: the sparse G's max relative difference from the dense one; the stochastic trace's (64 probes) from the exact trace, with its SE.",
            setting: "N",
            axes: Axes {
                x_label: "cells N",
                y_label: "wall time / s",
                x: |r| r.setting,
                y: |r| (r.seconds, 0.0),
                label: |r| match r.error > 0.0 {
                    true => format!("err {:.1e}", r.error),
                    false => String::new(),
                },
                legend: Legend::UpperLeft,
            },
        },
        Section {
            name: "statistics",
            rows: statistics(quick)?,
            title: "Statistics: snapshots vs standard error of G(q)",
            note: "286 soft disks, T_eff = 5e-4, τ = 20, a snapshot every time unit; relative SE of G at the lowest shell (10 blocks); time includes the simulation.",
            setting: "snapshots",
            axes: Axes {
                x_label: "wall time / s",
                y_label: "relative SE of G(q_min)",
                x: |r| r.seconds,
                y: |r| (r.error, 0.0),
                label: |r| format!("{}", r.setting),
                legend: Legend::UpperRight,
            },
        },
    ])
}

/// Every table, printed and written to `runs/bench/` (Markdown, JSON, the pictures).
fn all_tables(quick: bool) -> Result<(), CliError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let dir = output_root().join("bench");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let build = if cfg!(debug_assertions) {
        "dev"
    } else {
        "release"
    };
    let mut md = format!(
        "# swirl benchmarks: error against run time\n\nMachine: {cores} cores; {build} build{}.\n",
        if quick { "; --quick (smoke sizes)" } else { "" }
    );
    md.push_str(&step_profile::soft_disks(quick)?);
    let settings = packing::settings(quick)?;
    md.push_str(&present::integrators(&settings));
    let pictures = present::integrator_figures(&settings, &dir)?;
    let mut tables = serde_json::Map::new();
    for s in sections(quick)? {
        table(&mut md, s.title, s.note, s.setting, &s.rows);
        let path = dir.join(format!("{}.svg", s.name));
        plot_table(s.title, &s.rows, &s.axes, &path)
            .map_err(|e| format!("plotting {}: {e}", s.name))?;
        tables.insert(s.name.to_string(), serde_json::json!(s.rows));
    }
    md.push_str(&format!("\nPictures: {}.\n", pictures.join(", ")));
    print!("{md}");
    let json = serde_json::json!({ "cores": cores, "integrators": settings, "tables": tables });
    write_atomic(&dir.join("bench.md"), md.as_bytes())
        .and_then(|_| write_atomic(&dir.join("bench.json"), json.to_string().as_bytes()))
        .map_err(|e| CliError::Result(format!("could not write the bench report: {e}")))
}
