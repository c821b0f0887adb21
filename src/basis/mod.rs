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

mod flatlet;
mod multiwavelet;

use ndarray::Array2;

use crate::quadrature::{orthonormal_legendre, GaussLegendre};

/// The two families of §7.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// M_M: smooth functions are the orthonormal Legendre polynomials of degree < M.
    Multiwavelet,
    /// F_M: smooth functions are M adjacent boxes of equal width.
    Flatlet,
}

/// An unknown basis name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown basis `{name}` (expected one of: haar, m1, m2, m3, m4, f1, f2, f3)")]
pub struct UnknownBasis {
    pub name: String,
}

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
pub const MAX_M: usize = 4;

/// The bases with a name on every interface, in the order figures list them.
pub const BASIS_NAMES: [&str; 6] = ["haar", "m2", "m3", "m4", "f2", "f3"];

impl Basis {
    /// The basis called `name`: `haar` (= `m1` = `f1`), `m2`, `m3`, `m4`, `f2`, `f3`.
    pub fn from_name(name: &str) -> Result<Basis, UnknownBasis> {
        match name.to_ascii_lowercase().as_str() {
            "haar" | "m1" | "f1" => Ok(Self::multiwavelet(1, "haar")),
            "m2" => Ok(Self::multiwavelet(2, "m2")),
            "m3" => Ok(Self::multiwavelet(3, "m3")),
            "m4" => Ok(Self::multiwavelet(4, "m4")),
            "f2" => Ok(Self::flatlet(2, "f2")),
            "f3" => Ok(Self::flatlet(3, "f3")),
            _ => Err(UnknownBasis {
                name: name.to_string(),
            }),
        }
    }

    /// Every named basis.
    pub fn all() -> Vec<Basis> {
        BASIS_NAMES
            .iter()
            .map(|n| Self::from_name(n).expect("built-in names are valid"))
            .collect()
    }

    fn multiwavelet(m: usize, name: &'static str) -> Basis {
        Self::with_synthesis(name, Family::Multiwavelet, m, multiwavelet::synthesis(m))
    }

    fn flatlet(m: usize, name: &'static str) -> Basis {
        Self::with_synthesis(name, Family::Flatlet, m, flatlet::synthesis(m))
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

    /// The tensor-product synthesis filter for D = 2 (quadtree nodes): a
    /// 4M²×4M² matrix. Rows: kind (φφ, ψφ, φψ, ψψ — the first letter for u),
    /// then a_u, then a_v. Columns: child in Morton order (bit 0 = u half,
    /// bit 1 = v half), then b_u, then b_v. Node coefficient (a_u, a_v) is at
    /// `a_u·M + a_v`.
    pub fn synthesis_2d(&self) -> Array2<f64> {
        tensor2(&self.s, self.m)
    }

    /// The tensor-product dual filter for D = 2, laid out as [`Basis::synthesis_2d`].
    pub fn dual_2d(&self) -> Array2<f64> {
        tensor2(&self.d, self.m)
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

/// `k` equal panels with an `n`-point Gauss rule in each, on [0, 1].
pub fn composite_rule(k: usize, n: usize) -> GaussLegendre {
    let g = GaussLegendre::new(n);
    let mut nodes = Vec::with_capacity(k * n);
    let mut weights = Vec::with_capacity(k * n);
    for p in 0..k {
        let a = p as f64 / k as f64;
        let b = (p + 1) as f64 / k as f64;
        for (x, w) in g.mapped(a, b) {
            nodes.push(x);
            weights.push(w);
        }
    }
    GaussLegendre { nodes, weights }
}

fn tensor2(f: &Array2<f64>, m: usize) -> Array2<f64> {
    let mm = m * m;
    let mut out = Array2::zeros((4 * mm, 4 * mm));
    for kind in 0..4 {
        let (ku, kv) = (kind & 1, kind >> 1);
        for au in 0..m {
            for av in 0..m {
                let row = kind * mm + au * m + av;
                for child in 0..4 {
                    let (cu, cv) = (child & 1, child >> 1);
                    for bu in 0..m {
                        for bv in 0..m {
                            let col = child * mm + bu * m + bv;
                            out[[row, col]] =
                                f[[ku * m + au, cu * m + bu]] * f[[kv * m + av, cv * m + bv]];
                        }
                    }
                }
            }
        }
    }
    out
}

/// Inverse of a small square matrix by Gauss–Jordan with partial pivoting.
pub(crate) fn invert(a: &Array2<f64>) -> Array2<f64> {
    let n = a.nrows();
    let mut m = a.clone();
    let mut inv = Array2::<f64>::eye(n);
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| m[[i, col]].abs().total_cmp(&m[[j, col]].abs()))
            .expect("non-empty");
        assert!(m[[piv, col]].abs() > 1e-14, "singular filter matrix");
        for k in 0..n {
            m.swap([col, k], [piv, k]);
            inv.swap([col, k], [piv, k]);
        }
        let p = m[[col, col]];
        for k in 0..n {
            m[[col, k]] /= p;
            inv[[col, k]] /= p;
        }
        for r in 0..n {
            if r != col {
                let f = m[[r, col]];
                if f != 0.0 {
                    for k in 0..n {
                        m[[r, k]] -= f * m[[col, k]];
                        inv[[r, k]] -= f * inv[[col, k]];
                    }
                }
            }
        }
    }
    inv
}

/// Signs a detail row so that its first entry of magnitude > 1e-12 is positive.
pub(crate) fn sign_first_positive(row: &mut [f64]) {
    if let Some(&first) = row.iter().find(|x| x.abs() > 1e-12) {
        if first < 0.0 {
            row.iter_mut().for_each(|x| *x = -*x);
        }
    }
}
