//! `fig3a`: soft disks at the paper's glassy T_eff = 0.005 for τ = 0.2 … 2000: the simulated
//! G(q)/v0², the exact Euler–Maruyama mode prediction from the relaxed snapshot after the
//! transient, and the continuum drawn twice, with swirl's own B, μ and with the paper's.

use crate::cli::CliError;
use std::path::Path;

use swirl_continuum::{ActiveNoise, Cutoff, Elastic, velocity_structure};
use swirl_geometry::QLattice;

use super::report::{PAPER_BULK, PAPER_SHEAR, Row, Section, Tolerance, Value};
use super::{Scale, Writer};
use crate::cli::plot::{Figure, Legend, Mark, Point, Series};
use crate::scene::{
    Dynamics, ModelFile, Observable, Prediction, Predictions, RunResults, Scene, SceneFile,
    StructureSettings, run_scene,
};

/// The persistence times of the figure.
pub(super) const TAUS: [f64; 5] = [0.2, 2.0, 20.0, 200.0, 2000.0];
/// The paper's glassy effective temperature.
pub(super) const T_EFF: f64 = 0.005;
/// Decided in issue #19: at T_eff = 0.005 contacts open and close, so the harmonic prediction is
/// a model with a stated accuracy, not a statistical reference.
pub(super) const MODEL_TOLERANCE: f64 = 0.10;
/// The shells the model tolerance applies to.
pub(super) const Q_CHECKED: f64 = 1.2;

/// The soft-disk scene of one (τ, T_eff) at `scale` (physics §8: φ = 1, 30 % polydispersity,
/// dt = 0.01; the modes from the snapshot at the end of the transient, relaxed at v0 = 0).
pub(super) fn scene(scale: Scale, tau: f64, t_eff: f64) -> SceneFile {
    let (side, transient, duration, every) = match scale {
        Scale::Quick => (30.0, 250.0, (10.0 * tau).max(2000.0), 2.0),
        Scale::Paper => (100.0, 2500.0, 5e4, 50.0),
    };
    let model = ModelFile::soft_disks(side, 1e-12);
    let dynamics = Dynamics {
        effective_temperature: Some(t_eff),
        transient,
        snapshot_interval: every,
        ..Dynamics::new(tau, duration)
    };
    let name = format!("soft-disks-L{side}-tau{tau}-T{t_eff}");
    let mut f = SceneFile::new(&name, 31, model, dynamics);
    f.observables.velocity_structure = Some(StructureSettings {
        q_max: 3.0,
        ..StructureSettings::default()
    });
    f.predictions = Predictions {
        modes: true,
        moduli: true,
        continuum: true,
        ..Predictions::default()
    };
    f
}

/// The scenes the figure runs.
pub(super) fn scenes(scale: Scale) -> Vec<SceneFile> {
    TAUS.iter().map(|&tau| scene(scale, tau, T_EFF)).collect()
}

/// One scene's run in `runs/` of the output folder, refused if it cannot be stationary. A run
/// finished earlier with the same scene is read back: from its `results.json` when that holds
/// this very scene (nothing is recomputed, so committed runs give their figures again), else
/// from its checkpoint (no step is redone, only the predictions from the kept relaxed snapshot
/// and the analysis), so figures that share runs (3a, 3b, 3d) pay for each simulation once.
pub(super) fn run_scene_file(file: SceneFile, w: &Writer) -> Result<RunResults, CliError> {
    let scene = file.check("reproduce")?;
    if let Some(reason) = scene.stationarity().reason {
        return Err(format!("{}: {reason}", scene.name).into());
    }
    let out = w.runs.join(&scene.name);
    let res = match finished_run(&scene, &out.join("results.json")) {
        Ok(Some(res)) => res,
        Err(e) if w.read_only => return Err(e),
        _ if w.read_only => {
            return Err(format!(
                "{}: no finished run of this scene (its results.json, holding this very scene)",
                out.display()
            )
            .into());
        }
        _ => run_scene(&scene, &out, &mut |_, _| {})?,
    };
    match &res.stationarity.reason {
        Some(reason) => Err(format!("{}: {reason}", scene.name).into()),
        None => Ok(res),
    }
}

/// The results in `path` if they are a finished run of `scene` itself (`None` when the file is
/// missing or holds another scene; an error when it cannot be read).
pub(super) fn finished_run(scene: &Scene, path: &Path) -> Result<Option<RunResults>, CliError> {
    if !path.exists() {
        return Ok(None);
    }
    let res = RunResults::read(path)?;
    Ok((res.scene == *scene).then_some(res))
}

/// A scene file on one line for the report's protocol, as TOML: its top-level keys, then each
/// section as `[section]; key = value; …`, a nested table inline; numbers in their shortest
/// exact form (`1e-12`, not `0.000000000001`), keys left unset left out.
pub(super) fn one_line(file: &SceneFile) -> Result<String, CliError> {
    let value = serde_json::to_value(file)?;
    let serde_json::Value::Object(top) = value else {
        return Err("a scene file serialises to a table".into());
    };
    let mut parts = Vec::new();
    let mut sections = Vec::new();
    for (key, v) in &top {
        match v {
            serde_json::Value::Object(t) => sections.push((key, t)),
            serde_json::Value::Null => {}
            _ => parts.push(format!("{key} = {}", toml_value(v))),
        }
    }
    for (key, t) in sections {
        parts.push(format!("[{key}]"));
        parts.extend(
            t.iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| format!("{k} = {}", toml_value(v))),
        );
    }
    Ok(parts.join("; "))
}

