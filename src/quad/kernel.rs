//! The 3D radiosity kernel and exact form factors.
//!
//! * Point-to-point: `G(x, y) = cosθx cosθy / (π r²)`, zero where either
//!   cosine is ≤ 0 (DESIGN.md, "Kernel and normals").
//! * Differential area at x (normal n) to a planar convex polygon P with
//!   vertices `v_i`: Lambert's formula
//!   `F = (1/2π) Σ_i β_i n·Γ_i`, `R_i = v_i − x`,
//!   `β_i = ∠(R_i, R_{i+1}) = atan2(|R_i × R_{i+1}|, R_i·R_{i+1})`,
//!   `Γ_i = (R_i × R_{i+1}) / |R_i × R_{i+1}|`. It equals `∫_P G(x, y) dA_y`
//!   provided all of P is in front of x (cosθx ≥ 0) and x is in front of P.
//!   [`point_polygon_ff`] therefore first returns 0 when x is not in front of
//!   P's plane, then clips P to x's closed front half-space (Sutherland–
//!   Hodgman against one plane) and takes |Σ| (a simple convex polygon in
//!   front of x gives terms of one orientation sign).
//! * Closed forms from Howell's catalog, used as test references:
//!   element to a parallel rectangle with a corner above it, element to a
//!   perpendicular rectangle with an edge on the element's line, directly
//!   opposed aligned rectangles, and perpendicular rectangles sharing an edge.

use std::f64::consts::PI;

use super::geom::{cross, dot, norm, sub, V3};

/// `G(x, y)` for points with unit normals `nx`, `ny`.
#[inline]
pub fn g_kernel(x: V3, nx: V3, y: V3, ny: V3) -> f64 {
    let d = sub(y, x);
    let r2 = dot(d, d);
    let cx = dot(nx, d);
    let cy = -dot(ny, d);
    if cx <= 0.0 || cy <= 0.0 || r2 == 0.0 {
        return 0.0;
    }
    cx * cy / (PI * r2 * r2)
}

/// Clips a convex polygon to the closed half-space `n·(y − p) ≥ 0`.
pub fn clip_to_front(poly: &[V3], p: V3, n: V3, out: &mut Vec<V3>) {
    out.clear();
    let k = poly.len();
    for i in 0..k {
        let a = poly[i];
        let b = poly[(i + 1) % k];
        let da = dot(n, sub(a, p));
        let db = dot(n, sub(b, p));
        if da >= 0.0 {
            out.push(a);
        }
        if (da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0) {
            let t = da / (da - db);
            out.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
    }
}

/// Lambert's sum for a polygon already known to lie in front of x, with x in
/// front of it. Returns the form factor (≥ 0).
#[inline]
pub fn lambert(x: V3, n: V3, poly: &[V3]) -> f64 {
    let k = poly.len();
    if k < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    let mut r0 = sub(poly[k - 1], x);
    for &v in poly {
        let r1 = sub(v, x);
        let c = cross(r0, r1);
        let s = norm(c);
        if s > 0.0 {
            let beta = s.atan2(dot(r0, r1));
            sum += beta * dot(n, c) / s;
        }
        r0 = r1;
    }
    (sum / (2.0 * PI)).abs()
}

/// Exact form factor from the differential area at x (normal `nx`) to the
/// planar convex polygon `poly` with unit front normal `npoly`.
pub fn point_polygon_ff(x: V3, nx: V3, poly: &[V3], npoly: V3) -> f64 {
    if dot(npoly, sub(x, poly[0])) <= 0.0 {
        return 0.0;
    }
    let mut clipped = Vec::with_capacity(poly.len() + 2);
    clip_to_front(poly, x, nx, &mut clipped);
    lambert(x, nx, &clipped)
}

/// Element at height h below a corner of a parallel a×b rectangle, facing it.
pub fn ff_element_parallel_rect(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let sx = (1.0 + x * x).sqrt();
    let sy = (1.0 + y * y).sqrt();
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// Element at distance c from the base line of a perpendicular a×b
/// rectangle (a along the line, starting opposite the element; b its height).
/// `F = (1/2π)[atan(a/c) − c/√(b²+c²) · atan(a/√(b²+c²))]`.
pub fn ff_element_perpendicular_rect(a: f64, b: f64, c: f64) -> f64 {
    let s = (b * b + c * c).sqrt();
    ((a / c).atan() - c / s * (a / s).atan()) / (2.0 * PI)
}

/// Directly opposed, aligned a×b rectangles at distance c (Howell C-11).
pub fn ff_parallel_rects(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (x2, y2) = (x * x, y * y);
    let ln = (((1.0 + x2) * (1.0 + y2)) / (1.0 + x2 + y2)).sqrt().ln();
    let t = x * (1.0 + y2).sqrt() * (x / (1.0 + y2).sqrt()).atan()
        + y * (1.0 + x2).sqrt() * (y / (1.0 + x2).sqrt()).atan()
        - x * x.atan()
        - y * y.atan();
    2.0 / (PI * x * y) * (ln + t)
}

/// Perpendicular rectangles sharing an edge of length l: from the w×l one
/// to the h×l one (Howell C-14).
pub fn ff_perpendicular_rects(l: f64, w: f64, h: f64) -> f64 {
    let (hh, ww) = (h / l, w / l);
    let (h2, w2) = (hh * hh, ww * ww);
    let s = (h2 + w2).sqrt();
    let a = ww * (1.0 / ww).atan() + hh * (1.0 / hh).atan() - s * (1.0 / s).atan();
    let l1 = ((1.0 + w2) * (1.0 + h2) / (1.0 + w2 + h2)).ln();
    let l2 = w2 * (w2 * (1.0 + w2 + h2) / ((1.0 + w2) * (w2 + h2))).ln();
    let l3 = h2 * (h2 * (1.0 + h2 + w2) / ((1.0 + h2) * (h2 + w2))).ln();
    (a + 0.25 * (l1 + l2 + l3)) / (PI * ww)
}
