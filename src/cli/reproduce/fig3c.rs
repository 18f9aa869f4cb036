//! `fig3c`: the SPV sheet at the paper's T_eff = 0.005, τ = 20. The paper's is an open sheet
//! with SAMoS's boundary ring; its text says p0 = 3.6, its scripts set Λ = −ΓP0 = −6.2 with
//! mean A0 = π, i.e. p0 = 6.2/√π ≈ 3.498: both run, and a periodic sheet at p0 = 3.6 beside them.
//!
//! An open sheet's `G(q)` is the sum over its cells (the ring excluded) at the wave vectors of
//! the square box that holds it, and the mode prediction is the same sum over the same cells
//! with the dense modes of the whole sheet, ring included, the drive on the cells only
//! (physics §4; `swirl_modes::DrivenCovariance`).

use super::fig3a::{MODEL_TOLERANCE, Q_CHECKED, run_scene_file, style_key, worst_shell};
use super::report::{Row, Section, Tolerance, Value};
use super::{Scale, Writer};
use crate::cli::CliError;
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::scene::{
    BoundaryKind, Dynamics, ModelFile, ModelKind, Observable, Prediction, Predictions, RunResults,
    SceneFile, StructureSettings,
};

/// The paper's glassy effective temperature and the persistence time of the panel.
const T_EFF: f64 = 0.005;
const TAU: f64 = 20.0;

/// The shape index of the paper's scripts: `P0 = 6.2` with mean `A0 = π`.
fn scripts_shape_index() -> f64 {
    6.2 / std::f64::consts::PI.sqrt()
}

/// One sheet of the figure.
#[derive(Clone, Copy)]
struct Sheet {
    shape_index: f64,
    open: bool,
}

impl Sheet {
    fn label(&self) -> String {
        let boundary = if self.open { "open sheet" } else { "periodic" };
        format!("{boundary}, p0 = {:.3}", self.shape_index)
    }
}

fn sheets() -> [Sheet; 3] {
    [
        Sheet {
            shape_index: 3.6,
            open: true,
        },
        Sheet {
            shape_index: scripts_shape_index(),
            open: true,
        },
        Sheet {
            shape_index: 3.6,
            open: false,
        },
    ]
}

/// The SPV scene of one sheet at `scale` (physics §2, §8: A0 = π·U[0.85, 1.15], K = Γ = 1;
/// the open sheet with the paper's ring, λ = 0.3, κ = 0.5; dt = 0.01; the modes from the
/// snapshot at the end of the transient, relaxed at v0 = 0).
fn scene(scale: Scale, sheet: Sheet) -> SceneFile {
    let (cells, transient, duration, every) = match scale {
        Scale::Quick => (300, 250.0, 2000.0, 2.0),
        Scale::Paper => (3183, 2500.0, 5e4, 50.0),
    };
    let p0 = sheet.shape_index;
    let mut model = ModelFile {
        kind: ModelKind::Spv,
        cells: Some(cells),
        shape_index: Some(p0),
        area_spread: Some(0.3),
        relax_tolerance: Some(1e-10),
        ..ModelFile::default()
    };
    if sheet.open {
        model.boundary = Some(BoundaryKind::Open);
        model.line_tension = Some(0.3);
        model.bending = Some(0.5);
    }
    let dynamics = Dynamics {
        effective_temperature: Some(T_EFF),
        transient,
        snapshot_interval: every,
        ..Dynamics::new(TAU, duration)
    };
    let tag = if sheet.open { "open" } else { "periodic" };
    let name = format!("spv-{tag}-N{cells}-p{p0:.4}-tau{TAU}-T{T_EFF}");
    let mut f = SceneFile::new(&name, 2020, model, dynamics);
    f.observables.velocity_structure = Some(StructureSettings {
        q_max: 2.0,
        ..StructureSettings::default()
    });
    // The open sheet has no D(q) moduli, so no continuum either.
    f.predictions = Predictions {
        modes: true,
        moduli: !sheet.open,
        continuum: !sheet.open,
        ..Predictions::default()
    };
    f
}

/// The scenes the figure runs.
pub(super) fn scenes(scale: Scale) -> Vec<SceneFile> {
    sheets().iter().map(|&s| scene(scale, s)).collect()
}

/// One sheet's normalised curves and ⟨v²⟩.
struct Panel {
    label: String,
    q: Vec<f64>,
    /// Simulated G/v0² and its SE per shell.
    measured: Vec<(f64, f64)>,
    /// The exact Euler–Maruyama mode sum over the same cells, /v0².
    modes: Vec<f64>,
    /// The continuum with the sheet's own D(q) moduli (periodic only), /v0².
    continuum: Option<Vec<f64>>,
    /// ⟨v²⟩/v0² simulated, and of the modes.
    msv: (Value, f64),
}

fn panel(res: &RunResults, label: String) -> Result<Panel, CliError> {
    let g = res.curve(Observable::VelocityStructure).ok_or("no G(q)")?;
    let v2 = res.speed * res.speed;
    let norm = |y: &[f64]| y.iter().map(|m| m / v2).collect::<Vec<f64>>();
    let modes = g
        .prediction(Prediction::Modes)
        .ok_or("no mode prediction")?;
    let predicted = res.modes_mean_square_velocity.ok_or("no mode <v²>")?;
    Ok(Panel {
        label,
        q: g.x.clone(),
        measured: g
            .y
            .iter()
            .zip(&g.se)
            .map(|(y, s)| (y / v2, s / v2))
            .collect(),
        modes: norm(modes),
        continuum: g.prediction(Prediction::Continuum).map(norm),
        msv: (
            Value::new(
                res.mean_square_velocity / v2,
                res.mean_square_velocity_se / v2,
            ),
            predicted / v2,
        ),
    })
}

