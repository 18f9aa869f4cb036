//! The PIV workflow's bookkeeping: units from a CSV header, failed fits that still leave the
//! measured curves, and a simulation's trajectory seen through PIV windows and read back.

use std::path::{Path, PathBuf};

use swirl::scene::{PivScene, PivStep, SceneError, run_piv_scene};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-pivwf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A CSV of `frames` synthetic frames (ξ_T = 40, 16-unit grid, 24 × 20) with `header`.
fn write_csv(dir: &Path, header: &str, frames: u64, white: bool) {
    let mut csv = format!("{header}\n");
    for k in 0..frames {
        let t2 = if white { 0.0 } else { 1600.0 };
        let f = swirl::analysis::synthetic_field(
            24,
            20,
            [16.0, 16.0],
            |q| 0.5 / (1.0 + 4.3 * t2 * q * q),
            |q| 0.5 / (1.0 + t2 * q * q),
            500 + k,
        )
        .unwrap();
        for (r, u) in f.positions().iter().zip(f.velocity()) {
            csv.push_str(&format!("{k},{},{},{},{}\n", r.x, r.y, u.x, u.y));
        }
    }
    std::fs::write(dir.join("series.csv"), csv).unwrap();
}

/// `swirl experiment ARGS…`, as a user types it.
fn experiment(args: &[&str]) -> std::process::ExitCode {
    let args = ["swirl", "experiment"]
        .iter()
        .chain(args)
        .map(|a| a.to_string());
    swirl::cli::main_from(args)
}

/// A PIV scene reading `source` (a `csv` or `frames` key), frames 0.5 h apart, 6 blocks.
fn source_scene(source: &str, extra: &str) -> PivScene {
    let text = format!(
        "name = \"s\"\n[piv]\n{source}\nframe_interval = 0.5\n{extra}\n[fit]\nblocks = 6\n"
    );
    PivScene::from_toml(&text, "s.toml").unwrap()
}

fn scene(extra: &str) -> PivScene {
    source_scene("csv = \"series.csv\"", extra)
}

