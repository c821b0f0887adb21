//! The bottom-up thresholded non-standard operator (§5, §6.1).
//!
//! Each surface pair's finest-level Galerkin block is transformed by the
//! non-standard PyramidUp (S on both indices) and thresholded at
//! `eps · max|c|` of that pair. Applying it is the paper's three phases:
//!
//! 1. **Pull**: the φ and ψ coefficients of B at every level (analysis with D).
//! 2. **Gather**: with the tableau's blocks,
//!    `Gφ_0 += kφφ Bφ_0`, and for every level i
//!    `Gφ_i += kβ_i Bψ_i` (φ(s)ψ(t)), `Gψ_i += kγ_i Bφ_i` (ψ(s)φ(t)) and
//!    `Gψ_i += kα_i Bψ_i` (ψ(s)ψ(t)).
//! 3. **Push**: `Gφ_{i+1} += XformDown(Gφ_i, Gψ_i)` with the dual synthesis Dᵀ.
//!
//! With nothing thresholded this reproduces the dense operator exactly,
//! since `Dᵀ S = I` at every level.

use std::ops::Range;

use ndarray::Array2;

use super::pyramid::{pull, push, Pyramid};
use super::{nonstandard_up, CoeffKind, Filters};
use crate::basis::Basis;
use crate::hierarchy::Operator;

/// Offsets of a flattened pyramid: φ_0..φ_L, then ψ_0..ψ_{L−1}.
#[derive(Debug, Clone, Copy)]
struct Layout {
    m: usize,
    levels: u32,
}

impl Layout {
    fn phi(&self, level: u32) -> usize {
        self.m * ((1usize << level) - 1)
    }
    fn psi(&self, level: u32) -> usize {
        self.phi(self.levels + 1) + self.m * ((1usize << level) - 1)
    }
    fn len(&self) -> usize {
        self.psi(self.levels)
    }
    /// The flat offset of tableau index `x` seen from a block whose other
    /// index lies in region `other`: the φ of the block's level, or ψ.
    fn region(&self, x: usize) -> Option<u32> {
        (x >= self.m).then(|| (x / self.m).ilog2())
    }
    fn flatten(&self, p: &Pyramid) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.len());
        p.phi.iter().for_each(|x| v.extend_from_slice(x));
        p.psi.iter().for_each(|x| v.extend_from_slice(x));
        v
    }
    fn unflatten(&self, v: &[f64]) -> Pyramid {
        Pyramid {
            phi: (0..=self.levels)
                .map(|i| v[self.phi(i)..self.phi(i) + (self.m << i)].to_vec())
                .collect(),
            psi: (0..self.levels)
                .map(|i| v[self.psi(i)..self.psi(i) + (self.m << i)].to_vec())
                .collect(),
        }
    }
    /// Maps tableau entry (r, c) to flat (receiver G offset, source B offset).
    fn decode(&self, r: usize, c: usize) -> (usize, usize) {
        let m = self.m;
        match (self.region(r), self.region(c)) {
            (None, None) => (self.phi(0) + r, self.phi(0) + c),
            (Some(i), Some(j)) if i == j => {
                (self.psi(i) + r - (m << i), self.psi(i) + c - (m << i))
            }
            // ψ_i(s) φ_i(t): kγ.
            (Some(i), _) if self.region(c).is_none_or(|j| j < i) => {
                (self.psi(i) + r - (m << i), self.phi(i) + c)
            }
            // φ_j(s) ψ_j(t): kβ.
            (_, Some(j)) => (self.phi(j) + r, self.psi(j) + c - (m << j)),
            (Some(_), None) => unreachable!("handled by the γ arm"),
        }
    }
}

/// One thresholded pair: entries `g[dst] += v · b[src]` in flat pyramid offsets.
#[derive(Debug, Clone)]
struct PairTerms {
    src_surface: usize,
    dst: Vec<u32>,
    src: Vec<u32>,
    val: Vec<f64>,
}

/// The bottom-up operator over the finest-level coefficients of every surface.
#[derive(Debug, Clone)]
pub struct BottomUpOperator {
    layout: Layout,
    primal: Filters,
    dual: Filters,
    surfaces: usize,
    /// Terms per receiver surface.
    terms: Vec<Vec<PairTerms>>,
    /// Retained coefficients and the total before thresholding.
    pub retained: usize,
    pub total: usize,
}

impl BottomUpOperator {
    /// From the finest-level blocks `(receiver, source, K_pq)` (ρ included),
    /// each (2^L·M)², thresholded at `eps · max|c|` of each transformed block.
    pub fn new(
        basis: &Basis,
        levels: u32,
        surfaces: usize,
        blocks: Vec<(usize, usize, Array2<f64>)>,
        eps: f64,
    ) -> BottomUpOperator {
        let layout = Layout {
            m: basis.m(),
            levels,
        };
        let mut terms: Vec<Vec<PairTerms>> = vec![Vec::new(); surfaces];
        let (mut retained, mut total) = (0, 0);
        for (p, q, mut k) in blocks {
            nonstandard_up(basis, CoeffKind::Dual, &mut k);
            let max = k.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            total += k.len();
            let mut t = PairTerms {
                src_surface: q,
                dst: Vec::new(),
                src: Vec::new(),
                val: Vec::new(),
            };
            for ((r, c), &v) in k.indexed_iter() {
                if v != 0.0 && v.abs() > eps * max {
                    let (d, s) = layout.decode(r, c);
                    t.dst.push(d as u32);
                    t.src.push(s as u32);
                    t.val.push(v);
                }
            }
            retained += t.val.len();
            terms[p].push(t);
        }
        BottomUpOperator {
            layout,
            primal: Filters::new(basis, CoeffKind::Primal),
            dual: Filters::new(basis, CoeffKind::Dual),
            surfaces,
            terms,
            retained,
            total,
        }
    }

    fn finest_len(&self) -> usize {
        self.layout.m << self.layout.levels
    }

    fn pulled(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let n = self.finest_len();
        (0..self.surfaces)
            .map(|s| {
                self.layout
                    .flatten(&pull(&self.primal, &x[s * n..(s + 1) * n]))
            })
            .collect()
    }

    fn gather_push(&self, p: usize, pulled: &[Vec<f64>], out: &mut [f64]) {
        let mut g = vec![0.0; self.layout.len()];
        for t in &self.terms[p] {
            let b = &pulled[t.src_surface];
            for ((&d, &s), &v) in t.dst.iter().zip(&t.src).zip(&t.val) {
                g[d as usize] += v * b[s as usize];
            }
        }
        out.copy_from_slice(&push(&self.dual, self.layout.unflatten(&g)));
    }
}

impl Operator for BottomUpOperator {
    fn len(&self) -> usize {
        self.surfaces * self.finest_len()
    }
    fn blocks(&self) -> Vec<Range<usize>> {
        let n = self.finest_len();
        (0..self.surfaces).map(|s| s * n..(s + 1) * n).collect()
    }
    fn apply_block(&self, block: usize, x: &[f64], out: &mut [f64]) {
        let pulled = self.pulled(x);
        self.gather_push(block, &pulled, out);
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        let pulled = self.pulled(x);
        let n = self.finest_len();
        for p in 0..self.surfaces {
            self.gather_push(p, &pulled, &mut out[p * n..(p + 1) * n]);
        }
    }
}
