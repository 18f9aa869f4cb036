//! `cargo xtask run SCENE.toml [--out DIR]`: runs a scene with a progress bar, then plots each
//! measured curve beside its predictions.

use std::path::PathBuf;
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};
use swirl::scene::{Scene, run_scene};

use crate::plot;

/// Parses `SCENE.toml [--out DIR] [--no-plots]` and runs it.
pub fn run(args: &[String]) -> ExitCode {
    let mut scene_path: Option<PathBuf> = None;
    let mut out: Option<PathBuf> = None;
    let mut plots = true;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => match it.next() {
                Some(d) => out = Some(PathBuf::from(d)),
                None => return usage("--out needs a directory"),
            },
            "--no-plots" => plots = false,
            s if s.starts_with("--") => return usage(&format!("unknown option '{s}' for run")),
            s => scene_path = Some(PathBuf::from(s)),
        }
    }
    let Some(scene_path) = scene_path else {
        return usage("run needs a scene file (see scenes/)");
    };
    if let Ok(text) = std::fs::read_to_string(&scene_path)
        && swirl::scene::is_piv_scene(&text)
    {
        return run_piv(&scene_path, &text, out, plots);
    }
    let scene = match Scene::read(&scene_path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = out.unwrap_or_else(|| crate::report::target_dir().join("runs").join(&scene.name));
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(scene.name.clone());
    let result = run_scene(&scene, &out, &mut |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    let res = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    if plots && let Err(e) = plot_all(&res.curves, &scene.name, &out) {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    println!(
        "{}: {} particles, {} snapshots, v0 = {:.4}, T_eff = {:.3e}{}",
        scene.name,
        res.particles,
        res.snapshots,
        res.speed,
        res.effective_temperature,
        res.resumed_from_step
            .map_or(String::new(), |s| format!(" (resumed from step {s})"))
    );
    if let Some([b, bse, mu, muse]) = res.moduli {
        println!("  B = {b:.4} ± {bse:.4}, μ = {mu:.4} ± {muse:.4}");
    }
    println!(
        "  <|v|²> = {:.5e}{}",
        res.mean_square_velocity,
        res.continuum_mean_square_velocity
            .map_or(String::new(), |[p, m]| format!(
                " (continuum: {p:.5e} with q_m = 2π/a, {m:.5e} with 2√π/a)"
            ))
    );
    if let Some((t, reached)) = res.tau_alpha {
        println!("  τ_α {} {t}", if reached { "=" } else { "≥" });
    }
    for (stage, s) in &res.seconds {
        println!("  {stage}: {s:.2} s");
    }
    println!("  outputs in {}", out.display());
    ExitCode::SUCCESS
}

fn usage(msg: &str) -> ExitCode {
    eprintln!("error: {msg}\nusage: cargo xtask run SCENE.toml [--out DIR] [--no-plots]");
    ExitCode::from(2)
}

fn run_piv(path: &std::path::Path, text: &str, out: Option<PathBuf>, plots: bool) -> ExitCode {
    use swirl::scene::{PivScene, run_piv_scene};
    let scene = match PivScene::from_toml(text, &path.display().to_string()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = out.unwrap_or_else(|| crate::report::target_dir().join("runs").join(&scene.name));
    let base = path.parent().unwrap_or(std::path::Path::new("."));
    let res = match run_piv_scene(&scene, base, &out) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    if plots && let Err(e) = plot_all(&res.curves, &scene.name, &out) {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let [xi, xse, xlo, xhi] = res.xi_transverse;
    let [tau, tse, tlo, thi] = res.persistence_time;
    let (lu, tu) = (&scene.piv.length_unit, &scene.piv.time_unit);
    println!(
        "{}: {} frames, {} masked vectors",
        scene.name, res.frames, res.masked
    );
    if let Some(g) = &scene.piv.synthetic {
        println!(
            "  put in: ξ_T = {} {lu}, (B+μ)/μ = {}",
            g.xi_transverse, scene.fit.modulus_ratio
        );
    }
    println!(
        "  ξ_T = {xi:.3} ± {xse:.3} {lu} (95 %: {xlo:.3} – {xhi:.3}), v0/v̄ = {:.3}",
        res.speed_ratio
    );
    println!(
        "  τ = {tau:.4} ± {tse:.4} {tu} (95 %: {tlo:.4} – {thi:.4}), μ/ζ = {:.4} {lu}²/{tu}",
        res.shear_over_friction
    );
    println!("  outputs in {}", out.display());
    ExitCode::SUCCESS
}

/// One SVG per curve in `out/plots`.
fn plot_all(
    curves: &[swirl::scene::Curve],
    name: &str,
    out: &std::path::Path,
) -> Result<(), String> {
    let dir = out.join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for c in curves {
        let title = format!("{name}: {}", c.name.replace('_', " "));
        plot::curve(c, &title, &dir.join(format!("{}.svg", c.name)))
            .map_err(|e| format!("plotting {}: {e}", c.name))?;
    }
    Ok(())
}
