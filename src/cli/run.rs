//! `swirl run SCENE.toml [--out DIR] [--no-plots]` (also `cargo xtask run`): runs a scene with a
//! progress bar, then plots each measured curve beside its predictions.

use crate::cli::CliError;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::scene::{Estimate, RunMonitor, Scene, run_scene_with};
use indicatif::{ProgressBar, ProgressStyle};

use super::plot;

/// `swirl run SCENE.toml [--out DIR] [--no-plots]`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scene file (TOML; `scenes/` has the built-in ones).
    pub scene: PathBuf,
    /// Output folder (default `runs/NAME`). A run resumes from the checkpoint in `DIR/.work`
    /// if one of the same scene is there.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write no SVG plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// Runs a scene with a progress bar, then plots each measured curve beside its predictions.
pub fn run(args: &RunArgs) -> ExitCode {
    let (scene_path, out, plots) = (args.scene.clone(), args.out.clone(), !args.no_plots);
    if let Ok(text) = std::fs::read_to_string(&scene_path)
        && crate::scene::is_piv_scene(&text)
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
    let out = out.unwrap_or_else(|| super::default_out(&scene.name));
    if let Some(reason) = scene.stationarity().reason {
        eprintln!("warning: {reason}; its results will be marked as not stationary");
    }
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(scene.name.clone());
    let result = run_scene_with(&scene, &out, &mut Bar(&bar));
    bar.finish_and_clear();
    let res = match plotted(result, normalised, &scene.name, &out, plots) {
        Ok(r) => r,
        Err(code) => return code,
    };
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
    if let Some(m) = res.moduli {
        let (b, bse, mu, muse) = (m.bulk, m.bulk_se, m.shear, m.shear_se);
        println!("  B = {b:.4} ± {bse:.4}, μ = {mu:.4} ± {muse:.4}");
    }
    println!(
        "  <|v|²> = {:.5e}{}",
        res.mean_square_velocity,
        res.continuum_mean_square_velocity
            .map_or(String::new(), |c| format!(
                " (continuum: {:.5e} with q_m = 2π/a, {:.5e} with 2√π/a)",
                c.paper_cutoff, c.mode_count_cutoff
            ))
    );
    if let Some(t) = res.tau_alpha {
        let at_least = if t.reached { "=" } else { "≥" };
        println!("  τ_α {at_least} {}", t.value);
    }
    if let Some(reason) = &res.stationarity.reason {
        println!("  warning: {reason}");
    }
    for (stage, s) in &res.seconds {
        println!("  {stage}: {s:.2} s");
    }
    println!("  outputs in {}", out.display());
    ExitCode::SUCCESS
}

/// The progress bar, with each note printed above it as it comes.
struct Bar<'a>(&'a ProgressBar);

impl RunMonitor for Bar<'_> {
    fn progress(&mut self, done: u64, total: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
    }
    fn note(&mut self, text: &str) {
        self.0.suspend(|| eprintln!("{text}"));
    }
}

