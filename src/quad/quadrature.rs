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
//! node pair is first split into *initial sub-pairs*: the pair itself for
//! M_M, the M²×M² flatlet box pairs for F_M (so every source sub-box of a
//! flatlet or Haar node carries a constant weight). Each sub-pair (P, Q) is
//! then classified by `ρ = dist(P, Q) / max(diam P, diam Q)` (world-space
//! distance between the image polygons):
//!
//! * **separated** (`ρ ≥ 2` for boxes, `ρ ≥ 1` for M_M): tensor
//!   Gauss–Legendre, `p` points per axis on each of the four axes, with
//!   `p = max(p_basis, ⌈7.5 / ln 2ρ⌉)` (≤ 10): p_basis is the basis's sample
//!   rule (M for M_M, 2 per box for F_M and Haar), which far pairs (ρ ≳ 30)
//!   use unchanged. One set of `p⁴` kernel samples serves all n²
//!   coefficients (§7.3). Measured: < 3e-8 relative at every ρ (tests).
//! * M_M with `0.25 < ρ < 1`: split both boxes into 4 and recurse (twice at
//!   most; then as below).
//! * otherwise (touching, nearly touching, and boxes with ρ < 2): the graded
//!   rules below, which take the gap into account.
//!
//! **Boxes (Haar, F_M).** The source weight φ_b is the constant `1/√A_b` on
//! Q, so the inner integral is exact:
//! `∫_Q G(x, y(v)) J_src(v) dv = ∫_{image Q} G dA_y = F(dx → image Q)`,
//! Lambert's point-to-polygon form factor of the image polygon (straight
//! edges, see geom.rs) clipped to x's front half-space. With the receiver
//! weight `1/√A_a` on P this gives
//! `k[a,b] = (1/√(A_a A_b)) ∫_{box a} F(x(u) → image of box b) du`.
//! Check: the element form factor is `F_ab = (1/|a|) ∫_a F dA_x` with
//! `|a| = ∫_a J_r du`; for a parallelogram receiver (constant J_r) that is
//! `(1/A_a) ∫_a F du`, so `k[a,b] = √(A_a/A_b) · F_ab`, and for equal boxes
//! k is exactly the form factor (DESIGN.md, "Galerkin coefficients").
//! The outer integral over P uses a tensor rule that is graded per axis (panels `p ± 2^{-k}`, Gauss 6/4/3 points by panel
//! size) toward every end of P whose edge comes within diam P of the
//! clipped source polygon, and toward the parameters of every source vertex
//! that comes that close, down to ¼ of the gap (relative to diam P) or 2^{-16}.
//! The clipping plane is the receiver's own plane, so the inner integrand is
//! the same polygon for every outer point. Verified against Howell's closed
//! forms to < 1e-8 in tests/quad.rs.
//!
//! **M_M (polynomial weights).** Plain tensor rules fail at touching pairs
//! even when graded: the inner integrand for outer points at distance a from
//! a shared edge is a peak of width a *along* the edge, which no fixed
//! tensor rule resolves (each grading level then contributes an O(1/n)
//! error). So the inner integral is done per outer point x with singularity
//! subtraction:
//!
//! ```text
//!   ∫_Q G J φ_b dv = φ_b(v*) · F(dx → image Q) + ∫_Q G J (φ_b(v) − φ_b(v*)) dv,
//! ```
//!
//! v* the clamped projection of x onto Q. The first term is exact
//! (Lambert); the remainder's integrand is O(|v − v*|)·G, integrated on a
//! quadtree of Q refined toward x (a cell splits while x is closer to it
//! than half its diameter and the cell is larger than twice x's distance
//! to Q and than 1e-3 diam Q, at most 8 levels), (M+1)² Gauss points per cell. The outer rule is the
//! graded tensor rule above (down to 2^{-8}, Gauss 4/3/2). Accurate to about 1e-6
//! relative on touching unit squares (tests/quad.rs).
//!
//! Kernel evaluations count every G sample and every Lambert evaluation.

use super::geom::{
    point_polygon, polygon_diameter, polygon_polygon, segment_polygon, QuadGeom, V3,
};
use super::kernel::{clip_to_front, g_kernel, lambert};
use crate::basis::{Basis, Family};
use crate::hierarchy::{NodeKey, PairCoefficients};
use crate::quadrature::GaussLegendre;

