//! SPV packings and active SPV runs: relaxed states against identities (force balance, tiles
//! filling the box), and the locally repaired triangulation against a fresh `spade` build after
//! every step of active runs.

use swirl_dynamics::{
    Drive, Integrator, Scheme, SpvLayout, SpvRecipe, State, spv_open_sheet, spv_periodic_packing,
};
use swirl_geometry::Mesh;
use swirl_models::{PaperBoundary, Potential, Spv, Vec2};

fn max_norm(f: &[Vec2]) -> f64 {
    f.iter().map(|v| v.norm()).fold(0.0, f64::max)
}

#[test]
fn periodic_packing_is_a_force_balanced_confluent_tiling() {
    for layout in [SpvLayout::JitteredLattice, SpvLayout::Random] {
        let recipe = SpvRecipe {
            layout,
            ..SpvRecipe::paper(100)
        };
        let p = spv_periodic_packing(&recipe, 7, 1e-10).unwrap();
        let mut spv = p.potential(PaperBoundary::default()).unwrap();
        let mut f = vec![Vec2::zeros(); 100];
        let e = spv.forces(&p.positions, &mut f).unwrap();
        assert!(max_norm(&f) < 1e-10, "{layout:?}: max |F| {}", max_norm(&f));
        assert!((e - p.minimised.energy).abs() < 1e-12 * e.max(1.0));
        // Tiles fill the box; at p0 = 3.6 < 3.72 no tile reaches its target perimeter.
        let b = p.domain.unwrap();
        let ap = spv.areas_perimeters(&p.positions).unwrap();
        let total: f64 = ap.iter().map(|x| x[0]).sum();
        assert!((total - b.lx() * b.ly()).abs() < 1e-10 * total);
        let shapes = spv.shape_indices(&p.positions).unwrap();
        assert!(shapes.iter().all(|&s| s > 3.6), "{layout:?}");
    }
}

#[test]
fn open_sheet_relaxes_with_its_ring() {
    let recipe = SpvRecipe::paper(120);
    let p = spv_open_sheet(&recipe, None, PaperBoundary::default(), 3, 1e-9).unwrap();
    // One boundary particle per cell diameter of circumference.
    let r = (120.0f64).sqrt();
    assert!(
        (p.boundary_particles as f64 - 2.0 * std::f64::consts::PI * (r + 1.0) / 2.0).abs() < 6.0
    );
    let mut spv = p.potential(PaperBoundary::default()).unwrap();
    let mut f = vec![Vec2::zeros(); p.positions.len()];
    spv.forces(&p.positions, &mut f).unwrap();
    assert!(max_norm(&f) < 1e-9, "max |F| {}", max_norm(&f));
    assert_eq!(spv.active_count(), 120);
    assert_eq!(spv.len(), 120 + p.boundary_particles);
}

/// Runs `steps` active steps and compares the kept mesh with a fresh one after each.
fn run_and_compare(spv: &mut Spv, positions: Vec<Vec2>, steps: u64, v0: f64) -> (u64, u64) {
    let drive = Drive::new(1.0, v0, 1.0).unwrap();
    let mut integ = Integrator::new(drive, 0.01, Scheme::EulerMaruyama, 11).unwrap();
    let mut state = State::new(positions, 11).unwrap();
    for s in 0..steps {
        integ.step(&mut state, spv).unwrap();
        spv.contacts(&state.positions).unwrap();
        let fresh = match spv.domain() {
            Some(b) => Mesh::periodic(b, &state.positions).unwrap(),
            None => Mesh::open(&state.positions).unwrap(),
        };
        assert_eq!(
            spv.mesh().unwrap().directed_edges(),
            fresh.directed_edges(),
            "step {s}: {:?}",
            spv.mesh_stats()
        );
    }
    (spv.mesh_stats().flips, spv.mesh_stats().rebuilds)
}

#[test]
fn kept_mesh_equals_fresh_build_over_ten_thousand_active_steps() {
    // A fluid sheet (p0 = 3.9 > 3.81) with fast cells rearranges constantly.
    let recipe = SpvRecipe {
        shape_index: 3.9,
        ..SpvRecipe::paper(64)
    };
    let p = spv_periodic_packing(&recipe, 1, 1e-8).unwrap();
    let mut spv = p.potential(PaperBoundary::default()).unwrap();
    let (flips, rebuilds) = run_and_compare(&mut spv, p.positions, 10_000, 0.5);
    assert!(flips > 100, "{flips} flips: the run did not rearrange");
    eprintln!("periodic: {flips} flips, {rebuilds} rebuilds in 10^4 steps");
}

#[test]
fn kept_mesh_of_an_open_sheet_equals_fresh_build() {
    let recipe = SpvRecipe {
        shape_index: 3.9,
        ..SpvRecipe::paper(60)
    };
    let p = spv_open_sheet(&recipe, None, PaperBoundary::default(), 2, 1e-8).unwrap();
    let mut spv = p.potential(PaperBoundary::default()).unwrap();
    let (flips, rebuilds) = run_and_compare(&mut spv, p.positions, 3000, 0.5);
    assert!(flips > 10, "{flips} flips");
    eprintln!("open: {flips} flips, {rebuilds} rebuilds in 3000 steps");
}
