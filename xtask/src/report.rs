//! Atomic file output: everything is written to a temporary name beside the target and renamed,
//! so a crash never leaves a partial file under the final name.

use std::path::{Path, PathBuf};

/// The workspace's `target` directory (honouring `CARGO_TARGET_DIR`).
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .map_or_else(|| PathBuf::from("target"), |root| root.join("target")),
    }
}

/// Reports are written as the library's commands write theirs (temporary name, fsync, rename).
pub use swirl::cli::report::write_atomic;
