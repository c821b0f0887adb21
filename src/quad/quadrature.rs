//! Galerkin link coefficients of a quad node pair, including the singular
//! and near-singular (touching) pairs.
//!
//! We compute, for receiver node functions `φ_a(u) = w_r^{-1} φ_{a_u} φ_{a_v}`
//! and source node functions `φ_b(v)`,
//!
//! ```text
//!   k[a,b] = V · ∫_{recv box} ∫_{src box} G(x(u), y(v)) φ_a(u) φ_b(v) J_src(v) dv du
//! ```
//!
//! (ρ-free, receiver in parameter measure, only the source Jacobian). The
//! node pair is first split into *initial sub-pairs*: the pair itself for a
//! polynomial basis (M_M), the box pairs of a box basis (Haar, F_M: the
//! `k × k` boxes of [`Basis::boxes_per_axis`]), so that every source
//! sub-box of a box basis carries a constant weight. Each sub-pair (P, Q)
//! is then classified (`classify.rs`) by `ρ = dist(P, Q) / max(diam P,
//! diam Q)`, the world-space distance between the image polygons:
//!
//! * **separated** (`ρ ≥ 2` for boxes, `ρ ≥ 1` for M_M): tensor
//!   Gauss–Legendre whose points per axis grow as the pair nears
//!   (`separated.rs`); boxes needing four points or more take the exact
//!   inner integral instead (`boxes.rs`);
//! * M_M with `0.1 < ρ < 1`: split both boxes into 4 and recurse (four
//!   times at most; then as below);
//! * otherwise (touching, nearly touching, and boxes with ρ < 2): rules
//!   that take the gap into account, the box rules (`boxes.rs`: Lambert's
//!   form factor as the inner integral, the contour form of `contour.rs`
//!   on parallelograms) and the singular M_M rule (`singular.rs`:
//!   singularity subtraction).
//!
//! **Partial visibility.** For a pair that some quad may block
//! ([`Occlusion`], from `quad::visibility`), the separated Gauss rules
//! weight each kernel sample by the visibility of its own segment (one ray
//! per sample pair), so that a shadow's gradient across the pair reaches
//! the M_M coefficients; a single fraction per pair would leave steps
//! between neighbouring elements along a penumbra. The other rules
//! (touching and nearly touching pairs, boxes with the exact inner
//! integral) multiply by the pair's jittered-ray fraction.
//!
//! Kernel evaluations count every G sample, every Lambert evaluation and
//! every closed-form edge integral (not the rays).
//!
//! Files: `ctx.rs` holds a pair's integration state, the node functions
//! and the parameter sub-boxes; `rules.rs` the Gauss tables and the graded
//! rules shared by the touching rules.

mod boxes;
mod classify;
mod contour;
mod ctx;
mod remainder;
mod rules;
mod sampled;
mod separated;
mod singular;

pub use contour::contour_area_form_factor;
pub use ctx::{node_functions, Occlusion};
pub use sampled::link_coefficients_from_samples;

use super::bvh::LastBlocker;
use super::geom::{add, norm, polygon_diameter, sub, QuadGeom};
use crate::basis::Basis;
use crate::hierarchy::{Domain, NodeKey, PairCoefficients, Square};
use ctx::{Ctx, SubBox};

/// The constant Jacobian of a parallelogram (`c0 + c2 = c1 + c3`), else None.
fn constant_jacobian(q: &QuadGeom) -> Option<f64> {
    let [c0, c1, c2, c3] = q.corners;
    let skew = norm(sub(add(c0, c2), add(c1, c3)));
    (skew <= 1e-12 * polygon_diameter(&q.corners)).then(|| q.area())
}

