//! The separated rule: tensor Gauss–Legendre with `p` points per axis on
//! both sub-boxes, one set of `p⁴` kernel samples for all n² coefficients
//! (§7.3).
//!
//! `p = max(p_basis, ⌈d / ln 2ρ⌉)` (at most 10), the Gauss convergence rate
//! of a kernel analytic out to relative distance ρ: p_basis is
//! [`Basis::separated_points`] (the basis's sample rule: M for M_M, two per
//! box for Haar and F_M), which far pairs use unchanged. The digits d are
//! 7.5 for boxes (about 1e-8 relative) and 5 for M_M (about 1e-6), whose
//! separated pairs are those the oracle links away from the singularity.
//!
//! Given an absolute tolerance τ on the pair's `∫∫ G dA dA` (refinement
//! passes `eps·Φ/(10 ρ_p max|B_q|)`, 0 at eps = 0), d drops to
//! `ln(1/r)/2.5` for `r = τ π d²/(A_P A_Q)`, the tolerance relative to an
//! upper bound of the pair's transport: the rule's relative error is about
//! `exp(−2.8 d)` (`calibrate_separated_rule` in tests/quad.rs prints it
//! against ρ), so pairs whose transport is small against the tolerance
//! take fewer points.
//!
//! [`Basis::separated_points`]: crate::basis::Basis::separated_points
use super::super::geom::{cross, norm, sub, V3};
use super::super::kernel::g_kernel;
use super::ctx::{axis_functions, tensor_functions, Ctx, SubBox};
use super::rules::gauss_rule;
use crate::basis::MAX_M;
use crate::hierarchy::{Domain, Square};

/// Points per axis for a separated pair at relative distance ρ: `digits /
/// ln 2ρ`, the Gauss convergence rate of a kernel analytic out to distance ρ.
pub(super) fn points_for(rho: f64, p_min: usize, digits: f64) -> usize {
    let p = (digits / (2.0 * rho).ln()).ceil() as usize;
    p.clamp(p_min, 10.max(p_min))
}

/// Area of a planar convex quadrilateral.
fn quad_area(q: &[V3; 4]) -> f64 {
    0.5 * norm(cross(sub(q[2], q[0]), sub(q[3], q[1])))
}

/// The `digits` of [`points_for`] that meet a relative error `r`, at most
/// `full`: the separated rule's relative error is about `exp(−2.8 d)`;
/// 2.5 leaves a margin.
fn digits_for(r: f64, full: f64) -> f64 {
    ((1.0 / r).ln() / 2.5).clamp(0.0, full)
}

impl Ctx<'_> {
    /// The separated rule's digits for this sub-pair's tolerance.
    pub(super) fn digits(&self, pp: &[V3; 4], qp: &[V3; 4], dist: f64, full: f64) -> f64 {
        if self.tolerance == 0.0 {
            return full;
        }
        let bound = quad_area(pp) * quad_area(qp) / (std::f64::consts::PI * dist * dist);
        digits_for(self.tolerance / bound, full)
    }

    /// Tensor Gauss with `np` points per axis on both boxes.
    pub(super) fn gauss(&mut self, p: SubBox, q: SubBox, np: usize) {
        // Stack buffers: np ≤ 10 points per axis (points_for), n ≤ MAX_M²
        // node functions.
        const MAX_POINTS: usize = 100;
        assert!(np * np <= MAX_POINTS && self.n <= MAX_M * MAX_M);
        let g = gauss_rule(np);
        let n = self.n;
        let (nr, ns) = (self.rq.normal, self.sq.normal);
        let mut ys = [[0.0; 3]; MAX_POINTS];
        let mut wts = [0.0; MAX_POINTS];
        // The source node functions at every point: on the stack for the
        // small rules of most far pairs, so that a 2×2 rule neither
        // allocates nor zeroes a buffer sized for the largest rule.
        let mut small = [0.0; 256];
        let mut large = Vec::new();
        let phis: &mut [f64] = if np * np * n <= small.len() {
            &mut small[..np * np * n]
        } else {
            large.resize(np * np * n, 0.0);
            &mut large
        };
        // φ along each axis of both boxes at the rule's nodes.
        let m = self.basis.m();
        let mut tab = [[0.0; 10 * MAX_M]; 4];
        let [su, sv, ru, rv] = &mut tab;
        let nodes = |lo: f64, w: f64| g.nodes.iter().map(move |&a| lo + w * a);
        axis_functions(self.basis, self.skey, 0, nodes(q.lo[0], q.w), su);
        axis_functions(self.basis, self.skey, 1, nodes(q.lo[1], q.w), sv);
        axis_functions(self.basis, self.rkey, 0, nodes(p.lo[0], p.w), ru);
        axis_functions(self.basis, self.rkey, 1, nodes(p.lo[1], p.w), rv);
        let (wsrc, wrecv) = (
            Square::param_box(self.skey).1,
            Square::param_box(self.rkey).1,
        );
        fn axis(t: &[f64], m: usize, i: usize) -> &[f64] {
            &t[i * m..(i + 1) * m]
        }
        let mut k = 0;
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let v = q.at(a, b);
                wts[k] = g.weights[i] * g.weights[j] * q.w * q.w * self.sq.jacobian(v);
                tensor_functions(
                    axis(su, m, i),
                    axis(sv, m, j),
                    wsrc,
                    &mut phis[k * n..(k + 1) * n],
                );
                ys[k] = self.sq.point(v);
                k += 1;
            }
        }
        let mut h = [0.0; MAX_M * MAX_M];
        let mut phr = [0.0; MAX_M * MAX_M];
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
                tensor_functions(axis(ru, m, i), axis(rv, m, j), wrecv, phr);
                let scale = std::mem::replace(&mut self.scale, 1.0);
                self.accumulate(wr, phr, h);
                self.scale = scale;
            }
        }
        self.evals += (np * np * np * np) as u64;
    }
}
