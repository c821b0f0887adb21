//! Bases against exact mathematics: orthonormality, vanishing moments, the
//! dual relation and the two-scale relation, by quadrature to 1e-12.

use wavrad::basis::{composite_rule, names_help, Basis, BASIS_NAMES, MAX_M};
use wavrad::quadrature::GaussLegendre;

/// A rule exact for the piecewise polynomials of every basis here
/// (degree ≤ 23 on each of 12 panels, which contain all box edges: M5's
/// ψ_j of degree 4 against the moments up to degree 9).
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

/// ∫ ψ_j(s) s^k ds for k < moments(j) vanishes; the next moment does not
/// for the orthonormal bases (Alpert's count is exact).
fn check_vanishing_moments(basis: &Basis) {
    let m = basis.m();
    let rule = fine_rule();
    let mut q = vec![0.0; m];
    for j in 0..m {
        let moments = basis.vanishing_moments(j);
        for k in 0..=moments {
            let mut integral = 0.0;
            for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
                basis.eval_psi(x, &mut q);
                // Centred at ½, the best-conditioned monomials on [0, 1].
                integral += w * q[j] * (x - 0.5).powi(k as i32);
            }
            if k < moments {
                assert!(
                    integral.abs() < 1e-12,
                    "{} psi_{j}: moment {k} = {integral}",
                    basis.name()
                );
            } else if basis.is_orthonormal() {
                // Against the size of what (s − ½)^k has beyond degree
                // k − 1: the norm of the monic Legendre polynomial of
                // degree k on [0, 1], (k!)² / ((2k)! √(2k + 1)).
                let fact = |n: usize| (1..=n).map(|i| i as f64).product::<f64>();
                let scale = fact(k).powi(2) / (fact(2 * k) * ((2 * k + 1) as f64).sqrt());
                assert!(
                    integral.abs() > 1e-2 * scale,
                    "{} psi_{j}: moment {k} = {integral} should not vanish (scale {scale})",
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
    haar => "haar", m2 => "m2", m3 => "m3", m4 => "m4", m5 => "m5", f2 => "f2", f3 => "f3",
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

#[test]
fn names_come_from_one_table() {
    let all = Basis::all();
    assert_eq!(all.len(), BASIS_NAMES.len());
    let help = names_help();
    for (b, name) in all.iter().zip(BASIS_NAMES) {
        assert_eq!(b.name(), name);
        assert!(help.contains(name), "{help} lacks {name}");
    }
    assert!(BASIS_NAMES.contains(&"m5"));
    assert_eq!(all.iter().map(Basis::m).max(), Some(MAX_M));
    let err = Basis::from_name("m9").unwrap_err().to_string();
    assert!(err.contains("`m9`") && err.contains(&help), "{err}");
}

#[test]
fn m5_is_alpert_with_five_functions() {
    let b = Basis::from_name("M5").unwrap();
    assert_eq!((b.name(), b.m()), ("m5", 5));
    assert!(b.is_orthonormal());
    assert_eq!(b.boxes_per_axis(), None);
    assert_eq!(b.polynomial_degree(), 4);
    assert_eq!(b.samples_per_axis(), 5);
    assert_eq!(b.separated_points(), 5);
    assert_eq!(
        (0..5).map(|j| b.vanishing_moments(j)).collect::<Vec<_>>(),
        [5, 6, 7, 8, 9]
    );
    assert_eq!(b.synthesis().dim(), (10, 10));
    assert_eq!(b.synthesis_2d().dim(), (100, 100));
}

/// Every detail row of S starts with a positive entry (the sign convention).
#[test]
fn detail_rows_start_positive() {
    for b in Basis::all() {
        let s = b.synthesis();
        let m = b.m();
        for j in m..2 * m {
            let first = (0..2 * m)
                .map(|c| s[[j, c]])
                .find(|x| x.abs() > 1e-12)
                .unwrap();
            assert!(first > 0.0, "{} row {j}", b.name());
        }
    }
}

/// The smooth rows of M_M are the parent's φ in the children's φ:
/// `S[a, side·M + b] = ∫ φ_a(s) √2 φ_b(2s − side) ds`, here by quadrature
/// of the evaluated functions on each half.
#[test]
fn multiwavelet_smooth_rows_are_child_projections() {
    for b in Basis::all()
        .into_iter()
        .filter(|b| b.boxes_per_axis().is_none())
    {
        let m = b.m();
        let s = b.synthesis();
        let g = GaussLegendre::new(m + 2);
        let (mut parent, mut child) = (vec![0.0; m], vec![0.0; m]);
        for side in 0..2 {
            let mut want = vec![vec![0.0; m]; m];
            for (x, w) in g.mapped(0.5 * side as f64, 0.5 * (side + 1) as f64) {
                b.eval_phi(x, &mut parent);
                b.eval_phi(2.0 * x - side as f64, &mut child);
                for a in 0..m {
                    for c in 0..m {
                        want[a][c] += w * parent[a] * 2f64.sqrt() * child[c];
                    }
                }
            }
            for a in 0..m {
                for c in 0..m {
                    let got = s[[a, side * m + c]];
                    assert!(
                        (got - want[a][c]).abs() < 1e-13,
                        "{} S[{a},{side}·M+{c}]",
                        b.name()
                    );
                }
            }
        }
    }
}

/// The last detail of M_M is fixed, up to sign, by its 2M − 1 vanishing
/// moments alone: solve the moment equations for its child coefficients
/// (last coefficient 1, Gaussian elimination) and compare with S's last row.
#[test]
fn multiwavelet_last_detail_solves_the_moment_equations() {
    for b in Basis::all()
        .into_iter()
        .filter(|b| b.boxes_per_axis().is_none())
    {
        let m = b.m();
        let n = 2 * m;
        let g = GaussLegendre::new(n + 1);
        let mut child = vec![0.0; m];
        // mom[k][c] = ∫ (s − ½)^k √2 φ_c^child(s) ds, k < 2M − 1.
        let mut mom = vec![vec![0.0; n]; n - 1];
        for side in 0..2 {
            for (x, w) in g.mapped(0.5 * side as f64, 0.5 * (side + 1) as f64) {
                b.eval_phi(2.0 * x - side as f64, &mut child);
                for (k, row) in mom.iter_mut().enumerate() {
                    for c in 0..m {
                        row[side * m + c] += w * (x - 0.5).powi(k as i32) * 2f64.sqrt() * child[c];
                    }
                }
            }
        }
        // Unknowns y_0..y_{n−2}, y_{n−1} = 1: Σ_c mom[k][c] y_c = 0.
        let mut a: Vec<Vec<f64>> = mom
            .iter()
            .map(|r| {
                let mut e = r[..n - 1].to_vec();
                e.push(-r[n - 1]);
                e
            })
            .collect();
        for col in 0..n - 1 {
            let piv = (col..n - 1)
                .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
                .unwrap();
            a.swap(col, piv);
            let pivot_row = a[col].clone();
            for (r, row) in a.iter_mut().enumerate() {
                if r != col {
                    let f = row[col] / pivot_row[col];
                    row.iter_mut()
                        .zip(&pivot_row)
                        .skip(col)
                        .for_each(|(x, p)| *x -= f * p);
                }
            }
        }
        let mut y: Vec<f64> = (0..n - 1).map(|i| a[i][n - 1] / a[i][i]).collect();
        y.push(1.0);
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let sign = if y.iter().find(|v| v.abs() > 1e-12).unwrap() > &0.0 {
            1.0
        } else {
            -1.0
        };
        let s = b.synthesis();
        for (c, v) in y.iter().enumerate() {
            let want = sign * v / norm;
            assert!(
                (s[[n - 1, c]] - want).abs() < 1e-10,
                "{} S[{},{c}]",
                b.name(),
                n - 1
            );
        }
    }
}
