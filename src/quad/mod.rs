//! The 3D world (D = 2): planar convex quadrilaterals, each with a quadtree
//! over its parameter square, plugged into the shared core through
//! [`crate::hierarchy::World`].
//!
//! * [`geom`]: vectors, the bilinear map `x(u,v)` with Jacobian, distances.
//! * [`scene`]: quads and JSON scenes; [`Scene::builtin`] and
//!   [`Scene::by_name_or_path`]: the built-in `parallel`, `perpendicular`,
//!   `cube` and [`office`], and scenes by name or path.
//! * [`obj`], [`mgf`]: Wavefront OBJ/MTL and MGF 1.1 import (and MGF export).
//! * [`kernel`]: `G = cosθx cosθy/(π r²)`, Lambert's point-to-polygon form
//!   factor, Howell's closed forms.
//! * [`bvh`], [`visibility`]: ray casting and the seeded jittered estimator.
//! * [`quadrature`]: link coefficients (separated, near-ish, touching).
//! * [`analytic`]: exact radiosity of `parallel`/`perpendicular`, L1 errors and floors.
//! * [`pipeline`]: the whole `wavrad solve` ([`solve`]: its checks, memory
//!   cap and outputs, [`stats`]).

pub mod analytic;
mod builtin;
pub mod bvh;
mod cluster;
pub mod generate;
pub mod geom;
pub mod kernel;
pub mod mgf;
pub mod obj;
pub mod office;
pub mod pipeline;
pub mod quadrature;
pub mod scene;
pub mod stats;
pub mod visibility;

pub use pipeline::{full_matrix_bytes, solve, ErrorRule, Options, Plan, SolveError, Solved};
pub use scene::{Quad, Scene, SceneError};
pub use stats::{Samples, Stats};

use geom::{polygon_diameter, polygon_polygon, QuadGeom, V3};
use kernel::g_kernel;

use crate::basis::Basis;
use crate::hierarchy::{Domain, NodeKey, PairCoefficients, Param, Square, Visibility, World};

/// Default number of visibility rays per partially occluded pair.
pub const DEFAULT_RAYS: usize = 16;

/// A quad scene as a [`World`] for the shared core.
#[derive(Debug, Clone)]
pub struct QuadWorld {
    pub scene: Scene,
    /// Run seed of the visibility estimator.
    pub seed: u64,
    /// Rays per partially occluded pair (rounded up to a square).
    pub rays: usize,
    geoms: Vec<QuadGeom>,
    bvh: bvh::Bvh,
}

impl QuadWorld {
    /// The coefficients of `World::link_coefficients_within` and
    /// `link_coefficients_sampled`: the pair's blockers and visibility
    /// estimate once, then the oracle's samples where the pair is unblocked
    /// and they serve, else the pair's own rules.
    fn coefficients(
        &self,
        basis: &Basis,
        recv: NodeKey,
        src: NodeKey,
        tolerance: f64,
        samples: Option<&crate::hierarchy::oracle::OracleSamples<'_>>,
    ) -> PairCoefficients {
        let looked;
        let (estimate, blockers) = match samples.and_then(|s| s.seen) {
            // What the oracle's visibility found (and counted) for this pair.
            Some((v, b)) => (Visibility { rays: 0, ..v }, b),
            None => {
                let blockers = self.blockers(recv, src);
                looked = (self.estimate(recv, src, &blockers), blockers);
                (looked.0, &looked.1[..])
            }
        };
        let sampled = samples.filter(|_| blockers.is_empty()).and_then(|s| {
            quadrature::link_coefficients_from_samples(
                basis,
                &self.geoms,
                recv,
                src,
                estimate.fraction,
                tolerance,
                s,
            )
        });
        let mut c = sampled.unwrap_or_else(|| {
            let occlusion = (!blockers.is_empty()).then_some(quadrature::Occlusion {
                bvh: &self.bvh,
                blockers,
            });
            quadrature::link_coefficients_occluded(
                basis,
                &self.geoms,
                recv,
                src,
                estimate.fraction,
                tolerance,
                occlusion,
            )
        });
        c.rays += estimate.rays;
        c
    }

    pub fn new(scene: Scene, seed: u64) -> QuadWorld {
        Self::with_rays(scene, seed, DEFAULT_RAYS)
    }

