//! The 3D world's side of clustering ([`crate::hierarchy::cluster`]): node
//! bounds, the visibility of pairs with a cluster end, their isotropic
//! coefficients and the surfaces' power moments.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::bvh::LastBlocker;
use super::geom::{dot, norm, sub, Aabb, V3};
use super::visibility::pair_seed;
use super::QuadWorld;
use crate::basis::Basis;
use crate::hierarchy::cluster::Bounds;
use crate::hierarchy::{Domain, End, NodeKey, PairCoefficients, Square, Visibility};

/// A point on one end of a pair, at stratum `t` (in [0, 1)) of the end's
/// area with the jitter `(a, b)`: its surface, position and normal. A
/// cluster picks the surface at area fraction t and its point (a, b); a
/// node is stratified along u by t and takes v = b.
fn sample(world: &QuadWorld, end: &End<'_>, t: f64, a: f64, b: f64) -> (usize, V3, V3) {
    match end {
        End::Node(key) => {
            let (lo, w) = Square::param_box(*key);
            let g = &world.geoms()[key.surface()];
            (
                key.surface(),
                g.point([lo[0] + w * t, lo[1] + w * b]),
                g.normal,
            )
        }
        End::Cluster(view) => {
            let s = view.surface_at(t);
            let g = &world.geoms()[s];
            (s, g.point([a, b]), g.normal)
        }
    }
}

fn key_of(end: &End<'_>) -> NodeKey {
    match end {
        End::Node(k) => *k,
        End::Cluster(v) => v.key,
    }
}

/// The centre of an end: of a cluster's box, or of a node's parameter box.
fn centre_of(world: &QuadWorld, end: &End<'_>) -> V3 {
    match end {
        End::Node(key) => {
            let (lo, w) = Square::param_box(*key);
            world.geoms()[key.surface()].point([lo[0] + 0.5 * w, lo[1] + 0.5 * w])
        }
        End::Cluster(v) => v.centre(),
    }
}

impl QuadWorld {
    /// The box of a surface node's polygon.
    pub(super) fn bounds_of(&self, key: NodeKey) -> Bounds {
        let (lo, w) = Square::param_box(key);
        let b = Aabb::of(&self.geoms()[key.surface()].box_polygon(lo, w));
        (b.lo, b.hi)
    }

    /// `rays` segments between stratified area samples of the two ends
    /// (the source's strata permuted), seeded from the pair's keys: the
    /// fraction unblocked and in front of both their surfaces.
    pub(super) fn visibility_between(
        &self,
        recv: &End<'_>,
        src: &End<'_>,
        rays: usize,
    ) -> Visibility {
        let n = if rays == 0 { self.rays } else { rays }.max(1);
        let mut rng = Pcg64::seed_from_u64(pair_seed(self.seed, key_of(recv), key_of(src)));
        let mut perm: Vec<usize> = (0..n).collect();
        perm.shuffle(&mut rng);
        let mut clear = 0usize;
        let mut last = LastBlocker::default();
        for (i, &j) in perm.iter().enumerate() {
            let t = (i as f64 + rng.gen::<f64>()) / n as f64;
            let (a, b) = (rng.gen::<f64>(), rng.gen::<f64>());
            let (sx, x, nx) = sample(self, recv, t.min(1.0 - 1e-12), a, b);
            let t = (j as f64 + rng.gen::<f64>()) / n as f64;
            let (a, b) = (rng.gen::<f64>(), rng.gen::<f64>());
            let (sy, y, ny) = sample(self, src, t.min(1.0 - 1e-12), a, b);
            if sx == sy {
                continue;
            }
            let d = sub(y, x);
            if dot(nx, d) > 0.0
                && dot(ny, d) < 0.0
                && !self.bvh.segment_blocked(x, y, [sx, sy], &mut last)
            {
                clear += 1;
            }
        }
        Visibility {
            fraction: clear as f64 / n as f64,
            rays: n as u64,
            exact: false,
        }
    }

    /// The isotropic coefficients of a pair with a cluster end
    /// ([`crate::hierarchy::World::cluster_coefficients`]).
    pub(super) fn isotropic_coefficients(
        &self,
        basis: &Basis,
        recv: &End<'_>,
        src: &End<'_>,
        fraction: f64,
    ) -> PairCoefficients {
        let n = Square::coeffs(basis);
        let mut k = vec![0.0; n * n];
        let mut evaluations = 0u64;
        let four_pi = 4.0 * std::f64::consts::PI;
        match (recv, src) {
            (End::Node(p), End::Cluster(_)) => {
                // k[a, 0] = f ∫ φ_a cos⁺θ_x / (4π r²) du.
                let m = self.towards(basis, *p, centre_of(self, src), false, &mut evaluations);
                for (a, v) in m.into_iter().enumerate() {
                    k[a * n] = v;
                }
            }
            (End::Cluster(_), End::Node(q)) => {
                // k[0, b] = f / (4π) ∫ φ_b cos⁺θ_y J / r² dv.
                let m = self.towards(basis, *q, centre_of(self, recv), true, &mut evaluations);
                k[..n].copy_from_slice(&m);
            }
            _ => {
                // k[0, 0] = f / (16π r²).
                let d = sub(centre_of(self, recv), centre_of(self, src));
                let r = norm(d);
                evaluations += 1;
                k[0] = 1.0 / (4.0 * four_pi * r * r);
            }
        }
        k.iter_mut().for_each(|v| *v *= fraction);
        PairCoefficients {
            k,
            kernel_evaluations: evaluations,
            rays: 0,
        }
    }

    /// `∫_key φ_a cos⁺θ / (4π r²) du` towards the point `c` (θ between the
    /// surface's normal and c − x), times J(u) with `jacobian`: a node's
    /// isotropic coefficients, with M + 2 Gauss points per axis.
    fn towards(
        &self,
        basis: &Basis,
        key: NodeKey,
        c: V3,
        jacobian: bool,
        evaluations: &mut u64,
    ) -> Vec<f64> {
        let n = Square::coeffs(basis);
        let (mut m, mut phi) = (vec![0.0; n], vec![0.0; n]);
        let rule = basis.product_rule(2);
        let g = &self.geoms()[key.surface()];
        let (lo, w) = Square::param_box(key);
        let measure = Square::measure(w);
        Square::for_each_point(lo, w, &rule.nodes, &rule.weights, |u, wt| {
            let x = g.point(u);
            let d = sub(c, x);
            let r2 = dot(d, d);
            let cos = dot(g.normal, d) / r2.sqrt();
            *evaluations += 1;
            if cos > 0.0 {
                Square::node_functions(basis, key, u, &mut phi);
                let j = if jacobian { g.jacobian(u) } else { 1.0 };
                let f = wt * measure * cos * j / (4.0 * std::f64::consts::PI * r2);
                for (ma, ph) in m.iter_mut().zip(&phi) {
                    *ma += f * ph;
                }
            }
        });
        m
    }

    /// `out[a] = ∫ φ_a J du` over a surface's root.
    pub(super) fn moments(&self, basis: &Basis, surface: usize, out: &mut [f64]) {
        let n = out.len();
        out.fill(0.0);
        let rule = basis.product_rule(1);
        let g = &self.geoms()[surface];
        let key = NodeKey::root(surface);
        let mut phi = vec![0.0; n];
        Square::for_each_point([0.0; 2], 1.0, &rule.nodes, &rule.weights, |u, wt| {
            Square::node_functions(basis, key, u, &mut phi);
            let j = g.jacobian(u);
            for (o, f) in out.iter_mut().zip(&phi) {
                *o += wt * j * f;
            }
        });
    }
}
