//! The sweep engine: specs refused by key, the plan's product and hashes, and `sweep run
//! --local` killed (SIGKILL) at several moments and resumed, with a run that fails on purpose:
//! the merged table equals the uninterrupted one bit for bit and the failed run is reported.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use swirl::scene::Scene;
use swirl::sweep::{SweepSpec, plan};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Four runs of small soft-disk scenes (τ × T_eff) and, with `fail`, a fifth value of τ whose
/// runs fail at their start (dt = 0.25 is beyond the stability bound 2ζ/λ_max).
fn spec(fail: bool) -> String {
    let extra = if fail {
        ", { value = 2.0, label = \"unstable\", set = { \"dynamics.dt\" = 0.25 } }"
    } else {
        ""
    };
    format!(
        "name = \"small\"\nretries = 1\n[scene]\nname = \"small\"\nseed = 4\n[scene.model]\n\
         kind = \"soft_disks\"\nbox_side = 10.0\n[scene.dynamics]\neffective_temperature = 1e-2\n\
         persistence_time = 1.0\ntransient = 1.0\nduration = 20.0\nsnapshot_interval = 0.5\n\
         [scene.observables]\nself_intermediate_scattering = {{ max_lag = 5.0 }}\n\
         mean_square_displacement = {{ max_lag = 5.0 }}\n\
         [[axis]]\nkey = \"dynamics.persistence_time\"\nvalues = [0.5, 2.0{extra}]\n\
         [[axis]]\nkey = \"dynamics.effective_temperature\"\nvalues = [1e-2, 1e-1]\n\
         [merge]\ncolumns = [\"tau_alpha.value\", \"tau_alpha.reached\", \"mean_square_velocity\", \
         \"mean_square_velocity_se\"]\n"
    )
}

fn refused(text: &str) -> String {
    SweepSpec::from_toml(text, Path::new("s.toml"))
        .unwrap_err()
        .to_string()
}

#[test]
fn specs_are_refused_by_key_and_planned_as_their_product() {
    let good = spec(false);
    for (bad, key) in [
        (
            good.replace("retries = 1", "retries = 1\ncolour = 3"),
            "colour",
        ),
        (
            good.replace(
                "values = [1e-2, 1e-1]",
                "range = { from = 1e-2, to = 1e-1, points = 1 }",
            ),
            "axis[1].range.points",
        ),
        (
            good.replace(
                "values = [1e-2, 1e-1]",
                "range = { from = 0.0, to = 1e-1, points = 3, scale = \"log\" }",
            ),
            "axis[1].range.from",
        ),
        (
            good.replace("values = [1e-2, 1e-1]", "values = []"),
            "axis[1].values",
        ),
        (
            good.replace("retries = 1", "retries = 1\nseeds = []"),
            "seeds",
        ),
        (good.replace("[scene]\nname", "[nothing]\nname"), "base"),
        // One key on two axes, or `seed` as an axis beside `seeds`: one would override the other.
        (
            good.replace(
                "dynamics.effective_temperature",
                "dynamics.persistence_time",
            ),
            "set by axis[0] too",
        ),
        (
            good.replace(
                "dynamics.effective_temperature\"\nvalues = [1e-2, 1e-1]",
                "seed\"\nvalues = [1, 2]",
            )
            .replace("retries = 1", "retries = 1\nseeds = [3]"),
            "'seed' is an axis and `seeds` are given",
        ),
        // Two axes of 10⁵ points: 10¹⁰ runs, above the cap of 10⁵.
        (
            good.replace(
                "values = [0.5, 2.0]",
                "range = { from = 0.5, to = 2.0, points = 100000 }",
            )
            .replace(
                "values = [1e-2, 1e-1]",
                "range = { from = 1e-2, to = 1e-1, points = 100000 }",
            ),
            "1.000e10 runs, more than the 100000",
        ),
    ] {
        let e = refused(&bad);
        assert!(
            e.contains(&format!("`{key}`")) || e.contains(key),
            "{key}: {e}"
        );
    }
    // A swept key the scene does not know is refused when planned, naming the run and the key.
    let unknown = good.replace("dynamics.effective_temperature", "dynamics.temperature");
    let s = SweepSpec::from_toml(&unknown, Path::new("s.toml")).unwrap();
    let e = plan(&s, Path::new("/tmp/unused"), 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("run 0") && e.contains("temperature"), "{e}");
    // The product, the last axis fastest, each scene with its values, distinct hashes.
    let s = SweepSpec::from_toml(
        &good.replace("retries = 1", "retries = 1\nseeds = [7, 8]"),
        Path::new("s.toml"),
    )
    .unwrap();
    let m = plan(&s, Path::new("/tmp/unused"), 0).unwrap();
    assert_eq!(m.entries.len(), 8);
    let scenes: Vec<Scene> = m
        .entries
        .iter()
        .map(|e| Scene::from_toml(&e.scene, "e").unwrap())
        .collect();
    let got: Vec<(f64, f64, u64)> = scenes
        .iter()
        .map(|s| {
            (
                s.dynamics.persistence_time,
                s.dynamics.effective_temperature.unwrap(),
                s.seed,
            )
        })
        .collect();
    assert_eq!(got[..3], [(0.5, 1e-2, 7), (0.5, 1e-2, 8), (0.5, 1e-1, 7)]);
    assert_eq!(got[7], (2.0, 1e-1, 8));
    let mut hashes: Vec<&str> = m.entries.iter().map(|e| e.hash.as_str()).collect();
    hashes.sort();
    hashes.dedup();
    assert_eq!(hashes.len(), 8);
    // A log range reads back as typed.
    let log = good.replace(
        "values = [1e-2, 1e-1]",
        "range = { from = 1e-3, to = 1e-1, points = 3, scale = \"log\" }",
    );
    let m = plan(
        &SweepSpec::from_toml(&log, Path::new("s.toml")).unwrap(),
        Path::new("/tmp/u"),
        0,
    )
    .unwrap();
    let t: Vec<f64> = m.entries[..3]
        .iter()
        .map(|e| {
            Scene::from_toml(&e.scene, "e")
                .unwrap()
                .dynamics
                .effective_temperature
                .unwrap()
        })
        .collect();
    assert_eq!(t, [1e-3, 1e-2, 1e-1]);
}

