//! The binary reader's fuzzing: a valid two-frame GSD file written by swirl, mutated byte-wise
//! (truncated, bytes overwritten, 64-bit words set to extreme values, random bytes), written to a
//! file and read back. Counts panics (must be 0) and rejections that do not name the file.

use std::panic::{AssertUnwindSafe, catch_unwind};

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use crate::fuzz_case::Row;

/// A valid file's bytes: two frames of three particles with every field swirl writes.
fn valid(dir: &std::path::Path) -> Result<Vec<u8>, String> {
    use swirl::geometry::Vec2;
    let frame = |k: f64| swirl::io::Frame {
        time: Some(k),
        domain: Some([10.0, 8.0]),
        species: vec!["C".into(), "C".into(), "R".into()],
        positions: vec![
            Vec2::new(1.0 + k, 2.0),
            Vec2::new(3.0, 4.0),
            Vec2::new(5.0, 6.0),
        ],
        velocities: Some(vec![Vec2::new(0.1, 0.2); 3]),
        radii: Some(vec![1.0, 0.9, 1.1]),
        polarities: Some(vec![Vec2::new(1.0, 0.0); 3]),
        ids: None,
    };
    let path = dir.join("valid.gsd");
    swirl::io::gsd::write_gsd(&path, &[frame(0.0), frame(1.0)], &[0, 10])
        .map_err(|e| e.to_string())?;
    std::fs::read(&path).map_err(|e| e.to_string())
}

fn mutations(valid: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    let n = valid.len();
    let (a, b, c) = (valid.clone(), valid.clone(), valid);
    prop_oneof![
        2 => (0..n).prop_map(move |k| a[..k].to_vec()),
        4 => prop::collection::vec((0..n, any::<u8>()), 1..8).prop_map(move |edits| {
            let mut v = b.clone();
            for (i, x) in edits {
                v[i] = x;
            }
            v
        }),
        3 => (0..n / 8, prop::sample::select(vec![0u64, 1, u64::MAX, 1 << 40, 1 << 62, 255]))
            .prop_map(move |(w, x)| {
                let mut v = c.clone();
                v[8 * w..8 * w + 8].copy_from_slice(&x.to_ne_bytes());
                v
            }),
        1 => prop::collection::vec(any::<u8>(), 0..400),
    ]
}

/// `cases` mutated files through `swirl::io::gsd::read_gsd`.
pub(crate) fn fuzz_gsd(cases: u32) -> Result<Row, String> {
    let dir = std::env::temp_dir().join(format!("swirl-fuzz-gsd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let good = valid(&dir)?;
    let mut row = Row::new("GSD (binary)");
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let strategy = mutations(good);
    let path = dir.join("fuzz.gsd");
    for _ in 0..cases {
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let bytes = tree.current();
        std::fs::write(&path, &bytes).map_err(|e| e.to_string())?;
        row.cases += 1;
        match catch_unwind(AssertUnwindSafe(|| swirl::io::gsd::read_gsd(&path))) {
            Ok(Ok(_)) => row.accepted += 1,
            Ok(Err(e)) => {
                row.rejected += 1;
                if e.file != path.display().to_string() {
                    row.unnamed_rejections += 1;
                    row.example_unnamed.get_or_insert(e.to_string());
                }
            }
            Err(_) => {
                row.panics += 1;
                if row.example_panic.is_none() {
                    let _ = std::fs::write(dir.with_extension("panic.gsd"), &bytes);
                }
                row.example_panic
                    .get_or_insert(format!("{} bytes", bytes.len()));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(row)
}
