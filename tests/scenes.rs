//! Scenes end to end: parsing errors that name the key, byte-identical reruns, a run interrupted
//! and resumed giving the same bits, and a soft-disk scene whose simulated G(q) agrees with the
//! mode prediction within 3 standard errors.

use std::path::PathBuf;

use swirl::scene::{Observable, Prediction, Scene, SceneError, run_scene, step_cost};

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-scene-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

const SMALL: &str = r#"
name = "small"
seed = 9
[model]
kind = "soft_disks"
box_side = 16.0
[dynamics]
effective_temperature = 1e-3
persistence_time = 2.0
dt = 0.01
transient = 5.0
duration = 40.0
snapshot_interval = 0.5
checkpoint_interval = 4.0
[observables]
velocity_structure = { q_max = 2.0, blocks = 4 }
velocity_correlation = { r_max = 6.0, bin_width = 0.5, blocks = 4 }
velocity_autocorrelation = { max_lag = 5.0 }
mean_square_displacement = { max_lag = 10.0 }
self_intermediate_scattering = { max_lag = 10.0 }
speed_distribution = { bins = 20 }
trajectory = { every = 10 }
[predictions]
modes = true
moduli = true
"#;

#[test]
fn errors_name_the_key_and_the_range() {
    let cases = [
        (SMALL.replace("dt = 0.01", "dt = -0.01"), "dynamics.dt"),
        (
            SMALL.replace("box_side = 16.0", "box_side = 16.0\ncells = 5"),
            "model.cells",
        ),
        (SMALL.replace("seed = 9", "seed = 9\ncolour = 3"), "colour"),
        (
            SMALL.replace("blocks = 4 }\nvelocity_c", "blocks = 1 }\nvelocity_c"),
            "velocity_structure.blocks",
        ),
        (
            SMALL.replace(
                "effective_temperature = 1e-3",
                "effective_temperature = 1e-3\nspeed = 1.0",
            ),
            "dynamics.speed",
        ),
        (
            SMALL.replace("snapshot_interval = 0.5", "snapshot_interval = 0.005"),
            "dynamics.snapshot_interval",
        ),
        (
            SMALL.replace("r_max = 6.0", "r_max = nan"),
            "velocity_correlation.r_max",
        ),
        (
            SMALL.replace("kind = \"soft_disks\"", "kind = \"foam\""),
            "foam",
        ),
        (
            SMALL.replace(
                "{ max_lag = 5.0 }",
                "{ max_lag = 5.0, remove_drift = false }",
            ),
            "velocity_autocorrelation.remove_drift",
        ),
        (
            SMALL.replace(
                "mean_square_displacement = { max_lag = 10.0 }",
                "mean_square_displacement = { max_lag = 10.0, shell_width = 0.5 }",
            ),
            "mean_square_displacement.shell_width",
        ),
        (
            SMALL.replace(
                "mean_square_displacement = { max_lag = 10.0 }",
                "mean_square_displacement = { max_lag = 10.0, blocks = 1 }",
            ),
            "mean_square_displacement.blocks",
        ),
        // 80 snapshots, lag 60, blocks of 27 origins: one block left at the largest lag.
        (
            SMALL.replace(
                "self_intermediate_scattering = { max_lag = 10.0 }",
                "self_intermediate_scattering = { max_lag = 30.0, blocks = 3 }",
            ),
            "self_intermediate_scattering.blocks",
        ),
        (
            SMALL.replace(
                "q_max = 2.0, blocks = 4",
                "q_max = 2.0, blocks = 4, interior = 0.5",
            ),
            "velocity_structure.interior",
        ),
        (
            OPEN.replace("q_max = 2.0", "q_max = 2.0, interior = 1.5"),
            "velocity_structure.interior",
        ),
        (
            OPEN.replace("modes = true", "modes = true\nmoduli = true"),
            "moduli",
        ),
        (
            OPEN.replace("cells = 120", "cells = 5000"),
            "predictions.modes",
        ),
    ];
    for (text, key) in cases {
        let e = Scene::from_toml(&text, "s.toml").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(key), "{key}: {msg}");
        assert!(msg.starts_with("s.toml"), "{msg}");
        assert!(matches!(
            e,
            SceneError::Value { .. } | SceneError::Syntax { .. }
        ));
    }
}

