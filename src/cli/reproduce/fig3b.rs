//! `fig3b`: τ = 20, T_eff scanned from the linear regime to 0.02 — G(q)/v0² by simulation, modes
//! and continuum, and `G_sim/G_modes − 1` against T_eff per shell with standard errors: where the
//! harmonic theory ends.

use super::fig3a::{Panel, T_EFF as PAPER_T_EFF, panel, run_scene_file, scene};
use super::report::{Row, Section, Tolerance, Value};
use super::{Scale, Writer};
use crate::cli::CliError;
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::scene::SceneFile;

/// The persistence time of the scan.
const TAU: f64 = 20.0;
/// The effective temperatures: the linear regime (≤ 5·10⁻⁶) to past the paper's 0.005.
pub(super) const T_EFFS: [f64; 7] = [5e-6, 5e-5, 5e-4, 2e-3, 5e-3, 1e-2, 2e-2];
/// The shells drawn in the deviation panel.
const SHELLS: usize = 4;

/// `G_sim/G_modes − 1` and its standard error at shell `k`.
fn deviation(p: &Panel, k: usize) -> (f64, f64) {
    let (m, se) = p.measured[k];
    (m / p.modes[k] - 1.0, se / p.modes[k])
}

fn g_figure(panels: &[(f64, Panel)]) -> Figure {
    let mut series = Vec::new();
    for (c, (t, p)) in panels.iter().enumerate() {
        let pts = |y: &dyn Fn(usize) -> (f64, f64)| p.points(y);
        series.push(Series {
            label: format!("T_eff = {t:e}"),
            colour: c,
            mark: Mark::Bars,
            points: pts(&|k| p.measured[k]),
        });
        series.push(Series {
            label: String::new(),
            colour: c,
            mark: Mark::Line,
            points: pts(&|k| (p.modes[k], 0.0)),
        });
        series.push(Series {
            label: String::new(),
            colour: c,
            mark: Mark::Dashed,
            points: pts(&|k| (p.own[k], 0.0)),
        });
    }
    series.extend(super::fig3a::style_key(&[
        (Mark::Line, "modes (exact EM chain)"),
        (Mark::Dashed, "continuum, swirl's B, μ"),
    ]));
    Figure {
        title: format!("Fig. 3b: soft disks, τ = {TAU}: simulation (points) and predictions"),
        x_label: "q (1/σ̄)".into(),
        y_label: "G(q)/v0²".into(),
        series,
        legend: Legend::LowerLeft,
        linear_y: false,
        linear_x: false,
    }
}

fn deviation_figure(panels: &[(f64, Panel)]) -> Figure {
    let series = (0..SHELLS)
        .map(|k| Series {
            label: format!("shell q = {:.3}", panels[0].1.q[k]),
            colour: k,
            mark: Mark::Bars,
            points: panels
                .iter()
                .map(|(t, p)| {
                    let (d, se) = deviation(p, k);
                    Point::new(*t, d, se)
                })
                .collect(),
        })
        .collect();
    Figure {
        title: format!(
            "Fig. 3b: where the harmonic theory ends (τ = {TAU}): G_sim/G_modes − 1 ± SE"
        ),
        x_label: "T_eff".into(),
        y_label: "G_sim/G_modes − 1".into(),
        series,
        legend: Legend::UpperLeft,
        linear_y: true,
        linear_x: false,
    }
}

/// The rows: in the linear regime the simulation equals the modes within 3 SE at every shell;
/// at the paper's T_eff within the model tolerance; and, per shell, the first T_eff at which
/// the simulation leaves the 3-SE band.
fn rows(panels: &[(f64, Panel)]) -> (Vec<Row>, Vec<String>) {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for (t, p) in panels {
        let checked = |k: usize| p.q[k] <= 1.2;
        let worst = |score: &dyn Fn(usize) -> f64| {
            (0..p.q.len())
                .filter(|&k| checked(k))
                .max_by(|&a, &b| score(a).total_cmp(&score(b)))
                .unwrap_or(0)
        };
        let modes = |k: usize| {
            (
                Value::new(p.modes[k], 0.0),
                "the exact Euler–Maruyama mode sum",
            )
        };
        if *t <= 5e-6 {
            let k = worst(&|k| (deviation(p, k).0 / deviation(p, k).1).abs());
            let (m, se) = p.measured[k];
            rows.push(Row::new(
                format!(
                    "T_eff = {t:e}: simulation = modes at the worst shell with q ≤ 1.2 (q = {:.3})",
                    p.q[k]
                ),
                modes(k),
                Some(Value::new(m, se)),
                Tolerance::Sigmas(3.0),
                "a statistical discrepancy in the linear regime",
            ));
        }
        if *t == PAPER_T_EFF {
            let k = worst(&|k| deviation(p, k).0.abs() - 3.0 * deviation(p, k).1);
            let (m, se) = p.measured[k];
            let dev = 100.0 * deviation(p, k).0;
            rows.push(Row::new(format!("T_eff = {t:e}: simulation within 10 % of the modes at every shell with q ≤ 1.2 (worst q = {:.3})", p.q[k]), modes(k), Some(Value::new(m, se)), Tolerance::Relative(0.10), format!("{dev:+.1} %: anharmonic")));
        }
    }
    for k in 0..SHELLS {
        let leaves = panels.iter().find(|(_, p)| {
            let (d, se) = deviation(p, k);
            d.abs() > 3.0 * se
        });
        notes.push(match leaves {
            Some((t, p)) => format!("shell q = {:.3}: the simulation leaves the modes' 3-SE band at T_eff = {t:e} ({:+.2} %)", p.q[k], 100.0 * deviation(p, k).0),
            None => format!("shell q = {:.3}: within 3 SE of the modes at every T_eff scanned", panels[0].1.q[k]),
        });
    }
    (rows, notes)
}

/// The scenes the figure runs.
pub(super) fn scenes(scale: Scale) -> Vec<SceneFile> {
    T_EFFS
        .iter()
        .map(|&t| super::fig3a::scene(scale, TAU, t))
        .collect()
}

pub(super) fn run(scale: Scale, w: &Writer) -> Result<Section, CliError> {
    let mut panels = Vec::new();
    let mut csv = String::from(
        "# T_eff, q (1/sigma), G_sim/v0^2, SE, G_modes/v0^2, G_continuum(swirl B, mu)/v0^2 at tau = 20\nt_eff,q,g_sim,se,g_modes,g_continuum\n",
    );
    for t in T_EFFS {
        eprintln!("reproduce: fig3b T_eff = {t:e}…");
        let p = panel(&run_scene_file(scene(scale, TAU, t), w)?)?;
        for k in 0..p.q.len() {
            csv.push_str(&format!(
                "{t},{},{},{},{},{}\n",
                p.q[k], p.measured[k].0, p.measured[k].1, p.modes[k], p.own[k]
            ));
        }
        panels.push((t, p));
    }
    let (rows, notes) = rows(&panels);
    let files = vec![
        w.text("fig3b.csv", &csv)?,
        w.figure(&g_figure(&panels), "fig3b")?,
        w.figure(&deviation_figure(&panels), "fig3b_deviation")?,
    ];
    Ok(Section {
        figure: "fig3b",
        title: "where the harmonic theory ends",
        protocol: format!(
            "{}: the soft-disk scene of fig3a at τ = {TAU}, T_eff ∈ {T_EFFS:?}",
            scale.describe()
        ),
        rows,
        files,
        notes,
    })
}
