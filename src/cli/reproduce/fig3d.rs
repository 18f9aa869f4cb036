//! `fig3d`: ⟨v²⟩/v0² against ξ_T/a for every run of fig3a and fig3b, with the mode sums and the
//! continuum curve for both cut-offs (q_m = 2π/a and 2√π/a), drawn with the moduli of the
//! τ = 20, T_eff = 0.005 packing, and the continuum at each run's own moduli and τ beside its
//! point (crosses).

use crate::cli::CliError;
use swirl_continuum::{ActiveNoise, Cutoff, Elastic, mean_square_velocity};

use super::fig3a::{T_EFF, TAUS, run_scene_file, scene};
use super::fig3b::T_EFFS;
use super::report::{Row, Section, Tolerance, Value};
use super::{Scale, Writer};
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::scene::{RunResults, SceneFile};

/// One run's point.
struct Run {
    label: String,
    xi_over_a: f64,
    measured: Value,
    modes: f64,
    /// The continuum at this run's own moduli and τ, both cut-offs.
    continuum: [f64; 2],
}

/// `a = √(A/N)`, the cell size (length).
fn cell_size(res: &RunResults) -> Result<f64, CliError> {
    match &res.scene.model {
        crate::scene::Model::SoftDisks(m) => Ok(m.box_side / (res.particles as f64).sqrt()),
        _ => Err("fig3d draws the soft-disk runs".into()),
    }
}

fn point(res: &RunResults, label: String) -> Result<Run, CliError> {
    let m = res.moduli.ok_or("the run has no moduli")?;
    let tau = res.scene.dynamics.persistence_time;
    let v2 = res.speed * res.speed;
    let a = cell_size(res)?;
    let c = res
        .continuum_mean_square_velocity
        .ok_or("the run has no continuum ⟨v²⟩")?;
    Ok(Run {
        label,
        xi_over_a: (m.shear * tau).sqrt() / a,
        measured: Value::new(
            res.mean_square_velocity / v2,
            res.mean_square_velocity_se / v2,
        ),
        modes: res
            .modes_mean_square_velocity
            .ok_or("the run has no mode ⟨v²⟩")?
            / v2,
        continuum: [c.paper_cutoff / v2, c.mode_count_cutoff / v2],
    })
}

/// The continuum ⟨v²⟩/v0² against ξ_T/a at fixed B, μ, a, τ swept, for one cut-off.
fn curve(res: &RunResults, cutoff: Cutoff) -> Result<Vec<(f64, f64)>, CliError> {
    let m = res.moduli.ok_or("the run has no moduli")?;
    let a = cell_size(res)?;
    (0..=60)
        .map(|k| {
            let tau = 10f64.powf(-2.0 + 7.0 * k as f64 / 60.0);
            let noise = ActiveNoise::new(1.0, 1.0, tau)?;
            let solid = Elastic::new(noise, m.bulk.max(0.0), m.shear, a, cutoff)?;
            Ok(((m.shear * tau).sqrt() / a, mean_square_velocity(&solid)))
        })
        .collect()
}

fn figure(runs: &[Run], lines: [Vec<(f64, f64)>; 2]) -> Figure {
    let p = Point::new;
    let mut series = vec![
        Series {
            label: "simulation".into(),
            colour: 0,
            mark: Mark::Bars,
            points: runs
                .iter()
                .map(|r| p(r.xi_over_a, r.measured.value, r.measured.standard_error))
                .collect(),
        },
        Series {
            label: "mode sums (exact EM chain)".into(),
            colour: 1,
            mark: Mark::Bars,
            points: runs.iter().map(|r| p(r.xi_over_a, r.modes, 0.0)).collect(),
        },
        Series {
            label: "continuum at each run's own moduli, q_m = 2π/a".into(),
            colour: 2,
            mark: Mark::Crosses,
            points: runs
                .iter()
                .map(|r| p(r.xi_over_a, r.continuum[0], 0.0))
                .collect(),
        },
    ];
    for (k, (label, mark)) in [
        ("continuum, q_m = 2π/a", Mark::Line),
        ("continuum, q_m = 2√π/a", Mark::Dashed),
    ]
    .into_iter()
    .enumerate()
    {
        series.push(Series {
            label: label.into(),
            colour: 2 + k,
            mark,
            points: lines[k].iter().map(|&(x, y)| p(x, y, 0.0)).collect(),
        });
    }
    Figure {
        title: "Fig. 3d: soft disks — ⟨v²⟩/v0² against ξ_T/a (lines: continuum at the τ = 20, T_eff = 0.005 moduli)".into(),
        x_label: "ξ_T/a = √(μτ/ζ)/a".into(),
        y_label: "⟨v²⟩/v0²".into(),
        series,
        legend: Legend::LowerLeft,
        linear_y: false,
        linear_x: false,
    }
}

