//! Sparsity of the projected flatland kernel (§5, Figs 5–7).
//!
//! The ρ-free finest-level Galerkin matrix of a segment pair (exactly the
//! form factors for boxes) is transformed by the non-standard PyramidUp with
//! the primal filters S on both indices, and its significant coefficients
//! `|c| > eps · max|c|` are counted.

use ndarray::Array2;

use crate::basis::Basis;
use crate::flatland::{dense_galerkin, Scene, Visibility};
use crate::transform::{nonstandard_up, significant_count, CoeffKind};

/// The thresholds of `sparsity.csv`.
pub const SPARSITY_EPS: [f64; 6] = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

/// One row of a sparsity table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SparsityRow {
    pub eps: f64,
    pub significant: usize,
    pub total: usize,
}

/// A pair's kernel matrix, its non-standard transform and its sparsity.
#[derive(Debug, Clone)]
pub struct PairMatrices {
    pub kernel: Array2<f64>,
    pub wavelet: Array2<f64>,
    pub sparsity: Vec<SparsityRow>,
    pub kernel_evaluations: usize,
}

/// Builds [`PairMatrices`] for receiver `recv` and source `src` at `n`
/// elements per segment.
pub fn pair_matrices(
    scene: &Scene,
    basis: &Basis,
    recv: usize,
    src: usize,
    n: usize,
    vis: &Visibility,
) -> PairMatrices {
    let d = dense_galerkin(scene, basis, recv, src, n, vis);
    let mut wavelet = d.matrix.clone();
    nonstandard_up(basis, CoeffKind::Dual, &mut wavelet);
    let coeffs = wavelet.as_slice().expect("standard layout");
    let sparsity = SPARSITY_EPS
        .iter()
        .map(|&eps| SparsityRow {
            eps,
            significant: significant_count(coeffs, eps),
            total: coeffs.len(),
        })
        .collect();
    PairMatrices {
        kernel: d.matrix,
        wavelet,
        sparsity,
        kernel_evaluations: d.kernel_evaluations,
    }
}

/// Row/column indices where a tableau's level blocks start: M, 2M, 4M, …
pub fn tableau_edges(size: usize, m: usize) -> Vec<usize> {
    let mut v = Vec::new();
    let mut e = m;
    while e < size {
        v.push(e);
        e *= 2;
    }
    v
}
