//! The multiwavelet synthesis matrix of M_M (Alpert 1993).
//!
//! Smooth rows: `S[a, side·M + b] = ⟨φ_a^parent, φ_b^child(side)⟩`, computed
//! exactly by Gauss quadrature on each half.
//!
//! Detail rows: in the 2M-dimensional space spanned by the children's φ
//! (piecewise polynomials of degree < M), orthonormalise the projections of
//! the parent Legendre polynomials P_0, P_1, …, P_{2M−1} (Gram–Schmidt, in
//! that order). The first M vectors span the parent's φ; vector M + j is
//! orthogonal to every polynomial of degree < M + j, i.e. ψ_j has exactly
//! M + j vanishing moments, which fixes it up to sign. Because the children's
//! φ are orthonormal, the Euclidean product of coefficient rows is the L²
//! product of the functions.

use ndarray::Array2;

use crate::quadrature::{orthonormal_legendre, GaussLegendre};

pub(super) fn synthesis(m: usize) -> Array2<f64> {
    let n = 2 * m;
    // Projection of the parent's orthonormal Legendre polynomial of degree k
    // (k < 2M) onto child φ_b on each side.
    let rule = GaussLegendre::new(2 * m + 2);
    let mut proj = Array2::<f64>::zeros((n, n));
    let mut parent = vec![0.0; n];
    let mut child = vec![0.0; m];
    for side in 0..2 {
        for (x, w) in rule.mapped(0.0, 1.0) {
            orthonormal_legendre(x, &mut child);
            let s = 0.5 * (x + side as f64);
            orthonormal_legendre(s, &mut parent);
            // ∫_{half} P_k(s) √2 φ_b(2s − side) ds = ∫₀¹ P_k((x+side)/2) √2 φ_b(x) dx / 2.
            for k in 0..n {
                for b in 0..m {
                    proj[[k, side * m + b]] += w * parent[k] * child[b] / std::f64::consts::SQRT_2;
                }
            }
        }
    }
    // Modified Gram–Schmidt over rows 0..2M, twice for accuracy.
    let mut s = proj.clone();
    for k in 0..n {
        for _ in 0..2 {
            for j in 0..k {
                let dot: f64 = (0..n).map(|c| s[[k, c]] * s[[j, c]]).sum();
                for c in 0..n {
                    s[[k, c]] -= dot * s[[j, c]];
                }
            }
        }
        let norm: f64 = (0..n).map(|c| s[[k, c]] * s[[k, c]]).sum::<f64>().sqrt();
        assert!(norm > 1e-8, "moment vectors are dependent");
        for c in 0..n {
            s[[k, c]] /= norm;
        }
    }
    // The smooth rows are exactly the parent's φ (degree < M lies in the child space).
    for k in 0..m {
        for c in 0..n {
            s[[k, c]] = proj[[k, c]];
        }
    }
    for j in m..n {
        let mut row: Vec<f64> = (0..n).map(|c| s[[j, c]]).collect();
        super::linalg::sign_first_positive(&mut row);
        for c in 0..n {
            s[[j, c]] = row[c];
        }
    }
    s
}
