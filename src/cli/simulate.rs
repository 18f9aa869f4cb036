//! `swirl experiment … --simulate`: the matched simulations of each series
//! ([`crate::scene::matched_scene`]: soft disks, dividing soft disks, SPV sheet in the series'
//! fitted units), each run, seen through the series' own PIV grid and windows
//! ([`crate::scene::write_piv_view`], number-weighted window means) and analysed by the same PIV
//! scene, their B, D, E and G curves drawn over the experiment's in `STEM/plots/matched_*.svg`.

use crate::cli::CliError;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use super::experiment_args::ExperimentArgs;
use super::plot::{Figure, Legend, Mark, Point, Series, figure};
use crate::scene::{
    Curve, CurveName, MatchedKind, Matching, PivResults, PivScene, PivVelocity, RunMonitor,
    matched_scene, run_piv_scene, run_scene_with,
};

/// One matched simulation, seen through the experiment's PIV.
pub(super) struct Simulated {
    pub(super) kind: MatchedKind,
    /// Cells at the start (a dividing population changes its number).
    pub(super) cells: usize,
    /// The simulation's PIV fits and curves.
    pub(super) res: PivResults,
    /// What the matching took from the templates.
    pub(super) notes: Vec<String>,
    /// Wall-clock seconds of the run.
    pub(super) seconds: f64,
}

/// Sides of the simulated sheet in fields of view: the simulation is a periodic sheet
/// `2 × 2` fields of view, seen through the first one only, not periodic, as the series' camera
/// sees part of a larger sheet (the windowed model's sampling, physics §6).
const SHEET_PER_FIELD: f64 = 2.0;

/// What the series fixes in its simulations; without `--cell-area` there is no size to match.
fn matching(a: &ExperimentArgs, exp: &PivResults) -> Result<Matching, CliError> {
    let Some(cell_area) = a.cell_area else {
        return Err(
            "--simulate needs --cell-area: the matched cells' area (the paper's \
                    π·11² ≈ 380 µm²), which also gives v0 from the windowed fit"
                .into(),
        );
    };
    let w = exp.windowed.as_ref();
    let [dx, dy] = exp.grid_spacing;
    let [nx, ny] = exp.grid_points;
    let m = Matching {
        field_of_view: [nx as f64 * dx, ny as f64 * dy].map(|l| SHEET_PER_FIELD * l),
        cell_area,
        frame_interval: a.frame_interval,
        // Displacements pair each frame with the next: one interval more gives as many.
        duration: a
            .simulate_duration
            .unwrap_or(exp.frames as f64 * a.frame_interval)
            + match exp.scene.piv.velocity() {
                PivVelocity::Displacement => a.frame_interval,
                PivVelocity::Instantaneous => 0.0,
            },
        speed: w.and_then(|w| w.self_propulsion_speed).map(|v| v.value),
        persistence_time: w.and_then(|w| w.persistence_time).map(|t| t.value),
        shear_over_friction: w.and_then(|w| w.shear_over_friction),
        units: exp.units.clone(),
        seed: None,
    };
    let fitted = [m.speed, m.persistence_time, m.shear_over_friction];
    let (l, t) = (&exp.units.length, &exp.units.time);
    if fitted.iter().any(Option::is_none) && (l != "µm" || t != "h") {
        return Err(format!(
            "--simulate: a fit failed, and the templates' values that would replace it are in µm \
             and h, not {l} and {t}: fix the fit (see the failures) or give the series in µm and h"
        )
        .into());
    }
    Ok(m)
}

/// The progress bar of one run, with its notes above it.
struct Bar(ProgressBar);

impl RunMonitor for Bar {
    fn progress(&mut self, done: u64, total: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
    }
    fn note(&mut self, text: &str) {
        self.0.suspend(|| eprintln!("    {text}"));
    }
}