/// `swirl sweep ARGS…`; with `pause`, stops at that moment (the scenes' test-only
/// `SWIRL_PAUSE_AT`), is killed with SIGKILL, and says whether it paused.
fn swirl(args: &[&str], pause: Option<&str>) -> (bool, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_swirl"));
    cmd.arg("sweep").args(args).env_remove("SWIRL_PAUSE_AT");
    let Some(moment) = pause else {
        let o = cmd.output().unwrap();
        return (
            o.status.success(),
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
        );
    };
    let mut child = cmd
        .env("SWIRL_PAUSE_AT", moment)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let paused = BufReader::new(child.stderr.take().unwrap())
        .lines()
        .map_while(Result::ok)
        .any(|l| l.starts_with("swirl: paused at "));
    child.kill().unwrap(); // SIGKILL: no destructor runs, the lock file stays behind
    child.wait().unwrap();
    (paused, String::new())
}

fn files(root: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for name in ["runs.csv", "merged.csv"] {
        out.push((name.to_string(), std::fs::read(root.join(name)).unwrap()));
    }
    let mut runs: Vec<PathBuf> = std::fs::read_dir(root.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    runs.sort();
    for r in runs {
        if let Ok(b) = std::fs::read(r.join("results.json")) {
            let json: serde_json::Value = serde_json::from_slice(&b).unwrap();
            // Everything but the wall-clock seconds (not serialised) and resumed_from_step.
            let mut json = json;
            json.as_object_mut().unwrap().remove("resumed_from_step");
            out.push((r.display().to_string(), serde_json::to_vec(&json).unwrap()));
        }
    }
    out
}

#[test]
fn killed_sweeps_resume_to_the_uninterrupted_table_and_failures_are_reported() {
    let d = dir("kill");
    let spec_path = d.join("small.toml");
    std::fs::write(&spec_path, spec(true)).unwrap();
    let s = spec_path.to_str().unwrap();
    // Uninterrupted, two at a time.
    let (a, b) = (d.join("a"), d.join("b"));
    let (ok, out) = swirl(
        &["run", s, "--out", a.to_str().unwrap(), "--local", "-j", "2"],
        None,
    );
    assert!(!ok, "a failed run fails the sweep: {out}");
    assert!(out.contains("4 ran") && out.contains("2 failed"), "{out}");
    let (ok, out) = swirl(&["merge", s, "--out", a.to_str().unwrap()], None);
    assert!(
        ok && out.contains("INCOMPLETE") && out.contains("failed"),
        "{out}"
    );
    // Killed at four moments of its first runs, one at a time, then finished.
    let bs = b.to_str().unwrap();
    for moment in [
        "step:150",
        "checkpoint:600",
        "write:results.json",
        "finished",
    ] {
        let (paused, _) = swirl(&["run", s, "--out", bs, "--local", "-j", "1"], Some(moment));
        assert!(paused, "{moment}: the sweep did not reach the moment");
        if moment.starts_with("checkpoint") {
            // Killed after its checkpoint: interrupted and resumable, not missing.
            let (_, out) = swirl(&["status", s, "--out", bs], None);
            assert_eq!(out.matches(" interrupted ").count(), 1, "{out}");
        }
    }
    let (_, out) = swirl(&["status", s, "--out", bs], None);
    assert!(out.contains("missing") || out.contains("done"), "{out}");
    let (ok, out) = swirl(&["run", s, "--out", bs, "--local", "-j", "1"], None);
    assert!(!ok && out.contains("2 failed"), "{out}");
    assert!(swirl(&["merge", s, "--out", bs], None).0);
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.len(), fb.len());
    for ((na, xa), (_, xb)) in fa.iter().zip(&fb) {
        assert!(
            xa == xb,
            "{na} differs between the uninterrupted and the killed sweep"
        );
    }
    // The failed runs: listed in the table, their tries and error kept beside their outputs.
    let table = String::from_utf8(fb[0].1.clone()).unwrap();
    assert!(
        table.starts_with("# INCOMPLETE: 2 of 6 runs not finished"),
        "{table}"
    );
    assert_eq!(table.lines().filter(|l| l.contains(",failed,")).count(), 2);
    let m = swirl::sweep::Manifest::read(&b).unwrap();
    let bad = m
        .entries
        .iter()
        .find(|e| e.axes["dynamics.persistence_time"] == "unstable")
        .unwrap();
    let log = std::fs::read_to_string(bad.out.join("error.txt")).unwrap();
    assert!(
        log.contains("try 1:") && log.contains("try 2:") && log.contains("dt"),
        "{log}"
    );
    // A merged column no finished run has is refused by name, not filled with NaN.
    let mut absent = m.clone();
    absent.columns.push("no_such.value".into());
    let states = swirl::sweep::status(&absent, &|_| None);
    let e = swirl::sweep::merge(&absent, &states)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'no_such.value' is in no finished run"), "{e}");
    // Unless it is marked optional (`path?`): then a column of NaN, named without the mark.
    let mut optional = m.clone();
    optional.columns.push("no_such.value?".into());
    let states = swirl::sweep::status(&optional, &|_| None);
    let r = swirl::sweep::merge(&optional, &states).unwrap();
    assert!(r.runs.iter().all(|row| row.values.last().unwrap().is_nan()));
    let merged = std::fs::read_to_string(optional.root.join("merged.csv")).unwrap();
    assert!(
        merged.contains(",no_such.value,") && !merged.contains('?'),
        "{merged}"
    );
    // A second merge of finished runs reads, never reruns: the status says done for four.
    let (_, out) = swirl(&["status", s, "--out", bs], None);
    assert_eq!(out.matches(" done ").count(), 4, "{out}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Two `sweep run --local` started at once on a fresh folder (each plans and writes the
/// manifest through its own temporary): both finish, the runs split between them, and the
/// merged table equals that of one run alone.
#[test]
fn two_local_runs_at_once_share_a_fresh_folder() {
    let d = dir("twice");
    let spec_path = d.join("small.toml");
    std::fs::write(&spec_path, spec(false)).unwrap();
    let s = spec_path.to_str().unwrap();
    let (one, both) = (d.join("one"), d.join("both"));
    let b = both.to_str().unwrap();
    // Without a timing trial there is no estimate, and plan says so (not 0 core-hours).
    let (ok, out) = swirl(
        &[
            "plan",
            s,
            "--out",
            d.join("plan").to_str().unwrap(),
            "--trial",
            "0",
        ],
        None,
    );
    assert!(
        ok && out.contains("no cost estimate") && !out.contains("core-hours"),
        "{out}"
    );
    let start = || {
        Command::new(env!("CARGO_BIN_EXE_swirl"))
            .args(["sweep", "run", s, "--out", b, "--local"])
            .env_remove("SWIRL_PAUSE_AT")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (p, q) = (start(), start());
    for c in [p, q] {
        let o = c.wait_with_output().unwrap();
        let text =
            String::from_utf8_lossy(&o.stderr).into_owned() + &String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{text}");
    }
    let (ok, out) = swirl(&["run", s, "--out", one.to_str().unwrap(), "--local"], None);
    assert!(ok, "{out}");
    for root in [&one, &both] {
        assert!(swirl(&["merge", s, "--out", root.to_str().unwrap()], None).0);
    }
    let (fa, fb) = (files(&one), files(&both));
    assert_eq!(fa.len(), fb.len());
    for ((na, xa), (_, xb)) in fa.iter().zip(&fb) {
        assert!(xa == xb, "{na} differs between one run and two at once");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