/// The rows of one sheet: the worst shell with q ≤ 1.2 against the modes under the model
/// tolerance of fig3a, and ⟨v²⟩ against the mode sum under the same tolerance.
fn rows(p: &Panel) -> Vec<Row> {
    let tol = Tolerance::Relative(MODEL_TOLERANCE);
    let worst = worst_shell(&p.q, &p.measured, &p.modes);
    let (m, se) = p.measured[worst];
    let dev = |a: f64, b: f64| 100.0 * (a / b - 1.0);
    vec![
        Row::new(
            format!(
                "{}: simulated G/v0² at the worst shell with q ≤ {Q_CHECKED} (q = {:.3})",
                p.label, p.q[worst]
            ),
            (
                Value::new(p.modes[worst], 0.0),
                "the exact Euler–Maruyama mode sum, same cells",
            ),
            Some(Value::new(m, se)),
            tol,
            format!(
                "{:+.1} % beyond the model tolerance by more than 3 SE: the sheet is not harmonic at T_eff = {T_EFF}",
                dev(m, p.modes[worst])
            ),
        ),
        Row::new(
            format!("{}: <v²>/v0² over the cells", p.label),
            (Value::new(p.msv.1, 0.0), "the mode sum of the same chain"),
            Some(p.msv.0),
            tol,
            format!("{:+.1} % from the modes", dev(p.msv.0.value, p.msv.1)),
        ),
    ]
}

/// All sheets on one log–log panel: points with error bars (simulation), solid lines (modes),
/// dashed (continuum, periodic sheet's own moduli).
fn figure(panels: &[Panel]) -> Figure {
    let pts = |p: &Panel, y: &dyn Fn(usize) -> (f64, f64)| Point::along(&p.q, y);
    let mut series = Vec::new();
    for (c, p) in panels.iter().enumerate() {
        series.push(Series {
            label: p.label.clone(),
            colour: c,
            mark: Mark::Bars,
            points: pts(p, &|k| p.measured[k]),
        });
        series.push(Series {
            label: String::new(),
            colour: c,
            mark: Mark::Line,
            points: pts(p, &|k| (p.modes[k], 0.0)),
        });
        if let Some(cont) = &p.continuum {
            series.push(Series {
                label: String::new(),
                colour: c,
                mark: Mark::Dashed,
                points: pts(p, &|k| (cont[k], 0.0)),
            });
        }
    }
    series.extend(style_key(&[
        (Mark::Line, "modes (exact EM chain, same cells)"),
        (Mark::Dashed, "continuum, own B, μ (periodic)"),
    ]));
    Figure {
        title: format!("Fig. 3c: SPV, T_eff = {T_EFF}, τ = {TAU}: simulation (points) and modes"),
        x_label: "q (1/r̄, r̄ the mean cell radius)".into(),
        y_label: "G(q)/v0²".into(),
        series,
        legend: Legend::LowerLeft,
        linear_y: false,
        linear_x: false,
    }
}

/// The section.
pub(super) fn run(scale: Scale, w: &Writer) -> Result<Section, CliError> {
    let mut panels = Vec::new();
    let mut notes = Vec::new();
    let mut csv = String::from(
        "# sheet, q (1/mean cell radius), G_sim/v0^2, SE, G_modes/v0^2 (same cells), G_continuum/v0^2 (periodic only; own moduli)\nsheet,q,g_sim,se,g_modes,g_continuum\n",
    );
    for sheet in sheets() {
        let label = sheet.label();
        eprintln!("reproduce: fig3c {label}…");
        let res = run_scene_file(scene(scale, sheet), w)?;
        let g = res.curve(Observable::VelocityStructure).ok_or("no G(q)")?;
        let window = g.notes.iter().find(|n| n.starts_with("open sheet"));
        notes.push(format!(
            "{label}: {} particles, {} snapshots; {}{}",
            res.particles,
            res.snapshots,
            res.time_step.summary(),
            window.map_or(String::new(), |n| format!("; {n}"))
        ));
        let p = panel(&res, label)?;
        for k in 0..p.q.len() {
            let cont = p
                .continuum
                .as_ref()
                .map_or(String::new(), |c| c[k].to_string());
            csv.push_str(&format!(
                "{},{},{},{},{},{cont}\n",
                p.label, p.q[k], p.measured[k].0, p.measured[k].1, p.modes[k]
            ));
        }
        panels.push(p);
    }
    let rows = panels.iter().flat_map(rows).collect();
    let files = vec![
        w.text("fig3c.csv", &csv)?,
        w.figure(&figure(&panels), "fig3c")?,
    ];
    Ok(Section {
        figure: "fig3c",
        title: "G(q)/v0² of the SPV sheet, open (both p0) and periodic: simulation and modes",
        protocol: format!(
            "{}: {}",
            scale.describe(),
            super::fig3a::one_line(&scene(scale, sheets()[0]))?
        ),
        rows,
        files,
        notes,
    })
}
