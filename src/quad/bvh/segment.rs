//! The segment BVH: built top-down by median split of quad centroids along
//! the widest axis; leaves hold up to 2 quads. A segment hits a quad iff it
//! crosses the quad's plane at a parameter t ∈ (ε, 1−ε) and the crossing
//! point lies inside the (convex) quad.
//!
//! The tree is stored flat, in depth-first order (an inner node's left child
//! follows it), and traversed with fixed stacks: a visibility query
//! allocates nothing.

use super::super::geom::{sub, Aabb, QuadGeom, V3};
use super::hit::{ray_hits_quad, segment_hits_quad, RayHit};

/// A node of the flattened tree: an inner node's left child is the next
/// node and its right child is `right`; a leaf (count > 0) holds
/// `items[start..start + count]`.
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    start: u32,
    count: u32,
    right: u32,
}

/// The traversal stacks' size. A traversal holds at most depth + 1 nodes
/// (each level leaves at most one sibling behind), and the median split's
/// depth is ceil(log2(quads / 2)) < 32 for u32-many quads.
const STACK: usize = 64;

/// The longest candidate list a segment is tested against one by one
/// (box, then quad) rather than through the hierarchy with the list as a
/// filter. On the office at its defaults, 128 took 12 % less CPU time than
/// 32 (medians of four interleaved runs, 9.6 s against 10.9 s).
const LINEAR_CANDIDATES: usize = 128;

/// The BVH of a list of quads.
#[derive(Debug, Clone)]
pub struct Bvh {
    quads: Vec<QuadGeom>,
    boxes: Vec<Aabb>,
    nodes: Vec<Node>,
    items: Vec<u32>,
}

impl Bvh {
    pub fn new(quads: &[QuadGeom]) -> Bvh {
        let boxes: Vec<Aabb> = quads.iter().map(|q| Aabb::of(&q.corners)).collect();
        let mut items: Vec<u32> = (0..quads.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * items.len());
        if !items.is_empty() {
            build(&boxes, &mut items, 0, &mut nodes);
        }
        Bvh {
            quads: quads.to_vec(),
            boxes,
            nodes,
            items,
        }
    }

    /// Bounding box of quad `i`.
    pub fn quad_box(&self, i: usize) -> &Aabb {
        &self.boxes[i]
    }

    /// A leaf's quads.
    fn leaf(&self, n: &Node) -> &[u32] {
        &self.items[n.start as usize..(n.start + n.count) as usize]
    }

    /// Appends to `out`, in ascending order, every quad whose bounding box
    /// overlaps `b` (grown by `tol`).
    pub fn overlapping(&self, b: &Aabb, tol: f64, out: &mut Vec<usize>) {
        let start = out.len();
        self.traverse(
            |bounds| bounds.overlaps(b, tol),
            |leaf| {
                out.extend(
                    leaf.iter()
                        .map(|&i| i as usize)
                        .filter(|&i| self.boxes[i].overlaps(b, tol)),
                );
                None::<()>
            },
        );
        out[start..].sort_unstable();
    }

