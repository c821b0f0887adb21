//! The shared tree-wavelet core (§6.2, §7.2), generic over the parameter
//! domain: a binary tree over each segment's parameter interval
//! ([`Interval`], D = 1) or a quadtree over each quadrilateral's parameter
//! square ([`Square`], D = 2).
//!
//! * [`domain`]: the [`Domain`] trait — key arithmetic, node measure,
//!   tensor rules, node functions and filters of a domain.
//! * [`key`]: node keys (tree, level, Morton index) and tree ids.
//! * [`tree`]: the node arena built from the link endpoints, and the
//!   per-child filter blocks.
//! * [`oracle`]: `ask_oracle(p, q)`, the kernel-smoothness test of §7.3.
//! * [`project`]: ProjectKernel, the oracle's decision and the links of one
//!   receiver surface.
//! * [`budget`]: refinement under a link cap (the δ-ordered queue).
//! * [`operator`]: the link hierarchy as an operator (pull, gather, push).
//! * [`params`]: [`RefineParams`] (with their defaults) and the progress
//!   [`Observer`].
//! * [`refine`]: the driver — brightness refinement passes, the per-colour
//!   solves, [`HierarchicalSolve`].
//! * [`solve`]: one operator interface (`apply`, `apply_block`) and the
//!   Jacobi and block Gauss–Seidel solvers that drive every projection.
//! * [`solution`]: reconstruction of radiosity values from the basis functions.
//! * [`stream`]: the full matrix of a one-bounce scene, gathered link by
//!   link without storing it.
//!
//! A world (flatland, quads) supplies its domain, geometry, kernel,
//! visibility and materials through the [`World`] trait and nothing else.
//!
//! # Nodes above the surfaces (clusters)
//!
//! [`cluster`] builds a hierarchy over the surfaces (3D worlds that give
//! node bounds):
//!
//! * A cluster is one node keyed [`NodeKey::cluster`]`(c)`: its [`TreeId`]
//!   is [`TreeId::cluster`]`(c)`, which sorts after every surface, and its
//!   level and index are 0. Surface keys, their order, their arithmetic
//!   ([`Domain`]) and the visibility streams seeded from them are those of
//!   a scene without clusters.
//! * [`Tree::add_cluster`] appends a cluster node over surface roots or
//!   other clusters after every surface node: it gets an arena slot (and
//!   so `n` coefficients in every node-indexed vector) and becomes their
//!   parent. No surface node id moves, and a cluster is never a leaf, so
//!   the unknowns (the surface leaves) stay as they are.
//! * Links are (receiver key, source key) pairs whichever the trees.
//!   Links from clusters to a surface node live with that surface's links;
//!   links to clusters in the operator's own list.
//! * Pull through clusters runs after the surfaces' pulls, children before
//!   parents (a cluster's power from its children's); push adds to each
//!   surface root ρ_s times the irradiance gathered by every cluster above
//!   it ([`operator`]).

pub mod budget;
pub mod cluster;
pub mod domain;
pub mod key;
pub mod link;
pub mod operator;
pub mod oracle;
pub mod params;
pub mod project;
pub mod refine;
mod settled;
pub mod solution;
pub mod solve;
pub mod stream;
pub mod tree;

#[cfg(test)]
mod tests;

pub use cluster::{Clusters, End, LinkKinds};
pub use domain::{Domain, Interval, Param, Square, MAX_COEFFS};
pub use key::{NodeKey, TreeId};
pub use link::{Block, Link};
pub use operator::HierarchicalOperator;
pub use params::{ClusterMode, Observer, Oracle, RefineParams, Silent, Split};
pub use refine::{project_kernel, project_kernel_observed, HierarchicalSolve, MemoryUse};
pub use solution::Solution;
pub use solve::{gauss_seidel, jacobi, DenseOperator, Operator, SolveParams, SolveReport};
pub use stream::{
    can_stream, one_bounce, project_full_matrix_streamed, project_kernel_streaming, StreamError,
};
pub use tree::Tree;

use crate::basis::Basis;
use crate::colour::{channel_count, Colour};

/// The visible fraction between two nodes and what it cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Visibility {
    /// Fraction of the estimator's rays that got through, in [0, 1].
    pub fraction: f64,
    /// Rays cast (0 when the pair was shown unoccluded exactly).
    pub rays: u64,
    /// True when no occluder can cut the pair: the fraction is exactly 1.
    pub exact: bool,
}

