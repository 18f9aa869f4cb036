//! `swirl experiment PIV.csv… --frame-interval T [options]` (also `cargo xtask experiment`): the
//! experiment workflow of physics §6 on one or several PIV series side by side — per series the
//! measured `G(q)`, `C_vv(r)`, autocorrelation, mean speed and speed distribution with the
//! paper's single-parameter fits and the windowed fits (CSV + SVG in `OUT/STEM/`), panels B, D,
//! E and G of every series on one plot each, and one `report.md` with the fitted numbers and
//! intervals.
//!
//! Panel A, the first frame as arrows with its mask, is `OUT/STEM/plots/field_of_view.svg`.
//!
//! Panel F, `F_s` of tracers carried by the field, is `self_intermediate_scattering.csv`.
//!
//! With `--moduli-from SCENE`, every fit is repeated at the `(B+μ)/μ` of that scene's relaxed
//! packing and both are reported.
//!
//! With `--simulate` (and `--cell-area`), the matched simulations run in each series' fitted
//! units and their curves are drawn over the series' (`super::simulate`).

use crate::cli::CliError;
use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use super::calibrate::{Calibrated, calibrate_series, calibration_table, draw_calibrated};
use super::experiment_args::ExperimentArgs;
use super::experiment_series::{claim_folder, plan, scene};
use super::simulate::{PANELS, Simulated, overlay, overlays, simulate};
use crate::scene::{
    BLOCK_SPAN, Estimate, FittedModuli, MatchedKind, PivResults, PivScene, PivSource, PivVelocity,
    Scene, packing_moduli, read_piv_source, run_piv_scene,
};

/// Runs `experiment`; a series whose windowed fits failed is reported and makes the exit code 1
/// (the paper's reference fit failing is reported only). Every
/// series is read and checked before anything is written: a refused one (bad file, option out
/// of range) exits with 2 and leaves the output folder as it was.
pub fn run(a: &ExperimentArgs) -> ExitCode {
    let planned = match plan(a) {
        Ok(p) => p,
        Err(m) => {
            eprintln!("error: {m}");
            return ExitCode::from(2);
        }
    };
    match experiment(a, planned) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(m) => {
            eprintln!("error: {m}");
            ExitCode::FAILURE
        }
    }
}

/// `(B+μ)/μ` measured from a scene's packing, with what it came from.
struct MeasuredRatio {
    scene: String,
    moduli: FittedModuli,
    /// `1 + B/μ` and its standard error, `√((σ_B/μ)² + (B σ_μ/μ²)²)` (the two fits' errors
    /// taken as independent; finite at B = 0).
    ratio: [f64; 2],
}

/// Relaxes `path`'s packing and fits its moduli (a few seconds for the matched scenes' 1510
/// cells).
fn measured_ratio(path: &Path) -> Result<MeasuredRatio, CliError> {
    let scene = Scene::read(path)?;
    eprintln!(
        "{}: relaxing the packing and fitting its moduli",
        path.display()
    );
    let m = packing_moduli(&scene).map_err(|e| CliError::file(path, e))?;
    if !(m.shear > 0.0 && m.bulk >= 0.0) {
        return Err(format!(
            "{}: the packing's moduli B = {}, μ = {} give no (B+μ)/μ: the packing is not a solid",
            path.display(),
            m.bulk,
            m.shear
        )
        .into());
    }
    let b_over_mu = m.bulk / m.shear;
    let se = (m.bulk_se / m.shear).hypot(b_over_mu * m.shear_se / m.shear);
    Ok(MeasuredRatio {
        scene: scene.name,
        moduli: m,
        ratio: [1.0 + b_over_mu, se],
    })
}

/// A series' name and results, borrowed for a table or a plot.
type Row<'a> = (&'a str, &'a PivResults);

/// One series' fits: at `--modulus-ratio`, and at the measured ratio when asked.
struct Done {
    stem: String,
    res: PivResults,
    measured: Option<PivResults>,
    simulated: Vec<Simulated>,
    /// The calibration by the matched soft disks (`--simulate`, unless 0 rounds).
    calibration: Option<Calibrated>,
}