    pub fn with_rays(scene: Scene, seed: u64, rays: usize) -> QuadWorld {
        let geoms: Vec<QuadGeom> = scene.quads.iter().map(|q| q.geom).collect();
        let bvh = bvh::Bvh::new(&geoms);
        QuadWorld {
            scene,
            seed,
            rays,
            geoms,
            bvh,
        }
    }

    /// The geometry of every quad.
    pub fn geoms(&self) -> &[QuadGeom] {
        &self.geoms
    }

    /// World point of a surface parameter point.
    pub fn point(&self, surface: usize, p: Param) -> V3 {
        self.geoms[surface].point(p)
    }

    fn node_polygon(&self, key: NodeKey) -> [V3; 4] {
        let (lo, w) = Square::param_box(key);
        self.geoms[key.surface()].box_polygon(lo, w)
    }

    /// The quads that may block segments between two nodes
    /// ([`visibility::potential_blockers`]).
    fn blockers(&self, recv: NodeKey, src: NodeKey) -> Vec<usize> {
        let (pr, ps) = (self.node_polygon(recv), self.node_polygon(src));
        visibility::potential_blockers(
            &self.geoms,
            &self.bvh,
            recv.surface(),
            &pr,
            src.surface(),
            &ps,
        )
    }

    /// The seeded jittered-ray estimate between two nodes.
    fn estimate(&self, recv: NodeKey, src: NodeKey, blockers: &[usize]) -> Visibility {
        visibility::estimate(
            &self.geoms,
            &self.bvh,
            self.seed,
            self.rays,
            recv,
            src,
            blockers,
        )
    }

    /// Is the segment x→y blocked by a quad other than the two given ones?
    pub fn segment_blocked(&self, x: V3, y: V3, exclude: [usize; 2]) -> bool {
        self.bvh
            .segment_blocked(x, y, exclude, &mut bvh::LastBlocker::default())
    }
}

