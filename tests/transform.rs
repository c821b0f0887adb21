//! Pyramid transforms: perfect reconstruction, norm preservation and the
//! primal/dual pairing, over seeded random inputs for every basis.

use ndarray::Array2;
use proptest::prelude::*;
use wavrad::basis::{Basis, BASIS_NAMES};
use wavrad::transform::{
    nonstandard_down, nonstandard_up, pull, push, pyramid_down, pyramid_up, significant_count,
    threshold, CoeffKind, Filters,
};

fn random_vec(n: usize, seed: u64) -> Vec<f64> {
    // A small LCG keeps the test self-contained and reproducible.
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn pyramid_round_trip(bi in 0usize..BASIS_NAMES.len(), levels in 0u32..7, seed in any::<u64>(), dual in any::<bool>()) {
        let basis = &Basis::all()[bi];
        let kind = if dual { CoeffKind::Dual } else { CoeffKind::Primal };
        let v = random_vec((1 << levels) * basis.m(), seed);
        let t = pyramid_up(basis, kind, &v);
        let back = pyramid_down(basis, kind, &t);
        prop_assert!(max_abs_diff(&v, &back) < 1e-12);
    }

    #[test]
    fn nonstandard_round_trip(bi in 0usize..BASIS_NAMES.len(), levels in 0u32..5, seed in any::<u64>(), dual in any::<bool>()) {
        let basis = &Basis::all()[bi];
        let kind = if dual { CoeffKind::Dual } else { CoeffKind::Primal };
        let n = (1 << levels) * basis.m();
        let a = Array2::from_shape_vec((n, n), random_vec(n * n, seed)).unwrap();
        let mut t = a.clone();
        nonstandard_up(basis, kind, &mut t);
        nonstandard_down(basis, kind, &mut t);
        let d = (&t - &a).iter().fold(0.0f64, |m, x| m.max(x.abs()));
        prop_assert!(d < 1e-11, "max diff {d}");
    }

    #[test]
    fn pull_then_push_of_details_only(bi in 0usize..BASIS_NAMES.len(), levels in 1u32..7, seed in any::<u64>()) {
        // Push of a pulled pyramid with its finer φ zeroed rebuilds the input:
        // the φ_L and the (φ_0, ψ_0..ψ_{L−1}) parts each carry the whole function.
        let basis = &Basis::all()[bi];
        let f = Filters::new(basis, CoeffKind::Primal);
        let v = random_vec((1 << levels) * basis.m(), seed);
        let mut p = pull(&f, &v);
        for phi in p.phi.iter_mut().skip(1) { phi.fill(0.0); }
        let back = push(&f, p);
        prop_assert!(max_abs_diff(&v, &back) < 1e-12);
    }
}

#[test]
fn orthonormal_bases_keep_the_frobenius_norm() {
    for basis in Basis::all().iter().filter(|b| b.is_orthonormal()) {
        let n = 16 * basis.m();
        let a = Array2::from_shape_vec((n, n), random_vec(n * n, 7)).unwrap();
        let mut t = a.clone();
        nonstandard_up(basis, CoeffKind::Dual, &mut t);
        let na = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        let nt = t.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            (na - nt).abs() < 1e-12 * na,
            "{}: {na} vs {nt}",
            basis.name()
        );
        let v = random_vec(n, 3);
        let tv = pyramid_up(basis, CoeffKind::Primal, &v);
        let nv = v.iter().map(|x| x * x).sum::<f64>();
        let ntv = tv.iter().map(|x| x * x).sum::<f64>();
        assert!((nv - ntv).abs() < 1e-12 * nv);
    }
}

/// ⟨g, b⟩ is invariant when g (inner products) moves with S and b
/// (coefficients) with D: the pairing that makes push ∘ gather ∘ pull exact.
#[test]
fn primal_and_dual_transforms_pair_up() {
    for basis in Basis::all() {
        let n = 8 * basis.m();
        let b = random_vec(n, 11);
        let g = random_vec(n, 12);
        let tb = pyramid_up(&basis, CoeffKind::Primal, &b);
        let tg = pyramid_up(&basis, CoeffKind::Dual, &g);
        let d0: f64 = b.iter().zip(&g).map(|(x, y)| x * y).sum();
        let d1: f64 = tb.iter().zip(&tg).map(|(x, y)| x * y).sum();
        assert!((d0 - d1).abs() < 1e-12, "{}", basis.name());
    }
}