#[test]
fn reruns_and_resumed_runs_give_the_same_bytes() {
    let scene = Scene::from_toml(SMALL, "small.toml").unwrap();
    let (a, b, c) = (dir("a"), dir("b"), dir("c"));
    run_scene(&scene, &a, &mut |_, _| {}).unwrap();
    run_scene(&scene, &b, &mut |_, _| {}).unwrap();
    // Interrupt a third run part-way (after several checkpoints), then resume it.
    let interrupted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_scene(&scene, &c, &mut |done, _| {
            if done >= 2600 {
                panic!("simulated crash");
            }
        })
    }));
    assert!(interrupted.is_err());
    assert!(
        !c.join("results.json").exists(),
        "no result before the run finished"
    );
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
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between reruns"
        );
        assert_eq!(
            x,
            std::fs::read(c.join(f)).unwrap(),
            "{f} differs after resuming"
        );
    }
    // results.json records whether the run resumed; everything else matches.
    let strip = |p: &PathBuf| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(p.join("results.json")).unwrap()).unwrap();
        v["resumed_from_step"] = serde_json::Value::Null;
        v
    };
    assert_eq!(strip(&a), strip(&c));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn soft_disk_scene_g_agrees_with_the_modes() {
    // 286 disks at T_eff = 5e-5 (linear regime), τ = 20: 200 τ measured.
    let text = r#"
        name = "three-ways"
        seed = 21
        [model]
        kind = "soft_disks"
        box_side = 30.0
        relax_tolerance = 1e-12
        [dynamics]
        effective_temperature = 5e-5
        persistence_time = 20.0
        transient = 400.0
        duration = 4000.0
        snapshot_interval = 1.0
        [observables]
        velocity_structure = { q_max = 1.2, blocks = 40 }
        [predictions]
        modes = true
        continuum = true
    "#;
    let scene = Scene::from_toml(text, "three-ways.toml").unwrap();
    let d = dir("three-ways");
    let res = run_scene(&scene, &d, &mut |_, _| {}).unwrap();
    let g = res.curve(Observable::VelocityStructure).unwrap();
    let modes = g.prediction(Prediction::Modes).unwrap();
    for (k, m) in modes.iter().enumerate() {
        let z = (g.y[k] - m) / g.se[k];
        assert!(
            z.abs() < 3.0,
            "shell {k} (q = {}): {} vs modes {m} (z = {z})",
            g.x[k],
            g.y[k],
        );
    }
    assert!(res.moduli.is_some());
    std::fs::remove_dir_all(d).unwrap();
}

/// An open SPV sheet of 120 cells with its passive ring, in the linear regime.
const OPEN: &str = r#"
name = "open-sheet"
seed = 4
[model]
kind = "spv"
cells = 120
shape_index = 3.6
boundary = "open"
[dynamics]
effective_temperature = 5e-6
persistence_time = 20.0
dt = 0.01
transient = 100.0
duration = 2000.0
snapshot_interval = 2.0
[observables]
velocity_structure = { q_max = 2.0 }
[predictions]
modes = true
"#;

#[test]
fn open_sheet_g_agrees_with_the_modes_on_the_same_cells() {
    // G(q) over the sheet's cells at the wave vectors of the box that holds it, against the
    // dense modes of the sheet with its passive ring (physics §4): 100 τ measured.
    let scene = Scene::from_toml(OPEN, "open.toml").unwrap();
    let d = dir("open-sheet");
    let res = run_scene(&scene, &d, &mut |_, _| {}).unwrap();
    let g = res.curve(Observable::VelocityStructure).unwrap();
    let modes = g.prediction(Prediction::Modes).unwrap();
    assert!(
        g.notes
            .iter()
            .any(|n| n.contains("120 cells of the Fourier window"))
    );
    assert!(g.x.len() >= 5, "{} shells", g.x.len());
    for (k, m) in modes.iter().enumerate() {
        let z = (g.y[k] - m) / g.se[k];
        assert!(
            z.abs() < 3.0,
            "shell {k} (q = {}): {} vs {m} (z = {z})",
            g.x[k],
            g.y[k]
        );
    }
    let predicted = res.modes_mean_square_velocity.unwrap();
    let z = (res.mean_square_velocity - predicted) / res.mean_square_velocity_se;
    assert!(
        z.abs() < 3.0,
        "<v²> {} vs {predicted}",
        res.mean_square_velocity
    );
    std::fs::remove_dir_all(d).unwrap();
}

