//! GSD's own Python package (`gsd`, by the GSD authors) as the independent reader and writer:
//! a file swirl writes is read by `gsd.hoomd` with the same values (float32 in the schema's
//! chunks, the exact f64 in swirl's log chunks), and a file `gsd.hoomd` writes is read by swirl
//! with the values the package reports. Needs `python3` with `gsd` and `numpy`: ignored by
//! `cargo test`, so it shows as skipped there; `.ci/gsd-python.sh` installs the package and runs
//! it with `--ignored`, where a missing package fails it rather than passing.

use std::process::Command;

use serde_json::Value;
use swirl::geometry::Vec2;
use swirl::io::Frame;
use swirl::io::gsd::{read_gsd, write_gsd};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/gsd_check.py");

/// The package's JSON for `what` (`read` or `write`) on `path`; fails if Python or gsd is absent.
fn python(what: &str, path: &std::path::Path) -> Vec<Value> {
    let o = Command::new("python3")
        .args([SCRIPT, what, path.to_str().unwrap()])
        .output()
        .expect("python3 runs (install it, or run .ci/gsd-python.sh)");
    assert!(
        o.status.success(),
        "GSD's Python package failed (pip install gsd numpy):\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-gsd-python-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
#[ignore = "needs python3 with GSD's package: run .ci/gsd-python.sh"]
fn gsds_python_package_reads_what_swirl_writes() {
    let d = dir("read");
    let path = d.join("swirl.gsd");
    let n = 5;
    let frame = |k: usize| Frame {
        time: Some(0.1 * k as f64 + 1.0 / 3.0),
        domain: Some([10.0 / 3.0, 4.5]),
        species: (0..n)
            .map(|i| if i == 4 { "R" } else { "C" }.into())
            .collect(),
        positions: (0..n)
            .map(|i| Vec2::new(0.1 * i as f64 + k as f64 / 7.0, -1.0 / (i + 1) as f64))
            .collect(),
        velocities: Some((0..n).map(|i| Vec2::new(1e-3 * i as f64, 2.5e-2)).collect()),
        radii: Some((0..n).map(|i| 0.9 + 0.05 * i as f64).collect()),
        polarities: Some(
            (0..n)
                .map(|i| {
                    let t = 1.1 * i as f64 - 2.0;
                    Vec2::new(t.cos(), t.sin())
                })
                .collect(),
        ),
        ids: None,
    };
    let frames = vec![frame(0), frame(1)];
    write_gsd(&path, &frames, &[100, 200]).unwrap();
    let py = python("read", &path);
    assert_eq!(py.len(), 2);
    for (f, p) in frames.iter().zip(&py) {
        assert_eq!(p["dimensions"], 2);
        assert_eq!(p["N"], n);
        assert_eq!(p["types"], serde_json::json!(["C", "R"]));
        assert_eq!(p["typeid"], serde_json::json!([0, 0, 0, 0, 1]));
        assert_eq!(
            p["box"][0].as_f64().unwrap(),
            f64::from((10.0f64 / 3.0) as f32)
        );
        for i in 0..n {
            let (pos, exact) = (&p["position"][i], &p["log"]["particles/position_f64"][i]);
            assert_eq!(pos[0].as_f64().unwrap(), f64::from(f.positions[i].x as f32));
            assert_eq!(pos[2].as_f64().unwrap(), 0.0);
            assert_eq!(exact[1].as_f64().unwrap(), f.positions[i].y);
            let v = &p["velocity"][i];
            assert_eq!(
                v[1].as_f64().unwrap(),
                f64::from(f.velocities.as_ref().unwrap()[i].y as f32)
            );
            let d = p["diameter"][i].as_f64().unwrap();
            assert_eq!(d, f64::from((2.0 * f.radii.as_ref().unwrap()[i]) as f32));
            let q = &p["orientation"][i];
            let angle = 2.0 * q[3].as_f64().unwrap().atan2(q[0].as_f64().unwrap());
            let n_i = f.polarities.as_ref().unwrap()[i];
            assert!((angle.cos() - n_i.x).abs() < 1e-6 && (angle.sin() - n_i.y).abs() < 1e-6);
        }
        assert_eq!(p["log"]["time"][0].as_f64().unwrap(), f.time.unwrap());
    }
    assert_eq!(py[1]["step"], 200);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
#[ignore = "needs python3 with GSD's package: run .ci/gsd-python.sh"]
fn swirl_reads_what_gsds_python_package_writes() {
    let d = dir("write");
    let path = d.join("python.gsd");
    let py = python("write", &path);
    let (frames, steps) = read_gsd(&path).unwrap();
    assert_eq!(frames.len(), py.len());
    for ((f, s), p) in frames.iter().zip(&steps).zip(&py) {
        assert_eq!(*s, p["step"].as_u64().unwrap());
        assert_eq!(
            f.domain,
            Some([p["box"][0].as_f64().unwrap(), p["box"][1].as_f64().unwrap()])
        );
        let types: Vec<String> = p["types"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_str().unwrap().into())
            .collect();
        for i in 0..f.positions.len() {
            assert_eq!(f.positions[i].x, p["position"][i][0].as_f64().unwrap());
            assert_eq!(f.positions[i].y, p["position"][i][1].as_f64().unwrap());
            assert_eq!(
                f.velocities.as_ref().unwrap()[i].x,
                p["velocity"][i][0].as_f64().unwrap()
            );
            assert_eq!(
                f.radii.as_ref().unwrap()[i],
                0.5 * p["diameter"][i].as_f64().unwrap()
            );
            let id = p["typeid"][i].as_u64().unwrap() as usize;
            assert_eq!(f.species[i], types[id]);
            let q = &p["orientation"][i];
            let angle = 2.0 * q[3].as_f64().unwrap().atan2(q[0].as_f64().unwrap());
            let n_i = f.polarities.as_ref().unwrap()[i];
            assert!((n_i.x - angle.cos()).abs() < 1e-12 && (n_i.y - angle.sin()).abs() < 1e-12);
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}
