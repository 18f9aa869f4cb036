//! `swirl inspect CONFIG --predict gq [--tau τ --teff T]`: the mode-predicted `G(q)` and `⟨|v|²⟩`
//! of one configuration at a minimum, by the sparse path (no eigendecomposition, physics §3–§5),
//! beside the continuum's `G(q)` with the configuration's own moduli from `D(q)` (physics §5).

use crate::cli::CliError;
use std::path::Path;

use crate::continuum::{ActiveNoise, Cutoff, Elastic, mean_square_velocity, velocity_structure};
use crate::geometry::{PeriodicBox, QLattice, Vec2};
use crate::models::{Drive, Potential};
use crate::modes::{Chain, ModePredictor, Solver, check_minimum, moduli};
use crate::scene::Curve;
use serde::Serialize;

/// What `--predict gq` predicts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Predict {
    /// `G(q) = ⟨|v(q)|²⟩` and `⟨|v|²⟩` from the normal modes, with the continuum beside.
    Gq,
}

/// The drive and wave vectors of a prediction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PredictArgs {
    pub(crate) tau: f64,
    pub(crate) teff: f64,
    pub(crate) q_max: f64,
}

/// The prediction in `inspect`'s report.
#[derive(Serialize)]
pub(crate) struct Predicted {
    persistence_time: f64,
    effective_temperature: f64,
    speed: f64,
    /// Shell mean `|q|` (1/length).
    q: Vec<f64>,
    /// Mode `G(q)` (length²/time²).
    modes: Vec<f64>,
    /// Continuum `G(q)` with the paper's cut-off `2π/a`, when the moduli could be fitted.
    continuum: Option<Vec<f64>>,
    /// Mode-sum `⟨|v|²⟩` (length²/time²), exact.
    mean_square_velocity: f64,
    /// Continuum `⟨|v|²⟩` with the cut-offs `2π/a` and `2√π/a`.
    continuum_mean_square_velocity: Option<[f64; 2]>,
    /// `B`, `μ` from `D(q)` up to the scenes' `q_fit`.
    moduli: Option<[f64; 2]>,
}

/// The continuum's shell-averaged `G(q)` and its `⟨|v|²⟩` with the cut-offs `2π/a`, `2√π/a`.
type Continuum = (Vec<f64>, [f64; 2]);

/// The moduli's fit range, the scenes' default (the paper's 1.5).
fn q_fit() -> f64 {
    crate::scene::Predictions::default().q_fit
}

/// Predicts `G(q)` at `positions` (which must be a minimum: max |F| below `1e-6` of the force
/// scale, else an error that says to add `--minimise`), writing `STEM_gq.csv` and `.svg` beside
/// the report `json`.
pub(crate) fn predict_gq(
    potential: &mut dyn Potential,
    positions: &[Vec2],
    domain: Option<PeriodicBox>,
    a: PredictArgs,
    json: &Path,
) -> Result<Predicted, CliError> {
    let b = domain.ok_or(
        "--predict gq needs a periodic box (the file's Lattice, or --box LX,LY): the modes' G(q) \
         lives on the box's q-lattice",
    )?;
    check_minimum(potential, positions, 1e-6).map_err(|e| {
        format!("{e}: --predict gq needs a mechanical minimum, add --minimise to relax first")
    })?;
    let drive = Drive::from_effective_temperature(1.0, a.teff, a.tau)?;
    let h = potential.hessian(positions)?;
    let (bytes, what) =
        crate::scene::lattice_bytes(positions.len() as f64, b.lx() * b.ly(), a.q_max);
    crate::scene::memory::check(bytes)
        .map_err(|e| format!("--q-max {} ({what}): G(q) {e}", a.q_max))?;
    let lat = QLattice::new(&b, a.q_max)?;
    // The sparse path: no eigendecomposition, 0.67 s at N = 3183 against 94 s dense.
    let p = ModePredictor::new(drive, Chain::Continuous, Solver::Sparse)?;
    let per = p.structure(&h, &lat, &b, positions)?;
    let modes = lat.radial_average(&per);
    let msv = p.mean_square_velocity(&h)?;
    let q: Vec<f64> = lat.shells().iter().map(|s| s.q).collect();
    let fitted = moduli(&h, &b, positions, q_fit());
    let (continuum, continuum_msv, fitted) = match fitted {
        Ok(m) => {
            let a = (b.lx() * b.ly() / positions.len() as f64).sqrt();
            let (c, msv) = continuum_gq(&lat, drive, [m.bulk, m.shear], a)?;
            (Some(c), Some(msv), Some([m.bulk, m.shear]))
        }
        Err(e) => {
            println!("  moduli (and so the continuum): {e}");
            (None, None, None)
        }
    };
    let out = Predicted {
        persistence_time: a.tau,
        effective_temperature: a.teff,
        speed: drive.speed(),
        q,
        modes,
        continuum,
        mean_square_velocity: msv,
        continuum_mean_square_velocity: continuum_msv,
        moduli: fitted,
    };
    write(&out, json)?;
    println!(
        "  modes (sparse, continuous time, τ = {}, T_eff = {}): <|v|²>/v0² = {:.5}{}",
        a.tau,
        a.teff,
        msv / (drive.speed() * drive.speed()),
        continuum_msv.map_or(String::new(), |[p, _]| format!(
            " (continuum: {:.5})",
            p / (drive.speed() * drive.speed())
        ))
    );
    Ok(out)
}

