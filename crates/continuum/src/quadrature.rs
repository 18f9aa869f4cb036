//! Adaptive Gauss–Kronrod (G7–K15) quadrature.
//!
//! Written here rather than taken from a crate: the maintained Rust options are fixed rules
//! (`gauss-quad`) or double-exponential rules without per-interval error control (`quadrature`);
//! the correlation integrals need breakpoints, an error estimate and a budget, in ~100 lines.

use crate::Error;

/// An integral's value with its estimated absolute error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Estimated absolute error (QUADPACK's G7–K15 estimate, summed over intervals).
    pub error: f64,
    /// Number of integrand evaluations used.
    pub evaluations: usize,
}

// Kronrod nodes (positive half, descending from 1) and weights; Gauss weights for the odd ones.
const XK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// The 15-point Kronrod value of one panel `[a, b]` (a fixed rule, for smooth integrands).
pub(crate) fn gauss_kronrod_15<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64) -> f64 {
    gk15(&mut f, a, b).0
}

/// One G7–K15 panel on `[a, b]`: (Kronrod value, error estimate, rounding floor of the estimate).
fn gk15<F: FnMut(f64) -> f64>(f: &mut F, a: f64, b: f64) -> (f64, f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = fc * WK[7];
    let mut g = fc * WG[3];
    let mut fv = [0.0; 15];
    fv[7] = fc;
    for j in 0..7 {
        let dx = h * XK[j];
        let (f1, f2) = (f(c - dx), f(c + dx));
        fv[j] = f1;
        fv[14 - j] = f2;
        k += WK[j] * (f1 + f2);
        if j % 2 == 1 {
            g += WG[j / 2] * (f1 + f2);
        }
    }
    // QUADPACK's error estimate: |K − G| scaled by the variation of f about its mean, floored at
    // the rounding error of the panel sum, a few ε·∫|f|.
    let mean = 0.5 * k;
    let mut asc = WK[7] * (fc - mean).abs();
    let mut abs = WK[7] * fc.abs();
    for j in 0..7 {
        asc += WK[j] * ((fv[j] - mean).abs() + (fv[14 - j] - mean).abs());
        abs += WK[j] * (fv[j].abs() + fv[14 - j].abs());
    }
    let (k, g, asc, abs) = (k * h, g * h, asc * h.abs(), abs * h.abs());
    let mut err = (k - g).abs();
    if asc != 0.0 && err != 0.0 {
        err = asc * (200.0 * err / asc).powf(1.5).min(1.0);
    }
    let floor = 4.0 * f64::EPSILON * abs;
    (k, err.max(floor), floor)
}

/// A panel in the work queue, ordered by how much its error exceeds its rounding floor.
struct Panel {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
    floor: f64,
}

impl Panel {
    fn excess(&self) -> f64 {
        self.error - self.floor
    }
}

impl PartialEq for Panel {
    fn eq(&self, other: &Self) -> bool {
        self.excess().total_cmp(&other.excess()).is_eq()
    }
}
impl Eq for Panel {}
impl PartialOrd for Panel {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Panel {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.excess().total_cmp(&other.excess())
    }
}

/// `breaks` at least two finite ascending points; both tolerances finite and ≥ 0.
fn check_integration(breaks: &[f64], abs_tol: f64, rel_tol: f64) -> Result<(), Error> {
    if breaks.len() < 2
        || breaks
            .windows(2)
            .any(|w| !(w[0].is_finite() && w[1] >= w[0]))
        || !breaks[breaks.len() - 1].is_finite()
    {
        return Err(Error::InvalidParameter {
            name: "breaks",
            value: breaks
                .iter()
                .copied()
                .find(|b| !b.is_finite())
                .unwrap_or(f64::NAN),
            expected: "at least two finite, ascending points",
        });
    }
    for (name, t) in [("abs_tol", abs_tol), ("rel_tol", rel_tol)] {
        if !(t.is_finite() && t >= 0.0) {
            return Err(Error::InvalidParameter {
                name,
                value: t,
                expected: "finite and ≥ 0",
            });
        }
    }
    Ok(())
}

/// Value, error and excess over the tolerance-limited floor of all panels, summed in heap order.
fn sums(heap: &std::collections::BinaryHeap<Panel>) -> (f64, f64, f64) {
    heap.iter().fold((0.0, 0.0, 0.0), |(v, e, x), p| {
        (v + p.value, e + p.error, x + p.excess().max(0.0))
    })
}

/// The first panel whose value or error is not finite (else the whole range).
fn non_finite(heap: &std::collections::BinaryHeap<Panel>, breaks: &[f64], value: f64) -> Error {
    let bad = heap
        .iter()
        .find(|p| !(p.value.is_finite() && p.error.is_finite()))
        .map_or((breaks[0], breaks[breaks.len() - 1], value), |p| {
            (p.a, p.b, p.value)
        });
    Error::NonFiniteIntegrand {
        a: bad.0,
        b: bad.1,
        value: bad.2,
    }
}

