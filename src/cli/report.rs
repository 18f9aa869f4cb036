//! Where the commands write, and how: every report through a temporary name and a rename.

use std::path::{Path, PathBuf};

/// The folder under which the commands write (`runs/` in the working directory): `runs/NAME`
/// for a scene, `runs/validate`, `runs/bench`, `runs/inspect`.
pub fn output_root() -> PathBuf {
    PathBuf::from("runs")
}

/// Writes `contents` to `path` atomically (temporary file, fsync, rename), creating the folder.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    swirl_io::atomic::write(path, contents)
}
