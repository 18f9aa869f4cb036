//! `swirl inspect CONFIG --model soft|spv [options]` (also `cargo xtask inspect`): energy, forces, tile areas and
//! perimeters of one configuration from swirl or another code, optionally minimised, with the
//! Hessian spectrum and the moduli.

use crate::cli::CliError;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::dynamics::{Minimiser, minimise};
use crate::geometry::{Domain, OpenPlane, PeriodicBox, Vec2};
use crate::models::{PaperBoundary, Potential, SoftDisks, Spv, SpvCells};
use crate::modes::{DenseModes, moduli};
use swirl_io::config::{Configuration, read_configuration};
// The defaults of the scene schema, so that a file inspected and a scene run agree.
use crate::scene::{SoftDiskModel, SpvModel};
use serde::Serialize;

#[derive(Serialize)]
struct Report {
    file: String,
    format: swirl_io::config::Format,
    model: String,
    particles: usize,
    domain: Option<[f64; 2]>,
    energy: f64,
    max_force: f64,
    forces: Vec<[f64; 2]>,
    areas_perimeters: Option<Vec<[f64; 2]>>,
    minimised: Option<Minimised>,
    modes: Option<Modes>,
    prediction: Option<super::inspect_predict::Predicted>,
}

#[derive(Serialize)]
struct Minimised {
    energy: f64,
    max_force: f64,
    iterations: u64,
    positions: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct Modes {
    eigenvalues: Vec<f64>,
    zero_modes: usize,
    bulk: Option<[f64; 2]>,
    shear: Option<[f64; 2]>,
}

/// Which potential `inspect` evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InspectModel {
    /// Soft harmonic disks.
    Soft,
    /// The self-propelled Voronoi model.
    Spv,
}

/// `swirl inspect CONFIG --model soft|spv …`: energy, forces, tile areas and perimeters of one
/// configuration from swirl or another code (extended XYZ, SAMoS text, or a plain `x y [size]`
/// table), optionally minimised, with the Hessian spectrum and `B`, `μ`; JSON in
/// `runs/inspect/` unless `--out`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// The configuration file.
    pub config: PathBuf,
    /// The potential.
    #[arg(long, value_enum)]
    pub model: InspectModel,
    /// Periodic box `LX,LY` (default: the file's Lattice; none means the open plane).
    #[arg(long = "box", value_name = "LX,LY", value_parser = parse_box)]
    pub domain: Option<[f64; 2]>,
    /// Soft disks: stiffness `k`.
    #[arg(long, default_value_t = SoftDiskModel::new(1.0).stiffness)]
    pub k: f64,
    /// Soft disks: one radius for every disk (default: the file's radius/size column, else 1).
    #[arg(long)]
    pub radius: Option<f64>,
    /// SPV: shape index `p0`.
    #[arg(long, default_value_t = SpvModel::new(4).shape_index)]
    pub p0: f64,
    /// SPV: one target area `A0` for every cell (default: a table's size column, else the box
    /// area / N, or π in the open plane).
    #[arg(long)]
    pub a0: Option<f64>,
    /// SPV: area stiffness `K`.
    #[arg(long, default_value_t = SpvModel::new(4).area_stiffness)]
    pub ka: f64,
    /// SPV: perimeter stiffness `Γ`.
    #[arg(long, default_value_t = SpvModel::new(4).perimeter_stiffness)]
    pub kp: f64,
    /// SPV in the open plane: the last M particles are the paper's boundary ring.
    #[arg(long, value_name = "M")]
    pub boundary_particles: Option<usize>,
    /// Minimise (FIRE) and report the minimum too.
    #[arg(long, visible_alias = "minimize")]
    pub minimise: bool,
    /// The Hessian spectrum and the moduli (of the minimum, with --minimise).
    #[arg(long)]
    pub modes: bool,
    /// Predict from the normal modes (of the minimum, with --minimise): `gq`, the mode
    /// G(q) and <|v|²> by the sparse path, with the continuum's G(q) from the moduli; written
    /// as STEM_gq.csv and .svg beside the report.
    #[arg(long, value_enum, value_name = "WHAT")]
    pub predict: Option<super::inspect_predict::Predict>,
    /// --predict: persistence time τ (time; the paper's Fig. 3 point).
    #[arg(long, default_value_t = 20.0)]
    pub tau: f64,
    /// --predict: effective temperature T_eff = ζ v0² τ/2 (energy; ζ = 1).
    #[arg(long, default_value_t = 0.005)]
    pub teff: f64,
    /// --predict: largest |q| (1/length).
    #[arg(long, default_value_t = std::f64::consts::PI)]
    pub q_max: f64,
    /// The JSON report's path (default `runs/inspect/STEM.json`).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

impl InspectModel {
    /// `soft` or `spv`, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Soft => "soft",
            Self::Spv => "spv",
        }
    }
}

pub(crate) fn parse_box(v: &str) -> Result<[f64; 2], CliError> {
    let p: Vec<f64> = v
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{v}: expected LX,LY"))?;
    if p.len() != 2 || p.iter().any(|&l| !(l.is_finite() && l > 0.0)) {
        return Err(format!("{v}: expected two positive lengths LX,LY").into());
    }
    Ok([p[0], p[1]])
}

