//! Where each coefficient sits in a non-standard tableau (§5): the blocks of
//! the [`super::nonstandard_up`] result, named as in the paper.
//!
//! Rows index the receiver s, columns the source t. For a matrix of size
//! N = M·2^L the tableau holds, with w = M·2^j for levels j = 0 … L−1:
//!
//! ```text
//!   φφ    rows [0, M)    cols [0, M)    ⟨k, φ_0(s) φ_0(t)⟩  (the root)
//!   β_j   rows [0, w)    cols [w, 2w)   ⟨k, φ_j(s) ψ_j(t)⟩  (φψ)
//!   γ_j   rows [w, 2w)   cols [0, w)    ⟨k, ψ_j(s) φ_j(t)⟩  (ψφ)
//!   α_j   rows [w, 2w)   cols [w, 2w)   ⟨k, ψ_j(s) ψ_j(t)⟩  (ψψ)
//! ```
//!
//! so level j fills the L-shaped rim of the square [0, 2w)² around the
//! square [0, w)² of the coarser levels. Within a block, index i·M + a is
//! shape a on node i of level j (node-major, as in [`super::pyramid`]); a
//! level-j function has support 2^−j of the segment's parameter range.

use std::ops::Range;

/// The four kinds of block of a non-standard tableau.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BlockKind {
    /// The root's scaling functions on both sides.
    PhiPhi,
    /// α: wavelets on both sides, ⟨k, ψ(s) ψ(t)⟩.
    Alpha,
    /// β: scaling function on the receiver, wavelet on the source, ⟨k, φ(s) ψ(t)⟩.
    Beta,
    /// γ: wavelet on the receiver, scaling function on the source, ⟨k, ψ(s) φ(t)⟩.
    Gamma,
}

impl BlockKind {
    /// The paper's letter (φφ for the root block).
    pub fn symbol(self) -> &'static str {
        match self {
            BlockKind::PhiPhi => "φφ",
            BlockKind::Alpha => "α",
            BlockKind::Beta => "β",
            BlockKind::Gamma => "γ",
        }
    }

    /// The functions on the receiver (s) and source (t) sides.
    pub fn shapes(self) -> &'static str {
        match self {
            BlockKind::PhiPhi => "φφ",
            BlockKind::Alpha => "ψψ",
            BlockKind::Beta => "φψ",
            BlockKind::Gamma => "ψφ",
        }
    }

    /// An ASCII name for CSV files and identifiers.
    pub fn name(self) -> &'static str {
        match self {
            BlockKind::PhiPhi => "phiphi",
            BlockKind::Alpha => "alpha",
            BlockKind::Beta => "beta",
            BlockKind::Gamma => "gamma",
        }
    }
}

/// One block of a tableau: its kind, level and index ranges.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableauBlock {
    pub kind: BlockKind,
    /// The level j of the functions (0 for the root φφ block).
    pub level: u32,
    /// Row indices (receiver side).
    pub rows: Range<usize>,
    /// Column indices (source side).
    pub cols: Range<usize>,
}

impl TableauBlock {
    /// `α₃`, `β₀`, `φφ`: the letter with the level as a subscript.
    pub fn label(&self) -> String {
        match self.kind {
            BlockKind::PhiPhi => "φφ".into(),
            k => format!("{}{}", k.symbol(), subscript(self.level)),
        }
    }

    pub fn contains(&self, row: usize, col: usize) -> bool {
        self.rows.contains(&row) && self.cols.contains(&col)
    }
}

/// The blocks of a `size × size` tableau of an M-shape basis: φφ first, then
/// β_j, γ_j, α_j for j = 0 … L−1. `None` unless size = M·2^L with M ≥ 1.
pub fn tableau_blocks(size: usize, m: usize) -> Option<Vec<TableauBlock>> {
    let levels = levels(size, m)?;
    let mut v = vec![TableauBlock {
        kind: BlockKind::PhiPhi,
        level: 0,
        rows: 0..m,
        cols: 0..m,
    }];
    for j in 0..levels {
        let w = m << j;
        for (kind, rows, cols) in [
            (BlockKind::Beta, 0..w, w..2 * w),
            (BlockKind::Gamma, w..2 * w, 0..w),
            (BlockKind::Alpha, w..2 * w, w..2 * w),
        ] {
            v.push(TableauBlock {
                kind,
                level: j,
                rows,
                cols,
            });
        }
    }
    Some(v)
}

/// What one tableau entry is a coefficient of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableauIndex {
    pub kind: BlockKind,
    pub level: u32,
    /// Node and shape of the receiver-side function (row).
    pub row_node: usize,
    pub row_shape: usize,
    /// Node and shape of the source-side function (column).
    pub col_node: usize,
    pub col_shape: usize,
}

/// Names entry (row, col) of a `size × size` tableau of an M-shape basis;
/// `None` when the size is not M·2^L or the entry lies outside.
pub fn locate(size: usize, m: usize, row: usize, col: usize) -> Option<TableauIndex> {
    levels(size, m)?;
    if row >= size || col >= size {
        return None;
    }
    // The band of an index: None for the root's φ, Some(j) for level j's ψ.
    let band = |i: usize| (i >= m).then(|| (i / m).ilog2());
    let (rb, cb) = (band(row), band(col));
    let (kind, level) = match (rb, cb) {
        (None, None) => (BlockKind::PhiPhi, 0),
        (None, Some(k)) => (BlockKind::Beta, k),
        (Some(j), None) => (BlockKind::Gamma, j),
        (Some(j), Some(k)) => match j.cmp(&k) {
            std::cmp::Ordering::Equal => (BlockKind::Alpha, j),
            std::cmp::Ordering::Greater => (BlockKind::Gamma, j),
            std::cmp::Ordering::Less => (BlockKind::Beta, k),
        },
    };
    let w = m << level;
    // In the ψ position the offset is taken from the band start w.
    let (r, c) = match kind {
        BlockKind::PhiPhi => (row, col),
        BlockKind::Alpha => (row - w, col - w),
        BlockKind::Beta => (row, col - w),
        BlockKind::Gamma => (row - w, col),
    };
    Some(TableauIndex {
        kind,
        level,
        row_node: r / m,
        row_shape: r % m,
        col_node: c / m,
        col_shape: c % m,
    })
}

fn levels(size: usize, m: usize) -> Option<u32> {
    (m > 0 && size.is_multiple_of(m) && (size / m).is_power_of_two())
        .then(|| (size / m).trailing_zeros())
}

fn subscript(n: u32) -> String {
    const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    n.to_string()
        .chars()
        .map(|c| SUB[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}
