//! A small bounding-volume hierarchy over the scene's quads, for segment
//! queries: does the open segment x→y cross any quad other than the two
//! excluded ones?
//!
//! Built top-down by median split of quad centroids along the widest axis;
//! leaves hold up to 2 quads. A segment hits a quad iff it crosses the quad's
//! plane at a parameter t ∈ (ε, 1−ε) and the crossing point lies inside the
//! (convex) quad.

use super::geom::{cross, dot, sub, Aabb, QuadGeom, V3};

#[derive(Debug, Clone)]
enum Node {
    Leaf {
        bounds: Aabb,
        items: Vec<u32>,
    },
    Inner {
        bounds: Aabb,
        left: Box<Node>,
        right: Box<Node>,
    },
}

impl Node {
    fn bounds(&self) -> &Aabb {
        match self {
            Node::Leaf { bounds, .. } | Node::Inner { bounds, .. } => bounds,
        }
    }
}

/// The BVH of a list of quads.
#[derive(Debug, Clone)]
pub struct Bvh {
    quads: Vec<QuadGeom>,
    boxes: Vec<Aabb>,
    root: Option<Node>,
}

impl Bvh {
    pub fn new(quads: &[QuadGeom]) -> Bvh {
        let boxes: Vec<Aabb> = quads.iter().map(|q| Aabb::of(&q.corners)).collect();
        let mut items: Vec<u32> = (0..quads.len() as u32).collect();
        let root = (!items.is_empty()).then(|| build(&boxes, &mut items));
        Bvh {
            quads: quads.to_vec(),
            boxes,
            root,
        }
    }

    /// Bounding box of quad `i`.
    pub fn quad_box(&self, i: usize) -> &Aabb {
        &self.boxes[i]
    }

    /// True when the segment x→y (ends excluded by a relative ε) crosses a
    /// quad not in `exclude`.
    pub fn segment_blocked(
        &self,
        x: V3,
        y: V3,
        exclude: [usize; 2],
        only: Option<&[usize]>,
    ) -> bool {
        let Some(root) = &self.root else {
            return false;
        };
        let d = sub(y, x);
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            if !slab(n.bounds(), x, inv) {
                continue;
            }
            match n {
                Node::Leaf { items, .. } => {
                    for &i in items {
                        let i = i as usize;
                        if exclude.contains(&i) || only.is_some_and(|o| !o.contains(&i)) {
                            continue;
                        }
                        if segment_hits_quad(&self.quads[i], x, d) {
                            return true;
                        }
                    }
                }
                Node::Inner { left, right, .. } => {
                    stack.push(left);
                    stack.push(right);
                }
            }
        }
        false
    }
}

fn build(boxes: &[Aabb], items: &mut [u32]) -> Node {
    let mut bounds = Aabb::empty();
    for &i in items.iter() {
        bounds = bounds.union(&boxes[i as usize]);
    }
    if items.len() <= 2 {
        return Node::Leaf {
            bounds,
            items: items.to_vec(),
        };
    }
    let ext = sub(bounds.hi, bounds.lo);
    let axis = (0..3)
        .max_by(|&a, &b| ext[a].total_cmp(&ext[b]))
        .unwrap_or(0);
    items.sort_by(|&a, &b| {
        boxes[a as usize].centre()[axis]
            .total_cmp(&boxes[b as usize].centre()[axis])
            .then(a.cmp(&b))
    });
    let mid = items.len() / 2;
    let (l, r) = items.split_at_mut(mid);
    Node::Inner {
        bounds,
        left: Box::new(build(boxes, l)),
        right: Box::new(build(boxes, r)),
    }
}

/// Segment x + t·d, t ∈ [0,1], against a box (slab test).
fn slab(b: &Aabb, x: V3, inv: V3) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let mut a = (b.lo[k] - x[k]) * inv[k];
        let mut c = (b.hi[k] - x[k]) * inv[k];
        if a.is_nan() || c.is_nan() {
            // Parallel ray on the slab boundary: keep it (conservative).
            continue;
        }
        if a > c {
            std::mem::swap(&mut a, &mut c);
        }
        t0 = t0.max(a);
        t1 = t1.min(c);
        if t0 > t1 * (1.0 + 1e-12) + 1e-12 {
            return false;
        }
    }
    true
}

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
