//! The box rules (Haar, F_M). The source weight φ_b is the constant
//! `1/√A_b` on Q, so the inner integral is exact:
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
//! *Separated boxes needing four or more points per axis*: Lambert under a
//! `p × p` Gauss outer rule, `p²` evaluations instead of the separated
//! rule's `p⁴` kernel samples (one Lambert evaluation costs about ten).
//!
//! *Touching boxes on a parallelogram receiver* (every rectangle): the
//! polygon-to-polygon form factor by Stokes' theorem (`contour.rs`), each
//! polygon first clipped to the other's front half-space; then
//! `∫_P F du = A_P F_PQ / J_r`. tests/quad.rs checks it against Howell's
//! closed forms for touching perpendicular and near parallel rectangles
//! (1e-8) and the cube's row sums of 1.
//!
//! *Touching boxes on a general bilinear receiver* (non-constant J_r): the
//! outer integral over P uses a tensor rule graded per axis (panels
//! `p ± 2^{-k}`, Gauss 6/4/3 points by panel size) toward every end of P
//! whose edge comes within diam P of the clipped source polygon, and toward
//! the parameters of every source vertex that comes that close, down to ¼
//! of the gap (relative to diam P) or 2^{-16}. The clipping plane is the
//! receiver's own plane, so the inner integrand is the same polygon for
//! every outer point (about 1e4 Lambert evaluations per touching pair,
//! better than 1e-10 relative).
use super::super::geom::V3;
use super::super::kernel::{clip_to_front, lambert};
use super::contour::contour_area_form_factor;
use super::ctx::{node_functions, Ctx, SubBox};
use super::rules::{graded_rule, singular_points};
use crate::basis::MAX_M;

impl Ctx<'_> {
    /// Box sub-pair: `∫_P F(x(u) → Q) du` with Lambert's exact inner
    /// integral under the outer tensor rule `ru × rv` (on P's local [0,1]²).
    pub(super) fn box_lambert(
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
        let mut phr = [0.0; MAX_M * MAX_M];
        let mut phs = [0.0; MAX_M * MAX_M];
        node_functions(self.basis, self.rkey, p.at(0.5, 0.5), &mut phr[..n]);
        node_functions(self.basis, self.skey, q.at(0.5, 0.5), &mut phs[..n]);
        self.accumulate(integral, &phr[..n], &phs[..n]);
    }

    /// Touching or nearly touching box sub-pair on a general (bilinear)
    /// receiver: Lambert under the graded outer rule.
    pub(super) fn box_graded(&mut self, p: SubBox, q: SubBox, pp: &[V3; 4], qp: &[V3; 4]) {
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
    pub(super) fn box_contour(
        &mut self,
        p: SubBox,
        q: SubBox,
        pp: &[V3; 4],
        qp: &[V3; 4],
        jr: f64,
    ) {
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
}