/// A polynomial of degree < M is annihilated by every detail: the tableau of
/// its inner products is zero outside the root's φ block.
#[test]
fn details_annihilate_low_degree_polynomials() {
    for basis in Basis::all() {
        let m = basis.m();
        let levels = 4u32;
        let elems = 1usize << levels;
        // Panels at k/6 contain every box edge of M ≤ 3.
        let rule = wavrad::basis::composite_rule(6, 6);
        let mut phi = vec![0.0; m];
        for deg in 0..m {
            // Inner products of s^deg with each finest φ.
            let mut g = vec![0.0; elems * m];
            for e in 0..elems {
                let (a, w) = (e as f64 / elems as f64, 1.0 / elems as f64);
                for (x, wt) in rule.mapped(0.0, 1.0) {
                    basis.eval_phi(x, &mut phi);
                    let s: f64 = a + w * x;
                    for k in 0..m {
                        g[e * m + k] += wt * w * s.powi(deg as i32) * phi[k] / w.sqrt();
                    }
                }
            }
            let t = pyramid_up(&basis, CoeffKind::Dual, &g);
            let tail = t[m..].iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(tail < 1e-13, "{} degree {deg}: detail {tail}", basis.name());
        }
    }
}

#[test]
fn threshold_counts_match() {
    let mut v = vec![1.0, -0.5, 0.01, 0.001, -0.0001, 0.0];
    assert_eq!(significant_count(&v, 1e-2), 2);
    assert_eq!(significant_count(&v, 1e-3), 3);
    assert_eq!(threshold(&mut v, 1e-3), 3);
    assert_eq!(v, vec![1.0, -0.5, 0.01, 0.0, 0.0, 0.0]);
}

/// The block names of a non-standard tableau match what `nonstandard_up`
/// puts there. A separable kernel k(s, t) = u(s) v(t) transforms into, per
/// block, the outer product of the 1D pyramid coefficients of u (rows, the
/// receiver s) and v (columns, the source t): φφ = φ_0(u) φ_0(v)ᵀ, and per
/// level β_j = φ_j(u) ψ_j(v)ᵀ, γ_j = ψ_j(u) φ_j(v)ᵀ, α_j = ψ_j(u) ψ_j(v)ᵀ.
#[test]
fn tableau_blocks_name_the_transform_layout() {
    use wavrad::transform::{locate, tableau_blocks, BlockKind};
    for basis in Basis::all() {
        let m = basis.m();
        let levels = 4u32;
        let n = (1 << levels) * m;
        let u = random_vec(n, 21);
        let v = random_vec(n, 22);
        let mut t = Array2::from_shape_fn((n, n), |(i, j)| u[i] * v[j]);
        nonstandard_up(&basis, CoeffKind::Dual, &mut t);
        let f = Filters::new(&basis, CoeffKind::Dual);
        let (pu, pv) = (pull(&f, &u), pull(&f, &v));
        let blocks = tableau_blocks(n, m).unwrap();
        assert_eq!(blocks.len(), 1 + 3 * levels as usize);
        let mut covered = Array2::<u32>::zeros((n, n));
        for b in &blocks {
            let j = b.level as usize;
            let (fu, fv) = match b.kind {
                BlockKind::PhiPhi => (&pu.phi[0], &pv.phi[0]),
                BlockKind::Alpha => (&pu.psi[j], &pv.psi[j]),
                BlockKind::Beta => (&pu.phi[j], &pv.psi[j]),
                BlockKind::Gamma => (&pu.psi[j], &pv.phi[j]),
            };
            assert_eq!((b.rows.len(), b.cols.len()), (fu.len(), fv.len()));
            for r in b.rows.clone() {
                for c in b.cols.clone() {
                    covered[[r, c]] += 1;
                    let at = locate(n, m, r, c).unwrap();
                    assert_eq!((at.kind, at.level), (b.kind, b.level), "({r}, {c})");
                    let want =
                        fu[at.row_node * m + at.row_shape] * fv[at.col_node * m + at.col_shape];
                    assert!(
                        (t[[r, c]] - want).abs() < 1e-12,
                        "{} {} at ({r}, {c}): {} vs {want}",
                        basis.name(),
                        b.label(),
                        t[[r, c]]
                    );
                }
            }
        }
        assert!(
            covered.iter().all(|&k| k == 1),
            "blocks overlap or leave gaps"
        );
        assert!(locate(n, m, n, 0).is_none());
        assert!(tableau_blocks(n + 1, m).is_none());
    }
}

/// Every basis, every level up to 5, both kinds: pyramid and non-standard
/// transforms reconstruct their input (the proptests above sample bases at
/// random; this covers each one every run).
#[test]
fn every_basis_reconstructs_at_every_level() {
    for basis in Basis::all() {
        for levels in 0..=5u32 {
            for kind in [CoeffKind::Primal, CoeffKind::Dual] {
                let n = (1 << levels) * basis.m();
                let v = random_vec(n, 5 + levels as u64);
                let back = pyramid_down(&basis, kind, &pyramid_up(&basis, kind, &v));
                assert!(
                    max_abs_diff(&v, &back) < 1e-12,
                    "{} L{levels}",
                    basis.name()
                );
                let a = Array2::from_shape_vec((n, n), random_vec(n * n, 9)).unwrap();
                let mut t = a.clone();
                nonstandard_up(&basis, kind, &mut t);
                nonstandard_down(&basis, kind, &mut t);
                let d = (&t - &a).iter().fold(0.0f64, |m, x| m.max(x.abs()));
                assert!(d < 1e-11, "{} L{levels}: {d}", basis.name());
            }
        }
    }
}
