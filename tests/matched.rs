//! The simulations matched to an experiment (`swirl experiment --simulate`): each template
//! rebuilt in the experiment's field of view, cell area, v0, τ and μ/ζ, and run and seen through
//! the experiment's PIV grid.

use std::path::{Path, PathBuf};

use swirl::scene::{MatchedKind, Matching, Model, matched_scene, packing_moduli};

fn matching() -> Matching {
    Matching {
        field_of_view: [352.0, 264.0],
        cell_area: 380.0,
        frame_interval: 1.0 / 6.0,
        duration: 4.0,
        speed: Some(50.0),
        persistence_time: Some(3.0),
        shear_over_friction: Some(5000.0),
        units: swirl::scene::UnitNames {
            length: "µm".into(),
            time: "h".into(),
        },
        seed: None,
    }
}

/// Box, cells, v0, τ and frames as asked; the stiffness scaled so that a fresh measurement of
/// the scene's packing gives the asked μ/ζ (μ ∝ k: the same relaxed packing, a scaled Hessian).
#[test]
fn matched_scenes_take_the_experiments_numbers() {
    let m = matching();
    for kind in MatchedKind::ALL {
        let s = matched_scene(kind, &m).unwrap().scene;
        let d = &s.dynamics;
        assert_eq!((d.speed, d.persistence_time), (Some(50.0), 3.0));
        assert_eq!(d.snapshot_interval, 1.0 / 6.0);
        let steps = d.snapshot_interval / d.dt;
        assert!(
            (steps - steps.round()).abs() < 1e-9,
            "{steps} steps per frame"
        );
        assert!(d.transient >= 12.0, "transient {} below 4τ", d.transient);
        match &s.model {
            Model::SoftDisks(disks) => {
                assert_eq!(disks.sides(), [352.0, 264.0]);
                // N = φ Lx Ly/(π σ̄²) disks: one per 380 µm².
                let r = disks.mean_radius();
                let per_cell = std::f64::consts::PI * r * r / disks.packing_fraction;
                assert!((per_cell / 380.0 - 1.0).abs() < 1e-12, "{per_cell}");
            }
            Model::Spv(c) => {
                assert_eq!(c.cells, (352.0f64 * 264.0 / 380.0).round() as usize);
                assert!((c.box_aspect.unwrap() - 0.75).abs() < 1e-15);
                // The template's K r̄² = Γ at the new radius.
                let r = c.radius.unwrap();
                assert!((c.area_stiffness * r * r / c.perimeter_stiffness - 1.0).abs() < 1e-12);
            }
        }
        let mu = packing_moduli(&s).unwrap().shear / d.friction;
        assert!((mu / 5000.0 - 1.0).abs() < 1e-6, "{kind:?}: μ/ζ = {mu}");
    }
}

/// What the experiment did not fit is the template's, and said so.
#[test]
fn a_missing_fit_keeps_the_templates_value_and_says_so() {
    let m = Matching {
        speed: None,
        persistence_time: None,
        shear_over_friction: None,
        ..matching()
    };
    let ms = matched_scene(MatchedKind::Dividing, &m).unwrap();
    assert_eq!(ms.scene.dynamics.speed, Some(90.0));
    assert_eq!(ms.scene.dynamics.persistence_time, 2.5);
    let notes = ms.notes.join("\n");
    for word in [
        "v0 = 90",
        "τ = 2.5",
        "stiffness of the template",
        "division",
    ] {
        assert!(notes.contains(word), "{word} in {notes}");
    }
    let bad = Matching {
        cell_area: -1.0,
        ..matching()
    };
    let e = matched_scene(MatchedKind::Spv, &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cell_area"), "{e}");
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-matched-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A correlated Gaussian series on a 16 × 12 grid of 22 µm (frames every 0.5 h).
fn write_series(path: &Path, frames: u64) {
    let mut csv = String::from("frame,x [µm],y [µm],vx [µm/h],vy [µm/h]\n");
    let t2 = 40.0f64 * 40.0;
    for k in 0..frames {
        let f = swirl::analysis::synthetic_field(
            16,
            12,
            [22.0, 22.0],
            |q| 0.5 / (1.0 + 4.3 * t2 * q * q),
            |q| 0.5 / (1.0 + t2 * q * q),
            900 + k,
        )
        .unwrap();
        for (r, u) in f.positions().iter().zip(f.velocity()) {
            let _ = std::fmt::Write::write_fmt(
                &mut csv,
                format_args!("{k},{},{},{},{}\n", r.x, r.y, 30.0 * u.x, 30.0 * u.y),
            );
        }
    }
    std::fs::write(path, csv).unwrap();
}

/// `--simulate` end to end on a small field of view: every simulation is seen on the
/// experiment's own grid, with one frame per frame interval of the asked duration, and its
/// curves are drawn over the experiment's B, D, E and G.
#[test]
fn simulate_runs_each_matched_simulation_on_the_experiments_grid() {
    let dir = tmp("simulate");
    let csv = dir.join("exp.csv");
    write_series(&csv, 24);
    let out = dir.join("out");
    let args = ["swirl", "experiment"]
        .into_iter()
        .map(String::from)
        .chain([
            csv.display().to_string(),
            "--frame".into(),
            "0.5".into(),
            "--blocks".into(),
            "4".into(),
            "--cell-area".into(),
            "380".into(),
            "--simulate".into(),
            "--simulate-duration".into(),
            "6".into(),
            "--out".into(),
            out.display().to_string(),
        ]);
    swirl::cli::main_from(args);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for kind in MatchedKind::ALL {
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                out.join("exp/simulated")
                    .join(kind.name())
                    .join("piv/results.json"),
            )
            .unwrap(),
        )
        .unwrap();
        assert_eq!(json["grid_points"], serde_json::json!([16, 12]), "{kind:?}");
        // The disks' box is the field of view; the SPV sheet's is set by its cells' target
        // areas (Σ A0 = N π r̄² U[0.85, 1.15] on average), so its grid is within a few 0.1 %.
        let tolerance = if kind == MatchedKind::Spv {
            1e-2
        } else {
            1e-12
        };
        for k in 0..2 {
            let dx = json["grid_spacing"][k].as_f64().unwrap();
            assert!((dx / 22.0 - 1.0).abs() < tolerance, "{kind:?}: {dx}");
        }
        // 6 h of frames every 0.5 h.
        assert_eq!(json["frames"], 12, "{kind:?}");
        assert!(
            report.contains(&format!("| exp | {} |", kind.name())),
            "{report}"
        );
    }
    for name in [
        "velocity_structure",
        "velocity_autocorrelation",
        "mean_speed",
        "speed_distribution",
    ] {
        let svg =
            std::fs::read_to_string(out.join(format!("exp/plots/matched_{name}.svg"))).unwrap();
        // The series side by side (here one) in OUT/NAME.svg.
        let side = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(side.contains("\nexp\n</text>"), "exp in {name}.svg");
        for label in ["exp", "soft-disks", "dividing", "spv"] {
            assert!(
                svg.contains(&format!("\n{label}\n</text>")),
                "{label} in matched_{name}.svg"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
