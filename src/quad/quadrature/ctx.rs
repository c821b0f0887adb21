//! The state of one node pair's integration: the pair, the accumulated
//! coefficients and the counts, with the node functions and the parameter
//! sub-boxes the rules work on.

use super::super::bvh::{Bvh, LastBlocker};
use super::super::geom::QuadGeom;
use crate::basis::{Basis, MAX_M};
use crate::hierarchy::{Domain, NodeKey, Square};

/// A parameter sub-box of a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SubBox {
    pub(super) lo: [f64; 2],
    pub(super) w: f64,
}

impl SubBox {
    pub(super) fn children(self) -> [SubBox; 4] {
        let h = 0.5 * self.w;
        let [a, b] = self.lo;
        [
            SubBox { lo: [a, b], w: h },
            SubBox {
                lo: [a + h, b],
                w: h,
            },
            SubBox {
                lo: [a, b + h],
                w: h,
            },
            SubBox {
                lo: [a + h, b + h],
                w: h,
            },
        ]
    }
    pub(super) fn at(self, s: f64, t: f64) -> [f64; 2] {
        [self.lo[0] + self.w * s, self.lo[1] + self.w * t]
    }
}

/// The node functions `w^{-1} φ_{a_u}(·) φ_{a_v}(·)` of a 2D node at
/// surface parameter `p` (clamped into the node).
pub fn node_functions(basis: &Basis, key: NodeKey, p: [f64; 2], out: &mut [f64]) {
    let m = basis.m();
    let mut fu = [0.0; MAX_M];
    let mut fv = [0.0; MAX_M];
    axis_functions(basis, key, 0, [p[0]], &mut fu[..m]);
    axis_functions(basis, key, 1, [p[1]], &mut fv[..m]);
    tensor_functions(&fu[..m], &fv[..m], Square::param_box(key).1, out);
}

/// φ of a node along one axis (0: u, 1: v) at the surface parameters `xs`
/// of that axis (clamped into the node): `out[k·M..(k+1)·M]` for `xs[k]`.
/// Tabulating the axes of a tensor rule once costs 2p evaluations of φ
/// instead of the 2p² of [`node_functions`] per point, with the same values.
pub(super) fn axis_functions(
    basis: &Basis,
    key: NodeKey,
    axis: usize,
    xs: impl IntoIterator<Item = f64>,
    out: &mut [f64],
) {
    let (lo, w) = Square::param_box(key);
    let m = basis.m();
    for (x, o) in xs.into_iter().zip(out.chunks_exact_mut(m)) {
        basis.eval_phi(((x - lo[axis]) / w).clamp(0.0, 1.0), o);
    }
}

/// The node functions from tabulated axes `fu`, `fv` (each M values) of a
/// node of width `w`: `out[a·M + c] = fu[a] fv[c] / w`.
#[inline]
pub(super) fn tensor_functions(fu: &[f64], fv: &[f64], w: f64, out: &mut [f64]) {
    let m = fu.len();
    for (a, &fa) in fu.iter().enumerate() {
        for (o, &fc) in out[a * m..(a + 1) * m].iter_mut().zip(fv) {
            *o = fa * fc / w;
        }
    }
}

/// One node pair under integration.
pub(super) struct Ctx<'a> {
    pub(super) basis: &'a Basis,
    pub(super) rq: &'a QuadGeom,
    pub(super) sq: &'a QuadGeom,
    pub(super) rkey: NodeKey,
    pub(super) skey: NodeKey,
    pub(super) n: usize,
    /// The smooth functions are constant on boxes ([`Basis::boxes_per_axis`]):
    /// the inner integral against a source box is a form factor.
    pub(super) box_inner: bool,
    /// Points per axis of the coarsest separated rule
    /// ([`Basis::separated_points`]).
    pub(super) p_min: usize,
    /// The receiver's Jacobian when it is constant (a parallelogram).
    pub(super) recv_jacobian: Option<f64>,
    /// Allowed absolute error in `∫∫ G dA dA` of the current sub-pair.
    pub(super) tolerance: f64,
    /// Partial visibility sampled per Gauss point pair (the separated
    /// rules); the other rules take the pair's fraction, `scale`.
    pub(super) occlusion: Option<Occlusion<'a>>,
    pub(super) scale: f64,
    /// The coefficients, `k[a·n + b]`.
    pub(super) k: Vec<f64>,
    pub(super) evals: u64,
    pub(super) rays: u64,
    /// The quad that blocked the pair's last blocked sample ray.
    pub(super) last_blocker: LastBlocker,
}

/// The quads that may block segments between a pair (none: all visible).
#[derive(Debug, Clone, Copy)]
pub struct Occlusion<'a> {
    pub bvh: &'a Bvh,
    pub blockers: &'a [usize],
}

impl Ctx<'_> {
    /// `k[a,b] += w · scale · phr[a] · h[b]`.
    pub(super) fn accumulate(&mut self, w: f64, phr: &[f64], h: &[f64]) {
        let n = self.n;
        let w = w * self.scale;
        for (a, &fa) in phr.iter().enumerate() {
            if fa == 0.0 {
                continue;
            }
            let c = w * fa;
            for (kb, hb) in self.k[a * n..(a + 1) * n].iter_mut().zip(h) {
                *kb += c * hb;
            }
        }
    }
}
