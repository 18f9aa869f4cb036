//! Simulation domains: a rectangular periodic box and the open (unbounded) plane.

use crate::{Error, Vec2};

/// A two-dimensional domain in which cells live.
///
/// Every routine of the workspace that needs a distance calls [`Domain::displacement`], so the
/// same code serves periodic and open systems.
pub trait Domain: Send + Sync + std::fmt::Debug {
    /// Displacement vector from `from` to `to` (length units): `to − from` in the open plane, the
    /// minimum image of it in a periodic box.
    fn displacement(&self, from: Vec2, to: Vec2) -> Vec2;

    /// The representative of `p` inside the primary cell: `p` itself in the open plane, `p`
    /// folded into `[0, Lx) × [0, Ly)` in a periodic box.
    fn wrap(&self, p: Vec2) -> Vec2;

    /// Periods `(Lx, Ly)` of the domain, or `None` for the open plane.
    fn periods(&self) -> Option<[f64; 2]>;

    /// Area `Lx·Ly` of the primary cell (length²), or `None` for the open plane.
    fn area(&self) -> Option<f64> {
        self.periods().map(|[lx, ly]| lx * ly)
    }

    /// Many displacements at once, in place: on entry `dx[k], dy[k]` hold the plain difference
    /// `to − from`, on return [`Domain::displacement`] of it, bit for bit. The default reduces
    /// them one by one; a domain may override it with a loop the compiler can vectorise.
    fn reduce_differences(&self, dx: &mut [f64], dy: &mut [f64]) {
        for (x, y) in dx.iter_mut().zip(dy.iter_mut()) {
            let d = self.displacement(Vec2::zeros(), Vec2::new(*x, *y));
            (*x, *y) = (d.x, d.y);
        }
    }
}

/// A rectangular periodic box `[0, Lx) × [0, Ly)` (lengths in simulation units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    lx: f64,
    ly: f64,
    inv_lx: f64,
    inv_ly: f64,
}

impl PeriodicBox {
    /// A periodic box of side lengths `lx × ly`; both must be finite and positive.
    pub fn new(lx: f64, ly: f64) -> Result<Self, Error> {
        if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) {
            return Err(Error::InvalidBox { lx, ly });
        }
        Ok(Self {
            lx,
            ly,
            inv_lx: 1.0 / lx,
            inv_ly: 1.0 / ly,
        })
    }

    /// A square periodic box of side `l`.
    pub fn square(l: f64) -> Result<Self, Error> {
        Self::new(l, l)
    }

    /// Side length `Lx`.
    pub fn lx(&self) -> f64 {
        self.lx
    }

    /// Side length `Ly`.
    pub fn ly(&self) -> f64 {
        self.ly
    }

    /// Folds `x` into `[0, l)`; `rem_euclid` can round a tiny negative value up to exactly `l`,
    /// which is mapped back to 0 so the result is always strictly inside.
    #[inline]
    fn fold(x: f64, l: f64) -> f64 {
        if (0.0..l).contains(&x) {
            return x; // the common case, without the libm call behind `rem_euclid`
        }
        let y = x.rem_euclid(l);
        if y >= l { 0.0 } else { y }
    }

    /// [`PeriodicBox::min_image`] of every entry of `d`, in place. Where every `|d/l|` is
    /// within the fast nearest integer's range (always, but for differences of 10¹⁵ periods)
    /// the loop has no call and vectorises; otherwise each entry goes through `min_image`.
    #[inline]
    fn min_image_all(d: &mut [f64], l: f64, inv_l: f64) {
        const MAGIC: f64 = 6_755_399_441_055_744.0;
        if d.iter().fold(true, |ok, x| ok & ((x * inv_l).abs() < 1e15)) {
            for x in d.iter_mut() {
                let q = *x * inv_l;
                *x -= l * ((q + MAGIC) - MAGIC);
            }
        } else {
            for x in d.iter_mut() {
                *x = Self::min_image(*x, l, inv_l);
            }
        }
    }

    /// Minimum-image reduction of a coordinate difference `d` for period `l`, into `[−l/2, l/2]`:
    /// `d − l·nint(d/l)`. The nearest integer is taken by adding and subtracting 1.5·2⁵², exact
    /// for |d/l| < 2⁵¹ and several times faster than `f64::round` (a libm call on baseline x86-64).
    #[inline]
    pub(crate) fn min_image(d: f64, l: f64, inv_l: f64) -> f64 {
        const MAGIC: f64 = 6_755_399_441_055_744.0;
        let q = d * inv_l;
        let nearest = if q.abs() < 1e15 {
            (q + MAGIC) - MAGIC
        } else {
            q.round()
        };
        d - l * nearest
    }
}

impl Domain for PeriodicBox {
    /// Minimum-image displacement: each component of `to − from` reduced into `[−L/2, L/2]`.
    #[inline]
    fn displacement(&self, from: Vec2, to: Vec2) -> Vec2 {
        Vec2::new(
            Self::min_image(to.x - from.x, self.lx, self.inv_lx),
            Self::min_image(to.y - from.y, self.ly, self.inv_ly),
        )
    }

    #[inline]
    fn wrap(&self, p: Vec2) -> Vec2 {
        Vec2::new(Self::fold(p.x, self.lx), Self::fold(p.y, self.ly))
    }

    fn periods(&self) -> Option<[f64; 2]> {
        Some([self.lx, self.ly])
    }

