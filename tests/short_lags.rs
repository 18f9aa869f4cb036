//! `F_s` at lags below the snapshot interval (`short_lags`): against the same average computed by
//! brute force from a trajectory of every step of the same run (a run killed and resumed is in
//! tests/killed_runs.rs).

use std::path::{Path, PathBuf};

use swirl::analysis::wave_shell;
use swirl::geometry::{PeriodicBox, Vec2};
use swirl::io::xyz::read_xyz_frames;
use swirl::scene::{Scene, run_scene};

const BOX: f64 = 12.0;

/// A small liquid: F_s(2π/σ̄) falls below ½ within the first snapshot interval of 1.
fn scene(snapshot: f64, observables: &str) -> String {
    format!(
        r#"
name = "short-lags"
seed = 5
[model]
kind = "soft_disks"
box_side = {BOX}
[dynamics]
effective_temperature = 0.5
persistence_time = 1.0
dt = 0.01
transient = 2.0
duration = 20.0
snapshot_interval = {snapshot}
checkpoint_interval = 5.0
[observables]
{observables}
"#
    )
}

const FS: &str = "self_intermediate_scattering = { max_lag = 5.0, blocks = 4, \
                  short_lags = { first = 0.01, per_decade = 4 } }\n";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-short-lags-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `(t, F_s, SE)` rows of an `F_s` CSV.
fn rows(csv: &Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// The minimum-image displacement in the box.
fn image(d: Vec2) -> Vec2 {
    d.map(|x| x - BOX * (x / BOX).round())
}

#[test]
fn short_lags_equal_the_brute_force_average_over_the_snapshot_origins() {
    let d = dir("brute");
    // The same run twice: short lags with snapshots every 1, and every step as a trajectory.
    let a = Scene::from_toml(&scene(1.0, FS), "a.toml").unwrap();
    let ra = run_scene(&a, &d.join("a"), &mut |_, _| {}).unwrap();
    let b_obs = "trajectory = { every = 1 }\n";
    let b = Scene::from_toml(&scene(0.01, b_obs), "b.toml").unwrap();
    run_scene(&b, &d.join("b"), &mut |_, _| {}).unwrap();
    let frames = read_xyz_frames(&d.join("b/trajectory.xyz")).unwrap();
    assert_eq!(frames.len(), 2000);
    // Snapshot j of the short-lag run is step 200 + 100(j + 1): frame 100(j + 1) − 1 here.
    let lags: [usize; 8] = [1, 2, 3, 6, 10, 18, 32, 56];
    let alpha = ra.tau_alpha.unwrap();
    let w = alpha.wave_vectors;
    let domain = PeriodicBox::square(BOX).unwrap();
    let q = wave_shell(&domain, w.q, w.shell_width.unwrap(), 32)
        .unwrap()
        .vectors;
    assert_eq!(q.len(), w.vectors);
    let snapshots = 20;
    let mut per_origin = vec![[0.0; 8]; snapshots - 1];
    for (j, row) in per_origin.iter_mut().enumerate() {
        let f0 = &frames[100 * (j + 1) - 1].positions;
        for (k, &l) in lags.iter().enumerate() {
            let f = &frames[100 * (j + 1) - 1 + l].positions;
            let disp: Vec<Vec2> = f.iter().zip(f0).map(|(r, r0)| image(r - r0)).collect();
            let mean = disp.iter().sum::<Vec2>() / disp.len() as f64;
            let sum: f64 = disp
                .iter()
                .map(|u| q.iter().map(|k| k.dot(&(u - mean)).cos()).sum::<f64>())
                .sum();
            row[k] = sum / (disp.len() * q.len()) as f64;
        }
    }
    let got = rows(&d.join("a/self_intermediate_scattering.csv"));
    assert_eq!(got[0], [0.0, 1.0, 0.0]);
    // Blocks of ⌈20/4⌉ = 5 snapshots: origins 0–4, 5–9, 10–14, 15–18.
    let blocks = [0..5, 5..10, 10..15, 15..19];
    for (k, &l) in lags.iter().enumerate() {
        let [t, value, se] = got[k + 1];
        assert_eq!(t, l as f64 * 0.01);
        let mean = per_origin.iter().map(|r| r[k]).sum::<f64>() / 19.0;
        assert!(
            (value - mean).abs() < 1e-12,
            "lag {l}: {value} against {mean}"
        );
        let var: f64 = blocks
            .iter()
            .map(|b| {
                let x = per_origin[b.clone()].iter().map(|r| r[k]).sum::<f64>() / b.len() as f64;
                (b.len() as f64 / 19.0 * (x - mean)).powi(2)
            })
            .sum();
        let want = (var * 4.0 / 3.0).sqrt();
        assert!(
            (se - want).abs() < 1e-12 * want.max(1e-3),
            "SE at lag {l}: {se} against {want}"
        );
    }
    // Then the snapshot lags 1, 2, … as before; τ_α from the whole curve, bracketed.
    assert_eq!(got[9][0], 1.0);
    let first = got
        .iter()
        .position(|r| r[1] < 0.5)
        .expect("the liquid relaxes");
    assert!(
        first > 1 && first < 9,
        "τ_α falls within the short lags here"
    );
    assert_eq!(alpha.value, got[first][0]);
    assert_eq!(alpha.last_above, Some(got[first - 1][0]));
    assert!(!alpha.upper_bound_only());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn without_short_lags_a_first_lag_crossing_is_only_an_upper_bound() {
    let d = dir("bound");
    let fs = "self_intermediate_scattering = { max_lag = 5.0, blocks = 4 }\n";
    let s = Scene::from_toml(&scene(1.0, fs), "bound.toml").unwrap();
    let r = run_scene(&s, &d, &mut |_, _| {}).unwrap();
    let got = rows(&d.join("self_intermediate_scattering.csv"));
    assert!(got[1][1] < 0.5, "F_s(1) = {} is below ½ already", got[1][1]);
    let a = r.tau_alpha.unwrap();
    assert_eq!((a.value, a.last_above), (1.0, Some(0.0)));
    assert!(a.upper_bound_only());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_short_lags_are_refused_by_key() {
    for (fs, key) in [
        (
            "self_intermediate_scattering = { short_lags = { first = 0.001 } }",
            "short_lags.first",
        ),
        (
            "self_intermediate_scattering = { short_lags = { first = 1.0 } }",
            "short_lags.first",
        ),
        (
            "self_intermediate_scattering = { short_lags = { first = 0.1, per_decade = 0 } }",
            "short_lags.per_decade",
        ),
        (
            "mean_square_displacement = { short_lags = { first = 0.1 } }",
            "mean_square_displacement.short_lags",
        ),
    ] {
        let e = Scene::from_toml(&scene(1.0, fs), "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{fs}: {e}");
    }
}
