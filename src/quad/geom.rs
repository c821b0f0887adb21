//! The bilinear quad parameterisation and convex-polygon distances. The
//! vector arithmetic is [`crate::vector`]'s, re-exported here for the 3D
//! modules.
//!
//! A quad with corners c0 c1 c2 c3 maps the parameter square bilinearly,
//! `x(u,v) = (1−u)(1−v) c0 + u(1−v) c1 + uv c2 + (1−u)v c3`, so c0 is at
//! (0,0), c1 at (1,0), c2 at (1,1), c3 at (0,1). Its front normal is
//! `normalize((c1−c0)×(c3−c0))` and its Jacobian `J(u,v) = |∂x/∂u × ∂x/∂v|`
//! (constant only for parallelograms). Because x is linear in v for fixed u
//! (and vice versa), the image of a parameter box `[u0,u1]×[v0,v1]` is the
//! planar convex quadrilateral with corners `x(u0,v0), x(u1,v0), x(u1,v1),
//! x(u0,v1)`: straight edges, so the exact point-to-polygon form factor
//! applies to it.

pub use crate::vector::{add, cross, dot, lerp, norm, normalize, scale, sub, V3};

/// The bilinear geometry of one planar quad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadGeom {
    pub corners: [V3; 4],
    pub normal: V3,
}

impl QuadGeom {
    pub fn new(corners: [V3; 4]) -> QuadGeom {
        let [c0, c1, _, c3] = corners;
        QuadGeom {
            corners,
            normal: normalize(cross(sub(c1, c0), sub(c3, c0))),
        }
    }

    /// `x(u, v)`.
    #[inline]
    pub fn point(&self, p: [f64; 2]) -> V3 {
        let [c0, c1, c2, c3] = self.corners;
        let (u, v) = (p[0], p[1]);
        let a = lerp(c0, c1, u);
        let b = lerp(c3, c2, u);
        lerp(a, b, v)
    }

    /// `(∂x/∂u, ∂x/∂v)`.
    #[inline]
    pub fn tangents(&self, p: [f64; 2]) -> (V3, V3) {
        let [c0, c1, c2, c3] = self.corners;
        let (u, v) = (p[0], p[1]);
        let du = lerp(sub(c1, c0), sub(c2, c3), v);
        let dv = lerp(sub(c3, c0), sub(c2, c1), u);
        (du, dv)
    }

    /// `J(u, v) = |∂x/∂u × ∂x/∂v|`.
    #[inline]
    pub fn jacobian(&self, p: [f64; 2]) -> f64 {
        let (du, dv) = self.tangents(p);
        norm(cross(du, dv))
    }

    /// Physical area `∫ J du dv` (exact: J is affine in (u, v) on a planar quad,
    /// so the 2×2 Gauss rule would do; the diagonal formula is exact).
    pub fn area(&self) -> f64 {
        let [c0, c1, c2, c3] = self.corners;
        0.5 * norm(cross(sub(c2, c0), sub(c3, c1)))
    }

    /// The image polygon of the parameter box `(lo, w)`.
    pub fn box_polygon(&self, lo: [f64; 2], w: f64) -> [V3; 4] {
        [
            self.point(lo),
            self.point([lo[0] + w, lo[1]]),
            self.point([lo[0] + w, lo[1] + w]),
            self.point([lo[0], lo[1] + w]),
        ]
    }

    /// Signed distance of `x` from the quad's plane (positive in front).
    #[inline]
    pub fn height(&self, x: V3) -> f64 {
        dot(self.normal, sub(x, self.corners[0]))
    }

    /// Parameters of the projection of `x` onto the plane (Newton on the
    /// bilinear map, least squares in the plane); may lie outside [0,1]².
    pub fn inverse(&self, x: V3) -> [f64; 2] {
        let mut p = [0.5, 0.5];
        for _ in 0..30 {
            let r = sub(x, self.point(p));
            let (a, b) = self.tangents(p);
            let (aa, ab, bb) = (dot(a, a), dot(a, b), dot(b, b));
            let (ra, rb) = (dot(r, a), dot(r, b));
            let det = aa * bb - ab * ab;
            if det.abs() < 1e-300 {
                break;
            }
            let du = (ra * bb - rb * ab) / det;
            let dv = (rb * aa - ra * ab) / det;
            p = [p[0] + du, p[1] + dv];
            if du.abs() + dv.abs() < 1e-15 {
                break;
            }
        }
        p
    }
}

/// Diameter of a polygon (largest vertex distance).
pub fn polygon_diameter(poly: &[V3]) -> f64 {
    let mut d = 0.0f64;
    for (i, &a) in poly.iter().enumerate() {
        for &b in &poly[i + 1..] {
            d = d.max(norm(sub(a, b)));
        }
    }
    d
}

/// Distance from `p` to the segment `ab`.
pub fn point_segment(p: V3, a: V3, b: V3) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm(sub(p, add(a, scale(ab, t))))
}

