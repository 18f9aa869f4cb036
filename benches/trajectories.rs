//! Reading and writing one GSD frame of 10⁶ particles (positions, velocities, polarities, radii,
//! species): the interop issue's goal is ≤ 0.5 s each.

use criterion::{Criterion, criterion_group, criterion_main};
use swirl::geometry::Vec2;
use swirl::io::Frame;
use swirl::io::gsd::{read_gsd, write_gsd};

const N: usize = 1_000_000;

fn frame() -> Frame {
    let positions: Vec<Vec2> = (0..N)
        .map(|i| Vec2::new((i % 1000) as f64 * 1.01, (i / 1000) as f64 * 0.99))
        .collect();
    Frame {
        time: Some(1.0),
        domain: Some([1010.0, 990.0]),
        species: (0..N)
            .map(|i| if i % 50 == 0 { "R" } else { "C" }.into())
            .collect(),
        velocities: Some(
            positions
                .iter()
                .map(|p| Vec2::new(p.y * 1e-3, -p.x * 1e-3))
                .collect(),
        ),
        polarities: Some(
            (0..N)
                .map(|i| {
                    let t = i as f64 * 1e-3;
                    Vec2::new(t.cos(), t.sin())
                })
                .collect(),
        ),
        radii: Some(
            (0..N)
                .map(|i| 0.85 + 0.3 * (i % 97) as f64 / 97.0)
                .collect(),
        ),
        ids: None,
        positions,
    }
}

fn gsd(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("swirl-bench-gsd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("million.gsd");
    let frames = vec![frame()];
    let mut g = c.benchmark_group("gsd_frame_1e6");
    g.sample_size(10);
    g.bench_function("write", |b| {
        b.iter(|| write_gsd(&path, &frames, &[0]).unwrap())
    });
    g.bench_function("read", |b| b.iter(|| read_gsd(&path).unwrap()));
    g.finish();
    std::fs::remove_dir_all(&dir).unwrap();
}

criterion_group!(benches, gsd);
criterion_main!(benches);
