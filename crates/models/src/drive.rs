//! The active drive shared by the dynamics and the mode predictions (physics §1).

use crate::Error;

/// The active drive: friction `ζ` (force·time/length), self-propulsion speed `v0` (length/time)
/// and persistence time `τ = 1/D_r` (time), with `⟨n(t)·n(0)⟩ = e^{−|t|/τ}`.
///
/// `τ = 0` is the uncorrelated limit, which mode predictions accept and integrators refuse (the
/// orientations would decorrelate within every step). The continuum crate's standalone
/// [`swirl_continuum::ActiveNoise`] is reached by `TryFrom` (it needs `τ > 0`).
///
/// ```
/// use swirl_models::Drive;
/// let d = Drive::from_effective_temperature(1.0, 0.005, 20.0)?;
/// assert!((d.speed() - (2.0f64 * 0.005 / 20.0).sqrt()).abs() < 1e-15);
/// assert!((d.effective_temperature() - 0.005).abs() < 1e-17);
/// # Ok::<(), swirl_models::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    friction: f64,
    speed: f64,
    persistence_time: f64,
}

fn check(name: &'static str, v: f64, zero_ok: bool) -> Result<f64, Error> {
    if v.is_finite() && (v > 0.0 || zero_ok && v == 0.0) {
        Ok(v)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: v,
            expected: if zero_ok {
                "finite and non-negative"
            } else {
                "finite and positive"
            },
        })
    }
}

impl Drive {
    /// `ζ > 0`, `v0 ≥ 0`, `τ ≥ 0`, all finite.
    pub fn new(friction: f64, speed: f64, persistence_time: f64) -> Result<Self, Error> {
        Ok(Self {
            friction: check("friction", friction, false)?,
            speed: check("speed", speed, true)?,
            persistence_time: check("persistence_time", persistence_time, true)?,
        })
    }

    /// From the effective temperature `T_eff = ζ v0² τ/2` (energy): `v0 = sqrt(2 T_eff/ζ)/sqrt(τ)`,
    /// `T_eff ≥ 0`, `τ > 0` (written so that τ → 0 or ∞ neither overflows nor underflows early).
    pub fn from_effective_temperature(
        friction: f64,
        effective_temperature: f64,
        persistence_time: f64,
    ) -> Result<Self, Error> {
        // The conversion is written once, in the continuum crate.
        let noise = swirl_continuum::ActiveNoise::from_effective_temperature(
            friction,
            effective_temperature,
            persistence_time,
        )
        .map_err(|e| match e {
            swirl_continuum::Error::InvalidParameter {
                name,
                value,
                expected,
            } => Error::InvalidParameter {
                name,
                value,
                expected,
            },
            // ActiveNoise's constructors only check ranges; anything else is still a bad value.
            _ => Error::InvalidParameter {
                name: "drive",
                value: f64::NAN,
                expected: "ζ > 0, T_eff ≥ 0 and τ > 0, all finite",
            },
        })?;
        Ok(Self {
            friction: noise.friction(),
            speed: noise.speed(),
            persistence_time: noise.persistence_time(),
        })
    }

    /// Friction `ζ`.
    pub fn friction(&self) -> f64 {
        self.friction
    }
    /// Self-propulsion speed `v0`.
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Persistence time `τ`.
    pub fn persistence_time(&self) -> f64 {
        self.persistence_time
    }
    /// Effective temperature `T_eff = ζ v0² τ/2`.
    pub fn effective_temperature(&self) -> f64 {
        0.5 * self.friction * self.speed * self.speed * self.persistence_time
    }
}

impl TryFrom<Drive> for swirl_continuum::ActiveNoise {
    type Error = swirl_continuum::Error;

    /// The same `ζ`, `v0`, `τ`; fails for `τ = 0`, which the continuum theory does not take.
    fn try_from(d: Drive) -> Result<Self, Self::Error> {
        Self::new(d.friction, d.speed, d.persistence_time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_the_continuum_conversion() {
        assert!(Drive::new(1.0, 0.0, 0.0).is_ok());
        for (z, v, t) in [
            (0.0, 1.0, 1.0),
            (1.0, -1.0, 1.0),
            (1.0, 1.0, -1.0),
            (1.0, 1.0, f64::NAN),
        ] {
            assert!(Drive::new(z, v, t).is_err(), "{z} {v} {t}");
        }
        assert!(Drive::from_effective_temperature(1.0, 1.0, 0.0).is_err());
        let d = Drive::new(2.0, 0.3, 7.0).unwrap();
        let n = swirl_continuum::ActiveNoise::try_from(d).unwrap();
        assert_eq!(
            (n.friction(), n.speed(), n.persistence_time()),
            (2.0, 0.3, 7.0)
        );
        assert!(
            swirl_continuum::ActiveNoise::try_from(Drive::new(1.0, 1.0, 0.0).unwrap()).is_err()
        );
        // T_eff = ζ v0² τ / 2 exactly recovered: 2 · 0.3² · 7 / 2 = 0.63.
        assert!((d.effective_temperature() - 0.63).abs() < 1e-15);
    }
}
