//! Soft disks against independent values: a contact worked out by hand, central finite
//! differences of the energy (forces) and of the forces (Hessian), and exact identities.

use proptest::prelude::*;
use swirl_geometry::{OpenPlane, PeriodicBox};
use swirl_models::{Error, Potential, SoftDisks, Vec2};

#[test]
fn two_overlapping_disks_by_hand() {
    // σ = 1 + 0.5 = 1.5 at r = 1.2 along (3, 4)/5: overlap 0.3, k = 2 → V = 0.09, f = 0.6.
    let d = Vec2::new(0.72, 0.96);
    let pos = [Vec2::new(4.0, 4.0), Vec2::new(4.0, 4.0) + d];
    let mut p = SoftDisks::new(PeriodicBox::square(10.0).unwrap(), vec![1.0, 0.5], 2.0).unwrap();
    let mut f = [Vec2::zeros(); 2];
    let e = p.forces(&pos, &mut f).unwrap();
    assert!((e - 0.09).abs() < 1e-15);
    let n = Vec2::new(0.6, 0.8);
    assert!((f[1] - n * 0.6).norm() < 1e-15 && (f[0] + n * 0.6).norm() < 1e-15);
    // K_01 = −k n n + (f/r) t t, t = (−0.8, 0.6), f/r = 0.5.
    let h = p.hessian(&pos).unwrap();
    let (i, j, b) = h.upper()[0];
    assert_eq!((i, j), (0, 1));
    let want = [
        -2.0 * 0.36 + 0.5 * 0.64,
        -2.0 * 0.48 - 0.5 * 0.48,
        -2.0 * 0.48 - 0.5 * 0.48,
        -2.0 * 0.64 + 0.5 * 0.36,
    ];
    for (x, y) in b.iter().zip(want) {
        assert!((x - y).abs() < 1e-14, "{b:?} vs {want:?}");
    }
    assert_eq!(p.contacts(&pos).unwrap(), vec![[0, 1]]);
    // Across the periodic boundary: the same pair, shifted by one box length.
    let wrapped = [
        Vec2::new(9.5, 4.0),
        Vec2::new(9.5, 4.0) + d - Vec2::new(10.0, 0.0),
    ];
    assert!((p.energy(&wrapped).unwrap() - 0.09).abs() < 1e-14);
}

/// Random disks: radii 0.4–0.6 in a box of side `l`.
fn config() -> impl Strategy<Value = (Vec<Vec2>, Vec<f64>, f64)> {
    (2usize..40, 3.0..8.0f64).prop_flat_map(|(n, l)| {
        (
            prop::collection::vec((0.0..l, 0.0..l), n),
            prop::collection::vec(0.4..0.6f64, n),
            Just(l),
        )
            .prop_map(|(p, r, l)| (p.into_iter().map(|(x, y)| Vec2::new(x, y)).collect(), r, l))
    })
}

/// Smallest |σ_i + σ_j − r_ij| over pairs: finite differences are exact only away from the kink
/// where a contact opens.
fn min_gap<D: swirl_geometry::Domain>(d: &D, pos: &[Vec2], radii: &[f64]) -> f64 {
    let mut m = f64::INFINITY;
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let r = d.displacement(pos[i], pos[j]).norm();
            m = m.min((radii[i] + radii[j] - r).abs());
        }
    }
    m
}

/// How far rounding lets the energy move when every position is shifted by up to `reach`:
/// each coordinate then carries an error of a few ulps of `reach`, so a contact's separation
/// moves by `δr ≈ 8 ε reach` and its energy ½ k δ² by `k δ δr`. A small overlap δ makes this
/// bound, not a relative 1e-12, the right scale (a contact of δ = 1e-3 moves E by 2e-12 E).
fn shift_rounding_bound<D: swirl_geometry::Domain>(
    d: &D,
    pos: &[Vec2],
    radii: &[f64],
    k: f64,
    reach: f64,
) -> f64 {
    let dr = 8.0 * f64::EPSILON * reach;
    let mut bound = 0.0;
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let overlap = radii[i] + radii[j] - d.displacement(pos[i], pos[j]).norm();
            if overlap > 0.0 {
                bound += k * (overlap * dr + dr * dr);
            }
        }
    }
    bound
}

