//! `swirl bench --numpy`: faer's dense eigendecomposition against numpy's `eigh`.

use crate::cli::CliError;
use std::time::Instant;

use crate::cli::report::{output_root, write_atomic};

/// The dense path against numpy: faer's sequential `self_adjoint_eigen` (through
/// [`crate::modes::DenseModes`]) and `numpy.linalg.eigh` with one BLAS thread, on the Hessian of
/// the same N = 3183 soft-disk packing (the paper's, box side 100, φ = 1), `repeats` times each,
/// medians. numpy is only called as an outside program (`python3` with numpy installed), never
/// a dependency. Writes `runs/bench/eigh.md`.
pub(super) fn against_numpy(repeats: usize) -> Result<String, CliError> {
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
        )
        .into());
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
        return Err(format!("unexpected output from {}: {line:?}", script.display()).into());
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
