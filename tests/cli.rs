//! The `swirl` binary: generated help, the version, usage errors, and a PIV scene run through it
//! writing the same bytes as the library's runner.

use std::process::{Command, Output};

fn swirl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(args)
        .output()
        .expect("the swirl binary starts")
}

#[test]
fn version_help_and_usage_errors() {
    let v = swirl(&["--version"]);
    assert!(v.status.success());
    assert_eq!(
        String::from_utf8(v.stdout).unwrap().trim(),
        format!("swirl {}", env!("CARGO_PKG_VERSION"))
    );
    for args in [
        &["--help"][..],
        &["run", "--help"],
        &["help", "run"],
        &["inspect", "--help"],
        &["validate", "--help"],
        &["bench", "--help"],
    ] {
        let h = swirl(args);
        assert!(h.status.success(), "{args:?}");
        let text = String::from_utf8(h.stdout).unwrap();
        assert!(text.contains("Usage: swirl"), "{args:?}: {text}");
    }
    let run_help = String::from_utf8(swirl(&["run", "--help"]).stdout).unwrap();
    for flag in ["--out <DIR>", "--no-plots", "<SCENE>"] {
        assert!(run_help.contains(flag), "run --help lacks {flag}");
    }
    let top = String::from_utf8(swirl(&["--help"]).stdout).unwrap();
    for command in ["run", "inspect", "validate", "bench"] {
        assert!(top.contains(command), "--help lacks {command}");
    }
    // Usage errors exit with 2 and say what was wrong.
    for (args, says) in [
        (&["run"][..], "<SCENE>"),
        (&["run", "x.toml", "--bogus"], "--bogus"),
        (&["fly"], "fly"),
        (&["validate", "--quick", "--full"], "--full"),
        (&["validate", "--only", "no_such_check"], "no_such_check"),
        (&["inspect", "x.xyz", "--model", "foam"], "foam"),
        (
            &["inspect", "x.xyz", "--model", "soft", "--box", "3"],
            "LX,LY",
        ),
    ] {
        let o = swirl(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8(o.stderr).unwrap().contains(says),
            "{args:?}"
        );
    }
    // A scene that does not exist: a run error naming the file, exit 2.
    let o = swirl(&["run", "no-such-scene.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8(o.stderr)
            .unwrap()
            .contains("no-such-scene.toml")
    );
}

#[test]
fn a_piv_scene_runs_from_the_binary_as_from_the_library() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("scenes/piv-fit-synthetic.toml");
    let base = std::env::temp_dir().join(format!("swirl-cli-piv-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (bin, lib) = (base.join("bin"), base.join("lib"));
    let o = swirl(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        bin.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(swirl::scene::is_piv_scene(&text));
    let scene = swirl::scene::PivScene::from_toml(&text, "piv-fit-synthetic.toml").unwrap();
    swirl::scene::run_piv_scene(&scene, path.parent().unwrap(), &lib).unwrap();
    for f in ["results.json", "velocity_structure.csv"] {
        assert_eq!(
            std::fs::read(bin.join(f)).unwrap(),
            std::fs::read(lib.join(f)).unwrap(),
            "{f}"
        );
    }
    assert_eq!(
        swirl::cli::default_out("x"),
        std::path::PathBuf::from("runs/x")
    );
    std::fs::remove_dir_all(&base).unwrap();
}

/// `swirl bench --quick` from an empty working directory (no `runs/` yet) writes its tables and
/// plots, and the continuum quadrature keeps its promise there: at every relative tolerance the
/// error against the 20-digit reference values is below that tolerance.
#[test]
fn bench_quick_runs_in_a_fresh_folder() {
    let cwd = std::env::temp_dir().join(format!("swirl-cli-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cwd);
    std::fs::create_dir_all(&cwd).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(["bench", "--quick"])
        .current_dir(&cwd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = cwd.join("runs/bench");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("bench.json")).unwrap()).unwrap();
    let rows = json["continuum"].as_array().unwrap();
    assert!(!rows.is_empty());
    for r in rows {
        let (tol, err) = (r["setting"].as_f64().unwrap(), r["error"].as_f64().unwrap());
        assert!(err <= tol, "rel_tol {tol}: error {err}");
    }
    assert!(dir.join("bench.md").exists());
    assert!(dir.join("integrator_EulerMaruyama.svg").exists());
    std::fs::remove_dir_all(&cwd).unwrap();
}

/// A scene whose run is far shorter than its persistence time (the τ = 10⁸ over 50 time
/// units) is warned about before it starts and marked in results.json.
#[test]
fn a_run_shorter_than_its_persistence_time_is_flagged() {
    let dir = std::env::temp_dir().join(format!("swirl-cli-short-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("short.toml");
    std::fs::write(
        &scene,
        "name = \"short\"\nseed = 1\n[model]\nkind = \"soft_disks\"\nbox_side = 12.0\n\
         [dynamics]\neffective_temperature = 5e-4\npersistence_time = 1e8\ntransient = 0.0\n\
         duration = 50.0\nsnapshot_interval = 1.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = swirl(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success());
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert!(stderr.contains("warning: not stationary"), "{stderr}");
    let res: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(res["stationarity"]["stationary"], false);
    assert_eq!(res["stationarity"]["persistence_times"], 5e-7);
    std::fs::remove_dir_all(&dir).unwrap();
}