/// Link coefficients of a node pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PairCoefficients {
    /// `k[a·n + b] = ∫∫ G φ_a^recv φ_b^src J_src` (ρ-free, times visibility),
    /// with n = M^D.
    pub k: Vec<f64>,
    pub kernel_evaluations: u64,
    /// Visibility rays the integrator cast for this pair.
    pub rays: u64,
}

/// What the shared core needs from a world (flatland or quads).
///
/// Parameter points are [`Param`]s; for D = 1 only the first entry is used.
pub trait World: Sync {
    /// The parameter domain of every surface ([`Interval`] for segments,
    /// [`Square`] for quadrilaterals).
    type Domain: Domain;
    fn surface_count(&self) -> usize;
    /// The reflectance the oracle uses: the largest channel.
    fn reflectance(&self, surface: usize) -> f64;
    /// The emission the oracle and eps · Φ use: the largest channel.
    fn emission(&self, surface: usize) -> f64;
    /// Reflectance per channel (grey unless the world has colour).
    fn reflectance_colour(&self, surface: usize) -> Colour {
        Colour::Grey(self.reflectance(surface))
    }
    /// Emission per channel (grey unless the world has colour).
    fn emission_colour(&self, surface: usize) -> Colour {
        Colour::Grey(self.emission(surface))
    }
    /// Channels a solve needs: 1 when every quantity is grey, else 3.
    fn channels(&self) -> usize {
        channel_count(
            (0..self.surface_count())
                .flat_map(|s| [self.reflectance_colour(s), self.emission_colour(s)]),
        )
    }
    /// Physical measure (length or area) of a surface.
    fn area(&self, surface: usize) -> f64;
    /// False when G ≡ 0 between the two surfaces (back-facing, coplanar, same).
    fn can_interact(&self, recv: usize, src: usize) -> bool;
    /// `G(x(u), y(v)) · J_recv(u) · J_src(v)`, without visibility.
    fn transport(&self, recv: usize, u: Param, src: usize, v: Param) -> f64;
    /// `out[i·vs.len() + j] = transport(recv, us[i], src, vs[j])` for every
    /// pair (the oracle's sample grids); a world may share the per-point work.
    fn transport_grid(&self, recv: usize, us: &[Param], src: usize, vs: &[Param], out: &mut [f64]) {
        for (i, &u) in us.iter().enumerate() {
            for (j, &v) in vs.iter().enumerate() {
                out[i * vs.len() + j] = self.transport(recv, u, src, v);
            }
        }
    }
    /// The shared visibility estimator between two nodes.
    fn visibility(&self, recv: NodeKey, src: NodeKey) -> Visibility;
    /// [`World::visibility`], and the surfaces that may occlude the pair as
    /// the estimate found them (empty: none can), which refinement keeps
    /// with a linked pair's oracle samples ([`oracle::OracleSamples::seen`]).
    /// None: the world does not report them.
    fn visibility_seen(&self, recv: NodeKey, src: NodeKey) -> (Visibility, Option<Vec<usize>>) {
        (self.visibility(recv, src), None)
    }
    /// True when the two nodes touch (share a point, an edge or a corner):
    /// the kernel is singular there, so for M_M the oracle forces subdivision
    /// down to level L. Nearly touching pairs are left to the oracle; the
    /// world's link quadrature adapts to them.
    fn touching(&self, recv: NodeKey, src: NodeKey) -> bool;
    /// Accurate ρ-free φφ coefficients of a pair, attenuated by the world's
    /// own (shared, seeded) visibility estimate of the pair, so that links and
    /// dense matrices built from this function agree exactly.
    fn link_coefficients(&self, basis: &Basis, recv: NodeKey, src: NodeKey) -> PairCoefficients;
    /// [`World::link_coefficients`] allowed an absolute quadrature error of
    /// about `tolerance` in the pair's transport `∫_p ∫_q G dA dA` (0: the
    /// world's full accuracy, ∞: its cheapest rule). Refinement asks for
    /// `eps · Φ / (10 ρ_p max|B_q|)`: a link's quadrature error moves at most
    /// a tenth of the power the oracle lets it neglect.
    fn link_coefficients_within(
        &self,
        basis: &Basis,
        recv: NodeKey,
        src: NodeKey,
        tolerance: f64,
    ) -> PairCoefficients {
        let _ = tolerance;
        self.link_coefficients(basis, recv, src)
    }
    /// Whether [`World::link_coefficients_sampled`] uses the oracle's
    /// samples (refinement keeps them for the links only then).
    fn reuses_oracle_samples(&self) -> bool {
        false
    }
    /// [`World::link_coefficients_within`] given the kernel oracle's samples
    /// of the pair ([`oracle::OracleSamples`]). A world may use them as its
    /// quadrature where that rule meets `tolerance` (and must then give
    /// coefficients within it); the default ignores them.
    fn link_coefficients_sampled(
        &self,
        basis: &Basis,
        recv: NodeKey,
        src: NodeKey,
        tolerance: f64,
        samples: &oracle::OracleSamples<'_>,
    ) -> PairCoefficients {
        let _ = samples;
        self.link_coefficients_within(basis, recv, src, tolerance)
    }
    /// What a constant unit source on node `src` sends to the receiver
    /// points `us` of surface `recv`, unoccluded, in closed form:
    /// `out[i] = J_recv(u_i) · ∫_src G(x(u_i), y) dA_y` (the point-to-patch
    /// form factor times the receiver's Jacobian), for the transfer
    /// oracle. Returns false when the world has no closed form (the oracle
    /// then integrates its kernel samples instead).
    fn constant_transfer(&self, recv: usize, us: &[Param], src: NodeKey, out: &mut [f64]) -> bool {
        let _ = (recv, us, src, out);
        false
    }
    /// Centre (world coordinates) and diameter of a node, for the geometric oracle.
    fn centre_and_diameter(&self, key: NodeKey) -> ([f64; 3], f64);

