//! Radiosity values reconstructed from the basis functions.
//!
//! A node of parameter width w carries functions `w^{−D/2} φ_a(local)`; the
//! value at a point is `Σ_a B_a w^{−D/2} φ_a`, the physical radiosity
//! (DESIGN.md, "Reconstruction"). For F_M leaves above the finest level L the
//! gathered inner products are pushed further down with the dual synthesis
//! Dᵀ to level L along the path to the point ("the final answer is still
//! represented as a piecewise constant function, albeit at the finest
//! resolution φ_L", §7.1); without that, F_M would collapse to Haar at the
//! leaf's box size. For M_M the push below a leaf leaves the function unchanged.

use super::tree::{ChildBlocks, NodeKey, Tree};
use crate::basis::{Basis, Family};

/// A reconstructed solution: the arena with leaf coefficients.
#[derive(Debug, Clone)]
pub struct Solution {
    pub basis: Basis,
    pub tree: Tree,
    pub max_level: u8,
    /// Emission per surface (constant over a surface).
    pub emission: Vec<f64>,
    /// Total coefficients B at every node id (leaves meaningful), n per node.
    pub b: Vec<f64>,
    /// Gathered inner products at every node id (leaves meaningful).
    pub g: Vec<f64>,
    blocks: ChildBlocks,
}

impl Solution {
    pub fn new(
        basis: Basis,
        tree: Tree,
        max_level: u8,
        emission: Vec<f64>,
        b: Vec<f64>,
        g: Vec<f64>,
    ) -> Solution {
        let blocks = ChildBlocks::new(&basis, tree.dim);
        Solution {
            basis,
            tree,
            max_level,
            emission,
            b,
            g,
            blocks,
        }
    }

    fn n(&self) -> usize {
        self.blocks.n
    }

    /// The node functions `w^{−D/2} φ_a` of `key` at parameter point `p`
    /// (`out.len() == M^D ≤ 16`).
    pub fn node_functions(&self, key: NodeKey, p: [f64; 2], out: &mut [f64]) {
        let dim = self.tree.dim;
        let (lo, w) = key.param_box(dim);
        let m = self.basis.m();
        let scale = if dim == 1 {
            w.sqrt().recip()
        } else {
            w.recip()
        };
        let clamp = |x: f64| x.clamp(0.0, 1.0);
        let mut fu = [0.0; 4];
        self.basis.eval_phi(clamp((p[0] - lo[0]) / w), &mut fu[..m]);
        if dim == 1 {
            for (o, f) in out.iter_mut().zip(&fu[..m]) {
                *o = scale * f;
            }
        } else {
            let mut fv = [0.0; 4];
            self.basis.eval_phi(clamp((p[1] - lo[1]) / w), &mut fv[..m]);
            for a in 0..m {
                for c in 0..m {
                    out[a * m + c] = scale * fu[a] * fv[c];
                }
            }
        }
    }

    /// Radiosity at parameter point `p` of `surface`.
    pub fn eval(&self, surface: usize, p: [f64; 2]) -> f64 {
        let n = self.n();
        let dim = self.tree.dim;
        let leaf = self.tree.leaf_at(surface, p);
        let key = self.tree.nodes[leaf as usize].key;
        let mut phi = [0.0; 16];
        let push_below = self.basis.family() == Family::Flatlet
            && self.basis.m() > 1
            && key.level < self.max_level;
        if !push_below {
            self.node_functions(key, p, &mut phi[..n]);
            let b = &self.b[leaf as usize * n..(leaf as usize + 1) * n];
            return b.iter().zip(&phi[..n]).map(|(x, y)| x * y).sum();
        }
        let mut g = [0.0; 16];
        g[..n].copy_from_slice(&self.g[leaf as usize * n..(leaf as usize + 1) * n]);
        let mut k = key;
        while k.level < self.max_level {
            let child = NodeKey::containing(surface, k.level + 1, p, dim);
            let mut next = [0.0; 16];
            self.blocks
                .push_add(child.child_slot(dim), &g[..n], &mut next[..n]);
            g = next;
            k = child;
        }
        self.node_functions(k, p, &mut phi[..n]);
        self.emission[surface]
            + g[..n]
                .iter()
                .zip(&phi[..n])
                .map(|(x, y)| x * y)
                .sum::<f64>()
    }

