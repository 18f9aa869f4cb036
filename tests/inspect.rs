//! `swirl inspect CONFIG --minimise --predict gq`: the sparse path's `G(q)` and `⟨|v|²⟩` of a
//! configuration from a file against the dense eigendecomposition of the same minimum, and the
//! refusals (no box, not a minimum).

use swirl::geometry::{PeriodicBox, QLattice, Vec2};
use swirl::models::{Drive, Potential, SoftDisks};
use swirl::modes::{Chain, ModePredictor, Solver};

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("swirl-inspect-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 64 disks on a jittered square grid in a box of side 14 (φ ≈ 1.03), radii 0.85–1.15: a
/// table `x y radius` as another code would write it.
fn table(path: &std::path::Path) -> f64 {
    let l = 14.0;
    let mut text = String::from("# x y radius\n");
    for k in 0..64 {
        let (i, j) = ((k % 8) as f64, (k / 8) as f64);
        let jitter = ((k * 37 % 11) as f64 - 5.0) * 0.03;
        let r = 0.85 + 0.3 * ((k * 53 % 17) as f64 / 16.0);
        text.push_str(&format!(
            "{} {} {r}\n",
            (i + 0.5) * l / 8.0 + jitter,
            (j + 0.5) * l / 8.0 - jitter
        ));
    }
    std::fs::write(path, text).unwrap();
    l
}

fn swirl(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_swirl"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_sparse_prediction_of_a_file_equals_the_dense_modes() {
    let d = dir("gq");
    let cfg = d.join("grid.txt");
    let l = table(&cfg);
    let out = d.join("grid.json");
    let (cfg_s, out_s) = (cfg.display().to_string(), out.display().to_string());
    let o = swirl(&[
        "inspect",
        &cfg_s,
        "--model",
        "soft",
        "--box",
        "14,14",
        "--minimise",
        "--predict",
        "gq",
        "--tau",
        "5",
        "--teff",
        "0.01",
        "--out",
        &out_s,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let p = &r["prediction"];
    let vec = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let positions: Vec<Vec2> = r["minimised"]["positions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Vec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    let radii: Vec<f64> = std::fs::read_to_string(&cfg)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().nth(2).unwrap().parse().unwrap())
        .collect();
    let b = PeriodicBox::square(l).unwrap();
    let mut disks = SoftDisks::new(b, radii, 1.0).unwrap();
    let h = disks.hessian(&positions).unwrap();
    let drive = Drive::from_effective_temperature(1.0, 0.01, 5.0).unwrap();
    let dense = ModePredictor::new(drive, Chain::Continuous, Solver::Dense).unwrap();
    let lat = QLattice::new(&b, std::f64::consts::PI).unwrap();
    let g = lat.radial_average(&dense.structure(&h, &lat, &b, &positions).unwrap());
    let modes = vec(&p["modes"]);
    assert_eq!(modes.len(), g.len());
    for (s, d) in modes.iter().zip(&g) {
        assert!((s / d - 1.0).abs() < 1e-8, "sparse {s} against dense {d}");
    }
    let msv = dense.mean_square_velocity(&h).unwrap();
    let got = p["mean_square_velocity"].as_f64().unwrap();
    assert!((got / msv - 1.0).abs() < 1e-8, "{got} against {msv}");
    assert_eq!(p["speed"].as_f64().unwrap(), drive.speed());
    // The continuum beside it, with the moduli of this minimum: as many shells, all positive.
    let c = vec(&p["continuum"]);
    assert!(c.len() == g.len() && c.iter().all(|&x| x > 0.0));
    assert!(d.join("grid_gq.svg").exists() && d.join("grid_gq.csv").exists());
    // Not relaxed first: refused with what to add; no box: refused with what to give.
    let o = swirl(&[
        "inspect",
        &cfg_s,
        "--model",
        "soft",
        "--box",
        "14,14",
        "--predict",
        "gq",
        "--out",
        &out_s,
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("--minimise"), "{e}");
    let o = swirl(&[
        "inspect",
        &cfg_s,
        "--model",
        "soft",
        "--predict",
        "gq",
        "--out",
        &out_s,
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("--box"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}
