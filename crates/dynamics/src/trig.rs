//! `sin θ` and `cos θ` of every heading, in a loop the compiler vectorises.
//!
//! A step needs `n_i = (cos θ_i, sin θ_i)` of every cell, and the platform's `sincos` (one call
//! per cell, no vectorisation) was 14–19 % of a soft-disk step. No crate offers an `f64`
//! sine and cosine in vectorisable form on stable Rust (sleef needs nightly's `portable_simd`;
//! libm and pxfm are scalar), so here are fdlibm's: the argument reduced by `π/2` in three
//! Cody–Waite steps (`__ieee754_rem_pio2`'s medium range, each step taken where fdlibm takes
//! it, by selection instead of a branch), then `__kernel_sin` and `__kernel_cos` on the
//! reduced head and tail. Within 1 ulp of the correctly rounded value (the tests hold it
//! against pxfm's correctly rounded `sincos`), and the same bits on every machine: no fused
//! multiply–add, no table, no call into the platform's libm but for `|θ| ≥ 10⁶` or a non-finite
//! θ, which go to `f64::sin_cos`.

/// `1.5·2⁵²`: adding and subtracting it rounds to the nearest integer (`|x| < 2⁵¹`), and the
/// sum's low mantissa bits hold that integer modulo 2⁵¹ in two's complement.
const MAGIC: f64 = 6_755_399_441_055_744.0;
/// Largest `|θ|` of the fast path: `θ·2/π` below 2²⁰, where `n·PIO2_1` is exact.
const FAST_LIMIT: f64 = 1.0e6;

// fdlibm's constants by their bit patterns (e_rem_pio2.c): 2/π, and π/2 split into 33-bit
// parts with their tails.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI; // 0x3FE45F30_6DC9C883
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);

// fdlibm's k_sin.c and k_cos.c minimax coefficients on [−π/4, π/4], by their bit patterns.
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// The biased exponent of `x`.
#[inline(always)]
fn exponent(x: f64) -> i64 {
    ((x.to_bits() >> 52) & 0x7ff) as i64
}

#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

/// `x = n·π/2 + (r − w)` by fdlibm's first Cody–Waite step (`r = x − f·PIO2_1`,
/// `w = f·PIO2_1T`, `f = nint(2x/π)`): `(n, f, r, w)`, with `n` in the low bits of the first.
#[inline(always)]
fn reduce_first(x: f64) -> (u64, f64, f64, f64) {
    let q = x * INV_PIO2 + MAGIC;
    let f = q - MAGIC;
    (q.to_bits(), f, x - f * PIO2_1, f * PIO2_1T)
}

/// Whether fdlibm takes a second step after the first, `(r, w)`, at `x`: when the first
/// cancelled more than 16 bits.
#[inline(always)]
fn needs_second(x: f64, r1: f64, w1: f64) -> bool {
    exponent(x) - exponent(r1 - w1) > 16
}

/// fdlibm's second and third steps from the first's `(f, r1, w1)`, each taken where fdlibm
/// takes it (by selection, not a branch): the reduced `(r, w)`.
#[inline(always)]
fn reduce_more(x: f64, f: f64, r1: f64, w1: f64) -> (f64, f64) {
    let (t, w) = (r1, f * PIO2_2);
    let r2 = t - w;
    let w2 = f * PIO2_2T - ((t - r2) - w);
    let (t, w) = (r2, f * PIO2_3);
    let r3 = t - w;
    let w3 = f * PIO2_3T - ((t - r3) - w);
    // fdlibm goes on to the second (third) step when the first (second) cancelled more than 16
    // (49) bits.
    let top = exponent(x);
    let second = needs_second(x, r1, w1);
    let third = top - exponent(r2 - w2) > 49;
    let r = select(second, select(third, r3, r2), r1);
    let w = select(second, select(third, w3, w2), w1);
    (r, w)
}