/// Runs the PIV scene into `dir`, with plots unless `--no-plots`, printing its failures.
fn fitted(
    a: &ExperimentArgs,
    (stem, s): (&str, &PivScene),
    dir: &Path,
) -> Result<PivResults, CliError> {
    let res = run_piv_scene(s, Path::new("/"), dir)?;
    if !a.no_plots {
        super::run::plot_piv(&res, stem, dir)?;
    }
    for f in &res.failures {
        eprintln!("  {f}");
    }
    if let Some(why) = &res.blocks.too_short {
        eprintln!("  no honest interval: {why}");
    }
    if let Some(why) = &res.units_assumed {
        eprintln!("  units {why}");
    }
    Ok(res)
}

fn experiment(a: &ExperimentArgs, planned: Vec<(String, PivScene)>) -> Result<bool, CliError> {
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| super::report::output_root().join("experiment"));
    let ratio = a.moduli_from.as_deref().map(measured_ratio).transpose()?;
    let names: Vec<String> = planned.iter().map(|(n, _)| n.clone()).collect();
    claim_folder(&out, &names)?;
    let mut done: Vec<Done> = Vec::new();
    for (file, (stem, s)) in a.files.iter().zip(planned) {
        let dir = out.join(&stem);
        eprintln!(
            "{}: measuring and fitting into {}",
            file.display(),
            dir.display()
        );
        let mut res = fitted(a, (&stem, &s), &dir)?;
        if !a.no_plots {
            first_frame_quiver(&s.piv, (&stem, &res), &dir)?;
        }
        let measured = match &ratio {
            Some(m) => {
                let (_, mut s) = scene(a, file, m.ratio[0])?;
                s.name = stem.clone();
                eprintln!("  again at (B+μ)/μ = {:.4} from {}", m.ratio[0], m.scene);
                Some(fitted(a, (&stem, &s), &dir.join("moduli-from"))?)
            }
            None => None,
        };
        let (simulated, calibration) = match a.simulate {
            true => {
                let (m, sims) = simulate(a, (&s, &res), &dir)?;
                let first = sims.iter().find(|m| m.kind == MatchedKind::SoftDisks);
                let c = match (a.calibration_rounds, first) {
                    (1.., Some(first)) => Some(calibrate_series(a, (&s, &res), (&m, first), &dir)?),
                    _ => None,
                };
                (sims, c)
            }
            false => (Vec::new(), None),
        };
        if let Some(Calibrated::Made(c)) = &calibration {
            draw_calibrated(&mut res, c, &dir, (&stem, !a.no_plots))?;
        }
        if !a.no_plots && !simulated.is_empty() {
            overlays((&stem, &res), &simulated, &dir)?;
        }
        done.push(Done {
            stem,
            res,
            measured,
            simulated,
            calibration,
        });
    }
    if !a.no_plots {
        series_overlays(&rows(&done), &out)?;
    }
    let report = report(&done, a, ratio.as_ref());
    super::report::write_atomic(&out.join("report.md"), report.as_bytes())
        .map_err(|e| format!("{}: {e}", out.join("report.md").display()))?;
    println!("{report}");
    println!("outputs in {}", out.display());
    // The paper's reference fit, a jackknife or a curve failing is reported, never an error.
    let clean = |r: &PivResults| r.requested_fits_made();
    Ok(done
        .iter()
        .all(|d| clean(&d.res) && d.measured.as_ref().is_none_or(clean)))
}

/// Panel A: the series' first frame as arrows, `DIR/plots/field_of_view.svg`.
fn first_frame_quiver(
    source: &PivSource,
    (stem, res): (&str, &PivResults),
    dir: &Path,
) -> Result<(), CliError> {
    let (l, t) = (&res.units.length, &res.units.time);
    let data = read_piv_source(source, Path::new("/"))?;
    let first = &data.series.frames()[0];
    let title = format!("{stem}: frame 0");
    super::quiver::quiver(
        first,
        &title,
        (l, t),
        &dir.join("plots").join("field_of_view.svg"),
    )
}

/// Each series' name and its fits at `--modulus-ratio`.
fn rows(done: &[Done]) -> Vec<Row<'_>> {
    done.iter().map(|d| (d.stem.as_str(), &d.res)).collect()
}

