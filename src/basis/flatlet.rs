//! The flatlet synthesis matrix of F_M (§7.1, Fig 4).
//!
//! A node holds M boxes of width 1/M. Its 2M children's boxes (M per child,
//! left child first) have width 1/(2M). Smooth row a is the normalised sum of
//! child boxes 2a and 2a + 1: `S[a, 2a] = S[a, 2a+1] = 1/√2`.
//!
//! Detail row j is the discrete orthogonal (Gram) polynomial of degree M + j
//! on the 2M child box centres, normalised and signed so that its first entry
//! is positive. Being orthogonal to every sampled polynomial of degree < M,
//! and the box integral of a degree-k polynomial being a degree-k polynomial
//! of the box centre, each ψ has M continuous vanishing moments.
//! For F2: ψ_1 = [1, −1, −1, 1]/2 and ψ_2 = [1, −3, 3, −1]/(2√5).

use ndarray::Array2;

pub(super) fn synthesis(m: usize) -> Array2<f64> {
    let n = 2 * m;
    let mut s = Array2::<f64>::zeros((n, n));
    let r = std::f64::consts::FRAC_1_SQRT_2;
    for a in 0..m {
        s[[a, 2 * a]] = r;
        s[[a, 2 * a + 1]] = r;
    }
    // Gram polynomials: Gram–Schmidt of the monomials x^k at x = 0..2M−1
    // (centred for conditioning), in increasing degree.
    let centre = (n as f64 - 1.0) / 2.0;
    let mut g: Vec<Vec<f64>> = Vec::with_capacity(n);
    for k in 0..n {
        let mut v: Vec<f64> = (0..n).map(|i| (i as f64 - centre).powi(k as i32)).collect();
        for _ in 0..2 {
            for u in &g {
                let dot: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(x, y)| *x -= dot * y);
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
        g.push(v);
    }
    for j in 0..m {
        let mut row = g[m + j].clone();
        super::linalg::sign_first_positive(&mut row);
        for c in 0..n {
            s[[m + j, c]] = row[c];
        }
    }
    s
}
