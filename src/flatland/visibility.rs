//! Visibility between two nodes: an exact "nothing in the way" test, then a
//! fixed number of stratified jittered rays (the paper §7.3, after Hanrahan,
//! Salzman and Aupperle [11]: "casting a constant number of jittered rays
//! between two patches to estimate the fraction of visibility", used to
//! attenuate the quadrature result).
//!
//! **Where.** Only the part of each node where the kernel is nonzero takes
//! part: the receiver interval clipped to the front of the source's line, and
//! the source interval clipped to the front of the receiver's line (the
//! support of G is that product, see `kernel`). If either is empty the
//! fraction is 1 with no rays (the pair transports nothing anyway).
//!
//! **Exact test.** The clipped sub-segments' four endpoints span a convex
//! hull that contains every segment between them. If no *other* segment of
//! the scene meets the hull's interior (separating-axis test on the hull's
//! edge normals and the other segment's normal, with a tolerance of 1e-9 ×
//! the hull size, so segments that only touch its boundary — room walls at
//! shared corners — do not count), the fraction is exactly 1.0 and no ray is
//! cast. The receiver's and source's own segments can never block: a ray
//! leaves a straight segment at once.
//!
//! **Rays.** Otherwise `rays` rays: ray i joins `s_i = (i + ξ_i)/N` on one
//! interval to `t_{π(i)} = (π(i) + η_i)/N` on the other (stratified in both,
//! a seeded random permutation π pairing the strata, as a Latin hypercube),
//! and is blocked if it crosses another segment at ray parameter in
//! (1e-9, 1 − 1e-9). The fraction is unblocked / N.
//!
//! **Determinism.** The stream is seeded only from the run seed and the two
//! node keys (segment, level, index) (DESIGN, "Determinism"). The two keys
//! are put in a canonical order first, so V(p, q) = V(q, p) exactly
//! (reciprocity survives attenuation), and the result never depends on the
//! order of calls or on threads. `rays = 0` disables the ray test: occluders
//! are then ignored (fraction 1).

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::geom::{clip_front, cross, dot, lerp, ray_hits, sub, P2};
use super::scene::Scene;
use crate::hierarchy::{Interval, NodeKey};

/// The visibility estimator of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Visibility {
    /// Rays per partially occluded pair (0 ignores occluders).
    pub rays: usize,
    /// The run's seed.
    pub seed: u64,
}

/// A visible fraction and what it cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibilityEstimate {
    /// Fraction of unblocked rays, in [0, 1]; exactly 1 when nothing can block.
    pub fraction: f64,
    /// Rays cast (0 when the exact test decided).
    pub rays: usize,
}

const RAY_EPS: f64 = 1e-9;

impl Default for Visibility {
    /// 16 rays, seed 0.
    fn default() -> Self {
        Visibility { rays: 16, seed: 0 }
    }
}

impl Visibility {
    pub fn new(rays: usize, seed: u64) -> Visibility {
        Visibility { rays, seed }
    }

    /// The visible fraction between node `recv` and node `src` of `scene`.
    pub fn fraction(&self, scene: &Scene, recv: NodeKey, src: NodeKey) -> VisibilityEstimate {
        const ONE: VisibilityEstimate = VisibilityEstimate {
            fraction: 1.0,
            rays: 0,
        };
        if recv.tree == src.tree {
            return ONE;
        }
        let (rs, ss) = (recv.surface(), src.surface());
        let (a0, a1) = scene.ends(rs);
        let (b0, b1) = scene.ends(ss);
        let na = scene.segments[rs].normal();
        let nb = scene.segments[ss].normal();
        let tol = 1e-12 * (scene.segments[rs].length()).max(scene.segments[ss].length());
        let (s0, s1) = Interval::interval(recv);
        let (t0, t1) = Interval::interval(src);
        let Some(si) = clip_front(a0, a1, s0, s1, b0, nb, tol) else {
            return ONE;
        };
        let Some(ti) = clip_front(b0, b1, t0, t1, a0, na, tol) else {
            return ONE;
        };
        self.fraction_clipped(scene, recv, si, src, ti)
    }

