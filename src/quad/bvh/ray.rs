//! The primary-ray BVH of the renderer.

use super::super::geom::{cross, dot, sub, Aabb, QuadGeom, V3};
use super::hit::RayHit;

/// A BVH for primary rays: binned surface-area-heuristic splits, a flat
/// node array, padded boxes and per-quad edge planes precomputed, so that a
/// ray costs a few box tests and dot products. [`RayBvh::closest_hit`] has
/// the same contract as [`Bvh::closest_hit`](super::Bvh::closest_hit).
#[derive(Debug, Clone)]
pub struct RayBvh {
    nodes: Vec<FlatNode>,
    items: Vec<u32>,
    quads: Vec<RayQuad>,
}

/// A node: an inner node's left child follows it, its right child is at
/// `start`; a leaf holds `items[start..start + count]`.
#[derive(Debug, Clone, Copy)]
struct FlatNode {
    lo: V3,
    hi: V3,
    start: u32,
    count: u32,
}

/// A quad as a plane and four inward edge planes within it: the crossing
/// point p is inside iff `m_i·p ≥ off_i` for every edge i, with
/// `m_i = n × e_i` and `off_i = m_i·a_i − 1e-9 |e_i|²` (the closed-edge
/// tolerance of [`ray_hits_quad`](super::ray_hits_quad)).
#[derive(Debug, Clone, Copy)]
struct RayQuad {
    c0: V3,
    n: V3,
    m: [V3; 4],
    off: [f64; 4],
}

impl RayQuad {
    fn new(q: &QuadGeom) -> RayQuad {
        let n = q.normal;
        let mut m = [[0.0; 3]; 4];
        let mut off = [0.0; 4];
        for i in 0..4 {
            let a = q.corners[i];
            let e = sub(q.corners[(i + 1) % 4], a);
            m[i] = cross(n, e);
            off[i] = dot(m[i], a) - 1e-9 * dot(e, e);
        }
        RayQuad {
            c0: q.corners[0],
            n,
            m,
            off,
        }
    }

    #[inline]
    fn hit(&self, x: V3, d: V3, t_min: f64) -> Option<(f64, bool)> {
        let denom = dot(self.n, d);
        if denom == 0.0 || !denom.is_finite() {
            return None;
        }
        let t = dot(self.n, sub(self.c0, x)) / denom;
        if t.is_nan() || t <= t_min {
            return None;
        }
        let p = [x[0] + t * d[0], x[1] + t * d[1], x[2] + t * d[2]];
        let inside = (0..4).all(|i| dot(self.m[i], p) >= self.off[i]);
        inside.then_some((t, denom < 0.0))
    }
}

/// Quads per leaf at most, SAH bins, and the depth after which splits
/// become median splits (so a 64-entry traversal stack always suffices).
const LEAF_SIZE: usize = 2;
const BINS: usize = 32;
const SAH_DEPTH: usize = 32;

fn half_area(lo: V3, hi: V3) -> f64 {
    let e = sub(hi, lo);
    if e.iter().any(|x| *x < 0.0) {
        return 0.0;
    }
    e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
}

impl RayBvh {
    pub fn new(quads: &[QuadGeom]) -> RayBvh {
        let boxes: Vec<Aabb> = quads
            .iter()
            .map(|q| {
                let mut b = Aabb::of(&q.corners);
                for k in 0..3 {
                    let pad = 1e-9 * (b.hi[k] - b.lo[k]).abs() + 1e-12;
                    b.lo[k] -= pad;
                    b.hi[k] += pad;
                }
                b
            })
            .collect();
        let mut items: Vec<u32> = (0..quads.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * quads.len() / LEAF_SIZE + 1);
        if !items.is_empty() {
            build_flat(&boxes, &mut items, 0, 0, &mut nodes);
        }
        RayBvh {
            nodes,
            items,
            quads: quads.iter().map(RayQuad::new).collect(),
        }
    }

    /// The closest quad hit by `origin + t·dir`, `t ∈ (t_min, ∞)`, from
    /// either side; equal `t` goes to the lower quad index.
    pub fn closest_hit(&self, origin: V3, dir: V3, t_min: f64) -> Option<RayHit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = [1.0 / dir[0], 1.0 / dir[1], 1.0 / dir[2]];
        let mut best: Option<RayHit> = None;
        let mut t_best = f64::INFINITY;
        let mut stack = [(0u32, 0.0f64); 64];
        let mut top = 0;
        if let Some(t) = self.enter(0, origin, inv, t_best) {
            stack[0] = (0, t);
            top = 1;
        }
        while top > 0 {
            top -= 1;
            let (ni, t_enter) = stack[top];
            if t_enter > t_best {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.count > 0 {
                for &i in &self.items[n.start as usize..(n.start + n.count) as usize] {
                    if let Some((t, front)) = self.quads[i as usize].hit(origin, dir, t_min) {
                        let i = i as usize;
                        if t < t_best || (t == t_best && best.is_some_and(|b| i < b.quad)) {
                            best = Some(RayHit { quad: i, t, front });
                            t_best = t;
                        }
                    }
                }
                continue;
            }
            let (l, r) = (ni + 1, n.start);
            let tl = self.enter(l, origin, inv, t_best);
            let tr = self.enter(r, origin, inv, t_best);
            match (tl, tr) {
                (Some(a), Some(b)) if a <= b => {
                    stack[top] = (r, b);
                    stack[top + 1] = (l, a);
                    top += 2;
                }
                (Some(a), Some(b)) => {
                    stack[top] = (l, a);
                    stack[top + 1] = (r, b);
                    top += 2;
                }
                (Some(a), None) => {
                    stack[top] = (l, a);
                    top += 1;
                }
                (None, Some(b)) => {
                    stack[top] = (r, b);
                    top += 1;
                }
                (None, None) => {}
            }
        }
        best
    }

