//! Bessel functions. `J0`, `K1` and the reference values come from `pxfm` (correctly rounded,
//! ≤ 1e-16 relative, correct underflow); `K0`, the function the theory evaluates most, has a
//! faster evaluator built on them (pxfm's `K0` costs ≈ 200 ns a call here):
//!
//! * `x ≤ 1`: the power series `K0(x) = −(ln(x/2) + γ) I0(x) + Σ_{k≥1} H_k (x²/4)^k/(k!)²`,
//!   `I0(x) = Σ_k (x²/4)^k/(k!)²` (`H_k` harmonic numbers), summed to rounding level;
//! * `x > 1`: Chebyshev series of the smooth `e^x √x K0(x)`, in `x` on `[1, 2]` and in `4/x − 1`
//!   on `[2, ∞)`, interpolated once (on first use) from pxfm's `e^x K0(x)` at Chebyshev nodes and
//!   truncated at the rounding floor of the coefficients.
//!
//! Tested against pxfm on a dense grid and against the 20-digit reference values.

use std::sync::OnceLock;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// Chebyshev series `Σ_j c_j T_j(t)` on `t ∈ [−1, 1]` (with the `c_0/2` convention folded in).
struct Chebyshev(Vec<f64>);

impl Chebyshev {
    /// Interpolates `f` at `n` Chebyshev nodes of the first kind and drops the trailing
    /// coefficients below `4e-16·max|c|` (the rounding floor of the interpolation).
    fn fit(f: impl Fn(f64) -> f64, n: usize) -> Self {
        // θ_k = π(2k+1)/(2n). The angle j·θ_k is reduced as the exact integer j(2k+1) mod 4n
        // before it is scaled: computing j·θ_k in floating point would put an error of
        // ~ε·jθ ≈ 1e-14 into cos(jθ_k) and a noise floor into every coefficient.
        let angle = |m: usize| std::f64::consts::PI * (m % (4 * n)) as f64 / (2 * n) as f64;
        let values: Vec<f64> = (0..n).map(|k| f(angle(2 * k + 1).cos())).collect();
        let mut c: Vec<f64> = (0..n)
            .map(|j| {
                // Neumaier-compensated sum.
                let (mut s, mut comp) = (0.0_f64, 0.0_f64);
                for (k, v) in values.iter().enumerate() {
                    let term = v * angle(j * (2 * k + 1)).cos();
                    let t = s + term;
                    comp += if s.abs() >= term.abs() {
                        (s - t) + term
                    } else {
                        (term - t) + s
                    };
                    s = t;
                }
                2.0 * (s + comp) / n as f64
            })
            .collect();
        c[0] *= 0.5;
        let big = c.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        while c.len() > 1 && c.last().is_some_and(|x| x.abs() < 4e-16 * big) {
            c.pop();
        }
        Chebyshev(c)
    }

    /// Clenshaw evaluation at `t ∈ [−1, 1]`.
    #[inline]
    fn eval(&self, t: f64) -> f64 {
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.0[1..].iter().rev() {
            let b0 = 2.0 * t * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        t * b1 - b2 + self.0[0]
    }
}

struct K0Tables {
    /// `e^x √x K0(x)` on `[1, 2]`, variable `t = 2x − 3`.
    near: Chebyshev,
    /// `e^x √x K0(x)` on `[2, ∞)`, variable `t = 4/x − 1`.
    far: Chebyshev,
}

fn tables() -> &'static K0Tables {
    static T: OnceLock<K0Tables> = OnceLock::new();
    T.get_or_init(|| {
        let scaled = |x: f64| pxfm::f_k0e(x) * x.sqrt();
        K0Tables {
            near: Chebyshev::fit(|t| scaled(0.5 * (t + 3.0)), 40),
            far: Chebyshev::fit(|t| scaled(4.0 / (t + 1.0)), 64),
        }
    })
}

/// `e^x √x K0(x)` for `x > 1`.
#[inline]
fn k0_sqrt_scaled(x: f64) -> f64 {
    let t = tables();
    if x <= 2.0 {
        t.near.eval(2.0 * x - 3.0)
    } else {
        t.far.eval(4.0 / x - 1.0)
    }
}

