//! A toy world with a transport known in closed form.
//!
//! Surface s has the parameter domain of `D`, a constant Jacobian (its area
//! `A_s`) and nothing in the way of anything. The point kernel between two
//! different surfaces is `G(u, v) = g·(1 + α u₀)(1 + α v₀)`, so
//! `transport = G·A_p·A_q` and a link's ρ-free coefficients are
//! `∫∫ G A_q φ_a^p φ_b^q`: with α = 0, `g·A_q·(∫φ_a^p)(∫φ_b^q)`.

use std::marker::PhantomData;

use crate::basis::Basis;
use crate::hierarchy::{Domain, NodeKey, PairCoefficients, Param, Visibility, World, MAX_COEFFS};

#[derive(Debug, Clone)]
pub struct Toy<D> {
    pub g: f64,
    pub alpha: f64,
    pub area: Vec<f64>,
    pub rho: Vec<f64>,
    pub emission: Vec<f64>,
    /// Whether every pair counts as touching (the kernel's singularity).
    pub touching: bool,
    domain: PhantomData<D>,
}

impl<D: Domain> Toy<D> {
    /// Two surfaces: a lit reflector (0) and a dark one (1), constant G.
    pub fn two(g: f64, alpha: f64) -> Toy<D> {
        Toy {
            g,
            alpha,
            area: vec![1.0, 2.0],
            rho: vec![0.5, 0.8],
            emission: vec![1.0, 0.0],
            touching: false,
            domain: PhantomData,
        }
    }

    /// The exact (constant) radiosity of [`Toy::two`] with α = 0:
    /// `B_0 = E_0 / (1 − ρ_0 ρ_1 F_01 F_10)`, `B_1 = ρ_1 F_10 B_0`, with
    /// `F_pq = g A_q`.
    pub fn constant_solution(&self) -> [f64; 2] {
        let (f01, f10) = (self.g * self.area[1], self.g * self.area[0]);
        let b0 = (self.emission[0] + self.rho[0] * f01 * self.emission[1])
            / (1.0 - self.rho[0] * self.rho[1] * f01 * f10);
        [b0, self.emission[1] + self.rho[1] * f10 * b0]
    }

    fn kernel(&self, u: Param, v: Param) -> f64 {
        self.g * (1.0 + self.alpha * u[0]) * (1.0 + self.alpha * v[0])
    }
}

impl<D: Domain> World for Toy<D> {
    type Domain = D;

    fn surface_count(&self) -> usize {
        self.area.len()
    }
    fn reflectance(&self, surface: usize) -> f64 {
        self.rho[surface]
    }
    fn emission(&self, surface: usize) -> f64 {
        self.emission[surface]
    }
    fn area(&self, surface: usize) -> f64 {
        self.area[surface]
    }
    fn can_interact(&self, recv: usize, src: usize) -> bool {
        recv != src
    }
    fn transport(&self, recv: usize, u: Param, src: usize, v: Param) -> f64 {
        self.kernel(u, v) * self.area[recv] * self.area[src]
    }
    fn visibility(&self, _recv: NodeKey, _src: NodeKey) -> Visibility {
        Visibility {
            fraction: 1.0,
            rays: 0,
            exact: true,
        }
    }
    fn touching(&self, _recv: NodeKey, _src: NodeKey) -> bool {
        self.touching
    }
    /// `∫∫ G A_q φ_a^p φ_b^q` by the tensor product rule of the basis (exact
    /// for the toy's kernel, of degree 1 per axis).
    fn link_coefficients(&self, basis: &Basis, recv: NodeKey, src: NodeKey) -> PairCoefficients {
        let n = D::coeffs(basis);
        let rule = basis.product_rule(1);
        let (lp, wp) = D::param_box(recv);
        let (lq, wq) = D::param_box(src);
        let (mp, mq) = (D::measure(wp), D::measure(wq));
        let aq = self.area[src.surface()];
        let mut k = vec![0.0; n * n];
        let mut evaluations = 0;
        let (mut fp, mut fq) = ([0.0; MAX_COEFFS], [0.0; MAX_COEFFS]);
        D::for_each_point(lp, wp, &rule.nodes, &rule.weights, |u, wu| {
            D::node_functions(basis, recv, u, &mut fp[..n]);
            D::for_each_point(lq, wq, &rule.nodes, &rule.weights, |v, wv| {
                D::node_functions(basis, src, v, &mut fq[..n]);
                let w = wu * mp * wv * mq * self.kernel(u, v) * aq;
                evaluations += 1;
                for a in 0..n {
                    for b in 0..n {
                        k[a * n + b] += w * fp[a] * fq[b];
                    }
                }
            });
        });
        PairCoefficients {
            k,
            kernel_evaluations: evaluations,
            rays: 0,
        }
    }
    fn centre_and_diameter(&self, key: NodeKey) -> ([f64; 3], f64) {
        let (lo, w) = D::param_box(key);
        let s = key.surface() as f64;
        ([lo[0] + 0.5 * w, lo[1] + 0.5 * w, 10.0 * s], w)
    }
}