    /// The differences reduced component by component, as the minimum image
    /// (`PeriodicBox::min_image`) does.
    #[inline]
    fn reduce_differences(&self, dx: &mut [f64], dy: &mut [f64]) {
        Self::min_image_all(dx, self.lx, self.inv_lx);
        Self::min_image_all(dy, self.ly, self.inv_ly);
    }
}

/// The open, unbounded plane (a cluster or sheet with free boundaries).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OpenPlane;

impl Domain for OpenPlane {
    #[inline]
    fn displacement(&self, from: Vec2, to: Vec2) -> Vec2 {
        to - from
    }

    #[inline]
    fn wrap(&self, p: Vec2) -> Vec2 {
        p
    }

    fn periods(&self) -> Option<[f64; 2]> {
        None
    }

    /// Nothing to reduce: the plain difference is the displacement.
    #[inline]
    fn reduce_differences(&self, _dx: &mut [f64], _dy: &mut [f64]) {}
}

/// Checks that every position is finite; returns the first offending index otherwise.
pub(crate) fn check_finite(positions: &[Vec2]) -> Result<(), Error> {
    match positions
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        Some(index) => Err(Error::NonFinitePosition {
            index,
            x: positions[index].x,
            y: positions[index].y,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batch reduction is `displacement` of each difference, bit for bit: ordinary ones,
    /// ties at half a period, differences beyond the fast path's 10¹⁵ periods (the whole batch
    /// then goes one by one), infinities and NaN; and nothing at all in the open plane.
    #[test]
    fn reduce_differences_is_displacement_bit_for_bit() {
        let b = PeriodicBox::new(3.7, 0.9).unwrap();
        let ordinary: Vec<f64> = (0..150).map(|k| (k as f64 - 75.0) * 0.61).collect();
        let mut odd = ordinary.clone();
        odd.extend([
            1.85,
            -1.85,
            0.45,
            4e16,
            -3.9e15,
            f64::INFINITY,
            f64::NAN,
            -0.0,
        ]);
        for xs in [ordinary, odd] {
            let ys: Vec<f64> = xs.iter().rev().map(|x| -0.3 * x).collect();
            let (mut dx, mut dy) = (xs.clone(), ys.clone());
            b.reduce_differences(&mut dx, &mut dy);
            for k in 0..xs.len() {
                let d = b.displacement(Vec2::zeros(), Vec2::new(xs[k], ys[k]));
                assert_eq!(dx[k].to_bits(), d.x.to_bits(), "x = {}", xs[k]);
                assert_eq!(dy[k].to_bits(), d.y.to_bits(), "y = {}", ys[k]);
            }
            let (mut ox, mut oy) = (xs.clone(), ys.clone());
            OpenPlane.reduce_differences(&mut ox, &mut oy);
            assert!(ox.iter().zip(&xs).all(|(a, b)| a.to_bits() == b.to_bits()));
            assert!(oy.iter().zip(&ys).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    #[test]
    fn minimum_image_by_hand() {
        let b = PeriodicBox::new(10.0, 4.0).unwrap();
        let d = b.displacement(Vec2::new(0.5, 0.5), Vec2::new(9.5, 3.0));
        assert_eq!(d, Vec2::new(-1.0, -1.5));
        let d = b.displacement(Vec2::new(9.0, 1.0), Vec2::new(1.0, 1.0));
        assert_eq!(d, Vec2::new(2.0, 0.0));
    }

    #[test]
    fn minimum_image_of_huge_and_tie_differences() {
        let b = PeriodicBox::new(10.0, 4.0).unwrap();
        // |d/L| beyond 2^51 takes the `round` branch; the result is still a multiple-of-L shift.
        let d = b.displacement(Vec2::zeros(), Vec2::new(1e17 + 3.0, 2e16));
        assert!(d.x.abs() <= 5.0 && d.y.abs() <= 2.0, "{d:?}");
        for k in -7..=7 {
            let x = k as f64 * 10.0 + 2.5;
            assert_eq!(b.displacement(Vec2::zeros(), Vec2::new(x, 0.0)).x, 2.5);
        }
    }

    #[test]
    fn wrap_stays_strictly_inside() {
        let b = PeriodicBox::new(10.0, 4.0).unwrap();
        // -1e-17 rem_euclid 10 rounds to exactly 10.0; the fold must return 0 instead.
        let w = b.wrap(Vec2::new(-1e-17, 4.0));
        assert!(w.x >= 0.0 && w.x < 10.0, "{w:?}");
        assert_eq!(w.y, 0.0);
        assert_eq!(b.wrap(Vec2::new(-2.5, 9.0)), Vec2::new(7.5, 1.0));
    }

    #[test]
    fn bad_boxes_are_errors() {
        for (lx, ly) in [
            (0.0, 1.0),
            (-1.0, 1.0),
            (f64::NAN, 1.0),
            (1.0, f64::INFINITY),
        ] {
            assert!(matches!(
                PeriodicBox::new(lx, ly),
                Err(Error::InvalidBox { .. })
            ));
        }
    }

    #[test]
    fn open_plane_is_plain_difference() {
        let d = OpenPlane.displacement(Vec2::new(1.0, 2.0), Vec2::new(-100.0, 5.0));
        assert_eq!(d, Vec2::new(-101.0, 3.0));
        assert_eq!(OpenPlane.area(), None);
    }
}
