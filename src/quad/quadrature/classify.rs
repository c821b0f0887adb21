//! The classification of a sub-pair: separated pairs take the Gauss rule
//! (`separated.rs`), nearly touching M_M pairs split, and touching pairs
//! take the box rules (`boxes.rs`) or the singular M_M rule
//! (`singular.rs`).

use super::super::geom::{add, norm, polygon_diameter, polygon_polygon, scale as scale3, sub, V3};
use super::ctx::{Ctx, SubBox};
use super::rules::gauss_rule;
use super::separated::points_for;

/// A lower bound of the distance between two polygons: the distance of
/// their vertex centroids less the radii of the spheres about them that
/// hold each polygon (0 when the spheres overlap).
fn sphere_gap(a: &[V3; 4], b: &[V3; 4]) -> f64 {
    let centre = |q: &[V3; 4]| scale3(add(add(q[0], q[1]), add(q[2], q[3])), 0.25);
    let radius = |q: &[V3; 4], c: V3| q.iter().map(|&x| norm(sub(x, c))).fold(0.0, f64::max);
    let (ca, cb) = (centre(a), centre(b));
    (norm(sub(ca, cb)) - radius(a, ca) - radius(b, cb)).max(0.0)
}

/// The rule a sub-pair takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Rule {
    /// Tensor Gauss with this many points per axis.
    Gauss(usize),
    /// Boxes: exact inner integral under a p×p Gauss outer rule.
    BoxLambert(usize),
    /// Boxes on a parallelogram receiver (its constant Jacobian).
    BoxContour(f64),
    /// Boxes, graded rules.
    BoxGraded,
    /// M_M, nearly touching: split both boxes into 4.
    Split,
    /// M_M, touching or nearly so: singularity subtraction.
    Singular,
}

impl Ctx<'_> {
    /// The rule of sub-pair (p, q) with image polygons `pp`, `qp`, at
    /// split depth `depth`.
    pub(super) fn rule(&self, pp: &[V3; 4], qp: &[V3; 4], depth: usize) -> Rule {
        let size = polygon_diameter(pp).max(polygon_diameter(qp));
        // A far pair's rule is the basis's own whatever its exact distance:
        // when a lower bound of the distance (bounding spheres) already
        // gives p_min points, the exact polygon distance (the costlier part
        // of a far pair) would give the same rule.
        let bound = sphere_gap(pp, qp);
        let separated = if self.box_inner { 2.0 } else { 1.0 };
        if bound >= separated * size {
            let full = if self.box_inner { 7.5 } else { 5.0 };
            let digits = self.digits(pp, qp, bound, full);
            if points_for(bound / size, self.p_min, digits) == self.p_min {
                return Rule::Gauss(self.p_min);
            }
        }
        let dist = polygon_polygon(pp, qp);
        let rho = dist / size;
        if self.box_inner {
            if rho >= 2.0 {
                let digits = self.digits(pp, qp, dist, 7.5);
                let np = points_for(rho, self.p_min, digits);
                if np <= 3 {
                    Rule::Gauss(np)
                } else {
                    Rule::BoxLambert(np)
                }
            } else if let Some(jr) = self.recv_jacobian {
                Rule::BoxContour(jr)
            } else {
                Rule::BoxGraded
            }
        } else if rho >= 1.0 {
            // M_M pairs that the oracle links away from the singularity need
            // less than boxes: 5/ln 2ρ gives ~1e-6 relative.
            let digits = self.digits(pp, qp, dist, 5.0);
            Rule::Gauss(points_for(rho, self.p_min, digits))
        } else if let Some(np) = self.near_points(pp, qp, dist, rho) {
            Rule::Gauss(np)
        } else if rho > 0.1 && depth < 4 {
            Rule::Split
        } else {
            Rule::Singular
        }
    }

    pub(super) fn pair(&mut self, p: SubBox, q: SubBox, depth: usize) {
        let pp = self.rq.box_polygon(p.lo, p.w);
        let qp = self.sq.box_polygon(q.lo, q.w);
        match self.rule(&pp, &qp, depth) {
            Rule::Gauss(np) => self.gauss(p, q, np),
            Rule::BoxLambert(np) => {
                // Exact inner integral (Lambert, ~10 kernel samples' cost)
                // under a p×p Gauss outer rule: p² evaluations, not p⁴.
                let rule: Vec<(f64, f64)> = gauss_rule(np).mapped(0.0, 1.0).collect();
                self.box_lambert(p, q, &pp, &qp, &rule, &rule);
            }
            Rule::BoxContour(jr) => self.box_contour(p, q, &pp, &qp, jr),
            Rule::BoxGraded => self.box_graded(p, q, &pp, &qp),
            Rule::Split => {
                let tolerance = self.tolerance;
                self.tolerance /= 16.0;
                for c in p.children() {
                    for d in q.children() {
                        self.pair(c, d, depth + 1);
                    }
                }
                self.tolerance = tolerance;
            }
            Rule::Singular => self.singular(p, q, &pp, &qp),
        }
    }
}

/// Most points per axis [`Ctx::near_points`] gives a near pair before it
/// splits instead.
const NEAR_MAX_POINTS: usize = 6;

/// Digits [`Ctx::near_points`] adds to the separated rule's: the near
/// rule's constant is larger (tests/quadrature_tolerance.rs measures the
/// error against the tolerance).
const NEAR_MARGIN: f64 = 0.5;

impl Ctx<'_> {
    /// Points per axis that integrate a near M_M pair (ρ < 1) to its
    /// tolerance without splitting it, or None (tolerance 0, or more than
    /// [`NEAR_MAX_POINTS`]). The kernel seen along one axis of the pair
    /// has its nearest complex singularity at `2ρ i` on the axis mapped to
    /// [−1, 1], so Gauss converges as `r^{−2p}` with `r = 2ρ + √(4ρ² + 1)`
    /// (the Bernstein ellipse through it): `p = d / asinh 2ρ` with the
    /// separated rule's digits d, which for ρ ≥ 1 is the `d / ln 2ρ` of
    /// [`points_for`] up to the constant under the logarithm.
    pub(super) fn near_points(
        &self,
        pp: &[V3; 4],
        qp: &[V3; 4],
        dist: f64,
        rho: f64,
    ) -> Option<usize> {
        if self.tolerance == 0.0 || self.box_inner || rho <= 0.0 {
            return None;
        }
        let digits = self.digits(pp, qp, dist, 5.0);
        let np =
            (((digits + NEAR_MARGIN) / (2.0 * rho).asinh()).ceil() as usize).max(self.p_min + 1);
        (np <= NEAR_MAX_POINTS.max(self.p_min)).then_some(np)
    }
}