/// Distance between segments `p0p1` and `q0q1` (clamped closest points).
pub fn segment_segment(p0: V3, p1: V3, q0: V3, q1: V3) -> f64 {
    let (s, t) = segment_segment_params(p0, p1, q0, q1);
    norm(sub(
        add(p0, scale(sub(p1, p0), s)),
        add(q0, scale(sub(q1, q0), t)),
    ))
}

/// Parameters `(s, t)` in [0, 1] of the closest points of segments `p0p1`
/// and `q0q1` (one such pair when the segments are parallel; 0 on a
/// degenerate segment).
pub fn segment_segment_params(p0: V3, p1: V3, q0: V3, q1: V3) -> (f64, f64) {
    let d1 = sub(p1, p0);
    let d2 = sub(q1, q0);
    let r = sub(p0, q0);
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    let tiny = 1e-300;
    if a <= tiny && e <= tiny {
        return (0.0, 0.0);
    }
    if a <= tiny {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = dot(d1, r);
    if e <= tiny {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = dot(d1, d2);
    let denom = a * e - b * b;
    let s = if denom > 1e-14 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let t = (b * s + f) / e;
    if t < 0.0 {
        ((-c / a).clamp(0.0, 1.0), 0.0)
    } else if t > 1.0 {
        (((b - c) / a).clamp(0.0, 1.0), 1.0)
    } else {
        (s, t)
    }
}

/// Distance from `p` to a planar convex polygon (vertices in order).
pub fn point_polygon(p: V3, poly: &[V3]) -> f64 {
    point_polygon_normal(p, poly, normal_or_zero(poly))
}

/// [`polygon_normal`] of a polygon with 3 or more vertices, else zero: the
/// normal [`point_polygon`] uses.
pub fn polygon_normal_or_zero(poly: &[V3]) -> V3 {
    normal_or_zero(poly)
}

/// [`polygon_normal`] of a polygon with 3 or more vertices, else zero.
fn normal_or_zero(poly: &[V3]) -> V3 {
    if poly.len() >= 3 {
        polygon_normal(poly)
    } else {
        [0.0; 3]
    }
}

/// [`point_polygon`] with the polygon's normal ([`polygon_normal_or_zero`])
/// given.
pub fn point_polygon_normal(p: V3, poly: &[V3], normal: V3) -> f64 {
    let n = poly.len();
    if n == 0 {
        return f64::INFINITY;
    }
    if n >= 3 && norm(normal) > 0.0 {
        // Inside test on the projection: all edge crosses agree with the normal.
        let inside = (0..n).all(|i| {
            let a = poly[i];
            let b = poly[(i + 1) % n];
            dot(cross(sub(b, a), sub(p, a)), normal) >= 0.0
        });
        if inside {
            return dot(sub(p, poly[0]), normal).abs();
        }
    }
    (0..n)
        .map(|i| point_segment(p, poly[i], poly[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Newell's unit normal of a polygon (zero for a degenerate one).
pub fn polygon_normal(poly: &[V3]) -> V3 {
    let n = poly.len();
    let mut s = [0.0; 3];
    for i in 0..n {
        s = add(s, cross(poly[i], poly[(i + 1) % n]));
    }
    normalize(s)
}

/// Distance between two planar convex polygons that do not pierce each
/// other: the minimum over vertex–polygon and edge–edge distances.
pub fn polygon_polygon(a: &[V3], b: &[V3]) -> f64 {
    let (na, nb) = (normal_or_zero(a), normal_or_zero(b));
    let mut d = f64::INFINITY;
    for &p in a {
        d = d.min(point_polygon_normal(p, b, nb));
    }
    for &p in b {
        d = d.min(point_polygon_normal(p, a, na));
    }
    for i in 0..a.len() {
        for j in 0..b.len() {
            d = d.min(segment_segment(
                a[i],
                a[(i + 1) % a.len()],
                b[j],
                b[(j + 1) % b.len()],
            ));
        }
    }
    d
}

/// Distance from segment `pq` to a planar convex polygon.
pub fn segment_polygon(p: V3, q: V3, poly: &[V3]) -> f64 {
    polygon_polygon(&[p, q], poly)
}

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub lo: V3,
    pub hi: V3,
}

impl Aabb {
    pub fn empty() -> Aabb {
        Aabb {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        }
    }
    pub fn of(points: &[V3]) -> Aabb {
        let mut b = Aabb::empty();
        for &p in points {
            b.grow(p);
        }
        b
    }
    pub fn grow(&mut self, p: V3) {
        for (k, &x) in p.iter().enumerate() {
            self.lo[k] = self.lo[k].min(x);
            self.hi[k] = self.hi[k].max(x);
        }
    }
    pub fn union(&self, o: &Aabb) -> Aabb {
        let mut b = *self;
        b.grow(o.lo);
        b.grow(o.hi);
        b
    }
    /// Overlap with a margin `tol` (closed boxes).
    pub fn overlaps(&self, o: &Aabb, tol: f64) -> bool {
        (0..3).all(|k| self.lo[k] <= o.hi[k] + tol && o.lo[k] <= self.hi[k] + tol)
    }
    pub fn centre(&self) -> V3 {
        scale(add(self.lo, self.hi), 0.5)
    }
}
