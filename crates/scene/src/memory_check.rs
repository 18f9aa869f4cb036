//! A scene's largest allocations, estimated from its keys before anything is built and checked
//! against the memory limit ([`crate::memory`]).

use crate::checker::Checker;
use crate::error::SceneError;
use crate::schema::{Dynamics, Model, Observables};

/// The bytes of `G(q)`'s tables for `n` cells in a box of area `area` up to `q_max`: the wave
/// vectors (64 B each, `q_max² A/8π` of them) and the phase tables (16 B per cell and lattice
/// column, `3 q_max √A/2π` columns); and what they are, for a refusal.
pub fn lattice_bytes(n: f64, area: f64, q_max: f64) -> (f64, String) {
    let vectors = q_max * q_max * area / (8.0 * std::f64::consts::PI);
    let columns = 3.0 * q_max * area.sqrt() / std::f64::consts::TAU;
    let what = format!("{vectors:.3e} wave vectors, phase tables of {n:.3e} cells");
    (vectors * 64.0 + n * columns * 16.0, what)
}

/// The run's largest allocations, estimated before any is made and refused above the memory
/// limit ([`crate::memory`]), naming the key of the largest: the cells (`BYTES_PER_PARTICLE`
/// each), the snapshot index and one cell's series (80 B per snapshot), and for `G(q)` the wave
/// vectors (64 B each, `q_max² A/8π` of them in a box of area `A`) and the phase tables
/// (16 B per cell and lattice column, `3 q_max √A/2π` columns).
pub(crate) fn memory(
    c: &Checker,
    m: &Model,
    o: &Observables,
    d: &Dynamics,
) -> Result<(), SceneError> {
    let (n, area, key) = match m {
        Model::SoftDisks(s) => {
            let [l, ly] = s.sides();
            let r = s.mean_radius();
            let n = (s.packing_fraction * l * ly / (std::f64::consts::PI * r * r)).round();
            (n, l * ly, "model.box_side")
        }
        Model::Spv(s) => {
            let r = s.radius.unwrap_or(1.0);
            let n = s.cells as f64;
            (n, n * std::f64::consts::PI * r * r, "model.cells")
        }
    };
    let frames = (d.duration / d.snapshot_interval).ceil();
    let mut parts = vec![
        (
            n * crate::memory::BYTES_PER_PARTICLE,
            key,
            format!("{n:.3e} cells"),
        ),
        (
            frames * 80.0,
            "dynamics.snapshot_interval",
            format!("{frames:.3e} snapshots"),
        ),
    ];
    if let Some(g) = &o.velocity_structure {
        let (bytes, what) = lattice_bytes(n, area, g.q_max);
        parts.push((bytes, "observables.velocity_structure.q_max", what));
    }
    let total: f64 = parts.iter().map(|p| p.0).sum();
    crate::memory::check(total).map_err(|e| {
        let (_, key, what) = parts.iter().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        c.fail(key, what, &format!("the run {e}"))
    })
}
