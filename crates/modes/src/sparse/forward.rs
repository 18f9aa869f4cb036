//! The supernodal forward substitution `L⁻¹Pb` of one sparse Cholesky factor, thirty-two
//! right-hand sides at a time.

use super::*;

/// Right-hand sides carried together through the forward substitution of [`Forward`]: each row
/// of the work array holds one entry of every right-hand side, so the updates are contiguous.
/// 32 lanes are eight independent AVX2 accumulators per row, enough to hide the subtractions'
/// latency (16 left it waiting: the paper's G(q) 569 → 437 ms; 48 and 64 spill registers); the
/// lanes never mix, so the bits do not depend on it. The work array is `2N × 32` values.
pub(super) const LANES: usize = 32;

/// One supernode of the Cholesky factor: columns `start..start + width` of `L`, which share the
/// row pattern below their diagonal block.
struct Supernode {
    start: usize,
    width: usize,
    /// The strict lower triangle of the diagonal block, row by row: row `r` holds
    /// `L[r, 0..r]` and starts at `r(r − 1)/2`.
    lower: Vec<f64>,
    /// `1/L[r, r]` for the rows of the diagonal block.
    inverse_diagonal: Vec<f64>,
    /// Row indices (permuted numbering) below the diagonal block.
    pattern: Vec<usize>,
    /// `L` on those rows, row-major `pattern.len() × width`.
    below: Vec<f64>,
}

/// The Cholesky factor `P(I + τK/ζ)Pᵀ = LLᵀ` (faer's supernodal factorisation with its AMD
/// ordering `P`), kept for quadratic forms: `bᵀ(I + τK/ζ)⁻¹b = |L⁻¹Pb|²` needs the forward
/// substitution alone, half the work of a solve.
pub(super) struct Forward {
    /// `position[r]`: the permuted index of original row `r`.
    pub(super) position: Vec<usize>,
    supernodes: Vec<Supernode>,
}

