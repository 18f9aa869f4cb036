//! Validated parameter sets: the active noise `(ζ, v0, τ)` and the elastic medium it drives.

use std::f64::consts::PI;

use crate::Error;
use crate::error::check;

/// Active driving of overdamped cells: friction `ζ` (force·time/length), self-propulsion speed
/// `v0` (length/time) and persistence time `τ` (time), with `⟨n(t)·n(0)⟩ = e^{−|t|/τ}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveNoise {
    friction: f64,
    speed: f64,
    persistence_time: f64,
}

impl ActiveNoise {
    /// `ζ > 0`, `v0 ≥ 0`, `τ > 0`, all finite.
    pub fn new(friction: f64, speed: f64, persistence_time: f64) -> Result<Self, Error> {
        Ok(Self {
            friction: check("friction", friction, false)?,
            speed: check("speed", speed, true)?,
            persistence_time: check("persistence_time", persistence_time, false)?,
        })
    }

    /// From an effective temperature `T_eff = ζ v0² τ / 2` (energy): `v0 = sqrt(2 T_eff/(ζ τ))`.
    pub fn from_effective_temperature(
        friction: f64,
        effective_temperature: f64,
        persistence_time: f64,
    ) -> Result<Self, Error> {
        let zeta = check("friction", friction, false)?;
        let t = check("effective_temperature", effective_temperature, true)?;
        let tau = check("persistence_time", persistence_time, false)?;
        // Written as sqrt(2T/ζ)/sqrt(τ) so that τ → 0 or ∞ neither overflows nor underflows early.
        Self::new(zeta, (2.0 * t / zeta).sqrt() / tau.sqrt(), tau)
    }

    /// Friction `ζ`.
    pub fn friction(&self) -> f64 {
        self.friction
    }
    /// Self-propulsion speed `v0`.
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Persistence time `τ = 1/D_r`.
    pub fn persistence_time(&self) -> f64 {
        self.persistence_time
    }

    /// Effective temperature `T_eff = ζ v0² τ / 2` (energy units).
    pub fn effective_temperature(&self) -> f64 {
        0.5 * self.friction * self.speed * self.speed * self.persistence_time
    }

    /// Orientation autocorrelation `⟨n(t)·n(0)⟩ = e^{−|t|/τ}` (dimensionless).
    pub fn orientation_correlation(&self, t: f64) -> Result<f64, Error> {
        let t = finite("t", t)?;
        Ok((-t.abs() / self.persistence_time).exp())
    }

    /// Active-noise correlator of one mode, `⟨η(t)η(0)⟩ = (ζ² v0²/2) e^{−|t|/τ}` (force²).
    pub fn noise_correlation(&self, t: f64) -> Result<f64, Error> {
        let zv = self.friction * self.speed;
        Ok(0.5 * zv * zv * self.orientation_correlation(t)?)
    }

    /// Mode energy `E_ν = λ⟨a²⟩/2 = ζ v0² τ / (4 (1 + λτ/ζ))` of a mode of stiffness `λ ≥ 0`
    /// (force/length). Limits: `T_eff/2` as `τ → 0`, `ζ² v0²/(4λ)` as `τ → ∞`.
    pub fn mode_energy(&self, stiffness: f64) -> Result<f64, Error> {
        let lambda = check("stiffness", stiffness, true)?;
        Ok(0.5 * self.effective_temperature() / self.one_plus(lambda))
    }

    /// Mode amplitude variance `⟨a_ν²⟩ = ζ v0² τ / (2 λ (1 + λτ/ζ))` (length²), `λ > 0`.
    pub fn mode_amplitude_variance(&self, stiffness: f64) -> Result<f64, Error> {
        let lambda = check("stiffness", stiffness, false)?;
        Ok(self.effective_temperature() / (lambda * self.one_plus(lambda)))
    }

    /// Mode velocity variance `⟨ȧ_ν²⟩ = v0² / (2 (1 + λτ/ζ))` (length²/time²), `λ ≥ 0`; a zero
    /// mode carries `v0²/2`.
    pub fn mode_velocity_variance(&self, stiffness: f64) -> Result<f64, Error> {
        let lambda = check("stiffness", stiffness, true)?;
        Ok(0.5 * self.speed * self.speed / self.one_plus(lambda))
    }

    /// `1 + λτ/ζ`.
    fn one_plus(&self, lambda: f64) -> f64 {
        1.0 + lambda * self.persistence_time / self.friction
    }
}

