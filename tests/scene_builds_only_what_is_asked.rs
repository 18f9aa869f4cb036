//! A scene that asks for nothing but G(q) builds no Hessian (and, for soft disks, no tessellation): counted by
//! the crates' construction counters, not assumed. (Its own test binary, so no other test runs in
//! the process meanwhile.)

use swirl::scene::{Scene, run_scene};

#[test]
fn g_of_q_alone_builds_no_hessian_and_no_tessellation() {
    let text = r#"
        name = "g-only"
        seed = 5
        [model]
        kind = "soft_disks"
        box_side = 20.0
        [dynamics]
        speed = 0.01
        persistence_time = 2.0
        duration = 20.0
        snapshot_interval = 1.0
        [observables]
        velocity_structure = { q_max = 1.0, blocks = 4 }
    "#;
    let scene = Scene::from_toml(text, "g-only.toml").unwrap();
    let dir = std::env::temp_dir().join(format!("swirl-g-only-{}", std::process::id()));
    let (h0, t0) = (
        swirl::models::hessians_built(),
        swirl::geometry::triangulations_built(),
    );
    let res = run_scene(&scene, &dir, &mut |_, _| {}).unwrap();
    assert_eq!(
        swirl::models::hessians_built(),
        h0,
        "a Hessian was assembled"
    );
    assert_eq!(
        swirl::geometry::triangulations_built(),
        t0,
        "a triangulation was built"
    );
    assert!(!res.built_hessian);
    assert_eq!(res.curves.len(), 1);
    assert_eq!(res.snapshots, 20);

    // Asking for modes does build one (the counter is live).
    let with_modes = text.replace(
        "[observables]",
        "[predictions]\nmodes = true\n[observables]",
    );
    let scene = Scene::from_toml(&with_modes, "modes.toml").unwrap();
    run_scene(&scene, &dir, &mut |_, _| {}).unwrap();
    assert_eq!(swirl::models::hessians_built(), h0 + 1, "one Hessian");
    assert_eq!(swirl::geometry::triangulations_built(), t0);
    std::fs::remove_dir_all(&dir).unwrap();
    spv_g_of_q_alone_builds_no_hessian();
}

/// An SPV scene triangulates (its forces need the tiles) but assembles no Hessian for G(q)
/// alone, not even for the time step's stability bound; asking for modes assembles exactly one.
/// Called from the test above: the counters are process-wide.
fn spv_g_of_q_alone_builds_no_hessian() {
    let text = r#"
        name = "spv-g-only"
        seed = 5
        [model]
        kind = "spv"
        cells = 64
        [dynamics]
        speed = 0.01
        persistence_time = 2.0
        duration = 10.0
        snapshot_interval = 1.0
        [observables]
        velocity_structure = { q_max = 1.0, blocks = 4 }
    "#;
    let scene = Scene::from_toml(text, "spv-g-only.toml").unwrap();
    let dir = std::env::temp_dir().join(format!("swirl-spv-g-only-{}", std::process::id()));
    let (h0, t0) = (
        swirl::models::hessians_built(),
        swirl::geometry::triangulations_built(),
    );
    let res = run_scene(&scene, &dir, &mut |_, _| {}).unwrap();
    assert_eq!(
        swirl::models::hessians_built(),
        h0,
        "a Hessian was assembled"
    );
    assert!(
        swirl::geometry::triangulations_built() > t0,
        "the counter is live"
    );
    assert!(!res.built_hessian);
    let with_modes = text.replace(
        "[observables]",
        "[predictions]\nmodes = true\n[observables]",
    );
    let scene = Scene::from_toml(&with_modes, "spv-modes.toml").unwrap();
    run_scene(&scene, &dir, &mut |_, _| {}).unwrap();
    assert_eq!(swirl::models::hessians_built(), h0 + 1, "one Hessian");
    std::fs::remove_dir_all(&dir).unwrap();
}
