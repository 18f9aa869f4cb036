//! Comparisons between the predictions of different crates, shared by the cross-crate tests and
//! `cargo xtask validate`.

use swirl_continuum::{ActiveNoise, Cutoff, Elastic, velocity_structure};
use swirl_geometry::{PeriodicBox, QLattice, Vec2};
use swirl_models::BlockHessian;
use swirl_modes::{Chain, Drive, ModePredictor, Moduli, Solver, moduli};

/// What went wrong in a comparison: an error of the modes, the continuum or the models crate.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// From the modes crate.
    #[error(transparent)]
    Modes(#[from] swirl_modes::Error),
    /// From the continuum crate.
    #[error(transparent)]
    Continuum(#[from] swirl_continuum::Error),
    /// From the models crate (the drive).
    #[error(transparent)]
    Models(#[from] swirl_models::Error),
}

/// Normal modes against the continuum theory at the lowest shell, to first order in τ.
#[derive(Debug, Clone)]
pub struct LowQ {
    /// `(1 − G/v0²)/τ` of the modes as τ → 0 (force/(length·friction); for the modes this is
    /// exactly `tr D(q)/2ζ`, shell-averaged).
    pub modes: f64,
    /// The same from the continuum theory with the packing's own `B` and `μ` (mean over the
    /// shell's vectors, like the modes).
    pub continuum: f64,
    /// The change of `continuum` when `B` and `μ` move by their fit standard errors (summed).
    pub spread: f64,
    /// The fitted moduli.
    pub moduli: Moduli,
}

/// As τ → 0 both theories reduce to `1 − G/v0² = (τ/2ζ)(λ_L + λ_T)`, so this compares the
/// modes' `D(q)` with the continuum's moduli at the first shell of `lattice`, with no
/// non-affine correction in between. ζ = v0 = 1; τ = 10⁻⁶ (the first-order term is exact to
/// ~10⁻⁶ relative); moduli fitted for `q ≤ q_fit`.
pub fn low_q_first_order(
    h: &BlockHessian,
    domain: &PeriodicBox,
    positions: &[Vec2],
    lattice: &QLattice,
    q_fit: f64,
) -> Result<LowQ, CompareError> {
    let small = 1e-6;
    let m = moduli(h, domain, positions, q_fit)?;
    let cont = |b: f64, mu: f64| -> Result<f64, CompareError> {
        let noise = ActiveNoise::new(1.0, 1.0, small)?;
        let e = Elastic::new(noise, b.max(0.0), mu, 1.0, Cutoff::Paper)?;
        let per: Vec<f64> = lattice
            .vectors()
            .iter()
            .map(|q| velocity_structure(&e, q.norm()).map(|g| (1.0 - g) / small))
            .collect::<Result<_, _>>()?;
        Ok(lattice.radial_average(&per)[0])
    };
    let continuum = cont(m.bulk, m.shear)?;
    let spread = (cont(m.bulk + m.bulk_se, m.shear)? - continuum).abs()
        + (cont(m.bulk, m.shear + m.shear_se)? - continuum).abs();
    let g = ModePredictor::new(
        Drive::new(1.0, 1.0, small)?,
        Chain::Continuous,
        Solver::Sparse,
    )?
    .structure(h, lattice, domain, positions)?;
    Ok(LowQ {
        modes: (1.0 - lattice.radial_average(&g)[0]) / small,
        continuum,
        spread,
        moduli: m,
    })
}
