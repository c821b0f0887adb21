//! Visibility between two nodes (patches): exact when no quad can block,
//! otherwise a fixed number of jittered stratified rays.
//!
//! **Exact test (conservative).** Every segment between the two patches lies
//! in the convex hull H of their 8 corners. A third quad B cannot cut such a
//! segment if (a) B's bounding box misses H's bounding box, or (b) all of H
//! lies on one closed side of B's plane, or (c) B lies entirely behind the
//! receiver's or the source's plane (segments that carry transport have both
//! ends in front of both planes). Then the fraction is exactly 1 and no ray is
//! cast — a convex room is always exact.
//!
//! **Estimator.** Otherwise `rays` rays (a k×k stratified grid on the receiver
//! box, paired with a randomly permuted k×k grid on the source box, each
//! point jittered in its stratum). The generator is seeded only from (run
//! seed, receiver key, source key) through SplitMix64, so the fraction does
//! not depend on call order or thread count. The oracle uses this
//! fraction; the link quadrature uses it only where it cannot sample
//! visibility per kernel sample (`quad::quadrature`, "Partial visibility").

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::bvh::{Bvh, LastBlocker};
use super::geom::{dot, sub, Aabb, QuadGeom, V3};
use crate::hierarchy::{Domain, NodeKey, Square, Visibility};

/// SplitMix64 finaliser.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A node key's hash: of its tree id (the surface index for a surface
/// node), level and index.
fn key_hash(k: NodeKey) -> u64 {
    mix(mix(k.tree.raw() as u64) ^ mix((k.level as u64) << 56 ^ k.index))
}

/// The seed of a pair's ray stream.
pub fn pair_seed(seed: u64, recv: NodeKey, src: NodeKey) -> u64 {
    mix(mix(seed) ^ key_hash(recv).rotate_left(17) ^ key_hash(src))
}

/// Quads (other than the pair's own) that may block a segment between the
/// two patches, in ascending order; empty means visibility is exactly 1.
pub fn potential_blockers(
    quads: &[QuadGeom],
    bvh: &Bvh,
    recv_surface: usize,
    recv_poly: &[V3; 4],
    src_surface: usize,
    src_poly: &[V3; 4],
) -> Vec<usize> {
    let mut hull = [[0.0; 3]; 8];
    hull[..4].copy_from_slice(recv_poly);
    hull[4..].copy_from_slice(src_poly);
    let hb = Aabb::of(&hull);
    let scale = (0..3)
        .map(|k| hb.hi[k] - hb.lo[k])
        .fold(0.0, f64::max)
        .max(1e-300);
    let tol = 1e-9 * scale;
    let (nr, ns) = (&quads[recv_surface], &quads[src_surface]);
    let mut near = Vec::new();
    bvh.overlapping(&hb, tol, &mut near);
    let mut out = Vec::new();
    for i in near {
        let q = &quads[i];
        if i == recv_surface || i == src_surface {
            continue;
        }
        let side = hull.map(|p| q.height(p));
        if side.iter().all(|&h| h >= -tol) || side.iter().all(|&h| h <= tol) {
            continue;
        }
        let behind = |plane: &QuadGeom, poly: &[V3]| {
            poly.iter()
                .all(|&c| dot(plane.normal, sub(c, plane.corners[0])) <= tol)
        };
        if behind(nr, &q.corners) || behind(ns, &q.corners) {
            continue;
        }
        out.push(i);
    }
    out
}

/// The jittered-ray estimate between two node boxes.
#[allow(clippy::too_many_arguments)]
pub fn estimate(
    quads: &[QuadGeom],
    bvh: &Bvh,
    seed: u64,
    rays: usize,
    recv: NodeKey,
    src: NodeKey,
    blockers: &[usize],
) -> Visibility {
    if blockers.is_empty() {
        return Visibility {
            fraction: 1.0,
            rays: 0,
            exact: true,
        };
    }
    let k = ((rays as f64).sqrt().ceil() as usize).max(1);
    let n = k * k;
    let mut rng = Pcg64::seed_from_u64(pair_seed(seed, recv, src));
    let mut perm: Vec<usize> = (0..n).collect();
    perm.shuffle(&mut rng);
    let (rs, ss) = (recv.surface(), src.surface());
    let (lr, wr) = Square::param_box(recv);
    let (ls, ws) = Square::param_box(src);
    let mut clear = 0usize;
    let mut last = LastBlocker::default();
    for (i, &pi) in perm.iter().enumerate() {
        let (a, b) = ((i % k) as f64, (i / k) as f64);
        let (c, d) = ((pi % k) as f64, (pi / k) as f64);
        let u = [
            lr[0] + wr * (a + rng.gen::<f64>()) / k as f64,
            lr[1] + wr * (b + rng.gen::<f64>()) / k as f64,
        ];
        let v = [
            ls[0] + ws * (c + rng.gen::<f64>()) / k as f64,
            ls[1] + ws * (d + rng.gen::<f64>()) / k as f64,
        ];
        let x = quads[rs].point(u);
        let y = quads[ss].point(v);
        if !bvh.segment_blocked_among(x, y, blockers, &mut last) {
            clear += 1;
        }
    }
    Visibility {
        fraction: clear as f64 / n as f64,
        rays: n as u64,
        exact: false,
    }
}
