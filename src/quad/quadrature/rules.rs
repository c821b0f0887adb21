//! The Gauss tables and the graded composite rules that the touching
//! rules share: singular points of a sub-box against a polygon, and a rule
//! on [0, 1] graded toward them.

use super::super::geom::{point_polygon, polygon_diameter, segment_polygon, QuadGeom, V3};
use super::ctx::SubBox;
use crate::quadrature::GaussLegendre;

/// The n-point Gauss–Legendre rule on [0, 1], computed once per n ≤ 16.
pub(super) fn gauss_rule(n: usize) -> &'static GaussLegendre {
    static RULES: std::sync::OnceLock<Vec<GaussLegendre>> = std::sync::OnceLock::new();
    &RULES.get_or_init(|| (0..=16).map(|k| GaussLegendre::new(k.max(1))).collect())[n]
}

/// A singular point on one axis: (local parameter, relative gap).
pub(super) type Singular = (f64, f64);

/// Singular points (local parameter, relative gap) per axis of the receiver
/// sub-box P against the clipped source polygon `qc`.
pub(super) fn singular_points(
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
pub(super) fn graded_rule(points: &[(f64, f64)], hmin: f64, sizes: [usize; 3]) -> Vec<(f64, f64)> {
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
