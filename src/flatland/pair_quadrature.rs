//! Quadrature of `∫∫ G(x(s), y(t)) φ̃_a(σ(s)) φ̃_b(τ(t)) ds dt` over a
//! parameter rectangle on which G > 0 (already clipped to the kernel's
//! support), for polynomial smooth functions (M_M, §7.1). φ̃ are the
//! unit-node orthonormal Legendre polynomials, σ, τ the node-local
//! coordinates; the caller applies the node scalings.
//!
//! After clipping, G = (n_x·d)(−n_y·d) / (2|d|³) (d = y − x) is analytic on
//! the closed rectangle except where the two sub-segments touch, and then
//! only at a corner of the rectangle: a shared endpoint, or the meeting point
//! of a T-junction or crossing, where both clipped pieces end.
//!
//! **Separated rectangles** (gap δ > 0 between the sub-segments, sizes
//! h_s, h_t): with q = h/δ, G restricted to a line is analytic inside the
//! Bernstein ellipse of parameter ρ = z + √(z² − 1), z = 1 + 2/q, so an
//! n-point Gauss rule errs by O(ρ^{−2n}). We take per axis the smallest n
//! with ρ^{−2n} ≤ 10^{−DIGITS}, plus ⌊M/2⌋ points for the polynomial
//! factor, at least M. If q > Q_SPLIT the rectangle is halved along that axis
//! and each half is treated again: this grades geometrically towards near
//! contacts (DESIGN, "Touching pairs").
//!
//! **Touching rectangles** (δ ≈ 0 at a corner (s_c, t_c)): with s = s_c + σS,
//! t = t_c + τT, x(s_c) = y(t_c) = P, G is exactly homogeneous of degree −1
//! in (σ, τ) because both segments are straight. Split the unit square along
//! its diagonal and map each triangle by the Duffy (collapsing) map, e.g.
//! σ = ξ, τ = ξη with Jacobian ξ: then `ξ · G(ξ, ξη) = G(1, η)` and the
//! integrand becomes g(η) × a polynomial of degree ≤ 2(M−1) in ξ. ξ is
//! integrated exactly by M + 1 Gauss points; η (smooth, but nearly singular
//! for sharp corners) by adaptive bisection of a 16-point Gauss rule. If the
//! contact point is not a corner of the rectangle (possible only for
//! rectangles the caller has not cut at the contact) the rectangle is split
//! there first, so that it is a corner of every piece.

// Index loops over the small fixed-size coefficient arrays read best as such.
#![allow(clippy::needless_range_loop)]

use std::sync::OnceLock;

use crate::quadrature::{orthonormal_legendre, GaussLegendre};

use super::geom::{add, closest_points, dot, lerp, scale, sub, P2};

/// Largest M handled by the polynomial integrator.
pub(crate) const MAX_M: usize = 8;
/// Largest Gauss order kept in the table.
const MAX_ORDER: usize = 64;
/// 10^DIGITS: the separated rule's target, DIGITS = 13.
const DIGITS_TARGET: f64 = 1e13;
/// Halve an axis whose size exceeds this multiple of the gap.
const Q_SPLIT: f64 = 1.0;
/// Points of the η rule in the Duffy triangles.
const ETA_ORDER: usize = 16;

/// The Gauss–Legendre rule of order `n` (1 ≤ n ≤ 64), computed once.
pub(crate) fn gauss(n: usize) -> &'static GaussLegendre {
    static RULES: OnceLock<Vec<GaussLegendre>> = OnceLock::new();
    let rules = RULES.get_or_init(|| (1..=MAX_ORDER).map(GaussLegendre::new).collect());
    &rules[n.clamp(1, MAX_ORDER) - 1]
}

/// Reusable buffers (one per thread of work), so that no pair allocates.
pub(crate) struct Scratch {
    tt: Vec<f64>,
    tw: Vec<f64>,
    tphi: Vec<f64>,
}

