//! From a configuration of another code to its mode-predicted G(q): reads an extended-XYZ,
//! SAMoS or `x y radius` file of soft disks in a periodic box (a small built-in packing when none
//! is given), relaxes it at v0 = 0 and prints G(q)/v0² per shell from the normal modes (sparse
//! path, no eigendecomposition; physics §3) at T_eff = 0.005, τ = 20.
//!
//! `cargo run --example mode_structure -- [FILE LX LY]`

use swirl::dynamics::{Minimiser, minimise, soft_disk_packing};
use swirl::geometry::{PeriodicBox, QLattice, Vec2};
use swirl::models::{Potential, SoftDisks};
use swirl::modes::{Chain, Drive, ModePredictor, Solver};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (domain, mut positions, radii): (PeriodicBox, Vec<Vec2>, Vec<f64>) = match args.get(1) {
        Some(path) => {
            let c = swirl::io::config::read_configuration(path.as_ref())?;
            let (lx, ly): (f64, f64) = (args[2].parse()?, args[3].parse()?);
            let radii = c.sizes.ok_or("the file gives no radius column")?;
            (PeriodicBox::new(lx, ly)?, c.positions, radii)
        }
        None => {
            let p = soft_disk_packing(20.0, 1.0, 0.3, 1.0, 7, 1e-12)?;
            (p.domain, p.positions, p.radii)
        }
    };
    let mut disks = SoftDisks::new(domain, radii, 1.0)?;
    minimise(
        &mut disks,
        &mut positions,
        Minimiser::Fire,
        1e-12,
        2_000_000,
    )?;
    let hessian = disks.hessian(&positions)?;
    let drive = Drive::from_effective_temperature(1.0, 0.005, 20.0)?;
    let chain = Chain::EulerMaruyama { dt: 0.01 };
    let predictor = ModePredictor::new(drive, chain, Solver::Sparse)?;
    let lattice = QLattice::new(&domain, 1.5)?;
    let g = lattice.radial_average(&predictor.structure(&hessian, &lattice, &domain, &positions)?);
    let v2 = drive.speed() * drive.speed();
    println!(
        "{} particles; q (1/σ̄), G(q)/v0² from the modes (exact Euler–Maruyama chain):",
        positions.len()
    );
    for (shell, gq) in lattice.shells().iter().zip(&g) {
        println!("{:.4} {:.6}", shell.q, gq / v2);
        // Every mode's weight lies in (0, v0²/2] and the projections of a shell sum to 2.
        assert!(*gq > 0.0 && *gq <= v2 * (1.0 + 1e-12));
    }
    Ok(())
}
