//! The headings `n_i = (cos θ_i, sin θ_i)` of one chunk of cells, as the integrators use them.

use swirl_models::Vec2;

use crate::noise::CHUNK;
use crate::trig::sin_cos_into;

/// The headings `n_i = (cos θ_i, sin θ_i)` of one chunk of at most [`CHUNK`] cells, computed
/// together ([`sin_cos_into`], vectorised) on the stack.
pub(crate) struct Headings {
    cos: [f64; CHUNK],
    sin: [f64; CHUNK],
}

impl Headings {
    /// The headings of `theta` (at most [`CHUNK`] angles, radians).
    #[inline]
    pub(crate) fn of(theta: &[f64]) -> Self {
        let mut h = Headings {
            cos: [0.0; CHUNK],
            sin: [0.0; CHUNK],
        };
        let m = theta.len();
        sin_cos_into(theta, &mut h.sin[..m], &mut h.cos[..m]);
        h
    }

    /// The headings of one chunk kept from before, `cos` and `sin` of equal lengths (at most
    /// [`CHUNK`]).
    #[inline]
    pub(crate) fn copied(cos: &[f64], sin: &[f64]) -> Self {
        let mut h = Headings {
            cos: [0.0; CHUNK],
            sin: [0.0; CHUNK],
        };
        h.cos[..cos.len()].copy_from_slice(cos);
        h.sin[..sin.len()].copy_from_slice(sin);
        h
    }

    /// Keeps the first `cos.len()` headings in `cos` and `sin`.
    #[inline]
    pub(crate) fn keep(&self, cos: &mut [f64], sin: &mut [f64]) {
        cos.copy_from_slice(&self.cos[..cos.len()]);
        sin.copy_from_slice(&self.sin[..sin.len()]);
    }

    /// `n_k`, the `k`-th heading.
    #[inline]
    pub(crate) fn get(&self, k: usize) -> Vec2 {
        Vec2::new(self.cos[k], self.sin[k])
    }
}
