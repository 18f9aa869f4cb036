//! `swirl bench` (also `cargo xtask bench`): error against run time for each numerical knob, as
//! tables (Markdown and JSON under `runs/bench/`), with the machine's core count in the header.

use std::process::ExitCode;
use std::time::Instant;

use serde::Serialize;

use crate::analysis::TrajectoryObservable as _;
use swirl_continuum::velocity_autocorrelation_with;

use crate::cli::report::{output_root, write_atomic};
use crate::cli::validate::reference::autocorrelation_cases;

/// `swirl bench [--quick | --numpy]`: error against run time for each numerical knob, tables in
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
}

#[derive(Serialize)]
struct Row {
    knob: String,
    setting: f64,
    error: f64,
    micros: f64,
}

/// Median of `repeats` timings of `f`, in microseconds per call (`calls` calls per timing).
fn median_micros(mut f: impl FnMut(), calls: usize, repeats: usize) -> f64 {
    let mut times: Vec<f64> = (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..calls {
                f();
            }
            t0.elapsed().as_secs_f64() * 1e6 / calls as f64
        })
        .collect();
    times.sort_unstable_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Continuum quadrature: relative tolerance → max relative error over the reference values →
/// median time per evaluation.
fn continuum(quick: bool) -> Result<Vec<Row>, String> {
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
        let micros = median_micros(
            || {
                for (p, t, _) in &cases {
                    std::hint::black_box(velocity_autocorrelation_with(p, *t, tol).ok());
                }
            },
            if quick { 5 } else { 50 },
            7,
        ) / cases.len() as f64;
        rows.push(Row {
            knob: "autocorrelation rel_tol".into(),
            setting: tol,
            error: worst,
            micros,
        });
    }
    Ok(rows)
}

/// Integrators in a harmonic trap (k = ζ = τ = v0 = 1, 2000 independent cells, 100 time units
/// after a burn-in of 10): stationary <|r|²> against the continuous-time value
/// ζv0²τ/(k(1 + kτ/ζ)) = 1/2, for Euler–Maruyama and stochastic Heun, dt up to the stability
/// bound 2ζ/k. The error is |measured − exact|/exact (its statistical part is the SE column).
fn integrators(quick: bool) -> Result<Vec<TableRow>, String> {
    use crate::dynamics::{Drive, Integrator, Scheme, State};
    use crate::models::{HarmonicTrap, Vec2};
    let dts: &[f64] = if quick {
        &[0.05, 0.2]
    } else {
        &[0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5]
    };
    let cells = 2000;
    let mut rows = Vec::new();
    for scheme in [Scheme::EulerMaruyama, Scheme::Heun] {
        for &dt in dts {
            let e = |e: crate::dynamics::Error| e.to_string();
            let drive = Drive::new(1.0, 1.0, 1.0).map_err(|e| e.to_string())?;
            let mut trap =
                HarmonicTrap::new(cells, 1.0, Vec2::zeros()).map_err(|x| x.to_string())?;
            let mut state = State::new(vec![Vec2::zeros(); cells], 7).map_err(e)?;
            let mut integ = Integrator::new(drive, dt, scheme, 7).map_err(e)?;
            let t0 = Instant::now();
            for _ in 0..(10.0 / dt).ceil() as usize {
                integ.step(&mut state, &mut trap).map_err(e)?;
            }
            let steps = (100.0 / dt).ceil() as usize;
            let mut acc = vec![0.0; cells];
            for _ in 0..steps {
                integ.step(&mut state, &mut trap).map_err(e)?;
                for (a, r) in acc.iter_mut().zip(&state.positions) {
                    *a += r.norm_squared();
                }
            }
            let seconds = t0.elapsed().as_secs_f64();
            let per: Vec<f64> = acc.iter().map(|a| a / steps as f64).collect();
            let m = per.iter().sum::<f64>() / cells as f64;
            let var = per.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (cells - 1) as f64;
            rows.push(TableRow {
                knob: format!("{scheme:?}"),
                setting: dt,
                error: ((m - 0.5) / 0.5).abs(),
                standard_error: (var / cells as f64).sqrt() / 0.5,
                seconds,
            });
        }
    }
    Ok(rows)
}