fn check_derivatives<P: Potential>(p: &mut P, pos: &[Vec2]) -> Result<(), TestCaseError> {
    let n = pos.len();
    let mut f = vec![Vec2::zeros(); n];
    p.forces(pos, &mut f).unwrap();
    let fmax = f.iter().map(|v| v.norm()).fold(1e-300, f64::max);
    let h = 1e-6;
    let mut x = pos.to_vec();
    let dense = p.hessian(pos).unwrap().to_dense();
    let m = 2 * n;
    // Symmetry and zero row sums (translation invariance).
    let kmax = dense.iter().fold(1e-300, |a: f64, b| a.max(b.abs()));
    for r in 0..m {
        let mut sum = 0.0;
        for c in 0..m {
            prop_assert!((dense[r * m + c] - dense[c * m + r]).abs() <= 1e-12 * kmax);
            if c % 2 == r % 2 {
                sum += dense[r * m + c];
            }
        }
        prop_assert!(sum.abs() <= 1e-12 * kmax, "row {r} sums to {sum}");
    }
    let mut fp = vec![Vec2::zeros(); n];
    let mut fm = vec![Vec2::zeros(); n];
    for c in 0..m {
        let (i, a) = (c / 2, c % 2);
        x[i][a] = pos[i][a] + h;
        let ep = p.forces(&x, &mut fp).unwrap();
        x[i][a] = pos[i][a] - h;
        let em = p.forces(&x, &mut fm).unwrap();
        x[i][a] = pos[i][a];
        let fd = -(ep - em) / (2.0 * h);
        prop_assert!(
            (fd - f[i][a]).abs() <= 1e-7 * fmax,
            "F[{i}][{a}] = {} vs FD {fd}",
            f[i][a]
        );
        for r in 0..m {
            // K_rc = −∂F_r/∂x_c.
            let fd = -(fp[r / 2][r % 2] - fm[r / 2][r % 2]) / (2.0 * h);
            prop_assert!((fd - dense[r * m + c]).abs() <= 1e-6 * kmax, "K[{r}][{c}]");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn periodic_derivatives_and_identities((pos, radii, l) in config()) {
        let b = PeriodicBox::square(l).unwrap();
        prop_assume!(min_gap(&b, &pos, &radii) > 1e-4);
        let mut p = SoftDisks::new(b, radii.clone(), 1.7).unwrap();
        check_derivatives(&mut p, &pos)?;
        // Total force zero; energy unchanged by a translation (mod the box) and a relabelling.
        let mut f = vec![Vec2::zeros(); pos.len()];
        let e = p.forces(&pos, &mut f).unwrap();
        let total: Vec2 = f.iter().sum();
        let fmax = f.iter().map(|v| v.norm()).fold(1e-300, f64::max);
        prop_assert!(total.norm() <= 1e-12 * fmax * pos.len() as f64);
        let shifted: Vec<Vec2> = pos.iter().rev().map(|r| r + Vec2::new(0.37 * l, -1.3 * l)).collect();
        let mut q = SoftDisks::new(b, radii.iter().rev().cloned().collect(), 1.7).unwrap();
        let de = (q.energy(&shifted).unwrap() - e).abs();
        prop_assert!(de <= shift_rounding_bound(&b, &pos, &radii, 1.7, 2.5 * l), "ΔE = {de:e}, E = {e:e}");
    }

    #[test]
    fn open_derivatives((pos, radii, _l) in config()) {
        prop_assume!(min_gap(&OpenPlane, &pos, &radii) > 1e-4);
        let mut p = SoftDisks::new(OpenPlane, radii, 0.8).unwrap();
        check_derivatives(&mut p, &pos)?;
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let b = PeriodicBox::square(10.0).unwrap();
    assert!(matches!(
        SoftDisks::new(b, vec![1.0, -0.5], 1.0),
        Err(Error::InvalidCellParameter { index: 1, .. })
    ));
    assert!(SoftDisks::new(b, vec![1.0, f64::NAN], 1.0).is_err());
    assert!(SoftDisks::new(b, vec![], 1.0).is_err());
    assert!(SoftDisks::new(b, vec![1.0], 0.0).is_err());
    assert!(SoftDisks::new(b, vec![1.0], f64::INFINITY).is_err());
    // Disks too large for the box: the pair range reaches half the box.
    let mut big = SoftDisks::new(b, vec![3.0, 3.0], 1.0).unwrap();
    assert!(matches!(
        big.energy(&[Vec2::zeros(), Vec2::new(1.0, 1.0)]),
        Err(Error::Geometry(_))
    ));
    let mut p = SoftDisks::new(b, vec![1.0, 1.0], 1.0).unwrap();
    assert!(matches!(
        p.energy(&[Vec2::zeros()]),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(
        p.energy(&[Vec2::zeros(), Vec2::new(f64::NAN, 0.0)])
            .is_err()
    );
}

/// Above `PARALLEL_DISKS` the forces come from the blocked parallel loop; they equal a plain
/// serial accumulation over the sorted pairs to rounding.
#[test]
fn parallel_forces_equal_the_serial_sum() {
    use rand::{RngExt, SeedableRng};
    let l = 260.0;
    let b = PeriodicBox::square(l).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(4);
    let n = swirl_models::PARALLEL_DISKS + 500;
    let pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
    let mut disks = SoftDisks::new(b, radii.clone(), 1.5).unwrap();
    let mut f = vec![Vec2::zeros(); n];
    let e = disks.forces(&pos, &mut f).unwrap();
    let mut want = vec![Vec2::zeros(); n];
    let mut e_want = 0.0;
    use swirl_geometry::Domain;
    for [i, j] in swirl_geometry::details::brute_force_pairs(&b, &pos, 2.3) {
        let (i, j) = (i as usize, j as usize);
        let d = b.displacement(pos[i], pos[j]);
        let r = d.norm_squared().sqrt();
        let overlap = (radii[i] + radii[j] - r).max(0.0);
        e_want += overlap * overlap;
        let g = d * if r > 0.0 { 1.5 * overlap / r } else { 0.0 };
        want[i] -= g;
        want[j] += g;
    }
    let scale = want.iter().map(|v| v.norm()).fold(0.0, f64::max);
    for (a, b) in f.iter().zip(&want) {
        assert!((a - b).norm() <= 1e-14 * scale);
    }
    assert!((e - 0.75 * e_want).abs() < 1e-12 * e);
}

/// Below `PARALLEL_DISKS` the batched pair loop gives the bits of the plain pair-by-pair loop
/// over the sorted pairs (each force the same terms in the same order), with unwrapped
/// positions many periods apart and in the open plane; `forces_only` gives the same forces.
#[test]
fn serial_forces_equal_the_plain_pair_loop_bit_for_bit() {
    use rand::{RngExt, SeedableRng};
    use swirl_geometry::Domain;
    fn plain<D: Domain>(d: &D, pos: &[Vec2], radii: &[f64], k: f64) -> (Vec<Vec2>, f64) {
        let mut want = vec![Vec2::zeros(); pos.len()];
        let mut e = 0.0;
        for [i, j] in swirl_geometry::details::brute_force_pairs(d, pos, 2.3) {
            let (i, j) = (i as usize, j as usize);
            let dij = d.displacement(pos[i], pos[j]);
            let r = dij.norm_squared().sqrt();
            let overlap = (radii[i] + radii[j] - r).max(0.0);
            e += overlap * overlap;
            let g = dij * if r > 0.0 { k * overlap / r } else { 0.0 };
            want[i] -= g;
            want[j] += g;
        }
        (want, 0.5 * k * e)
    }
    let n = 2000;
    let l = (n as f64 * std::f64::consts::PI).sqrt();
    let b = PeriodicBox::square(l).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    // Unwrapped: each disk some whole periods away from its folded place.
    let pos: Vec<Vec2> = (0..n)
        .map(|_| {
            let shift = Vec2::new(
                rng.random_range(-40..40) as f64,
                rng.random_range(-3..3) as f64,
            );
            Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l) + shift * l
        })
        .collect();
    let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
    let (want, e_want) = plain(&b, &pos, &radii, 1.5);
    let mut disks = SoftDisks::new(b, radii.clone(), 1.5).unwrap();
    let mut f = vec![Vec2::zeros(); n];
    let e = disks.forces(&pos, &mut f).unwrap();
    assert_eq!(f, want);
    assert_eq!(e.to_bits(), e_want.to_bits());
    let mut g = vec![Vec2::zeros(); n];
    disks.forces_only(&pos, &mut g).unwrap();
    assert_eq!(g, want);
    // The open plane: a cluster.
    let cluster: Vec<Vec2> = pos.iter().map(|p| b.wrap(*p)).collect();
    let (want, e_want) = plain(&OpenPlane, &cluster, &radii, 1.5);
    let mut open = SoftDisks::new(OpenPlane, radii, 1.5).unwrap();
    let e = open.forces(&cluster, &mut f).unwrap();
    assert_eq!(f, want);
    assert_eq!(e.to_bits(), e_want.to_bits());
}

/// The list holds only the pairs that can touch before its next rebuild: those closer than
/// `σ_i + σ_j + skin` (skin `0.3·mean σ`), counted against the O(N²) search, not all those within
/// `2 max σ + skin`.
#[test]
fn the_list_leaves_out_pairs_that_cannot_touch() {
    use rand::{RngExt, SeedableRng};
    use swirl_geometry::Domain;
    let n = 1500;
    let l = (n as f64 * std::f64::consts::PI / 0.9).sqrt();
    let b = PeriodicBox::square(l).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let pos: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
        .collect();
    // Radii in [0.5, 1.5]: polydisperse, so 2 max σ + skin (3.3) is far above a typical
    // σ_i + σ_j + skin (2.3; random positions: about (2.3/3.3)² ≈ 0.5 of the pairs).
    let radii: Vec<f64> = (0..n).map(|_| 0.5 + rng.random::<f64>()).collect();
    let skin = swirl_models::SKIN_FRACTION * radii.iter().sum::<f64>() / n as f64;
    let max = radii.iter().cloned().fold(0.0, f64::max);
    let (mut within_reach, mut within_cutoff) = (0, 0);
    for i in 0..n {
        for j in i + 1..n {
            let r = b.displacement(pos[i], pos[j]).norm();
            within_reach += usize::from(r < radii[i] + radii[j] + skin);
            within_cutoff += usize::from(r < 2.0 * max + skin);
        }
    }
    let mut disks = SoftDisks::new(b, radii, 1.0).unwrap();
    let mut f = vec![Vec2::zeros(); n];
    disks.forces(&pos, &mut f).unwrap();
    assert_eq!(disks.list_len(), within_reach);
    assert!(
        5 * within_reach < 3 * within_cutoff,
        "{within_reach} of {within_cutoff}"
    );
}

/// The forces depend on the positions alone, not on when the neighbour list was last built: a
/// list kept from earlier positions and a fresh one give the same bits (what makes a restarted
/// run, whose list is fresh, repeat the uninterrupted one), on the serial and the parallel path.
#[test]
fn forces_do_not_depend_on_the_list_history() {
    use rand::{RngExt, SeedableRng};
    for n in [3000usize, swirl_models::PARALLEL_DISKS + 500] {
        let l = (n as f64 * std::f64::consts::PI).sqrt();
        let b = PeriodicBox::square(l).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(n as u64);
        let p0: Vec<Vec2> = (0..n)
            .map(|_| Vec2::new(rng.random::<f64>() * l, rng.random::<f64>() * l))
            .collect();
        let p1: Vec<Vec2> = p0
            .iter()
            .map(|p| p + Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * 0.1)
            .collect();
        let radii: Vec<f64> = (0..n).map(|_| 0.85 + 0.3 * rng.random::<f64>()).collect();
        let mut kept = SoftDisks::new(b, radii.clone(), 1.0).unwrap();
        let mut f = vec![Vec2::zeros(); n];
        kept.forces(&p0, &mut f).unwrap();
        let e_kept = kept.forces(&p1, &mut f).unwrap();
        assert_eq!(
            kept.list_builds(),
            1,
            "the move must stay within half the skin"
        );
        let mut fresh = SoftDisks::new(b, radii, 1.0).unwrap();
        let mut g = vec![Vec2::zeros(); n];
        let e_fresh = fresh.forces(&p1, &mut g).unwrap();
        assert_eq!(f, g, "n = {n}");
        assert_eq!(e_kept.to_bits(), e_fresh.to_bits(), "n = {n}");
    }
}

/// Smallest distance of any pair's `r` from the attractive law's kinks `a`, `εa`, `(2ε − 1)a`.
fn min_kink_gap<D: swirl_geometry::Domain>(d: &D, pos: &[Vec2], radii: &[f64], eps: f64) -> f64 {
    let mut m = f64::INFINITY;
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let r = d.displacement(pos[i], pos[j]).norm();
            let a = radii[i] + radii[j];
            for kink in [a, eps * a, (2.0 * eps - 1.0) * a] {
                m = m.min((kink - r).abs());
            }
        }
    }
    m
}

/// The attractive law by hand (a = 2, ε = 1.15, k = 1: r_t = 2.3, r_f = 2.6): the force and
/// energy on each branch, continuous at r_t and zero from r_f.
#[test]
fn the_attractive_law_by_hand() {
    let b = PeriodicBox::square(20.0).unwrap();
    let mut p = SoftDisks::attractive(b, vec![1.0, 1.0], 1.0, 1.15).unwrap();
    let at = |p: &mut SoftDisks<PeriodicBox>, r: f64| {
        let pos = [Vec2::new(5.0, 5.0), Vec2::new(5.0 + r, 5.0)];
        let mut f = [Vec2::zeros(); 2];
        let e = p.forces(&pos, &mut f).unwrap();
        assert!((p.energy(&pos).unwrap() - e).abs() < 1e-15);
        (e, f[1].x) // F on disk 1 along +x: > 0 repulsive
    };
    for (r, v, f) in [
        (1.9, 0.5 * 0.01 - 0.0225 * 4.0, 0.1),
        (2.2, 0.5 * 0.04 - 0.0225 * 4.0, -0.2),
        (2.3, -0.045, -0.3),
        (2.4, -0.5 * 0.04, -0.2),
        (2.7, 0.0, 0.0),
    ] {
        let (e, force) = at(&mut p, r);
        assert!(
            (e - v).abs() < 1e-12 && (force - f).abs() < 1e-12,
            "r = {r}: V {e} vs {v}, F {force} vs {f}"
        );
    }
    // Continuity across r_t = 2.3 and r_f = 2.6.
    for kink in [2.3, 2.6] {
        let (below, above) = (at(&mut p, kink - 1e-9), at(&mut p, kink + 1e-9));
        assert!(
            (below.0 - above.0).abs() < 1e-9 && (below.1 - above.1).abs() < 1e-8,
            "{kink}"
        );
    }
    // ε outside (1, 2] is refused by name.
    for eps in [1.0, 2.5, f64::NAN] {
        let e = SoftDisks::attractive(b, vec![1.0, 1.0], 1.0, eps).unwrap_err();
        assert!(e.to_string().contains("epsilon"), "{e}");
    }
}

/// A potential whose forces are 1e-5 too large: the derivative check must catch it.
struct Planted(SoftDisks<OpenPlane>);

impl Potential for Planted {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn energy(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        self.0.energy(positions)
    }
    fn forces(&mut self, positions: &[Vec2], forces: &mut [Vec2]) -> Result<f64, Error> {
        let e = self.0.forces(positions, forces)?;
        forces.iter_mut().for_each(|f| *f *= 1.0 + 1e-5);
        Ok(e)
    }
    fn hessian(&mut self, positions: &[Vec2]) -> Result<swirl_models::BlockHessian, Error> {
        self.0.hessian(positions)
    }
    fn contacts(&mut self, positions: &[Vec2]) -> Result<Vec<[u32; 2]>, Error> {
        self.0.contacts(positions)
    }
    fn max_stiffness_bound(&mut self, positions: &[Vec2]) -> Result<f64, Error> {
        self.0.max_stiffness_bound(positions)
    }
    fn smallest_size(&self) -> f64 {
        self.0.smallest_size()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn attractive_derivatives_and_identities((pos, radii, l) in config()) {
        let b = PeriodicBox::square(l.max(6.0)).unwrap();
        prop_assume!(min_kink_gap(&b, &pos, &radii, 1.15) > 1e-4);
        let mut p = SoftDisks::attractive(b, radii.clone(), 1.3, 1.15).unwrap();
        check_derivatives(&mut p, &pos)?;
        let mut f = vec![Vec2::zeros(); pos.len()];
        p.forces(&pos, &mut f).unwrap();
        let total: Vec2 = f.iter().sum();
        let fmax = f.iter().map(|v| v.norm()).fold(1e-300, f64::max);
        prop_assert!(total.norm() <= 1e-12 * fmax * pos.len() as f64);
        let mut o = SoftDisks::attractive(OpenPlane, radii, 0.7, 1.15).unwrap();
        prop_assume!(min_kink_gap(&OpenPlane, &pos, o.radii(), 1.15) > 1e-4);
        check_derivatives(&mut o, &pos)?;
    }
}

/// The derivative check catches forces 1e-5 off, on a configuration with contacts on every
/// branch of the attractive law.
#[test]
fn a_planted_force_error_is_caught() {
    // Pairs at r = 1.055 (a < r ≤ r_t), 0.922 (repulsive), 1.160 and 1.266 (r_t < r < r_f).
    let pos = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.05, 0.1),
        Vec2::new(0.3, 1.12),
        Vec2::new(-0.9, 0.2),
    ];
    let radii = vec![0.5; 4];
    let mut good = SoftDisks::attractive(OpenPlane, radii.clone(), 1.0, 1.15).unwrap();
    assert!(check_derivatives(&mut good, &pos).is_ok());
    let mut bad = Planted(SoftDisks::attractive(OpenPlane, radii, 1.0, 1.15).unwrap());
    assert!(check_derivatives(&mut bad, &pos).is_err());
}
