//! Bottom-up against top-down projection of one kernel matrix (§6.1 against
//! §6.2), measured on the finest-level Galerkin matrix of one segment pair.
//!
//! **The matrix.** For receiver segment r and source segment q cut into n
//! elements each, `K = ρ_r · dense_galerkin(r, q)`: the (n·M)² Galerkin
//! matrix `K_ij = ⟨φ_i, k φ_j⟩` of the parameter-space kernel
//! `k(s, t) = ρ_r G(x(s), y(t)) V L_q` (DESIGN: the source Jacobian and the
//! receiver's reflectance are in). Rows are the receiver (s), element-major.
//! A top-down [`Link`] stores exactly this for its node pair:
//! `link.k[a·M + b] = ρ_p ⟨φ_{p,a}, G V L_q φ_{q,b}⟩ = ⟨φ_{p,a}, k φ_{q,b}⟩`,
//! a the receiver's function and b the source's, so links and K share one
//! convention (checked at eps = 0, where every link is an entry of K).
//!
//! **Top-down K̂.** Each link's M×M block is pushed to the finest level with
//! the dual synthesis of inner products (`pyramid_down`, [`CoeffKind::Dual`],
//! Dᵀ per level), on both indices: `K̂ = Pₚᵀ k P_q` on the link's block. This
//! is the finest-level matrix of the top-down operator (push ∘ gather ∘ pull).
//!
//! **Bottom-up K̂.** The non-standard PyramidUp W of K; keep the N entries of
//! largest |W| and PyramidDown.
//!
//! **Why bottom-up wins at equal N (orthonormal bases).** With `--split
//! both` a pair's links are node pairs of equal level, and a complete set of
//! them tiles the (s, t) square with dyadic squares: the leaves of a
//! quadtree. The piecewise polynomials (degree < M per axis) on those leaves
//! are spanned exactly by the root's φφ and, for each internal node, its
//! φψ, ψφ and ψψ functions: M² + 3M²·(internal nodes) = M²·(leaves), since a
//! quadtree with ℓ leaves has (ℓ − 1)/3 internal nodes. Each tableau entry of
//! W on that set ([`span_mask`]) is an exact Galerkin product computed from
//! the children's φφ, so the tableau of the top-down K̂ is W on the mask and
//! 0 elsewhere, for every basis. For an orthonormal basis (Haar, M_M) the
//! transform is orthogonal: K̂ is the orthogonal projection of K onto the
//! span of N = links·M² tableau functions, and ‖K − K̂‖_F² is the sum of the
//! W² outside the mask. Keeping the N largest |W| minimises that sum over
//! all sets of N: bottom-up ≤ top-down at equal N. Flatlets (F_M, M > 1) are
//! not orthonormal, so there the inequality is only measured.
//!
//! **Layout.** [`pair`]: K, the links and their K̂; [`tableau`]: the
//! non-standard tableau, its supports and best-N truncation; [`compare`]:
//! the error study and the two panels. Everything is re-exported here.

pub mod compare;
pub mod pair;
pub mod tableau;

pub use compare::{
    error_study, panels, ErrorConfig, ErrorPoint, LinkSquare, Method, Panels, SupportSquare,
};
pub use pair::{
    default_visibility, link_mean, links_to_finest, pair_kernel, pair_links, segment_index,
    PairLinks, CORNER_PAIR,
};
pub use tableau::{
    from_tableau, keep_first, order_by_magnitude, relative_frobenius, span_mask, support_of,
    tableau, Kind, Support,
};