impl World for QuadWorld {
    type Domain = Square;
    fn surface_count(&self) -> usize {
        self.geoms.len()
    }
    fn reflectance(&self, surface: usize) -> f64 {
        self.scene.quads[surface].reflectance.max()
    }
    fn emission(&self, surface: usize) -> f64 {
        self.scene.quads[surface].emission.max()
    }
    fn reflectance_colour(&self, surface: usize) -> crate::colour::Colour {
        self.scene.quads[surface].reflectance
    }
    fn emission_colour(&self, surface: usize) -> crate::colour::Colour {
        self.scene.quads[surface].emission
    }
    fn area(&self, surface: usize) -> f64 {
        self.geoms[surface].area()
    }
    /// False for the same surface, and when G ≡ 0: no corner of one quad is
    /// strictly in front of the other's plane (coplanar or back-facing).
    fn can_interact(&self, recv: usize, src: usize) -> bool {
        if recv == src {
            return false;
        }
        let (r, s) = (&self.geoms[recv], &self.geoms[src]);
        let scale = polygon_diameter(&r.corners).max(polygon_diameter(&s.corners));
        let tol = 1e-9 * scale;
        let front = |plane: &QuadGeom, other: &QuadGeom| {
            other.corners.iter().any(|&c| plane.height(c) > tol)
        };
        front(r, s) && front(s, r)
    }
    fn transport(&self, recv: usize, u: Param, src: usize, v: Param) -> f64 {
        let (r, s) = (&self.geoms[recv], &self.geoms[src]);
        g_kernel(r.point(u), r.normal, s.point(v), s.normal) * r.jacobian(u) * s.jacobian(v)
    }
    /// As `transport`, with each point and Jacobian computed once (the same
    /// arithmetic, so the same bits).
    fn transport_grid(&self, recv: usize, us: &[Param], src: usize, vs: &[Param], out: &mut [f64]) {
        let (r, s) = (&self.geoms[recv], &self.geoms[src]);
        let mut stack = [([0.0; 3], 0.0); 64];
        let mut heap = Vec::new();
        let ys: &mut [(V3, f64)] = if vs.len() <= stack.len() {
            &mut stack[..vs.len()]
        } else {
            heap.resize(vs.len(), ([0.0; 3], 0.0));
            &mut heap
        };
        for (y, &v) in ys.iter_mut().zip(vs) {
            *y = (s.point(v), s.jacobian(v));
        }
        let ys = &*ys;
        for (i, &u) in us.iter().enumerate() {
            let (x, jx) = (r.point(u), r.jacobian(u));
            for (o, &(y, jy)) in out[i * vs.len()..(i + 1) * vs.len()].iter_mut().zip(ys) {
                *o = g_kernel(x, r.normal, y, s.normal) * jx * jy;
            }
        }
    }
    fn visibility(&self, recv: NodeKey, src: NodeKey) -> Visibility {
        let blockers = self.blockers(recv, src);
        self.estimate(recv, src, &blockers)
    }
    fn visibility_seen(&self, recv: NodeKey, src: NodeKey) -> (Visibility, Option<Vec<usize>>) {
        let blockers = self.blockers(recv, src);
        (self.estimate(recv, src, &blockers), Some(blockers))
    }
    /// The patches share a point (an edge or a corner): their gap is below
    /// 1e-9 of the larger node's diameter.
    fn touching(&self, recv: NodeKey, src: NodeKey) -> bool {
        let (pr, ps) = (self.node_polygon(recv), self.node_polygon(src));
        let size = polygon_diameter(&pr).max(polygon_diameter(&ps));
        polygon_polygon(&pr, &ps) <= 1e-9 * size
    }
    fn link_coefficients(&self, basis: &Basis, recv: NodeKey, src: NodeKey) -> PairCoefficients {
        self.link_coefficients_within(basis, recv, src, 0.0)
    }
    /// A partly visible pair's separated rules see the visibility of every
    /// kernel sample (one ray each), its other rules the pair's estimate.
    fn link_coefficients_within(
        &self,
        basis: &Basis,
        recv: NodeKey,
        src: NodeKey,
        tolerance: f64,
    ) -> PairCoefficients {
        self.coefficients(basis, recv, src, tolerance, None)
    }
    fn reuses_oracle_samples(&self) -> bool {
        true
    }
    /// Lambert's closed form of the point-to-polygon form factor (the
    /// patch clipped to the receiver point's front half-space).
    fn constant_transfer(&self, recv: usize, us: &[Param], src: NodeKey, out: &mut [f64]) -> bool {
        let r = &self.geoms[recv];
        let s = &self.geoms[src.surface()];
        let polygon = self.node_polygon(src);
        for (o, &u) in out.iter_mut().zip(us) {
            *o = r.jacobian(u) * kernel::point_polygon_ff(r.point(u), r.normal, &polygon, s.normal);
        }
        true
    }
    /// Unblocked M_M pairs whose own rule would be Gauss with at most the
    /// oracle's points per axis take the oracle's samples
    /// ([`quadrature::link_coefficients_from_samples`]); the others, and
    /// partly visible pairs (a ray per sample), their own rules.
    fn link_coefficients_sampled(
        &self,
        basis: &Basis,
        recv: NodeKey,
        src: NodeKey,
        tolerance: f64,
        samples: &crate::hierarchy::oracle::OracleSamples<'_>,
    ) -> PairCoefficients {
        self.coefficients(basis, recv, src, tolerance, Some(samples))
    }
    fn node_bounds(&self, key: NodeKey) -> Option<crate::hierarchy::cluster::Bounds> {
        Some(self.bounds_of(key))
    }
    fn cluster_visibility(
        &self,
        recv: &crate::hierarchy::End<'_>,
        src: &crate::hierarchy::End<'_>,
        rays: usize,
    ) -> Visibility {
        self.visibility_between(recv, src, rays)
    }
    fn cluster_coefficients(
        &self,
        basis: &Basis,
        recv: &crate::hierarchy::End<'_>,
        src: &crate::hierarchy::End<'_>,
        fraction: f64,
    ) -> PairCoefficients {
        self.isotropic_coefficients(basis, recv, src, fraction)
    }
    fn power_moments(&self, basis: &Basis, surface: usize, out: &mut [f64]) {
        self.moments(basis, surface, out);
    }
    fn centre_and_diameter(&self, key: NodeKey) -> ([f64; 3], f64) {
        let (lo, w) = Square::param_box(key);
        let g = &self.geoms[key.surface()];
        let c = g.point([lo[0] + 0.5 * w, lo[1] + 0.5 * w]);
        (c, polygon_diameter(&self.node_polygon(key)))
    }
}
