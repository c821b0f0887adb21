//! Tree-wavelet bases: multiwavelets M_M (Alpert) and flatlets F_M (§7.1).
//!
//! A basis is fixed by its 2M×2M *synthesis matrix* S (the two-scale relation
//! of §4): row r expresses the parent's r-th function — smooth φ_1..φ_M, then
//! detail ψ_1..ψ_M — in the children's smooth functions, ordered
//! `[left φ_1..φ_M, right φ_1..φ_M]`:
//!
//! ```text
//!   f_r^parent(s) = Σ_c S[r, c] · φ_c^child(s).
//! ```
//!
//! The dual is D = S^{-T}. Coefficients of a function in the primal basis (B)
//! are analysed with D and synthesised with Sᵀ; inner products with the primal
//! functions (kernel entries, gathered G) move up with S and down with Dᵀ.
//! For the orthonormal M_M, D = S.
//!
//! Every function lives on the unit node [0, 1] and is orthonormal with respect
//! to the parameter measure, so a child φ on [0, ½] is `√2 · φ(2s)`.

mod describe;
mod flatlet;
mod linalg;
mod multiwavelet;
mod rules;
mod table;

use ndarray::Array2;

use crate::quadrature::orthonormal_legendre;

pub use linalg::composite_rule;
pub(crate) use linalg::invert;
pub use table::{names_help, Family, UnknownBasis, BASIS_NAMES};

/// A tree-wavelet basis with M smooth and M detail functions per node.
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    name: &'static str,
    family: Family,
    m: usize,
    s: Array2<f64>,
    d: Array2<f64>,
}

/// The largest M of any basis: callers size their per-node scratch arrays
/// with it (`[0.0; MAX_M]` on a segment, `[0.0; MAX_M * MAX_M]` on a quad),
/// so that a new basis changes this constant and nothing outside basis/.
pub const MAX_M: usize = table::TABLE_MAX_M;

impl Basis {
    /// The basis called `name` (any case): one of [`BASIS_NAMES`] or an
    /// alias ([`names_help`] lists them).
    pub fn from_name(name: &str) -> Result<Basis, UnknownBasis> {
        let e = table::lookup(name).ok_or_else(|| UnknownBasis {
            name: name.to_string(),
        })?;
        let s = match e.family {
            Family::Multiwavelet => multiwavelet::synthesis(e.m),
            Family::Flatlet => flatlet::synthesis(e.m),
        };
        Ok(Self::with_synthesis(e.name, e.family, e.m, s))
    }

    /// Every named basis, in the order of [`BASIS_NAMES`].
    pub fn all() -> Vec<Basis> {
        BASIS_NAMES
            .iter()
            .map(|n| Self::from_name(n).expect("built-in names are valid"))
            .collect()
    }

    fn with_synthesis(name: &'static str, family: Family, m: usize, s: Array2<f64>) -> Basis {
        let d = invert(&s).t().to_owned();
        Basis {
            name,
            family,
            m,
            s,
            d,
        }
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The family of §7.1. What quadrature and figures need of it are the
    /// queries of rules.rs and describe.rs; the family itself stays a
    /// description for basis/ and the shared core's queries.
    pub fn family(&self) -> Family {
        self.family
    }

    /// M: the number of smooth (and of detail) functions per node, and of
    /// vanishing moments of every detail function.
    pub fn m(&self) -> usize {
        self.m
    }

    /// True for M_M (and Haar): then D = S.
    pub fn is_orthonormal(&self) -> bool {
        self.family == Family::Multiwavelet || self.m == 1
    }

    /// The 2M×2M synthesis matrix S (rows φ_1..φ_M, ψ_1..ψ_M; columns
    /// left-child φ then right-child φ).
    pub fn synthesis(&self) -> &Array2<f64> {
        &self.s
    }

    /// The dual matrix D = S^{-T}.
    pub fn dual(&self) -> &Array2<f64> {
        &self.d
    }

    /// The smooth functions φ_a(s) on the unit node, `out.len() == M`.
    /// Values outside [0, 1] are zero; the right end belongs to the last box.
    pub fn eval_phi(&self, s: f64, out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.m);
        if !(0.0..=1.0).contains(&s) {
            out.fill(0.0);
            return;
        }
        match self.family {
            Family::Multiwavelet => orthonormal_legendre(s, out),
            Family::Flatlet => {
                out.fill(0.0);
                let k = ((s * self.m as f64) as usize).min(self.m - 1);
                out[k] = (self.m as f64).sqrt();
            }
        }
    }

