//! Small plane-geometry helpers shared by the flatland kernel, visibility and
//! Galerkin integrator: clipping a segment to a half-plane, closest points of
//! two segments, and proper segment–segment crossing. The vector arithmetic
//! is [`crate::vector`]'s, re-exported here for the flatland modules.
//!
//! Conventions (DESIGN, "Kernel and normals"): a segment runs from `from`
//! (s = 0) to `to` (s = 1); its front is the left side of `to − from`, i.e.
//! the unit tangent rotated by +90°: `n = (−t_y, t_x)`.

pub use crate::vector::{add, cross, dist, dot, lerp, norm, scale, sub, P2};

/// The front normal of the directed segment `a → b` (tangent rotated +90°).
/// Zero for a degenerate segment.
#[inline]
pub fn front_normal(a: P2, b: P2) -> P2 {
    let d = sub(b, a);
    let l = norm(d);
    if l == 0.0 {
        return [0.0, 0.0];
    }
    [-d[1] / l, d[0] / l]
}

/// The parameter sub-interval `[u0, u1] ⊆ [lo, hi]` of the segment
/// `p(u) = a + u (b − a)` whose points lie strictly in front of the line
/// through `c` with unit normal `n`, i.e. `(p(u) − c)·n > 0`; `None` if it is
/// empty or of zero length.
///
/// Signed distances within `tol` of the line count as *on* the line (so a
/// segment that merely touches the line at an end is not clipped there, and a
/// segment lying on the line is empty).
pub fn clip_front(a: P2, b: P2, lo: f64, hi: f64, c: P2, n: P2, tol: f64) -> Option<(f64, f64)> {
    let f = |u: f64| dot(sub(lerp(a, b, u), c), n);
    let mut f0 = f(lo);
    let mut f1 = f(hi);
    if f0.abs() <= tol {
        f0 = 0.0;
    }
    if f1.abs() <= tol {
        f1 = 0.0;
    }
    if f0 >= 0.0 && f1 >= 0.0 {
        if f0 == 0.0 && f1 == 0.0 {
            return None;
        }
        return Some((lo, hi));
    }
    if f0 <= 0.0 && f1 <= 0.0 {
        return None;
    }
    // Exactly one is negative: cut at the zero crossing.
    let u = lo + (hi - lo) * (f0 / (f0 - f1));
    let r = if f0 > 0.0 { (lo, u) } else { (u, hi) };
    if r.1 > r.0 {
        Some(r)
    } else {
        None
    }
}

/// Closest points of the segments `p0 p1` and `q0 q1`: returns
/// `(distance, u, v)` with `u, v ∈ [0, 1]` the local parameters
/// (Ericson, *Real-Time Collision Detection*, §5.1.9; parallel segments
/// handled).
pub fn closest_points(p0: P2, p1: P2, q0: P2, q1: P2) -> (f64, f64, f64) {
    let d1 = sub(p1, p0);
    let d2 = sub(q1, q0);
    let r = sub(p0, q0);
    let a = dot(d1, d1);
    let e = dot(d2, d2);
    let f = dot(d2, r);
    let (mut s, mut t);
    if a <= 0.0 && e <= 0.0 {
        return (dist(p0, q0), 0.0, 0.0);
    }
    if a <= 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            s = if denom > 1e-14 * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
        }
    }
    // Candidates at the endpoints guard against rounding in near-parallel cases.
    let mut best = (dist(lerp(p0, p1, s), lerp(q0, q1, t)), s, t);
    for (pu, qv) in [
        (0.0, f64::NAN),
        (1.0, f64::NAN),
        (f64::NAN, 0.0),
        (f64::NAN, 1.0),
    ] {
        let cand = if pu.is_nan() {
            let q = lerp(q0, q1, qv);
            let u = project(p0, p1, q);
            (dist(lerp(p0, p1, u), q), u, qv)
        } else {
            let p = lerp(p0, p1, pu);
            let v = project(q0, q1, p);
            (dist(p, lerp(q0, q1, v)), pu, v)
        };
        if cand.0 < best.0 {
            best = cand;
        }
    }
    best
}

/// The parameter in [0, 1] of the point of segment `a b` closest to `p`.
pub fn project(a: P2, b: P2, p: P2) -> f64 {
    let d = sub(b, a);
    let l2 = dot(d, d);
    if l2 <= 0.0 {
        return 0.0;
    }
    (dot(sub(p, a), d) / l2).clamp(0.0, 1.0)
}

/// Whether the open ray segment `x → y` (parameters in `(eps, 1 − eps)`)
/// crosses the closed segment `c0 c1`. Parallel configurations count as no
/// hit (they have measure zero for jittered rays).
pub fn ray_hits(x: P2, y: P2, c0: P2, c1: P2, eps: f64) -> bool {
    let d = sub(y, x);
    let e = sub(c1, c0);
    let den = cross(d, e);
    if den == 0.0 {
        return false;
    }
    let w = sub(c0, x);
    let lam = cross(w, e) / den;
    let mu = cross(w, d) / den;
    lam > eps && lam < 1.0 - eps && (0.0..=1.0).contains(&mu)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_and_closest() {
        // Segment from (-1,1) to (1,1) clipped to x > 0.
        let r = clip_front(
            [-1.0, 1.0],
            [1.0, 1.0],
            0.0,
            1.0,
            [0.0, 0.0],
            [1.0, 0.0],
            1e-12,
        );
        let (u0, u1) = r.unwrap();
        assert!((u0 - 0.5).abs() < 1e-15 && u1 == 1.0);
        let (d, u, v) = closest_points([0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [2.0, 3.0]);
        assert!((d - 2f64.sqrt()).abs() < 1e-15 && u == 1.0 && v == 0.0);
        let (d, _, _) = closest_points([0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]);
        assert!((d - 1.0).abs() < 1e-15);
        assert!(ray_hits(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, -1.0],
            [1.0, 1.0],
            1e-9
        ));
        assert!(!ray_hits(
            [0.0, 0.0],
            [2.0, 0.0],
            [3.0, -1.0],
            [3.0, 1.0],
            1e-9
        ));
    }
}
