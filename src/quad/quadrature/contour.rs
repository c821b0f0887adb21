//! The polygon-to-polygon form factor by Stokes' theorem: the double
//! contour integral of `ln r` over the edges of two clipped polygons, the
//! inner edge integral in closed form.

use super::super::geom::{
    add, cross, dot, norm, point_segment, polygon_diameter, scale as scale3,
    segment_segment_params, sub, V3,
};
use super::rules::graded_rule;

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
/// is closed form (`log_segment`); the outer one is a Gauss rule graded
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
