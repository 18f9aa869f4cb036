//! One copy of a run at a time: a lock file `.lock` in the run's folder holding the holder's
//! process id and host, created exclusively; a lock whose holder is gone (same host, no such
//! process) is taken over, so a killed run never blocks its resumption.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::SweepError;

/// A held lock, released (its file removed) when dropped.
#[derive(Debug)]
pub(crate) struct RunLock {
    path: PathBuf,
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// Whether the holder written in a lock file (`pid host`) is alive: a process of that id on this
/// host (a zombie counts as gone); a lock from another host is taken as alive.
fn holder_alive(text: &str) -> bool {
    let mut it = text.split_whitespace();
    let (Some(pid), Some(h)) = (it.next().and_then(|p| p.parse::<u32>().ok()), it.next()) else {
        return false; // unreadable: a holder killed while writing it
    };
    if h != host() {
        return true;
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the command name in parentheses: Z is a zombie, X dead.
        Ok(stat) => !matches!(
            stat.rsplit(')')
                .next()
                .map(str::trim_start)
                .and_then(|s| s.chars().next()),
            Some('Z' | 'X')
        ),
        Err(_) => false,
    }
}

impl RunLock {
    /// Takes the lock of the run in `dir`: `None` when a live process holds it.
    pub(crate) fn acquire(dir: &Path) -> Result<Option<Self>, SweepError> {
        let path = dir.join(".lock");
        for _ in 0..3 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    writeln!(f, "{} {}", std::process::id(), host())
                        .map_err(|e| SweepError::io(&path, e))?;
                    return Ok(Some(Self { path }));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    if holder_alive(&text) {
                        return Ok(None);
                    }
                    // A stale lock: moved aside under this process's name (so two takers cannot
                    // both remove a fresh one), then removed.
                    let aside = dir.join(format!(".lock.stale.{}", std::process::id()));
                    if std::fs::rename(&path, &aside).is_ok() {
                        let _ = std::fs::remove_file(&aside);
                    }
                }
                Err(e) => return Err(SweepError::io(&path, e)),
            }
        }
        Ok(None)
    }

    /// Whether a live process holds the lock of the run in `dir`.
    pub(crate) fn held(dir: &Path) -> bool {
        std::fs::read_to_string(dir.join(".lock")).is_ok_and(|t| holder_alive(&t))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dead_holder_does_not_keep_the_lock() {
        let d = std::env::temp_dir().join(format!("swirl-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let held = RunLock::acquire(&d).unwrap().expect("free");
        assert!(RunLock::held(&d));
        // This process holds it: a second taker is refused.
        assert!(RunLock::acquire(&d).unwrap().is_none());
        drop(held);
        assert!(!RunLock::held(&d));
        // A holder that has exited (a child reaped, so its pid is free) leaves a stale lock.
        let child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        let mut child = child;
        child.wait().unwrap();
        std::fs::write(d.join(".lock"), format!("{pid} {}\n", host())).unwrap();
        assert!(!RunLock::held(&d));
        assert!(RunLock::acquire(&d).unwrap().is_some());
        // Another host's holder is taken as alive.
        std::fs::write(d.join(".lock"), "1 some-other-host\n").unwrap();
        assert!(RunLock::acquire(&d).unwrap().is_none());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
