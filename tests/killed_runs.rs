//! A run killed with SIGKILL at arbitrary moments, and restarted each time, ends with the same
//! bytes as an uninterrupted run; at no moment does a final output file exist in partial form.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const SCENE: &str = r#"
name = "killed"
seed = 13
[model]
kind = "soft_disks"
box_side = 24.0
[dynamics]
effective_temperature = 1e-3
persistence_time = 2.0
transient = 10.0
duration = 300.0
snapshot_interval = 0.5
checkpoint_interval = 10.0
[observables]
velocity_structure = { q_max = 2.0, blocks = 10 }
velocity_correlation = { r_max = 8.0, bin_width = 0.5, blocks = 10 }
velocity_autocorrelation = { max_lag = 20.0 }
trajectory = { every = 50 }
"#;

const OUTPUTS: [&str; 5] = [
    "results.json",
    "velocity_structure.csv",
    "velocity_correlation.csv",
    "velocity_autocorrelation.csv",
    "trajectory.xyz",
];

fn run(scene: &Path, out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_swirl"))
        .arg("run")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the swirl binary starts")
}

/// Every final output present is complete: JSON parses, CSV and XYZ end with a newline and have
/// rows of equal width.
fn check_complete(out: &Path) {
    for f in OUTPUTS {
        let p = out.join(f);
        let Ok(bytes) = std::fs::read(&p) else {
            continue;
        };
        let text = String::from_utf8(bytes).expect("utf-8");
        if f.ends_with(".json") {
            serde_json::from_str::<serde_json::Value>(&text).expect("complete JSON");
        } else {
            assert!(text.ends_with('\n'), "{f} ends mid-line");
            if f.ends_with(".csv") {
                let widths: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
                assert!(
                    widths.windows(2).all(|w| w[0] == w[1]),
                    "{f} has ragged rows"
                );
            }
        }
    }
}

fn results(out: &Path) -> Vec<Vec<u8>> {
    let mut v: Vec<Vec<u8>> = OUTPUTS[1..]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    json["resumed_from_step"] = serde_json::Value::Null;
    v.push(json.to_string().into_bytes());
    v
}

#[test]
fn sigkill_and_restart_give_the_uninterrupted_bits() {
    let base = std::env::temp_dir().join(format!("swirl-killed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let scene = base.join("killed.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let (clean, killed): (PathBuf, PathBuf) = (base.join("clean"), base.join("killed"));
    assert!(run(&scene, &clean).wait().unwrap().success());
    let reference = results(&clean);
    // Kill at a spread of moments (deterministic "random" delays), checking the outputs each time.
    let mut kills = 0;
    for delay_ms in [150u64, 420, 90, 700, 260, 530, 1100] {
        let mut child = run(&scene, &killed);
        std::thread::sleep(Duration::from_millis(delay_ms));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL on Unix
            kills += 1;
        }
        child.wait().unwrap();
        check_complete(&killed);
    }
    assert!(
        kills >= 3,
        "the run finished before it could be killed ({kills} kills)"
    );
    assert!(run(&scene, &killed).wait().unwrap().success());
    check_complete(&killed);
    assert_eq!(
        results(&killed),
        reference,
        "resumed results differ from the clean run"
    );
    std::fs::remove_dir_all(&base).unwrap();
}

/// A scene large enough for the parallel paths (2.1·10⁴ disks), run by the binary with
/// `RAYON_NUM_THREADS` = 1 and 2: byte-identical result files.
#[test]
fn one_and_two_threads_write_the_same_bytes() {
    let base = std::env::temp_dir().join(format!("swirl-threads-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let scene = base.join("threads.toml");
    std::fs::write(
        &scene,
        r#"
name = "threads"
seed = 3
[model]
kind = "soft_disks"
box_side = 363.0
packing_fraction = 0.5
relax_tolerance = 1e-6
[dynamics]
speed = 0.05
persistence_time = 2.0
duration = 2.0
snapshot_interval = 0.5
[observables]
velocity_structure = { q_max = 0.2, blocks = 2 }
speed_distribution = { bins = 20 }
"#,
    )
    .unwrap();
    let run_with = |threads: &str| {
        let out = base.join(format!("out-{threads}"));
        let ok = Command::new(env!("CARGO_BIN_EXE_swirl"))
            .arg("run")
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .env("RAYON_NUM_THREADS", threads)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap()
            .success();
        assert!(ok, "run on {threads} thread(s) failed");
        [
            "results.json",
            "velocity_structure.csv",
            "speed_distribution.csv",
        ]
        .map(|f| std::fs::read(out.join(f)).unwrap())
    };
    let (one, two) = (run_with("1"), run_with("2"));
    let particles: serde_json::Value = serde_json::from_slice(&one[0]).unwrap();
    assert!(particles["particles"].as_u64().unwrap() >= 20_000);
    assert_eq!(one, two, "result files differ between 1 and 2 threads");
    std::fs::remove_dir_all(&base).unwrap();
}