/// The continuum `G(q)` averaged over each shell's vectors and `⟨|v|²⟩` with both cut-offs, for
/// moduli `[B, μ]` and the cell size `a = √(A/N)` (length).
fn continuum_gq(
    lat: &QLattice,
    drive: Drive,
    moduli: [f64; 2],
    a: f64,
) -> Result<Continuum, CliError> {
    let [bulk, shear] = moduli;
    let noise = ActiveNoise::try_from(drive)?;
    let e = |cut| Elastic::new(noise, bulk.max(0.0), shear, a, cut).map_err(|e| e.to_string());
    let (paper, count) = (e(Cutoff::Paper)?, e(Cutoff::ModeCount)?);
    let per: Result<Vec<f64>, _> = lat
        .vectors()
        .iter()
        .map(|q| velocity_structure(&paper, q.norm()))
        .collect();
    let msv = [mean_square_velocity(&paper), mean_square_velocity(&count)];
    Ok((lat.radial_average(&per?), msv))
}

/// `STEM_gq.csv` (raw values) and `STEM_gq.svg` (over `v0²`, log–log as the paper draws it).
fn write(p: &Predicted, json: &Path) -> Result<(), CliError> {
    let stem = json
        .file_stem()
        .map_or("config".into(), |s| s.to_string_lossy());
    let dir = json.parent().unwrap_or(Path::new("."));
    let v2 = p.speed * p.speed;
    let mut c = Curve {
        name: format!("{stem}_gq").into(),
        x_label: "q".into(),
        y_label: "G(q)".into(),
        x: p.q.clone(),
        y: p.modes.clone(),
        se: vec![0.0; p.q.len()],
        notes: vec![
            "G(q): the normal modes' prediction (sparse path, continuous time; length²/time²), \
             averaged over each shell's lattice vectors; q: the shell's mean |q| (1/length)"
                .into(),
            format!(
                "v0 = {:e}, tau = {:e}, T_eff = {:e}; standard_error: none (exact)",
                p.speed, p.persistence_time, p.effective_temperature
            ),
        ],
        log_axes: [true, true],
        ..Curve::default()
    };
    if let Some(g) = &p.continuum {
        c.predictions.push(crate::scene::PredictedCurve::of(
            crate::scene::Prediction::Continuum,
            "",
            g.clone(),
        ));
    }
    crate::scene::write_curves(std::slice::from_ref(&c), dir)?;
    use super::plot::{Figure, Mark, Point, Series};
    let over_v2 = |g: &[f64]| Point::along(&p.q, &|k| (g[k] / v2, 0.0));
    let mut series = vec![Series {
        label: "normal modes (sparse path, continuous time)".into(),
        colour: 0,
        mark: Mark::Circles,
        points: over_v2(&p.modes),
    }];
    if let (Some(g), Some([b, mu])) = (&p.continuum, p.moduli) {
        series.push(Series {
            label: format!("continuum (q_m = 2π/a; B = {b:.3}, μ = {mu:.3} from D(q))"),
            colour: 1,
            mark: Mark::Line,
            points: over_v2(g),
        });
    }
    let fig = Figure {
        title: format!(
            "{stem}: mode-predicted G(q), τ = {}, T_eff = {}",
            p.persistence_time, p.effective_temperature
        ),
        x_label: "q (1/length)".into(),
        y_label: "G(q)/v0²".into(),
        series,
        ..Figure::default()
    };
    super::plot::figure(&fig, &dir.join(format!("{stem}_gq.svg")))
}
