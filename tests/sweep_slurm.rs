//! A sweep through a real Slurm (slurmctld and slurmd on this machine, started by
//! `.ci/slurm.sh`): submitted with `sweep submit --slurm`, one array task cancelled mid-run with
//! `scancel`, the unfinished run resubmitted, and the merged table equal bit for bit to the same
//! sweep run with `--local`. Needs Slurm: ignored by `cargo test` (shown as skipped there);
//! `.ci/slurm-test.sh` sets Slurm up and runs it with `--ignored`, where a missing Slurm fails it.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const SPEC: &str = r#"
name = "slurm-small"
retries = 1
[scene]
name = "slurm-small"
seed = 11
[scene.model]
kind = "soft_disks"
box_side = 30.0
[scene.dynamics]
effective_temperature = 1e-2
persistence_time = 1.0
transient = 1.0
duration = 2000.0
snapshot_interval = 0.5
[scene.observables]
self_intermediate_scattering = { max_lag = 50.0 }
mean_square_displacement = { max_lag = 50.0 }
[[axis]]
key = "dynamics.persistence_time"
values = [0.5, 2.0]
[[axis]]
key = "dynamics.effective_temperature"
values = [1e-2, 1e-1]
[merge]
columns = ["tau_alpha.value", "mean_square_velocity", "mean_square_velocity_se"]
"#;

fn swirl(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "swirl {args:?}: {text}");
    text
}

fn command(cmd: &str, args: &[&str]) -> String {
    let o = Command::new(cmd)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{cmd}: {e} (run .ci/slurm.sh)"));
    assert!(
        o.status.success(),
        "{cmd} {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Waits (up to `limit`) until `done()` holds, polling every half second.
fn wait(limit: Duration, what: &str, mut done: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !done() {
        assert!(t0.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn table(root: &Path, name: &str) -> Vec<u8> {
    std::fs::read(root.join(name)).unwrap()
}

#[test]
#[ignore = "needs Slurm (slurmctld, slurmd): run .ci/slurm-test.sh"]
fn a_sweep_through_slurm_with_a_cancelled_task_equals_the_local_sweep() {
    assert!(
        swirl::sweep::slurm::available(),
        "sbatch is not there: run .ci/slurm.sh"
    );
    let d = std::env::temp_dir().join(format!("swirl-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let spec = d.join("small.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let (s, local, cluster): (&str, PathBuf, PathBuf) =
        (spec.to_str().unwrap(), d.join("local"), d.join("slurm"));
    let c = cluster.to_str().unwrap();
    println!("{}", swirl(&["sweep", "plan", s, "--out", c]));
    let out = swirl(&[
        "sweep",
        "submit",
        s,
        "--out",
        c,
        "--slurm",
        "--time",
        "0-00:20:00",
    ]);
    println!("{out}");
    let job = out.split("as job ").nth(1).unwrap().trim().to_string();
    // Cancel task 0 once it has written a checkpoint (mid-run), before it finishes.
    let m = swirl::sweep::Manifest::read(&cluster).unwrap();
    let first = m.entries[0].out.clone();
    wait(
        Duration::from_secs(300),
        "task 0's first checkpoint",
        || first.join(".work/checkpoint.bin").exists(),
    );
    assert!(
        !first.join("done.json").exists(),
        "task 0 finished before it could be cancelled"
    );
    command("scancel", &[&format!("{job}_0")]);
    println!("scancel {job}_0 while it ran (checkpoint written, not finished)");
    wait(Duration::from_secs(300), "the other three tasks", || {
        let st = swirl(&["sweep", "status", s, "--out", c]);
        st.contains("3 of 4 done") && !st.contains("running") && !st.contains("pending")
    });
    let st = swirl(&["sweep", "status", s, "--out", c]);
    println!("{st}");
    // Cancelled after its checkpoint: interrupted and resumable; before it: missing.
    let expect = match first.join(".work/checkpoint.bin").exists() {
        true => "interrupted",
        false => "missing",
    };
    assert!(
        st.lines().next().unwrap().contains(expect),
        "run 0 should be {expect}: {st}"
    );
    println!("{}", swirl(&["sweep", "submit", s, "--out", c, "--slurm"]));
    wait(Duration::from_secs(300), "the resubmitted task", || {
        swirl(&["sweep", "status", s, "--out", c]).contains("4 of 4 done")
    });
    swirl(&["sweep", "merge", s, "--out", c]);
    // The resubmitted task resumed the cancelled run from its checkpoint.
    let res: serde_json::Value = serde_json::from_slice(&table(&first, "results.json")).unwrap();
    assert!(
        res["resumed_from_step"].as_u64().is_some_and(|s| s > 0),
        "run 0 did not resume"
    );
    println!("run 0 resumed from step {}", res["resumed_from_step"]);
    // The task logs: each array task ran through Slurm, task 0 twice (its second resumed).
    let mut logs: Vec<PathBuf> = std::fs::read_dir(cluster.join("slurm"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "log"))
        .collect();
    logs.sort();
    for l in &logs {
        println!(
            "{}: {}",
            l.display(),
            std::fs::read_to_string(l)
                .unwrap()
                .lines()
                .next()
                .unwrap_or("")
        );
    }
    assert_eq!(logs.len(), 5, "four tasks and the resubmitted one");
    // The same sweep here, and the two merged tables to the bit.
    swirl(&[
        "sweep",
        "run",
        s,
        "--out",
        local.to_str().unwrap(),
        "--local",
        "-j",
        "2",
    ]);
    swirl(&["sweep", "merge", s, "--out", local.to_str().unwrap()]);
    for name in ["runs.csv", "merged.csv"] {
        assert!(
            table(&cluster, name) == table(&local, name),
            "{name} differs between Slurm and --local"
        );
    }
    println!("runs.csv and merged.csv equal, bit for bit, through Slurm and --local");
    std::fs::remove_dir_all(&d).unwrap();
}
