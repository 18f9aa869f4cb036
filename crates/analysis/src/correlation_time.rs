//! How long a series remembers: the integrated autocorrelation time of a normalised
//! autocorrelation, by Sokal's automatic window, and the blocks of consecutive samples it allows.
//!
//! Written here rather than taken from a crate: the Rust options (`ganesh`'s MCMC diagnostics)
//! take raw samples of an ensemble and bring a linear-algebra stack; here the autocorrelation is
//! already measured, and the estimator is a dozen lines.

use crate::Error;

/// The integrated autocorrelation time `τ_f = 1 + 2 Σ_{k=1}^{M} ρ(k)` (in samples) of a
/// normalised autocorrelation `ρ` (`ρ(0) = 1`), summed up to Sokal's window: the smallest `M`
/// with `M ≥ c τ_f(M)` (`c` = [`IntegratedTime::WINDOW`]). The variance of a mean over `n`
/// samples is `τ_f` times that of `n` independent ones; for `ρ(k) = e^{−k/t}`,
/// `τ_f = coth(1/2t) ≈ 2t`, so `τ_f/2` is the correlation time `t` (samples).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratedTime {
    /// `τ_f` (samples).
    pub time: f64,
    /// The window `M` it was summed to (lags).
    pub window: usize,
    /// Whether the window closed within the lags given; if not, `time` is the sum over every
    /// lag, a lower bound: the series is too short to say how long it remembers.
    pub converged: bool,
}

impl IntegratedTime {
    /// Sokal's window factor `c`: a window of five times the time leaves a bias of about
    /// `e^{−5/2}` of an exponential's sum, and the noise of the sum stays small.
    pub const WINDOW: f64 = 5.0;

    /// `τ_f` of `rho` (`rho[0]` is lag 0, normalised to 1; at least two lags, all finite).
    pub fn of(rho: &[f64]) -> Result<Self, Error> {
        if rho.len() < 2 {
            return Err(Error::NotEnoughData {
                what: "lags of the autocorrelation for its integrated time",
                have: rho.len(),
                need: 2,
            });
        }
        if let Some(&bad) = rho.iter().find(|x| !x.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "normalised autocorrelation",
                value: bad,
                expected: "finite at every lag",
            });
        }
        let mut time = 1.0;
        for (m, &r) in rho.iter().enumerate().skip(1) {
            time += 2.0 * r / rho[0];
            if m as f64 >= Self::WINDOW * time {
                return Ok(Self {
                    time: time.max(1.0),
                    window: m,
                    converged: true,
                });
            }
        }
        Ok(Self {
            time: time.max(1.0),
            window: rho.len() - 1,
            converged: false,
        })
    }

    /// The correlation time `τ_f/2` (samples): an exponential's time constant.
    pub fn correlation_time(&self) -> f64 {
        0.5 * self.time
    }

    /// The blocks of consecutive samples, each at least `span` correlation times and
    /// `min_length` samples long, that `samples` samples hold (0 when one such block is
    /// longer than the series).
    pub fn blocks(&self, samples: usize, span: f64, min_length: usize) -> usize {
        let length = (span * self.correlation_time())
            .max(min_length as f64)
            .ceil()
            .max(1.0);
        (samples as f64 / length).floor() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exponential `ρ(k) = e^{−k/t}` has `τ_f = coth(1/2t)` (the geometric series), less
    /// the tail beyond the window, `2 e^{−(M+1)/t}/(1 − e^{−1/t})`.
    #[test]
    fn an_exponential_gives_its_geometric_sum() {
        for t in [0.5, 3.0, 15.0, 40.0] {
            let rho: Vec<f64> = (0..2000).map(|k| (-(k as f64) / t).exp()).collect();
            let got = IntegratedTime::of(&rho).unwrap();
            let q = (-1.0 / t).exp();
            let m = got.window as f64;
            let want = (1.0 + q) / (1.0 - q) - 2.0 * q.powf(m + 1.0) / (1.0 - q);
            assert!(got.converged);
            assert!(
                (got.time - want).abs() < 1e-10 * want,
                "t = {t}: {got:?}, {want}"
            );
            assert!(m >= IntegratedTime::WINDOW * got.time && m - 1.0 < 5.0 * want + 1.0);
        }
    }

    #[test]
    fn white_noise_is_one_sample_and_a_short_series_says_so() {
        let white = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let w = IntegratedTime::of(&white).unwrap();
        assert_eq!((w.time, w.window, w.converged), (1.0, 5, true));
        assert_eq!(w.blocks(100, 2.0, 0), 100);
        assert_eq!(w.blocks(100, 2.0, 30), 3);
        let slow: Vec<f64> = (0..20).map(|k| (-(k as f64) / 50.0).exp()).collect();
        let s = IntegratedTime::of(&slow).unwrap();
        assert!(!s.converged && s.window == 19);
        // τ_f = 30 (t = 15): blocks of two correlation times are 30 samples.
        let t = IntegratedTime {
            time: 30.0,
            window: 150,
            converged: true,
        };
        assert_eq!(
            (
                t.blocks(100, 2.0, 0),
                t.blocks(1000, 2.0, 0),
                t.blocks(20, 2.0, 0)
            ),
            (3, 33, 0)
        );
        assert!(IntegratedTime::of(&[1.0]).is_err());
        assert!(IntegratedTime::of(&[1.0, f64::NAN]).is_err());
    }
}
