//! The catalogue of known-bad physics (README, "Extreme scenes"): each ends early with a specific
//! error that says what to change.

use swirl::scene::{Scene, SceneError, run_scene};

fn scene(model: &str, dynamics: &str, predictions: &str) -> String {
    format!(
        r#"
name = "extreme"
seed = 1
[model]
kind = "soft_disks"
{model}
[dynamics]
speed = 0.01
duration = 20.0
snapshot_interval = 1.0
{dynamics}
[observables]
velocity_structure = {{ q_max = 1.0, blocks = 4 }}
[predictions]
{predictions}
"#
    )
}

fn outcome(text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("swirl-extreme-{}", std::process::id()));
    let r =
        Scene::from_toml(text, "extreme.toml").and_then(|s| run_scene(&s, &dir, &mut |_, _| {}));
    let _ = std::fs::remove_dir_all(&dir);
    match r {
        Ok(_) => "finished".to_string(),
        Err(e) => {
            // Never a file or syntax error: the scene itself is well-formed.
            assert!(!matches!(
                e,
                SceneError::Io { .. } | SceneError::Syntax { .. }
            ));
            e.to_string()
        }
    }
}

#[test]
fn known_bad_scenes_fail_early_and_clearly() {
    let cases = [
        (
            "box_side = 12.0",
            "persistence_time = 2.0\ndt = 0.5",
            "",
            "exceeds the stability bound",
        ),
        (
            "box_side = 12.0\nstiffness = 1e6",
            "persistence_time = 2.0",
            "",
            "use dt < 1.667e-7",
        ),
        (
            "box_side = 12.0\npacking_fraction = 0.3",
            "persistence_time = 2.0",
            "modes = true",
            "no rigid network",
        ),
        (
            "box_side = 12.0",
            "persistence_time = 0.0",
            "",
            "dynamics.persistence_time",
        ),
        (
            "box_side = 12.0",
            "persistence_time = 1e12",
            "",
            "dynamics.persistence_time",
        ),
        (
            "box_side = 1.7725",
            "persistence_time = 2.0",
            "",
            "model.box_side",
        ),
        ("box_side = 2.5066", "persistence_time = 2.0", "", "N ≥ 9"),
        (
            "box_side = 3.0700",
            "persistence_time = 2.0",
            "",
            "model.box_side",
        ),
    ];
    for (model, dynamics, predictions, expect) in cases {
        let msg = outcome(&scene(model, dynamics, predictions));
        assert!(msg.contains(expect), "{model} / {dynamics}: {msg}");
    }
}