/// `(sin x, cos x)` by the fast path, meaningful for finite `|x| < FAST_LIMIT` only.
#[inline(always)]
fn sin_cos_fast(x: f64) -> (f64, f64) {
    // x = n·π/2 + (y0 + y1), |y0 + y1| ≤ π/4.
    let (n, f, r1, w1) = reduce_first(x);
    let (r, w) = reduce_more(x, f, r1, w1);
    kernel(n, r, w)
}

/// `__kernel_sin(y0, y1, 1)` and `__kernel_cos(y0, y1)` of the reduced `r − w` (`y0 + y1`),
/// turned into `(sin x, cos x)` by the quadrant `n mod 4`.
#[inline(always)]
fn kernel(n: u64, r: f64, w: f64) -> (f64, f64) {
    quadrant(n, kernel_sin(r, w), kernel_cos(r, w))
}

/// The reduced argument's head and tail, `y0 = r − w`, `y1 = (r − y0) − w`.
#[inline(always)]
fn head_tail(r: f64, w: f64) -> (f64, f64) {
    let y0 = r - w;
    (y0, (r - y0) - w)
}

/// fdlibm's `__kernel_sin(y0, y1, 1)` of the reduced `r − w`.
#[inline(always)]
fn kernel_sin(r: f64, w: f64) -> f64 {
    let (y0, y1) = head_tail(r, w);
    let z = y0 * y0;
    let zz = z * z;
    let rs = S2 + z * (S3 + z * S4) + z * zz * (S5 + z * S6);
    let v = z * y0;
    y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * S1)
}

/// fdlibm's `__kernel_cos(y0, y1)` of the reduced `r − w`.
#[inline(always)]
fn kernel_cos(r: f64, w: f64) -> f64 {
    let (y0, y1) = head_tail(r, w);
    let z = y0 * y0;
    let zz = z * z;
    let rc = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * rc - y0 * y1))
}

/// `(sin x, cos x)` from the kernels' `s`, `c` by the quadrant `n mod 4`: `(s, c)`, `(c, −s)`,
/// `(−s, −c)`, `(−c, s)`.
#[inline(always)]
fn quadrant(n: u64, s: f64, c: f64) -> (f64, f64) {
    let swap = n & 1 == 1;
    let (sin, cos) = (select(swap, c, s), select(swap, s, c));
    let sin = f64::from_bits(sin.to_bits() ^ ((n & 2) << 62));
    let cos = f64::from_bits(cos.to_bits() ^ ((n.wrapping_add(1) & 2) << 62));
    (sin, cos)
}

/// `(sin x, cos x)` within 1 ulp, the same bits as [`sin_cos_into`] gives for `x`.
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < FAST_LIMIT {
        sin_cos_fast(x)
    } else {
        x.sin_cos()
    }
}

/// `sin[k], cos[k] = sin x[k], cos x[k]` for every `k` (the slices have equal lengths), within
/// 1 ulp: [`sin_cos`] of each, with AVX2 where the processor has it (the same operations four
/// at a time, so the same bits). The angles go in groups of [`LANES`], stage by stage (the
/// first reduction step of every angle of the group, then each kernel of every angle), so
/// the processor has independent work while one angle's long chain of operations is waiting:
/// twice as fast as one angle after another (8 against 16 µs for 3183 angles, one core).
pub(crate) fn sin_cos_into(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2, checked on the line above.
        return unsafe { sin_cos_into_avx2(x, sin, cos) };
    }
    sin_cos_into_portable(x, sin, cos)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sin_cos_into_avx2(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    sin_cos_into_portable(x, sin, cos)
}

/// Angles of one group of [`sin_cos_into`]: the first reduction step of all, then fdlibm's
/// further steps only for a group where some angle needs them (rare: an angle within 2⁻¹⁶
/// relative of a multiple of π/2), selected per angle as [`sin_cos`] selects them.
const LANES: usize = 16;