impl Scratch {
    pub(crate) fn new() -> Scratch {
        Scratch {
            tt: vec![0.0; MAX_ORDER],
            tw: vec![0.0; MAX_ORDER],
            tphi: vec![0.0; MAX_ORDER * MAX_M],
        }
    }
}

/// One pair's geometry and node coordinates.
pub(crate) struct PolyPair {
    pub m: usize,
    /// Receiver segment: start, `to − from`, unit normal, length.
    pub x0: P2,
    pub dx: P2,
    pub nx: P2,
    pub lx: f64,
    /// Source segment.
    pub y0: P2,
    pub dy: P2,
    pub ny: P2,
    pub ly: f64,
    /// Receiver and source nodes: origin and width in parameter.
    pub s_node: (f64, f64),
    pub t_node: (f64, f64),
}

/// The integrator state: accumulated `Σ w G φ̃_a φ̃_b` and the kernel count.
pub(crate) struct PolyIntegrator<'a> {
    pub p: &'a PolyPair,
    pub acc: [f64; MAX_M * MAX_M],
    pub evals: usize,
    scratch: &'a mut Scratch,
}

#[inline]
fn kernel_of_d(d: P2, nx: P2, ny: P2) -> f64 {
    let cx = dot(nx, d);
    let cy = -dot(ny, d);
    if cx <= 0.0 || cy <= 0.0 {
        return 0.0;
    }
    let r2 = dot(d, d);
    cx * cy / (2.0 * r2 * r2.sqrt())
}

/// Gauss order for size/gap ratio `q` and `m` smooth functions: the
/// smallest n with ρ^{2n} ≥ 10^DIGITS, plus ⌊M/2⌋, at least M.
fn order_for(q: f64, m: usize) -> usize {
    let z = 1.0 + 2.0 / q.max(1e-300);
    let rho = z + (z * z - 1.0).sqrt();
    let rho2 = rho * rho;
    let mut n = 0;
    let mut p = 1.0;
    while p < DIGITS_TARGET && n < MAX_ORDER {
        p *= rho2;
        n += 1;
    }
    (n + m / 2).clamp(m.max(1), MAX_ORDER)
}

impl<'a> PolyIntegrator<'a> {
    pub(crate) fn new(p: &'a PolyPair, scratch: &'a mut Scratch) -> Self {
        PolyIntegrator {
            p,
            acc: [0.0; MAX_M * MAX_M],
            evals: 0,
            scratch,
        }
    }

    /// Integrates over `[s0, s1] × [t0, t1]` (G > 0 inside), adding to `acc`.
    pub(crate) fn rect(&mut self, s0: f64, s1: f64, t0: f64, t1: f64, depth: u32) {
        let p = self.p;
        let (xa, xb) = (
            lerp(p.x0, add(p.x0, p.dx), s0),
            lerp(p.x0, add(p.x0, p.dx), s1),
        );
        let (ya, yb) = (
            lerp(p.y0, add(p.y0, p.dy), t0),
            lerp(p.y0, add(p.y0, p.dy), t1),
        );
        let hs = (s1 - s0) * p.lx;
        let ht = (t1 - t0) * p.ly;
        let (delta, u, v) = closest_points(xa, xb, ya, yb);
        let size = hs.max(ht);
        if delta <= 1e-12 * size {
            // Local parameters of the contact; closest_points rounds at the
            // 1e-12 level for small rectangles, so snap within 1e-9 to an end
            // (a cut that close to an end would only make slivers).
            let at_end = |w: f64| w <= 1e-9 || w >= 1.0 - 1e-9;
            if (at_end(u) && at_end(v)) || depth > 60 {
                let cu = if u < 0.5 { 0 } else { 1 };
                let cv = if v < 0.5 { 0 } else { 1 };
                self.duffy(s0, s1, t0, t1, cu, cv);
                return;
            }
            let ss = s0 + u * (s1 - s0);
            let ts = t0 + v * (t1 - t0);
            let s_cuts: &[(f64, f64)] = &if at_end(u) {
                [(s0, s1), (0.0, 0.0)]
            } else {
                [(s0, ss), (ss, s1)]
            };
            let t_cuts: &[(f64, f64)] = &if at_end(v) {
                [(t0, t1), (0.0, 0.0)]
            } else {
                [(t0, ts), (ts, t1)]
            };
            for &(a, b) in s_cuts {
                for &(c, d) in t_cuts {
                    if b > a && d > c {
                        self.rect(a, b, c, d, depth + 1);
                    }
                }
            }
            return;
        }
        let qs = hs / delta;
        let qt = ht / delta;
        if (qs > Q_SPLIT || qt > Q_SPLIT) && depth < 60 {
            let split_s = qs > Q_SPLIT && qs >= 0.5 * qt;
            let split_t = qt > Q_SPLIT && qt >= 0.5 * qs;
            let sm = 0.5 * (s0 + s1);
            let tm = 0.5 * (t0 + t1);
            match (split_s, split_t) {
                (true, true) => {
                    self.rect(s0, sm, t0, tm, depth + 1);
                    self.rect(s0, sm, tm, t1, depth + 1);
                    self.rect(sm, s1, t0, tm, depth + 1);
                    self.rect(sm, s1, tm, t1, depth + 1);
                }
                (true, false) => {
                    self.rect(s0, sm, t0, t1, depth + 1);
                    self.rect(sm, s1, t0, t1, depth + 1);
                }
                _ => {
                    self.rect(s0, s1, t0, tm, depth + 1);
                    self.rect(s0, s1, tm, t1, depth + 1);
                }
            }
            return;
        }
        let ns = order_for(qs, p.m);
        let nt = order_for(qt, p.m);
        self.gauss_rect(s0, s1, t0, t1, ns, nt);
    }

