//! The parameter domain of a surface, as a type: [`Interval`] ([0, 1], the
//! binary tree of a segment, D = 1) and [`Square`] ([0, 1]², the quadtree of
//! a quadrilateral, D = 2).
//!
//! At level ℓ a node has parameter width `w = 2^−ℓ`. A D = 1 node with index
//! i covers `[i·w, (i+1)·w]`; a D = 2 node's index interleaves the u cell
//! index (even bits) and the v cell index (odd bits). The children of index
//! i are `2^D·i + c`, c in Morton order (bit 0: upper u half, bit 1: upper v
//! half). Everything the core does that depends on D — key arithmetic, the
//! measure of a node, tensor rules, node functions, the filter blocks — is
//! a method here, so the core is written once and compiled per domain.

use ndarray::Array2;

use super::key::{NodeKey, TreeId};
use crate::basis::{Basis, MAX_M};

/// A parameter point `(u, v)` of a surface; a D = 1 domain uses `u` only
/// (and its points carry v = 0).
pub type Param = [f64; 2];

/// The most coefficients a node has in any domain: `MAX_M^D` for D ≤ 2.
/// Per-node scratch arrays are sized with it.
pub const MAX_COEFFS: usize = MAX_M * MAX_M;

/// The tree and tensor structure of a surface's parameter domain.
///
/// Implemented by zero-sized marker types; every method is an associated
/// function, monomorphised into the generic core.
pub trait Domain: Copy + Default + std::fmt::Debug + Send + Sync + 'static {
    /// The dimension D.
    const DIM: usize;
    /// Children of a subdivided node: 2^D.
    const CHILDREN: usize = 1 << Self::DIM;

    /// The 2^D children of a surface node, in Morton order.
    #[inline]
    fn children(key: NodeKey) -> impl Iterator<Item = NodeKey> + Clone {
        let k = Self::CHILDREN as u64;
        (0..k).map(move |c| NodeKey {
            tree: key.tree,
            level: key.level + 1,
            index: key.index * k + c,
        })
    }

    /// The parent of a surface node (None for a root).
    #[inline]
    fn parent(key: NodeKey) -> Option<NodeKey> {
        (key.level > 0).then(|| NodeKey {
            tree: key.tree,
            level: key.level - 1,
            index: key.index >> Self::DIM,
        })
    }

    /// Which child of its parent the node is (its Morton slot).
    #[inline]
    fn child_slot(key: NodeKey) -> usize {
        (key.index & (Self::CHILDREN as u64 - 1)) as usize
    }

    /// Does `a`'s box contain `b`'s (same tree, `a` at or above `b`)?
    #[inline]
    fn is_ancestor_or_self(a: NodeKey, b: NodeKey) -> bool {
        a.tree == b.tree
            && a.level <= b.level
            && b.index
                .checked_shr((Self::DIM * (b.level - a.level) as usize) as u32)
                .unwrap_or(0)
                == a.index
    }

    /// The integer cell coordinates `(u, v)` of a node at its level
    /// (v = 0 for D = 1).
    fn cell(key: NodeKey) -> [u64; 2];

    /// The key at `level` of `tree` whose cell is `cell`.
    fn from_cell(tree: TreeId, level: u8, cell: [u64; 2]) -> NodeKey;

    /// The parameter width `2^−level` of a node.
    #[inline]
    fn width(level: u8) -> f64 {
        0.5f64.powi(level as i32)
    }

    /// The parameter box `(lo, w)`: the corner and the width (lo's v is 0
    /// for D = 1).
    #[inline]
    fn param_box(key: NodeKey) -> (Param, f64) {
        let w = Self::width(key.level);
        let [u, v] = Self::cell(key);
        ([u as f64 * w, v as f64 * w], w)
    }

    /// The parameter measure of a node of width w: `w^D` (length or area).
    #[inline]
    fn measure(w: f64) -> f64 {
        w.powi(Self::DIM as i32)
    }

    /// The key at `level` of surface `surface` whose box contains parameter
    /// point `p` (points outside [0, 1]^D go to the nearest cell).
    fn containing(surface: usize, level: u8, p: Param) -> NodeKey {
        let n = 1u64 << level;
        let cell = |x: f64| ((x * n as f64).floor().max(0.0) as u64).min(n - 1);
        let mut c = [0u64; 2];
        for (ci, &x) in c.iter_mut().zip(&p).take(Self::DIM) {
            *ci = cell(x);
        }
        Self::from_cell(TreeId::surface(surface), level, c)
    }

    /// The child slot of the box at `lo` (of width 2h) that contains `p`,
    /// with `lo` moved to that child's corner.
    fn descend(p: Param, lo: &mut Param, h: f64) -> usize;

    /// The tensor points of a per-axis rule `axis` (on [0, 1]) mapped into
    /// the box `(lo, w)`, u-major, into `out` (cleared first).
    fn points(lo: Param, w: f64, axis: &[f64], out: &mut Vec<Param>) {
        out.clear();
        Self::for_each_point(lo, w, axis, axis, |p, _| out.push(p));
    }

    /// The tensor weights of a per-axis rule, u-major (as [`Domain::points`]),
    /// into `out` (cleared first).
    fn weights(axis: &[f64], out: &mut Vec<f64>) {
        out.clear();
        Self::for_each_point([0.0; 2], 1.0, axis, axis, |_, w| out.push(w));
    }

    /// `f(point, weight)` for every point of the tensor rule of the
    /// per-axis rule (nodes `xs`, weights `ws`, on [0, 1]) mapped into the
    /// box `(lo, w)`, u-major: the weights are the products of the per-axis
    /// weights.
    fn for_each_point(lo: Param, w: f64, xs: &[f64], ws: &[f64], f: impl FnMut(Param, f64));

    /// Coefficients per node: `M^D`.
    #[inline]
    fn coeffs(basis: &Basis) -> usize {
        basis.m().pow(Self::DIM as u32)
    }

    /// The node functions `w^{−D/2} φ_a(local)` of `key` at parameter point
    /// `p` (clamped into the node), `out.len() == M^D`; for D = 2 the
    /// function (a_u, a_v) is at `a_u·M + a_v`.
    fn node_functions(basis: &Basis, key: NodeKey, p: Param, out: &mut [f64]);

    /// The dual filter of the domain: D for D = 1, its tensor square for
    /// D = 2 (rows: φ then details; columns: child in Morton order, then
    /// the child's φ).
    fn dual_filter(basis: &Basis) -> Array2<f64>;
}