pub(crate) fn finite(name: &'static str, v: f64) -> Result<f64, Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: v,
            expected: "finite",
        })
    }
}

/// The wave-number cut-off `q_m` of the continuum integrals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cutoff {
    /// The paper's choice `q_m = 2π/a`. With it `⟨|v|²⟩ → π v0²` as `τ → 0`: a disk of radius
    /// `2π/a` holds π times more modes than there are cells.
    Paper,
    /// `q_m = 2√π/a`, which keeps the number of modes equal to the number of cells
    /// (`⟨|v|²⟩ → v0²` as `τ → 0`).
    ModeCount,
    /// An explicit `q_m` (1/length).
    Value(f64),
}

impl Cutoff {
    /// `q_m` (1/length) for the cell size `a` (length, finite and positive): `2π/a`, `2√π/a`,
    /// or the value itself (finite and positive).
    pub fn wave_number(self, cell_size: f64) -> Result<f64, Error> {
        let a = check("cell_size", cell_size, false)?;
        match self {
            Cutoff::Paper => Ok(2.0 * PI / a),
            Cutoff::ModeCount => Ok(2.0 * PI.sqrt() / a),
            Cutoff::Value(q) => check("cutoff", q, false),
        }
    }
}

/// A continuum active elastic solid: the active noise plus bulk modulus `B` and shear modulus `μ`
/// (per cell, force·length), the microscopic length `a` (cell size) and the cut-off `q_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    noise: ActiveNoise,
    bulk: f64,
    shear: f64,
    cell_size: f64,
    cutoff: Cutoff,
    q_max: f64,
}

impl Elastic {
    /// `B ≥ 0`, `μ > 0`, `a > 0` finite; the cut-off, if a value, finite and positive.
    pub fn new(
        noise: ActiveNoise,
        bulk_modulus: f64,
        shear_modulus: f64,
        cell_size: f64,
        cutoff: Cutoff,
    ) -> Result<Self, Error> {
        let bulk = check("bulk_modulus", bulk_modulus, true)?;
        let shear = check("shear_modulus", shear_modulus, false)?;
        let a = check("cell_size", cell_size, false)?;
        let q_max = cutoff.wave_number(a)?;
        Ok(Self {
            noise,
            bulk,
            shear,
            cell_size: a,
            cutoff,
            q_max,
        })
    }

    /// The active noise driving the solid.
    pub fn noise(&self) -> &ActiveNoise {
        &self.noise
    }
    /// Bulk modulus `B`.
    pub fn bulk_modulus(&self) -> f64 {
        self.bulk
    }
    /// Shear modulus `μ`.
    pub fn shear_modulus(&self) -> f64 {
        self.shear
    }
    /// Microscopic length `a`.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }
    /// The cut-off choice.
    pub fn cutoff(&self) -> Cutoff {
        self.cutoff
    }
    /// The cut-off wave number `q_m` (1/length).
    pub fn q_max(&self) -> f64 {
        self.q_max
    }
    /// Longitudinal correlation length `ξ_L = sqrt((B+μ) τ/ζ)`.
    pub fn xi_longitudinal(&self) -> f64 {
        ((self.bulk + self.shear) * self.tau_over_zeta()).sqrt()
    }
    /// Transverse correlation length `ξ_T = sqrt(μ τ/ζ)`.
    pub fn xi_transverse(&self) -> f64 {
        (self.shear * self.tau_over_zeta()).sqrt()
    }
    fn tau_over_zeta(&self) -> f64 {
        self.noise.persistence_time / self.noise.friction
    }
}

#[cfg(test)]
mod cutoff_tests {
    use super::*;

    /// The three cut-offs for a cell size, and the refusals.
    #[test]
    fn cutoff_wave_numbers() {
        assert_eq!(Cutoff::Paper.wave_number(2.0).unwrap(), PI);
        assert_eq!(Cutoff::ModeCount.wave_number(1.0).unwrap(), 2.0 * PI.sqrt());
        assert_eq!(Cutoff::Value(3.0).wave_number(5.0).unwrap(), 3.0);
        assert!(Cutoff::Value(-1.0).wave_number(1.0).is_err());
        assert!(Cutoff::Paper.wave_number(0.0).is_err());
        assert!(Cutoff::ModeCount.wave_number(f64::NAN).is_err());
    }
}
