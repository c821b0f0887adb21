//! The flatland transport kernel and its exact integrals.
//!
//! **Point kernel** (DESIGN, "Kernel and normals"; the paper's §2 kernel in a
//! plane, "Flatland [13]"): with `d = y − x`, `r = |d|`,
//!
//! ```text
//!   G(x, y) = cosθx cosθy / (2 r),   cosθx = n_x·d / r,   cosθy = −n_y·d / r,
//! ```
//!
//! and G = 0 wherever either cosine is ≤ 0. Since `n_x·(y − x)` only depends
//! on which side of x's *line* y lies, the support of G over two segments A, B
//! is the product of "A's part in front of B's line" and "B's part in front of
//! A's line": clipping each segment to the other's front half-plane is exact.
//!
//! **Point to segment.** For x in front of B and B (clipped) in front of x,
//! `∫_B G dy = ∫ cos α dα / 2 = |sin α₂ − sin α₁| / 2`, where α is the angle
//! from n_x to the direction of the point of B (|α| < π/2 after clipping B to
//! x's front half-plane).
//!
//! **Segment to segment (Hottel's crossed strings).** For two segments A, B
//! each lying entirely in front of the other, both lines are supporting lines
//! of the convex hull of the four endpoints, so A and B are opposite edges of
//! a convex quadrilateral (a triangle if they share an end) and nothing of A
//! or B blocks the view between them. Then
//!
//! ```text
//!   X(A, B) = ∫_A ∫_B G dy dx = (Σ crossed strings − Σ uncrossed strings) / 2,
//!   F_{A→B} = X / |A|.
//! ```
//!
//! The crossed strings are the quadrilateral's diagonals, which are always the
//! longer pair, so `X = |d(a0,b1) + d(a1,b0) − d(a0,b0) − d(a1,b1)| / 2`
//! whatever the orientation. A general pair is first clipped: A to the front
//! of B's line and B to the front of A's line (exact, see above); a shared
//! endpoint gives the triangle rule `(|A| + |B| − |c|)/2` automatically, and
//! crossing segments are cut at their crossing point. Occlusion by *other*
//! segments is not part of this (see `visibility`).
//!
//! The difference of strings is evaluated as two differences of nearby
//! lengths, `d₁ − d₂ = (d₁² − d₂²)/(d₁ + d₂)` with `d₁² − d₂²` formed from the
//! vectors, which keeps small far-apart elements accurate (≈1e-13 relative
//! for size/distance 1e-3, instead of 1e-10).

use super::geom::{clip_front, cross, dist, dot, front_normal, lerp, norm, sub, P2};

/// Relative tolerance (× segment size) for "on the line".
const ON_LINE: f64 = 1e-12;

/// The point kernel G between `x` (unit normal `nx`) and `y` (unit normal
/// `ny`); 0 where either cosine is ≤ 0 or the points coincide.
#[inline]
pub fn point_kernel(x: P2, nx: P2, y: P2, ny: P2) -> f64 {
    let d = sub(y, x);
    let cx = dot(nx, d);
    let cy = -dot(ny, d);
    if cx <= 0.0 || cy <= 0.0 {
        return 0.0;
    }
    let r2 = dot(d, d);
    cx * cy / (2.0 * r2 * r2.sqrt())
}

/// The exact form factor from the point `x` with unit normal `nx` to the
/// segment `b0 → b1` (front = left of `b1 − b0`): `∫_B G(x, y) dy`.
/// Zero if x is not in front of B. The part of B behind x's tangent line is
/// clipped away first.
pub fn point_to_segment(x: P2, nx: P2, b0: P2, b1: P2) -> f64 {
    let nb = front_normal(b0, b1);
    let lb = dist(b0, b1);
    if lb == 0.0 || dot(nb, sub(x, b0)) <= ON_LINE * lb {
        return 0.0;
    }
    let Some((u0, u1)) = clip_front(b0, b1, 0.0, 1.0, x, nx, ON_LINE * lb) else {
        return 0.0;
    };
    let sin_alpha = |p: P2| {
        let d = sub(p, x);
        cross(nx, d) / norm(d)
    };
    0.5 * (sin_alpha(lerp(b0, b1, u1)) - sin_alpha(lerp(b0, b1, u0))).abs()
}

