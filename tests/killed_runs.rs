//! A run killed with SIGKILL at a spread of moments, and restarted each time, ends with the same
//! bytes as an uninterrupted run; at no moment does a final output file exist in partial form.
//! The moments are the run's own (a step, a checkpoint, an output being written), reached through
//! the binary's test-only `SWIRL_PAUSE_AT`, so the outcome does not depend on the machine's speed.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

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
    launch(scene, out, None)
}

/// Starts the binary; with `pause`, it stops at that moment (`SWIRL_PAUSE_AT`, test-only) and
/// says so on stderr.
fn launch(scene: &Path, out: &Path, pause: Option<&str>) -> std::process::Child {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_swirl"));
    cmd.arg("run")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .env_remove("SWIRL_PAUSE_AT")
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    if let Some(moment) = pause {
        cmd.env("SWIRL_PAUSE_AT", moment).stderr(Stdio::piped());
    }
    cmd.spawn().expect("the swirl binary starts")
}

/// Runs until the binary pauses at `moment`, then sends SIGKILL. Returns whether it paused (a run
/// that ends first was not killed).
fn kill_at(scene: &Path, out: &Path, moment: &str) -> bool {
    let mut child = launch(scene, out, Some(moment));
    let stderr = BufReader::new(child.stderr.take().expect("piped"));
    let at = stderr
        .lines()
        .map_while(Result::ok)
        .find_map(|l| l.strip_prefix("swirl: paused at ").map(str::to_string));
    if at.is_some() {
        child.kill().expect("SIGKILL"); // SIGKILL on Unix
    }
    let status = child.wait().unwrap();
    match at {
        Some(at) => assert_eq!(at, moment, "paused at another moment"),
        None => assert!(status.success(), "the run failed before {moment}: {status}"),
    }
    if let Some(name) = moment.strip_prefix("write:") {
        // NAME.PID.K.tmp: unique to the process and the call.
        let pid = child.id();
        let tmp = std::fs::read_dir(out).unwrap().flatten().any(|e| {
            let n = e.file_name().into_string().unwrap();
            n.starts_with(&format!("{name}.{pid}.")) && n.ends_with(".tmp")
        });
        assert!(tmp, "{name} is written through a temporary");
    }
    status.code().is_none()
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
                let widths: Vec<usize> = text
                    .lines()
                    .filter(|l| !l.starts_with('#'))
                    .map(|l| l.split(',').count())
                    .collect();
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
    // Kill at a spread of moments, each reached by the run's own progress, not by a clock:
    // dt = 0.01, so the transient ends at step 1000, checkpoints fall every 1000 steps up to
    // 30 000 and the run ends at 31 000; each restart resumes from the last checkpoint.
    let moments = [
        "step:500",                     // before the first checkpoint (in the transient)
        "checkpoint:3000",              // right after a checkpoint
        "step:11234",                   // between checkpoints, snapshots part-buffered
        "step:30999",                   // after the last checkpoint, before the last snapshot
        "write:trajectory.xyz",         // an output's temporary written, not yet renamed
        "write:velocity_structure.csv", // the same, later in the writing
        "finished",                     // every output written
    ];
    let mut kills = 0;
    for moment in moments {
        kills += usize::from(kill_at(&scene, &killed, moment));
        check_complete(&killed);
    }
    assert_eq!(kills, moments.len(), "every moment is reached and killed");
    assert!(run(&scene, &killed).wait().unwrap().success());
    check_complete(&killed);
    let last: serde_json::Value =
        serde_json::from_slice(&std::fs::read(killed.join("results.json")).unwrap()).unwrap();
    assert_eq!(
        last["resumed_from_step"], 30_000,
        "the last run resumes from the last checkpoint"
    );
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
            .stdout(Stdio::null())
            .stderr(Stdio::null())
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

/// `F_s` at short lags (measured while stepping, their sums kept beside each checkpoint): killed
/// at a checkpoint, and between two snapshots with lags pending, then resumed, the same bytes
/// as an uninterrupted run.
#[test]
fn a_killed_run_resumes_to_the_same_short_lags() {
    let base = std::env::temp_dir().join(format!("swirl-killed-short-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let scene = base.join("short.toml");
    std::fs::write(
        &scene,
        r#"
name = "short-lags-killed"
seed = 5
[model]
kind = "soft_disks"
box_side = 12.0
[dynamics]
effective_temperature = 0.5
persistence_time = 1.0
dt = 0.01
transient = 2.0
duration = 20.0
snapshot_interval = 1.0
checkpoint_interval = 5.0
[observables]
self_intermediate_scattering = { max_lag = 5.0, blocks = 4, short_lags = { first = 0.01, per_decade = 4 } }
"#,
    )
    .unwrap();
    let csv = "self_intermediate_scattering.csv";
    assert!(run(&scene, &base.join("whole")).wait().unwrap().success());
    let whole = std::fs::read(base.join("whole").join(csv)).unwrap();
    // Checkpoints every 500 steps after the transient's 200: killed right after the one of
    // step 1000, and at step 1530 (after the one of 1500, lags of the snapshot at 1500 pending).
    for moment in ["checkpoint:1000", "step:1530"] {
        let out = base.join(moment.replace(':', "-"));
        assert!(
            kill_at(&scene, &out, moment),
            "{moment} is reached and killed"
        );
        assert!(run(&scene, &out).wait().unwrap().success());
        let resumed = std::fs::read(out.join(csv)).unwrap();
        assert!(resumed == whole, "{moment}: the resumed F_s differs");
        let res: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
        assert!(res["resumed_from_step"].is_u64(), "{moment}: {res}");
    }
    std::fs::remove_dir_all(&base).unwrap();
}
