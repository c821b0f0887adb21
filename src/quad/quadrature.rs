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
//! * **separated** (`ρ ≥ 2` for boxes, `ρ ≥ 1` for M_M): Gauss–Legendre
//!   with `p` points per axis, `p = max(p_basis, ⌈d / ln 2ρ⌉)` (≤ 10), d = 7.5
//!   for boxes (~1e-8 relative) and 5 for M_M (~1e-6): p_basis is the
//!   basis's sample rule (M for M_M, 2 per box for F_M and Haar), which far
//!   pairs use unchanged. For M_M, and boxes with p ≤ 3, one tensor set of
//!   `p⁴` kernel samples serves all n² coefficients (§7.3); boxes with p ≥ 4
//!   take the exact inner integral below under a p×p outer rule (p² Lambert
//!   evaluations). Measured: < 3e-8 relative at every ρ (tests). Given an
//!   absolute tolerance τ on the pair's `∫∫ G dA dA` (refinement passes
//!   `eps·Φ/(10 ρ_p max|B_q|)`, 0 at eps = 0), d drops to
//!   `ln(1/r)/2.5` for `r = τ π d²/(A_P A_Q)` (the calibration above gives
//!   a relative error of about `exp(−2.8 d)`): at `parallel`, M2, L = 5,
//!   eps = 1e-6 that is 8.5 M instead of 48.6 M kernel evaluations, with
//!   the relative L1 error 1.184× instead of 1.186× the floor.
//! * M_M with `0.1 < ρ < 1`: split both boxes into 4 and recurse (four times
//!   at most; then as below).
//! * otherwise (touching, nearly touching, and boxes with ρ < 2): the rules
//!   below, which take the gap into account.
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
//!
//! *Touching boxes on a parallelogram receiver* (every rectangle): the
//! polygon-to-polygon form factor by Stokes' theorem, the double contour
//! integral `A_P F_PQ = (1/2π) Σ_ij (e_i·e_j) ∫_i ∫_j ln r` over the edges of
//! P and Q, each first clipped to the other's front half-space (there both
//! cosines are ≥ 0, so the unclipped formula holds); then
//! `∫_P F du = A_P F_PQ / J_r`. This is Schröder and Hanrahan's (1993)
//! contour form with the inner edge integral in closed form and the outer
//! one by a 1D Gauss rule graded toward the points nearest the other edge
//! (the `r ln r` singularity of shared edges and corners), see
//! [`contour_area_form_factor`]. Verified against Howell's closed forms for
//! touching perpendicular and near parallel rectangles to ~1e-14 with a
//! few hundred evaluations (tests/quad.rs asks 1e-8), and cube row sums of
//! 1 to ~1e-12.
//!
//! *Touching boxes on a general bilinear receiver* (non-constant J_r): the
//! outer integral over P uses a tensor rule that is graded per axis (panels `p ± 2^{-k}`, Gauss 6/4/3 points by panel
//! size) toward every end of P whose edge comes within diam P of the
//! clipped source polygon, and toward the parameters of every source vertex
//! that comes that close, down to ¼ of the gap (relative to diam P) or 2^{-16}.
//! The clipping plane is the receiver's own plane, so the inner integrand is
//! the same polygon for every outer point (about 1e4 Lambert evaluations per
//! touching pair, < 1e-10).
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
//! relative on touching unit squares (tests/quad.rs). That is the full
//! rule; given a tolerance, [`SingularRule::for_relative`] picks a coarser
//! grading and quadtree from the tolerance relative to the pair's exact
//! transport (the contour form), down to about 2e3 evaluations per pair.
//!
//! **Partial visibility.** For a pair that some quad may block
//! ([`Occlusion`], from `quad::visibility`), the separated Gauss rules
//! weight each kernel sample by the visibility of its own segment (one ray
//! per sample pair), so that a shadow's gradient across the pair reaches
//! the M_M coefficients; the other rules (touching and nearly touching
//! pairs, boxes with the exact inner integral) multiply by the pair's
//! jittered-ray fraction, as before. In the office the per-link fraction
//! left steps of up to 22% between neighbouring elements along a penumbra;
//! in tests/quad.rs's half-plane penumbra the M2 error at L = 4 fell from
//! 3.6e-2 to 4.3e-3.
//!
//! Kernel evaluations count every G sample, every Lambert evaluation and
//! every closed-form edge integral (not the rays).

