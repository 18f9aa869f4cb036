//! The matched scenes and cells that divide (#17): the three matched scenes at reduced length, with measured rates
//! against the rule; a dividing scene interrupted and resumed giving the same bytes; what a
//! dividing scene may not ask for, refused naming the key.

use std::path::PathBuf;

use swirl::scene::{Observable, Scene, run_scene};

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-dividing-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A built-in scene with its run shortened to `duration` hours after a 0.5 h transient.
fn shortened(file: &str, duration: f64) -> Scene {
    let path = format!("{}/crates/scene/scenes/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text
        .replace("duration = 40.0", &format!("duration = {duration}"))
        .replace("transient = 10.0", "transient = 0.5")
        .replace("max_lag = 10.0", "max_lag = 0.5")
        .replace("blocks = 20", "blocks = 5");
    Scene::from_toml(&text, file).unwrap()
}

/// The matched soft disks, without and with division, and the matched SPV sheet, run for 3 h:
/// 1510 cells of the PIV field of view; with division, 76 tracers (5 %), the measured division rate within 3 SE of
/// the rule's `⟨d(1 − z_i/z_max)⟩` over the same chances, the extrusion rate within 3 SE of the
/// set `a = 1/48 h⁻¹`, and the time correlations measured (on the tracers).
#[test]
fn the_matched_scenes_run_at_reduced_length() {
    let still = shortened("matched-soft-disks.toml", 3.0);
    let out = dir("matched");
    let r = run_scene(&still, &out, &mut |_, _| {}).unwrap();
    assert_eq!(r.particles, 1510);
    assert!(r.population.is_none());
    // The SPV sheet of the same cells: a box of the field of view's proportions.
    let spv = shortened("matched-spv.toml", 3.0);
    let out3 = dir("matched-spv");
    let r3 = run_scene(&spv, &out3, &mut |_, _| {}).unwrap();
    assert_eq!(r3.particles, 1510);
    let fs = r3.curve(Observable::SelfIntermediateScattering).unwrap();
    assert!((fs.y[0] - 1.0).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&out3);
    let dividing = shortened("matched-dividing.toml", 3.0);
    let out2 = dir("matched-dividing");
    let r = run_scene(&dividing, &out2, &mut |_, _| {}).unwrap();
    let p = r.population.expect("a population report");
    assert_eq!((p.initial_cells, p.tracers), (1510, 76));
    assert!(p.divisions > 50 && p.deaths > 50, "{p:?}");
    let [rule, se] = p.division_rate_rule;
    assert!(
        (p.division_rate - rule).abs() < 3.0 * se,
        "division rate {} against {rule} ± {se}",
        p.division_rate
    );
    let [death, se] = p.death_rate;
    assert!(
        (death - 1.0 / 48.0).abs() < 3.0 * se,
        "death rate {death} against 1/48 ± {se}"
    );
    for o in [
        Observable::VelocityAutocorrelation,
        Observable::SelfIntermediateScattering,
        Observable::VelocityStructure,
    ] {
        let c = r.curve(o).expect("curve");
        assert!(c.y.iter().all(|y| y.is_finite()), "{o:?}");
    }
    // F_s starts at 1 (no displacement at lag 0) on the tracers.
    let fs = r.curve(Observable::SelfIntermediateScattering).unwrap();
    assert!((fs.y[0] - 1.0).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&out2);
}

const DIVIDING: &str = r#"
name = "dividing"
seed = 4
[model]
kind = "soft_disks"
box_side = 16.0
[dynamics]
speed = 0.05
persistence_time = 2.0
dt = 0.01
transient = 2.0
duration = 30.0
snapshot_interval = 0.5
checkpoint_interval = 3.0
[observables]
velocity_structure = { q_max = 2.0, blocks = 4 }
velocity_correlation = { r_max = 6.0, bin_width = 0.5, blocks = 4 }
velocity_autocorrelation = { max_lag = 5.0 }
mean_square_displacement = { max_lag = 5.0 }
self_intermediate_scattering = { max_lag = 5.0 }
speed_distribution = { bins = 20 }
trajectory = { every = 5 }
[population]
division_rate = 0.4
death_rate = 0.1
every = 20
phase_in_steps = 200
tracer_fraction = 0.1
"#;

#[test]
fn a_dividing_scene_resumed_gives_the_same_bytes() {
    let scene = Scene::from_toml(DIVIDING, "dividing.toml").unwrap();
    let (a, c) = (dir("a"), dir("c"));
    let full = run_scene(&scene, &a, &mut |_, _| {}).unwrap();
    let p = full.population.unwrap();
    assert!(p.divisions > 20 && p.deaths > 20, "{p:?}");
    let interrupted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_scene(&scene, &c, &mut |done, _| {
            if done >= 2000 {
                panic!("simulated crash");
            }
        })
    }));
    assert!(interrupted.is_err());
    let resumed = run_scene(&scene, &c, &mut |_, _| {}).unwrap();
    assert!(resumed.resumed_from_step.is_some_and(|s| s > 0));
    for f in [
        "velocity_structure.csv",
        "velocity_correlation.csv",
        "velocity_autocorrelation.csv",
        "mean_square_displacement.csv",
        "self_intermediate_scattering.csv",
        "speed_distribution.csv",
        "trajectory.xyz",
    ] {
        let x = std::fs::read(a.join(f)).unwrap();
        assert_eq!(
            x,
            std::fs::read(c.join(f)).unwrap(),
            "{f} differs after resuming"
        );
    }
    trajectory_of_dividing_cells(&a, &full);
    // The time correlations say whose they are.
    for f in [
        "velocity_autocorrelation.csv",
        "mean_square_displacement.csv",
    ] {
        let text = std::fs::read_to_string(a.join(f)).unwrap();
        let says = format!("averaged over {} tracer cells", p.tracers);
        assert!(text.lines().next().unwrap().contains(&says), "{f}");
    }
    // The same frames as GSD: the same bits, ids and radii.
    let gsd_text = DIVIDING.replace(
        "trajectory = { every = 5 }",
        "trajectory = { every = 5, format = \"gsd\" }",
    );
    let gsd = Scene::from_toml(&gsd_text, "dividing.toml").unwrap();
    let g = dir("gsd");
    run_scene(&gsd, &g, &mut |_, _| {}).unwrap();
    let xyz = swirl::io::xyz::read_xyz_frames(&a.join("trajectory.xyz")).unwrap();
    let (frames, _) = swirl::io::gsd::read_gsd(&g.join("trajectory.gsd")).unwrap();
    assert_eq!(frames.len(), xyz.len());
    for (x, y) in xyz.iter().zip(&frames) {
        assert_eq!(
            (&x.positions, &x.ids, &x.radii),
            (&y.positions, &y.ids, &y.radii)
        );
    }
    std::fs::remove_dir_all(g).unwrap();
    let strip = |p: &PathBuf| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(p.join("results.json")).unwrap()).unwrap();
        v["resumed_from_step"] = serde_json::Value::Null;
        v
    };
    assert_eq!(strip(&a), strip(&c));
    for d in [a, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// The trajectory of cells that divide: every frame holds its snapshot's cells with their
/// stable ids (distinct), radii and polarities; the tracers lead every frame with the same ids;
/// the number of cells changes from frame to frame.
fn trajectory_of_dividing_cells(out: &std::path::Path, r: &swirl::scene::RunResults) {
    let frames = swirl::io::xyz::read_xyz_frames(&out.join("trajectory.xyz")).unwrap();
    let p = r.population.unwrap();
    assert_eq!(frames.len() as u64, r.snapshots.div_ceil(5));
    let tracers: Vec<u64> = frames[0].ids.as_ref().unwrap()[..p.tracers].to_vec();
    let mut sizes = std::collections::BTreeSet::new();
    for f in &frames {
        let ids = f.ids.as_ref().expect("ids");
        let n = f.positions.len();
        sizes.insert(n);
        assert_eq!((ids.len(), f.radii.as_ref().unwrap().len()), (n, n));
        assert_eq!(f.polarities.as_ref().unwrap().len(), n);
        let distinct: std::collections::BTreeSet<_> = ids.iter().collect();
        assert_eq!(distinct.len(), n, "ids are distinct");
        assert_eq!(&ids[..p.tracers], &tracers[..]);
        assert!(f.species.iter().all(|s| s == "C"));
    }
    assert!(sizes.len() > 3, "cell counts {sizes:?}");
}

#[test]
fn what_a_dividing_scene_cannot_do_is_refused_naming_the_key() {
    let cases = [
        (
            "division_rate = 0.4",
            "division_rate = 20.0",
            "population.division_rate",
        ),
        (
            "division_rate = 0.4",
            "division_rate = -1.0",
            "population.division_rate",
        ),
        (
            "death_rate = 0.1",
            "death_rate = nan",
            "population.death_rate",
        ),
        (
            "every = 20",
            "every = 20\nmax_coordination = 0.0",
            "population.max_coordination",
        ),
        (
            "every = 20",
            "every = 20\nsplit_distance = 0.0",
            "population.split_distance",
        ),
        (
            "tracer_fraction = 0.1",
            "tracer_fraction = 0.0",
            "population.tracer_fraction",
        ),
        (
            "[population]",
            "[predictions]\nmodes = true\n[population]",
            "predictions",
        ),
        (
            "speed = 0.05",
            "speed = 0.05\nvelocity_alignment_time = 0.0",
            "dynamics.velocity_alignment_time",
        ),
    ];
    for (from, to, key) in cases {
        let text = DIVIDING.replace(from, to);
        let e = Scene::from_toml(&text, "bad.toml").unwrap_err().to_string();
        assert!(e.contains(key), "{to}: {e}");
    }
    let spv = "[model]\nkind = \"spv\"\ncells = 64\n";
    let text = DIVIDING.replace("[model]\nkind = \"soft_disks\"\nbox_side = 16.0\n", spv);
    let e = Scene::from_toml(&text, "spv.toml").unwrap_err().to_string();
    assert!(e.contains("population") && e.contains("soft_disks"), "{e}");
}
