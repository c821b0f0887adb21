//! The O(n) claim as Beylkin, Coifman and Rokhlin state it: for a fixed
//! tolerance, the significant coefficients of an operator's non-standard
//! form grow at most linearly in n.
//!
//! * **Bottom-up.** For a segment pair cut into n elements each, the count
//!   of `|c| > eps · max|c|` in the non-standard transform of the (n·M)²
//!   Galerkin matrix, at fixed eps, for n = 64 … 4096. One matrix is held at
//!   a time and transformed in place (peak 1.5× the matrix: 805 MB for M2
//!   at n = 4096), then dropped.
//! * **Top-down.** Links and leaves of a solve at fixed eps (the oracle's
//!   brightness-weighted eps) as the finest level L = log₂ n grows.
//!
//! **What sets the growth.** A tableau coefficient of level ℓ on a node
//! pair at distance d·2^-ℓ from a singularity of a kernel homogeneous of
//! degree −1 (the corner: G ∝ 1/r near the shared point) does not depend on
//! ℓ for fixed d, so above a fixed eps each level adds the same number of
//! coefficients near the corner: the count grows like log n once the levels
//! are finer than the threshold resolves everywhere. A smooth kernel (the
//! parallel pair) has coefficients falling like 2^{-ℓ(M+1)} per level, so
//! its count stops growing altogether. BCR's linear growth needs a
//! singularity along the whole diagonal s = t (a surface interacting with
//! itself or with a touching coplanar neighbour), which no flatland pair
//! has: a segment does not see itself. [`per_level`] counts where the
//! significant coefficients live, to check this rather than assume it.

use crate::basis::Basis;
use crate::flatland::{dense_galerkin, solve_scene, Options, Scene, Visibility};
use crate::transform::{nonstandard_up_slice, CoeffKind};

/// The fixed tolerances of the study.
pub const GROWTH_EPS: [f64; 3] = [1e-3, 1e-4, 1e-5];

/// Significant counts of one pair at one n.
#[derive(Debug, Clone, PartialEq)]
pub struct Counts {
    /// `|c| > eps · max|c|`, one per eps.
    pub significant: Vec<usize>,
    /// `per_level[e][ℓ]`: the significant coefficients of eps `e` on
    /// supports of level ℓ (the root φφ counts as level 0).
    pub per_level: Vec<Vec<usize>>,
    /// (n·M)².
    pub total: usize,
    pub kernel_evaluations: usize,
}

/// The level of tableau entry (r, c) (see `projection::support_of`).
fn entry_level(r: usize, c: usize, m: usize) -> usize {
    let lv = |x: usize| {
        let node = x / m;
        if node == 0 {
            0
        } else {
            (usize::BITS - 1 - node.leading_zeros()) as usize
        }
    };
    lv(r).max(lv(c))
}

/// Counts of the non-standard transform of pair (recv, src) at n elements
/// per segment, for each eps: one dense matrix, transformed in place.
pub fn bottom_up_counts(
    scene: &Scene,
    basis: &Basis,
    recv: usize,
    src: usize,
    n: usize,
    eps: &[f64],
) -> Counts {
    let m = basis.m();
    let side = n * m;
    let mut d = dense_galerkin(scene, basis, recv, src, n, &Visibility::default());
    let evals = d.kernel_evaluations;
    let data = d
        .matrix
        .as_slice_mut()
        .expect("dense_galerkin is standard layout");
    nonstandard_up_slice(basis, CoeffKind::Dual, data, side);
    let max = data.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let levels = n.trailing_zeros() as usize;
    let mut significant = vec![0; eps.len()];
    let mut per_level = vec![vec![0; levels.max(1)]; eps.len()];
    let loosest = eps.iter().copied().fold(f64::INFINITY, f64::min);
    for (i, x) in data.iter().enumerate() {
        let a = x.abs();
        if a <= loosest * max {
            continue;
        }
        let lv = entry_level(i / side, i % side, m).min(levels.max(1) - 1);
        for (e, &tol) in eps.iter().enumerate() {
            if a > tol * max {
                significant[e] += 1;
                per_level[e][lv] += 1;
            }
        }
    }
    Counts {
        significant,
        per_level,
        total: side * side,
        kernel_evaluations: evals,
    }
}

/// Links and leaves of one top-down solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopDownCounts {
    pub links: u64,
    /// Links of the pair asked for (receiver, source).
    pub pair_links: u64,
    pub leaves: u64,
}

/// A top-down solve of `scene` at `eps` and finest level `level`
/// (`--split both`, the default oracle, rays and seed).
pub fn top_down_counts(
    scene: &Scene,
    basis: &Basis,
    eps: f64,
    level: u8,
    pair: (usize, usize),
) -> anyhow::Result<TopDownCounts> {
    let mut c = Options::new(basis.clone());
    c.eps = eps;
    c.max_level = level;
    let r = solve_scene(scene, &c, u128::MAX)?;
    let pair_links = r
        .links
        .iter()
        .filter(|l| l.recv.surface() == pair.0 && l.src.surface() == pair.1)
        .count() as u64;
    Ok(TopDownCounts {
        links: r.counters.links,
        pair_links,
        leaves: r.counters.leaves,
    })
}

/// The least-squares exponent of `y ∝ x^α` over the points with x ≥ `from`,
/// or None with fewer than two such points.
pub fn fit_exponent(points: &[(f64, f64)], from: f64) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0 >= from && p.0 > 0.0 && p.1 > 0.0)
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let k = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / k,
        pts.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let num: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    Some(num / den)
}

/// One row of the study's CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct GrowthRow {
    /// "bottom-up" or "top-down".
    pub method: &'static str,
    /// "corner" (room floor ← right), "parallel", or for top-down "room".
    pub case: String,
    /// What `count` counts: "significant", "links", "pair_links", "leaves".
    pub quantity: &'static str,
    pub basis: String,
    pub eps: f64,
    pub n: usize,
    pub count: u64,
    /// Bottom-up: the tableau's size (n·M)².
    pub total: Option<u64>,
}

/// A fitted exponent of one curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub method: &'static str,
    pub case: String,
    pub quantity: &'static str,
    pub basis: String,
    pub eps: f64,
    /// The fit uses n ≥ this.
    pub from: usize,
    pub points: usize,
    pub exponent: Option<f64>,
}

/// Fits every (method, case, quantity, basis, eps) curve of `rows` over n ≥ `from`.
pub fn fit_all(rows: &[GrowthRow], from: usize) -> Vec<Fit> {
    let mut keys: Vec<(&'static str, String, &'static str, String, u64)> = Vec::new();
    for r in rows {
        let k = (
            r.method,
            r.case.clone(),
            r.quantity,
            r.basis.clone(),
            r.eps.to_bits(),
        );
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(method, case, quantity, basis, eps_bits)| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| {
                    r.method == method
                        && r.case == case
                        && r.quantity == quantity
                        && r.basis == basis
                        && r.eps.to_bits() == eps_bits
                })
                .map(|r| (r.n as f64, r.count as f64))
                .collect();
            Fit {
                method,
                case,
                quantity,
                basis,
                eps: f64::from_bits(eps_bits),
                from,
                points: pts.iter().filter(|p| p.0 >= from as f64).count(),
                exponent: fit_exponent(&pts, from as f64),
            }
        })
        .collect()
}
