//! One atomic write for every output: the bytes go to a temporary name unique to this process
//! and call, are synced, and the file is renamed into place, so that a crash or a kill never
//! leaves a partial file under the final name and two processes writing the same file never
//! share a temporary.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// `PATH.PID.K.tmp`, `K` counting this process's temporaries: unique per process and call.
pub fn temporary_name(path: &Path) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let k = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}.{k}.tmp", std::process::id()));
    PathBuf::from(tmp)
}

/// Writes `bytes` to `path` through [`temporary_name`], `fsync` and a rename; the temporary is
/// removed if any step fails.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_name(path);
    let r = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = r {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Removes the temporaries in `dir` (not below it) that a process killed mid-write left behind:
/// names `*.PID.K.tmp` whose process is gone (checked in `/proc`, so on Linux only; elsewhere
/// nothing is removed).
pub fn remove_orphans(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    if !Path::new("/proc/self").exists() {
        return;
    }
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(stem) = name.to_str().and_then(|n| n.strip_suffix(".tmp")) else {
            continue;
        };
        let mut parts = stem.rsplitn(3, '.');
        let (Some(k), Some(pid)) = (parts.next(), parts.next()) else {
            continue;
        };
        let ours = k.parse::<u64>().is_ok() && pid.parse::<u32>().is_ok();
        if ours && !Path::new("/proc").join(pid).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn temporaries_differ_per_call_and_the_file_holds_the_bytes() {
        let p = std::env::temp_dir().join(format!("swirl-atomic-{}", std::process::id()));
        assert_ne!(super::temporary_name(&p), super::temporary_name(&p));
        super::write(&p, b"abc").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"abc");
        let _ = std::fs::remove_file(&p);
    }

    #[test]
    fn orphans_of_dead_processes_go_and_live_ones_stay() {
        if !std::path::Path::new("/proc/self").exists() {
            eprintln!("skipped: no /proc on this platform");
            return;
        }
        let d = std::env::temp_dir().join(format!("swirl-orphans-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        // Beyond Linux's largest pid (2^22): no such process.
        let dead = d.join("results.json.9999999.0.tmp");
        let live = d.join(format!("results.json.{}.3.tmp", std::process::id()));
        let other = d.join("notes.tmp");
        for p in [&dead, &live, &other] {
            std::fs::write(p, b"x").unwrap();
        }
        super::remove_orphans(&d);
        assert!(!dead.exists() && live.exists() && other.exists());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