#[inline(always)]
fn sin_cos_into_portable(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    let mut fast = true;
    let groups = x
        .chunks_exact(LANES)
        .zip(sin.chunks_exact_mut(LANES))
        .zip(cos.chunks_exact_mut(LANES));
    for ((x, s), c) in groups {
        let (mut n, mut f, mut r, mut w) = ([0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        let mut more = false;
        for k in 0..LANES {
            (n[k], f[k], r[k], w[k]) = reduce_first(x[k]);
        }
        for k in 0..LANES {
            more |= needs_second(x[k], r[k], w[k]);
            fast &= x[k].abs() < FAST_LIMIT;
        }
        if more {
            for k in 0..LANES {
                (r[k], w[k]) = reduce_more(x[k], f[k], r[k], w[k]);
            }
        }
        let (mut ss, mut cc) = ([0.0; LANES], [0.0; LANES]);
        for k in 0..LANES {
            ss[k] = kernel_sin(r[k], w[k]);
        }
        for k in 0..LANES {
            cc[k] = kernel_cos(r[k], w[k]);
        }
        for k in 0..LANES {
            (s[k], c[k]) = quadrant(n[k], ss[k], cc[k]);
        }
    }
    let tail = x.len() / LANES * LANES;
    for ((s, c), &x) in sin[tail..]
        .iter_mut()
        .zip(cos[tail..].iter_mut())
        .zip(&x[tail..])
    {
        (*s, *c) = sin_cos_fast(x);
        fast &= x.abs() < FAST_LIMIT;
    }
    if !fast {
        for ((s, c), &x) in sin.iter_mut().zip(cos.iter_mut()).zip(x) {
            // Beyond the fast range, or NaN.
            if x.abs() >= FAST_LIMIT || x.is_nan() {
                (*s, *c) = x.sin_cos();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Distance in units in the last place between two finite values of one sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Within 1 ulp of pxfm's correctly rounded sincos at every scale of θ the runs reach and
    /// beyond, including the arguments next to multiples of π/2 where the reduction cancels
    /// most (fdlibm's second and third steps), and equal to the scalar path bit for bit.
    #[test]
    fn within_one_ulp_of_the_correctly_rounded_value() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut xs = Vec::new();
        for scale in [
            1e-300, 1e-20, 1e-8, 1e-3, 0.5, 1.0, 3.0, 10.0, 1e2, 1e3, 1e4, 1e5, 9.9e5,
        ] {
            xs.extend((0..20_000).map(|_| scale * (2.0 * rng.random::<f64>() - 1.0)));
        }
        for k in 1..20_000_i64 {
            let x = (k * 31) as f64 * std::f64::consts::FRAC_PI_2;
            for d in -2..=2_i64 {
                xs.push(f64::from_bits((x.to_bits() as i64 + d) as u64));
                xs.push(-f64::from_bits((x.to_bits() as i64 + d) as u64));
            }
        }
        xs.extend([0.0, -0.0, f64::MIN_POSITIVE, 5e-324, 999_999.9]);
        let (mut s, mut c) = (vec![0.0; xs.len()], vec![0.0; xs.len()]);
        sin_cos_into(&xs, &mut s, &mut c);
        let mut worst = 0;
        for (k, &x) in xs.iter().enumerate() {
            let (s0, c0) = pxfm::f_sincos(x);
            worst = worst.max(ulps(s[k], s0)).max(ulps(c[k], c0));
            assert_eq!((s[k].to_bits(), c[k].to_bits()), {
                let (a, b) = sin_cos(x);
                (a.to_bits(), b.to_bits())
            });
        }
        assert!(worst <= 1, "worst error {worst} ulp");
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0_f64).to_bits());
    }

    /// Beyond the fast range and at non-finite θ the platform's answer, in the slice as alone.
    #[test]
    fn large_and_non_finite_arguments_take_the_platform_path() {
        let xs = [1e6, -3.5e7, 1e300, f64::INFINITY, f64::NAN, 0.25];
        let (mut s, mut c) = ([0.0; 6], [0.0; 6]);
        sin_cos_into(&xs, &mut s, &mut c);
        for (k, &x) in xs.iter().enumerate() {
            let want = if k == 5 { sin_cos_fast(x) } else { x.sin_cos() };
            assert_eq!(s[k].to_bits(), want.0.to_bits(), "sin {x}");
            assert_eq!(c[k].to_bits(), want.1.to_bits(), "cos {x}");
        }
    }
}