    /// Depth first over the nodes whose bounds `enters` accepts, left child
    /// first, calling `leaf` on each leaf's quads until it returns a value.
    fn traverse<T>(
        &self,
        enters: impl Fn(&Aabb) -> bool,
        mut leaf: impl FnMut(&[u32]) -> Option<T>,
    ) -> Option<T> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut stack = [0u32; STACK];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let at = stack[top];
            let n = &self.nodes[at as usize];
            if !enters(&n.bounds) {
                continue;
            }
            if n.count > 0 {
                if let Some(found) = leaf(self.leaf(n)) {
                    return Some(found);
                }
            } else {
                stack[top] = n.right;
                stack[top + 1] = at + 1;
                top += 2;
            }
        }
        None
    }

    /// True when the segment x→y (ends excluded by a relative ε) crosses
    /// one of the quads `candidates` (ascending): tested one by one when the
    /// list is short (up to [`LINEAR_CANDIDATES`]), else through the
    /// hierarchy. `last` is a shadow cache for one pair's rays: tried first,
    /// it keeps the quad that blocks the segment (the rays of a pair are
    /// coherent, and one occluder often blocks many of them). The answer is
    /// the same with any `last` from the same `candidates`.
    pub fn segment_blocked_among(
        &self,
        x: V3,
        y: V3,
        candidates: &[usize],
        last: &mut LastBlocker,
    ) -> bool {
        self.blocked_with_hint(
            x,
            y,
            |_| true,
            last,
            |d, inv| {
                if candidates.len() <= LINEAR_CANDIDATES {
                    candidates
                        .iter()
                        .copied()
                        .find(|&i| self.blocks(i, x, d, inv))
                } else {
                    self.first_blocker(x, d, inv, [usize::MAX; 2], Some(candidates))
                }
            },
        )
    }

    /// True when the segment x→y (ends excluded by a relative ε) crosses a
    /// quad not in `exclude`, with the shadow cache `last` (see
    /// [`Bvh::segment_blocked_among`]).
    pub fn segment_blocked(
        &self,
        x: V3,
        y: V3,
        exclude: [usize; 2],
        last: &mut LastBlocker,
    ) -> bool {
        self.blocked_with_hint(
            x,
            y,
            |i| !exclude.contains(&i),
            last,
            |d, inv| self.first_blocker(x, d, inv, exclude, None),
        )
    }

    /// Whether the segment x→y is blocked: by `last` if it may (`usable`)
    /// and does, else by what `search(d, 1/d)` finds, which `last` keeps.
    fn blocked_with_hint(
        &self,
        x: V3,
        y: V3,
        usable: impl Fn(usize) -> bool,
        last: &mut LastBlocker,
        search: impl FnOnce(V3, V3) -> Option<usize>,
    ) -> bool {
        let d = sub(y, x);
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        if let Some(i) = last.0.map(|i| i as usize) {
            if usable(i) && self.blocks(i, x, d, inv) {
                return true;
            }
        }
        let hit = search(d, inv);
        if let Some(i) = hit {
            last.0 = Some(i as u32);
        }
        hit.is_some()
    }

    /// Whether quad `i` blocks the segment x + t·d (its box first).
    fn blocks(&self, i: usize, x: V3, d: V3, inv: V3) -> bool {
        slab(&self.boxes[i], x, inv) && segment_hits_quad(&self.quads[i], x, d)
    }

    /// The first quad found (in traversal order) that blocks the segment
    /// x + t·d, not in `exclude` and, with `only`, in that ascending list.
    fn first_blocker(
        &self,
        x: V3,
        d: V3,
        inv: V3,
        exclude: [usize; 2],
        only: Option<&[usize]>,
    ) -> Option<usize> {
        self.traverse(
            |bounds| slab(bounds, x, inv),
            |leaf| {
                leaf.iter().map(|&i| i as usize).find(|&i| {
                    !exclude.contains(&i)
                        && only.is_none_or(|o| o.binary_search(&i).is_ok())
                        && segment_hits_quad(&self.quads[i], x, d)
                })
            },
        )
    }
}

/// The quad that blocked the last blocked segment of a run of coherent
/// segments (one pair's rays), tried first on the next: Haines and
/// Greenberg's shadow cache. Starts empty.
#[derive(Debug, Clone, Copy, Default)]
pub struct LastBlocker(Option<u32>);

/// Appends the subtree over `items` (whose first item is `items_at` in the
/// final item order) to `nodes`, depth first, and returns its index.
fn build(boxes: &[Aabb], items: &mut [u32], items_at: u32, nodes: &mut Vec<Node>) -> u32 {
    let mut bounds = Aabb::empty();
    for &i in items.iter() {
        bounds = bounds.union(&boxes[i as usize]);
    }
    let at = nodes.len() as u32;
    if items.len() <= 2 {
        nodes.push(Node {
            bounds,
            start: items_at,
            count: items.len() as u32,
            right: 0,
        });
        return at;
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
    nodes.push(Node {
        bounds,
        start: 0,
        count: 0,
        right: 0,
    });
    let mid = items.len() / 2;
    let (l, r) = items.split_at_mut(mid);
    build(boxes, l, items_at, nodes);
    let right = build(boxes, r, items_at + mid as u32, nodes);
    nodes[at as usize].right = right;
    at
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
        let root = self.nodes.first()?;
        let inv = [1.0 / dir[0], 1.0 / dir[1], 1.0 / dir[2]];
        let mut best: Option<RayHit> = None;
        let mut t_best = f64::INFINITY;
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut top = 0usize;
        if let Some(t0) = ray_slab(&root.bounds, origin, inv, t_best) {
            stack[0] = (0, t0);
            top = 1;
        }
        while top > 0 {
            top -= 1;
            let (at, t_enter) = stack[top];
            if t_enter > t_best {
                continue;
            }
            let n = &self.nodes[at as usize];
            if n.count > 0 {
                for &i in self.leaf(n) {
                    let i = i as usize;
                    let Some((t, front)) = ray_hits_quad(&self.quads[i], origin, dir, t_min) else {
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
                continue;
            }
            let (left, right) = (at + 1, n.right);
            let l = ray_slab(&self.nodes[left as usize].bounds, origin, inv, t_best);
            let r = ray_slab(&self.nodes[right as usize].bounds, origin, inv, t_best);
            // Push the farther child first so the nearer one is popped first.
            let mut push = |node: u32, t: f64| {
                stack[top] = (node, t);
                top += 1;
            };
            match (l, r) {
                (Some(tl), Some(tr)) if tl <= tr => {
                    push(right, tr);
                    push(left, tl);
                }
                (Some(tl), Some(tr)) => {
                    push(left, tl);
                    push(right, tr);
                }
                (Some(tl), None) => push(left, tl),
                (None, Some(tr)) => push(right, tr),
                (None, None) => {}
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