fn run_piv(path: &std::path::Path, text: &str, out: Option<PathBuf>, plots: bool) -> ExitCode {
    use crate::scene::{PivScene, run_piv_scene};
    let scene = match PivScene::from_toml(text, &path.display().to_string()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = out.unwrap_or_else(|| super::default_out(&scene.name));
    let base = path.parent().unwrap_or(std::path::Path::new("."));
    let result = run_piv_scene(&scene, base, &out);
    let res = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    if plots && let Err(e) = plot_piv(&res, &scene.name, &out) {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    print_piv(&scene, &res);
    println!("  outputs in {}", out.display());
    if !res.requested_fits_made() {
        eprintln!("the measured curves are written; the failed fits are left out of them");
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

/// A PIV run's summary: the series, the fits with their intervals, the tracers, and on stderr
/// the failed fits, a series too short for honest intervals and assumed units.
fn print_piv(scene: &crate::scene::PivScene, res: &crate::scene::PivResults) {
    let (lu, tu) = (&res.units.length, &res.units.time);
    println!(
        "{}: {} frames, {} masked vectors, grid spacing {} × {} {lu}",
        scene.name, res.frames, res.masked, res.grid_spacing[0], res.grid_spacing[1]
    );
    if let Some(g) = &scene.piv.synthetic {
        println!(
            "  put in: ξ_T = {} {lu}, (B+μ)/μ = {}",
            g.xi_transverse, scene.fit.modulus_ratio
        );
    }
    if let (
        Some(Estimate {
            value: xi,
            standard_error: xse,
            interval: [xlo, xhi],
        }),
        Some(r),
    ) = (res.xi_transverse, res.speed_ratio)
    {
        println!(
            "  paper's single-parameter fit: ξ_T = {xi:.3} ± {xse:.3} {lu} (95 %: {xlo:.3} – \
             {xhi:.3}), v0/v̄ = {r:.3}; a = {} {lu} ({})",
            res.cell_size.0, res.cell_size.1
        );
    }
    if let Some(w) = &res.windowed {
        print_windowed(w, (lu, tu));
    }
    if let (
        Some(Estimate {
            value: tau,
            standard_error: tse,
            interval: [tlo, thi],
        }),
        Some(mz),
    ) = (res.persistence_time, res.shear_over_friction)
    {
        println!(
            "  τ = {tau:.4} ± {tse:.4} {tu} (95 %: {tlo:.4} – {thi:.4}), μ/ζ = {mz:.4} {lu}²/{tu}"
        );
    }
    if let Some(t) = &res.tau_alpha {
        let at_least = if t.reached { "=" } else { "≥" };
        println!(
            "  tracers carried by the field: τ_α {at_least} {:.4} {tu} (F_s at q = {:.4} 1/{lu})",
            t.value, t.q
        );
    }
    for f in &res.failures {
        eprintln!("{f}");
    }
    if let Some(why) = &res.blocks.too_short {
        eprintln!("no honest interval: {why}");
    }
    if let Some(why) = &res.units_assumed {
        eprintln!("units {why}");
    }
}

/// The windowed fit's lines of a PIV run's summary.
fn print_windowed(w: &crate::scene::WindowedReport, (lu, tu): (&str, &str)) {
    let Estimate {
        value: xi,
        standard_error: xse,
        interval: [xlo, xhi],
    } = w.xi_transverse;
    let window = w.window.map_or(
        "a synthetic field on the grid's lattice".into(),
        |[x, y]| format!("{x} × {y} {lu} windows"),
    );
    println!(
        "  windowed fit ({window}, |q| ≤ {:.4} 1/{lu}, {} shells): ξ_T = {xi:.3} ± {xse:.3} \
         {lu} (95 %: {xlo:.3} – {xhi:.3}), χ²_red = {:.2}",
        w.q_max, w.shells, w.reduced_chi_squared
    );
    if let Some(Estimate {
        value: v0,
        standard_error: se,
        ..
    }) = w.self_propulsion_speed
    {
        println!(
            "    v0 from the amplitude: {v0:.4} ± {se:.4} {lu}/{tu} (the grid's rms speed {:.4})",
            w.grid_rms_speed
        );
    }
    if let (
        Some(Estimate {
            value: t,
            standard_error: se,
            interval: [lo, hi],
        }),
        Some(mz),
    ) = (w.persistence_time, w.shear_over_friction)
    {
        let how = if w.window.is_some() {
            ", the modes seen through the window"
        } else {
            ""
        };
        println!(
            "    τ at this ξ_T{how}: {t:.4} ± {se:.4} {tu} (95 %: {lo:.4} – {hi:.4}), μ/ζ = \
             {mz:.4} {lu}²/{tu}"
        );
    }
}

/// The run's results, their curves plotted into `out/plots` unless `plots` is off; an error of
/// the run or of the plots is said on stderr and becomes exit code 1.
fn plotted<T>(
    result: Result<T, crate::scene::SceneError>,
    curves: fn(&T) -> Vec<crate::scene::Curve>,
    name: &str,
    out: &std::path::Path,
    plots: bool,
) -> Result<T, ExitCode> {
    let fail = |e: &dyn std::fmt::Display| {
        eprintln!("error: {e}");
        ExitCode::FAILURE
    };
    let res = result.map_err(|e| fail(&e))?;
    if plots {
        plot_all(&curves(&res), name, out).map_err(|e| fail(&e))?;
    }
    Ok(res)
}

/// The curves as the paper draws them (the CSVs keep the raw values): G(q)/v0², and the
/// velocity autocorrelation over its value at lag 0, ⟨v(t)·v(0)⟩/⟨v²⟩, predictions scaled alike.
fn normalised(res: &crate::scene::RunResults) -> Vec<crate::scene::Curve> {
    use crate::scene::Observable;
    let scaled = |c: &crate::scene::Curve, by: f64, label: &str| {
        let mut c = c.clone();
        let scale = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x /= by);
        scale(&mut c.y);
        scale(&mut c.se);
        c.predictions.iter_mut().for_each(|p| scale(&mut p.values));
        c.y_label = label.to_string();
        c
    };
    let v2 = res.speed * res.speed;
    let (length, time) = units(&res.scene);
    res.curves
        .iter()
        .map(|c| {
            let mut c = if c.name.observable() == Some(Observable::VelocityStructure) && v2 > 0.0 {
                scaled(c, v2, "G(q)/v0²")
            } else if c.name.observable() == Some(Observable::VelocityAutocorrelation)
                && c.y.first().is_some_and(|&y0| y0 > 0.0)
            {
                scaled(c, c.y[0], "⟨v(t)·v(0)⟩/⟨v²⟩")
            } else {
                c.clone()
            };
            with_units(&mut c, length, time);
            c
        })
        .collect()
}

/// The scene's length and time units, as an axis label names them: those of its `units`, else
/// the mean radius and `ζ/k` (soft disks) or the mean cell radius `√(Ā0/π)` and `ζ/(K r̄²)`
/// (SPV) of a model in its own units, else (a radius set without `units`) "length" and "time".
fn units(scene: &crate::scene::Scene) -> (&str, &str) {
    use crate::scene::Model;
    if let Some(u) = &scene.units {
        return (&u.length, &u.time);
    }
    match &scene.model {
        Model::SoftDisks(m) if m.radius.is_none() => ("σ̄", "ζ/k"),
        Model::Spv(m) if m.radius.is_none() => ("r̄", "ζ/(K r̄²)"),
        _ => ("length", "time"),
    }
}

/// Units in the axis labels of a plotted curve (its CSV keeps the bare names).
pub(crate) fn with_units(c: &mut crate::scene::Curve, length: &str, time: &str) {
    use crate::scene::Observable as O;
    let is = |o: O| c.name.observable() == Some(o);
    if is(O::VelocityStructure) {
        c.x_label = format!("q (1/{length})");
    } else if is(O::VelocityCorrelation) {
        c.x_label = format!("r ({length})");
        c.y_label = format!("C_vv(r) (({length}/({time}))²)");
    } else if is(O::MeanSquareDisplacement) {
        c.x_label = format!("t ({time})");
        c.y_label = format!("⟨|Δr|²⟩ ({length}²)");
    } else if is(O::VelocityAutocorrelation) || is(O::SelfIntermediateScattering) {
        c.x_label = format!("t ({time})");
    }
}

/// One SVG per curve in `out/plots`.
pub(crate) fn plot_all(
    curves: &[crate::scene::Curve],
    name: &str,
    out: &std::path::Path,
) -> Result<(), CliError> {
    plot_titled(curves, out, &|c| title(name, c))
}

/// A plot's title: the run's name and the curve's.
fn title(name: &str, c: &crate::scene::Curve) -> String {
    format!("{name}: {}", c.name.as_str().replace('_', " "))
}

/// [`plot_all`] with each plot's title from `title`.
fn plot_titled(
    curves: &[crate::scene::Curve],
    out: &std::path::Path,
    title: &dyn Fn(&crate::scene::Curve) -> String,
) -> Result<(), CliError> {
    let dir = out.join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| CliError::file(&dir, e))?;
    for c in curves {
        plot::curve(c, &title(c), &dir.join(format!("{}.svg", c.name)))
            .map_err(|e| format!("plotting {}: {e}", c.name))?;
    }
    Ok(())
}

/// A PIV series' plots, each title naming the fits of its panel that failed ("G(q): the
/// windowed G(q) fit failed"), so that a panel without its fit curve says why.
pub(crate) fn plot_piv(
    res: &crate::scene::PivResults,
    name: &str,
    out: &std::path::Path,
) -> Result<(), CliError> {
    plot_titled(&res.curves, out, &|c| {
        let failed: Vec<&str> = res
            .failures
            .iter()
            .filter(|f| {
                f.step
                    .curve()
                    .is_some_and(|o| c.name.observable() == Some(o))
            })
            .map(|f| f.step.name())
            .collect();
        match failed.is_empty() {
            true => title(name, c),
            false => format!("{} ({} failed)", title(name, c), failed.join(", ")),
        }
    })
}

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    fn scene(extra_model: &str, units: &str) -> Scene {
        let text = format!(
            "name = \"u\"\nseed = 1\n{units}\n[model]\nkind = \"soft_disks\"\nbox_side = 400.0\n\
             {extra_model}\n[dynamics]\nspeed = 1.0\npersistence_time = 1.0\nduration = 10.0\n"
        );
        Scene::from_toml(&text, "u.toml").unwrap()
    }

    /// Axis labels name the scene's units, the model's own, or plain "length" and "time" for a
    /// model given a radius but no unit names (never σ̄ for lengths that are not in σ̄).
    #[test]
    fn axis_units_follow_the_scene() {
        let named = scene("radius = 11.0", "units = { length = \"µm\", time = \"h\" }");
        assert_eq!(super::units(&named), ("µm", "h"));
        assert_eq!(super::units(&scene("", "")), ("σ̄", "ζ/k"));
        assert_eq!(
            super::units(&scene("radius = 11.0", "")),
            ("length", "time")
        );
    }
}