/// A parameter sub-box of a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SubBox {
    lo: [f64; 2],
    w: f64,
}

impl SubBox {
    fn children(self) -> [SubBox; 4] {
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
    fn at(self, s: f64, t: f64) -> [f64; 2] {
        [self.lo[0] + self.w * s, self.lo[1] + self.w * t]
    }
}

/// The node functions `w^{-1} φ_{a_u}(·) φ_{a_v}(·)` of a 2D node at
/// surface parameter `p` (clamped into the node).
pub fn node_functions(basis: &Basis, key: NodeKey, p: [f64; 2], out: &mut [f64]) {
    let (lo, w) = key.param_box(2);
    let m = basis.m();
    let mut fu = [0.0; 8];
    let mut fv = [0.0; 8];
    basis.eval_phi(((p[0] - lo[0]) / w).clamp(0.0, 1.0), &mut fu[..m]);
    basis.eval_phi(((p[1] - lo[1]) / w).clamp(0.0, 1.0), &mut fv[..m]);
    for a in 0..m {
        for c in 0..m {
            out[a * m + c] = fu[a] * fv[c] / w;
        }
    }
}

struct Ctx<'a> {
    basis: &'a Basis,
    rq: &'a QuadGeom,
    sq: &'a QuadGeom,
    rkey: NodeKey,
    skey: NodeKey,
    n: usize,
    box_inner: bool,
    p_min: usize,
    k: Vec<f64>,
    evals: u64,
}

/// Accurate ρ-free φφ coefficients of a node pair, times `visibility`.
pub fn link_coefficients(
    basis: &Basis,
    quads: &[QuadGeom],
    recv: NodeKey,
    src: NodeKey,
    visibility: f64,
) -> PairCoefficients {
    let m = basis.m();
    let n = m * m;
    let box_inner = m == 1 || basis.family() == Family::Flatlet;
    let mut ctx = Ctx {
        basis,
        rq: &quads[recv.surface as usize],
        sq: &quads[src.surface as usize],
        rkey: recv,
        skey: src,
        n,
        box_inner,
        p_min: if box_inner { 2 } else { m.max(2) },
        k: vec![0.0; n * n],
        evals: 0,
    };
    let boxes = |key: NodeKey| -> Vec<SubBox> {
        let (lo, w) = key.param_box(2);
        let per = if basis.family() == Family::Flatlet {
            m
        } else {
            1
        };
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
        for &p in &rb {
            for &q in &sb {
                ctx.pair(p, q, 0);
            }
        }
    }
    let evals = ctx.evals;
    PairCoefficients {
        k: ctx.k.iter().map(|x| x * visibility).collect(),
        kernel_evaluations: evals,
    }
}

/// Points per axis for a separated pair at relative distance ρ: `digits /
/// ln 2ρ`, the Gauss convergence rate of a kernel analytic out to distance ρ.
fn points_for(rho: f64, p_min: usize, digits: f64) -> usize {
    let p = (digits / (2.0 * rho).ln()).ceil() as usize;
    p.clamp(p_min, 10.max(p_min))
}