    /// Max |B| over the sample points of `key` (for brightness weighting).
    pub fn max_abs_over(&self, key: NodeKey, axis: &[f64]) -> f64 {
        let dim = self.tree.dim;
        let (lo, w) = key.param_box(dim);
        let s = key.surface as usize;
        let mut best = 0.0f64;
        for &x in axis {
            if dim == 1 {
                best = best.max(self.eval(s, [lo[0] + w * x, 0.0]).abs());
            } else {
                for &y in axis {
                    best = best.max(self.eval(s, [lo[0] + w * x, lo[1] + w * y]).abs());
                }
            }
        }
        best
    }
}

/// The coefficients of a constant `e` on a node of width w: `e·w^{D/2}` on
/// φ_0 for M_M; `e·(w/M)^{D/2}` on every box for F_M.
pub fn constant_coefficients(basis: &Basis, dim: usize, w: f64, e: f64, out: &mut [f64]) {
    out.fill(0.0);
    match basis.family() {
        Family::Multiwavelet => out[0] = e * w.powf(dim as f64 / 2.0),
        Family::Flatlet => {
            let c = e * (w / basis.m() as f64).powf(dim as f64 / 2.0);
            out.fill(c);
        }
    }
}

impl Solution {
    /// A solution on the uniform tree of `level` (every leaf at that level),
    /// from finest coefficients `x` (surface-major, node-major) and emission `e`.
    #[allow(clippy::too_many_arguments)]
    pub fn uniform(
        basis: &Basis,
        dim: usize,
        surfaces: usize,
        level: u8,
        emission: Vec<f64>,
        x: &[f64],
        e: &[f64],
    ) -> Solution {
        let per = 1usize << (dim * level as usize);
        let keys = (0..surfaces).flat_map(|s| {
            (0..per as u64).map(move |index| NodeKey {
                surface: s as u32,
                level,
                index,
            })
        });
        let tree = Tree::from_keys(dim, surfaces, keys);
        let n = basis.m().pow(dim as u32);
        let mut b = vec![0.0; tree.len() * n];
        let mut g = vec![0.0; tree.len() * n];
        for s in 0..surfaces {
            for i in 0..per {
                let key = NodeKey {
                    surface: s as u32,
                    level,
                    index: i as u64,
                };
                let id = tree.id(key).expect("uniform tree has every leaf") as usize;
                let off = (s * per + i) * n;
                for a in 0..n {
                    b[id * n + a] = x[off + a];
                    g[id * n + a] = x[off + a] - e[off + a];
                }
            }
        }
        Solution::new(basis.clone(), tree, level, emission, b, g)
    }

    /// `∫|self − other| dA / ∫|other| dA` over the surfaces in `surfaces`,
    /// with `areas` their physical measures. Composite rule: 4 sub-cells × 4
    /// Gauss points per axis in each cell of level `level` (D = 1 only uses u).
    pub fn relative_l1(
        &self,
        other: &Solution,
        surfaces: &[usize],
        areas: &[f64],
        level: u8,
    ) -> f64 {
        let dim = self.tree.dim;
        let g = crate::quadrature::GaussLegendre::new(4);
        let cells = 1usize << level;
        let sub = 4usize;
        let h = 1.0 / (cells * sub) as f64;
        let axis: Vec<(f64, f64)> = (0..cells * sub)
            .flat_map(|c| {
                g.mapped(c as f64 * h, (c + 1) as f64 * h)
                    .collect::<Vec<_>>()
            })
            .collect();
        let (mut num, mut den) = (0.0, 0.0);
        for (&s, &area) in surfaces.iter().zip(areas) {
            let mut acc = |p: [f64; 2], w: f64| {
                let b = other.eval(s, p);
                num += area * w * (self.eval(s, p) - b).abs();
                den += area * w * b.abs();
            };
            if dim == 1 {
                for &(u, w) in &axis {
                    acc([u, 0.0], w);
                }
            } else {
                for &(u, wu) in &axis {
                    for &(v, wv) in &axis {
                        acc([u, v], wu * wv);
                    }
                }
            }
        }
        if den == 0.0 {
            num
        } else {
            num / den
        }
    }
}