/// The integration state of the node pair (recv, src).
fn new_ctx<'a>(
    basis: &'a Basis,
    quads: &'a [QuadGeom],
    recv: NodeKey,
    src: NodeKey,
    visibility: f64,
    tolerance: f64,
    occlusion: Option<Occlusion<'a>>,
) -> Ctx<'a> {
    let m = basis.m();
    let n = m * m;
    let box_inner = basis.boxes_per_axis().is_some();
    let rq = &quads[recv.surface()];
    Ctx {
        basis,
        rq,
        sq: &quads[src.surface()],
        rkey: recv,
        skey: src,
        n,
        box_inner,
        p_min: basis.separated_points(),
        recv_jacobian: if box_inner {
            constant_jacobian(rq)
        } else {
            None
        },
        tolerance: tolerance.max(0.0),
        occlusion,
        scale: if occlusion.is_some() { visibility } else { 1.0 },
        k: vec![0.0; n * n],
        evals: 0,
        rays: 0,
        last_blocker: LastBlocker::default(),
    }
}

/// Accurate ρ-free φφ coefficients of a node pair, times `visibility`.
pub fn link_coefficients(
    basis: &Basis,
    quads: &[QuadGeom],
    recv: NodeKey,
    src: NodeKey,
    visibility: f64,
) -> PairCoefficients {
    link_coefficients_within(basis, quads, recv, src, visibility, 0.0)
}

/// [`link_coefficients`] allowed an absolute error of about `tolerance` in
/// the pair's transport `∫∫ G dA dA` (0: full accuracy). The separated
/// rule's points per axis follow the relative tolerance `tolerance / (A_P
/// A_Q / π d²)` (an upper bound of the pair's transport), never more than
/// at full accuracy nor fewer than the basis's sample rule; the touching
/// M_M rule's resolution follows it too (`singular.rs`). The box rules
/// for touching and nearly touching pairs keep their accuracy.
pub fn link_coefficients_within(
    basis: &Basis,
    quads: &[QuadGeom],
    recv: NodeKey,
    src: NodeKey,
    visibility: f64,
    tolerance: f64,
) -> PairCoefficients {
    link_coefficients_occluded(basis, quads, recv, src, visibility, tolerance, None)
}

/// [`link_coefficients_within`] of a partly visible pair: the separated
/// Gauss rules weight each kernel sample by the visibility of its segment
/// (one ray per sample pair), so that a shadow's gradient across the pair
/// reaches the coefficients; the other rules take the fraction `visibility`.
/// The tolerance does not cover visibility: a binary integrand is not what
/// the separated rule's error model assumes. A pair whose estimate is 0
/// gets no coefficients.
pub fn link_coefficients_occluded(
    basis: &Basis,
    quads: &[QuadGeom],
    recv: NodeKey,
    src: NodeKey,
    visibility: f64,
    tolerance: f64,
    occlusion: Option<Occlusion<'_>>,
) -> PairCoefficients {
    let boxes_per_axis = basis.boxes_per_axis();
    let mut ctx = new_ctx(basis, quads, recv, src, visibility, tolerance, occlusion);
    let boxes = |key: NodeKey| -> Vec<SubBox> {
        let (lo, w) = Square::param_box(key);
        let per = boxes_per_axis.unwrap_or(1);
        let h = w / per as f64;
        let mut out = Vec::with_capacity(per * per);
        for i in 0..per {
            for j in 0..per {
                out.push(SubBox {
                    lo: [lo[0] + i as f64 * h, lo[1] + j as f64 * h],
                    w: h,
                });
            }
        }
        out
    };
    if visibility > 0.0 {
        let (rb, sb) = (boxes(recv), boxes(src));
        ctx.tolerance /= (rb.len() * sb.len()) as f64 * visibility;
        for &p in &rb {
            for &q in &sb {
                ctx.pair(p, q, 0);
            }
        }
    }
    let evals = ctx.evals;
    let mut k = ctx.k;
    if ctx.occlusion.is_none() {
        k.iter_mut().for_each(|x| *x *= visibility);
    }
    PairCoefficients {
        k,
        kernel_evaluations: evals,
        rays: ctx.rays,
    }
}