    /// The detail functions ψ_j(s) on the unit node, from the two-scale
    /// relation: `ψ_j(s) = Σ_c S[M+j, c] · √2 · φ_{c mod M}(2s − child)`.
    pub fn eval_psi(&self, s: f64, out: &mut [f64]) {
        self.eval_through_children(s, self.m, out);
    }

    /// φ evaluated through the two-scale relation (the top rows of S); equal
    /// to [`Basis::eval_phi`] up to rounding. Used to test S pointwise.
    pub fn eval_phi_via_children(&self, s: f64, out: &mut [f64]) {
        self.eval_through_children(s, 0, out);
    }

    fn eval_through_children(&self, s: f64, row0: usize, out: &mut [f64]) {
        let m = self.m;
        let mut child = vec![0.0; m];
        if !(0.0..=1.0).contains(&s) {
            out.fill(0.0);
            return;
        }
        let (side, local) = if s < 0.5 {
            (0, 2.0 * s)
        } else {
            (1, 2.0 * s - 1.0)
        };
        self.eval_phi(local, &mut child);
        for (j, o) in out.iter_mut().enumerate() {
            *o = (0..m)
                .map(|c| self.s[[row0 + j, side * m + c]] * std::f64::consts::SQRT_2 * child[c])
                .sum();
        }
    }

    /// The tensor-product synthesis filter for D = 2 (quadtree nodes): a
    /// 4M²×4M² matrix. Rows: kind (φφ, ψφ, φψ, ψψ — the first letter for u),
    /// then a_u, then a_v. Columns: child in Morton order (bit 0 = u half,
    /// bit 1 = v half), then b_u, then b_v. Node coefficient (a_u, a_v) is at
    /// `a_u·M + a_v`.
    pub fn synthesis_2d(&self) -> Array2<f64> {
        linalg::tensor2(&self.s, self.m)
    }

    /// The tensor-product dual filter for D = 2, laid out as [`Basis::synthesis_2d`].
    pub fn dual_2d(&self) -> Array2<f64> {
        linalg::tensor2(&self.d, self.m)
    }
}

// Queries of the shared core (hierarchy/, flatland/)
//
// What the tree-wavelet core asks of a basis, so that it never names a
// family: a new basis answers these and the core runs unchanged.
impl Basis {
    /// Whether ProjectKernel must subdivide a touching receiver–source pair
    /// (the kernel is singular where they meet) down to the finest level L.
    ///
    /// True when the smooth functions are polynomials of degree ≥ 1 (M_M,
    /// M > 1): no closed form gives their coefficients at the singularity,
    /// so the oracle subdivides until the pair's error is negligible (§7.3).
    /// Box functions (Haar, F_M) have closed-form box-to-box coefficients
    /// there, and their touching pairs are left to the oracle.
    pub fn splits_singular_pairs(&self) -> bool {
        self.family == Family::Multiwavelet && self.m > 1
    }

    /// Whether the radiosity at a leaf above the finest level L is
    /// reconstructed from the leaf's gathered inner products pushed down to
    /// level L with the dual synthesis Dᵀ (F_M, M > 1: "the final answer is
    /// still represented as a piecewise constant function, albeit at the
    /// finest resolution φ_L", §7.1), rather than from the leaf's own
    /// coefficients. For M_M (and Haar) the push would leave the function
    /// unchanged, so the leaf's coefficients are the answer.
    pub fn reconstructs_at_finest_level(&self) -> bool {
        self.family == Family::Flatlet && self.m > 1
    }

    /// Whether the smooth functions are M boxes of equal width, constant on
    /// each (Haar and F_M): a pair's coefficients are then box-to-box form
    /// factors, which closed forms give exactly.
    pub fn has_box_functions(&self) -> bool {
        self.family == Family::Flatlet || self.m == 1
    }

    /// The coefficients `∫ e · w^{−D/2} φ_a` of the constant `e` on a node of
    /// parameter width `w` in `dim` = D dimensions, into `out` (M^D entries):
    /// `e·w^{D/2}` on the constant function φ_0 ⊗ … ⊗ φ_0 and 0 elsewhere
    /// for M_M (φ_0 ≡ 1, the others orthogonal to it); `e·(w/M)^{D/2}` on
    /// every box for F_M (each box function is `M^{D/2}` on a box of measure
    /// `(w/M)^D`, times the node's `w^{−D/2}`).
    pub fn project_constant(&self, dim: usize, w: f64, e: f64, out: &mut [f64]) {
        out.fill(0.0);
        match self.family {
            Family::Multiwavelet => out[0] = e * w.powf(dim as f64 / 2.0),
            Family::Flatlet => {
                let c = e * (w / self.m as f64).powf(dim as f64 / 2.0);
                out.fill(c);
            }
        }
    }
}