impl Ctx<'_> {
    fn pair(&mut self, p: SubBox, q: SubBox, depth: usize) {
        let pp = self.rq.box_polygon(p.lo, p.w);
        let qp = self.sq.box_polygon(q.lo, q.w);
        let size = polygon_diameter(&pp).max(polygon_diameter(&qp));
        let dist = polygon_polygon(&pp, &qp);
        let rho = dist / size;
        let gauss_from = if self.box_inner { 2.0 } else { 1.0 };
        if rho >= gauss_from {
            // Boxes keep ~1e-8 (they are checked against closed forms); M_M
            // pairs that the oracle links away from the singularity need less:
            // 5/ln 2ρ gives ~1e-6 relative, a quarter of the samples per axis.
            let digits = if self.box_inner { 7.5 } else { 5.0 };
            let np = points_for(rho, self.p_min, digits);
            self.gauss(p, q, np);
        } else if !self.box_inner && rho > 0.1 && depth < 4 {
            for c in p.children() {
                for d in q.children() {
                    self.pair(c, d, depth + 1);
                }
            }
        } else {
            self.singular(p, q, &pp, &qp);
        }
    }

    /// Tensor Gauss with `np` points per axis on both boxes.
    fn gauss(&mut self, p: SubBox, q: SubBox, np: usize) {
        let g = GaussLegendre::new(np);
        let n = self.n;
        let (nr, ns) = (self.rq.normal, self.sq.normal);
        let mut src = Vec::with_capacity(np * np);
        let mut phi = vec![0.0; n];
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let v = q.at(a, b);
                let wgt = g.weights[i] * g.weights[j] * q.w * q.w * self.sq.jacobian(v);
                node_functions(self.basis, self.skey, v, &mut phi);
                src.push((self.sq.point(v), wgt, phi.clone()));
            }
        }
        let mut h = vec![0.0; n];
        let mut phr = vec![0.0; n];
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let u = p.at(a, b);
                let wr = g.weights[i] * g.weights[j] * p.w * p.w;
                let x = self.rq.point(u);
                h.fill(0.0);
                for (y, ws, ph) in &src {
                    let gk = g_kernel(x, nr, *y, ns) * ws;
                    if gk != 0.0 {
                        h.iter_mut().zip(ph).for_each(|(hb, f)| *hb += gk * f);
                    }
                }
                node_functions(self.basis, self.rkey, u, &mut phr);
                self.accumulate(wr, &phr, &h);
            }
        }
        self.evals += (np * np * np * np) as u64;
    }

    fn accumulate(&mut self, w: f64, phr: &[f64], h: &[f64]) {
        let n = self.n;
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

    /// Touching or nearly touching sub-pair.
    fn singular(&mut self, p: SubBox, q: SubBox, pp: &[V3; 4], qp: &[V3; 4]) {
        let mut qc = Vec::with_capacity(6);
        clip_to_front(qp, self.rq.corners[0], self.rq.normal, &mut qc);
        if qc.len() < 3 || pp.iter().all(|&x| self.sq.height(x) <= 0.0) {
            return;
        }
        let (hmin, sizes): (f64, [usize; 3]) = if self.box_inner {
            (0.5f64.powi(16), [6, 4, 3])
        } else {
            (0.5f64.powi(8), [4, 3, 2])
        };
        let (sp, tp) = singular_points(self.rq, p, pp, &qc);
        let ru = graded_rule(&sp, hmin, sizes);
        let rv = graded_rule(&tp, hmin, sizes);
        let n = self.n;
        let mut phr = vec![0.0; n];
        let mut h = vec![0.0; n];
        let mut phs = vec![0.0; n];
        if self.box_inner {
            let c = q.at(0.5, 0.5);
            node_functions(self.basis, self.skey, c, &mut phs);
        }
        let qdiam = polygon_diameter(qp);
        for &(s, ws) in &ru {
            for &(t, wt) in &rv {
                let u = p.at(s, t);
                let w = ws * wt * p.w * p.w;
                let x = self.rq.point(u);
                node_functions(self.basis, self.rkey, u, &mut phr);
                if self.sq.height(x) <= 0.0 {
                    continue;
                }
                let f = lambert(x, self.rq.normal, &qc);
                self.evals += 1;
                if self.box_inner {
                    h.iter_mut().zip(&phs).for_each(|(hb, fb)| *hb = f * fb);
                } else {
                    // Singularity subtraction around v*.
                    let vs = self.sq.inverse(x);
                    let vs = [
                        vs[0].clamp(q.lo[0], q.lo[0] + q.w),
                        vs[1].clamp(q.lo[1], q.lo[1] + q.w),
                    ];
                    node_functions(self.basis, self.skey, vs, &mut phs);
                    h.iter_mut().zip(&phs).for_each(|(hb, fb)| *hb = f * fb);
                    let dx = point_polygon(x, qp);
                    self.remainder(x, q, &phs, dx, qdiam, 0, &mut h);
                }
                self.accumulate(w, &phr, &h);
            }
        }
    }

    /// `h_b += ∫_cell G(x, y) J (φ_b − φ*_b) dv` on a quadtree toward x.
    #[allow(clippy::too_many_arguments)]
    fn remainder(
        &mut self,
        x: V3,
        cell: SubBox,
        phs: &[f64],
        dx: f64,
        qdiam: f64,
        depth: usize,
        h: &mut [f64],
    ) {
        let poly = self.sq.box_polygon(cell.lo, cell.w);
        let diam = polygon_diameter(&poly);
        let dc = point_polygon(x, &poly);
        if depth < 8 && dc < 0.5 * diam && diam > 2.0 * dx && diam > 1e-3 * qdiam {
            for c in cell.children() {
                self.remainder(x, c, phs, dx, qdiam, depth + 1, h);
            }
            return;
        }
        let np = self.basis.m() + 1;
        let g = GaussLegendre::new(np);
        let mut phi = vec![0.0; self.n];
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let v = cell.at(a, b);
                let y = self.sq.point(v);
                let gk = g_kernel(x, self.rq.normal, y, self.sq.normal);
                if gk == 0.0 {
                    continue;
                }
                let wgt = g.weights[i] * g.weights[j] * cell.w * cell.w * self.sq.jacobian(v) * gk;
                node_functions(self.basis, self.skey, v, &mut phi);
                for ((hb, f), fs) in h.iter_mut().zip(&phi).zip(phs) {
                    *hb += wgt * (f - fs);
                }
            }
        }
        self.evals += (np * np) as u64;
    }
}