#[test]
fn units_come_from_the_csv_header() {
    let dir = tmp("units");
    write_csv(&dir, "frame,x [R],y [R],vx [R/t],vy [R/t]", 60, false);
    let res = run_piv_scene(&scene(""), &dir, &dir.join("out")).unwrap();
    assert_eq!(
        (res.units.length.as_str(), res.units.time.as_str()),
        ("R", "t")
    );
    let g = &res.curves[0];
    assert_eq!(g.x_label, "q [1/R]");
    assert_eq!(res.curves[2].x_label, "t [t]");
    // A scene that repeats the header's units is read; one that contradicts them is refused,
    // naming the key.
    assert!(run_piv_scene(&scene("length_unit = \"R\""), &dir, &dir.join("out2")).is_ok());
    let e = run_piv_scene(&scene("length_unit = \"µm\""), &dir, &dir.join("out3")).unwrap_err();
    let SceneError::Value { key, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(key, "piv.length_unit");
    assert!(e.to_string().contains("[R]"), "{e}");
    // Units named by the header are not assumed.
    assert_eq!(res.units_assumed, None);
    // No units anywhere: µm and h, stated in the results as assumed.
    write_csv(&dir, "frame,x,y,vx,vy", 60, false);
    let res = run_piv_scene(&scene(""), &dir, &dir.join("out4")).unwrap();
    assert_eq!(
        (res.units.length.as_str(), res.units.time.as_str()),
        ("µm", "h")
    );
    let why = res.units_assumed.expect("assumed units are said");
    assert!(
        why.starts_with("assumed lengths in µm and times in h"),
        "{why}"
    );
    let json = std::fs::read_to_string(dir.join("out4/results.json")).unwrap();
    assert!(
        json.contains("\"units_assumed\": \"assumed lengths in µm"),
        "{json}"
    );
    // One unit given: only the other is assumed; both given: none.
    let res = run_piv_scene(&scene("length_unit = \"mm\""), &dir, &dir.join("out5")).unwrap();
    let why = res.units_assumed.unwrap();
    assert!(why.starts_with("assumed times in h:"), "{why}");
    let both = scene("length_unit = \"mm\"\ntime_unit = \"min\"");
    let res = run_piv_scene(&both, &dir, &dir.join("out6")).unwrap();
    assert_eq!(res.units_assumed, None);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_fit_is_named_and_the_measured_curves_are_written() {
    // Uncorrelated vectors: G(q) is flat, so no correlation length can be fitted.
    let dir = tmp("fail");
    write_csv(&dir, "frame,x,y,vx,vy", 60, true);
    let out = dir.join("out");
    let res = run_piv_scene(&scene(""), &dir, &out).unwrap();
    assert!(
        res.xi_transverse.is_none() && res.windowed.is_none(),
        "{:?} {:?}",
        res.failures,
        res.xi_transverse
    );
    assert!(
        res.failures
            .iter()
            .any(|f| f.step == PivStep::PaperStructure
                && f.message.contains("paper's single-parameter G(q)")),
        "{:?}",
        res.failures
    );
    assert!(
        res.failures
            .iter()
            .any(|f| f.step == PivStep::WindowedStructure && f.message.contains("windowed G(q)")),
        "{:?}",
        res.failures
    );
    assert!(
        res.failures
            .iter()
            .all(|f| f.message.contains("lengths in µm")),
        "{:?}",
        res.failures
    );
    // The measured curves are on disk, without fits.
    let g = std::fs::read_to_string(out.join("velocity_structure.csv")).unwrap();
    let header = g.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(
        header.starts_with("q [1/µm],G(q)/<|v|²>,standard_error") && !header.contains("fit"),
        "{header}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(
        json["failures"].as_array().unwrap().len(),
        res.failures.len()
    );
    assert_eq!(json["failures"][0]["step"], "paper_structure");
    // The windowed fit is what the run is for: its failure fails the run.
    assert!(!res.requested_fits_made());
    // The white field: the generator leaves q = 0 and the Nyquist lines ix = 12, iy = 10 empty
    // (1 + 20 + 24 − 1 = 44 of 480 bins), so with each frame normalised by its mean square every
    // other vector has G = 480/436, except a shell holding the Nyquist vector (12, 0).
    let g = &res.curves[0];
    for ((m, se), q) in g.y.iter().zip(&g.se).zip(&g.x) {
        if *q < 0.99 * std::f64::consts::PI / 16.0 {
            assert!((m - 480.0 / 436.0).abs() < 5.0 * se, "G({q}) = {m} ± {se}");
        }
    }
    // The command's G(q) panel names the fits that failed in its title; exit 1.
    let code = experiment(&[
        &dir.join("series.csv").display().to_string(),
        "--frame-interval",
        "0.5",
        "--blocks",
        "6",
        "--out",
        &dir.join("cmd").display().to_string(),
    ]);
    assert_eq!(code, std::process::ExitCode::from(1));
    let svg = std::fs::read_to_string(dir.join("cmd/series/plots/velocity_structure.svg")).unwrap();
    assert!(
        svg.contains("(the paper&apos;s G(q) fit, the windowed G(q) fit failed)")
            || svg.contains("(the paper's G(q) fit, the windowed G(q) fit failed)"),
        "the G(q) panel does not name its failed fits"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_series_that_cannot_be_measured_is_refused() {
    let dir = tmp("bad");
    // One frame: no autocorrelation.
    write_csv(&dir, "frame,x,y,vx,vy", 1, false);
    assert!(run_piv_scene(&scene(""), &dir, &dir.join("o1")).is_err());
    // A frame of zeros: no rms to normalise by.
    let mut csv = String::from("frame,x,y,vx,vy\n");
    for k in 0..30 {
        for j in 0..8 {
            for i in 0..8 {
                let v = if k == 7 {
                    0.0
                } else {
                    ((i * 7 + j * 3 + k * 11) % 13) as f64 - 6.0
                };
                csv.push_str(&format!("{k},{},{},{v},{}\n", 16 * i, 16 * j, -v));
            }
        }
    }
    std::fs::write(dir.join("series.csv"), csv).unwrap();
    let e = run_piv_scene(&scene(""), &dir, &dir.join("o2")).unwrap_err();
    assert!(e.to_string().contains("rms speed is zero"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A trajectory through PIV windows, written and read back: the CSV holds exactly the fields
/// `PivView` samples (shortest round-trip floats), a uniform flow is seen as itself in every
/// window, and a frame without velocities is refused by number.
#[test]
fn a_trajectory_seen_through_piv_reads_back_exactly() {
    use swirl::geometry::{PeriodicBox, Vec2};
    use swirl::io::Frame;
    let dir = tmp("view");
    let domain = PeriodicBox::new(24.0, 18.0).unwrap();
    let cells: Vec<Vec2> = (0..400)
        .map(|k| {
            Vec2::new(
                (k as f64 * 0.618_034 * 24.0) % 24.0,
                (k as f64 * 0.414_214 * 18.0) % 18.0,
            )
        })
        .collect();
    let frames: Vec<Frame> = (0..5)
        .map(|t| Frame {
            positions: cells
                .iter()
                .map(|r| r + Vec2::new(0.3 * t as f64, 0.0))
                .collect(),
            velocities: Some(
                cells
                    .iter()
                    .map(|r| Vec2::new((r.y / 3.0).sin(), 0.1 * t as f64))
                    .collect(),
            ),
            ..Frame::default()
        })
        .collect();
    let used: Vec<&Frame> = frames.iter().collect();
    let path = dir.join("piv.csv");
    let grid = |units| swirl::scene::PivGrid {
        domain,
        spacing: 3.0,
        overlap: 0.5,
        units,
        displacement_interval: None,
        field_of_view: None,
    };
    let r = swirl::scene::write_piv_view(&used, "t.gsd", &grid(Some(("µm", "h"))), &path).unwrap();
    assert_eq!(r.shape, [8, 6]);
    let back = swirl::analysis::read_piv_csv(&path, 0.5, None).unwrap();
    assert_eq!(
        (back.units.length.as_str(), back.units.time.as_str()),
        ("µm", "h")
    );
    let view = swirl::analysis::PivView::new(domain, 3.0, 0.5).unwrap();
    for (f, got) in frames.iter().zip(back.series.frames()) {
        let want = view
            .sample(&f.positions, f.velocities.as_ref().unwrap())
            .unwrap();
        for (k, (a, b)) in want.velocity().iter().zip(got.velocity()).enumerate() {
            if want.is_valid(k) {
                assert_eq!(
                    (a.x.to_bits(), a.y.to_bits()),
                    (b.x.to_bits(), b.y.to_bits())
                );
            } else {
                assert!(!got.is_valid(k));
            }
        }
    }
    // A uniform flow: every window with a cell sees it exactly.
    let uniform = Frame {
        positions: cells.clone(),
        velocities: Some(vec![Vec2::new(0.25, -0.5); cells.len()]),
        ..Frame::default()
    };
    let f = view
        .sample(&uniform.positions, uniform.velocities.as_ref().unwrap())
        .unwrap();
    assert!(
        f.velocity()
            .iter()
            .enumerate()
            .all(|(k, v)| !f.is_valid(k) || *v == Vec2::new(0.25, -0.5))
    );
    let bare = Frame {
        positions: cells.clone(),
        ..Frame::default()
    };
    let e = swirl::scene::write_piv_view(&[&frames[0], &bare], "t.gsd", &grid(None), &path)
        .unwrap_err();
    assert!(
        e.to_string().contains("frame 1") && e.to_string().contains("velocities"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The speeds of a Gaussian field: each frame's mean speed by hand, and the distribution of
/// `s = |v|/⟨|v|⟩` against the Rayleigh law `p(s) = (π/2) s e^{−π s²/4}` of 2-D Gaussian
/// velocities (bin averages of the density, within five of the band's standard errors).
#[test]
fn the_speeds_of_a_gaussian_field() {
    let dir = tmp("speeds");
    write_csv(&dir, "frame,x,y,vx,vy", 60, true);
    let res = run_piv_scene(&scene(""), &dir, &dir.join("out")).unwrap();
    let data = swirl::analysis::read_piv_csv(
        &dir.join("series.csv"),
        0.5,
        Some(swirl::analysis::Units::new("µm", "h")),
    )
    .unwrap();
    let mean = res
        .curves
        .iter()
        .find(|c| c.name.as_str() == "mean_speed")
        .unwrap();
    for (k, f) in data.series.frames().iter().enumerate() {
        let want = f.velocity().iter().map(|v| v.norm()).sum::<f64>() / f.velocity().len() as f64;
        assert!((mean.y[k] - want).abs() < 1e-12 * want);
        assert!((mean.x[k] - 0.5 * k as f64).abs() < 1e-12);
    }
    assert_eq!(mean.y_label, "<|v|> [µm/h]");
    let p = res
        .curves
        .iter()
        .find(|c| c.name == swirl::scene::Observable::SpeedDistribution.into())
        .unwrap();
    let cdf = |s: f64| 1.0 - (-std::f64::consts::PI * s * s / 4.0).exp();
    // The vectors of a white field are independent: a bin of probability P among n = 60 × 480
    // speeds has the binomial error √(P(1 − P)/n)/width on the density.
    let n = 60.0 * 480.0;
    let (mut band2, mut binom2) = (0.0, 0.0);
    for ((s, d), se) in p.x.iter().zip(&p.y).zip(&p.se) {
        let prob = cdf(s + 0.05) - cdf(s - 0.05);
        let binomial = (prob * (1.0 - prob) / n).sqrt() / 0.1;
        assert!(
            (d - prob / 0.1).abs() < 4.0 * binomial + 1e-9,
            "P({s}) = {d} vs {} ± {binomial}",
            prob / 0.1
        );
        band2 += se * se;
        binom2 += binomial * binomial;
    }
    // The band (from 6 blocks of frames) has the binomial size on average.
    let ratio = (band2 / binom2).sqrt();
    assert!((0.6..1.6).contains(&ratio), "band / binomial = {ratio}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `swirl experiment` on two series: each series' folder holds the PIV scene's results, and the
/// report's numbers are those results.
#[test]
fn the_experiment_command_reports_each_series() {
    let dir = tmp("experiment");
    write_csv(&dir, "frame,x [µm],y [µm],vx [µm/h],vy [µm/h]", 60, false);
    std::fs::copy(dir.join("series.csv"), dir.join("second.csv")).unwrap();
    let out = dir.join("out");
    let code = experiment(&[
        &dir.join("series.csv").display().to_string(),
        &dir.join("second.csv").display().to_string(),
        "--frame-interval",
        "0.5",
        "--blocks",
        "6",
        "--window",
        "16",
        "--no-plots",
        "--out",
        &out.display().to_string(),
    ]);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The same series as a scene: the report carries its windowed ξ_T and τ, and its failures
    // (the exit code says whether there were any).
    let text = "name = \"s\"\n[piv]\ncsv = \"series.csv\"\nframe_interval = 0.5\n[fit]\nblocks = 6\nwindow = 16.0\n";
    let s = PivScene::from_toml(text, "s.toml").unwrap();
    let res = run_piv_scene(&s, &dir, &dir.join("scene")).unwrap();
    // The exit code follows the windowed fits alone; the paper's reference fit failing, or a
    // curve, is reported but is no error.
    let windowed_failed = res.failures.iter().any(|f| {
        matches!(
            f.step,
            PivStep::WindowedStructure | PivStep::WindowedAutocorrelation
        )
    });
    assert_eq!(code == std::process::ExitCode::SUCCESS, !windowed_failed);
    assert_eq!(
        report.contains("## Fits that failed"),
        !res.failures.is_empty()
    );
    for f in &res.failures {
        assert_eq!(report.matches(f.message.as_str()).count(), 2, "{f}");
    }
    let w = res.windowed.unwrap();
    let (xi, se, [lo, hi]) = (
        w.xi_transverse.value,
        w.xi_transverse.standard_error,
        w.xi_transverse.interval,
    );
    // The cells `v ± se [lo, hi] µm` (4 and 2 significant figures) of the two series.
    let near = |a: f64, b: f64, digits: i32| (a / b - 1.0).abs() <= 0.5 * 10f64.powi(1 - digits);
    let matching = intervals(&report, "µm")
        .into_iter()
        .filter(|c| {
            near(c[0], xi, 4) && near(c[1], se, 2) && near(c[2], lo, 4) && near(c[3], hi, 4)
        })
        .count();
    assert_eq!(matching, 2, "{xi} ± {se} [{lo}, {hi}] in\n{report}");
    // τ: in the report when it was fitted, "failed" in its cell when not.
    match w.persistence_time {
        Some(e) => assert!(
            intervals(&report, "h")
                .iter()
                .any(|c| near(c[0], e.value, 4))
        ),
        None => assert!(report.contains("failed (see below)"), "{report}"),
    }
    for stem in ["series", "second"] {
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(stem).join("results.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(json["windowed"]["xi_transverse"][0].as_f64().unwrap(), xi);
        assert!(out.join(stem).join("speed_distribution.csv").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every `v ± se [lo, hi] UNIT` in a report, as numbers.
fn intervals(report: &str, unit: &str) -> Vec<[f64; 4]> {
    let mut out = Vec::new();
    for cell in report.split('|') {
        let cell = cell.trim();
        let Some(rest) = cell.strip_suffix(&format!("] {unit}")) else {
            continue;
        };
        let num = |t: &str| t.trim().parse::<f64>().ok();
        let parsed = (|| {
            let (v, rest) = rest.split_once(" ± ")?;
            let (se, rest) = rest.split_once(" [")?;
            let (lo, hi) = rest.split_once(", ")?;
            Some([num(v)?, num(se)?, num(lo)?, num(hi)?])
        })();
        out.extend(parsed);
    }
    out
}

/// Panel A: the first frame drawn as one arrow (shaft and head) per present vector and one
/// cross (two strokes) per masked one.
#[test]
fn the_field_of_view_draws_each_vector() {
    let dir = tmp("quiver");
    write_csv(&dir, "frame,x,y,vx,vy", 8, false);
    let text = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Mask every 7th vector of frame 0 (480 vectors: 69 masked).
    for (i, l) in lines.iter_mut().enumerate().skip(1).take(480) {
        if (i - 1) % 7 == 0 {
            let p: Vec<&str> = l.split(',').collect();
            *l = format!("{},{},{},NaN,NaN", p[0], p[1], p[2]);
        }
    }
    std::fs::write(dir.join("series.csv"), lines.join("\n") + "\n").unwrap();
    let out = dir.join("out");
    let _ = experiment(&[
        &dir.join("series.csv").display().to_string(),
        "--frame-interval",
        "0.5",
        "--blocks",
        "2",
        "--out",
        &out.display().to_string(),
    ]);
    let svg = std::fs::read_to_string(out.join("series/plots/field_of_view.svg")).unwrap();
    let (valid, masked) = (480 - 69, 69);
    assert_eq!(svg.matches("<line").count(), 2 * masked);
    let polylines = svg.matches("<polyline").count();
    // Two per arrow, and a few for the axes.
    assert!(
        (2 * valid..2 * valid + 40).contains(&polylines),
        "{polylines} polylines"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The rows `(frame, x, y, vx, vy)` of a CSV written by [`write_csv`].
fn csv_rows(dir: &Path) -> Vec<[f64; 5]> {
    let text = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let row = |l: &str| -> [f64; 5] {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        [v[0], v[1], v[2], v[3], v[4]]
    };
    text.lines().skip(1).map(row).collect()
}

/// Writes the CSV's frames as one file per frame, `frame_1 … frame_N` (so that a name sort
/// would put frame_10 before frame_2), each line made by `line`.
fn write_frames(dir: &Path, head: &str, line: &dyn Fn(&[f64; 5]) -> String) -> PathBuf {
    let rows = csv_rows(dir);
    let folder = dir.join(format!("frames-{}", head.len()));
    std::fs::create_dir_all(&folder).unwrap();
    let frames = rows.last().unwrap()[0] as usize + 1;
    for k in 0..frames {
        let mut text = format!("{head}\n");
        for r in rows.iter().filter(|r| r[0] as usize == k) {
            text.push_str(&line(r));
            text.push('\n');
        }
        std::fs::write(folder.join(format!("frame_{}.txt", k + 1)), text).unwrap();
    }
    folder
}

fn frames_scene(folder: &Path, keys: &str) -> PivScene {
    source_scene(&format!("frames = \"{}\"", folder.display()), keys)
}

/// ImageJ, OpenPIV and PIVlab exports of one series give the CSV's numbers: bit for bit where
/// the unit conversion is exact in binary (pixels of 0.25 µm, frames of 0.5 h), to 1e-12 where
/// it is not (PIVlab's metres and seconds); the frames are read in their numbers' order.
#[test]
fn per_frame_exports_give_the_csv_results() {
    let dir = tmp("formats");
    write_csv(&dir, "frame,x [µm],y [µm],vx [µm/h],vy [µm/h]", 30, false);
    let truth = run_piv_scene(&scene(""), &dir, &dir.join("csv")).unwrap();
    // 0.25 µm pixels and 0.5 h frames: x/0.25 px, a displacement of v·0.5/0.25 px per frame.
    let px = |r: &[f64; 5]| {
        format!(
            "{} {} {} {}",
            r[1] * 4.0,
            r[2] * 4.0,
            r[3] * 2.0,
            r[4] * 2.0
        )
    };
    let imagej = write_frames(&dir, "# ImageJ PIV", &px);
    let openpiv = write_frames(&dir, "# x y u v flags mask", &|r| format!("{} 0 0", px(r)));
    let si = |r: &[f64; 5]| {
        let v = |u: f64| u * 1e-6 / 3600.0;
        format!("{},{},{},{},1", r[1] * 1e-6, r[2] * 1e-6, v(r[3]), v(r[4]))
    };
    let pivlab = write_frames(&dir, "x [m],y [m],u [m/s],v [m/s],Vector type [-]", &si);
    let exact = [
        (imagej, "format = \"imagej\"\npixel_size = 0.25"),
        (openpiv, "format = \"openpiv\"\npixel_size = 0.25"),
    ];
    for (k, (folder, keys)) in exact.iter().enumerate() {
        let res = run_piv_scene(
            &frames_scene(folder, keys),
            &dir,
            &dir.join(format!("e{k}")),
        )
        .unwrap();
        assert_eq!(
            (res.units.length.as_str(), res.units.time.as_str()),
            ("µm", "h")
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        for (a, b) in res.curves.iter().zip(&truth.curves) {
            assert_eq!(a.name, b.name);
            assert_eq!((bits(&a.x), bits(&a.y)), (bits(&b.x), bits(&b.y)), "{keys}");
        }
    }
    let res = run_piv_scene(
        &frames_scene(&pivlab, "format = \"pivlab\""),
        &dir,
        &dir.join("p"),
    )
    .unwrap();
    for (a, b) in res.curves.iter().zip(&truth.curves) {
        for (p, q) in a.y.iter().zip(&b.y) {
            let close = (p - q).abs() <= 1e-12 * q.abs().max(1e-300) || (p.is_nan() && q.is_nan());
            assert!(close, "{}: {p} against {q}", a.name);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A folder with a frame missing from its numbering, without `format`, or pixels without a
/// pixel size is refused with the reason.
#[test]
fn a_folder_of_frames_is_checked() {
    let dir = tmp("folder-checks");
    write_csv(&dir, "frame,x,y,vx,vy", 6, false);
    let folder = write_frames(&dir, "#", &|r| {
        format!("{} {} {} {}", r[1], r[2], r[3], r[4])
    });
    std::fs::remove_file(folder.join("frame_4.txt")).unwrap();
    let s = frames_scene(&folder, "format = \"imagej\"\npixel_size = 1.0");
    let e = run_piv_scene(&s, &dir, &dir.join("out"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("from 3 to 5") && e.contains("frame_3.txt to frame_5.txt"),
        "{e}"
    );
    let text = |keys: &str| format!("[piv]\nframes = \"f\"\nframe_interval = 1.0\n{keys}\n[fit]\n");
    let keyed = |keys: &str| match PivScene::from_toml(
        &format!("name = \"s\"\n{}", text(keys)),
        "s.toml",
    ) {
        Err(SceneError::Value { key, .. }) => key,
        other => panic!("{other:?}"),
    };
    assert_eq!(keyed(""), "piv.format");
    assert_eq!(keyed("format = \"imagej\""), "piv.pixel_size");
    assert_eq!(
        keyed("format = \"pivlab\"\npixel_size = 2.0"),
        "piv.pixel_size"
    );
    assert_eq!(
        keyed("format = \"openpiv\"\npixel_size = -1.0"),
        "piv.pixel_size"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--moduli-from`: the ratio comes from the scene's packing, as a run of that scene predicts
/// its moduli when its transient is 0 (the same packing relaxed by the run's own path), and
/// every fit is repeated at it.
#[test]
fn moduli_from_a_scene_give_a_second_ratio() {
    let dir = tmp("moduli-from");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/soft-disks-quick.toml"),
    )
    .unwrap()
    .replace("transient = 200.0", "transient = 0.0")
    .replace("duration = 4000.0", "duration = 20.0")
    .replace("blocks = 20", "blocks = 4")
    .replace("max_lag = 1000.0", "max_lag = 10.0")
    .replace("max_lag = 100.0", "max_lag = 10.0");
    let scene_file = dir.join("packing.toml");
    std::fs::write(&scene_file, &text).unwrap();
    let scene = swirl::scene::Scene::from_toml(&text, "packing.toml").unwrap();
    let run = swirl::scene::run_scene(&scene, &dir.join("run"), &mut |_, _| {}).unwrap();
    let by_run = run.moduli.unwrap();
    let m = swirl::scene::packing_moduli(&scene).unwrap();
    for (a, b) in [(m.bulk, by_run.bulk), (m.shear, by_run.shear)] {
        assert!((a / b - 1.0).abs() < 1e-6, "{a} against the run's {b}");
    }
    let ratio = 1.0 + m.bulk / m.shear;
    assert!((2.0..6.0).contains(&ratio), "{ratio}");
    write_csv(&dir, "frame,x [µm],y [µm],vx [µm/h],vy [µm/h]", 60, false);
    let out = dir.join("out");
    experiment(&[
        &dir.join("series.csv").display().to_string(),
        "--frame",
        "0.5",
        "--blocks",
        "6",
        "--window",
        "16",
        "--no-plots",
        "--moduli-from",
        &scene_file.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The ratio as a physicist prints it: its SE to two significant digits, the value to the
    // same decimal (no `± 0.00`).
    let line = report
        .lines()
        .find(|l| l.contains("## Fits at (B+μ)/μ = ") && l.contains("from the packing"))
        .unwrap();
    let text = line
        .split("(B+μ)/μ = ")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap();
    let (value, se) = text.split_once(" ± ").unwrap();
    let decimals = value.split_once('.').map_or(0, |(_, d)| d.len());
    assert_eq!(
        se.split_once('.').map_or(0, |(_, d)| d.len()),
        decimals,
        "{line}"
    );
    let digits: String = se.chars().filter(char::is_ascii_digit).collect();
    assert_eq!(digits.trim_start_matches('0').len(), 2, "{line}");
    let half = 0.5 * 10f64.powi(-(decimals as i32));
    assert!(
        (value.parse::<f64>().unwrap() - ratio).abs() <= half,
        "{line} against {ratio}"
    );
    // The second fit is the series' scene at that ratio.
    let s = format!(
        "name = \"s\"\n[piv]\ncsv = \"series.csv\"\nframe_interval = 0.5\n[fit]\nblocks = 6\nwindow = 16.0\nmodulus_ratio = {ratio}\n"
    );
    let direct = run_piv_scene(
        &PivScene::from_toml(&s, "s.toml").unwrap(),
        &dir,
        &dir.join("d"),
    )
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("series/moduli-from/results.json")).unwrap(),
    )
    .unwrap();
    let xi = |v: &serde_json::Value| v["windowed"]["xi_transverse"][0].as_f64();
    let direct_json = serde_json::to_value(&direct).unwrap();
    assert_eq!(xi(&json), xi(&direct_json));
    assert!(xi(&json).is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_vectors_are_displacements_unless_a_field_is_synthetic_or_the_scene_says_so() {
    let dir = tmp("vectors");
    let synthetic = |velocity: &str| {
        let text = format!(
            "name = \"v\"\nseed = 3\n[piv]\nsynthetic = {{ nx = 24, ny = 20, spacing = 16.0, \
             frames = 120, xi_transverse = 40.0, correlation_time = 1.5 }}\n\
             frame_interval = 0.5\n{velocity}\n[fit]\nblocks = 6\n"
        );
        PivScene::from_toml(&text, "v.toml").unwrap()
    };
    let run = |s: &PivScene, out: &str| run_piv_scene(s, &dir, &dir.join(out)).unwrap();
    use swirl::scene::PivVelocity::{Displacement, Instantaneous};
    assert_eq!(synthetic("").piv.velocity(), Instantaneous);
    assert_eq!(scene("").piv.velocity(), Displacement);
    let instant = run(&synthetic(""), "i");
    let moved = run(&synthetic("velocity = \"displacement\""), "d");
    let (wi, wd) = (instant.windowed.unwrap(), moved.windowed.unwrap());
    assert_eq!((wi.velocity, wd.velocity), (Instantaneous, Displacement));
    // The same ξ_T (G(q) does not depend on it); a displacement model, whose averaging
    // lengthens the correlation it predicts, needs a shorter τ for the same data.
    assert_eq!(wi.xi_transverse, wd.xi_transverse);
    let (ti, td) = (wi.persistence_time.unwrap(), wd.persistence_time.unwrap());
    assert!(
        td.value < ti.value,
        "τ {} (displacement) against {}",
        td.value,
        ti.value
    );
    // Panel D draws the windowed τ fit, normalised to 1 at lag 0; results.json names the model.
    let d = &moved.curves[2];
    let w = d
        .predictions
        .iter()
        .find(|p| p.label == "windowed fit")
        .unwrap();
    assert_eq!(w.values[0], 1.0);
    let json = std::fs::read_to_string(dir.join("d/results.json")).unwrap();
    assert!(json.contains("\"velocity\": \"displacement\""), "{json}");
}

#[test]
fn blocks_come_from_the_fields_correlation_time_and_a_short_series_says_so() {
    let dir = tmp("blocks");
    let synthetic = |frames: usize, tc: f64, blocks: &str| {
        let text = format!(
            "name = \"b\"\nseed = 5\n[piv]\nsynthetic = {{ nx = 24, ny = 20, spacing = 16.0, \
             frames = {frames}, xi_transverse = 40.0, correlation_time = {tc} }}\n\
             frame_interval = 0.5\n[fit]\n{blocks}\n"
        );
        PivScene::from_toml(&text, "b.toml").unwrap()
    };
    // Frames correlated as e^{−t/2.5}: 5 frames. Blocks of three correlation times (15 frames)
    // or of the longest lag (60 frames, a tenth of 600), whichever is longer: 10 blocks.
    let r = run_piv_scene(&synthetic(600, 2.5, ""), &dir, &dir.join("long")).unwrap();
    let b = &r.blocks;
    let t_c = b.correlation_time.unwrap();
    assert!(
        (t_c / 5.0 - 1.0).abs() < 0.15,
        "t_c = {t_c} frames, generated 5"
    );
    assert_eq!((b.blocks, b.frames_per_block, b.given), (10, 60, false));
    assert!(b.too_short.is_none());
    assert_eq!(r.windowed.unwrap().jackknife_blocks, 10);
    // 40 frames correlated over 40: too short, and said so; given blocks are taken as given.
    let r = run_piv_scene(&synthetic(40, 20.0, ""), &dir, &dir.join("short")).unwrap();
    let why = r
        .blocks
        .too_short
        .expect("a 40-frame series correlated over 40 frames");
    assert!(
        why.contains("no block length can be trusted") || why.contains("Record longer"),
        "{why}"
    );
    let r = run_piv_scene(&synthetic(40, 20.0, "blocks = 4"), &dir, &dir.join("given")).unwrap();
    assert_eq!(
        (r.blocks.blocks, r.blocks.given, r.blocks.too_short),
        (4, true, None)
    );
}

/// `swirl analyse --piv-spacing` names the trajectory's units in `piv.csv`'s header (the
/// simulation's own `L` and `T` unless told), so that `experiment` reads them instead of
/// assuming µm and h.
#[test]
fn a_piv_view_names_its_units() {
    let dir = tmp("view-units");
    let mut text = String::new();
    for k in 0..4 {
        let positions: Vec<swirl::geometry::Vec2> = (0..16)
            .map(|i| {
                swirl::geometry::Vec2::new((i % 4) as f64 * 2.5 + 1.0, (i / 4) as f64 * 2.5 + 1.0)
            })
            .collect();
        let velocities = (0..16)
            .map(|i| swirl::geometry::Vec2::new(0.01 * (i + k) as f64, -0.02 * i as f64))
            .collect();
        let f = swirl::io::Frame {
            time: Some(k as f64),
            domain: Some([10.0, 10.0]),
            species: vec!["C".into(); 16],
            positions,
            velocities: Some(velocities),
            radii: None,
            polarities: None,
            ids: None,
        };
        swirl::io::xyz::append_xyz_frame(&mut text, &f);
    }
    let xyz = dir.join("t.xyz");
    std::fs::write(&xyz, text).unwrap();
    let header = |extra: &[&str], out: &str| {
        let o = dir.join(out);
        let mut args = vec![
            "swirl",
            "analyse",
            xyz.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
        ];
        args.extend(["--piv-spacing", "2.5", "--no-plots", "--r-max", "4"]);
        args.extend(extra);
        let code = swirl::cli::main_from(args.iter().map(|a| a.to_string()));
        assert_eq!(code, std::process::ExitCode::SUCCESS);
        let csv = std::fs::read_to_string(o.join("piv.csv")).unwrap();
        csv.lines().next().unwrap().to_string()
    };
    assert_eq!(header(&[], "a"), "frame,x [L],y [L],vx [L/T],vy [L/T]");
    assert_eq!(
        header(&["--length-unit", "µm", "--time-unit", "min"], "b"),
        "frame,x [µm],y [µm],vx [µm/min],vy [µm/min]"
    );
    // A unit that would break the header is refused, naming the flag.
    let o = dir.join("c");
    let bad = [
        "swirl",
        "analyse",
        xyz.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
    ]
    .iter()
    .chain(&["--piv-spacing", "2.5", "--r-max", "4", "--time-unit", "m/s"])
    .map(|a| a.to_string())
    .collect::<Vec<_>>();
    assert_eq!(swirl::cli::main_from(bad), std::process::ExitCode::from(2));
    // Read back as a PIV series: the header's units, none assumed.
    let data = swirl::analysis::read_piv_csv_or(
        &dir.join("a/piv.csv"),
        1.0,
        swirl::analysis::Units::new("µm", "h"),
    )
    .unwrap();
    assert!(data.units_named);
    assert_eq!(
        (data.units.length.as_str(), data.units.time.as_str()),
        ("L", "T")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Displacements over the frame interval, seen through a field of view: cells carried by a
/// uniform flow across the box's edge (positions wrapped) are seen moving at that flow in every
/// window of the first 5 × 4 grid points, over one frame fewer; dividing cells are matched by
/// id; a field of view larger than the box is refused by name.
#[test]
fn displacements_over_the_frame_interval_in_a_field_of_view() {
    use swirl::geometry::{PeriodicBox, Vec2};
    use swirl::io::Frame;
    let dir = tmp("displacement");
    let domain = PeriodicBox::new(24.0, 18.0).unwrap();
    let flow = Vec2::new(0.75, -0.5);
    let dt = 0.4;
    let frames: Vec<Frame> = (0..4)
        .map(|t| {
            let positions: Vec<Vec2> = (0..400)
                .map(|k| {
                    let r = Vec2::new(
                        (k as f64 * 0.618_034 * 24.0) % 24.0,
                        (k as f64 * 0.414_214 * 18.0) % 18.0,
                    ) + flow * (dt * t as f64);
                    Vec2::new(r.x.rem_euclid(24.0), r.y.rem_euclid(18.0))
                })
                .collect();
            // Ids in reverse order from frame 2 on: matched by id, not by index.
            let ids: Vec<u64> = (0..400u64).collect();
            let (positions, ids) = match t {
                0 | 1 => (positions, ids),
                _ => (
                    positions.into_iter().rev().collect(),
                    ids.into_iter().rev().collect(),
                ),
            };
            Frame {
                positions,
                ids: Some(ids),
                ..Frame::default()
            }
        })
        .collect();
    let used: Vec<&Frame> = frames.iter().collect();
    let grid = |field_of_view| swirl::scene::PivGrid {
        domain,
        spacing: 3.0,
        overlap: 0.5,
        units: Some(("µm", "h")),
        displacement_interval: Some(dt),
        field_of_view,
    };
    let path = dir.join("piv.csv");
    let r = swirl::scene::write_piv_view(&used, "t.gsd", &grid(Some([5, 4])), &path).unwrap();
    assert_eq!((r.shape, r.frames), ([5, 4], 3));
    let back = swirl::analysis::read_piv_csv(&path, dt, None).unwrap();
    assert_eq!(back.series.frames().len(), 3);
    for f in back.series.frames() {
        assert_eq!(f.shape(), (5, 4));
        for (k, v) in f.velocity().iter().enumerate() {
            if f.is_valid(k) {
                assert!((v - flow).norm() < 1e-12, "{v:?}");
            }
        }
    }
    let e = swirl::scene::write_piv_view(&used, "t.gsd", &grid(Some([9, 4])), &path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("field of view") && e.contains("8 × 6"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
