//! Bottom-up wavelet transforms (§4–§6.1).
//!
//! * [`pyramid`]: XformUp/XformDown, PyramidUp/PyramidDown and Pull/Push on
//!   vectors of finest-level coefficients (element-major, M per element).
//! * [`nonstandard`]: the non-standard 2D PyramidUp/PyramidDown of a
//!   finest-level matrix (§5), and thresholding.
//! * [`tableau`]: which block of a non-standard tableau holds which
//!   coefficient (φφ, α, β, γ and their levels).
//!
//! Two kinds of coefficient move through a tree differently (DESIGN.md):
//! [`CoeffKind::Primal`] coefficients (B expanded in the primal basis) are
//! analysed with D and synthesised with Sᵀ; [`CoeffKind::Dual`] coefficients
//! (inner products with primal functions: kernel entries, gathered G) are
//! analysed with S and synthesised with Dᵀ. Each pair is mutually inverse.

pub mod nonstandard;
pub mod operator;
pub mod pyramid;
pub mod tableau;

pub use nonstandard::{
    nonstandard_down, nonstandard_down_slice, nonstandard_up, nonstandard_up_slice,
    significant_count, threshold,
};
pub use operator::BottomUpOperator;
pub use pyramid::{pull, push, pyramid_down, pyramid_up, xform_down, xform_up, Pyramid};
pub use tableau::{locate, tableau_blocks, BlockKind, TableauBlock, TableauIndex};

use crate::basis::Basis;

/// How a coefficient vector transforms (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoeffKind {
    /// Coefficients of a function in the primal basis: up with D, down with Sᵀ.
    Primal,
    /// Inner products with the primal basis: up with S, down with Dᵀ.
    Dual,
}

/// The 2M×2M analysis (`up`) and synthesis (`down`) matrices of one kind,
/// row-major, `down = up⁻¹`.
#[derive(Debug, Clone)]
pub struct Filters {
    pub m: usize,
    pub up: Vec<f64>,
    pub down: Vec<f64>,
}

impl Filters {
    pub fn new(basis: &Basis, kind: CoeffKind) -> Filters {
        let (up, down) = match kind {
            CoeffKind::Primal => (basis.dual().clone(), basis.synthesis().t().to_owned()),
            CoeffKind::Dual => (basis.synthesis().clone(), basis.dual().t().to_owned()),
        };
        Filters {
            m: basis.m(),
            up: up.iter().copied().collect(),
            down: down.iter().copied().collect(),
        }
    }

    /// `out = up · [left; right]` for one parent: `out[..M]` smooth, `out[M..]` detail.
    #[inline]
    pub fn up_one(&self, children: &[f64], out: &mut [f64]) {
        mat_vec(&self.up, 2 * self.m, children, out);
    }

    /// `out = down · [smooth; detail]` for one parent: the two children's φ coefficients.
    #[inline]
    pub fn down_one(&self, parent: &[f64], out: &mut [f64]) {
        mat_vec(&self.down, 2 * self.m, parent, out);
    }
}

#[inline]
fn mat_vec(a: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    for (r, yr) in y.iter_mut().enumerate().take(n) {
        let row = &a[r * n..(r + 1) * n];
        *yr = row.iter().zip(x).map(|(p, q)| p * q).sum();
    }
}
