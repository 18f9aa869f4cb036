//! `swirl analyse TRAJ… [--every K] [--observables gq,cvv,autocorr,fs,msd,speed] [--box LX,LY]`
//! (also `cargo xtask analyse`): a scene's observables and plots of a trajectory from HOOMD-blue
//! (GSD), OVITO or swirl (extended XYZ) or SAMoS (one text file per frame), without simulating.

use crate::cli::CliError;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::scene::{
    Analysis, CorrelationSettings, HistogramSettings, LagSettings, Observable, Observables,
    StructureSettings, analyse_trajectory,
};
use swirl_io::{Frame, trajectory::read_trajectory};

/// `swirl analyse TRAJ… [options]`: the observables of a trajectory in `runs/analyse/STEM`
/// unless `--out` (CSVs, `results.json`, SVG plots).
#[derive(Debug, clap::Args)]
pub struct AnalyseArgs {
    /// The trajectory: one GSD or extended-XYZ file, or SAMoS frames (one file per frame, in
    /// the order given).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Use every K-th frame, from the first.
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub every: usize,
    /// What to measure: gq (G(q)), cvv (C_vv(r)), autocorr (⟨v(t)·v(0)⟩), fs (F_s(q, t) and
    /// τ_α), msd, speed (the speed distribution).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "gq,cvv,autocorr,fs,msd,speed",
        value_parser = observable_names()
    )]
    pub observables: Vec<Observable>,
    /// Periodic box `LX,LY` (default: the file's; none means the open plane).
    #[arg(long = "box", value_name = "LX,LY", value_parser = super::inspect::parse_box)]
    pub domain: Option<[f64; 2]>,
    /// Time per simulation step of a GSD file that logs no time (HOOMD's `dt`): frame times are
    /// then `step × DT`.
    #[arg(long, value_name = "DT")]
    pub dt: Option<f64>,
    /// Time between consecutive frames of the file (overrides the file's times; without either,
    /// time is counted in frames).
    #[arg(long, value_name = "T")]
    pub frame_interval: Option<f64>,
    /// Largest lag of the time correlations (time; default a tenth of the frames' span).
    #[arg(long, value_name = "T")]
    pub max_lag: Option<f64>,
    /// Largest |q| of G(q) (1/length).
    #[arg(long, default_value_t = StructureSettings::default().q_max)]
    pub q_max: f64,
    /// Largest r of C_vv(r) (length).
    #[arg(long, default_value_t = CorrelationSettings::default().r_max)]
    pub r_max: f64,
    /// Bin width of C_vv(r) (length).
    #[arg(long, default_value_t = CorrelationSettings::default().bin_width)]
    pub bin_width: f64,
    /// Wave number of F_s(q, t) (1/length; default 2π/σ̄, σ̄ the frames' mean radius, else 1).
    #[arg(long, value_name = "Q")]
    pub fs_q: Option<f64>,
    /// Output folder (default `runs/analyse/STEM`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write no SVG plots.
    #[arg(long)]
    pub no_plots: bool,
    /// Also write `piv.csv`: every used frame seen through PIV, the cells' velocities averaged
    /// over square windows on a grid of about this spacing (length) tiling the box.
    #[arg(long, value_name = "S")]
    pub piv_spacing: Option<f64>,
    /// Overlap of neighbouring PIV windows (window side = spacing/(1 − overlap)).
    #[arg(long, default_value_t = crate::scene::DEFAULT_OVERLAP, value_name = "F")]
    pub piv_overlap: f64,
    /// The trajectory's length unit, named in `piv.csv`'s header (`x [L]`, `vx [L/T]`) so that
    /// `experiment` labels its results in it instead of assuming µm (default `L`, the
    /// simulation's own length unit).
    #[arg(long, default_value = "L", value_name = "UNIT")]
    pub length_unit: String,
    /// The trajectory's time unit, named in `piv.csv`'s header (default `T`, the simulation's
    /// own time unit).
    #[arg(long, default_value = "T", value_name = "UNIT")]
    pub time_unit: String,
}

/// `--observables`' value: a short name of [`Observable::short_name`], listed in `--help`.
fn observable_names() -> impl clap::builder::TypedValueParser<Value = Observable> {
    use clap::builder::TypedValueParser;
    let names = Observable::ALL.map(Observable::short_name);
    clap::builder::PossibleValuesParser::new(names)
        .map(|s| Observable::from_name(&s).expect("clap admits the listed names only"))
}