enum Model {
    Periodic(SoftDisks<PeriodicBox>),
    Open(SoftDisks<OpenPlane>),
    Spv(Spv),
}

impl Model {
    fn potential(&mut self) -> &mut dyn Potential {
        match self {
            Model::Periodic(m) => m,
            Model::Open(m) => m,
            Model::Spv(m) => m,
        }
    }
}

/// The first pair of particles closer than `1e-9` of the mean spacing `√(A/N)` (`A` the box's
/// area, or the positions' bounding box in the open plane), by a hash grid of that cell size
/// (O(N)): such a pair has no direction to be pushed apart (soft disks) or a Voronoi edge of no
/// length (SPV), and a relaxation would stall on it.
fn too_close(positions: &[Vec2], domain: Option<PeriodicBox>) -> Result<(), CliError> {
    let n = positions.len();
    let p: Vec<Vec2> = match domain {
        Some(b) => positions.iter().map(|&r| b.wrap(r)).collect(),
        None => positions.to_vec(),
    };
    let area = match domain {
        Some(b) => b.lx() * b.ly(),
        None => {
            let (lo, hi) = p
                .iter()
                .fold((p[0], p[0]), |(lo, hi), r| (lo.inf(r), hi.sup(r)));
            ((hi.x - lo.x) * (hi.y - lo.y)).max(f64::MIN_POSITIVE)
        }
    };
    let eps = 1e-9 * (area / n as f64).sqrt();
    let cell = |r: Vec2| ((r.x / eps).floor() as i64, (r.y / eps).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (i, &r) in p.iter().enumerate() {
        let (cx, cy) = cell(r);
        for (dx, dy) in (-1..=1).flat_map(|dx| (-1..=1).map(move |dy| (dx, dy))) {
            for &j in grid.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                let d = (p[j] - r).norm();
                if d < eps {
                    return Err(format!(
                        "particles {j} and {i} are {d:.3e} apart at ({}, {}), closer than 1e-9 \
                         of the mean spacing: two particles at one point cannot be relaxed \
                         apart; remove or displace one of them",
                        r.x, r.y
                    )
                    .into());
                }
            }
        }
        grid.entry((cx, cy)).or_default().push(i);
    }
    Ok(())
}

fn build(a: &InspectArgs, c: &Configuration) -> Result<(Model, Option<PeriodicBox>), CliError> {
    let domain = match a.domain.or(c.domain) {
        Some([lx, ly]) => Some(PeriodicBox::new(lx, ly)?),
        None => None,
    };
    let n = c.positions.len();
    if n > 0 {
        too_close(&c.positions, domain)?;
    }
    if a.model == InspectModel::Spv && domain.is_some() && n < 4 {
        return Err(format!(
            "{n} cells: periodic SPV needs at least 4 (fewer cells' periodic images form a \
             lattice whose Delaunay triangulation is not unique)"
        )
        .into());
    }
    let e = |e: crate::models::Error| e.to_string();
    if a.model == InspectModel::Soft {
        let radii = match (&c.sizes, a.radius) {
            (Some(s), None) => s.clone(),
            (_, Some(r)) => vec![r; n],
            (None, None) => vec![1.0; n],
        };
        let k = a.k;
        return Ok(match domain {
            Some(b) => (
                Model::Periodic(SoftDisks::new(b, radii, k).map_err(e)?),
                Some(b),
            ),
            None => (
                Model::Open(SoftDisks::new(OpenPlane, radii, k).map_err(e)?),
                None,
            ),
        });
    }
    let ring = match domain {
        Some(_) => 0,
        None => a.boundary_particles.ok_or(
            "SPV in the open plane needs --boundary-particles M (the last M particles form the \
             ring), or give a box with --box LX,LY",
        )?,
    };
    if ring >= n {
        return Err(format!("--boundary-particles {ring} leaves no cells of {n} particles").into());
    }
    let cells = n - ring;
    let default_a0 = domain.map_or(std::f64::consts::PI, |b| b.lx() * b.ly() / n as f64);
    let a0 = match (&c.sizes, a.a0) {
        (_, Some(x)) => vec![x; cells],
        (Some(s), None) if c.format == swirl_io::config::Format::Table => s[..cells].to_vec(),
        _ => vec![default_a0; cells],
    };
    let spv_cells = SpvCells::new(a0, a.p0, a.ka, a.kp).map_err(e)?;
    let spv = match domain {
        Some(b) => Spv::periodic(b, spv_cells),
        None => Spv::open(spv_cells, ring, PaperBoundary::default()),
    }
    .map_err(e)?;
    Ok((Model::Spv(spv), domain))
}

/// Runs `inspect`.
/// A file or option refused exits with 2; a relaxation that fails with 1.
pub fn run(a: &InspectArgs) -> ExitCode {
    let built = read_configuration(&a.config)
        .map_err(CliError::from)
        .and_then(|c| build(a, &c).map(|(m, d)| (c, m, d)));
    let (c, model, domain) = match built {
        Ok(b) => b,
        Err(m) => {
            eprintln!("error: {m}");
            return ExitCode::from(2);
        }
    };
    match inspect(a, c, (model, domain)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(m) => {
            eprintln!("error: {m}");
            ExitCode::FAILURE
        }
    }
}