/// The cost said before a run: every step of the run counted, the packing's particles stepped.
#[test]
fn the_step_cost_counts_the_runs_steps() {
    let scene = Scene::from_toml(SMALL, "small.toml").unwrap();
    let c = step_cost(&scene, 20).unwrap();
    // (transient 5 + duration 40) / dt 0.01, in whole snapshot intervals of 0.5.
    assert_eq!(c.steps, 4500);
    assert_eq!(scene.steps(), 4500);
    // φ = 1 in a 16 × 16 box: N = round(256/π) = 81 disks.
    assert_eq!(c.particles, 81);
    assert!(c.seconds_per_step > 0.0 && c.seconds_per_step < 1.0);
    assert!((c.seconds() - 4500.0 * c.seconds_per_step).abs() < 1e-12);
}

/// Every built-in scene in `scenes/` parses and passes its range checks.
#[test]
fn built_in_scenes_are_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            let name = path.display().to_string();
            if swirl::scene::is_piv_scene(&text) {
                swirl::scene::PivScene::from_toml(&text, &name).unwrap();
            } else {
                Scene::from_toml(&text, &name).unwrap();
            }
            count += 1;
        }
    }
    assert!(count >= 6, "{count} scenes");
}

/// The CSV's data rows (after the `# ` notes and the header) as numbers, and the header.
fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The outputs say what they measured: F_s's lattice shell (counted here by brute force), the
/// G(q) shells' centres and vector counts, C_vv's every bin with its pair count, the MSD exactly
/// 0 at lag 0; and the streamed time correlations equal the in-memory ones computed from the
/// run's own snapshot file, bit for bit.
#[test]
fn outputs_state_their_conventions() {
    use swirl::analysis::{
        Displacements, Lags, Snapshot, TrajectoryObservable, VelocityAutocorrelation,
    };
    let scene = Scene::from_toml(SMALL, "small.toml").unwrap();
    let out = dir("conventions");
    let res = run_scene(&scene, &out, &mut |_, _| {}).unwrap();
    let tau = std::f64::consts::TAU;
    // F_s: the half-plane lattice vectors of the 16 × 16 box with | |q| − 2π | < π/16.
    let dq = tau / 16.0;
    let mut in_shell = 0;
    for n in 0..=20i32 {
        for m in -20i32..=20 {
            let k = dq * ((m * m + n * n) as f64).sqrt();
            if (n > 0 || m > 0) && k >= tau - dq / 2.0 && k < tau + dq / 2.0 {
                in_shell += 1;
            }
        }
    }
    // 40 time units at τ = 2: 20 persistence times, long enough for the orientations; but the
    // relaxed packing's slowest mode takes ζ/λ_min, and 40 is less than three of those.
    assert_eq!(res.stationarity.persistence_times, 20.0);
    let slowest = res.stationarity.slowest_mode_time.unwrap();
    assert!(
        3.0 * slowest > 40.0 && !res.stationarity.stationary,
        "ζ/λ_min = {slowest}"
    );
    let short = Scene::from_toml(
        &SMALL.replace("duration = 40.0", "duration = 15.0"),
        "s.toml",
    )
    .unwrap()
    .stationarity();
    assert!(!short.stationary && short.persistence_times == 7.5);
    assert!(short.reason.unwrap().contains("at least 2e1"));
    let a = res.tau_alpha.unwrap();
    assert!(a.drift_removed);
    assert_eq!(a.wave_vectors.q, tau);
    assert_eq!(a.wave_vectors.shell_width, Some(dq));
    assert_eq!(a.wave_vectors.in_shell, in_shell);
    assert_eq!(a.wave_vectors.vectors, in_shell.min(32));
    // G(q): shells centred on (s + 1)·2π/16 and holding every half-plane vector with |q| ≤ 2.
    let (header, g) = csv(&out.join("velocity_structure.csv"));
    assert_eq!(header[3..5], ["shell_centre", "vectors"]);
    for (s, row) in g.iter().enumerate() {
        assert_eq!(row[3], (s + 1) as f64 * dq);
    }
    let all = (0..=20i32)
        .flat_map(|n| (-20i32..=20).map(move |m| (m, n)))
        .filter(|&(m, n)| (n > 0 || m > 0) && dq * ((m * m + n * n) as f64).sqrt() <= 2.0)
        .count();
    assert_eq!(g.iter().map(|r| r[4]).sum::<f64>(), all as f64);
    // C_vv: all 12 bins up to r_max = 6, the empty ones (closer than disks come) with 0 pairs.
    let (header, c) = csv(&out.join("velocity_correlation.csv"));
    assert_eq!(
        header[3..7],
        ["normalised", "normalised_standard_error", "pairs", "blocks"]
    );
    assert_eq!(c.len(), 12);
    assert_eq!(c[0][5], 0.0, "no pair within 0.5");
    assert!(c[0][1].is_nan());
    assert!(c.iter().all(|r| (r[5] == 0.0) == r[1].is_nan()));
    // MSD: exactly 0 at lag 0, and every time correlation with its block column.
    let (_, msd) = csv(&out.join("mean_square_displacement.csv"));
    assert_eq!((msd[0][1], msd[0][2]), (0.0, 0.0));
    assert_eq!(msd[0][3], 10.0);
    let (_, fs) = csv(&out.join("self_intermediate_scattering.csv"));
    assert_eq!(fs[0][1], 1.0);
    // The notes state the shell, the drift, the lag's unit step and the time origin.
    let notes = std::fs::read_to_string(out.join("self_intermediate_scattering.csv")).unwrap();
    for want in [
        format!("{} of the {in_shell} lattice vectors", in_shell.min(32)),
        "drift removed".to_string(),
        "snapshot interval 0.5".to_string(),
        format!("the first at time {} from step 0", res.first_snapshot_time),
    ] {
        assert!(
            notes
                .lines()
                .any(|l| l.starts_with('#') && l.contains(&want)),
            "{want}"
        );
    }
    assert_eq!(
        res.first_snapshot_time, 5.5,
        "the first snapshot after the transient of 5"
    );

    // The same correlations in memory from the run's snapshot file.
    let n = res.particles;
    let mut frames = swirl::scene::FrameStore::resume(
        &out.join(".work/frames.bin"),
        n,
        scene.observables.trajectory.is_some(),
        res.snapshots,
    )
    .unwrap();
    let b = swirl::geometry::PeriodicBox::square(16.0).unwrap();
    let mut disp = Displacements::new(Some(b));
    let mut acf = VelocityAutocorrelation::new();
    frames
        .for_each(|_, p, v, _| {
            disp.accumulate(&Snapshot::new(p, v)).unwrap();
            acf.accumulate(&Snapshot::new(p, v)).unwrap();
            Ok(())
        })
        .unwrap();
    let msd = disp.mean_square_displacement(Lags::new(20, 0.5)).unwrap();
    let auto = acf.result(Lags::new(10, 0.5)).unwrap();
    let curve = |o| res.curve(o).unwrap();
    assert_eq!(curve(Observable::MeanSquareDisplacement).y, msd.value);
    assert_eq!(
        curve(Observable::MeanSquareDisplacement).se,
        msd.standard_error
    );
    assert_eq!(curve(Observable::VelocityAutocorrelation).y, auto.value);
    std::fs::remove_dir_all(out).unwrap();
}