/// A JSON value as a TOML value: numbers and strings as JSON writes them (both valid TOML),
/// tables inline.
fn toml_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Object(t) => {
            let inner: Vec<String> = t
                .iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| format!("{k} = {}", toml_value(v)))
                .collect();
            format!("{{ {} }}", inner.join(", "))
        }
        serde_json::Value::Array(a) => {
            let inner: Vec<String> = a.iter().map(toml_value).collect();
            format!("[{}]", inner.join(", "))
        }
        other => other.to_string(),
    }
}

/// The continuum G(q) per shell of `lattice` with moduli `(B, μ)` (paper cut-off), shell
/// averages over each shell's vectors as the scenes draw it.
fn continuum(
    res: &RunResults,
    lattice: &QLattice,
    (b, mu): (f64, f64),
) -> Result<Vec<f64>, CliError> {
    let noise = ActiveNoise::new(1.0, res.speed, res.scene.dynamics.persistence_time)?;
    let side = match &res.scene.model {
        crate::scene::Model::SoftDisks(m) => m.box_side,
        _ => return Err("fig3a runs soft disks".into()),
    };
    let a = (side * side / res.particles as f64).sqrt();
    let solid = Elastic::new(noise, b, mu, a, Cutoff::Paper)?;
    let per: Result<Vec<f64>, _> = lattice
        .vectors()
        .iter()
        .map(|q| velocity_structure(&solid, q.norm()))
        .collect();
    Ok(lattice.radial_average(&per?))
}

/// What one τ contributes: the normalised curves, and its rows.
pub(super) struct Panel {
    pub(super) tau: f64,
    /// Shell mean |q| (1/σ̄).
    pub(super) q: Vec<f64>,
    /// Simulated G/v0² and its SE per shell.
    pub(super) measured: Vec<(f64, f64)>,
    /// The exact Euler–Maruyama mode sum, /v0².
    pub(super) modes: Vec<f64>,
    /// The continuum with swirl's B, μ, /v0².
    pub(super) own: Vec<f64>,
    /// The continuum with the paper's B, μ, /v0².
    pub(super) paper: Vec<f64>,
}

pub(super) fn panel(res: &RunResults) -> Result<Panel, CliError> {
    let g = res.curve(Observable::VelocityStructure).ok_or("no G(q)")?;
    let v2 = res.speed * res.speed;
    let modes = g
        .prediction(Prediction::Modes)
        .ok_or("no mode prediction")?;
    let own = g
        .prediction(Prediction::Continuum)
        .ok_or("no continuum prediction")?;
    let side = match &res.scene.model {
        crate::scene::Model::SoftDisks(m) => m.box_side,
        _ => return Err("fig3a runs soft disks".into()),
    };
    let b = swirl_geometry::PeriodicBox::square(side)?;
    let lattice = QLattice::new(&b, 3.0)?;
    let paper = continuum(res, &lattice, (PAPER_BULK.value, PAPER_SHEAR.value))?;
    Ok(Panel {
        tau: res.scene.dynamics.persistence_time,
        q: g.x.clone(),
        measured: g
            .y
            .iter()
            .zip(&g.se)
            .map(|(y, s)| (y / v2, s / v2))
            .collect(),
        modes: modes.iter().map(|m| m / v2).collect(),
        own: own.iter().map(|m| m / v2).collect(),
        paper: paper.iter().map(|m| m / v2).collect(),
    })
}

impl Panel {
    /// The points `(q, y(k) ± SE(k))` of the shells, unlabelled.
    pub(super) fn points(&self, y: &dyn Fn(usize) -> (f64, f64)) -> Vec<Point> {
        Point::along(&self.q, y)
    }
}

/// The shell with `q ≤ Q_CHECKED` whose simulated `G` (with its SE) departs most significantly
/// from the modes: the largest `|G/G_modes − 1| − 3 SE/G_modes`.
pub(super) fn worst_shell(q: &[f64], measured: &[(f64, f64)], modes: &[f64]) -> usize {
    let excess = |k: usize| {
        let (m, se) = measured[k];
        (m / modes[k] - 1.0).abs() - 3.0 * se / modes[k]
    };
    (0..q.len())
        .filter(|&k| q[k] <= Q_CHECKED)
        .max_by(|&a, &b| excess(a).total_cmp(&excess(b)))
        .unwrap_or(0)
}