fn inspect(
    a: &InspectArgs,
    c: Configuration,
    (mut model, domain): (Model, Option<PeriodicBox>),
) -> Result<(), CliError> {
    let mut pos = c.positions.clone();
    let n = pos.len();
    let p = model.potential();
    let mut f = vec![Vec2::zeros(); n];
    let energy = p.forces(&pos, &mut f)?;
    let max_force = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let areas = |m: &mut Model, pos: &[Vec2]| match m {
        Model::Spv(s) => s.areas_perimeters(pos).map(Some).map_err(|e| e.to_string()),
        _ => Ok(None),
    };
    let areas_perimeters = areas(&mut model, &pos)?;
    println!(
        "{}: {n} particles ({:?}), model {}",
        a.config.display(),
        c.format,
        a.model.name()
    );
    println!("  energy = {energy:.10e}, max |F| = {max_force:.3e}");
    let minimised = if a.minimise {
        Some(relax(&mut model, &mut pos)?)
    } else {
        None
    };
    let modes = if a.modes {
        Some(modes(&mut model, &pos, domain)?)
    } else {
        None
    };
    let out = report_path(a);
    let prediction = match a.predict {
        Some(_) => {
            let args = super::inspect_predict::PredictArgs {
                tau: a.tau,
                teff: a.teff,
                q_max: a.q_max,
            };
            if let Some(dir) = out.parent() {
                std::fs::create_dir_all(dir).map_err(|e| CliError::file(dir, e))?;
            }
            let p = model.potential();
            Some(super::inspect_predict::predict_gq(
                p, &pos, domain, args, &out,
            )?)
        }
        None => None,
    };
    let report = Report {
        file: a.config.display().to_string(),
        format: c.format,
        model: a.model.name().to_string(),
        particles: n,
        domain: domain.map(|b| [b.lx(), b.ly()]),
        energy,
        max_force,
        forces: f.iter().map(|v| [v.x, v.y]).collect(),
        areas_perimeters,
        minimised,
        modes,
        prediction,
    };
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| CliError::file(dir, e))?;
    }
    let json = serde_json::to_string_pretty(&report)?;
    crate::cli::report::write_atomic(&out, json.as_bytes())?;
    println!("  report in {}", out.display());
    Ok(())
}

/// `--out`, else `runs/inspect/STEM.json`.
fn report_path(a: &InspectArgs) -> PathBuf {
    a.out.clone().unwrap_or_else(|| {
        let stem = a
            .config
            .file_stem()
            .map_or("config".into(), |s| s.to_string_lossy());
        crate::cli::report::output_root()
            .join("inspect")
            .join(format!("{stem}.json"))
    })
}

/// FIRE to max |F| < 1e-10, reported.
fn relax(model: &mut Model, pos: &mut [Vec2]) -> Result<Minimised, CliError> {
    let m = minimise(model.potential(), pos, Minimiser::Fire, 1e-10, 10_000_000)?;
    println!(
        "  minimised: energy = {:.10e}, max |F| = {:.3e} after {} FIRE iterations",
        m.energy, m.max_force, m.iterations
    );
    Ok(Minimised {
        energy: m.energy,
        max_force: m.max_force,
        iterations: m.iterations,
        positions: pos.iter().map(|r| [r.x, r.y]).collect(),
    })
}

/// The dense Hessian spectrum and, in a periodic box, `B` and `μ` (fitted up to the scenes'
/// default `q_fit`), reported.
fn modes(model: &mut Model, pos: &[Vec2], domain: Option<PeriodicBox>) -> Result<Modes, CliError> {
    let n = pos.len();
    if n > 4000 {
        return Err(
            format!("--modes diagonalises densely: {n} particles is too many (≤ 4000)").into(),
        );
    }
    let h = model.potential().hessian(pos)?;
    let dm = DenseModes::new(&h)?;
    let q_fit = crate::scene::Predictions::default().q_fit;
    let (bulk, shear) = match domain.map(|b| moduli(&h, &b, pos, q_fit)) {
        Some(Ok(m)) => {
            println!(
                "  B = {:.5} ± {:.5}, μ = {:.5} ± {:.5}",
                m.bulk, m.bulk_se, m.shear, m.shear_se
            );
            (Some([m.bulk, m.bulk_se]), Some([m.shear, m.shear_se]))
        }
        Some(Err(e)) => {
            println!("  moduli: {e}");
            (None, None)
        }
        None => (None, None),
    };
    let ev = dm.eigenvalues().to_vec();
    println!(
        "  Hessian: {} zero modes, λ from {:.4e} to {:.4e}",
        dm.zero_modes(),
        ev.first().copied().unwrap_or(0.0),
        ev.last().copied().unwrap_or(0.0)
    );
    Ok(Modes {
        zero_modes: dm.zero_modes(),
        eigenvalues: ev,
        bulk,
        shear,
    })
}