/// `X(A, B) = ∫_A ∫_B G dy dx` for the segments `a0 → a1` and `b0 → b1`
/// (unoccluded), by clipping and crossed strings. Symmetric: X(A,B) = X(B,A).
pub fn exchange(a0: P2, a1: P2, b0: P2, b1: P2) -> f64 {
    let la = dist(a0, a1);
    let lb = dist(b0, b1);
    if la == 0.0 || lb == 0.0 {
        return 0.0;
    }
    let na = front_normal(a0, a1);
    let nb = front_normal(b0, b1);
    let tol = ON_LINE * la.max(lb);
    let Some((u0, u1)) = clip_front(a0, a1, 0.0, 1.0, b0, nb, tol) else {
        return 0.0;
    };
    let Some((v0, v1)) = clip_front(b0, b1, 0.0, 1.0, a0, na, tol) else {
        return 0.0;
    };
    let (p0, p1) = (lerp(a0, a1, u0), lerp(a0, a1, u1));
    let (q0, q1) = (lerp(b0, b1, v0), lerp(b0, b1, v1));
    crossed_strings(p0, p1, q0, q1)
}

/// The exact form factor F_{A→B} = X(A, B) / |A| (unoccluded).
pub fn form_factor(a0: P2, a1: P2, b0: P2, b1: P2) -> f64 {
    let la = dist(a0, a1);
    if la == 0.0 {
        return 0.0;
    }
    exchange(a0, a1, b0, b1) / la
}

/// `|d(p0,q1) + d(p1,q0) − d(p0,q0) − d(p1,q1)| / 2`, for segments each in
/// front of the other, written as
/// `[d(p0,q1) − d(p0,q0)] + [d(p1,q0) − d(p1,q1)]`, each bracket as
/// `(d₁² − d₂²)/(d₁ + d₂)` with `d₁² − d₂² = (q0 − q1)·(2p − q0 − q1)`.
fn crossed_strings(p0: P2, p1: P2, q0: P2, q1: P2) -> f64 {
    let e = sub(q0, q1);
    let c = [q0[0] + q1[0], q0[1] + q1[1]];
    let diff = |p: P2, near: f64, far: f64| -> f64 {
        let s = near + far;
        if s == 0.0 {
            return 0.0;
        }
        dot(e, [2.0 * p[0] - c[0], 2.0 * p[1] - c[1]]) / s
    };
    // d(p0,q1)² − d(p0,q0)² = e·(2 p0 − q0 − q1).
    let first = diff(p0, dist(p0, q1), dist(p0, q0));
    // d(p1,q0)² − d(p1,q1)² = −e·(2 p1 − q0 − q1).
    let second = -diff(p1, dist(p1, q0), dist(p1, q1));
    0.5 * (first + second).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_unit_segments() {
        // Facing unit segments at distance 1: F = √2 − 1.
        let f = form_factor([0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]);
        assert!((f - (2f64.sqrt() - 1.0)).abs() < 1e-15, "{f}");
        // Wrong orientation: zero.
        assert_eq!(
            form_factor([1.0, 0.0], [0.0, 0.0], [1.0, 1.0], [0.0, 1.0]),
            0.0
        );
        assert_eq!(
            form_factor([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]),
            0.0
        );
    }

    #[test]
    fn corner_triangle_rule() {
        // Perpendicular unit segments sharing the origin: F = (2 − √2)/2.
        let f = form_factor([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]);
        assert!((f - (2.0 - 2f64.sqrt()) / 2.0).abs() < 1e-15, "{f}");
    }

    #[test]
    fn point_to_parallel_segment() {
        // From the middle below a unit segment at height 1: sin α = ±1/√5.
        let f = point_to_segment([0.5, 0.0], [0.0, 1.0], [0.0, 1.0], [1.0, 1.0]);
        assert_eq!(f, 0.0); // segment faces up, away from x
        let f = point_to_segment([0.5, 0.0], [0.0, 1.0], [1.0, 1.0], [0.0, 1.0]);
        assert!((f - 1.0 / 5f64.sqrt()).abs() < 1e-15);
    }
}