    /// Tensor Gauss rule of orders `ns × nt` on the rectangle.
    fn gauss_rect(&mut self, s0: f64, s1: f64, t0: f64, t1: f64, ns: usize, nt: usize) {
        let p = self.p;
        let m = p.m;
        let gs = gauss(ns);
        let gt = gauss(nt);
        let sc = &mut *self.scratch;
        for (j, (t, w)) in gt.mapped(t0, t1).enumerate() {
            sc.tt[j] = t;
            sc.tw[j] = w;
            orthonormal_legendre(
                (t - p.t_node.0) / p.t_node.1,
                &mut sc.tphi[j * m..(j + 1) * m],
            );
        }
        let off = sub(p.y0, p.x0);
        let mut phis = [0.0; MAX_M];
        for (s, ws) in gs.mapped(s0, s1) {
            orthonormal_legendre((s - p.s_node.0) / p.s_node.1, &mut phis[..m]);
            let base = sub(off, scale(p.dx, s));
            let mut h = [0.0; MAX_M];
            for j in 0..nt {
                let d = add(base, scale(p.dy, sc.tt[j]));
                let g = kernel_of_d(d, p.nx, p.ny) * sc.tw[j];
                for b in 0..m {
                    h[b] += g * sc.tphi[j * m + b];
                }
            }
            for a in 0..m {
                let pa = ws * phis[a];
                for b in 0..m {
                    self.acc[a * m + b] += pa * h[b];
                }
            }
        }
        self.evals += ns * nt;
    }

