//! The `swirl` binary: generated help, the version, usage errors, a PIV scene run through it
//! writing the same bytes as the library's runner, what a run says before it starts, the
//! bench's fresh-folder run, and `reproduce`.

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
    let rows = json["tables"]["continuum"].as_array().unwrap();
    assert!(!rows.is_empty());
    for r in rows {
        let (tol, err) = (r["setting"].as_f64().unwrap(), r["error"].as_f64().unwrap());
        assert!(err <= tol, "rel_tol {tol}: error {err}");
    }
    // On the packing, each run measures its scheme's exact chain: |measured − chain| ≤ 4 SE for
    // ⟨|v|²⟩ and the lowest shell of G(q), Euler–Maruyama and Heun, at every dt.
    let settings = json["integrators"].as_array().unwrap();
    assert_eq!(settings.len(), 4, "two schemes × two time steps");
    for s in settings {
        for obs in ["mean_square_velocity", "lowest_shell"] {
            let c = &s[obs];
            let f = |k: &str| c[k].as_f64().unwrap();
            let z = (f("measured") - f("chain")) / f("standard_error");
            assert!(
                z.abs() <= 4.0,
                "{} dt = {}: {obs} z = {z}",
                s["scheme"],
                s["dt"]
            );
        }
    }
    assert!(dir.join("bench.md").exists());
    for obs in ["v2", "gq"] {
        assert!(
            dir.join(format!("integrator_soft_disks_tau20_{obs}.svg"))
                .exists()
        );
    }
    std::fs::remove_dir_all(&cwd).unwrap();
}

/// A scene whose run is far shorter than its persistence time (the τ = 10⁸ over 50 time
/// units) is warned about before it starts and marked in results.json.
#[test]
fn a_run_shorter_than_its_persistence_time_is_flagged() {
    let dir = std::env::temp_dir().join(format!("swirl-cli-short-{}", std::process::id()));
    let (o, res) = run_toml(
        &dir,
        "name = \"short\"\nseed = 1\n[model]\nkind = \"soft_disks\"\nbox_side = 12.0\n\
         [dynamics]\neffective_temperature = 5e-4\npersistence_time = 1e8\ntransient = 0.0\n\
         duration = 50.0\nsnapshot_interval = 1.0\n",
    );
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert!(stderr.contains("warning: not stationary"), "{stderr}");
    assert_eq!(res["stationarity"]["stationary"], false);
    assert_eq!(res["stationarity"]["persistence_times"], 5e-7);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Writes `toml` as a scene in a fresh `dir`, runs it through the binary into `dir/out`
/// (success required) and returns the output and results.json.
fn run_toml(dir: &std::path::Path, toml: &str) -> (Output, serde_json::Value) {
    run_toml_with(dir, toml, &["--no-plots"])
}

/// `swirl run` on `toml` in `dir` (recreated) with `extra` flags; output in `dir/out`.
fn run_toml_with(dir: &std::path::Path, toml: &str, extra: &[&str]) -> (Output, serde_json::Value) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, toml).unwrap();
    let out = dir.join("out");
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = swirl(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res = serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    (o, res)
}

/// A small soft-disk scene with modes, in the linear regime, short enough for its slowest mode.
fn scene_with_modes(dir: &std::path::Path, duration: f64) -> (Output, serde_json::Value) {
    run_toml(
        dir,
        &format!(
            "name = \"modes\"\nseed = 2\n[model]\nkind = \"soft_disks\"\nbox_side = 20.0\n\
             [dynamics]\neffective_temperature = 5e-5\npersistence_time = 0.2\ndt = 0.01\n\
             transient = 2.0\nduration = {duration}\nsnapshot_interval = 0.1\n\
             [observables]\nvelocity_structure = {{ q_max = 1.0 }}\n[predictions]\nmodes = true\n"
        ),
    )
}

/// The Euler–Maruyama chain's per-mode `⟨u²⟩/(v0²/2)` in its textbook form, `h = λ dt/ζ`,
/// `s = 1 − h`, `ρ = e^{−dt/τ}`, divided by continuous time's `1/(1 + λτ/ζ)`, minus 1 (ζ = 1).
fn euler_mode_bias(lambda: f64, dt: f64, tau: f64) -> f64 {
    let (h, rho) = (lambda * dt, (-dt / tau).exp());
    let s = 1.0 - h;
    let chain = 1.0 + h * h * (1.0 + s * rho) / ((1.0 - s * s) * (1.0 - s * rho))
        - 2.0 * h * rho / (1.0 - s * rho);
    chain * (1.0 + lambda * tau) - 1.0
}