    /// As [`Visibility::fraction`], for intervals already clipped to the
    /// kernel's support (`si` on the receiver, `ti` on the source). The keys
    /// still come from the nodes.
    pub(crate) fn fraction_clipped(
        &self,
        scene: &Scene,
        recv: NodeKey,
        si: (f64, f64),
        src: NodeKey,
        ti: (f64, f64),
    ) -> VisibilityEstimate {
        if self.rays == 0 || scene.segments.len() <= 2 {
            // Nothing else in the scene (or occluders ignored).
            return VisibilityEstimate {
                fraction: 1.0,
                rays: 0,
            };
        }
        let (rs, ss) = (recv.surface(), src.surface());
        let (a0, a1) = scene.ends(rs);
        let (b0, b1) = scene.ends(ss);
        let p = [lerp(a0, a1, si.0), lerp(a0, a1, si.1)];
        let q = [lerp(b0, b1, ti.0), lerp(b0, b1, ti.1)];
        let others = || {
            scene
                .segments
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != rs && i != ss)
                .map(|(_, s)| (s.from, s.to))
        };
        let mut hull_buf = [[0.0; 2]; 8];
        let hn = convex_hull([p[0], p[1], q[0], q[1]], &mut hull_buf);
        let hull = &hull_buf[..hn];
        if !others().any(|(c0, c1)| meets_interior(hull, c0, c1)) {
            return VisibilityEstimate {
                fraction: 1.0,
                rays: 0,
            };
        }
        let blockers: Vec<(P2, P2)> = others()
            .filter(|&(c0, c1)| meets_interior(hull, c0, c1))
            .collect();
        // Canonical order of the two keys: the stream and the sample layout
        // are those of (first, second).
        let swap = src < recv;
        let (k1, k2) = if swap { (src, recv) } else { (recv, src) };
        let (first, second) = if swap { (q, p) } else { (p, q) };
        let mut rng = Pcg64::seed_from_u64(stream_seed(self.seed, k1, k2));
        let n = self.rays;
        let mut perm: Vec<usize> = (0..n).collect();
        perm.shuffle(&mut rng);
        let mut visible = 0usize;
        for (i, &pi) in perm.iter().enumerate() {
            let u = (i as f64 + rng.gen::<f64>()) / n as f64;
            let v = (pi as f64 + rng.gen::<f64>()) / n as f64;
            let x = lerp(first[0], first[1], u);
            let y = lerp(second[0], second[1], v);
            if !blockers
                .iter()
                .any(|&(c0, c1)| ray_hits(x, y, c0, c1, RAY_EPS))
            {
                visible += 1;
            }
        }
        VisibilityEstimate {
            fraction: visible as f64 / n as f64,
            rays: n,
        }
    }
}

/// SplitMix64 finaliser.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of the ray stream of the (ordered) key pair.
fn stream_seed(seed: u64, a: NodeKey, b: NodeKey) -> u64 {
    let mut h = mix(seed);
    for v in [
        a.tree.raw() as u64,
        a.level as u64,
        a.index,
        b.tree.raw() as u64,
        b.level as u64,
        b.index,
    ] {
        h = mix(h ^ v);
    }
    h
}

/// Convex hull, counter-clockwise, of four points (monotone chain), written
/// to `out`; returns the vertex count (fewer than three when degenerate).
fn convex_hull(mut pts: [P2; 4], out: &mut [P2; 8]) -> usize {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let scale = pts
        .iter()
        .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()))
        .max(1e-300);
    let eps = 1e-14 * scale * scale;
    let mut len = 0usize;
    for pass in 0..2 {
        let start = len;
        for k in 0..4 {
            let p = if pass == 0 { pts[k] } else { pts[3 - k] };
            while len >= start + 2
                && cross(sub(out[len - 1], out[len - 2]), sub(p, out[len - 2])) <= eps
            {
                len -= 1;
            }
            out[len] = p;
            len += 1;
        }
        len -= 1;
    }
    len
}

/// Whether the segment `c0 c1` meets the interior of the convex polygon
/// `hull` (counter-clockwise), up to a tolerance of 1e-9 × the hull's size.
fn meets_interior(hull: &[P2], c0: P2, c1: P2) -> bool {
    if hull.len() < 3 {
        return false;
    }
    let size = hull
        .iter()
        .flat_map(|a| {
            hull.iter()
                .map(move |b| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
        })
        .fold(0.0f64, f64::max);
    let tol = 1e-9 * size;
    for i in 0..hull.len() {
        let a = hull[i];
        let b = hull[(i + 1) % hull.len()];
        let e = sub(b, a);
        let l = (e[0] * e[0] + e[1] * e[1]).sqrt();
        let out = [e[1] / l, -e[0] / l];
        if dot(out, sub(c0, a)) >= -tol && dot(out, sub(c1, a)) >= -tol {
            return false;
        }
    }
    let e = sub(c1, c0);
    let l = (e[0] * e[0] + e[1] * e[1]).sqrt();
    if l == 0.0 {
        return true;
    }
    let n = [-e[1] / l, e[0] / l];
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &h in hull {
        let d = dot(n, sub(h, c0));
        lo = lo.min(d);
        hi = hi.max(d);
    }
    !(lo >= -tol || hi <= tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_interior() {
        let mut buf = [[0.0; 2]; 8];
        let n = convex_hull([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], &mut buf);
        assert_eq!(n, 4);
        let h = &buf[..n];
        assert!(meets_interior(h, [0.5, -1.0], [0.5, 0.5]));
        assert!(!meets_interior(h, [1.0, 0.0], [2.0, 0.0]));
        assert!(!meets_interior(h, [0.0, 0.0], [0.0, 1.0]));
        assert!(!meets_interior(h, [2.0, 0.0], [0.0, 2.0]));
        assert!(meets_interior(h, [2.0, -1.0], [-1.0, 1.5]));
    }
}
