//! The moduli from a homogeneous strain of the periodic box (physics §5), a route to `B` and
//! `μ` that does not use `D(q)`.
//!
//! The box `(Lx, Ly)` is stretched to `((1 + ε_x)Lx, (1 + ε_y)Ly)` with the positions mapped
//! affinely, and `e(ε) = E/A₀` is the energy per reference area. Its derivatives at `ε = 0`:
//! the stress `σ_a = ∂e/∂ε_a`, the Born (affine) tangent `W^B_ab = ∂²e/∂ε_a∂ε_b`, and the
//! relaxation `W^NA_ab = Ξ_aᵀ K⁺ Ξ_b / A₀` with `Ξ_a = ∂F/∂ε_a` the forces an affine strain
//! induces and `K⁺` the pseudo-inverse of the Hessian (one sparse factorisation). The relaxed
//! tangent `W = W^B − W^NA` is the derivative with respect to the displacement gradient, whose
//! contraction `W_ijkl q_j q_l` is the long-wavelength acoustic tensor that `D(q)/a` measures
//! (`a = A₀/N` the area per cell). Written with the symmetric tangent `C` it is
//! `W_ijkl = C_ijkl + σ_jl δ_ik`; for an isotropic solid under the isotropic stress `σ`,
//! `C = λ δ_ij δ_kl + μ_c(δ_ik δ_jl + δ_il δ_jk)`, so
//! `W_xxxx = λ + 2μ_c + σ`, `W_xxyy = λ`, `W_yxyx = μ_c + σ`, and the moduli that `D(q)` measures,
//! per cell, are
//! `(B + μ)_D = a W_xxxx` and `μ_D = a (W_xxxx − W_xxyy + σ)/2` (each averaged over x and y).
//! Derivatives are central finite differences with step `h`; the difference from step `2h` is
//! the stated numerical error.

use swirl_geometry::{PeriodicBox, Vec2};
use swirl_models::{BlockHessian, Potential};

use crate::{Error, Moduli};

/// The relaxation's `T` in `T bᵀ(I + T K)⁻¹ b` (see [`crate::sparse`]).
const PSEUDO_INVERSE_T: f64 = 1e9;
/// The finite-difference step of the strain.
pub const STRAIN_STEP: f64 = 1e-4;

/// A potential of the same model in another periodic box.
pub type InBox<'a> = dyn FnMut(PeriodicBox) -> Result<Box<dyn Potential>, Error> + 'a;

/// The strain route's results.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StrainModuli {
    /// The `D(q)`-comparable moduli per cell (force·length), relaxed, with the
    /// finite-difference error as their standard errors.
    pub moduli: Moduli,
    /// The same from the affine part alone (Born tangent and stress, no relaxation).
    pub affine: Moduli,
    /// Stress `(σ_xx, σ_yy)` (force/length; negative under compression).
    pub stress: [f64; 2],
    /// Born tangent `(W_xxxx, W_yyyy, W_xxyy)` per area (force/length).
    pub born: [f64; 3],
    /// Relaxation `(W^NA_xxxx, W^NA_yyyy, W^NA_xxyy)` per area (force/length).
    pub relaxation: [f64; 3],
}

/// Stress, Born tangent and relaxation at one step.
type Terms = ([f64; 2], [f64; 3], [f64; 3]);

/// The derivatives of `e(ε)` and the induced forces at one step `h`.
struct Derivatives {
    stress: [f64; 2],
    born: [f64; 3],
    xi: [Vec<f64>; 2],
}

/// `E` and `F` of the model in the box strained by `(ex, ey)`, positions mapped affinely.
fn strained(
    make: &mut InBox<'_>,
    domain: &PeriodicBox,
    positions: &[Vec2],
    (ex, ey): (f64, f64),
) -> Result<(f64, Vec<Vec2>), Error> {
    let b = PeriodicBox::new(domain.lx() * (1.0 + ex), domain.ly() * (1.0 + ey))?;
    let mapped: Vec<Vec2> = positions
        .iter()
        .map(|r| Vec2::new(r.x * (1.0 + ex), r.y * (1.0 + ey)))
        .collect();
    let mut potential = make(b)?;
    let mut f = vec![Vec2::zeros(); positions.len()];
    let e = potential.forces(&mapped, &mut f)?;
    Ok((e, f))
}