/// Panels B, D, E and G of every series on one plot each, `OUT/NAME.svg`, as the paper sets
/// its experiments side by side.
fn series_overlays(curves: &[Row<'_>], out: &Path) -> Result<(), CliError> {
    for (name, panel, axes) in PANELS {
        let title = format!("{} of each experiment ({panel})", name.replace('_', " "));
        overlay(
            (name, title, axes),
            curves,
            true,
            &out.join(format!("{name}.svg")),
        )?;
    }
    Ok(())
}

/// `x` to `n` significant figures (scientific notation outside `[10⁻⁴, 10⁶)`), so that a
/// standard error of 0.0001 does not print as 0.00.
pub(super) fn sig(x: f64, n: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&e) {
        return format!("{:.*e}", n.saturating_sub(1), x);
    }
    let places = (n as i32 - 1 - e).max(0) as usize;
    format!("{x:.places$}")
}

/// A setting (grid spacing, window side) to 6 significant figures without trailing zeros:
/// 33.3462, 16.
fn short(x: f64) -> String {
    let s = sig(x, 6);
    match s.contains('.') && !s.contains('e') {
        true => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        false => s,
    }
}

/// `value ± se [lo, hi] unit` (4 and 2 significant figures), or the reason it is missing.
pub(super) fn cell(x: Option<Estimate>, unit: &str) -> String {
    match x {
        Some(Estimate {
            value: v,
            standard_error: se,
            interval: [lo, hi],
        }) => format!(
            "{} ± {} [{}, {}] {unit}",
            sig(v, 4),
            sig(se, 2),
            sig(lo, 4),
            sig(hi, 4)
        ),
        None => "failed (see below)".into(),
    }
}