/// A singular point on one axis: (local parameter, relative gap).
type Singular = (f64, f64);

/// Singular points (local parameter, relative gap) per axis of the receiver
/// sub-box P against the clipped source polygon `qc`.
fn singular_points(
    rq: &QuadGeom,
    p: SubBox,
    pp: &[V3; 4],
    qc: &[V3],
) -> (Vec<Singular>, Vec<Singular>) {
    let diam = polygon_diameter(pp);
    let mut sp = Vec::new();
    let mut tp = Vec::new();
    // Edges: s = 0 is pp[0]–pp[3], s = 1 is pp[1]–pp[2], t = 0 is pp[0]–pp[1], t = 1 is pp[3]–pp[2].
    let edges = [
        (0, 0.0, pp[0], pp[3]),
        (0, 1.0, pp[1], pp[2]),
        (1, 0.0, pp[0], pp[1]),
        (1, 1.0, pp[3], pp[2]),
    ];
    for (axis, end, a, b) in edges {
        let d = segment_polygon(a, b, qc) / diam;
        if d < 1.0 {
            if axis == 0 {
                sp.push((end, d));
            } else {
                tp.push((end, d));
            }
        }
    }
    for &y in qc {
        let d = point_polygon(y, pp) / diam;
        if d < 1.0 {
            let loc = rq.inverse(y);
            let s = (loc[0] - p.lo[0]) / p.w;
            let t = (loc[1] - p.lo[1]) / p.w;
            if s > 0.0 && s < 1.0 {
                sp.push((s, d));
            }
            if t > 0.0 && t < 1.0 {
                tp.push((t, d));
            }
        }
    }
    (sp, tp)
}

/// A composite Gauss rule on [0, 1] graded geometrically (ratio ½) toward
/// each singular point `(p, gap)` down to panel size `max(gap, hmin)`;
/// panels get `sizes[0]` points when wider than 1/64, `sizes[1]` when wider
/// than 1/4096, else `sizes[2]`.
fn graded_rule(points: &[(f64, f64)], hmin: f64, sizes: [usize; 3]) -> Vec<(f64, f64)> {
    let mut br = vec![0.0, 0.25, 0.5, 0.75, 1.0];
    for &(p, gap) in points {
        br.push(p);
        let stop = (0.25 * gap).max(hmin);
        let mut h = 0.25;
        while h >= stop {
            for c in [p - h, p + h] {
                if c > 0.0 && c < 1.0 {
                    br.push(c);
                }
            }
            h *= 0.5;
        }
    }
    br.sort_by(f64::total_cmp);
    br.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    let rules = sizes.map(GaussLegendre::new);
    let mut out = Vec::new();
    for w in br.windows(2) {
        let len = w[1] - w[0];
        let g = if len > 1.0 / 64.0 {
            &rules[0]
        } else if len > 1.0 / 4096.0 {
            &rules[1]
        } else {
            &rules[2]
        };
        out.extend(g.mapped(w[0], w[1]));
    }
    out
}
