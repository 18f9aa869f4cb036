//! The calibration of the experiment's windowed fits by the matched simulation (issue #35
//! item 3): a PIV view of a simulated sheet whose ξ_T = √(μτ/ζ), τ and v0 are known, made from
//! another seed and a sheet 3 × 3 fields of view where the calibrating runs' are 2 × 2 (seen
//! through one field of view, not periodic, as a microscope's), is fitted by `swirl experiment --simulate`; the
//! calibrated values' intervals hold the truth.

use std::path::{Path, PathBuf};

use swirl::scene::{MatchedKind, Matching, UnitNames, matched_scene, packing_moduli};

/// The field of view (µm) of the series, a quarter of the sheet.
const FIELD: [f64; 2] = [640.0, 480.0];
/// Grid spacing (µm), windows of twice it (50 % overlap): the paper's.
const SPACING: f64 = 16.0;
/// Frame interval (h), the paper's.
const FRAME: f64 = 1.0 / 6.0;
/// The sheet's sides in fields of view: 3, where the calibrating runs' are 2.
const SHEET: f64 = 3.0;
/// Frames of the series.
const FRAMES: usize = 300;
/// The sheet's persistence time (h), self-propulsion speed (µm/h) and μ/ζ (µm²/h, its
/// stiffness scaled to it, k ≈ 16.6 /h): with R = 11 µm, T_eff = v0²τ/2 ≈ 1.7·10⁻³ in the
/// paper's units (v0/(kR), τk), an active solid, whose ξ_T = √(μτ/ζ) ≈ 49 µm the continuum
/// describes; its fastest fitted mode relaxes in about one frame interval (μ q_max²/ζ ≈ 6 /h).
const TAU: f64 = 3.0;
const V0: f64 = 1.5;
const SHEAR_OVER_FRICTION: f64 = 800.0;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-calibration-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the sheet (`SHEET × SHEET` fields of view, periodic, seed 7) and writes its PIV view
/// over the first field of view, displacements over one frame: `(ξ_T, τ, v0)` of the truth.
fn sheet_seen_through_piv(dir: &Path, csv: &Path) -> [f64; 3] {
    let m = Matching {
        field_of_view: FIELD.map(|l| SHEET * l),
        cell_area: 380.0,
        frame_interval: FRAME,
        duration: (FRAMES + 1) as f64 * FRAME,
        speed: Some(V0),
        persistence_time: Some(TAU),
        shear_over_friction: Some(SHEAR_OVER_FRICTION),
        units: UnitNames {
            length: "µm".into(),
            time: "h".into(),
        },
        seed: Some(7),
    };
    let scene = matched_scene(MatchedKind::SoftDisks, &m).unwrap().scene;
    let mu = packing_moduli(&scene).unwrap().shear / scene.dynamics.friction;
    swirl::scene::run_scene(&scene, &dir.join("sheet"), &mut |_, _| ()).unwrap();
    let gsd = dir.join("sheet/trajectory.gsd");
    let (frames, _) = swirl::io::trajectory::read_trajectory(std::slice::from_ref(&gsd)).unwrap();
    let refs: Vec<&swirl::io::Frame> = frames.iter().collect();
    let [lx, ly] = frames[0].domain.unwrap();
    let grid = swirl::scene::PivGrid {
        domain: swirl::geometry::PeriodicBox::new(lx, ly).unwrap(),
        spacing: SPACING,
        overlap: 0.5,
        units: Some(("µm", "h")),
        displacement_interval: Some(FRAME),
        field_of_view: Some([FIELD[0] / SPACING, FIELD[1] / SPACING].map(|n| n as usize)),
    };
    swirl::scene::write_piv_view(&refs, "sheet", &grid, csv).unwrap();
    [(mu * TAU).sqrt(), TAU, V0]
}

/// Measured (truth ξ_T = 49.0 µm, τ = 3 h, v0 = 1.5 µm/h): the series' raw windowed fits
/// ξ_T 93.9 [69.3, 127] µm (misses the truth: the field of view resolves a ξ_T this large
/// poorly and the frame interval averages its fast modes), τ 3.12 [2.45, 3.99] h, v0 1.59
/// [1.20, 2.10] µm/h; round 1 (given ξ_T 93.9) could not be fitted, rounds 2 and 3 (given 47.0
/// and 59.9) found 73.6 and 124 (slope 2.1); calibrated ξ_T 52.7 [44.3, 62.7] µm, τ 3.70
/// [2.80, 4.90] h, v0 1.34 [0.95, 1.89] µm/h.
#[test]
fn calibrated_intervals_hold_a_simulated_sheets_truth() {
    let dir = tmp("sheet");
    let csv = dir.join("sheet.csv");
    let truth = sheet_seen_through_piv(&dir, &csv);
    let out = dir.join("out");
    let args = ["swirl", "experiment"]
        .into_iter()
        .map(String::from)
        .chain([
            csv.display().to_string(),
            "--frame".into(),
            FRAME.to_string(),
            "--cell-area".into(),
            "380".into(),
            "--simulate".into(),
            "--matched".into(),
            "soft-disks".into(),
            "--out".into(),
            out.display().to_string(),
        ]);
    swirl::cli::main_from(args);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sheet/calibration.json")).unwrap())
            .unwrap();
    for (k, key) in ["xi_transverse", "persistence_time", "speed"]
        .iter()
        .enumerate()
    {
        let cal = &json["calibrated"][key];
        let [lo, hi] = [2, 3].map(|i| cal[i].as_f64().unwrap());
        assert!(
            lo <= truth[k] && truth[k] <= hi,
            "{key}: {truth:?} outside {cal}"
        );
    }
    // Panel D draws the windowed τ model at the calibrated values beside the raw fit's (the
    // model itself is checked against the fit's own curve in tests/piv_dynamics.rs): normalised
    // to 1 at t = 0, within [−1, 1], and another curve than the raw fit's.
    let text = std::fs::read_to_string(out.join("sheet/velocity_autocorrelation.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    // RFC 4180: a header label holding a comma is quoted.
    let (mut header, mut quoted) = (vec![String::new()], false);
    for ch in lines.next().unwrap().chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => header.push(String::new()),
            c => header.last_mut().unwrap().push(c),
        }
    }
    let col = |prefix: &str| {
        header
            .iter()
            .position(|h| h.starts_with(prefix))
            .unwrap_or_else(|| panic!("no {prefix:?} column in {header:?}"))
    };
    let (raw, cal) = (col("windowed fit"), col("calibrated windowed fit"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!((rows[0][cal] - 1.0).abs() < 1e-12, "{}", rows[0][cal]);
    assert!(rows.iter().all(|r| r[cal].abs() <= 1.0 + 1e-12));
    assert!(rows[1..].iter().all(|r| r[cal] != r[raw]));
    std::fs::remove_dir_all(&dir).unwrap();
}
