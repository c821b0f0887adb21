//! Small dense helpers of the basis construction: composite Gauss rules,
//! the tensor-product filter, the inverse of a filter and the sign
//! convention of detail rows.

use ndarray::Array2;

use crate::quadrature::GaussLegendre;

/// `k` equal panels with an `n`-point Gauss rule in each, on [0, 1].
pub fn composite_rule(k: usize, n: usize) -> GaussLegendre {
    let g = GaussLegendre::new(n);
    let mut nodes = Vec::with_capacity(k * n);
    let mut weights = Vec::with_capacity(k * n);
    for p in 0..k {
        let a = p as f64 / k as f64;
        let b = (p + 1) as f64 / k as f64;
        for (x, w) in g.mapped(a, b) {
            nodes.push(x);
            weights.push(w);
        }
    }
    GaussLegendre { nodes, weights }
}

/// The D = 2 tensor product of a 2M×2M filter `f` (see `Basis::synthesis_2d`).
pub(super) fn tensor2(f: &Array2<f64>, m: usize) -> Array2<f64> {
    let mm = m * m;
    let mut out = Array2::zeros((4 * mm, 4 * mm));
    for kind in 0..4 {
        let (ku, kv) = (kind & 1, kind >> 1);
        for au in 0..m {
            for av in 0..m {
                let row = kind * mm + au * m + av;
                for child in 0..4 {
                    let (cu, cv) = (child & 1, child >> 1);
                    for bu in 0..m {
                        for bv in 0..m {
                            let col = child * mm + bu * m + bv;
                            out[[row, col]] =
                                f[[ku * m + au, cu * m + bu]] * f[[kv * m + av, cv * m + bv]];
                        }
                    }
                }
            }
        }
    }
    out
}

/// Inverse of a small square matrix by Gauss–Jordan with partial pivoting.
pub(crate) fn invert(a: &Array2<f64>) -> Array2<f64> {
    let n = a.nrows();
    let mut m = a.clone();
    let mut inv = Array2::<f64>::eye(n);
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| m[[i, col]].abs().total_cmp(&m[[j, col]].abs()))
            .expect("non-empty");
        assert!(m[[piv, col]].abs() > 1e-14, "singular filter matrix");
        for k in 0..n {
            m.swap([col, k], [piv, k]);
            inv.swap([col, k], [piv, k]);
        }
        let p = m[[col, col]];
        for k in 0..n {
            m[[col, k]] /= p;
            inv[[col, k]] /= p;
        }
        for r in 0..n {
            if r != col {
                let f = m[[r, col]];
                if f != 0.0 {
                    for k in 0..n {
                        m[[r, k]] -= f * m[[col, k]];
                        inv[[r, k]] -= f * inv[[col, k]];
                    }
                }
            }
        }
    }
    inv
}

/// Signs a detail row so that its first entry of magnitude > 1e-12 is positive.
pub(super) fn sign_first_positive(row: &mut [f64]) {
    if let Some(&first) = row.iter().find(|x| x.abs() > 1e-12) {
        if first < 0.0 {
            row.iter_mut().for_each(|x| *x = -*x);
        }
    }
}
