//! The per-quad tests of the hierarchies: a segment or a ray against one
//! convex quad, and the nearest hit of a ray.

use super::super::geom::{cross, dot, sub, QuadGeom, V3};

/// Does x + t·d cross the convex quad for some t ∈ (ε, 1 − ε)?
pub fn segment_hits_quad(q: &QuadGeom, x: V3, d: V3) -> bool {
    let n = q.normal;
    let denom = dot(n, d);
    if denom == 0.0 {
        return false;
    }
    let t = dot(n, sub(q.corners[0], x)) / denom;
    let eps = 1e-9;
    if t <= eps || t >= 1.0 - eps {
        return false;
    }
    let p = [x[0] + t * d[0], x[1] + t * d[1], x[2] + t * d[2]];
    (0..4).all(|i| {
        let a = q.corners[i];
        let b = q.corners[(i + 1) % 4];
        dot(cross(sub(b, a), sub(p, a)), n) >= 0.0
    })
}

/// The nearest quad along a ray: its index, the ray parameter `t` (distance
/// in units of `|dir|`) and whether the ray meets its front side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    pub quad: usize,
    pub t: f64,
    pub front: bool,
}

/// Where the ray `x + t·d`, `t > t_min`, meets the convex quad: `(t, front)`,
/// with `front` true when the ray comes from the side the normal points to.
pub fn ray_hits_quad(q: &QuadGeom, x: V3, d: V3, t_min: f64) -> Option<(f64, bool)> {
    let n = q.normal;
    let denom = dot(n, d);
    if denom == 0.0 || !denom.is_finite() {
        return None;
    }
    let t = dot(n, sub(q.corners[0], x)) / denom;
    if t.is_nan() || t <= t_min {
        return None;
    }
    let p = [x[0] + t * d[0], x[1] + t * d[1], x[2] + t * d[2]];
    let inside = (0..4).all(|i| {
        let a = q.corners[i];
        let e = sub(q.corners[(i + 1) % 4], a);
        dot(cross(e, sub(p, a)), n) >= -1e-9 * dot(e, e)
    });
    inside.then_some((t, denom < 0.0))
}
