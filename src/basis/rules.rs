//! What quadrature asks of a basis: where the kernel is sampled, which
//! rules integrate products of its smooth functions exactly, and the shape
//! of the smooth functions (boxes or polynomials) that decides between the
//! link integrator's box rules (exact inner integral) and its polynomial
//! rules.

use super::linalg::composite_rule;
use super::{Basis, Family};
use crate::quadrature::GaussLegendre;

impl Basis {
    /// The points per axis at which the oracle samples the kernel and the
    /// link quadrature evaluates it (§7.3): M Gauss points for M_M, two per
    /// box for F_M, and two for Haar ("at least a two point quadrature rule").
    pub fn samples_per_axis(&self) -> usize {
        match (self.family, self.m) {
            (_, 1) => 2,
            (Family::Multiwavelet, m) => m,
            (Family::Flatlet, m) => 2 * m,
        }
    }

    /// The sample points on the unit node used by [`Basis::samples_per_axis`]:
    /// a Gauss rule of that many points for M_M, a 2-point rule in each box
    /// for F_M. Returned as `(nodes, weights)` of a rule on [0, 1].
    pub fn sample_rule(&self) -> GaussLegendre {
        match (self.family, self.m) {
            (Family::Multiwavelet, m) if m > 1 => GaussLegendre::new(m),
            (_, m) => composite_rule(m, 2),
        }
    }

    /// An exact rule for products of two smooth functions on the node:
    /// M Gauss points suffice for M_M (degree 2M − 2), one per box for F_M.
    /// Used for basis checks, not for the kernel.
    pub fn product_rule(&self, extra: usize) -> GaussLegendre {
        match self.family {
            Family::Multiwavelet => GaussLegendre::new(self.m + extra),
            Family::Flatlet => composite_rule(2 * self.m, 1 + extra),
        }
    }

    /// `Some(k)` when every smooth function is constant on each of `k`
    /// equal boxes per node axis (Haar: 1, F_M: M), so that an integral of
    /// the kernel against one is a form factor of a box; None when the
    /// smooth functions are polynomials over the whole node (M_M, M ≥ 2).
    pub fn boxes_per_axis(&self) -> Option<usize> {
        match (self.family, self.m) {
            (_, 1) => Some(1),
            (Family::Flatlet, m) => Some(m),
            (Family::Multiwavelet, _) => None,
        }
    }

    /// The largest polynomial degree of a smooth function on one box
    /// (the whole node for M_M): M − 1 for M_M, 0 for box bases.
    pub fn polynomial_degree(&self) -> usize {
        match self.boxes_per_axis() {
            Some(_) => 0,
            None => self.m - 1,
        }
    }

    /// Gauss points per axis on one box (the whole node for M_M) of the
    /// link integrator's separated rule at its coarsest: the sample rule's
    /// density, [`Basis::samples_per_axis`] over the boxes per axis.
    pub fn separated_points(&self) -> usize {
        self.samples_per_axis() / self.boxes_per_axis().unwrap_or(1)
    }

    /// Sub-cells per node axis of the composite rule (6 Gauss points per
    /// sub-cell axis) that projects a smooth function onto the node's
    /// smooth functions: two per box for F_M, so that no sub-cell straddles
    /// a box edge, and eight for Haar and M_M.
    pub fn projection_subcells(&self) -> usize {
        match self.family {
            Family::Flatlet => 2 * self.m,
            Family::Multiwavelet => 8,
        }
    }

    /// The number of vanishing moments of detail function ψ_j (j < M):
    /// exactly M + j for M_M (Alpert), at least M for F_M.
    pub fn vanishing_moments(&self, j: usize) -> usize {
        match self.family {
            Family::Multiwavelet => self.m + j,
            Family::Flatlet => self.m,
        }
    }
}