/// Normal modes: dense eigendecomposition against the sparse solve for G(q) (q ≤ 1) on soft-disk
/// packings at φ = 1; error = max relative difference of the sparse G from the dense one (the
/// dense path only while it takes seconds), time per path.
fn modes(quick: bool) -> Result<Vec<TableRow>, String> {
    use crate::dynamics::soft_disk_packing;
    use crate::geometry::QLattice;
    use crate::models::{Potential, SoftDisks};
    use crate::modes::{Chain, Drive, ModePredictor, Solver};
    let sides: &[f64] = if quick {
        &[20.0]
    } else {
        &[40.0, 56.0, 80.0, 100.0, 177.0]
    };
    let act = Drive::new(1.0, 1.0, 20.0).map_err(|e| e.to_string())?;
    let predictor =
        |solver| ModePredictor::new(act, Chain::Continuous, solver).map_err(|e| e.to_string());
    let (sparse_path, dense_path) = (predictor(Solver::Sparse)?, predictor(Solver::Dense)?);
    let mut rows = Vec::new();
    for &l in sides {
        let p = soft_disk_packing(l, 1.0, 0.3, 1.0, 5, 1e-10).map_err(|e| e.to_string())?;
        let n = p.radii.len();
        let mut disks =
            SoftDisks::new(p.domain, p.radii.clone(), 1.0).map_err(|e| e.to_string())?;
        let h = disks.hessian(&p.positions).map_err(|e| e.to_string())?;
        let lat = QLattice::new(&p.domain, 1.0).map_err(|e| e.to_string())?;
        let t0 = Instant::now();
        let sparse = sparse_path
            .structure(&h, &lat, &p.domain, &p.positions)
            .map_err(|e| e.to_string())?;
        let ts = t0.elapsed().as_secs_f64();
        let mut error = f64::NAN;
        if n <= 1500 {
            let t0 = Instant::now();
            let dense = dense_path
                .structure(&h, &lat, &p.domain, &p.positions)
                .map_err(|e| e.to_string())?;
            let td = t0.elapsed().as_secs_f64();
            error = sparse
                .iter()
                .zip(&dense)
                .map(|(a, b)| ((a - b) / b).abs())
                .fold(0.0, f64::max);
            rows.push(TableRow {
                knob: "dense eigen".into(),
                setting: n as f64,
                error: 0.0,
                standard_error: 0.0,
                seconds: td,
            });
        }
        rows.push(TableRow {
            knob: "sparse Cholesky".into(),
            setting: n as f64,
            error,
            standard_error: 0.0,
            seconds: ts,
        });
    }
    Ok(rows)
}