/// The parameter interval [0, 1] of a segment (D = 1, binary trees).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Interval;

/// The parameter square [0, 1]² of a quadrilateral (D = 2, quadtrees).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Square;

/// `φ_a((x − lo)/w)` clamped into the node, for a ≤ M.
#[inline(always)]
fn local_phi(basis: &Basis, x: f64, lo: f64, w: f64, out: &mut [f64; MAX_M]) {
    let m = basis.m();
    basis.eval_phi(((x - lo) / w).clamp(0.0, 1.0), &mut out[..m]);
}

impl Interval {
    /// The parameter interval `(a, b)` a node covers.
    #[inline]
    pub fn interval(key: NodeKey) -> (f64, f64) {
        let (lo, w) = Self::param_box(key);
        (lo[0], lo[0] + w)
    }
}

impl Domain for Interval {
    const DIM: usize = 1;

    #[inline]
    fn cell(key: NodeKey) -> [u64; 2] {
        [key.index, 0]
    }

    #[inline]
    fn from_cell(tree: TreeId, level: u8, cell: [u64; 2]) -> NodeKey {
        NodeKey {
            tree,
            level,
            index: cell[0],
        }
    }

    #[inline]
    fn descend(p: Param, lo: &mut Param, h: f64) -> usize {
        if p[0] >= lo[0] + h {
            lo[0] += h;
            1
        } else {
            0
        }
    }

    #[inline]
    fn for_each_point(lo: Param, w: f64, xs: &[f64], ws: &[f64], mut f: impl FnMut(Param, f64)) {
        for (&u, &wu) in xs.iter().zip(ws) {
            f([lo[0] + w * u, 0.0], wu);
        }
    }

    #[inline]
    fn node_functions(basis: &Basis, key: NodeKey, p: Param, out: &mut [f64]) {
        let (lo, w) = Self::param_box(key);
        let m = basis.m();
        let scale = w.sqrt().recip();
        let mut fu = [0.0; MAX_M];
        local_phi(basis, p[0], lo[0], w, &mut fu);
        for (o, f) in out.iter_mut().zip(&fu[..m]) {
            *o = scale * f;
        }
    }

    fn dual_filter(basis: &Basis) -> Array2<f64> {
        basis.dual().clone()
    }
}

impl Domain for Square {
    const DIM: usize = 2;

    #[inline]
    fn cell(key: NodeKey) -> [u64; 2] {
        let (mut u, mut v) = (0u64, 0u64);
        for b in 0..key.level as u64 {
            u |= ((key.index >> (2 * b)) & 1) << b;
            v |= ((key.index >> (2 * b + 1)) & 1) << b;
        }
        [u, v]
    }

    #[inline]
    fn from_cell(tree: TreeId, level: u8, cell: [u64; 2]) -> NodeKey {
        let [u, v] = cell;
        let mut index = 0u64;
        for b in 0..level as u64 {
            index |= ((u >> b) & 1) << (2 * b);
            index |= ((v >> b) & 1) << (2 * b + 1);
        }
        NodeKey { tree, level, index }
    }

    #[inline]
    fn descend(p: Param, lo: &mut Param, h: f64) -> usize {
        let mut slot = 0;
        if p[0] >= lo[0] + h {
            slot |= 1;
            lo[0] += h;
        }
        if p[1] >= lo[1] + h {
            slot |= 2;
            lo[1] += h;
        }
        slot
    }

    #[inline]
    fn for_each_point(lo: Param, w: f64, xs: &[f64], ws: &[f64], mut f: impl FnMut(Param, f64)) {
        for (&u, &wu) in xs.iter().zip(ws) {
            for (&v, &wv) in xs.iter().zip(ws) {
                f([lo[0] + w * u, lo[1] + w * v], wu * wv);
            }
        }
    }

    #[inline]
    fn node_functions(basis: &Basis, key: NodeKey, p: Param, out: &mut [f64]) {
        let (lo, w) = Self::param_box(key);
        let m = basis.m();
        let scale = w.recip();
        let (mut fu, mut fv) = ([0.0; MAX_M], [0.0; MAX_M]);
        local_phi(basis, p[0], lo[0], w, &mut fu);
        local_phi(basis, p[1], lo[1], w, &mut fv);
        for a in 0..m {
            for c in 0..m {
                out[a * m + c] = scale * fu[a] * fv[c];
            }
        }
    }

    fn dual_filter(basis: &Basis) -> Array2<f64> {
        basis.dual_2d()
    }
}