    /// Entry parameter of the ray into node `i`'s box within `[0, t_max]`.
    /// `f64::min`/`max` drop the NaN of a zero direction component on a
    /// slab boundary, which keeps the box (conservative).
    #[inline]
    fn enter(&self, i: u32, x: V3, inv: V3, t_max: f64) -> Option<f64> {
        let n = &self.nodes[i as usize];
        let (mut t0, mut t1) = (0.0f64, t_max);
        for k in 0..3 {
            let a = (n.lo[k] - x[k]) * inv[k];
            let b = (n.hi[k] - x[k]) * inv[k];
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        (t0 <= t1).then_some(t0)
    }

    /// The per-quad test the BVH uses, for checking the traversal against
    /// brute force.
    pub fn quad_hit(&self, quad: usize, origin: V3, dir: V3, t_min: f64) -> Option<(f64, bool)> {
        self.quads[quad].hit(origin, dir, t_min)
    }
}

/// Appends the subtree over `items` (which start at `offset` in the item
/// array) to `nodes`, depth-first: a left child right after its parent.
fn build_flat(
    boxes: &[Aabb],
    items: &mut [u32],
    offset: usize,
    depth: usize,
    nodes: &mut Vec<FlatNode>,
) {
    let mut bounds = Aabb::empty();
    let mut cent = Aabb::empty();
    for &i in items.iter() {
        let b = &boxes[i as usize];
        bounds = bounds.union(b);
        cent.grow(b.centre());
    }
    let me = nodes.len();
    nodes.push(FlatNode {
        lo: bounds.lo,
        hi: bounds.hi,
        start: offset as u32,
        count: items.len() as u32,
    });
    if items.len() <= LEAF_SIZE {
        return;
    }
    let ext = sub(cent.hi, cent.lo);
    let axis = (0..3)
        .max_by(|&a, &b| ext[a].total_cmp(&ext[b]))
        .unwrap_or(0);
    let key = |i: u32, k: usize| boxes[i as usize].centre()[k];
    let mut sah_mid = None;
    if depth < SAH_DEPTH && ext[axis] > 0.0 {
        // Binned SAH over every axis with a non-zero centroid extent.
        let mut best = (f64::INFINITY, 0usize, 0usize);
        for (k, &ek) in ext.iter().enumerate() {
            if ek <= 0.0 {
                continue;
            }
            let bin_of =
                |i: u32| (((key(i, k) - cent.lo[k]) / ek * BINS as f64) as usize).min(BINS - 1);
            let mut bb = [Aabb::empty(); BINS];
            let mut cnt = [0usize; BINS];
            for &i in items.iter() {
                let b = bin_of(i);
                bb[b] = bb[b].union(&boxes[i as usize]);
                cnt[b] += 1;
            }
            let mut right_area = [0.0; BINS];
            let mut acc = Aabb::empty();
            for b in (1..BINS).rev() {
                acc = acc.union(&bb[b]);
                right_area[b] = half_area(acc.lo, acc.hi);
            }
            let (mut left, mut nl) = (Aabb::empty(), 0usize);
            for b in 0..BINS - 1 {
                left = left.union(&bb[b]);
                nl += cnt[b];
                let nr = items.len() - nl;
                if nl == 0 || nr == 0 {
                    continue;
                }
                let cost = half_area(left.lo, left.hi) * nl as f64 + right_area[b + 1] * nr as f64;
                if cost < best.0 {
                    best = (cost, k, b);
                }
            }
        }
        if best.0.is_finite() {
            let (_, k, b) = best;
            let bin_of =
                |i: u32| (((key(i, k) - cent.lo[k]) / ext[k] * BINS as f64) as usize).min(BINS - 1);
            items.sort_by(|&x, &y| {
                bin_of(x)
                    .cmp(&bin_of(y))
                    .then(key(x, k).total_cmp(&key(y, k)))
                    .then(x.cmp(&y))
            });
            sah_mid = items.iter().position(|&i| bin_of(i) > b);
        }
    }
    let mid = match sah_mid {
        Some(m) if m > 0 && m < items.len() => m,
        _ => {
            // Median split along the widest centroid axis.
            items.sort_by(|&x, &y| key(x, axis).total_cmp(&key(y, axis)).then(x.cmp(&y)));
            items.len() / 2
        }
    };
    let (l, r) = items.split_at_mut(mid);
    build_flat(boxes, l, offset, depth + 1, nodes);
    let right = nodes.len() as u32;
    build_flat(boxes, r, offset + mid, depth + 1, nodes);
    nodes[me].start = right;
    nodes[me].count = 0;
}
