//! The memory a computation may plan to use, checked before every allocation that grows with
//! the input (particles, stored frames, wave-vector tables, PIV grids, sweep manifests), so that
//! no scene, flag or file can make the process abort when memory runs out.
//!
//! The limit is `SWIRL_MEMORY_LIMIT` when it is set — bytes, with an optional decimal suffix
//! `K`, `M`, `G` or `T` (10³ … 10¹²): `SWIRL_MEMORY_LIMIT=64G` — and otherwise half of the
//! machine's physical memory. The estimates count the largest allocations only, so a refusal
//! means the computation could not run, never that it merely might not.
//!
//! ```
//! // 10¹⁸ bytes exceed any machine's limit; the message gives the estimate and the fix.
//! let e = swirl_scene::memory::check(1e18).unwrap_err();
//! assert!(e.to_string().contains("1000000000.0 GB"));
//! assert!(swirl_scene::memory::check(1e3).is_ok());
//! ```

use std::sync::OnceLock;

/// The environment variable that sets the limit (bytes, or a number with suffix K, M, G, T).
pub const ENV: &str = "SWIRL_MEMORY_LIMIT";

/// Bytes a soft disk or SPV cell takes in a run (positions, velocities, forces, headings, the
/// neighbour list and the integrator's buffers): 301 B measured at N = 28 648 and 114 592
/// (peak resident size), rounded up.
pub const BYTES_PER_PARTICLE: f64 = 512.0;

/// Why a planned allocation was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MemoryError {
    /// The estimate exceeds the limit.
    #[error(
        "would need about {} GB, more than the memory limit of {} GB ({}); ask for less, or \
         raise the limit with {ENV} (for example {ENV}=64G)",
        gb(*.estimate), gb(*.limit), .origin
    )]
    TooLarge {
        /// The planned allocation (bytes).
        estimate: f64,
        /// The limit (bytes).
        limit: f64,
        /// Where the limit comes from.
        origin: String,
    },
    /// `SWIRL_MEMORY_LIMIT` is not a size.
    #[error("{ENV} = {value:?} is not a size: give bytes, or a number with K, M, G or T (64G)")]
    BadLimit {
        /// The variable's value.
        value: String,
    },
}

fn gb(bytes: f64) -> String {
    format!("{:.1}", bytes / 1e9)
}

/// The machine's physical memory (bytes), read once.
fn machine_bytes() -> f64 {
    static TOTAL: OnceLock<f64> = OnceLock::new();
    *TOTAL.get_or_init(|| {
        let total = sysinfo::System::new().map(|mut s| {
            s.refresh_memory();
            s.total_memory()
        });
        match total {
            Ok(b) if b > 0 => b as f64,
            // A platform sysinfo cannot read: assume a small workstation (8 GB).
            _ => 8e9,
        }
    })
}

/// Parses a size: bytes, or a number followed by K, M, G or T (decimal, case-insensitive, an
/// optional trailing `B`).
pub fn parse_size(text: &str) -> Option<f64> {
    let t = text.trim().trim_end_matches(['B', 'b']);
    let (num, scale) = match t.chars().last()?.to_ascii_uppercase() {
        'K' => (&t[..t.len() - 1], 1e3),
        'M' => (&t[..t.len() - 1], 1e6),
        'G' => (&t[..t.len() - 1], 1e9),
        'T' => (&t[..t.len() - 1], 1e12),
        _ => (t, 1.0),
    };
    let x: f64 = num.trim().parse().ok()?;
    (x.is_finite() && x > 0.0).then_some(x * scale)
}

/// The limit (bytes) and where it comes from.
pub fn limit() -> Result<(f64, String), MemoryError> {
    match std::env::var(ENV) {
        Ok(v) => match parse_size(&v) {
            Some(b) => Ok((b, format!("set by {ENV}"))),
            None => Err(MemoryError::BadLimit { value: v }),
        },
        Err(_) => {
            let total = machine_bytes();
            Ok((
                total / 2.0,
                format!("half of this machine's {} GB", gb(total)),
            ))
        }
    }
}

/// Refuses a planned allocation of `estimate` bytes above the limit (a NaN or infinite estimate
/// is refused too).
pub fn check(estimate: f64) -> Result<(), MemoryError> {
    let (limit, origin) = limit()?;
    if estimate <= limit {
        Ok(())
    } else {
        Err(MemoryError::TooLarge {
            estimate,
            limit,
            origin,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_decimal_suffixes() {
        assert_eq!(parse_size("64G"), Some(64e9));
        assert_eq!(parse_size("512m"), Some(512e6));
        assert_eq!(parse_size("1.5TB"), Some(1.5e12));
        assert_eq!(parse_size("1000"), Some(1000.0));
        for bad in ["", "G", "-1G", "0", "lots", "nanG", "infG"] {
            assert_eq!(parse_size(bad), None, "{bad}");
        }
    }

    #[test]
    fn nan_and_infinite_estimates_are_refused() {
        assert!(check(f64::NAN).is_err());
        assert!(check(f64::INFINITY).is_err());
    }
}
