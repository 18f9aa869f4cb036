//! SPV forces and modes of a configuration written by another code: reads a SAMoS-style text
//! frame (`# id type radius x y …` header; an extended-XYZ or `x y` table works too) of cells in
//! a periodic box (a built-in 100-cell frame written the way SAMoS writes one, when no file is
//! given), with every target area A0 = box area / N, p0 = 3.6, K = Γ = 1 (physics §2). Prints
//! the energy and the largest force, relaxes the cells (FIRE), then the Hessian's zero modes and
//! the moduli B, μ from D(q) (physics §5), checking the identities that hold for any input.
//!
//! `cargo run --example spv_config -- [FILE LX LY]`

use rand::{RngExt, SeedableRng};
use swirl::dynamics::{Minimiser, minimise};
use swirl::geometry::{PeriodicBox, Vec2};
use swirl::models::{Potential, Spv, SpvCells};
use swirl::modes::{DenseModes, moduli};

/// 100 cells on a jittered 10 × 10 grid in a box of side √(100π) (mean area π), as SAMoS's
/// text output lays out a frame.
fn samos_frame() -> (String, f64) {
    let l = (100.0 * std::f64::consts::PI).sqrt();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let mut text = String::from("# id type flag radius x y z vx vy vz nx ny nz\n");
    for k in 0..100 {
        let (i, j) = ((k % 10) as f64, (k / 10) as f64);
        let x = (i + 0.5 + 0.3 * (rng.random::<f64>() - 0.5)) * l / 10.0;
        let y = (j + 0.5 + 0.3 * (rng.random::<f64>() - 0.5)) * l / 10.0;
        text.push_str(&format!("{k} 1 {k} 1.0 {x} {y} 0 0 0 0 1 0 0\n"));
    }
    (text, l)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (config, lx, ly) = match args.get(1) {
        Some(path) => (
            swirl::io::config::read_configuration(path.as_ref())?,
            args[2].parse()?,
            args[3].parse()?,
        ),
        None => {
            let (text, l) = samos_frame();
            (
                swirl::io::config::parse_configuration(&text, "built-in SAMoS frame")?,
                l,
                l,
            )
        }
    };
    let domain = PeriodicBox::new(lx, ly)?;
    let mut positions = config.positions;
    let n = positions.len();
    let cells = SpvCells::new(vec![lx * ly / n as f64; n], 3.6, 1.0, 1.0)?;
    let mut spv = Spv::periodic(domain, cells)?;
    let mut forces = vec![Vec2::zeros(); n];
    let energy = spv.forces(&positions, &mut forces)?;
    let max_force = forces.iter().map(|f| f.norm()).fold(0.0, f64::max);
    println!(
        "{n} cells ({:?}): energy {energy:.6}, max |F| {max_force:.3e}",
        config.format
    );
    // Newton's third law for a translation-invariant energy; the tiles fill the box.
    let total: Vec2 = forces.iter().sum();
    assert!(
        total.norm() < 1e-9 * (1.0 + max_force) * n as f64,
        "ΣF = {total:?}"
    );
    let area: f64 = spv.areas_perimeters(&positions)?.iter().map(|t| t[0]).sum();
    assert!((area / (lx * ly) - 1.0).abs() < 1e-12, "tiles cover {area}");
    let m = minimise(&mut spv, &mut positions, Minimiser::Fire, 1e-10, 2_000_000)?;
    println!(
        "relaxed: energy {:.6} after {} FIRE iterations, max |F| {:.1e}",
        m.energy, m.iterations, m.max_force
    );
    let p0: Vec<f64> = spv.shape_indices(&positions)?;
    println!("mean shape index {:.4}", p0.iter().sum::<f64>() / n as f64);
    let h = spv.hessian(&positions)?;
    let modes = DenseModes::new(&h)?;
    // Two translations at least (more if the sheet is floppy, as above p0 ≈ 3.81).
    assert!(modes.zero_modes() >= 2, "{} zero modes", modes.zero_modes());
    println!("Hessian: {} zero modes of {}", modes.zero_modes(), 2 * n);
    match moduli(&h, &domain, &positions, 1.5) {
        Ok(f) => println!(
            "B = {:.4} ± {:.4}, μ = {:.4} ± {:.4} (D(q) up to |q| = 1.5)",
            f.bulk, f.bulk_se, f.shear, f.shear_se
        ),
        Err(e) => println!("moduli: {e}"),
    }
    Ok(())
}
