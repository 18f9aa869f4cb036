//! Shared by the modes crate's tests: the triangular lattice of physics §7.

use swirl_geometry::{PeriodicBox, Vec2};
use swirl_models::SoftDisks;

/// A triangular lattice of equal disks (radius `r`, spacing `d`) filling its periodic box,
/// `nx × ny` sites (`ny` even, so the box is periodic).
pub fn lattice(
    nx: usize,
    ny: usize,
    d: f64,
    r: f64,
) -> (PeriodicBox, Vec<Vec2>, SoftDisks<PeriodicBox>) {
    let h = d * 3f64.sqrt() / 2.0;
    let b = PeriodicBox::new(nx as f64 * d, ny as f64 * h).unwrap();
    let pos: Vec<Vec2> = (0..nx * ny)
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            Vec2::new((i as f64 + 0.5 * (j % 2) as f64) * d, j as f64 * h)
        })
        .collect();
    let disks = SoftDisks::new(b, vec![r; nx * ny], 1.0).unwrap();
    (b, pos, disks)
}
