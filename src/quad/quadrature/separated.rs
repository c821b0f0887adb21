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
use super::ctx::{axis_functions, Ctx, SubBox};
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
    ///
    /// The node functions are tensor products `φ_a(u) φ_c(v) / w`, so both
    /// sums are taken one axis at a time: for a receiver point x, the
    /// source sum `h[a·M + c] = Σ_i φ_a(u_i) Σ_j G(x, y_ij) w_ij φ_c(v_j)`
    /// costs M per kernel sample and M² per row of samples (not M² per
    /// sample), and the receiver sum likewise M²·n per row of points.
    pub(super) fn gauss(&mut self, p: SubBox, q: SubBox, np: usize) {
        const MAX_POINTS: usize = 100;
        const MAX_N: usize = MAX_M * MAX_M;
        assert!(np * np <= MAX_POINTS && self.n <= MAX_N);
        let g = gauss_rule(np);
        let n = self.n;
        let m = self.basis.m();
        let (nr, ns) = (self.rq.normal, self.sq.normal);
        let mut ys = [[0.0; 3]; MAX_POINTS];
        let mut wts = [0.0; MAX_POINTS];
        // φ along each axis of both boxes at the rule's nodes.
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
                wts[k] = g.weights[i] * g.weights[j] * q.w * q.w * self.sq.jacobian(v) / wsrc;
                ys[k] = self.sq.point(v);
                k += 1;
            }
        }
        let mut h = [0.0; MAX_N];
        let h = &mut h[..n];
        let mut row_kernel = [0.0; 10];
        // The receiver row's partial sums: `row[c·n + b] = Σ_j w_j φ_c(v_j) h_j[b]`.
        let mut row = [0.0; MAX_M * MAX_N];
        let row = &mut row[..m * n];
        for (i, &a) in g.nodes.iter().enumerate() {
            row.fill(0.0);
            for (j, &b) in g.nodes.iter().enumerate() {
                let u = p.at(a, b);
                let wr = g.weights[i] * g.weights[j] * p.w * p.w / wrecv;
                let x = self.rq.point(u);
                h.fill(0.0);
                for si in 0..np {
                    // The row's kernel samples first (no branch on the
                    // occlusion in the kernel loop), then its rays.
                    let ks = &mut row_kernel[..np];
                    let (yr, wr_s) = (&ys[si * np..(si + 1) * np], &wts[si * np..(si + 1) * np]);
                    for ((k, y), w) in ks.iter_mut().zip(yr).zip(wr_s) {
                        *k = g_kernel(x, nr, *y, ns) * w;
                    }
                    if let Some(o) = &self.occlusion {
                        for (k, y) in ks.iter_mut().zip(yr) {
                            if *k != 0.0 {
                                self.rays += 1;
                                if o.bvh.segment_blocked_among(
                                    x,
                                    *y,
                                    o.blockers,
                                    &mut self.last_blocker,
                                ) {
                                    *k = 0.0;
                                }
                            }
                        }
                    }
                    let mut t = [0.0; MAX_M];
                    let mut any = false;
                    for (sj, &gk) in ks.iter().enumerate() {
                        if gk != 0.0 {
                            any = true;
                            t[..m]
                                .iter_mut()
                                .zip(axis(sv, m, sj))
                                .for_each(|(tc, f)| *tc += gk * f);
                        }
                    }
                    if any {
                        for (ha, &fa) in h.chunks_exact_mut(m).zip(axis(su, m, si)) {
                            ha.iter_mut()
                                .zip(&t[..m])
                                .for_each(|(hc, tc)| *hc += fa * tc);
                        }
                    }
                }
                for (rc, &fc) in row.chunks_exact_mut(n).zip(axis(rv, m, j)) {
                    let c = wr * fc;
                    rc.iter_mut().zip(h.iter()).for_each(|(r, hb)| *r += c * hb);
                }
            }
            // k[(a, c), b] += φ_a(u_i) row[c, b].
            for (a, &fa) in axis(ru, m, i).iter().enumerate() {
                for (c, rc) in row.chunks_exact(n).enumerate() {
                    let kr = &mut self.k[(a * m + c) * n..(a * m + c + 1) * n];
                    kr.iter_mut().zip(rc).for_each(|(kb, r)| *kb += fa * r);
                }
            }
        }
        self.evals += (np * np * np * np) as u64;
    }
}