    /// Duffy rule on a rectangle whose corner `(cu, cv)` (0 = low end,
    /// 1 = high end, per axis) is the contact point.
    fn duffy(&mut self, s0: f64, s1: f64, t0: f64, t1: f64, cu: usize, cv: usize) {
        let p = self.p;
        let (sc, ss) = if cu == 0 {
            (s0, s1 - s0)
        } else {
            (s1, s0 - s1)
        };
        let (tc, ts) = if cv == 0 {
            (t0, t1 - t0)
        } else {
            (t1, t0 - t1)
        };
        let corner = DuffyCorner {
            sc,
            ss,
            tc,
            ts,
            // d at the corner (≈ 0) and its derivatives in σ and τ.
            off: sub(add(p.y0, scale(p.dy, tc)), add(p.x0, scale(p.dx, sc))),
            ds: scale(p.dx, -ss),
            dt: scale(p.dy, ts),
            jac: (ss * ts).abs(),
        };
        let mm = p.m * p.m;
        for tri in 0..2 {
            let mut whole = [0.0; MAX_M * MAX_M];
            self.duffy_panel(&corner, tri, 0.0, 1.0, &mut whole);
            let scale_abs = whole[..mm].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let tol = 1e-13 * scale_abs;
            let mut out = [0.0; MAX_M * MAX_M];
            self.duffy_adapt(&corner, tri, 0.0, 1.0, &whole, tol, 0, &mut out);
            for k in 0..mm {
                self.acc[k] += out[k];
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn duffy_adapt(
        &mut self,
        c: &DuffyCorner,
        tri: usize,
        e0: f64,
        e1: f64,
        est: &[f64; MAX_M * MAX_M],
        tol: f64,
        depth: u32,
        out: &mut [f64; MAX_M * MAX_M],
    ) {
        let mm = self.p.m * self.p.m;
        let em = 0.5 * (e0 + e1);
        let mut left = [0.0; MAX_M * MAX_M];
        let mut right = [0.0; MAX_M * MAX_M];
        self.duffy_panel(c, tri, e0, em, &mut left);
        self.duffy_panel(c, tri, em, e1, &mut right);
        let err = (0..mm).fold(0.0f64, |a, k| a.max((left[k] + right[k] - est[k]).abs()));
        // Stop at the tolerance, or where the difference is rounding noise
        // (halving tol forever would otherwise recurse 2^depth times).
        let mag = (0..mm).fold(0.0f64, |a, k| a.max((left[k] + right[k]).abs()));
        if err <= tol || err <= 1024.0 * f64::EPSILON * mag || depth >= 12 {
            for k in 0..mm {
                out[k] += left[k] + right[k];
            }
            return;
        }
        self.duffy_adapt(c, tri, e0, em, &left, 0.5 * tol, depth + 1, out);
        self.duffy_adapt(c, tri, em, e1, &right, 0.5 * tol, depth + 1, out);
    }

    /// One η panel `[e0, e1]` of Duffy triangle `tri` (0: τ ≤ σ, σ = ξ,
    /// τ = ξη; 1: σ ≤ τ, τ = ξ, σ = ξη), into `out`.
    fn duffy_panel(
        &mut self,
        c: &DuffyCorner,
        tri: usize,
        e0: f64,
        e1: f64,
        out: &mut [f64; MAX_M * MAX_M],
    ) {
        let p = self.p;
        let m = p.m;
        let gx = gauss(m + 1);
        let ge = gauss(ETA_ORDER);
        let mut phs = [0.0; MAX_M];
        let mut pht = [0.0; MAX_M];
        for (eta, we) in ge.mapped(e0, e1) {
            for (&xi, &wx) in gx.nodes.iter().zip(&gx.weights) {
                let (sig, tau) = if tri == 0 {
                    (xi, xi * eta)
                } else {
                    (xi * eta, xi)
                };
                let d = add(c.off, add(scale(c.ds, sig), scale(c.dt, tau)));
                let g = kernel_of_d(d, p.nx, p.ny) * c.jac * xi * we * wx;
                let s = c.sc + sig * c.ss;
                let t = c.tc + tau * c.ts;
                orthonormal_legendre((s - p.s_node.0) / p.s_node.1, &mut phs[..m]);
                orthonormal_legendre((t - p.t_node.0) / p.t_node.1, &mut pht[..m]);
                for a in 0..m {
                    let ga = g * phs[a];
                    for b in 0..m {
                        out[a * m + b] += ga * pht[b];
                    }
                }
            }
        }
        self.evals += gx.len() * ge.len();
    }
}

/// A contact corner of a rectangle, in local coordinates (σ, τ) ∈ [0, 1]².
struct DuffyCorner {
    sc: f64,
    ss: f64,
    tc: f64,
    ts: f64,
    off: P2,
    ds: P2,
    dt: P2,
    jac: f64,
}