/// Integrates `f` over the panels between consecutive `breaks` (ascending), bisecting the panel
/// whose error most exceeds its rounding floor until `Σ (error − floor) ≤ max(abs_tol,
/// rel_tol·|I|)`. The floors (a few ε·∫|f| per panel) are what double precision can reach when
/// `I` is much smaller than `∫|f|`; the returned `error` includes them. Needing more than
/// `max_intervals` panels is [`Error::NotConverged`]; a non-finite integrand is
/// [`Error::NonFiniteIntegrand`]; `breaks` must be at least two finite ascending points. The work queue is a binary heap, so the
/// cost is O(n log n) in the number of panels.
pub fn integrate<F: FnMut(f64) -> f64>(
    mut f: F,
    breaks: &[f64],
    abs_tol: f64,
    rel_tol: f64,
    max_intervals: usize,
) -> Result<Estimate, Error> {
    check_integration(breaks, abs_tol, rel_tol)?;
    let mut heap = std::collections::BinaryHeap::with_capacity(2 * breaks.len() + 16);
    let panel = |f: &mut F, a: f64, b: f64| {
        let (value, error, floor) = gk15(f, a, b);
        Panel {
            a,
            b,
            value,
            error,
            floor,
        }
    };
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            heap.push(panel(&mut f, w[0], w[1]));
        }
    }
    let mut evaluations = 15 * heap.len();
    // Running sums of value and excess, refreshed exactly every so often against drift.
    let (mut value, _, mut excess) = sums(&heap);
    let mut since_refresh = 0;
    loop {
        let tol = abs_tol.max(rel_tol * value.abs());
        if !value.is_finite() {
            return Err(non_finite(&heap, breaks, value));
        }
        if excess <= tol {
            let (value, error, excess) = sums(&heap);
            if excess <= abs_tol.max(rel_tol * value.abs()) {
                return Ok(Estimate {
                    value,
                    error,
                    evaluations,
                });
            }
        }
        if heap.len() >= max_intervals {
            let (value, error, _) = sums(&heap);
            return Err(Error::NotConverged {
                value,
                error,
                intervals: heap.len(),
                tolerance: tol,
            });
        }
        let worst = heap.pop().expect("at least one panel");
        let m = 0.5 * (worst.a + worst.b);
        if worst.excess() <= 0.0 || m <= worst.a || m >= worst.b {
            // Rounding-limited, or too short to split: this is the best there is.
            heap.push(worst);
            let (value, error, _) = sums(&heap);
            return Ok(Estimate {
                value,
                error,
                evaluations,
            });
        }
        let left = panel(&mut f, worst.a, m);
        let right = panel(&mut f, m, worst.b);
        evaluations += 30;
        value += left.value + right.value - worst.value;
        excess += left.excess().max(0.0) + right.excess().max(0.0) - worst.excess().max(0.0);
        heap.push(left);
        heap.push(right);
        since_refresh += 1;
        if since_refresh == 64 {
            (value, _, excess) = sums(&heap);
            since_refresh = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_of_degree_21_is_exact_on_one_panel() {
        // K15 integrates polynomials up to degree 22 exactly: ∫_0^1 x^21 dx = 1/22 (the error
        // estimate, from the embedded G7, is pessimistic, so any tolerance is accepted here).
        let e = integrate(|x| x.powi(21), &[0.0, 1.0], 1.0, 0.0, 1).unwrap();
        assert!((e.value - 1.0 / 22.0).abs() < 1e-16);
        assert_eq!(e.evaluations, 15);
    }

    #[test]
    fn known_integrals() {
        // ∫_0^π sin = 2; ∫_0^1 1/(1+x²) = π/4; ∫_0^∞ e^{-x} via [0, 40] = 1 − e^{-40}.
        let e = integrate(f64::sin, &[0.0, std::f64::consts::PI], 0.0, 1e-14, 100).unwrap();
        assert!((e.value - 2.0).abs() < 1e-14);
        let e = integrate(|x| 1.0 / (1.0 + x * x), &[0.0, 1.0], 0.0, 1e-14, 100).unwrap();
        assert!((e.value - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        let e = integrate(|x| (-x).exp(), &[0.0, 40.0], 0.0, 1e-14, 100).unwrap();
        assert!((e.value - (1.0 - (-40f64).exp())).abs() < 1e-14);
        // A sharply peaked integrand needs bisection: ∫_{-1}^{1} ε/(x²+ε²) = 2 atan(1/ε).
        let eps = 1e-4;
        let e = integrate(|x| eps / (x * x + eps * eps), &[-1.0, 1.0], 0.0, 1e-12, 500).unwrap();
        assert!((e.value - 2.0 * (1.0 / eps).atan()).abs() < 1e-11 * e.value);
        assert!(e.error < 1e-11 * e.value);
    }

    #[test]
    fn budget_exhaustion_is_an_error() {
        let r = integrate(|x| 1.0 / x.sqrt(), &[0.0, 1.0], 0.0, 1e-15, 3);
        assert!(matches!(r, Err(Error::NotConverged { .. })));
    }

    #[test]
    fn cancellation_stops_at_the_rounding_floor() {
        // ∫_0^{2π} sin = 0: no relative tolerance can be met; the error reported is rounding-level.
        let e = integrate(
            f64::sin,
            &[0.0, 2.0 * std::f64::consts::PI],
            0.0,
            1e-12,
            1000,
        )
        .unwrap();
        assert!(e.value.abs() < 1e-14 && e.error < 1e-13, "{e:?}");
    }
}