/// Statistics: standard error of G(q) at the lowest shell against the number of snapshots, for
/// 286 soft disks at T_eff = 5e-4, τ = 20, a snapshot every time unit (time: simulated wall time
/// to produce them); 10 blocks.
fn statistics(quick: bool) -> Result<Vec<TableRow>, String> {
    use crate::analysis::{VelocityStructure, block_mean_se};
    use crate::dynamics::{Drive, Integrator, Scheme, State, soft_disk_packing};
    use crate::models::SoftDisks;
    let e = |e: crate::dynamics::Error| e.to_string();
    let p = soft_disk_packing(30.0, 1.0, 0.3, 1.0, 3, 1e-10).map_err(e)?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).map_err(|x| x.to_string())?;
    let drive = Drive::from_effective_temperature(1.0, 5e-4, 20.0).map_err(|e| e.to_string())?;
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 3).map_err(e)?;
    let mut state = State::new(p.positions.clone(), 3).map_err(e)?;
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
        integ.step(&mut state, &mut disks).map_err(e)?;
    }
    let mut rows = Vec::new();
    for k in 1..=total {
        for _ in 0..100 {
            integ.step(&mut state, &mut disks).map_err(e)?;
        }
        integ.velocities(&mut disks, &state, &mut v).map_err(e)?;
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

#[derive(Serialize)]
struct TableRow {
    knob: String,
    setting: f64,
    error: f64,
    standard_error: f64,
    seconds: f64,
}

fn table(md: &mut String, title: &str, note: &str, setting: &str, rows: &[TableRow]) {
    md.push_str(&format!(
        "\n## {title}\n\n{note}\n\n| knob | {setting} | rel. error | SE | wall time / s |\n|---|---|---|---|---|\n"
    ));
    for r in rows {
        md.push_str(&format!(
            "| {} | {} | {:.2e} | {:.1e} | {:.3} |\n",
            r.knob, r.setting, r.error, r.standard_error, r.seconds
        ));
    }
}

/// An error-against-time plot (log10 of both) of a table.
fn plot_table(name: &str, rows: &[TableRow], dir: &std::path::Path) -> Result<(), String> {
    let mut knobs: Vec<&str> = rows.iter().map(|r| r.knob.as_str()).collect();
    knobs.dedup();
    for k in knobs {
        let sel: Vec<&TableRow> = rows
            .iter()
            .filter(|r| r.knob == k && r.error > 0.0 && r.seconds > 0.0)
            .collect();
        if sel.len() < 2 {
            continue;
        }
        let curve = crate::scene::Curve {
            name: format!("{name}_{}", k.replace(' ', "_")),
            x_label: "log10 wall time / s".into(),
            y_label: "log10 relative error".into(),
            x: sel.iter().map(|r| r.seconds.log10()).collect(),
            y: sel.iter().map(|r| r.error.log10()).collect(),
            se: vec![0.0; sel.len()],
            ..Default::default()
        };
        crate::cli::plot::curve(
            &curve,
            &format!("{name}: {k}"),
            &dir.join(format!("{}.svg", curve.name)),
        )?;
    }
    Ok(())
}

/// The dense path against numpy: faer's sequential `self_adjoint_eigen` (through
/// [`crate::modes::DenseModes`]) and `numpy.linalg.eigh` with one BLAS thread, on the Hessian of
/// the same N = 3183 soft-disk packing (the paper's, box side 100, φ = 1), `repeats` times each,
/// medians. numpy is only called as an outside program (`python3` with numpy installed), never
/// a dependency. Writes `runs/bench/eigh.md`.
fn against_numpy(repeats: usize) -> Result<String, String> {
    use crate::dynamics::soft_disk_packing;
    use crate::models::{Potential, SoftDisks};
    use crate::modes::DenseModes;
    let p = soft_disk_packing(100.0, 1.0, 0.3, 1.0, 1, 1e-10).map_err(|e| e.to_string())?;
    let mut disks = SoftDisks::new(p.domain, p.radii.clone(), 1.0).map_err(|e| e.to_string())?;
    let h = disks.hessian(&p.positions).map_err(|e| e.to_string())?;
    let m = 2 * h.cells();
    let dir = output_root().join("bench");
    let matrix = dir.join(format!("hessian_{}.f64", h.cells()));
    let bytes: Vec<u8> = h.to_dense().iter().flat_map(|x| x.to_le_bytes()).collect();
    write_atomic(&matrix, &bytes).map_err(|e| e.to_string())?;
    let mut faer_times = Vec::new();
    let mut faer_range = (0.0, 0.0);
    for _ in 0..repeats {
        let t0 = Instant::now();
        let modes = DenseModes::new(&h).map_err(|e| e.to_string())?;
        faer_times.push(t0.elapsed().as_secs_f64());
        let e = modes.eigenvalues();
        faer_range = (e[0], e[m - 1]);
    }
    faer_times.sort_unstable_by(f64::total_cmp);
    let faer = faer_times[repeats / 2];
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/eigh_numpy.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(&matrix)
        .arg(m.to_string())
        .arg(repeats.to_string())
        .env("OPENBLAS_NUM_THREADS", "1")
        .env("OMP_NUM_THREADS", "1")
        .env("MKL_NUM_THREADS", "1")
        .output()
        .map_err(|e| format!("could not run python3 ({e}); install Python 3 and numpy (pip install numpy) for this comparison"))?;
    let _ = std::fs::remove_file(&matrix);
    if !out.status.success() {
        return Err(format!(
            "{} failed (is numpy installed? pip install numpy): {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let line = String::from_utf8_lossy(&out.stdout);
    let fields: Vec<f64> = line
        .split_whitespace()
        .map(|t| t.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| {
            format!(
                "unexpected output from {}: {line:?} ({e})",
                script.display()
            )
        })?;
    let [numpy, lo, hi] = fields[..] else {
        return Err(format!(
            "unexpected output from {}: {line:?}",
            script.display()
        ));
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let md = format!(
        "# Dense eigendecomposition: faer against numpy\n\nMachine: {cores} cores. Hessian of the \
         N = {} soft-disk packing ({m} × {m}); eigenvalues and eigenvectors; one thread each; \
         median of {repeats}.\n\n| | seconds | λ_min | λ_max |\n|---|---|---|---|\n\
         | faer `self_adjoint_eigen` | {faer:.2} | {:.6e} | {:.15e} |\n\
         | numpy `eigh` (OpenBLAS/LAPACK) | {numpy:.2} | {lo:.6e} | {hi:.15e} |\n\n\
         faer / numpy = **{:.3}**; largest eigenvalues differ by {:.1e} relative.\n",
        h.cells(),
        faer_range.0,
        faer_range.1,
        faer / numpy,
        ((faer_range.1 - hi) / hi).abs()
    );
    write_atomic(&dir.join("eigh.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    Ok(md)
}

/// Runs the benchmark tables; `--quick` runs a smoke subset; `--numpy` only compares the dense
/// eigendecomposition with numpy's (minutes).
pub fn run(args: &BenchArgs) -> ExitCode {
    let done = if args.numpy {
        against_numpy(2).map(|md| print!("{md}"))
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

/// Every table, printed and written to `runs/bench/` (Markdown, JSON, one plot per table).
fn all_tables(quick: bool) -> Result<(), String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rows = continuum(quick)?;
    let mut md = format!(
        "# swirl benchmarks: error against run time\n\nMachine: {cores} cores; {} build.\n\n\
         ## Continuum: velocity autocorrelation quadrature\n\n\
         Error: max relative error against the 20-digit reference values (18 cases).\n\n\
         | rel_tol | max rel. error | µs per evaluation |\n|---|---|---|\n",
        if cfg!(debug_assertions) {
            "dev"
        } else {
            "release"
        }
    );
    for r in &rows {
        md.push_str(&format!(
            "| {:.0e} | {:.2e} | {:.2} |\n",
            r.setting, r.error, r.micros
        ));
    }
    let extra = [
        (
            "integrator",
            integrators(quick),
            "Integrators",
            "Harmonic trap, k = ζ = τ = v0 = 1, 2000 cells over 100 time units: |<|r|²> − 1/2|/(1/2); dt up to the stability bound 2ζ/k = 2.",
            "dt",
        ),
        (
            "modes",
            modes(quick),
            "Normal modes: dense eigen vs sparse solve for G(q), q ≤ 1",
            "Soft disks at φ = 1, τ = 20: the sparse path's max relative difference from the dense one.",
            "N",
        ),
        (
            "statistics",
            statistics(quick),
            "Statistics: snapshots vs standard error of G(q)",
            "286 soft disks, T_eff = 5e-4, τ = 20, a snapshot every time unit; relative SE of G at the lowest shell (10 blocks); time includes the simulation.",
            "snapshots",
        ),
    ];
    let dir = output_root().join("bench");
    let mut tables = serde_json::Map::new();
    for (name, rows, title, note, setting) in extra {
        let rows = rows.map_err(|e| format!("{name}: {e}"))?;
        table(&mut md, title, note, setting, &rows);
        plot_table(name, &rows, &dir).map_err(|e| format!("plotting {name}: {e}"))?;
        tables.insert(name.to_string(), serde_json::json!(rows));
    }
    print!("{md}");
    let json = serde_json::json!({ "cores": cores, "continuum": rows, "tables": tables });
    write_atomic(&dir.join("bench.md"), md.as_bytes())
        .and_then(|_| write_atomic(&dir.join("bench.json"), json.to_string().as_bytes()))
        .map_err(|e| format!("could not write the bench report: {e}"))
}