    /// The bounding box of a surface node in world coordinates, for the
    /// cluster hierarchy ([`cluster`]); None (the default) when the world
    /// does not cluster.
    fn node_bounds(&self, key: NodeKey) -> Option<cluster::Bounds> {
        let _ = key;
        None
    }
    /// The visible fraction between the two ends of a pair with a cluster
    /// end: of segments between area-sampled points of both that are
    /// unblocked and in front of both their surfaces, from about `rays`
    /// rays (0: the world's default number).
    fn cluster_visibility(&self, recv: &End<'_>, src: &End<'_>, rays: usize) -> Visibility {
        let _ = (recv, src, rays);
        Visibility {
            fraction: 1.0,
            rays: 0,
            exact: false,
        }
    }
    /// The isotropic link coefficients of a pair with a cluster end
    /// (ρ-free, times `fraction`), n×n as every link's: for a surface
    /// node receiving from a cluster the column 0, `k[a, 0] = f ∫ φ_a
    /// cos⁺θ_x / (4π r²) du` (r to the cluster's centre); for a cluster
    /// receiving from a surface node the row 0, `k[0, b] = f / (4π) ∫ φ_b
    /// cos⁺θ_y J / r² dv`; for two clusters `k[0, 0] = f / (16 π r²)`
    /// (docs/DESIGN.md, "Clustering").
    fn cluster_coefficients(
        &self,
        basis: &Basis,
        recv: &End<'_>,
        src: &End<'_>,
        fraction: f64,
    ) -> PairCoefficients {
        let _ = (recv, src, fraction);
        let n = Self::Domain::coeffs(basis);
        PairCoefficients {
            k: vec![0.0; n * n],
            kernel_evaluations: 0,
            rays: 0,
        }
    }
    /// `out[a] = ∫ φ_a J du` over surface `surface`'s root: its power is
    /// `Σ_a b_a out[a]`. The default takes J constant (the area).
    fn power_moments(&self, basis: &Basis, surface: usize, out: &mut [f64]) {
        basis.project_constant(Self::Domain::DIM, 1.0, self.area(surface), out);
    }
}

/// Work counters (DESIGN.md): counted everywhere, reported in stats.json.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Counters {
    pub links: u64,
    pub kernel_evaluations: u64,
    pub visibility_rays: u64,
    pub leaves: u64,
    pub iterations: u64,
    pub refine_passes: u64,
    pub refine_seconds: f64,
    pub solve_seconds: f64,
    /// The relative change of B in the last sweep of the last solve (the
    /// largest over the colour channels): below `tol` when it converged.
    /// Not in stats.json (`converged` is).
    #[serde(skip)]
    pub residual: f64,
}
