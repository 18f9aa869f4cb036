//! A finished run's `results.json` reads back to the bit: every committed paper-scale run
//! (docs/reproduction/runs), read with `RunResults::read` and written again the way a run writes
//! it, gives the committed file byte for byte, and its scene is the checked scene of its
//! `scene.json`.

use std::path::Path;

use swirl::scene::RunResults;

#[test]
fn committed_runs_read_back_byte_for_byte() {
    let runs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reproduction/runs");
    let mut n = 0;
    for entry in std::fs::read_dir(&runs).unwrap() {
        let dir = entry.unwrap().path();
        let path = dir.join("results.json");
        if !path.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let res = RunResults::read(&path).unwrap();
        let again = serde_json::to_string_pretty(&res).unwrap();
        assert!(
            again == text,
            "{}: written again it differs",
            path.display()
        );
        let scene: swirl::scene::Scene =
            serde_json::from_str(&std::fs::read_to_string(dir.join("scene.json")).unwrap())
                .unwrap();
        assert_eq!(scene, res.scene, "{}", dir.display());
        n += 1;
    }
    // 11 soft-disk runs of Fig. 3a/3b, the τ = 20 scene, the two open SPV sheets (so far).
    assert!(n >= 14, "only {n} committed runs found");
}

#[test]
fn a_results_file_malformed_or_missing_is_an_error_naming_it() {
    let dir = std::env::temp_dir().join(format!("swirl-read-back-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("results.json");
    std::fs::write(&path, "{\"scene\": 3}").unwrap();
    let e = RunResults::read(&path).unwrap_err().to_string();
    assert!(e.contains("results.json"), "{e}");
    let missing = RunResults::read(&dir.join("none.json"))
        .unwrap_err()
        .to_string();
    assert!(missing.contains("none.json"), "{missing}");
    std::fs::remove_dir_all(&dir).unwrap();
}