/// `(K0(x), I0(x))` by the power series, for `0 < x ≤ 1`.
#[inline]
fn k0_series(x: f64) -> f64 {
    let y = 0.25 * x * x;
    let (mut term, mut harmonic) = (1.0, 0.0);
    let (mut i0, mut rest) = (1.0, 0.0);
    for k in 1..30 {
        let kf = k as f64;
        term *= y / (kf * kf);
        harmonic += 1.0 / kf;
        i0 += term;
        rest += harmonic * term;
        if term < 1e-17 * i0 {
            break;
        }
    }
    -((0.5 * x).ln() + EULER_GAMMA) * i0 + rest
}

/// Modified Bessel function of the second kind `K0(x)` (dimensionless), `x > 0`: diverges as
/// `−ln x` at 0, underflows to 0 beyond `x ≈ 745`. NaN for `x < 0` or NaN, `+∞` at 0.
#[inline]
pub fn k0(x: f64) -> f64 {
    if x > 1.0 {
        if x > 746.0 {
            return 0.0;
        }
        // e^{−x} can underflow to a subnormal before the product does: split it.
        let h = (-0.5 * x).exp();
        (h * (k0_sqrt_scaled(x) / x.sqrt())) * h
    } else if x > 0.0 {
        k0_series(x)
    } else if x == 0.0 {
        f64::INFINITY
    } else {
        f64::NAN
    }
}

/// Scaled `e^x K0(x)`, `x > 0`: finite where `K0` underflows (→ `sqrt(π/2x)` as `x → ∞`).
#[inline]
pub fn k0_scaled(x: f64) -> f64 {
    if x > 1.0 {
        if x.is_infinite() {
            return 0.0;
        }
        k0_sqrt_scaled(x) / x.sqrt()
    } else if x > 0.0 {
        k0_series(x) * x.exp()
    } else if x == 0.0 {
        f64::INFINITY
    } else {
        f64::NAN
    }
}

/// `K1(x)`, `x > 0` (pxfm).
#[inline]
pub fn k1(x: f64) -> f64 {
    pxfm::f_k1(x)
}

/// Scaled `e^x K1(x)`, `x > 0` (pxfm).
#[inline]
pub fn k1_scaled(x: f64) -> f64 {
    pxfm::f_k1e(x)
}

/// Bessel function of the first kind `J0(x)` (pxfm).
#[inline]
pub fn j0(x: f64) -> f64 {
    pxfm::f_j0(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_pxfm_on_a_dense_grid() {
        let mut worst = (0.0_f64, 0.0);
        let mut worst_e = (0.0_f64, 0.0);
        let mut x = 1e-10;
        while x < 740.0 {
            // Relative error, measured against the smallest normal number where K0 is subnormal
            // (x > 708), whose own relative precision is less.
            let r = (k0(x) - pxfm::f_k0(x)).abs() / pxfm::f_k0(x).max(f64::MIN_POSITIVE);
            let re = (k0_scaled(x) / pxfm::f_k0e(x) - 1.0).abs();
            if r > worst.0 {
                worst = (r, x);
            }
            if re > worst_e.0 {
                worst_e = (re, x);
            }
            x *= 1.0007;
        }
        assert!(
            worst.0 < 1.5e-15,
            "K0: worst relative error {:e} at x = {}",
            worst.0,
            worst.1
        );
        assert!(
            worst_e.0 < 1.5e-15,
            "e^x K0: worst {:e} at x = {}",
            worst_e.0,
            worst_e.1
        );
        eprintln!(
            "K0 worst {:e} at {}; e^x K0 worst {:e} at {}",
            worst.0, worst.1, worst_e.0, worst_e.1
        );
        assert_eq!(k0(0.0), f64::INFINITY);
        assert!(k0(-1.0).is_nan() && k0(f64::NAN).is_nan());
        assert_eq!(k0(1e4), 0.0);
        assert!(
            (k0_scaled(1e300) / (std::f64::consts::FRAC_PI_2 / 1e300).sqrt() - 1.0).abs() < 1e-15
        );
    }

    #[test]
    fn table_sizes() {
        let t = tables();
        // Geometric convergence: far fewer terms than nodes survive the truncation.
        assert!(
            t.near.0.len() < 25 && t.far.0.len() < 30,
            "{} {}",
            t.near.0.len(),
            t.far.0.len()
        );
    }
}
