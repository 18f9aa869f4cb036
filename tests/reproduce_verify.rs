//! `swirl reproduce --verify`: a copy of the committed reproduction's runs with fig3d (which
//! reads the runs of 3a and 3b, and steps nothing) verifies; the same copy with one digit of a
//! committed panel changed, a provenance field removed, or one run left out fails, naming what.
//! (`.ci/run` verifies the whole of docs/reproduction.)

use std::path::{Path, PathBuf};
use std::process::Command;

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let dest = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &dest);
        } else {
            std::fs::copy(&path, &dest).unwrap();
        }
    }
}

/// A reproduction folder holding every committed run and the committed fig3d.
fn fig3d_copy(tag: &str) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reproduction");
    let dir = std::env::temp_dir().join(format!("swirl-verify-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&src.join("runs"), &dir.join("runs"));
    copy_dir(&src.join("figures/fig3d"), &dir.join("figures/fig3d"));
    dir
}

/// Exit code and stderr of `swirl reproduce --verify dir`.
fn verify(dir: &Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(["reproduce", "--verify"])
        .arg(dir)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn the_committed_fig3d_verifies_and_a_changed_digit_does_not() {
    let dir = fig3d_copy("digit");
    let (code, err) = verify(&dir);
    assert_eq!(code, 0, "{err}");
    // The count of rows is the committed report's own, read independently of swirl.
    let committed: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("figures/fig3d/report.json")).unwrap(),
    )
    .unwrap();
    let rows = committed["sections"][0]["rows"].as_array().unwrap().len();
    assert!(rows > 0);
    let said = format!("fig3d: {rows} rows and every panel as committed");
    assert!(err.contains(&said), "{err}");
    // One digit of the panel's CSV changed (the last digit of its last line's first number).
    let csv = dir.join("figures/fig3d/fig3d.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let last = text.trim_end().rfind(|c: char| c.is_ascii_digit()).unwrap();
    let mut bytes = text.into_bytes();
    bytes[last] = if bytes[last] == b'1' { b'2' } else { b'1' };
    std::fs::write(&csv, bytes).unwrap();
    let (code, err) = verify(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("figures/fig3d/fig3d.csv: differs"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_provenance_field_or_run_fails_naming_it() {
    let dir = fig3d_copy("missing");
    let run = dir.join("runs/soft-disks-L100-tau200-T0.005");
    let prov = run.join("provenance.json");
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&prov).unwrap()).unwrap();
    p.as_object_mut().unwrap().remove("commit");
    std::fs::write(&prov, p.to_string()).unwrap();
    let (code, err) = verify(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("provenance.json: no `commit`"), "{err}");
    std::fs::remove_dir_all(&run).unwrap();
    let (code, err) = verify(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("soft-disks-L100-tau200-T0.005: no finished run of this scene"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A committed sweep run whose `scene.toml` is edited (its SHA-256 no longer the folder's and
/// the provenance's) fails, naming the file; so does one whose provenance lost its axes.
#[test]
fn a_sweep_run_whose_scene_changed_fails_naming_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reproduction/sweeps");
    let Some(first) = std::fs::read_dir(src.join("fig2-soft-paper/runs"))
        .ok()
        .and_then(|mut r| r.next())
        .map(|e| e.unwrap().path())
    else {
        eprintln!("skipped: no committed sweep run in docs/reproduction/sweeps");
        return;
    };
    let dir = fig3d_copy("sweep");
    let run = dir
        .join("sweeps/fig2-soft-paper/runs")
        .join(first.file_name().unwrap());
    copy_dir(&first, &run);
    let (code, err) = verify(&dir);
    assert_eq!(code, 0, "{err}");
    let scene = run.join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, text.replacen("seed = ", "seed = 9", 1)).unwrap();
    let (code, err) = verify(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("scene.toml: its SHA-256"), "{err}");
    std::fs::write(&scene, text).unwrap();
    let prov = run.join("provenance.json");
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&prov).unwrap()).unwrap();
    p.as_object_mut().unwrap().remove("axes");
    std::fs::write(&prov, p.to_string()).unwrap();
    let (code, err) = verify(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("provenance.json: no `axes`"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