/// The scenes the figure runs: fig3a's and fig3b's.
pub(super) fn scenes(scale: Scale) -> Vec<SceneFile> {
    let mut all = super::fig3a::scenes(scale);
    all.extend(super::fig3b::scenes(scale));
    all
}

pub(super) fn run(scale: Scale, w: &Writer) -> Result<Section, CliError> {
    let mut runs = Vec::new();
    let mut reference = None;
    for tau in TAUS {
        let res = run_scene_file(scene(scale, tau, T_EFF), w)?;
        runs.push(point(&res, format!("τ = {tau}, T_eff = {T_EFF}"))?);
        if tau == 20.0 {
            reference = Some(res);
        }
    }
    for t in T_EFFS.into_iter().filter(|&t| t != T_EFF) {
        let res = run_scene_file(scene(scale, 20.0, t), w)?;
        runs.push(point(&res, format!("τ = 20, T_eff = {t:e}"))?);
    }
    let reference = reference.ok_or("no τ = 20 run")?;
    let lines = [
        curve(&reference, Cutoff::Paper)?,
        curve(&reference, Cutoff::ModeCount)?,
    ];
    let mut rows = Vec::new();
    let mut csv = String::from(
        "# run, xi_T/a, <v^2>/v0^2 simulated, SE, mode sum, continuum (q_m = 2 pi/a), continuum (q_m = 2 sqrt(pi)/a)\nrun,xi_over_a,v2_sim,se,v2_modes,v2_continuum_paper,v2_continuum_mode_count\n",
    );
    for r in &runs {
        csv.push_str(&format!(
            "\"{}\",{},{},{},{},{},{}\n",
            r.label,
            r.xi_over_a,
            r.measured.value,
            r.measured.standard_error,
            r.modes,
            r.continuum[0],
            r.continuum[1]
        ));
        let modes = (
            Value::new(r.modes, 0.0),
            "the exact Euler–Maruyama mode sum",
        );
        let dev = 100.0 * (r.measured.value / r.modes - 1.0);
        rows.push(Row::new(
            format!("{}: simulated ⟨v²⟩/v0²", r.label),
            modes,
            Some(r.measured),
            Tolerance::Relative(0.10),
            format!("{dev:+.1} % from the modes"),
        ));
        for (k, cut) in ["2π/a", "2√π/a"].iter().enumerate() {
            let dev = 100.0 * (r.continuum[k] / r.modes - 1.0);
            rows.push(Row::new(format!("{}: continuum ⟨v²⟩/v0², q_m = {cut}", r.label), modes, Some(Value::new(r.continuum[k], 0.0)), Tolerance::Relative(0.10), format!("{dev:+.1} % from the modes: the continuum's cut-off sets the short-wavelength part")));
        }
    }
    let mut fig = figure(&runs, lines);
    let mut notes = Vec::new();
    if let Some(sweep) = fig2_points(w) {
        notes.push(format!(
            "{} runs of the fig2 sweep (every τ and T_eff, fig2_soft_v2.csv) drawn beside",
            sweep.len()
        ));
        fig.series.push(Series {
            label: "fig2 sweep runs (all τ, T_eff)".into(),
            colour: 4,
            mark: Mark::Bars,
            points: sweep,
        });
    }
    let files = vec![w.text("fig3d.csv", &csv)?, w.figure(&fig, "fig3d")?];
    Ok(Section {
        figure: "fig3d",
        title: "⟨v²⟩/v0² against ξ_T/a",
        protocol: format!(
            "{}: the runs of fig3a and fig3b (read back, not rerun)",
            scale.describe()
        ),
        rows,
        files,
        notes,
    })
}

/// ⟨v²⟩/v0² against ξ_T/a of every active run of the fig2 sweep, when fig2 has written its table
/// (`fig2_soft_v2.csv`) into the same folder.
fn fig2_points(w: &Writer) -> Option<Vec<Point>> {
    let text = std::fs::read_to_string(w.dir.join("fig2_soft_v2.csv")).ok()?;
    let points: Vec<Point> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("index"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let (x, y) = (f.get(4)?.parse().ok()?, f.get(5)?.parse().ok()?);
            Some(Point::new(x, y, 0.0))
        })
        .collect();
    (!points.is_empty()).then_some(points)
}