/// The rows of one τ: the worst shell with q ≤ 1.2 of simulation against modes, and both
/// continua against the modes at the lowest shell, all under the model tolerance.
fn rows(p: &Panel) -> Vec<Row> {
    let tol = Tolerance::Relative(MODEL_TOLERANCE);
    let worst = worst_shell(&p.q, &p.measured, &p.modes);
    let modes = |k: usize| {
        (
            Value::new(p.modes[k], 0.0),
            "the exact Euler–Maruyama mode sum",
        )
    };
    let (m, se) = p.measured[worst];
    let dev = 100.0 * (m / p.modes[worst] - 1.0);
    vec![
        Row::new(
            format!(
                "τ = {}: simulated G/v0² at the worst shell with q ≤ {Q_CHECKED} (q = {:.3})",
                p.tau, p.q[worst]
            ),
            modes(worst),
            Some(Value::new(m, se)),
            tol,
            format!(
                "{dev:+.1} %, beyond the tolerance by more than 3 SE: contacts open and close at T_eff = {T_EFF} (anharmonic)"
            ),
        ),
        Row::new(
            format!(
                "τ = {}: continuum (swirl's B, μ) at the lowest shell q = {:.3}",
                p.tau, p.q[0]
            ),
            modes(0),
            Some(Value::new(p.own[0], 0.0)),
            tol,
            format!(
                "{:+.1} % from the modes: the continuum takes the D(q) moduli, which are the affine ones (si-moduli), while the modes relax",
                100.0 * (p.own[0] / p.modes[0] - 1.0)
            ),
        ),
        Row::new(
            format!(
                "τ = {}: continuum (the paper's B = {}, μ = {}) at the lowest shell",
                p.tau, PAPER_BULK.value, PAPER_SHEAR.value
            ),
            modes(0),
            Some(Value::new(p.paper[0], 0.0)),
            tol,
            format!(
                "{:+.1} % from the modes: the paper's moduli are not this packing's (si-moduli)",
                100.0 * (p.paper[0] / p.modes[0] - 1.0)
            ),
        ),
    ]
}

/// Legend entries (no points) saying what each line style means, in black.
pub(super) fn style_key(styles: &[(Mark, &str)]) -> Vec<Series> {
    styles
        .iter()
        .map(|&(mark, label)| Series {
            label: label.into(),
            colour: 6,
            mark,
            points: Vec::new(),
        })
        .collect()
}

/// All τ on one log–log panel: points with error bars (simulation), solid lines (modes), dashed
/// (continuum, swirl's moduli), dotted (continuum, the paper's).
fn figure(panels: &[Panel]) -> Figure {
    let pts = |p: &Panel, y: &dyn Fn(usize) -> (f64, f64)| p.points(y);
    let mut series = Vec::new();
    for (c, p) in panels.iter().enumerate() {
        series.push(Series {
            label: format!("τ = {}", p.tau),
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
        series.push(Series {
            label: String::new(),
            colour: c,
            mark: Mark::Dashed,
            points: pts(p, &|k| (p.own[k], 0.0)),
        });
        series.push(Series {
            label: String::new(),
            colour: c,
            mark: Mark::Dotted,
            points: pts(p, &|k| (p.paper[k], 0.0)),
        });
    }
    series.extend(style_key(&[
        (Mark::Line, "modes (exact EM chain)"),
        (Mark::Dashed, "continuum, swirl's B, μ"),
        (Mark::Dotted, "continuum, the paper's B, μ"),
    ]));
    Figure {
        title: format!("Fig. 3a: soft disks, T_eff = {T_EFF}: simulation (points) and predictions"),
        x_label: "q (1/σ̄)".into(),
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
        "# tau, q (1/sigma), G_sim/v0^2, SE, G_modes/v0^2, G_continuum(swirl B, mu)/v0^2, G_continuum(paper B, mu)/v0^2\ntau,q,g_sim,se,g_modes,g_continuum_swirl,g_continuum_paper\n",
    );
    for tau in TAUS {
        eprintln!("reproduce: fig3a τ = {tau}…");
        let res = run_scene_file(scene(scale, tau, T_EFF), w)?;
        if let Some(m) = res.moduli {
            notes.push(format!(
                "τ = {tau}: N = {}, {} snapshots; swirl's B = {:.4} ± {:.4}, μ = {:.4} ± {:.4}; {}",
                res.particles,
                res.snapshots,
                m.bulk,
                m.bulk_se,
                m.shear,
                m.shear_se,
                res.time_step.summary()
            ));
        }
        let p = panel(&res)?;
        for k in 0..p.q.len() {
            csv.push_str(&format!(
                "{tau},{},{},{},{},{},{}\n",
                p.q[k], p.measured[k].0, p.measured[k].1, p.modes[k], p.own[k], p.paper[k]
            ));
        }
        panels.push(p);
    }
    let rows = panels.iter().flat_map(rows).collect();
    let files = vec![
        w.text("fig3a.csv", &csv)?,
        w.figure(&figure(&panels), "fig3a")?,
    ];
    Ok(Section {
        figure: "fig3a",
        title: "G(q)/v0² of glassy soft disks: simulation, modes, continuum",
        protocol: format!(
            "{}: {}",
            scale.describe(),
            one_line(&scene(scale, 20.0, T_EFF))?
        ),
        rows,
        files,
        notes,
    })
}