impl Forward {
    pub(super) fn new(h: &BlockHessian, friction: f64, tau: f64) -> Result<Self, Error> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::sparse::linalg::SupernodalThreshold;
        use faer::sparse::linalg::cholesky::{
            CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
            factorize_symbolic_cholesky, supernodal::SupernodalLltRef,
        };
        let a = assemble(h, friction, tau)?;
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
                .map_err(|e| Error::LinearAlgebra(format!("sparse Cholesky ordering: {e:?}")))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let par = faer::Par::Seq;
        let mut buf = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|_| Error::LinearAlgebra("sparse Cholesky: out of memory".into()))?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map_err(not_positive_definite)?;
        let m = a.nrows();
        let position = match symbolic.perm() {
            Some(p) => p.arrays().1.to_vec(),
            None => (0..m).collect(),
        };
        let SymbolicCholeskyRaw::Supernodal(sym) = symbolic.raw() else {
            return Err(Error::LinearAlgebra(
                "sparse Cholesky: faer returned a simplicial factor where a supernodal one was asked for".into(),
            ));
        };
        let factor = SupernodalLltRef::<usize, f64>::new(sym, &values);
        let supernodes = (0..sym.n_supernodes())
            .map(|s| {
                let node = factor.supernode(s);
                let l = node.val();
                let width = l.ncols();
                let pattern: Vec<usize> = node.pattern().to_vec();
                Supernode {
                    start: node.start(),
                    width,
                    lower: (0..width)
                        .flat_map(|r| (0..r).map(move |c| (r, c)))
                        .map(|(r, c)| l[(r, c)])
                        .collect(),
                    inverse_diagonal: (0..width).map(|r| 1.0 / l[(r, r)]).collect(),
                    below: (0..pattern.len() * width)
                        .map(|k| l[(width + k / width, k % width)])
                        .collect(),
                    pattern,
                }
            })
            .collect();
        Ok(Self {
            position,
            supernodes,
        })
    }

    /// `|L⁻¹Pb_k|² = b_kᵀ(I + τK/ζ)⁻¹b_k` for `count` right-hand sides, [`LANES`] at a time:
    /// `fill(first, lanes, rhs)` writes `b_first … b_{first+lanes−1}` into lanes `0..lanes` of
    /// `rhs` (rows in the original numbering). With `Fill::Zeroed` the batch is zeroed first;
    /// with `Fill::Whole` the caller writes every lane of every row itself (zeros included).
    pub(super) fn forms(
        &self,
        count: usize,
        mode: Fill,
        mut fill: impl FnMut(usize, usize, &mut Rhs<'_>),
    ) -> Vec<f64> {
        let m = self.position.len();
        let mut y = vec![[0.0; LANES]; m];
        let mut out = Vec::with_capacity(count);
        for first in (0..count).step_by(LANES) {
            let lanes = LANES.min(count - first);
            if mode == Fill::Zeroed {
                y.fill([0.0; LANES]);
            }
            fill(
                first,
                lanes,
                &mut Rhs {
                    y: &mut y,
                    position: &self.position,
                },
            );
            let sums = self.substitute(&mut y);
            out.extend_from_slice(&sums[..lanes]);
        }
        out
    }

    /// `y ← L⁻¹y`, supernode by supernode, returning `Σ_r y_r²` per lane (each row is added as
    /// soon as it is final); with AVX2 where the processor has it (the same operations in the
    /// same order, so the same bits, only wider).
    pub(super) fn substitute(&self, y: &mut [[f64; LANES]]) -> [f64; LANES] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, checked on the line above.
            return unsafe { self.substitute_avx2(y) };
        }
        self.substitute_portable(y)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn substitute_avx2(&self, y: &mut [[f64; LANES]]) -> [f64; LANES] {
        self.substitute_portable(y)
    }

    #[inline(always)]
    pub(super) fn substitute_portable(&self, y: &mut [[f64; LANES]]) -> [f64; LANES] {
        let mut sums = [0.0; LANES];
        for node in &self.supernodes {
            let w = node.width;
            let (head, tail) = y.split_at_mut(node.start + w);
            let top = &mut head[node.start..];
            // Row by row: each row's updates are summed in a register block and the row is
            // written once (the same operations, in the same order, as column by column).
            for r in 0..w {
                let (done, rest) = top.split_at_mut(r);
                let l = &node.lower[r * r.saturating_sub(1) / 2..][..r];
                let mut acc = rest[0];
                subtract_products(&mut acc, l, done);
                let inv = node.inverse_diagonal[r];
                for (a, s) in acc.iter_mut().zip(sums.iter_mut()) {
                    *a *= inv;
                    *s += *a * *a;
                }
                rest[0] = acc;
            }
            let top = &head[node.start..];
            for (&i, l) in node.pattern.iter().zip(node.below.chunks_exact(w)) {
                let row = &mut tail[i - node.start - w];
                let mut acc = *row;
                subtract_products(&mut acc, l, top);
                *row = acc;
            }
        }
        sums
    }
}

/// `acc ← acc − Σ_c l_c y_c`, lane by lane, subtracting in the order of `c`.
#[inline(always)]
fn subtract_products(acc: &mut [f64; LANES], l: &[f64], ys: &[[f64; LANES]]) {
    for (lc, yc) in l.iter().zip(ys) {
        for (a, v) in acc.iter_mut().zip(yc) {
            *a -= lc * v;
        }
    }
}

/// Whether [`Forward::forms`] zeroes each batch before filling it.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Fill {
    Zeroed,
    Whole,
}

/// A batch of right-hand sides being filled for [`Forward::forms`].
pub(super) struct Rhs<'a> {
    y: &'a mut [[f64; LANES]],
    position: &'a [usize],
}

impl Rhs<'_> {
    /// Entry `row` (original numbering) of the right-hand side in `lane`.
    #[inline]
    pub(super) fn set(&mut self, row: usize, lane: usize, value: f64) {
        self.y[self.position[row]][lane] = value;
    }

    /// Every lane of row `row` (original numbering).
    #[inline]
    pub(super) fn set_row(&mut self, row: usize, values: [f64; LANES]) {
        self.y[self.position[row]] = values;
    }
}