/// Runs the matched simulations of one series (`--matched`, all three by default) into
/// `DIR/simulated/KIND/` and fits each one's PIV view as the series was fitted; returns them
/// with the matching they share.
pub(super) fn simulate(
    a: &ExperimentArgs,
    series: (&PivScene, &PivResults),
    dir: &Path,
) -> Result<(Matching, Vec<Simulated>), CliError> {
    let m = matching(a, series.1)?;
    let kinds = a.matched.as_deref().unwrap_or(&MatchedKind::ALL);
    let runs = kinds
        .iter()
        .copied()
        .map(|kind| {
            let sim_dir = dir.join("simulated").join(kind.name());
            run_matched((kind, &m), series, &sim_dir)
        })
        .collect::<Result<_, _>>()?;
    Ok((m, runs))
}

/// Runs `kind`'s simulation matched to `m` into `sim_dir` (a progress bar while it runs) and
/// fits its PIV view as the series was fitted, into `sim_dir/piv`.
pub(super) fn run_matched(
    (kind, m): (MatchedKind, &Matching),
    (exp_scene, exp): (&PivScene, &PivResults),
    sim_dir: &Path,
) -> Result<Simulated, CliError> {
    let matched = matched_scene(kind, m).map_err(|e| format!("{}: {e}", kind.name()))?;
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("  {msg} [{bar:40}] {percent}% eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(format!("simulating {}", kind.name()));
    let start = std::time::Instant::now();
    let mut monitor = Bar(bar);
    let run = run_scene_with(&matched.scene, sim_dir, &mut monitor);
    monitor.0.finish_and_clear();
    let run = run.map_err(|e| format!("{}: {e}", kind.name()))?;
    let seconds = start.elapsed().as_secs_f64();
    let res = fitted_as_the_series((exp_scene, exp), kind.name(), sim_dir)?;
    eprintln!(
        "  {}: {} cells, {:.0} s; its PIV view fitted into {}",
        kind.name(),
        run.particles,
        seconds,
        sim_dir.join("piv").display()
    );
    Ok(Simulated {
        kind,
        cells: run.particles,
        res,
        notes: matched.notes,
        seconds,
    })
}

/// The run in `dir` seen through the series' PIV ([`seen_through_piv`]) and fitted by the
/// series' own scene (its grid, windows, blocks, modulus ratio and kind of vectors), into
/// `dir/piv`.
pub(super) fn fitted_as_the_series(
    (exp_scene, exp): (&PivScene, &PivResults),
    name: &str,
    dir: &Path,
) -> Result<PivResults, CliError> {
    let piv = seen_through_piv((exp_scene, exp), dir)?;
    let mut s = exp_scene.clone();
    s.name = format!("{}-{name}", exp_scene.name);
    s.piv.csv = Some(piv.display().to_string());
    (s.piv.frames, s.piv.format, s.piv.pixel_size) = (None, None, None);
    (s.piv.length_unit, s.piv.time_unit) = (None, None);
    // The view's vectors are of the series' kind: stated, so that a synthetic series' default
    // (instantaneous) carries over too.
    s.piv.velocity = Some(exp_scene.piv.velocity());
    Ok(run_piv_scene(&s, Path::new("/"), &dir.join("piv")).map_err(|e| format!("{name}: {e}"))?)
}

/// The run's trajectory averaged over the experiment's windows (grid spacing `Δx`, the fitted
/// window's overlap), written as `DIR/piv.csv` in the experiment's units: each frame's
/// velocities, or, for a series of displacements, each frame's displacements to the next over
/// the frame interval, as PIV measures them.
fn seen_through_piv(
    (exp_scene, exp): (&PivScene, &PivResults),
    dir: &Path,
) -> Result<PathBuf, CliError> {
    let gsd = dir.join("trajectory.gsd");
    let (frames, _) = swirl_io::trajectory::read_trajectory(std::slice::from_ref(&gsd))?;
    let [lx, ly] = frames
        .first()
        .and_then(|f| f.domain)
        .ok_or_else(|| format!("{}: no periodic box in the trajectory", gsd.display()))?;
    let domain = swirl_geometry::PeriodicBox::new(lx, ly)?;
    let spacing = exp.grid_spacing[0];
    let window = exp
        .windowed
        .as_ref()
        .and_then(|w| w.window)
        .map_or(2.0 * spacing, |w| w[0]);
    let overlap = (1.0 - spacing / window).max(0.0);
    let refs: Vec<&swirl_io::Frame> = frames.iter().collect();
    let (l, t) = (&exp.units.length, &exp.units.time);
    let path = dir.join("piv.csv");
    let grid = crate::scene::PivGrid {
        domain,
        spacing,
        overlap,
        units: Some((l, t)),
        displacement_interval: match exp_scene.piv.velocity() {
            PivVelocity::Displacement => Some(exp_scene.piv.frame_interval),
            PivVelocity::Instantaneous => None,
        },
        field_of_view: Some(exp.grid_points),
    };
    crate::scene::write_piv_view(&refs, &gsd.display().to_string(), &grid, &path)?;
    // The PIV scene reads it relative to "/": the absolute path.
    std::fs::canonicalize(&path).map_err(|e| CliError::file(&path, e))
}

/// The panels drawn over each other: `(curve name, panel, [linear x, linear y])`, the way the
/// paper draws them (B on log–log axes, D, E and G on linear ones).
pub(super) const PANELS: [(&str, &str, [bool; 2]); 4] = [
    ("velocity_structure", "B", [false, false]),
    ("velocity_autocorrelation", "D", [true, true]),
    ("mean_speed", "E", [true, true]),
    ("speed_distribution", "G", [true, true]),
];

/// A time series without error bars (E, one value per frame) is drawn as lines.
const LINES: &str = "mean_speed";

/// One panel with several labelled curves over each other (the first as measured points with
/// bars, the rest as lines unless `all_points`), written to `path`; nothing when none has the
/// curve.
pub(super) fn overlay(
    (name, title, [linear_x, linear_y]): (&str, String, [bool; 2]),
    curves: &[(&str, &PivResults)],
    all_points: bool,
    path: &Path,
) -> Result<(), CliError> {
    let found: Vec<(&str, &Curve)> = curves
        .iter()
        .filter_map(|(label, r)| {
            Some((
                *label,
                r.curves.iter().find(|c| c.name == CurveName::from(name))?,
            ))
        })
        .collect();
    let Some((_, first)) = found.first() else {
        return Ok(());
    };
    let series = found
        .iter()
        .enumerate()
        .map(|(k, (label, c))| {
            let mark = match (name == LINES, k == 0 || all_points) {
                (false, true) => Mark::Bars,
                _ => Mark::Line,
            };
            // A linear axis shows x = 0 (D's and E's first point); a log axis only x > 0.
            let points = (0..c.x.len())
                .filter(|&i| c.y[i].is_finite() && (linear_x || c.x[i] > 0.0))
                .map(|i| Point::new(c.x[i], c.y[i], c.se.get(i).copied().unwrap_or(0.0)))
                .collect();
            Series {
                label: label.to_string(),
                colour: k,
                mark,
                points,
            }
        })
        .collect();
    let fig = Figure {
        title,
        x_label: first.x_label.clone(),
        y_label: first.y_label.clone(),
        series,
        legend: if linear_y {
            Legend::UpperRight
        } else {
            Legend::LowerLeft
        },
        linear_y,
        linear_x,
    };
    figure(&fig, path)
}

/// The experiment's panels B, D, E and G with the matched simulations' curves over them, in
/// `DIR/plots/matched_NAME.svg`.
pub(super) fn overlays(
    (stem, exp): (&str, &PivResults),
    sims: &[Simulated],
    dir: &Path,
) -> Result<(), CliError> {
    let mut curves = vec![(stem, exp)];
    curves.extend(sims.iter().map(|s| (s.kind.name(), &s.res)));
    for (name, panel, axes) in PANELS {
        let title = format!(
            "{stem} ({panel}): {} with the matched simulations",
            name.replace('_', " ")
        );
        let path = dir.join("plots").join(format!("matched_{name}.svg"));
        overlay((name, title, axes), &curves, false, &path)?;
    }
    Ok(())
}
