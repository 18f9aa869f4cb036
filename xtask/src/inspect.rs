//! `cargo xtask inspect CONFIG --model soft|spv [options]`: energy, forces, tile areas and
//! perimeters of one configuration from swirl or another code, optionally minimised, with the
//! Hessian spectrum and the moduli.

use std::path::PathBuf;
use std::process::ExitCode;

use serde::Serialize;
use swirl::config::{Configuration, read_configuration};
use swirl::dynamics::{Minimiser, minimise};
use swirl::geometry::{OpenPlane, PeriodicBox, Vec2};
use swirl::models::{PaperBoundary, Potential, SoftDisks, Spv, SpvCells};
use swirl::modes::{DenseModes, moduli};

const USAGE: &str = "\
usage: cargo xtask inspect CONFIG --model soft|spv [--box LX,LY] [--k K] [--radius R]
                           [--p0 P0] [--a0 A0] [--ka K] [--kp G] [--boundary-particles M]
                           [--minimise] [--modes] [--out FILE]
  CONFIG: extended XYZ, SAMoS text (# id type radius x y ...), or a plain `x y [size]` table.
  soft: radii from the file's radius/size column, else --radius (default 1); stiffness --k (1).
  spv:  target areas from a table's size column, else --a0 (default: box area / N, or π);
        shape index --p0 (3.6), area stiffness --ka (1), perimeter stiffness --kp (1). Without
        a box, the last M particles (--boundary-particles M) are the paper's boundary ring.
  The box comes from --box or the file's Lattice; none means the open plane.";

#[derive(Serialize)]
struct Report {
    file: String,
    format: swirl::config::Format,
    model: String,
    particles: usize,
    domain: Option<[f64; 2]>,
    energy: f64,
    max_force: f64,
    forces: Vec<[f64; 2]>,
    areas_perimeters: Option<Vec<[f64; 2]>>,
    minimised: Option<Minimised>,
    modes: Option<Modes>,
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

struct Args {
    config: PathBuf,
    model: String,
    domain: Option<[f64; 2]>,
    values: std::collections::HashMap<String, f64>,
    boundary: Option<usize>,
    minimise: bool,
    modes: bool,
    out: Option<PathBuf>,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args {
        config: PathBuf::new(),
        model: String::new(),
        domain: None,
        values: Default::default(),
        boundary: None,
        minimise: false,
        modes: false,
        out: None,
    };
    let mut config = None;
    let mut it = args.iter();
    while let Some(x) = it.next() {
        let mut value = |name: &str| it.next().cloned().ok_or(format!("{name} needs a value"));
        match x.as_str() {
            "--model" => a.model = value("--model")?,
            "--box" => {
                let v = value("--box")?;
                let p: Vec<f64> = v
                    .split(',')
                    .map(|s| s.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("--box {v}: expected LX,LY"))?;
                if p.len() != 2 || p.iter().any(|&l| !(l.is_finite() && l > 0.0)) {
                    return Err(format!("--box {v}: expected two positive lengths LX,LY"));
                }
                a.domain = Some([p[0], p[1]]);
            }
            "--k" | "--radius" | "--p0" | "--a0" | "--ka" | "--kp" => {
                let v = value(x)?;
                let f: f64 = v.parse().map_err(|_| format!("{x} {v}: not a number"))?;
                a.values.insert(x.trim_start_matches("--").to_string(), f);
            }
            "--boundary-particles" => {
                let v = value(x)?;
                a.boundary = Some(v.parse().map_err(|_| format!("{x} {v}: not a count"))?);
            }
            "--minimise" | "--minimize" => a.minimise = true,
            "--modes" => a.modes = true,
            "--out" => a.out = Some(PathBuf::from(value("--out")?)),
            s if s.starts_with("--") => return Err(format!("unknown option '{s}'")),
            s => config = Some(PathBuf::from(s)),
        }
    }
    a.config = config.ok_or("inspect needs a configuration file")?;
    if a.model != "soft" && a.model != "spv" {
        return Err(format!("--model must be soft or spv (got '{}')", a.model));
    }
    Ok(a)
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

fn build(a: &Args, c: &Configuration) -> Result<(Model, Option<PeriodicBox>), String> {
    let domain = match a.domain.or(c.domain) {
        Some([lx, ly]) => Some(PeriodicBox::new(lx, ly).map_err(|e| e.to_string())?),
        None => None,
    };
    let n = c.positions.len();
    let get = |k: &str, d: f64| a.values.get(k).copied().unwrap_or(d);
    let e = |e: swirl::models::Error| e.to_string();
    if a.model == "soft" {
        let radii = match (&c.sizes, a.values.get("radius")) {
            (Some(s), None) => s.clone(),
            (_, Some(&r)) => vec![r; n],
            (None, None) => vec![1.0; n],
        };
        let k = get("k", 1.0);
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
        None => a.boundary.ok_or(
            "SPV in the open plane needs --boundary-particles M (the last M particles form the \
             ring), or give a box with --box LX,LY",
        )?,
    };
    if ring >= n {
        return Err(format!(
            "--boundary-particles {ring} leaves no cells of {n} particles"
        ));
    }
    let cells = n - ring;
    let default_a0 = domain.map_or(std::f64::consts::PI, |b| b.lx() * b.ly() / n as f64);
    let a0 = match (&c.sizes, a.values.get("a0")) {
        (_, Some(&x)) => vec![x; cells],
        (Some(s), None) if c.format == swirl::config::Format::Table => s[..cells].to_vec(),
        _ => vec![default_a0; cells],
    };
    let spv_cells = SpvCells::new(a0, get("p0", 3.6), get("ka", 1.0), get("kp", 1.0)).map_err(e)?;
    let spv = match domain {
        Some(b) => Spv::periodic(b, spv_cells),
        None => Spv::open(spv_cells, ring, PaperBoundary::default()),
    }
    .map_err(e)?;
    Ok((Model::Spv(spv), domain))
}

/// Runs `inspect`.
pub fn run(args: &[String]) -> ExitCode {
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let a = match parse(args) {
        Ok(a) => a,
        Err(m) => {
            eprintln!("error: {m}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match inspect(&a) {
        Ok(()) => ExitCode::SUCCESS,
        Err(m) => {
            eprintln!("error: {m}");
            ExitCode::FAILURE
        }
    }
}

fn inspect(a: &Args) -> Result<(), String> {
    let c = read_configuration(&a.config).map_err(|e| e.to_string())?;
    let (mut model, domain) = build(a, &c)?;
    let mut pos = c.positions.clone();
    let n = pos.len();
    let p = model.potential();
    let mut f = vec![Vec2::zeros(); n];
    let energy = p.forces(&pos, &mut f).map_err(|e| e.to_string())?;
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
        a.model
    );
    println!("  energy = {energy:.10e}, max |F| = {max_force:.3e}");
    let minimised = if a.minimise {
        let m = minimise(
            model.potential(),
            &mut pos,
            Minimiser::Fire,
            1e-10,
            10_000_000,
        )
        .map_err(|e| e.to_string())?;
        println!(
            "  minimised: energy = {:.10e}, max |F| = {:.3e} after {} FIRE iterations",
            m.energy, m.max_force, m.iterations
        );
        Some(Minimised {
            energy: m.energy,
            max_force: m.max_force,
            iterations: m.iterations,
            positions: pos.iter().map(|r| [r.x, r.y]).collect(),
        })
    } else {
        None
    };
    let modes = if a.modes {
        if n > 4000 {
            return Err(format!(
                "--modes diagonalises densely: {n} particles is too many (≤ 4000)"
            ));
        }
        let h = model.potential().hessian(&pos).map_err(|e| e.to_string())?;
        let dm = DenseModes::new(&h).map_err(|e| e.to_string())?;
        let (bulk, shear) = match domain {
            Some(b) => match moduli(&h, &b, &pos, 1.5) {
                Ok(m) => {
                    println!(
                        "  B = {:.5} ± {:.5}, μ = {:.5} ± {:.5}",
                        m.bulk, m.bulk_se, m.shear, m.shear_se
                    );
                    (Some([m.bulk, m.bulk_se]), Some([m.shear, m.shear_se]))
                }
                Err(e) => {
                    println!("  moduli: {e}");
                    (None, None)
                }
            },
            None => (None, None),
        };
        let ev = dm.eigenvalues().to_vec();
        println!(
            "  Hessian: {} zero modes, λ from {:.4e} to {:.4e}",
            dm.zero_modes(),
            ev.first().copied().unwrap_or(0.0),
            ev.last().copied().unwrap_or(0.0)
        );
        Some(Modes {
            zero_modes: dm.zero_modes(),
            eigenvalues: ev,
            bulk,
            shear,
        })
    } else {
        None
    };
    let report = Report {
        file: a.config.display().to_string(),
        format: c.format,
        model: a.model.clone(),
        particles: n,
        domain: domain.map(|b| [b.lx(), b.ly()]),
        energy,
        max_force,
        forces: f.iter().map(|v| [v.x, v.y]).collect(),
        areas_perimeters,
        minimised,
        modes,
    };
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = a
            .config
            .file_stem()
            .map_or("config".into(), |s| s.to_string_lossy().to_string());
        crate::report::target_dir()
            .join("inspect")
            .join(format!("{stem}.json"))
    });
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    crate::report::write_atomic(&out, json.as_bytes()).map_err(|e| e.to_string())?;
    println!("  report in {}", out.display());
    Ok(())
}
