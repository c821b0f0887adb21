//! Bases against exact mathematics: orthonormality, vanishing moments, the
//! dual relation and the two-scale relation, by quadrature to 1e-12.

use wavrad::basis::{composite_rule, Basis, Family};
use wavrad::quadrature::GaussLegendre;

/// A rule exact for the piecewise polynomials of every basis here
/// (degree ≤ 2·3 + 7 on each of 12 panels, which contain all box edges).
fn fine_rule() -> GaussLegendre {
    composite_rule(12, 12)
}

fn gram(basis: &Basis, f: impl Fn(&Basis, f64, &mut [f64])) -> Vec<Vec<f64>> {
    let m = basis.m();
    let mut g = vec![vec![0.0; m]; m];
    let mut v = vec![0.0; m];
    let rule = fine_rule();
    for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
        f(basis, x, &mut v);
        for a in 0..m {
            for b in 0..m {
                g[a][b] += w * v[a] * v[b];
            }
        }
    }
    g
}

fn check_orthonormal(basis: &Basis) {
    for (what, g) in [
        ("phi", gram(basis, |b, s, o| b.eval_phi(s, o))),
        ("psi", gram(basis, |b, s, o| b.eval_psi(s, o))),
    ] {
        for (a, row) in g.iter().enumerate() {
            for (b, &x) in row.iter().enumerate() {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!(
                    (x - want).abs() < 1e-12,
                    "{} {what}: <{a},{b}> = {x}",
                    basis.name()
                );
            }
        }
    }
    // φ ⟂ ψ for the orthonormal families.
    let m = basis.m();
    let (mut p, mut q) = (vec![0.0; m], vec![0.0; m]);
    let rule = fine_rule();
    let mut cross = vec![vec![0.0; m]; m];
    for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
        basis.eval_phi(x, &mut p);
        basis.eval_psi(x, &mut q);
        for a in 0..m {
            for b in 0..m {
                cross[a][b] += w * p[a] * q[b];
            }
        }
    }
    for row in cross {
        for x in row {
            assert!(x.abs() < 1e-12, "{}: <phi,psi> = {x}", basis.name());
        }
    }
}

/// ∫ ψ_j(s) s^k ds for k < moments(j) vanishes; the next moment does not (M_M).
fn check_vanishing_moments(basis: &Basis) {
    let m = basis.m();
    let rule = fine_rule();
    let mut q = vec![0.0; m];
    for j in 0..m {
        let moments = match basis.family() {
            Family::Multiwavelet => m + j,
            Family::Flatlet => m,
        };
        for k in 0..=moments {
            let mut integral = 0.0;
            for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
                basis.eval_psi(x, &mut q);
                // Centre at ½ so moments are O(1) for every k.
                integral += w * q[j] * (x - 0.5).powi(k as i32);
            }
            if k < moments {
                assert!(
                    integral.abs() < 1e-12,
                    "{} psi_{j}: moment {k} = {integral}",
                    basis.name()
                );
            } else if basis.family() == Family::Multiwavelet {
                assert!(
                    integral.abs() > 1e-6,
                    "{} psi_{j}: moment {k} should not vanish",
                    basis.name()
                );
            }
        }
    }
}

fn check_dual(basis: &Basis) {
    let s = basis.synthesis();
    let d = basis.dual();
    let p = s.dot(&d.t());
    let n = 2 * basis.m();
    for r in 0..n {
        for c in 0..n {
            let want = if r == c { 1.0 } else { 0.0 };
            assert!((p[[r, c]] - want).abs() < 1e-12, "{}: S D^T", basis.name());
        }
    }
    if basis.is_orthonormal() {
        assert!((s - d).iter().all(|x| x.abs() < 1e-12));
    }
}

/// The parent's φ and ψ evaluated directly equal S times the children's φ.
fn check_two_scale(basis: &Basis) {
    let m = basis.m();
    let (mut direct, mut via) = (vec![0.0; m], vec![0.0; m]);
    for i in 0..997 {
        // Avoid the box edges of flatlets, where one-sided values differ.
        let s = (i as f64 + 0.5) / 997.0;
        basis.eval_phi(s, &mut direct);
        basis.eval_phi_via_children(s, &mut via);
        for a in 0..m {
            assert!(
                (direct[a] - via[a]).abs() < 1e-12,
                "{} phi at {s}",
                basis.name()
            );
        }
        // ψ from S: check against an independent construction for Haar/F2.
        basis.eval_psi(s, &mut via);
        let s2 = basis.synthesis();
        for j in 0..m {
            let side = usize::from(s >= 0.5);
            let local = if side == 0 { 2.0 * s } else { 2.0 * s - 1.0 };
            let mut child = vec![0.0; m];
            basis.eval_phi(local, &mut child);
            let want: f64 = (0..m)
                .map(|c| s2[[m + j, side * m + c]] * 2f64.sqrt() * child[c])
                .sum();
            assert!((via[j] - want).abs() < 1e-12);
        }
    }
}

macro_rules! basis_tests {
    ($($name:ident => $basis:literal),* $(,)?) => {$(
        mod $name {
            use super::*;
            fn b() -> Basis { Basis::from_name($basis).unwrap() }
            #[test] fn vanishing_moments() { check_vanishing_moments(&b()); }
            #[test] fn dual_is_inverse_transpose() { check_dual(&b()); }
            #[test] fn two_scale_relation_pointwise() { check_two_scale(&b()); }
            #[test] fn orthonormal_if_multiwavelet() {
                if b().is_orthonormal() { check_orthonormal(&b()); }
            }
        }
    )*};
}

basis_tests! {
    haar => "haar", m2 => "m2", m3 => "m3", m4 => "m4", f2 => "f2", f3 => "f3",
}

#[test]
fn f2_details_match_design() {
    let b = Basis::from_name("f2").unwrap();
    let s = b.synthesis();
    let r5 = 2.0 * 5f64.sqrt();
    let want = [
        [0.5f64.sqrt(), 0.5f64.sqrt(), 0.0, 0.0],
        [0.0, 0.0, 0.5f64.sqrt(), 0.5f64.sqrt()],
        [0.5, -0.5, -0.5, 0.5],
        [1.0 / r5, -3.0 / r5, 3.0 / r5, -1.0 / r5],
    ];
    for r in 0..4 {
        for c in 0..4 {
            assert!((s[[r, c]] - want[r][c]).abs() < 1e-14, "S[{r},{c}]");
        }
    }
    assert!(!b.is_orthonormal());
}

#[test]
fn haar_aliases() {
    for n in ["haar", "m1", "f1", "HAAR"] {
        assert_eq!(Basis::from_name(n).unwrap().name(), "haar");
    }
    assert!(Basis::from_name("m9").is_err());
}

#[test]
fn tensor_filters_are_kronecker_products() {
    for b in Basis::all() {
        let s2 = b.synthesis_2d();
        let d2 = b.dual_2d();
        let p = s2.dot(&d2.t());
        let n = p.nrows();
        assert_eq!(n, 4 * b.m() * b.m());
        for r in 0..n {
            for c in 0..n {
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((p[[r, c]] - want).abs() < 1e-12);
            }
        }
    }
}