/// The scene's `[observables]` for the measures asked for, with the command line's settings;
/// blocks of frames for the standard errors: the scenes' default 10, or one frame each when
/// fewer than 10 `frames` are used.
fn observables(a: &AnalyseArgs, frames: usize) -> Observables {
    let has = |m: Observable| a.observables.contains(&m);
    let blocks = StructureSettings::default().blocks.min(frames);
    let lag = LagSettings {
        max_lag: a.max_lag,
        ..LagSettings::default()
    };
    Observables {
        velocity_structure: has(Observable::VelocityStructure).then(|| StructureSettings {
            q_max: a.q_max,
            blocks,
            ..StructureSettings::default()
        }),
        velocity_correlation: has(Observable::VelocityCorrelation).then_some(CorrelationSettings {
            r_max: a.r_max,
            bin_width: a.bin_width,
            blocks,
        }),
        velocity_autocorrelation: has(Observable::VelocityAutocorrelation).then(|| lag.clone()),
        self_intermediate_scattering: has(Observable::SelfIntermediateScattering).then(|| {
            LagSettings {
                q: a.fs_q,
                ..lag.clone()
            }
        }),
        mean_square_displacement: has(Observable::MeanSquareDisplacement).then(|| lag.clone()),
        speed_distribution: has(Observable::SpeedDistribution).then(HistogramSettings::default),
        trajectory: None,
    }
}

/// Runs `analyse`.
/// Runs `analyse`; a trajectory or option it refuses exits with 2.
pub fn run(a: &AnalyseArgs) -> ExitCode {
    match analyse(a) {
        Ok(()) => ExitCode::SUCCESS,
        Err(m) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
    }
}

fn analyse(a: &AnalyseArgs) -> Result<(), CliError> {
    let (mut frames, steps) = read_trajectory(&a.files)?;
    frame_times(a, &mut frames, steps.as_deref())?;
    let used = frames.len().div_ceil(a.every.max(1));
    if used < 2 {
        return Err(format!(
            "{}: {used} frame used (of {} with --every {}): the observables need at least 2",
            a.files[0].display(),
            frames.len(),
            a.every
        )
        .into());
    }
    let first = &a.files[0];
    let stem = first
        .file_stem()
        .map_or("trajectory".into(), |s| s.to_string_lossy().into_owned());
    let file = match a.files.len() {
        1 => first.display().to_string(),
        n => format!("{} (and {} more files)", first.display(), n - 1),
    };
    let analysis = Analysis {
        name: stem.clone(),
        file,
        observables: observables(a, used),
        every: a.every,
        domain: a.domain,
        frame_interval: a.frame_interval,
    };
    let out = a.out.clone().unwrap_or_else(|| {
        crate::cli::report::output_root()
            .join("analyse")
            .join(&stem)
    });
    let res = analyse_trajectory(&frames, &analysis, &out).map_err(with_flags)?;
    let unit = if res.time_unit == "frame" {
        " frames"
    } else {
        ""
    };
    println!(
        "{}: {} particles, {} frames {}{unit} apart{}",
        a.files[0].display(),
        res.particles,
        res.frames,
        res.frame_interval,
        res.domain
            .map_or(", open plane".into(), |[x, y]| format!(", box {x} × {y}"))
    );
    if let Some([m, se]) = res.mean_square_velocity {
        println!("  <|v|²> = {m:.5e} ± {se:.1e}");
    }
    if let Some(t) = res.tau_alpha {
        let at_least = if t.reached { "=" } else { "≥" };
        println!("  τ_α {at_least} {}{unit}", t.value);
    }
    if !a.no_plots {
        let time = if res.time_unit == "frame" {
            "frames"
        } else {
            "time"
        };
        let mut curves = res.curves.clone();
        for c in &mut curves {
            super::run::with_units(c, "length", time);
        }
        super::run::plot_all(&curves, &res.name, &out)?;
    }
    if let Some(spacing) = a.piv_spacing {
        piv_view(a, &frames, (spacing, res.frame_interval), &out)?;
    }
    println!("  outputs in {}", out.display());
    Ok(())
}