use super::geom::{
    add, cross, dot, norm, point_polygon, point_segment, polygon_diameter, polygon_polygon,
    scale as scale3, segment_polygon, segment_segment_params, sub, QuadGeom, V3,
};
use super::kernel::{clip_to_front, g_kernel, lambert};
use crate::basis::{Basis, Family};
use crate::hierarchy::{Domain, NodeKey, PairCoefficients, Square};
use crate::quadrature::GaussLegendre;

/// The n-point Gauss–Legendre rule on [0, 1], computed once per n ≤ 16.
fn gauss_rule(n: usize) -> &'static GaussLegendre {
    static RULES: std::sync::OnceLock<Vec<GaussLegendre>> = std::sync::OnceLock::new();
    &RULES.get_or_init(|| (0..=16).map(|k| GaussLegendre::new(k.max(1))).collect())[n]
}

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
    let (lo, w) = Square::param_box(key);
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
    /// The receiver's Jacobian when it is constant (a parallelogram).
    recv_jacobian: Option<f64>,
    /// Allowed absolute error in `∫∫ G dA dA` of the current sub-pair.
    tolerance: f64,
    /// Partial visibility sampled per Gauss point pair (the separated
    /// rules); the other rules take the pair's fraction, `scale`.
    occlusion: Option<Occlusion<'a>>,
    scale: f64,
    k: Vec<f64>,
    evals: u64,
    rays: u64,
}

/// The quads that may block segments between a pair (none: all visible).
#[derive(Debug, Clone, Copy)]
pub struct Occlusion<'a> {
    pub bvh: &'a super::bvh::Bvh,
    pub blockers: &'a [usize],
}

