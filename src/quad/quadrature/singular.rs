//! The touching M_M rule (polynomial weights). Plain tensor rules fail at
//! touching pairs even when graded: the inner integrand for outer points at
//! distance a from a shared edge is a peak of width a *along* the edge,
//! which no fixed tensor rule resolves (each grading level then contributes
//! an O(1/n) error). So the inner integral is done per outer point x with
//! singularity subtraction:
//!
//! ```text
//!   ∫_Q G J φ_b dv = φ_b(v*) · F(dx → image Q) + ∫_Q G J (φ_b(v) − φ_b(v*)) dv,
//! ```
//!
//! v* the clamped projection of x onto Q. The first term is exact
//! (Lambert); the remainder's integrand is O(|v − v*|)·G, integrated on a
//! quadtree of Q refined toward x (a cell splits while x is closer to it
//! than half its diameter and the cell is larger than twice x's distance
//! to Q and than 1e-3 diam Q, at most 8 levels), with a Gauss rule per cell
//! of [`Basis::polynomial_degree`] + 2 points per axis (M + 1 for M_M).
//! The outer rule is the graded tensor
//! rule of the box rules (down to 2^{-8}, Gauss 4/3/2). k[0,0], whose φ_0
//! is constant and so has no remainder, is accurate to about 1e-6 relative
//! on touching unit squares (tests/quad.rs); the other coefficients also
//! carry the remainder rule's error, which falls as M (and with it the
//! cell rule) grows: about 1e-3 of k[0,0] for M2 at a touching root pair,
//! 1e-6 for M5 (tests/basis_m5.rs compares M5 with M4). That is the full
//! rule; given a tolerance, [`SingularRule::for_relative`] picks a coarser
//! grading and quadtree from the tolerance relative to the pair's exact
//! transport (the contour form), down to about 2e3 evaluations per pair.
//!
//! [`Basis::polynomial_degree`]: crate::basis::Basis::polynomial_degree
use super::super::geom::{point_polygon_normal, polygon_diameter, polygon_normal_or_zero, V3};
use super::super::kernel::{clip_to_front, lambert};
use super::contour::contour_area_form_factor;
use super::ctx::{axis_functions, node_functions, tensor_functions, Ctx, SubBox};
use super::remainder::Cells;
use super::rules::{graded_rule, singular_points};
use crate::basis::MAX_M;
use crate::hierarchy::{Domain, Square};

impl Ctx<'_> {
    /// Touching or nearly touching M_M sub-pair.
    pub(super) fn singular(&mut self, p: SubBox, q: SubBox, pp: &[V3; 4], qp: &[V3; 4]) {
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
        let (m, n) = (self.basis.m(), self.n);
        // The receiver's φ along each axis at the outer rule's points.
        let mut fu = vec![0.0; ru.len() * m];
        let mut fv = vec![0.0; rv.len() * m];
        let (axis_u, axis_v) = (
            ru.iter().map(|r| p.lo[0] + p.w * r.0),
            rv.iter().map(|r| p.lo[1] + p.w * r.0),
        );
        axis_functions(self.basis, self.rkey, 0, axis_u, &mut fu);
        axis_functions(self.basis, self.rkey, 1, axis_v, &mut fv);
        let wr = Square::param_box(self.rkey).1;
        let mut phr = [0.0; MAX_M * MAX_M];
        let mut h = [0.0; MAX_M * MAX_M];
        let mut phs = [0.0; MAX_M * MAX_M];
        let (phr, h, phs) = (&mut phr[..n], &mut h[..n], &mut phs[..n]);
        let qdiam = polygon_diameter(qp);
        let qnormal = polygon_normal_or_zero(qp);
        let mut cells = Cells::new(self.sq, q);
        for (&(s, ws), fu) in ru.iter().zip(fu.chunks_exact(m)) {
            for (&(t, wt), fv) in rv.iter().zip(fv.chunks_exact(m)) {
                let u = p.at(s, t);
                let w = ws * wt * p.w * p.w;
                let x = self.rq.point(u);
                tensor_functions(fu, fv, wr, phr);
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
                node_functions(self.basis, self.skey, vs, phs);
                h.iter_mut()
                    .zip(phs.iter())
                    .for_each(|(hb, fb)| *hb = f * fb);
                let dx = point_polygon_normal(x, qp, qnormal);
                cells.bound(self.sq);
                self.remainder(&rule, &mut cells, x, 0, phs, [dx, qdiam], 0, h);
                self.accumulate(w, phr, h);
            }
        }
    }
}

/// The touching M_M rule's resolution: the outer graded rule's smallest
/// panel and points per panel size ([`graded_rule`]), and the depth and
/// smallest cell (relative to diam Q) of the remainder's quadtree.
#[derive(Debug, Clone, Copy)]
pub(super) struct SingularRule {
    pub(super) hmin: f64,
    pub(super) sizes: [usize; 3],
    pub(super) depth: usize,
    pub(super) cell_min: f64,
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