/// `e`, with the flag that sets what it names: `analyse` takes the scene keys and the analysis
/// crate's parameters as flags.
fn with_flags(e: crate::scene::SceneError) -> String {
    use crate::scene::SceneError;
    const FLAGS: [(&str, &str); 8] = [
        ("q_max", "--q-max"),
        ("r_max", "--r-max"),
        ("bin_width", "--bin-width"),
        ("max_lag", "--max-lag"),
        ("self_intermediate_scattering.q", "--fs-q"),
        ("frame_interval", "--frame-interval"),
        ("every", "--every"),
        (
            "velocity_structure",
            "--observables (gq needs a box: --box)",
        ),
    ];
    let name = match &e {
        SceneError::Value { key, .. } => key.clone(),
        SceneError::Analysis(swirl_analysis::Error::InvalidParameter { name, .. }) => {
            name.to_string()
        }
        _ => return e.to_string(),
    };
    match FLAGS
        .iter()
        .find(|(k, _)| name == *k || name.ends_with(&format!(".{k}")))
    {
        Some((_, flag)) if !e.to_string().contains(flag) => format!("{e} (set by {flag})"),
        _ => e.to_string(),
    }
}

/// The frames' times from a GSD's steps and `--dt`; a GSD without both must have even steps.
fn frame_times(
    a: &AnalyseArgs,
    frames: &mut [Frame],
    steps: Option<&[u64]>,
) -> Result<(), CliError> {
    if let (Some(dt), Some(steps)) = (a.dt, steps) {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("--dt {dt}: must be finite and > 0").into());
        }
        for (f, &s) in frames.iter_mut().zip(steps) {
            f.time.get_or_insert(s as f64 * dt);
        }
    } else if a.dt.is_some() {
        return Err("--dt applies to GSD files (their steps); give --frame-interval".into());
    } else if let Some(steps) = steps
        && frames.iter().all(|f| f.time.is_none())
    {
        uneven_steps(steps, a)?;
    }
    Ok(())
}

/// A GSD that logs no time and no `--dt`: its frames are counted as frames, which needs their
/// steps evenly spaced (of the frames used).
fn uneven_steps(steps: &[u64], a: &AnalyseArgs) -> Result<(), CliError> {
    if a.frame_interval.is_some() {
        return Ok(());
    }
    let used: Vec<u64> = steps.iter().step_by(a.every.max(1)).copied().collect();
    if let Some(w) = used
        .windows(2)
        .find(|w| w[1].wrapping_sub(w[0]) != used[1].wrapping_sub(used[0]))
    {
        return Err(format!(
            "{}: the frames log no time and their steps are unevenly spaced ({} after {}, where \
             the first two are {} and {}): give --dt (the time per step) to time them by their \
             steps",
            a.files[0].display(),
            w[1],
            w[0],
            used[0],
            used[1]
        )
        .into());
    }
    Ok(())
}

/// `piv.csv` of the used frames (`--piv-spacing`), in the box of `--box` or of the frames.
fn piv_view(
    a: &AnalyseArgs,
    frames: &[swirl_io::Frame],
    (spacing, interval): (f64, f64),
    out: &std::path::Path,
) -> Result<(), CliError> {
    let [lx, ly] = a
        .domain
        .or(frames[0].domain)
        .ok_or("--piv-spacing needs a periodic box: the frames state none, so give --box LX,LY")?;
    let domain = swirl_geometry::PeriodicBox::new(lx, ly)?;
    for (flag, unit) in [
        ("--length-unit", &a.length_unit),
        ("--time-unit", &a.time_unit),
    ] {
        if unit.trim().is_empty() || unit.contains(['[', ']', ',', '/']) {
            return Err(format!(
                "{flag} {unit:?}: a unit name for the CSV header must be non-empty and hold no                  '[', ']', ',' or '/' (e.g. µm, min)"
            )
            .into());
        }
    }
    let used: Vec<&swirl_io::Frame> = frames.iter().step_by(a.every).collect();
    let path = out.join("piv.csv");
    let file = a.files[0].display().to_string();
    let grid = crate::scene::PivGrid {
        domain,
        spacing,
        overlap: a.piv_overlap,
        units: Some((&a.length_unit, &a.time_unit)),
        displacement_interval: None,
        field_of_view: None,
    };
    let r = crate::scene::write_piv_view(&used, &file, &grid, &path)?;
    println!(
        "  PIV view: {} × {} grid, spacing {:.4} × {:.4}, windows {:.4} wide, {} frames {interval} \
         apart, {} empty windows masked: {}",
        r.shape[0],
        r.shape[1],
        r.spacing[0],
        r.spacing[1],
        r.window,
        r.frames,
        r.masked,
        path.display()
    );
    Ok(())
}
