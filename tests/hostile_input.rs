//! The hostile-input table of the round-2 commands (`run`, `experiment`, `analyse`): inputs the
//! checks used to accept and that then exhausted memory, wrote where they should not or were
//! measured as nonsense. Each row is refused with exit 2, naming the key or flag and the fix,
//! and leaves nothing behind; or is given a stated treatment whose result is checked. The
//! memory limit is pinned (`SWIRL_MEMORY_LIMIT=2G`) so that the refusals do not depend on the
//! machine. The sweep rows are in `tests/sweep.rs`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use hoomd_gsd::file_layer::GsdFile;
use swirl::geometry::Vec2;
use swirl::io::{Frame, xyz::append_xyz_frame};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn swirl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(args)
        .env("SWIRL_MEMORY_LIMIT", "2G")
        .output()
        .expect("the swirl binary starts")
}

/// Exit 2 with every phrase of `says` on stderr.
fn refused(args: &[&str], says: &[&str]) {
    let o = swirl(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for s in says {
        assert!(err.contains(s), "{args:?} should say {s:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

/// A small soft-disk scene; `extra` goes after `[dynamics]`'s keys.
fn scene(name: &str, model: &str, extra: &str) -> String {
    format!(
        "name = {name:?}\nseed = 1\n[model]\nkind = \"soft_disks\"\n{model}\n[dynamics]\n\
         effective_temperature = 1e-3\npersistence_time = 1.0\ntransient = 0.5\nduration = 4.0\n\
         snapshot_interval = 0.5\n{extra}"
    )
}

fn write(d: &Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn scenes_that_would_exhaust_memory_or_write_elsewhere_are_refused() {
    let d = dir("run");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    // 1. The top of box_side's range: 3.2·10⁹ disks, 1.6 TB, refused before the packing.
    let big = write(&d, "big.toml", &scene("big", "box_side = 1e5", ""));
    refused(
        &["run", &big, "--out", o],
        &[
            "model.box_side",
            "memory limit of 2.0 GB",
            "SWIRL_MEMORY_LIMIT",
        ],
    );
    // G(q) up to q_max = 3 in a box of side 10⁴: 7·10⁷ wave vectors.
    let q = scene(
        "q",
        "box_side = 1e4",
        "[observables]\nvelocity_structure = { q_max = 3.0, blocks = 4 }\n",
    );
    refused(
        &["run", &write(&d, "q.toml", &q), "--out", o],
        &["observables.velocity_structure.q_max", "memory limit"],
    );
    // 5. Names that are no file name.
    for name in ["../../etc/x", "/abs", "", ".work"] {
        let s = write(&d, "name.toml", &scene(name, "box_side = 8.0", ""));
        refused(&["run", &s, "--out", o], &["`name`", "file name"]);
    }
    // 14. Division rules out of range.
    let pop = |rule: &str| {
        let s = scene(
            "pop",
            "box_side = 8.0",
            &format!("[population]\ndivision_rate = 0.01\ndeath_rate = 0.0\n{rule}\n"),
        );
        write(&d, "pop.toml", &s)
    };
    refused(
        &["run", &pop("split_distance = 100.0"), "--out", o],
        &["population.split_distance", "(0, 2]"],
    );
    refused(
        &["run", &pop("phase_in_steps = 0"), "--out", o],
        &["population.phase_in_steps", "at least 100 steps"],
    );
    assert!(!out.exists(), "a refused scene wrote {}", out.display());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_folder_holds_exactly_the_run_that_wrote_it() {
    let d = dir("stale");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let obs = "[observables]\nmean_square_displacement = { max_lag = 1.0 }\n";
    let with_speeds = format!("{obs}speed_distribution = {{ bins = 10 }}\n");
    let a = write(&d, "a.toml", &scene("a", "box_side = 8.0", &with_speeds));
    let b = write(&d, "b.toml", &scene("b", "box_side = 8.0", obs));
    assert!(swirl(&["run", &a, "--out", o]).status.success());
    assert!(out.join("speed_distribution.csv").exists());
    assert!(out.join("plots/speed_distribution.svg").exists());
    // 9. Another scene into the same folder: the first one's outputs are gone.
    assert!(swirl(&["run", &b, "--out", o]).status.success());
    assert!(out.join("mean_square_displacement.csv").exists());
    assert!(!out.join("speed_distribution.csv").exists());
    assert!(!out.join("plots/speed_distribution.svg").exists());
    let results = std::fs::read_to_string(out.join("results.json")).unwrap();
    assert!(results.contains("\"b\""), "{results}");
    // A run that fails once started (dt beyond the stability bound) leaves no working files.
    let unstable = scene("u", "box_side = 8.0", "dt = 0.5\n");
    let fresh = d.join("failed");
    let o = swirl(&[
        "run",
        &write(&d, "u.toml", &unstable),
        "--out",
        fresh.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(!fresh.exists(), "a failed run left {}", fresh.display());
    std::fs::remove_dir_all(&d).unwrap();
}

/// A PIV CSV of `frames` frames on a `n × n` grid of spacing 16 µm, velocities from a fixed
/// sequence.
fn piv_csv(frames: usize, n: usize) -> String {
    let mut s = String::from("frame,x [um],y [um],vx [um/h],vy [um/h]\n");
    let mut k = 0u64;
    for f in 0..frames {
        for i in 0..n {
            for j in 0..n {
                k = k
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (k >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                s += &format!("{f},{},{},{u},{}\n", 16 * i, 16 * j, 0.5 - u);
            }
        }
    }
    s
}

/// Not refused: the command ran (its fits may fail on these random fields, exit 1).
fn accepted(args: &[String]) {
    let o = Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(2), "{err}");
}

#[test]
fn experiment_refuses_series_before_writing_and_keeps_series_apart() {
    let d = dir("experiment");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let good = write(&d, "good.csv", &piv_csv(60, 10));
    let run = |files: &[&str], extra: &[&str]| {
        let mut args = vec!["experiment"];
        args.extend(files);
        args.extend(["--frame-interval", "1", "--out", o, "--no-plots"]);
        args.extend(extra);
        args.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let refuse = |files: &[&str], extra: &[&str], says: &[&str]| {
        let args = run(files, extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, says);
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    };
    // 2. Points at x = 0, 1 and 65535: a grid of 65 536 points for three vectors.
    let three = "frame,x [um],y [um],vx [um/h],vy [um/h]\n0,0,0,1,1\n0,1,0,1,1\n0,65535,0,1,1\n";
    refuse(
        &[&write(&d, "three.csv", three)],
        &[],
        &["not one regular grid", "0.00 %"],
    );
    // 10. Frames that switch grid: 10 × 10 at 16 µm, then 8 × 8 at 20 µm.
    let mut switch = String::from("frame,x [um],y [um],vx [um/h],vy [um/h]\n");
    for (f, n, h) in [(0, 10, 16), (1, 8, 20)] {
        for i in 0..n {
            for j in 0..n {
                switch += &format!("{f},{},{},1,0\n", h * i, h * j);
            }
        }
    }
    refuse(
        &[&write(&d, "switch.csv", &switch)],
        &[],
        &["switch.csv", "not one regular grid"],
    );
    // 7. A good series and an empty one: refused before anything is written.
    let empty = write(&d, "empty.csv", "");
    refuse(&[&good, &empty], &[], &["empty.csv", "empty"]);
    // 11. More blocks than the series has pairs of frames.
    refuse(&[&good], &["--blocks", "1000"], &["--blocks", "at most 60"]);
    // The same file twice.
    refuse(&[&good, &good], &[], &["the same series"]);
    // 6. Two series with one stem in two folders: two folders, two rows.
    let (a, b) = (
        write(&d, "A/series.csv", &piv_csv(60, 10)),
        write(&d, "B/series.csv", &piv_csv(60, 10)),
    );
    accepted(&run(&[&a, &b], &[]));
    for name in ["A-series", "B-series"] {
        assert!(out.join(name).join("results.json").exists(), "{name}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("A-series") && report.contains("B-series"),
        "{report}"
    );
    // 9. Another experiment into the same folder: the series it does not write are gone, a
    // folder it never wrote is kept.
    std::fs::create_dir_all(out.join("mine")).unwrap();
    accepted(&run(&[&good], &[]));
    assert!(out.join("good/results.json").exists() && out.join("mine").exists());
    assert!(!out.join("A-series").exists() && !out.join("B-series").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

/// `frames` frames of 16 particles in a box of side 30, 0.1 time apart unless `time` says
/// otherwise.
fn frames(count: usize, time: impl Fn(usize) -> Option<f64>) -> Vec<Frame> {
    (0..count)
        .map(|k| Frame {
            time: time(k),
            domain: Some([30.0, 30.0]),
            species: vec!["A".into(); 16],
            positions: (0..16)
                .map(|i| Vec2::new(2.5 * (i % 4) as f64 + 0.01 * k as f64, 2.5 * (i / 4) as f64))
                .collect(),
            velocities: Some(vec![Vec2::new(0.1, 0.0); 16]),
            radii: None,
            polarities: None,
            ids: None,
        })
        .collect()
}

/// A GSD as another program writes it: float32 positions, the box given, steps as listed.
fn foreign_gsd(path: &Path, steps: &[u64], tilt: f32, dimensions: u8) {
    let mut f = GsdFile::create(path, "other", "hoomd", (1, 4)).unwrap();
    for (k, &s) in steps.iter().enumerate() {
        f.write_scalars("configuration/step", [s]).unwrap();
        f.write_scalars("configuration/dimensions", [dimensions])
            .unwrap();
        f.write_scalars("configuration/box", [10.0f32, 10.0, 1.0, tilt, 0.0, 0.0])
            .unwrap();
        f.write_scalars("particles/N", [4u32]).unwrap();
        let x = 0.1 * k as f32;
        let p = [
            [x, 0.0, 0.0],
            [x + 2.0, 0.0, 0.0],
            [x, 3.0, 0.0],
            [x + 2.0, 3.0, 0.0],
        ];
        f.write_arrays("particles/position", p).unwrap();
        f.write_arrays("particles/velocity", [[0.1f32, 0.0, 0.0]; 4])
            .unwrap();
        f.end_frame().unwrap();
    }
    f.sync_all().unwrap();
}

#[test]
fn analyse_refuses_what_it_would_misread_or_could_not_hold() {
    let d = dir("analyse");
    let o = d.join("out");
    let o = o.to_str().unwrap();
    let mut text = String::new();
    for f in frames(8, |k| Some(0.1 * k as f64)) {
        append_xyz_frame(&mut text, &f);
    }
    let xyz = write(&d, "t.xyz", &text);
    // 3. A PIV grid of spacing 10⁻⁶ in a box of side 30, and a q lattice in a box of 10¹².
    refused(
        &["analyse", &xyz, "--out", o, "--piv-spacing", "1e-6"],
        &["--piv-spacing", "memory limit"],
    );
    refused(
        &["analyse", &xyz, "--out", o, "--box", "1e12,1e12"],
        &["--box", "q_max", "memory limit"],
    );
    // 13. One frame without its Time: refused, not every frame's time dropped.
    let mut text = String::new();
    for f in frames(8, |k| (k != 5).then_some(0.1 * k as f64)) {
        append_xyz_frame(&mut text, &f);
    }
    refused(
        &["analyse", &write(&d, "gap.xyz", &text), "--out", o],
        &["frame 5", "states no time", "--frame-interval"],
    );
    // A HOOMD file with uneven steps and no logged time: its steps need --dt.
    let gsd = d.join("uneven.gsd");
    foreign_gsd(&gsd, &[0, 100, 300, 400], 0.0, 2);
    let g = gsd.to_str().unwrap();
    refused(&["analyse", g, "--out", o], &["unevenly spaced", "--dt"]);
    // … and with --dt each frame's time is its step × dt (0.0, 0.1, 0.3, 0.4): refused as
    // unevenly spaced frames, not read as four frames one apart.
    refused(
        &["analyse", g, "--out", o, "--dt", "0.001"],
        &["at time 0.3 after 0.1"],
    );
    // A tilted box and a 3-D one.
    foreign_gsd(&gsd, &[0, 100, 200, 300], 0.5, 2);
    refused(&["analyse", g, "--out", o], &["xy = 0.5", "tilted box"]);
    foreign_gsd(&gsd, &[0, 100, 200, 300], 0.0, 3);
    refused(&["analyse", g, "--out", o], &["dimensions = 3", "2-D"]);
    std::fs::remove_dir_all(&d).unwrap();
}

/// An extended-XYZ frame of `positions` in a box of side 10, without velocities.
fn xyz(positions: &[(f64, f64)]) -> String {
    let mut s = format!(
        "{}\nLattice=\"10 0 0 0 10 0 0 0 0\" Properties=species:S:1:pos:R:2\n",
        positions.len()
    );
    for (x, y) in positions {
        s += &format!("A {x} {y}\n");
    }
    s
}

#[test]
fn messages_say_what_is_wrong() {
    let d = dir("messages");
    let o = d.join("out");
    let o = o.to_str().unwrap();
    // 16. One periodic SPV cell; two points at one place, or 10⁻¹² apart (they stalled a
    // relaxation for 86 s): named at once, for both models.
    let one = write(&d, "one.xyz", &xyz(&[(1.0, 1.0)]));
    refused(
        &["inspect", &one, "--model", "spv"],
        &["1 cells", "at least 4"],
    );
    for (name, dx) in [("same", 0.0), ("near", 1e-12)] {
        let f = write(
            &d,
            &format!("{name}.xyz"),
            &xyz(&[(1.0, 1.0), (1.0 + dx, 1.0), (5.0, 5.0), (5.0, 1.0)]),
        );
        for model in ["spv", "soft"] {
            refused(
                &["inspect", &f, "--model", model],
                &["particles 0 and 1", "apart"],
            );
        }
    }
    // Four disks in a box of side 10⁶: the neighbour grid follows the points (it asked for
    // 756 GB of cells and aborted); the modes then find no rigid network and say so.
    let four = write(
        &d,
        "four.xyz",
        &xyz(&[(1.0, 1.0), (5.0, 5.0), (5.0, 1.0), (1.0, 5.0)]),
    );
    let args = [
        "inspect",
        &four,
        "--model",
        "soft",
        "--box",
        "1e6,1e6",
        "--predict",
        "gq",
    ];
    let o3 = swirl(&args);
    let e = String::from_utf8_lossy(&o3.stderr);
    assert_eq!(o3.status.code(), Some(1), "{e}");
    assert!(e.contains("no rigid network"), "{e}");
    // 17. A truncated GSD: no "line 0", what is wrong; NaN in a frame: the frame named.
    let frames_ok = frames(4, |k| Some(0.5 * k as f64));
    let gsd = d.join("t.gsd");
    swirl::io::gsd::write_gsd(&gsd, &frames_ok, &[0, 1, 2, 3]).unwrap();
    let bytes = std::fs::read(&gsd).unwrap();
    let cut = write(&d, "cut.gsd", "");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    refused(&["analyse", &cut, "--out", o], &["not a complete GSD file"]);
    assert!(!String::from_utf8_lossy(&swirl(&["analyse", &cut]).stderr).contains("line 0"));
    let mut bad = frames_ok.clone();
    bad[2].positions[7].x = f64::NAN;
    swirl::io::gsd::write_gsd(&gsd, &bad, &[0, 1, 2, 3]).unwrap();
    refused(
        &["analyse", gsd.to_str().unwrap(), "--out", o],
        &["t.gsd", "frame 2", "particle 7", "not finite"],
    );
    // A one-frame file: what analyse needs, not a scene key it has no flag for.
    let mut text = String::new();
    append_xyz_frame(&mut text, &frames_ok[0]);
    let single = write(&d, "single.xyz", &text);
    refused(
        &["analyse", &single, "--out", o],
        &["1 frame used", "at least 2"],
    );
    let e = String::from_utf8_lossy(&swirl(&["analyse", &single]).stderr).into_owned();
    assert!(!e.contains("observables."), "{e}");
    // C_vv's r_max beyond half the box: the flag named.
    let mut text = String::new();
    for f in &frames_ok {
        append_xyz_frame(&mut text, f);
    }
    let four = write(&d, "four.xyz", &text);
    refused(
        &["analyse", &four, "--out", o, "--r-max", "20"],
        &["r_max", "--r-max"],
    );
    // A field where nothing moves, and one that drifts as a whole.
    for (name, vx, says) in [
        ("still", 0.0, "nothing moves"),
        ("drift", 1.5, "uniform drift"),
    ] {
        let mut csv = String::from("frame,x [um],y [um],vx [um/h],vy [um/h]\n");
        for f in 0..20 {
            for i in 0..8 {
                for j in 0..8 {
                    csv += &format!("{f},{},{},{vx},0\n", 16 * i, 16 * j);
                }
            }
        }
        let file = write(&d, &format!("{name}.csv"), &csv);
        refused(
            &["experiment", &file, "--frame-interval", "1", "--out", o],
            &[says],
        );
    }
    // A 5 MB line is not echoed whole.
    let long = format!(
        "name = \"x\"\nseed = 1\ndescription = \"{}\n",
        "a".repeat(5_000_000)
    );
    let o2 = swirl(&["run", &write(&d, "long.toml", &long)]);
    assert_eq!(o2.status.code(), Some(2));
    assert!(o2.stderr.len() < 2000, "{} bytes of error", o2.stderr.len());
    assert!(String::from_utf8_lossy(&o2.stderr).contains("more bytes"));
    std::fs::remove_dir_all(&d).unwrap();
}