/// The constant Jacobian of a parallelogram (`c0 + c2 = c1 + c3`), else None.
fn constant_jacobian(q: &QuadGeom) -> Option<f64> {
    let [c0, c1, c2, c3] = q.corners;
    let skew = norm(sub(add(c0, c2), add(c1, c3)));
    (skew <= 1e-12 * polygon_diameter(&q.corners)).then(|| q.area())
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
/// M_M rule's resolution follows it too ([`SingularRule`]). The box rules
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
/// gets no coefficients, as before.
pub fn link_coefficients_occluded(
    basis: &Basis,
    quads: &[QuadGeom],
    recv: NodeKey,
    src: NodeKey,
    visibility: f64,
    tolerance: f64,
    occlusion: Option<Occlusion<'_>>,
) -> PairCoefficients {
    let m = basis.m();
    let n = m * m;
    let box_inner = m == 1 || basis.family() == Family::Flatlet;
    let rq = &quads[recv.surface()];
    let mut ctx = Ctx {
        basis,
        rq,
        sq: &quads[src.surface()],
        rkey: recv,
        skey: src,
        n,
        box_inner,
        p_min: if box_inner { 2 } else { m.max(2) },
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
    };
    let boxes = |key: NodeKey| -> Vec<SubBox> {
        let (lo, w) = Square::param_box(key);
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

/// Points per axis for a separated pair at relative distance ρ: `digits /
/// ln 2ρ`, the Gauss convergence rate of a kernel analytic out to distance ρ.
fn points_for(rho: f64, p_min: usize, digits: f64) -> usize {
    let p = (digits / (2.0 * rho).ln()).ceil() as usize;
    p.clamp(p_min, 10.max(p_min))
}

/// A lower bound of the distance between two polygons: the distance of
/// their vertex centroids less the radii of the spheres about them that
/// hold each polygon (0 when the spheres overlap).
fn sphere_gap(a: &[V3; 4], b: &[V3; 4]) -> f64 {
    let centre = |q: &[V3; 4]| scale3(add(add(q[0], q[1]), add(q[2], q[3])), 0.25);
    let radius = |q: &[V3; 4], c: V3| q.iter().map(|&x| norm(sub(x, c))).fold(0.0, f64::max);
    let (ca, cb) = (centre(a), centre(b));
    (norm(sub(ca, cb)) - radius(a, ca) - radius(b, cb)).max(0.0)
}

/// Area of a planar convex quadrilateral.
fn quad_area(q: &[V3; 4]) -> f64 {
    0.5 * norm(cross(sub(q[2], q[0]), sub(q[3], q[1])))
}

/// The `digits` of [`points_for`] that meet a relative error `r`, at most
/// `full`: the measured relative error of the separated rule is about
/// `exp(−2.8 d)` (tests/quad.rs calibration); 2.5 leaves a margin.
fn digits_for(r: f64, full: f64) -> f64 {
    ((1.0 / r).ln() / 2.5).clamp(0.0, full)
}

impl Ctx<'_> {
    fn pair(&mut self, p: SubBox, q: SubBox, depth: usize) {
        let pp = self.rq.box_polygon(p.lo, p.w);
        let qp = self.sq.box_polygon(q.lo, q.w);
        let size = polygon_diameter(&pp).max(polygon_diameter(&qp));
        // A far pair's rule is the basis's own whatever its exact distance:
        // when a lower bound of the distance (bounding spheres) already
        // gives p_min points, the exact polygon distance (the costlier part
        // of a far pair) would give the same rule.
        let bound = sphere_gap(&pp, &qp);
        let separated = if self.box_inner { 2.0 } else { 1.0 };
        if bound >= separated * size {
            let full = if self.box_inner { 7.5 } else { 5.0 };
            let digits = self.digits(&pp, &qp, bound, full);
            if points_for(bound / size, self.p_min, digits) == self.p_min {
                self.gauss(p, q, self.p_min);
                return;
            }
        }
        let dist = polygon_polygon(&pp, &qp);
        let rho = dist / size;
        if self.box_inner {
            if rho >= 2.0 {
                let digits = self.digits(&pp, &qp, dist, 7.5);
                let np = points_for(rho, self.p_min, digits);
                if np <= 3 {
                    self.gauss(p, q, np);
                } else {
                    // Exact inner integral (Lambert, ~10 kernel samples' cost)
                    // under a p×p Gauss outer rule: p² evaluations, not p⁴.
                    let rule: Vec<(f64, f64)> = gauss_rule(np).mapped(0.0, 1.0).collect();
                    self.box_lambert(p, q, &pp, &qp, &rule, &rule);
                }
            } else if let Some(jr) = self.recv_jacobian {
                self.box_contour(p, q, &pp, &qp, jr);
            } else {
                self.box_graded(p, q, &pp, &qp);
            }
        } else if rho >= 1.0 {
            // M_M pairs that the oracle links away from the singularity need
            // less than boxes: 5/ln 2ρ gives ~1e-6 relative.
            let digits = self.digits(&pp, &qp, dist, 5.0);
            let np = points_for(rho, self.p_min, digits);
            self.gauss(p, q, np);
        } else if rho > 0.1 && depth < 4 {
            let tolerance = self.tolerance;
            self.tolerance /= 16.0;
            for c in p.children() {
                for d in q.children() {
                    self.pair(c, d, depth + 1);
                }
            }
            self.tolerance = tolerance;
        } else {
            self.singular(p, q, &pp, &qp);
        }
    }

    /// The separated rule's digits for this sub-pair's tolerance.
    fn digits(&self, pp: &[V3; 4], qp: &[V3; 4], dist: f64, full: f64) -> f64 {
        if self.tolerance == 0.0 {
            return full;
        }
        let bound = quad_area(pp) * quad_area(qp) / (std::f64::consts::PI * dist * dist);
        digits_for(self.tolerance / bound, full)
    }

    /// Tensor Gauss with `np` points per axis on both boxes.
    fn gauss(&mut self, p: SubBox, q: SubBox, np: usize) {
        // Stack buffers: np ≤ 10 points per axis (points_for), n ≤ 16
        // node functions (M ≤ 4).
        const MAX_POINTS: usize = 100;
        assert!(np * np <= MAX_POINTS && self.n <= 16);
        let g = gauss_rule(np);
        let n = self.n;
        let (nr, ns) = (self.rq.normal, self.sq.normal);
        let mut ys = [[0.0; 3]; MAX_POINTS];
        let mut wts = [0.0; MAX_POINTS];
        // The source node functions at every point: on the stack for the
        // common small rules (zeroing 12.8 kB per call cost more than the
        // kernel samples of a 2×2 rule).
        let mut small = [0.0; 256];
        let mut large = Vec::new();
        let phis: &mut [f64] = if np * np * n <= small.len() {
            &mut small[..np * np * n]
        } else {
            large.resize(np * np * n, 0.0);
            &mut large
        };
        let mut k = 0;
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let v = q.at(a, b);
                wts[k] = g.weights[i] * g.weights[j] * q.w * q.w * self.sq.jacobian(v);
                node_functions(self.basis, self.skey, v, &mut phis[k * n..(k + 1) * n]);
                ys[k] = self.sq.point(v);
                k += 1;
            }
        }
        let mut h = [0.0; 16];
        let mut phr = [0.0; 16];
        let (h, phr) = (&mut h[..n], &mut phr[..n]);
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let u = p.at(a, b);
                let wr = g.weights[i] * g.weights[j] * p.w * p.w;
                let x = self.rq.point(u);
                h.fill(0.0);
                for ((y, ws), ph) in ys[..k].iter().zip(&wts[..k]).zip(phis.chunks_exact(n)) {
                    let mut gk = g_kernel(x, nr, *y, ns) * ws;
                    if gk != 0.0 {
                        if let Some(o) = &self.occlusion {
                            self.rays += 1;
                            if o.bvh.segment_blocked_among(x, *y, o.blockers) {
                                gk = 0.0;
                            }
                        }
                    }
                    if gk != 0.0 {
                        h.iter_mut().zip(ph).for_each(|(hb, f)| *hb += gk * f);
                    }
                }
                node_functions(self.basis, self.rkey, u, phr);
                let scale = std::mem::replace(&mut self.scale, 1.0);
                self.accumulate(wr, phr, h);
                self.scale = scale;
            }
        }
        self.evals += (np * np * np * np) as u64;
    }

    fn accumulate(&mut self, w: f64, phr: &[f64], h: &[f64]) {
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

    /// Box sub-pair: `∫_P F(x(u) → Q) du` with Lambert's exact inner
    /// integral under the outer tensor rule `ru × rv` (on P's local [0,1]²).
    fn box_lambert(
        &mut self,
        p: SubBox,
        q: SubBox,
        pp: &[V3; 4],
        qp: &[V3; 4],
        ru: &[(f64, f64)],
        rv: &[(f64, f64)],
    ) {
        let mut qc = Vec::with_capacity(6);
        clip_to_front(qp, self.rq.corners[0], self.rq.normal, &mut qc);
        if qc.len() < 3 || pp.iter().all(|&x| self.sq.height(x) <= 0.0) {
            return;
        }
        let mut sum = 0.0;
        for &(s, ws) in ru {
            for &(t, wt) in rv {
                let x = self.rq.point(p.at(s, t));
                if self.sq.height(x) <= 0.0 {
                    continue;
                }
                sum += ws * wt * lambert(x, self.rq.normal, &qc);
                self.evals += 1;
            }
        }
        self.accumulate_boxes(p, q, sum * p.w * p.w);
    }

    /// `k[a,b] += integral · φ_a φ_b` for box sub-pairs, whose node
    /// functions are constant on P and on Q.
    fn accumulate_boxes(&mut self, p: SubBox, q: SubBox, integral: f64) {
        let n = self.n;
        let mut phr = [0.0; 16];
        let mut phs = [0.0; 16];
        node_functions(self.basis, self.rkey, p.at(0.5, 0.5), &mut phr[..n]);
        node_functions(self.basis, self.skey, q.at(0.5, 0.5), &mut phs[..n]);
        self.accumulate(integral, &phr[..n], &phs[..n]);
    }

    /// Touching or nearly touching box sub-pair on a general (bilinear)
    /// receiver: Lambert under the graded outer rule.
    fn box_graded(&mut self, p: SubBox, q: SubBox, pp: &[V3; 4], qp: &[V3; 4]) {
        let mut qc = Vec::with_capacity(6);
        clip_to_front(qp, self.rq.corners[0], self.rq.normal, &mut qc);
        if qc.len() < 3 {
            return;
        }
        let (sp, tp) = singular_points(self.rq, p, pp, &qc);
        let ru = graded_rule(&sp, 0.5f64.powi(16), [6, 4, 3]);
        let rv = graded_rule(&tp, 0.5f64.powi(16), [6, 4, 3]);
        self.box_lambert(p, q, pp, qp, &ru, &rv);
    }

    /// Touching or nearly touching box sub-pair on a parallelogram receiver
    /// (constant Jacobian `jr`): the double contour integral of the clipped
    /// polygons, `∫_P F du = A_P F_PQ / J_r`.
    fn box_contour(&mut self, p: SubBox, q: SubBox, pp: &[V3; 4], qp: &[V3; 4], jr: f64) {
        let mut qc = Vec::with_capacity(6);
        clip_to_front(qp, self.rq.corners[0], self.rq.normal, &mut qc);
        let mut pc = Vec::with_capacity(6);
        clip_to_front(pp, self.sq.corners[0], self.sq.normal, &mut pc);
        if qc.len() < 3 || pc.len() < 3 {
            return;
        }
        let (af, evals) = contour_area_form_factor(&pc, &qc);
        self.evals += evals;
        self.accumulate_boxes(p, q, af / jr);
    }

    /// Touching or nearly touching M_M sub-pair.
    fn singular(&mut self, p: SubBox, q: SubBox, pp: &[V3; 4], qp: &[V3; 4]) {
        let mut qc = Vec::with_capacity(6);
        clip_to_front(qp, self.rq.corners[0], self.rq.normal, &mut qc);
        if qc.len() < 3 || pp.iter().all(|&x| self.sq.height(x) <= 0.0) {
            return;
        }
        // The rule's resolution follows the tolerance relative to the
        // pair's transport A_P F_PQ, exact and cheap by the contour form.
        let rule = if self.tolerance > 0.0 {
            let mut pc = Vec::with_capacity(6);
            clip_to_front(pp, self.sq.corners[0], self.sq.normal, &mut pc);
            let transport = if pc.len() < 3 {
                0.0
            } else {
                let (af, evals) = contour_area_form_factor(&pc, &qc);
                self.evals += evals;
                af
            };
            SingularRule::for_relative(self.tolerance / transport)
        } else {
            SingularRule::for_relative(0.0)
        };
        let (sp, tp) = singular_points(self.rq, p, pp, &qc);
        let ru = graded_rule(&sp, rule.hmin, rule.sizes);
        let rv = graded_rule(&tp, rule.hmin, rule.sizes);
        let n = self.n;
        let mut phr = vec![0.0; n];
        let mut h = vec![0.0; n];
        let mut phs = vec![0.0; n];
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
                // Singularity subtraction around v*.
                let vs = self.sq.inverse(x);
                let vs = [
                    vs[0].clamp(q.lo[0], q.lo[0] + q.w),
                    vs[1].clamp(q.lo[1], q.lo[1] + q.w),
                ];
                node_functions(self.basis, self.skey, vs, &mut phs);
                h.iter_mut().zip(&phs).for_each(|(hb, fb)| *hb = f * fb);
                let dx = point_polygon(x, qp);
                self.remainder(&rule, x, q, &phs, [dx, qdiam], 0, &mut h);
                self.accumulate(w, &phr, &h);
            }
        }
    }

    /// `h_b += ∫_cell G(x, y) J (φ_b − φ*_b) dv` on a quadtree toward x.
    #[allow(clippy::too_many_arguments)]
    fn remainder(
        &mut self,
        rule: &SingularRule,
        x: V3,
        cell: SubBox,
        phs: &[f64],
        [dx, qdiam]: [f64; 2],
        depth: usize,
        h: &mut [f64],
    ) {
        let poly = self.sq.box_polygon(cell.lo, cell.w);
        let diam = polygon_diameter(&poly);
        let dc = point_polygon(x, &poly);
        if depth < rule.depth && dc < 0.5 * diam && diam > 2.0 * dx && diam > rule.cell_min * qdiam
        {
            for c in cell.children() {
                self.remainder(rule, x, c, phs, [dx, qdiam], depth + 1, h);
            }
            return;
        }
        let np = self.basis.m() + 1;
        let g = gauss_rule(np);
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

/// The touching M_M rule's resolution: the outer graded rule's smallest
/// panel and points per panel size ([`graded_rule`]), and the depth and
/// smallest cell (relative to diam Q) of the remainder's quadtree.
#[derive(Debug, Clone, Copy)]
struct SingularRule {
    hmin: f64,
    sizes: [usize; 3],
    depth: usize,
    cell_min: f64,
}

impl SingularRule {
    /// The rule for a relative tolerance `r` of the pair's transport
    /// (`r` = 0: full accuracy, about 1e-6 relative).
    fn for_relative(r: f64) -> SingularRule {
        let tier = |k: i32, sizes, depth, cell_min| SingularRule {
            hmin: 0.5f64.powi(k),
            sizes,
            depth,
            cell_min,
        };
        // (smallest relative tolerance, rule). The errors measured on
        // touching perpendicular rectangles (1×1 by 1×1 and 1×0.5 by 1×2,
        // M2 and M3, every coefficient against the full rule relative to
        // the pair's transport; tests/quad.rs, calibrate_touching_*) are at
        // most 2e-4, 1.5e-3, 1.2e-2, 5e-2 and 1e-1 for the coarser rules;
        // each is used from twice its error.
        let tiers = [
            (0.2, tier(2, [2, 2, 2], 1, 0.5)),
            (0.1, tier(2, [2, 2, 2], 2, 0.25)),
            (2.5e-2, tier(3, [2, 2, 2], 3, 0.1)),
            (3e-3, tier(4, [3, 2, 2], 4, 3e-2)),
            (4e-4, tier(6, [3, 3, 2], 6, 1e-2)),
        ];
        tiers
            .iter()
            .find(|(from, _)| r >= *from)
            .map_or(tier(8, [4, 3, 2], 8, 1e-3), |&(_, rule)| rule)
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
    let rules = sizes.map(gauss_rule);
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

/// `∫_0^len ln(|p − (a + t e)| / scale) dt` for a unit direction `e`, in
/// closed form: with `u` along the line and `h` the distance of p from it,
/// the antiderivative of `ln √(u² + h²)` is `½ u ln(u² + h²) − u + h atan(u/h)`.
fn log_segment(p: V3, a: V3, e: V3, len: f64, ln_scale: f64) -> f64 {
    let d = sub(p, a);
    let tau = dot(d, e);
    let h = norm(cross(d, e));
    let prim = |u: f64| -> f64 {
        let r2 = u * u + h * h;
        let lg = if u != 0.0 { 0.5 * u * r2.ln() } else { 0.0 };
        let at = if h > 0.0 { h * (u / h).atan() } else { 0.0 };
        lg - u + at
    };
    prim(len - tau) - prim(-tau) - len * ln_scale
}

/// `A_P F_PQ = ∫_P ∫_Q G dA dA` of two planar convex polygons, each wholly
/// in front of the other's plane (clip them first), by Stokes' theorem:
/// `(1/2π) Σ_i Σ_j (e_i·e_j) ∫_{edge i} ∫_{edge j} ln r dt ds`, the contours
/// running counter-clockwise about the front normals. The inner integral
/// is closed form ([`log_segment`]); the outer one is a Gauss rule graded
/// toward the points of edge i nearest to edge j (ends and closest point),
/// where the integrand has its `r ln r` singularity. Edge pairs with
/// `e_i·e_j = 0` contribute nothing. Returns the value and the number of
/// closed-form evaluations.
pub fn contour_area_form_factor(pc: &[V3], qc: &[V3]) -> (f64, u64) {
    let scale = polygon_diameter(pc).max(polygon_diameter(qc));
    let ln_scale = scale.ln();
    let tiny = 1e-14 * scale;
    let mut sum = 0.0;
    let mut evals = 0u64;
    let mut singular: Vec<(f64, f64)> = Vec::with_capacity(3);
    for i in 0..pc.len() {
        let (a, b) = (pc[i], pc[(i + 1) % pc.len()]);
        let li = norm(sub(b, a));
        if li <= tiny {
            continue;
        }
        let ei = scale3(sub(b, a), 1.0 / li);
        for j in 0..qc.len() {
            let (c, d) = (qc[j], qc[(j + 1) % qc.len()]);
            let lj = norm(sub(d, c));
            if lj <= tiny {
                continue;
            }
            let ej = scale3(sub(d, c), 1.0 / lj);
            let cos = dot(ei, ej);
            if cos.abs() < 1e-15 {
                continue;
            }
            singular.clear();
            let proj = |y: V3| (dot(sub(y, a), ei) / li).clamp(0.0, 1.0);
            for s in [proj(c), proj(d), segment_segment_params(a, b, c, d).0] {
                let x = add(a, scale3(ei, s * li));
                let gap = point_segment(x, c, d) / li;
                if gap < 1.0 {
                    singular.push((s, gap));
                }
            }
            let rule = graded_rule(&singular, 0.5f64.powi(24), [8, 6, 4]);
            let mut outer = 0.0;
            for &(s, w) in &rule {
                let x = add(a, scale3(ei, s * li));
                outer += w * log_segment(x, c, ej, lj, ln_scale);
            }
            evals += rule.len() as u64;
            sum += cos * outer * li;
        }
    }
    (sum / (2.0 * std::f64::consts::PI), evals)
}
