//! The segment BVH: built top-down by median split of quad centroids along
//! the widest axis; leaves hold up to 2 quads. A segment hits a quad iff it
//! crosses the quad's plane at a parameter t ∈ (ε, 1−ε) and the crossing
//! point lies inside the (convex) quad.

use super::super::geom::{sub, Aabb, QuadGeom, V3};
use super::hit::{ray_hits_quad, segment_hits_quad, RayHit};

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

    /// Appends to `out`, in ascending order, every quad whose bounding box
    /// overlaps `b` (grown by `tol`).
    pub fn overlapping(&self, b: &Aabb, tol: f64, out: &mut Vec<usize>) {
        let start = out.len();
        let Some(root) = &self.root else {
            return;
        };
        let mut stack: Vec<&Node> = Vec::with_capacity(64);
        stack.push(root);
        while let Some(n) = stack.pop() {
            if !n.bounds().overlaps(b, tol) {
                continue;
            }
            match n {
                Node::Leaf { items, .. } => out.extend(
                    items
                        .iter()
                        .map(|&i| i as usize)
                        .filter(|&i| self.boxes[i].overlaps(b, tol)),
                ),
                Node::Inner { left, right, .. } => {
                    stack.push(left);
                    stack.push(right);
                }
            }
        }
        out[start..].sort_unstable();
    }

    /// True when the segment x→y crosses one of the quads `candidates`
    /// (ascending): tested one by one when the list is short, else through
    /// the hierarchy.
    pub fn segment_blocked_among(&self, x: V3, y: V3, candidates: &[usize]) -> bool {
        if candidates.len() <= 32 {
            self.segment_blocked_by(x, y, candidates)
        } else {
            self.segment_blocked(x, y, [usize::MAX; 2], Some(candidates))
        }
    }

    /// True when the segment x→y (ends excluded by a relative ε) crosses
    /// one of the quads `candidates` (tested one by one: for short lists).
    pub fn segment_blocked_by(&self, x: V3, y: V3, candidates: &[usize]) -> bool {
        let d = sub(y, x);
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        candidates
            .iter()
            .any(|&i| slab(&self.boxes[i], x, inv) && segment_hits_quad(&self.quads[i], x, d))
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
        let mut stack: Vec<&Node> = Vec::with_capacity(64);
        stack.push(root);
        while let Some(n) = stack.pop() {
            if !slab(n.bounds(), x, inv) {
                continue;
            }
            match n {
                Node::Leaf { items, .. } => {
                    for &i in items {
                        let i = i as usize;
                        if exclude.contains(&i)
                            || only.is_some_and(|o| o.binary_search(&i).is_err())
                        {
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

impl Bvh {
    /// The closest quad hit by the ray `origin + t·dir`, `t ∈ (t_min, ∞)`,
    /// seen from either side. Equal `t` is broken by the lower quad index,
    /// so the answer does not depend on traversal order. Edges are closed
    /// (a relative 1e-9 of the edge length), so rays through the shared edge
    /// of two quads never fall through a crack.
    pub fn closest_hit(&self, origin: V3, dir: V3, t_min: f64) -> Option<RayHit> {
        let root = self.root.as_ref()?;
        let inv = [1.0 / dir[0], 1.0 / dir[1], 1.0 / dir[2]];
        let mut best: Option<RayHit> = None;
        let mut t_best = f64::INFINITY;
        // A fixed stack: it holds at most depth + 1 nodes (each level leaves
        // at most one sibling behind), and the median split's depth is
        // ceil(log2(quads / 2)), so 64 cannot overflow.
        fn push<'a>(stack: &mut [(&'a Node, f64); 64], top: &mut usize, n: &'a Node, t: f64) {
            stack[*top] = (n, t);
            *top += 1;
        }
        let mut stack: [(&Node, f64); 64] = [(root, 0.0); 64];
        let mut top = 0usize;
        if let Some(t0) = ray_slab(root.bounds(), origin, inv, t_best) {
            push(&mut stack, &mut top, root, t0);
        }
        while top > 0 {
            top -= 1;
            let (n, t_enter) = stack[top];
            if t_enter > t_best {
                continue;
            }
            match n {
                Node::Leaf { items, .. } => {
                    for &i in items {
                        let i = i as usize;
                        let Some((t, front)) = ray_hits_quad(&self.quads[i], origin, dir, t_min)
                        else {
                            continue;
                        };
                        let better = match best {
                            None => true,
                            Some(b) => t < b.t || (t == b.t && i < b.quad),
                        };
                        if better {
                            best = Some(RayHit { quad: i, t, front });
                            t_best = t;
                        }
                    }
                }
                Node::Inner { left, right, .. } => {
                    let l = ray_slab(left.bounds(), origin, inv, t_best);
                    let r = ray_slab(right.bounds(), origin, inv, t_best);
                    // Push the farther child first so the nearer one is popped first.
                    match (l, r) {
                        (Some(tl), Some(tr)) if tl <= tr => {
                            push(&mut stack, &mut top, right, tr);
                            push(&mut stack, &mut top, left, tl);
                        }
                        (Some(tl), Some(tr)) => {
                            push(&mut stack, &mut top, left, tl);
                            push(&mut stack, &mut top, right, tr);
                        }
                        (Some(tl), None) => push(&mut stack, &mut top, left, tl),
                        (None, Some(tr)) => push(&mut stack, &mut top, right, tr),
                        (None, None) => {}
                    }
                }
            }
        }
        best
    }
}

/// Entry parameter of the ray `x + t·d`, `t ∈ [0, t_max]`, into a box
/// (slab test with `inv = 1/d`), or None when it misses. Boxes are padded
/// by a relative 1e-9 so that flat boxes (one quad) are never missed.
fn ray_slab(b: &Aabb, x: V3, inv: V3, t_max: f64) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, t_max);
    for k in 0..3 {
        let pad = 1e-9 * (b.hi[k] - b.lo[k]).abs().max(1e-300) + 1e-12;
        let mut a = (b.lo[k] - pad - x[k]) * inv[k];
        let mut c = (b.hi[k] + pad - x[k]) * inv[k];
        if a.is_nan() || c.is_nan() {
            continue;
        }
        if a > c {
            std::mem::swap(&mut a, &mut c);
        }
        t0 = t0.max(a);
        t1 = t1.min(c);
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}
