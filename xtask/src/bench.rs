//! `cargo xtask bench`: error against run time for each numerical knob, as tables (Markdown and
//! JSON under `target/bench/`), with the machine's core count in the header.

use std::process::ExitCode;
use std::time::Instant;

use serde::Serialize;
use swirl_continuum::velocity_autocorrelation_with;

use crate::reference::autocorrelation_cases;
use crate::report::{target_dir, write_atomic};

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

/// Runs the benchmark tables; `--quick` runs a smoke subset.
pub fn run(args: &[String]) -> ExitCode {
    let quick = match args {
        [] => false,
        [a] if a == "--quick" => true,
        _ => {
            eprintln!("error: bench takes only --quick");
            return ExitCode::from(2);
        }
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rows = match continuum(quick) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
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
    print!("{md}");
    let dir = target_dir().join("bench");
    let json = serde_json::json!({ "cores": cores, "rows": rows });
    let written = write_atomic(&dir.join("bench.md"), md.as_bytes())
        .and_then(|_| write_atomic(&dir.join("bench.json"), json.to_string().as_bytes()));
    if let Err(e) = written {
        eprintln!("error: could not write the bench report: {e}");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