/// The series: frames, grid, masked vectors, units.
fn inputs_table(s: &mut String, done: &[Row<'_>]) {
    s.push_str(
        "| series | frames | grid spacing | masked vectors | units | correlation time | blocks |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for (stem, r) in done {
        let (l, t) = (&r.units.length, &r.units.time);
        let [dx, dy] = r.grid_spacing;
        let b = &r.blocks;
        let t_c = b.correlation_time.map_or("— (blocks given)".into(), |f| {
            let dt = r.scene.piv.frame_interval;
            format!("{} frames ({} {t})", sig(f, 3), sig(f * dt, 3))
        });
        let warn = if b.too_short.is_some() {
            " (too short: see below)"
        } else {
            ""
        };
        let assumed = if r.units_assumed.is_some() {
            " (assumed: see below)"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "| {stem} | {} | {} × {} {l} | {} | {l}, {t}{assumed} | {t_c} | {} of {} frames{warn} |",
            r.frames,
            short(dx),
            short(dy),
            r.masked,
            b.blocks,
            b.frames_per_block
        );
    }
    for (stem, r) in done {
        if let Some(why) = &r.blocks.too_short {
            let _ = writeln!(s, "\n* **{stem}: no honest interval.** {why}.");
        }
        if let Some(why) = &r.units_assumed {
            let _ = writeln!(s, "\n* **{stem}: units {why}.**");
        }
    }
}

/// Panel F's τ_α per series.
fn tracer_table(s: &mut String, done: &[Row<'_>]) {
    s.push_str("\n| series | τ_α of tracers (F_s < 0.5) | at q |\n|---|---|---|\n");
    for (stem, r) in done {
        let (l, t) = (&r.units.length, &r.units.time);
        let cell = r.tau_alpha.map_or("failed (see below)".into(), |a| {
            format!("{} {:.4} {t}", if a.reached { "=" } else { "≥" }, a.value)
        });
        let q = r
            .tau_alpha
            .map_or("—".into(), |a| format!("{:.4} 1/{l}", a.q));
        let _ = writeln!(s, "| {stem} | {cell} | {q} |");
    }
}

/// v0 from the windowed amplitude, beside the grid's rms speed.
fn speed_table(s: &mut String, done: &[Row<'_>]) {
    s.push_str("\n| series | v0 (windowed amplitude) | rms speed on the grid | v0 / grid rms |\n|---|---|---|---|\n");
    for (stem, r) in done {
        let (l, t) = (&r.units.length, &r.units.time);
        let Some(w) = &r.windowed else { continue };
        let v0 = match w.self_propulsion_speed {
            Some(v) => cell(Some(v), &format!("{l}/{t}")),
            None => "— (give --cell-area)".into(),
        };
        let ratio = w
            .self_propulsion_speed
            .map_or("—".into(), |v| sig(v.value / w.grid_rms_speed, 4));
        let _ = writeln!(
            s,
            "| {stem} | {v0} | {} {l}/{t} | {ratio} |",
            sig(w.grid_rms_speed, 4)
        );
    }
}

/// The fits side by side.
fn fit_table(s: &mut String, done: &[Row<'_>]) {
    s.push_str("\n| series | paper's single-parameter ξ_T | windowed ξ_T | window | vectors (τ's model) | τ (windowed) | μ/ζ (windowed) |\n|---|---|---|---|---|---|---|\n");
    for (stem, r) in done {
        let (l, t) = (&r.units.length, &r.units.time);
        let w = r.windowed.as_ref();
        let window = w.and_then(|w| w.window).map_or("—".into(), |[x, y]| {
            let q = w.map_or(0.0, |w| w.q_max);
            format!("{} × {} {l}, q ≤ {} 1/{l}", short(x), short(y), sig(q, 4))
        });
        // Displacements: the model averages each mode over one frame interval.
        let vectors = w.map_or("—".into(), |w| match w.velocity {
            PivVelocity::Displacement => {
                format!(
                    "displacement over {} {t}",
                    sig(r.scene.piv.frame_interval, 4)
                )
            }
            PivVelocity::Instantaneous => "instantaneous".into(),
        });
        let _ = writeln!(
            s,
            "| {stem} | {} | {} | {window} | {vectors} | {} | {} |",
            cell(r.xi_transverse, l),
            cell(w.map(|w| w.xi_transverse), l),
            cell(w.and_then(|w| w.persistence_time), t),
            w.and_then(|w| w.shear_over_friction)
                .map_or("—".into(), |m| format!("{} {l}²/{t}", sig(m, 4))),
        );
    }
}

/// The matched simulations beside each series: what they were given, and what the same PIV
/// fits find in them.
fn simulated_table(s: &mut String, done: &[Done]) {
    if done.iter().all(|d| d.simulated.is_empty()) {
        return;
    }
    s.push_str(
        "\n## The matched simulations, seen through each series' PIV\n\n\
         Each ran in a periodic sheet of 2 × 2 of the series' fields of view, seen through the \
         first one only (not periodic, as the series' camera sees part of a larger sheet), with \
         its area per cell, the windowed fits' v0 and τ and the stiffness that gives its μ/ζ; \
         frames at the series' interval, averaged over its windows, of the series' kind of \
         vectors. Curves over the series': `STEM/plots/matched_*.svg`.\n\n\
         | series | simulation | cells | run | windowed ξ_T | τ (windowed) | v0 (windowed) |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for d in done {
        let (l, t) = (&d.res.units.length, &d.res.units.time);
        let v0 = |w: Option<&crate::scene::WindowedReport>| match w {
            Some(w) if w.self_propulsion_speed.is_some() => {
                cell(w.self_propulsion_speed, &format!("{l}/{t}"))
            }
            _ => "—".into(),
        };
        let row = |s: &mut String, what: &str, (cells, run): (String, String), r: &PivResults| {
            let w = r.windowed.as_ref();
            let _ = writeln!(
                s,
                "| {} | {what} | {cells} | {run} | {} | {} | {} |",
                d.stem,
                cell(w.map(|w| w.xi_transverse), l),
                cell(w.and_then(|w| w.persistence_time), t),
                v0(w)
            );
        };
        row(s, "the experiment", (String::new(), String::new()), &d.res);
        for m in &d.simulated {
            let run = (m.cells.to_string(), format!("{:.0} s", m.seconds));
            row(s, m.kind.name(), run, &m.res);
        }
        for m in &d.simulated {
            for n in &m.notes {
                let _ = writeln!(s, "\n* {} {}: {n}", d.stem, m.kind.name());
            }
        }
    }
}

/// The report: inputs, the fits side by side (at both ratios with `--moduli-from`), failures,
/// what each file holds.
fn report(done: &[Done], a: &ExperimentArgs, ratio: Option<&MeasuredRatio>) -> String {
    let mut s = String::from("# swirl experiment report\n\n");
    let blocks = match a.blocks {
        Some(b) => format!("{b} blocks of frames (--blocks)"),
        None => format!(
            "blocks of frames each at least {BLOCK_SPAN} of the field's correlation times and \
             the longest lag long (per series below)"
        ),
    };
    let _ = writeln!(
        s,
        "95 % intervals. The windowed fits' errors come from the jackknife over {blocks} \
         (physics §6).\n"
    );
    let primary = rows(done);
    inputs_table(&mut s, &primary);
    tracer_table(&mut s, &primary);
    speed_table(&mut s, &primary);
    let _ = writeln!(s, "\n## Fits at (B+μ)/μ = {}", a.modulus_ratio);
    fit_table(&mut s, &primary);
    if let Some(m) = ratio {
        let at: Vec<Row<'_>> = done
            .iter()
            .filter_map(|d| Some((d.stem.as_str(), d.measured.as_ref()?)))
            .collect();
        let [r, se] = m.ratio;
        let f = &m.moduli;
        let v = super::report::value_with_error;
        let _ = writeln!(
            s,
            "\n## Fits at (B+μ)/μ = {}, from the packing of scene `{}`\n\n\
             Its relaxed packing at v0 = 0: B = {}, μ = {} (in its units). \
             Curves in `STEM/moduli-from/`.",
            v(r, se),
            m.scene,
            v(f.bulk, f.bulk_se),
            v(f.shear, f.shear_se)
        );
        speed_table(&mut s, &at);
        fit_table(&mut s, &at);
    }
    simulated_table(&mut s, done);
    for d in done {
        if let Some(c) = &d.calibration {
            calibration_table(&mut s, (&d.stem, &d.res), c);
        }
    }
    let failures: Vec<String> = done
        .iter()
        .flat_map(|d| {
            let at = d.measured.iter().flat_map(|r| &r.failures);
            let at = at.map(|f| format!("* {} at the measured ratio: {f}", d.stem));
            let own = d.res.failures.iter().map(|f| format!("* {}: {f}", d.stem));
            let sims = d.simulated.iter().flat_map(|m| {
                let kind = m.kind.name();
                m.res
                    .failures
                    .iter()
                    .map(move |f| format!("* {} {kind} (simulated): {f}", d.stem))
            });
            own.chain(at).chain(sims).collect::<Vec<_>>()
        })
        .collect();
    if !failures.is_empty() {
        s.push_str("\n## Fits that failed\n\n");
        s.push_str(&failures.join("\n"));
        s.push('\n');
    }
    s.push_str(
        "\n## Files\n\nPer series, in its folder: `velocity_structure.csv` (B), \
         `velocity_correlation.csv` (C), `velocity_autocorrelation.csv` (D), `mean_speed.csv` \
         (E), `speed_distribution.csv` (G), `results.json`, and `plots/` (with \
         `field_of_view.svg`, A: the first frame's arrows and its masked vectors), and \
         `self_intermediate_scattering.csv` (F: tracers carried by the field). \
         `velocity_structure.svg`, `velocity_autocorrelation.svg`, `mean_speed.svg` and \
         `speed_distribution.svg` here draw every series' B, D, E and G.\n",
    );
    s
}

#[cfg(test)]
mod tests {
    /// Significant figures at every scale, and settings without trailing zeros.
    #[test]
    fn numbers_keep_their_significant_figures() {
        assert_eq!(super::sig(0.000_123_4, 2), "0.00012");
        assert_eq!(super::sig(0.0222, 4), "0.02220");
        assert_eq!(super::sig(12_345.6, 4), "12346");
        assert_eq!(super::sig(1.5e-7, 2), "1.5e-7");
        assert_eq!(super::sig(-3.25, 2), "-3.2");
        assert_eq!(super::short(16.0), "16");
        assert_eq!(super::short(33.346_153_846_153_81), "33.3462");
        assert_eq!(super::short(66.199_999_999_999_82), "66.2");
    }
}
