//! VTK PolyData: exact tiles of a square lattice in the text swirl writes, and VTK's own reader
//! (`vtkXMLPolyDataReader`, Python) on a scene's series. The second needs Python's `vtk`: it is
//! ignored by `cargo test` (shown as skipped) and run by `.ci/vtk-python.sh`, which installs
//! the package, with `--ignored`; there a missing package fails it.

use swirl::geometry::Vec2;
use swirl::io::Frame;
use swirl::io::vtk::{Shapes, vtp_text};

fn dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-vtk-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The values of the data array `name` in `text`.
fn values(text: &str, name: &str) -> Vec<f64> {
    let at = text.find(&format!("Name=\"{name}\"")).unwrap();
    let body = &text[at..];
    let start = body.find('>').unwrap() + 1;
    let end = body.find("</DataArray>").unwrap();
    body[start..end]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

/// Four cells on a triangular lattice of spacing 1 in a 2 × √3 box: regular hexagonal tiles of
/// side 1/√3, area √3/2, perimeter 2√3, shape index 2√3/(√3/2)^½ ≈ 3.722; each vertex 1/√3 from
/// its cell.
#[test]
fn a_triangular_lattice_has_regular_hexagon_tiles() {
    let h = 3f64.sqrt() / 2.0;
    let f = Frame {
        domain: Some([2.0, 2.0 * h]),
        species: vec!["C".into(); 4],
        positions: vec![
            Vec2::new(0.25, 0.2),
            Vec2::new(1.25, 0.2),
            Vec2::new(0.75, 0.2 + h),
            Vec2::new(1.75, 0.2 + h),
        ],
        velocities: Some(vec![Vec2::new(0.1, -0.2); 4]),
        ..Frame::default()
    };
    let t = vtp_text(&f, Shapes::Tiles).unwrap();
    assert!(
        t.contains("NumberOfPoints=\"24\" NumberOfPolys=\"4\""),
        "{t}"
    );
    let (area, perimeter) = (h, 2.0 * 3f64.sqrt());
    for (name, want) in [
        ("area", area),
        ("perimeter", perimeter),
        ("shape_index", perimeter / area.sqrt()),
    ] {
        let v = values(&t, name);
        assert_eq!(v.len(), 4);
        assert!(v.iter().all(|x| (x - want).abs() < 1e-12), "{name}: {v:?}");
    }
    assert_eq!(values(&t, "offsets"), vec![6.0, 12.0, 18.0, 24.0]);
    assert_eq!(values(&t, "id"), vec![0.0, 1.0, 2.0, 3.0]);
    let p = values(&t, "position");
    for (k, c) in p.chunks(3).enumerate() {
        let cell = f.positions[k / 6];
        let r = (Vec2::new(c[0], c[1]) - cell).norm();
        assert!((r - 1.0 / 3f64.sqrt()).abs() < 1e-12, "{c:?} from {cell:?}");
        assert_eq!(c[2], 0.0);
    }
    assert_eq!(values(&t, "velocity")[..3], [0.1, -0.2, 0.0]);
    // Disks: one vertex each, radii as written.
    let mut d = f.clone();
    d.radii = Some(vec![0.9, 1.0, 1.1, 1.0 / 3.0]);
    let t = vtp_text(&d, Shapes::Points).unwrap();
    assert!(t.contains("NumberOfPoints=\"4\" NumberOfVerts=\"4\""));
    assert_eq!(values(&t, "radius"), vec![0.9, 1.0, 1.1, 1.0 / 3.0]);
    assert_eq!(values(&t, "type"), vec![0.0; 4]);
}

/// A scene's SPV and disk trajectories as `.vtp` series, read by VTK itself: polygon areas
/// that VTK computes from the points equal swirl's `area` and fill the box; perimeters equal;
/// every velocity and radius the same bits as the scene's GSD frames; the collection's times.
#[test]
#[ignore = "needs python3 with VTK's package: run .ci/vtk-python.sh"]
fn vtks_reader_reads_a_scenes_series() {
    let d = dir("scene");
    for (model, shapes) in [
        ("kind = \"spv\"\ncells = 60", "tiles"),
        ("kind = \"soft_disks\"\nbox_side = 10.0", "points"),
    ] {
        let run = |format: &str| {
            let text = format!(
                "name = \"v\"\nseed = 9\n[model]\n{model}\n[dynamics]\n\
                 effective_temperature = 1e-3\npersistence_time = 1.0\ntransient = 0.5\n\
                 duration = 2.0\nsnapshot_interval = 0.5\n[observables]\n\
                 trajectory = {{ every = 1, format = \"{format}\" }}\n"
            );
            let scene = swirl::scene::Scene::from_toml(&text, "v.toml").unwrap();
            swirl::scene::run_scene(
                &scene,
                &d.join(format!("{shapes}-{format}")),
                &mut |_, _| {},
            )
            .unwrap()
        };
        run("vtp");
        run("gsd");
        let (frames, _) =
            swirl::io::gsd::read_gsd(&d.join(format!("{shapes}-gsd/trajectory.gsd"))).unwrap();
        let pvd = d.join(format!("{shapes}-vtp/trajectory/trajectory.pvd"));
        let o = std::process::Command::new("python3")
            .args([
                concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/vtk_check.py"),
                pvd.to_str().unwrap(),
            ])
            .output()
            .expect("python3 runs (install it, or run .ci/vtk-python.sh)");
        assert!(
            o.status.success(),
            "VTK's reader failed (pip install vtk):\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let seen: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(seen.len(), frames.len());
        for (s, f) in seen.iter().zip(&frames) {
            check(s, f, shapes);
        }
        println!("{shapes}: {} files read by VTK", seen.len());
    }
    std::fs::remove_dir_all(&d).unwrap();
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn check(seen: &serde_json::Value, f: &Frame, shapes: &str) {
    let n = f.positions.len();
    assert_eq!(seen["time"].as_f64().unwrap(), f.time.unwrap());
    let v = f.velocities.as_ref().unwrap();
    let flat: Vec<f64> = v.iter().flat_map(|v| [v.x, v.y, 0.0]).collect();
    if shapes == "points" {
        assert_eq!(seen["points"].as_u64().unwrap() as usize, n);
        assert_eq!(seen["verts"].as_u64().unwrap() as usize, n);
        let pd = &seen["point_data"];
        assert_eq!(floats(&pd["radius"]), *f.radii.as_ref().unwrap());
        assert_eq!(floats(&pd["velocity"]), flat);
        return;
    }
    assert_eq!(seen["polys"].as_u64().unwrap() as usize, n);
    let cd = &seen["cell_data"];
    let (area, vtk_area) = (floats(&cd["area"]), floats(&seen["vtk_area"]));
    for (a, b) in area.iter().zip(&vtk_area) {
        assert!((a / b - 1.0).abs() < 1e-12, "area {a} against VTK's {b}");
    }
    let [lx, ly] = f.domain.unwrap();
    let total: f64 = vtk_area.iter().sum();
    assert!(
        (total / (lx * ly) - 1.0).abs() < 1e-12,
        "{total} against {}",
        lx * ly
    );
    for (p, q) in floats(&cd["perimeter"])
        .iter()
        .zip(floats(&seen["vtk_perimeter"]))
    {
        assert!((p / q - 1.0).abs() < 1e-12, "perimeter {p} against {q}");
    }
    assert_eq!(floats(&cd["velocity"]), flat);
}
