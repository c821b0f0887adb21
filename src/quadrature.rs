//! Gauss–Legendre quadrature on the unit interval.
//!
//! An `n`-point rule integrates polynomials of degree ≤ 2n − 1 exactly
//! (§7.3). Nodes are the roots of the Legendre polynomial P_n, found by
//! Newton's method from Chebyshev starting guesses; weights are
//! `2 / ((1 − x²) P_n'(x)²)`, halved when mapped from [−1, 1] to [0, 1].

/// An `n`-point Gauss–Legendre rule on [0, 1]: `Σ w_k f(x_k) ≈ ∫₀¹ f`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The `n`-point rule, `n ≥ 1`. Nodes are increasing.
    pub fn new(n: usize) -> Self {
        assert!(n >= 1, "a Gauss rule needs at least one point");
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n.div_ceil(2) {
            // Chebyshev-like initial guess for the i-th largest root.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre_and_derivative(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre_and_derivative(n, x);
            dp = if d != 0.0 { d } else { dp };
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            // Map to [0, 1]: x ↦ (1 ± x)/2, weight halves.
            nodes[i] = 0.5 * (1.0 - x);
            nodes[n - 1 - i] = 0.5 * (1.0 + x);
            weights[i] = 0.5 * w;
            weights[n - 1 - i] = 0.5 * w;
        }
        GaussLegendre { nodes, weights }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a rule has at least one point.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The rule mapped to the interval [a, b].
    pub fn mapped(&self, a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let h = b - a;
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(move |(&x, &w)| (a + h * x, h * w))
    }

    /// `∫_a^b f` by this rule.
    pub fn integrate(&self, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
        self.mapped(a, b).map(|(x, w)| w * f(x)).sum()
    }
}

/// `(P_n(x), P_n'(x))` on [−1, 1] by the three-term recurrence.
fn legendre_and_derivative(n: usize, x: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = x;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// The orthonormal Legendre polynomials on [0, 1]:
/// `out[a] = √(2a+1) · P_a(2s − 1)`, for `a < out.len()`.
pub fn orthonormal_legendre(s: f64, out: &mut [f64]) {
    let x = 2.0 * s - 1.0;
    let mut p0 = 1.0;
    let mut p1 = x;
    for (a, o) in out.iter_mut().enumerate() {
        let p = match a {
            0 => 1.0,
            1 => x,
            _ => {
                let kf = a as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
                p2
            }
        };
        *o = ((2 * a + 1) as f64).sqrt() * p;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_exactly() {
        for n in 1..=20 {
            let g = GaussLegendre::new(n);
            for deg in 0..2 * n {
                let got = g.integrate(0.0, 1.0, |x| x.powi(deg as i32));
                let want = 1.0 / (deg as f64 + 1.0);
                assert!(
                    (got - want).abs() < 1e-14,
                    "n={n} deg={deg}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn legendre_is_orthonormal() {
        let g = GaussLegendre::new(12);
        let mut v = [0.0; 8];
        let mut gram = [[0.0; 8]; 8];
        for (x, w) in g.mapped(0.0, 1.0) {
            orthonormal_legendre(x, &mut v);
            for a in 0..8 {
                for b in 0..8 {
                    gram[a][b] += w * v[a] * v[b];
                }
            }
        }
        for (a, row) in gram.iter().enumerate() {
            for (b, &x) in row.iter().enumerate() {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((x - want).abs() < 1e-13);
            }
        }
    }
}