fn derivatives(
    make: &mut InBox<'_>,
    domain: &PeriodicBox,
    positions: &[Vec2],
    h: f64,
) -> Result<Derivatives, Error> {
    let area = domain.lx() * domain.ly();
    let mut at = |ex: f64, ey: f64| strained(make, domain, positions, (ex, ey));
    let (e0, _) = at(0.0, 0.0)?;
    let (exp, fxp) = at(h, 0.0)?;
    let (exm, fxm) = at(-h, 0.0)?;
    let (eyp, fyp) = at(0.0, h)?;
    let (eym, fym) = at(0.0, -h)?;
    let (epp, _) = at(h, h)?;
    let (epm, _) = at(h, -h)?;
    let (emp, _) = at(-h, h)?;
    let (emm, _) = at(-h, -h)?;
    let xi = |p: &[Vec2], m: &[Vec2]| -> Vec<f64> {
        p.iter()
            .zip(m)
            .flat_map(|(a, b)| [(a.x - b.x) / (2.0 * h), (a.y - b.y) / (2.0 * h)])
            .collect()
    };
    Ok(Derivatives {
        stress: [
            (exp - exm) / (2.0 * h * area),
            (eyp - eym) / (2.0 * h * area),
        ],
        born: [
            (exp - 2.0 * e0 + exm) / (h * h * area),
            (eyp - 2.0 * e0 + eym) / (h * h * area),
            (epp - epm - emp + emm) / (4.0 * h * h * area),
        ],
        xi: [xi(&fxp, &fxm), xi(&fyp, &fym)],
    })
}

/// `(B + μ)_D`, `μ_D` per cell from the stress, Born and relaxation terms (module docs).
fn d_moduli(stress: [f64; 2], born: [f64; 3], relaxation: [f64; 3], per_cell: f64) -> [f64; 2] {
    let w: Vec<f64> = born.iter().zip(&relaxation).map(|(b, r)| b - r).collect();
    let (w11, w12) = (0.5 * (w[0] + w[1]), w[2]);
    let sigma = 0.5 * (stress[0] + stress[1]);
    [per_cell * w11, per_cell * 0.5 * (w11 - w12 + sigma)]
}

/// The moduli of the periodic minimum `positions` (Hessian `hessian`) from a homogeneous strain
/// of its box, `make` building the same model in a strained box.
pub fn moduli_from_strain(
    make: &mut InBox<'_>,
    domain: &PeriodicBox,
    positions: &[Vec2],
    hessian: &BlockHessian,
) -> Result<StrainModuli, Error> {
    if positions.len() != hessian.cells() || positions.is_empty() {
        return Err(Error::InvalidParameter {
            name: "number of positions",
            value: positions.len() as f64,
            expected: "the Hessian's number of cells (at least one)",
        });
    }
    let per_cell = domain.lx() * domain.ly() / positions.len() as f64;
    let area = domain.lx() * domain.ly();
    let at = |make: &mut InBox<'_>, h: f64| -> Result<Terms, Error> {
        let d = derivatives(make, domain, positions, h)?;
        let sum: Vec<f64> = d.xi[0].iter().zip(&d.xi[1]).map(|(a, b)| a + b).collect();
        let forms = crate::sparse::pseudo_inverse_forms(
            hessian,
            &[d.xi[0].clone(), d.xi[1].clone(), sum],
            PSEUDO_INVERSE_T,
        )?;
        // (Ξx + Ξy)ᵀK⁺(Ξx + Ξy) = xx + yy + 2 xy.
        let xy = 0.5 * (forms[2] - forms[0] - forms[1]);
        let relaxation = [forms[0] / area, forms[1] / area, xy / area];
        Ok((d.stress, d.born, relaxation))
    };
    let (stress, born, relaxation) = at(make, STRAIN_STEP)?;
    let (s2, b2, r2) = at(make, 2.0 * STRAIN_STEP)?;
    // Central differences err by O(h²): the step-2h result is 4× as far off; the difference
    // over 3 estimates the step-h error.
    let pair = |relaxed: bool| {
        let keep = |r: [f64; 3]| if relaxed { r } else { [0.0; 3] };
        let [bl, mu] = d_moduli(stress, born, keep(relaxation), per_cell);
        let [bl2, mu2] = d_moduli(s2, b2, keep(r2), per_cell);
        let (ebl, emu) = ((bl2 - bl).abs() / 3.0, (mu2 - mu).abs() / 3.0);
        Moduli {
            bulk: bl - mu,
            bulk_se: (ebl * ebl + emu * emu).sqrt(),
            shear: mu,
            shear_se: emu,
            shells: 0,
        }
    };
    Ok(StrainModuli {
        moduli: pair(true),
        affine: pair(false),
        stress,
        born,
        relaxation,
    })
}
