//! The PIV workflow on the paper's experiment size, 54 × 40 vectors × 288 frames read from CSV:
//! the measured curves, the paper's single-parameter fits, the windowed fits and their
//! jackknife (issue #22's goal: ≤ 10 s for the whole command without simulations).

use criterion::{Criterion, criterion_group, criterion_main};
use swirl::scene::{PivScene, run_piv_scene};

/// A CSV series shaped like the experiment: synthetic continuum-shaped frames (ξ_T = 40 µm,
/// 16 µm grid), successive frames correlated over 15 frames, each vector the mean of the 4 × 4
/// vectors of a grid twice as fine in its window (32 µm, 50 % overlap).
fn write_series(dir: &std::path::Path) {
    let (nx, ny, rho) = (54, 40, (-1.0f64 / 15.0).exp());
    let mut csv = String::from("frame,x [µm],y [µm],vx [µm/h],vy [µm/h]\n");
    let mut prev: Option<Vec<swirl::geometry::Vec2>> = None;
    for k in 0..288u64 {
        let f = swirl::analysis::synthetic_field(
            2 * nx,
            2 * ny,
            [8.0, 8.0],
            |q| 0.5 / (1.0 + 6880.0 * q * q),
            |q| 0.5 / (1.0 + 1600.0 * q * q),
            900 + k,
        )
        .unwrap();
        let fresh = f.velocity();
        let v: Vec<_> = match &prev {
            Some(p) => p
                .iter()
                .zip(fresh)
                .map(|(a, b)| a * rho + b * (1.0 - rho * rho).sqrt())
                .collect(),
            None => fresh.to_vec(),
        };
        for j in 0..ny {
            for i in 0..nx {
                // The 4 × 4 fine vectors of the window (32 µm, 50 % overlap), periodic.
                let mut s = swirl::geometry::Vec2::zeros();
                for dy in 0..4 {
                    for dx in 0..4 {
                        let (x, y) = (
                            (2 * i + dx + 2 * nx - 1) % (2 * nx),
                            (2 * j + dy + 2 * ny - 1) % (2 * ny),
                        );
                        s += v[y * 2 * nx + x];
                    }
                }
                let s = s * (30.0 / 16.0);
                csv.push_str(&format!("{k},{},{},{},{}\n", 16 * i, 16 * j, s.x, s.y));
            }
        }
        prev = Some(v);
    }
    std::fs::write(dir.join("series.csv"), csv).unwrap();
}

fn piv(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("swirl-bench-piv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_series(&dir);
    let text =
        "name = \"bench\"\n[piv]\ncsv = \"series.csv\"\nframe_interval = 0.1666666667\n[fit]\n";
    let scene = PivScene::from_toml(text, "bench.toml").unwrap();
    let out = dir.join("out");
    let mut g = c.benchmark_group("piv_scene_54x40x288");
    g.sample_size(10);
    g.bench_function("csv_to_fits", |b| {
        b.iter(|| run_piv_scene(&scene, &dir, &out).unwrap())
    });
    g.finish();
    std::fs::remove_dir_all(&dir).unwrap();
}

criterion_group!(benches, piv);
criterion_main!(benches);