/// Before the run, the CLI says what dt costs, and results.json keeps it: the trap bound is the
/// per-mode bias at the stiffest stiffness allowed (Euler's bias grows with λ), its halving dt
/// halves it, and the relaxed packing's own modes are biased by less than the bound.
#[test]
fn the_time_step_cost_is_said_before_the_run() {
    let dir = std::env::temp_dir().join(format!("swirl-cli-dt-{}", std::process::id()));
    let (o, res) = scene_with_modes(&dir, 80.0);
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert!(
        stderr.contains("time step: dt = 0.01 (Euler–Maruyama) biases <|v|²> by at most"),
        "{stderr}"
    );
    assert!(
        stderr.contains("over the relaxed packing's modes"),
        "{stderr}"
    );
    let t = &res["time_step"];
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let lmax = f(&t["lambda_max_bound"]);
    let bound = f(&t["trap_bound"]["relative_bias"]);
    assert!(
        (bound / euler_mode_bias(lmax, 0.01, 0.2) - 1.0).abs() < 1e-9,
        "{bound}"
    );
    let half = f(&t["trap_bound"]["halving_dt"]);
    assert!((euler_mode_bias(lmax, half, 0.2) / bound - 0.5).abs() < 1e-9);
    let modes = f(&t["modes"]["relative_bias"]);
    assert!(
        modes > 0.0 && modes <= bound,
        "modes {modes} vs bound {bound}"
    );
    // First order in dt: halving the bias takes about half the step.
    let modes_half = f(&t["modes"]["halving_dt"]);
    assert!((modes_half / 0.005 - 1.0).abs() < 0.05, "{modes_half}");
    assert_eq!(
        res["stationarity"]["stationary"], true,
        "{}",
        res["stationarity"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run that lasts 20 persistence times but less than three relaxation times of its slowest mode
/// is said to be not stationary once the modes are known, and marked so.
#[test]
fn a_run_shorter_than_its_slowest_mode_is_flagged() {
    let dir = std::env::temp_dir().join(format!("swirl-cli-slow-{}", std::process::id()));
    let (o, res) = scene_with_modes(&dir, 4.0);
    let stderr = String::from_utf8(o.stderr).unwrap();
    let st = &res["stationarity"];
    let slowest = st["slowest_mode_time"].as_f64().unwrap();
    assert!(3.0 * slowest > 4.0, "ζ/λ_min = {slowest}");
    assert_eq!(st["stationary"], false);
    assert!(st["reason"].as_str().unwrap().contains("slowest mode"));
    assert!(stderr.contains("warning: not stationary"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `swirl reproduce`: the list names the whole paper, a bad figure name is a usage error.
#[test]
fn the_list_names_every_figure_of_the_paper() {
    let o = swirl(&["reproduce", "--list"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for fig in [
        "fig2",
        "fig3a",
        "fig3b",
        "fig3c",
        "fig3d",
        "si-moduli",
        "fig4",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(fig)),
            "{fig} missing:\n{text}"
        );
    }
    let bad = swirl(&["reproduce", "fig9"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no figure named `fig9`"));
}

/// si-moduli's report holds the rows it computes: the affine strain route within 2 % of D(q), the
/// relaxed one far below it (the relaxation), each with the verdict its numbers give.
#[test]
fn si_moduli_reports_every_route_with_computed_verdicts() {
    let dir = std::env::temp_dir().join(format!("swirl-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = swirl(&["reproduce", "si-moduli", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    let rows = json["sections"][0]["rows"].as_array().unwrap();
    let row = |claim: &str| {
        rows.iter()
            .find(|r| r["claim"].as_str().unwrap().contains(claim))
            .unwrap_or_else(|| panic!("no row {claim}"))
    };
    let affine = row("soft disks, φ = 1, N = 509: μ, strain affine = D(q)");
    let relaxed = row("soft disks, φ = 1, N = 509: μ, strain relaxed = D(q)");
    let rel = |r: &serde_json::Value| {
        r["swirl"]["value"].as_f64().unwrap() / r["reference"]["value"].as_f64().unwrap() - 1.0
    };
    assert!(rel(affine).abs() < 0.02, "affine {}", rel(affine));
    assert!(rel(relaxed) < -0.3, "relaxed {}", rel(relaxed));
    for (r, verdict) in [(affine, "agrees"), (relaxed, "differs")] {
        assert_eq!(r["tolerance"]["relative"], 0.02);
        assert_eq!(r["verdict"], verdict);
    }
    // Every paper row carries the paper's constant, not a copy of swirl's.
    let b = row("B by (1)");
    assert_eq!(b["reference"]["value"], 1.684);
    for f in ["REPORT.md", "si_moduli.csv", "si_moduli_dq_transverse.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// fig4 on the built-in synthetic series: ξ_T fitted with the ratio the series was made with is
/// within the normalisation's 10 % of the 40 µm put in; given as the user's own series (`--piv`),
/// the same frames are set against the paper's experimental values instead, whose verdicts the
/// numbers decide (36.8 µm is not ≈ 100 µm).
#[test]
fn fig4_fits_the_series_with_both_ratios() {
    let dir = std::env::temp_dir().join(format!("swirl-fig4-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let rows = |args: &[&str]| -> Vec<serde_json::Value> {
        let o = swirl(args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
        json["sections"][0]["rows"].as_array().unwrap().clone()
    };
    let out = dir.to_str().unwrap();
    let synthetic = rows(&["reproduce", "fig4", "--out", out]);
    assert_eq!(synthetic.len(), 2);
    let paper = &synthetic[0];
    assert_eq!(paper["reference"]["value"], 40.0);
    let xi = paper["swirl"]["value"].as_f64().unwrap();
    assert!((xi / 40.0 - 1.0).abs() < 0.10, "ξ_T = {xi}");
    assert_eq!(paper["verdict"], "agrees");
    assert!(
        synthetic[1]["claim"]
            .as_str()
            .unwrap()
            .contains("swirl's (B+μ)/μ")
    );
    // A user's series (a CSV, as from PIV software): the experiment's rows.
    let scene = write_piv_series(&dir);
    let fig4 = |scene: &std::path::Path| {
        rows(&[
            "reproduce",
            "fig4",
            "--piv",
            scene.to_str().unwrap(),
            "--out",
            out,
        ])
    };
    let own = fig4(&scene);
    assert_eq!(own.len(), 6);
    let xi_row = &own[0];
    assert_eq!(xi_row["reference"]["value"], 100.0);
    let xi = xi_row["swirl"]["value"].as_f64().unwrap();
    assert!(xi > 20.0 && xi < 60.0, "ξ_T = {xi}");
    assert_eq!(xi_row["verdict"], "differs");
    // The same series declared in mm: its ξ_T is not set against the paper's µm.
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, text.replace("[fit]", "length_unit = \"mm\"\n[fit]")).unwrap();
    let mm = fig4(&scene);
    assert_eq!(mm[0]["verdict"], "not_comparable");
    assert!(mm[0]["claim"].as_str().unwrap().contains("ξ_T (mm)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A PIV series of 60 frames on a 24 × 20 grid (16 µm), continuum-shaped with ξ_T = 40 µm and
/// (B+μ)/μ = 4.3, successive frames correlated over 2.5 h, written as `frame,x,y,vx,vy` with a
/// PIV scene naming it; returns the scene's path.
fn write_piv_series(dir: &std::path::Path) -> std::path::PathBuf {
    let (t2, dt, rho) = (1600.0, 1.0 / 6.0, (-1.0_f64 / 15.0).exp());
    let mut csv = String::from("frame,x,y,vx,vy\n");
    let mut prev: Option<Vec<swirl::geometry::Vec2>> = None;
    for k in 0..60 {
        let f = swirl::analysis::synthetic_field(
            24,
            20,
            [16.0, 16.0],
            |q| 0.5 / (1.0 + 4.3 * t2 * q * q),
            |q| 0.5 / (1.0 + t2 * q * q),
            100 + k,
        )
        .unwrap();
        let v: Vec<_> = match &prev {
            Some(p) => p
                .iter()
                .zip(f.velocity())
                .map(|(a, b)| a * rho + b * (1.0 - rho * rho).sqrt())
                .collect(),
            None => f.velocity().to_vec(),
        };
        for (r, u) in f.positions().iter().zip(&v) {
            csv.push_str(&format!("{k},{},{},{},{}\n", r.x, r.y, u.x, u.y));
        }
        prev = Some(v);
    }
    std::fs::write(dir.join("series.csv"), csv).unwrap();
    let scene = dir.join("series.toml");
    let text = format!(
        "name = \"series\"\n[piv]\ncsv = \"series.csv\"\nframe_interval = {dt}\n[fit]\nblocks = 6\n"
    );
    std::fs::write(&scene, text).unwrap();
    scene
}

/// The scene plots as the paper draws them, with units on the axes: G(q)/v0² against q in
/// 1/σ̄, the MSD in σ̄² against t in ζ/k; the CSV keeps the bare names.
#[test]
fn scene_plots_name_their_units() {
    let dir = std::env::temp_dir().join(format!("swirl-plots-{}", std::process::id()));
    run_toml_with(
        &dir,
        "name = \"plots\"\nseed = 2\n[model]\nkind = \"soft_disks\"\nbox_side = 20.0\n\
         [dynamics]\neffective_temperature = 5e-5\npersistence_time = 0.2\ndt = 0.01\n\
         transient = 2.0\nduration = 4.0\nsnapshot_interval = 0.1\n[observables]\n\
         velocity_structure = { q_max = 1.0, blocks = 4 }\n\
         mean_square_displacement = { max_lag = 1.0, blocks = 4 }\n",
        &[],
    );
    let out = dir.join("out");
    let svg = |name: &str| std::fs::read_to_string(out.join("plots").join(name)).unwrap();
    let g = svg("velocity_structure.svg");
    assert!(
        g.contains("q (1/σ̄)") && g.contains("G(q)/v0²"),
        "G(q) labels"
    );
    let msd = svg("mean_square_displacement.svg");
    assert!(
        msd.contains("t (ζ/k)") && msd.contains("⟨|Δr|²⟩ (σ̄²)"),
        "MSD labels"
    );
    let csv = std::fs::read_to_string(out.join("velocity_structure.csv")).unwrap();
    assert!(csv.lines().any(|l| l.starts_with("q,G(q),standard_error")));
    std::fs::remove_dir_all(&dir).unwrap();
}
