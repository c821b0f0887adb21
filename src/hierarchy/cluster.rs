//! Clustering: a hierarchy of nodes above the surface roots, and the
//! refinement of the pairs with a cluster end (Smits, Arvo and Greenberg's
//! and Sillion's isotropic clusters; docs/DESIGN.md, "Clustering").
//!
//! * [`Clusters::build`]: a binary hierarchy over the surfaces by median
//!   splits of their centroids along the longest axis, at most
//!   [`LEAF_SURFACES`] surfaces under a bottom cluster. Clusters are
//!   numbered children first, so the root is the last.
//! * A cluster's B slot holds (in its φ_0 coefficient) its power
//!   `P_C = Σ_s ∫_s B dA`, its G slot the irradiance `H_C` it gathers; the
//!   push gives every surface below it `ρ_s H_C` as a constant.
//! * A pair with a cluster end carries an isotropic transfer (the world's
//!   [`World::cluster_coefficients`]): a source cluster radiates
//!   `P_C / (4π)` in every direction, a receiver cluster's surfaces receive
//!   the mean of `cos⁺` over all orientations, 1/4, of the irradiance at its
//!   centre.
//! * [`cluster_phase`]: refinement starts from the root cluster paired with
//!   itself. A pair with a cluster end is linked when the most its link can
//!   change the receiver's radiosity anywhere, `δ_B = ρ_P · P̂_Q · f /
//!   (π d²)` (P̂_Q the source's power bound, f the visible fraction, d the
//!   gap between the bounding boxes), is at most `eps · Ē` (Ē = Φ / A, the
//!   scene's mean emitted radiosity); otherwise its larger end splits. A
//!   pair the visibility rays find hidden (f = 0) gets nothing. Pairs of
//!   two surface nodes go to the per-surface traversal as its seeds, so
//!   at eps = 0 (every cluster pair splits) the seeds are every root pair
//!   and the links are those of a scene without clusters.

use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

use super::project::{link_block, Ctx, Link};
use super::settled::Settled;
use super::{Domain, NodeKey, PairCoefficients, Visibility, World};

/// The most surfaces under a bottom cluster.
pub const LEAF_SURFACES: usize = 4;

/// A pair whose rays all miss is looked at again with this many times the
/// rays before it is taken as hidden.
pub const RECHECK: usize = 8;

/// A child of a cluster: a surface root or a cluster.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Child {
    Surface(u32),
    Cluster(u32),
}

impl Child {
    /// The child's node key.
    pub fn key(self) -> NodeKey {
        match self {
            Child::Surface(s) => NodeKey::root(s as usize),
            Child::Cluster(c) => NodeKey::cluster(c as usize),
        }
    }
}

/// An axis-aligned box `(lo, hi)`.
pub type Bounds = ([f64; 3], [f64; 3]);

/// One cluster.
#[derive(Debug, Clone)]
pub struct ClusterNode {
    pub children: Vec<Child>,
    pub bounds: Bounds,
    /// Its surfaces are `Clusters::order[start..end]`.
    pub start: u32,
    pub end: u32,
    pub parent: Option<u32>,
    /// The area of its surfaces.
    pub area: f64,
}

/// The cluster hierarchy of a scene.
#[derive(Debug, Clone)]
pub struct Clusters {
    /// By cluster index, children before parents; the root is the last.
    pub nodes: Vec<ClusterNode>,
    /// The surfaces, so that every cluster's are consecutive.
    pub order: Vec<u32>,
    /// `area_prefix[i]`: the area of `order[..i]` (for area sampling).
    pub area_prefix: Vec<f64>,
    /// The cluster holding each surface's root.
    pub surface_parent: Vec<u32>,
}

/// A cluster as the world sees it: its key, surfaces, their cumulative
/// areas (from 0) and its bounds.
#[derive(Debug, Clone, Copy)]
pub struct ClusterView<'a> {
    pub key: NodeKey,
    pub surfaces: &'a [u32],
    /// `area_prefix[i]` − `area_prefix[0]` is the area of `surfaces[..i]`;
    /// `surfaces.len() + 1` entries.
    pub area_prefix: &'a [f64],
    pub bounds: Bounds,
}

impl ClusterView<'_> {
    /// The surface at area fraction `t` in [0, 1) of the cluster (area
    /// sampling).
    pub fn surface_at(&self, t: f64) -> usize {
        let base = self.area_prefix[0];
        let total = self.area_prefix[self.surfaces.len()] - base;
        let target = base + t * total;
        let i = self.area_prefix[1..].partition_point(|&a| a <= target);
        self.surfaces[i.min(self.surfaces.len() - 1)] as usize
    }

    /// The centre of its bounds.
    pub fn centre(&self) -> [f64; 3] {
        centre(&self.bounds)
    }
}

/// One end of a pair with a cluster end.
#[derive(Debug, Clone, Copy)]
pub enum End<'a> {
    /// A surface node.
    Node(NodeKey),
    Cluster(ClusterView<'a>),
}

/// The centre of a box.
pub fn centre(b: &Bounds) -> [f64; 3] {
    std::array::from_fn(|k| 0.5 * (b.0[k] + b.1[k]))
}

fn union(a: &Bounds, b: &Bounds) -> Bounds {
    (
        std::array::from_fn(|k| a.0[k].min(b.0[k])),
        std::array::from_fn(|k| a.1[k].max(b.1[k])),
    )
}

/// The gap between two boxes (0 when they touch or overlap).
pub fn gap(a: &Bounds, b: &Bounds) -> f64 {
    (0..3)
        .map(|k| (a.0[k] - b.1[k]).max(b.0[k] - a.1[k]).max(0.0))
        .map(|d| d * d)
        .sum::<f64>()
        .sqrt()
}

/// The diagonal of a box.
pub fn diagonal(b: &Bounds) -> f64 {
    (0..3)
        .map(|k| (b.1[k] - b.0[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

impl Clusters {
    /// The hierarchy over surfaces with boxes `bounds` and areas `areas`
    /// (None for fewer than two surfaces).
    pub fn build(bounds: &[Bounds], areas: &[f64]) -> Option<Clusters> {
        let k = bounds.len();
        if k < 2 {
            return None;
        }
        let centroids: Vec<[f64; 3]> = bounds.iter().map(centre).collect();
        let mut order: Vec<u32> = (0..k as u32).collect();
        let mut out = Clusters {
            nodes: Vec::new(),
            order: Vec::new(),
            area_prefix: Vec::new(),
            surface_parent: vec![0; k],
        };
        out.split(&mut order, 0, &centroids, bounds, areas);
        out.area_prefix = std::iter::once(0.0)
            .chain(order.iter().scan(0.0, |acc, &s| {
                *acc += areas[s as usize];
                Some(*acc)
            }))
            .collect();
        out.order = order;
        Some(out)
    }

    fn split(
        &mut self,
        idx: &mut [u32],
        start: usize,
        centroids: &[[f64; 3]],
        bounds: &[Bounds],
        areas: &[f64],
    ) -> Child {
        if idx.len() == 1 {
            return Child::Surface(idx[0]);
        }
        let children = if idx.len() <= LEAF_SURFACES {
            idx.iter().map(|&s| Child::Surface(s)).collect()
        } else {
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for &s in idx.iter() {
                for k in 0..3 {
                    lo[k] = lo[k].min(centroids[s as usize][k]);
                    hi[k] = hi[k].max(centroids[s as usize][k]);
                }
            }
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])).then(b.cmp(&a)))
                .unwrap_or(0);
            idx.sort_unstable_by(|&a, &b| {
                centroids[a as usize][axis]
                    .total_cmp(&centroids[b as usize][axis])
                    .then(a.cmp(&b))
            });
            let mid = idx.len() / 2;
            let (left, right) = idx.split_at_mut(mid);
            vec![
                self.split(left, start, centroids, bounds, areas),
                self.split(right, start + mid, centroids, bounds, areas),
            ]
        };
        let b = idx
            .iter()
            .map(|&s| bounds[s as usize])
            .reduce(|a, b| union(&a, &b))
            .expect("a cluster has surfaces");
        let c = self.nodes.len() as u32;
        for &child in &children {
            match child {
                Child::Surface(s) => self.surface_parent[s as usize] = c,
                Child::Cluster(d) => self.nodes[d as usize].parent = Some(c),
            }
        }
        self.nodes.push(ClusterNode {
            children,
            bounds: b,
            start: start as u32,
            end: (start + idx.len()) as u32,
            parent: None,
            area: idx.iter().map(|&s| areas[s as usize]).sum(),
        });
        Child::Cluster(c)
    }

    /// The root cluster's index.
    pub fn root(&self) -> usize {
        self.nodes.len() - 1
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The surfaces of cluster `c`.
    pub fn surfaces(&self, c: usize) -> &[u32] {
        let n = &self.nodes[c];
        &self.order[n.start as usize..n.end as usize]
    }

    /// Cluster `c` as the world sees it.
    pub fn view(&self, c: usize) -> ClusterView<'_> {
        let n = &self.nodes[c];
        ClusterView {
            key: NodeKey::cluster(c),
            surfaces: self.surfaces(c),
            area_prefix: &self.area_prefix[n.start as usize..=n.end as usize],
            bounds: n.bounds,
        }
    }

    /// The world's end of `key`.
    pub fn end(&self, key: NodeKey) -> End<'_> {
        match key.tree.as_cluster() {
            Some(c) => End::Cluster(self.view(c)),
            None => End::Node(key),
        }
    }

    /// Builds the hierarchy of a world's surfaces, or None when the world
    /// gives no bounds (it does not cluster) or has fewer than two surfaces.
    pub fn of_world<W: World + ?Sized>(world: &W) -> Option<Clusters> {
        let k = world.surface_count();
        let bounds: Option<Vec<Bounds>> = (0..k)
            .map(|s| world.node_bounds(NodeKey::root(s)))
            .collect();
        let areas: Vec<f64> = (0..k).map(|s| world.area(s)).collect();
        Clusters::build(&bounds?, &areas)
    }
}

/// What refinement keeps of a pair with a cluster end across passes (the
/// geometry; the brightness is read each pass).
#[derive(Debug, Clone, Copy)]
struct PairGeometry {
    fraction: f64,
    gap: f64,
}

/// A pair of the cluster phase, packed: both ends are clusters or surface
/// roots (the phase never splits a surface), so their trees name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct TreePair(u64);

impl TreePair {
    #[inline]
    fn new(p: NodeKey, q: NodeKey) -> TreePair {
        debug_assert!(p.is_cluster() || (p.level, p.index) == (0, 0));
        debug_assert!(q.is_cluster() || (q.level, q.index) == (0, 0));
        TreePair((p.tree.raw() as u64) << 32 | q.tree.raw() as u64)
    }
}

/// The caches of the pairs with a cluster end, kept across passes.
#[derive(Debug, Default)]
pub(super) struct ClusterCache {
    /// Kept as a sorted vector between passes ([`Settled`]).
    info: Settled<TreePair, PairGeometry>,
    coeffs: HashMap<TreePair, Vec<f64>>,
    brightness: HashMap<NodeKey, f64>,
    pub(super) kernel_evaluations: u64,
    pub(super) rays: u64,
}

impl ClusterCache {
    /// Bytes of its tables by capacity (info, coefficient tables,
    /// brightness) — a profiling aid (WAVRAD_TRACE).
    pub(super) fn bytes(&self) -> [usize; 3] {
        use super::project::table_bytes;
        [
            self.info.bytes(),
            table_bytes(&self.coeffs),
            table_bytes(&self.brightness),
        ]
    }
}

/// The outcome of one pass's cluster phase.
#[derive(Debug, Default)]
pub(super) struct Phase {
    /// Links whose receiver is a cluster (ρ applied at the push).
    pub(super) cluster_links: Vec<Link>,
    /// Per receiver surface: its links from clusters (ρ_p included).
    pub(super) surface_links: Vec<Vec<Link>>,
    /// Per receiver surface: the root pairs the per-surface traversal
    /// starts from, as their source surfaces (sorted; 4 bytes a seed).
    pub(super) seeds: Vec<Vec<u32>>,
}

/// What the phase reads of the pass: per cluster the power bound
/// `Σ_s max|B_s| A_s` and the largest reflectance.
struct Levels {
    power: Vec<f64>,
    rho: Vec<f64>,
}

impl Levels {
    /// The levels of this pass, every surface taken as at least `floor`
    /// bright.
    fn new<W: World + ?Sized>(ctx: &Ctx<'_, W>, clusters: &Clusters, floor: f64) -> Levels {
        let world = ctx.world;
        let k = world.surface_count();
        let bright: Vec<f64> = (0..k)
            .into_par_iter()
            .map(|s| ctx.source_max(NodeKey::root(s)).max(floor) * world.area(s))
            .collect();
        let mut power = vec![0.0; clusters.len()];
        let mut rho = vec![0.0f64; clusters.len()];
        for (c, node) in clusters.nodes.iter().enumerate() {
            let (mut p, mut r) = (0.0, 0.0f64);
            for child in &node.children {
                match *child {
                    Child::Surface(s) => {
                        p += bright[s as usize];
                        r = r.max(world.reflectance(s as usize));
                    }
                    Child::Cluster(d) => {
                        p += power[d as usize];
                        r = r.max(rho[d as usize]);
                    }
                }
            }
            power[c] = p;
            rho[c] = r;
        }
        Levels { power, rho }
    }
}

/// The keys below `key`: a cluster's children, or a surface node's.
fn children_of<D: Domain>(clusters: &Clusters, key: NodeKey) -> Vec<NodeKey> {
    match key.tree.as_cluster() {
        Some(c) => clusters.nodes[c]
            .children
            .iter()
            .map(|ch| ch.key())
            .collect(),
        None => D::children(key).collect(),
    }
}

/// One pass's refinement of the pairs with a cluster end, from the root
/// cluster paired with itself (see the module docs).
pub(super) fn cluster_phase<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    clusters: &Clusters,
    cache: &mut ClusterCache,
    observer: &dyn super::Observer,
    pass: usize,
) -> Phase {
    let world = ctx.world;
    let k = world.surface_count();
    // Ē, the scene's mean emitted radiosity: a cluster link may move the
    // receiver's radiosity by eps · Ē anywhere, and every source is taken
    // as at least Ē bright (a dark source's light is not known yet: on the
    // first pass, links from dark clusters would otherwise be made at the
    // top, and an isotropic receiver spreads what it gets over all of its
    // surfaces, seen or not).
    let e_bar = ctx.source_floor;
    let levels = Levels::new(ctx, clusters, e_bar);
    let budget = ctx.params.eps * e_bar;
    cache.brightness.clear();
    let bounds = |key: NodeKey| -> Bounds {
        match key.tree.as_cluster() {
            Some(c) => clusters.nodes[c].bounds,
            None => world
                .node_bounds(key)
                .expect("a clustering world has node bounds"),
        }
    };
    let rho = |key: NodeKey| match key.tree.as_cluster() {
        Some(c) => levels.rho[c],
        None => world.reflectance(key.surface()),
    };
    let mut phase = Phase {
        cluster_links: Vec::new(),
        surface_links: vec![Vec::new(); k],
        seeds: vec![Vec::new(); k],
    };
    let root = NodeKey::cluster(clusters.root());
    let mut frontier = vec![(root, root)];
    let mut linked: Vec<(NodeKey, NodeKey)> = Vec::new();
    let mut looked = 0usize;
    while !frontier.is_empty() {
        looked += frontier.len();
        observer.clustering(pass, looked);
        // The geometry of the pairs not seen yet, in parallel.
        let missing: Vec<(NodeKey, NodeKey)> = if ctx.params.eps > 0.0 {
            frontier
                .iter()
                .copied()
                .filter(|&(p, q)| p != q && !cache.info.contains_key(&TreePair::new(p, q)))
                .collect()
        } else {
            Vec::new()
        };
        let infos: Vec<(PairGeometry, Visibility)> = missing
            .par_iter()
            .map(|&(p, q)| {
                let (ep, eq) = (clusters.end(p), clusters.end(q));
                let mut vis = world.cluster_visibility(&ep, &eq, 0);
                if vis.fraction == 0.0 {
                    // Rays that all miss may have missed a small visible
                    // part: look again with RECHECK times the rays before
                    // the pair is taken as hidden.
                    let again = world.cluster_visibility(&ep, &eq, RECHECK * vis.rays as usize);
                    vis = Visibility {
                        rays: vis.rays + again.rays,
                        ..again
                    };
                }
                let gap = gap(&bounds(p), &bounds(q));
                (
                    PairGeometry {
                        fraction: vis.fraction,
                        gap,
                    },
                    vis,
                )
            })
            .collect();
        for (&pair, (info, vis)) in missing.iter().zip(infos) {
            cache.rays += vis.rays;
            cache.info.insert(TreePair::new(pair.0, pair.1), info);
        }
        // Source brightness of the surface-node ends, in parallel.
        let mut nodes: Vec<NodeKey> = frontier
            .iter()
            .map(|&(_, q)| q)
            .filter(|q| !q.is_cluster() && !cache.brightness.contains_key(q))
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        let values: Vec<f64> = nodes.par_iter().map(|&q| ctx.source_max(q)).collect();
        cache.brightness.extend(nodes.into_iter().zip(values));
        let mut next = Vec::new();
        for (p, q) in frontier {
            let mut emit = |a: NodeKey, b: NodeKey| {
                if rho(a) == 0.0 {
                    return;
                }
                match (a.is_cluster(), b.is_cluster()) {
                    (false, false) => {
                        let (sa, sb) = (a.surface(), b.surface());
                        if sa != sb && world.can_interact(sa, sb) {
                            phase.seeds[sa].push(sb as u32);
                        }
                    }
                    _ => next.push((a, b)),
                }
            };
            if p == q {
                // A cluster with itself: every pair of its children.
                let ch = children_of::<W::Domain>(clusters, p);
                for &a in &ch {
                    for &b in &ch {
                        emit(a, b);
                    }
                }
                continue;
            }
            let eps = ctx.params.eps;
            if eps > 0.0 {
                let info = *cache
                    .info
                    .get(&TreePair::new(p, q))
                    .expect("the geometry of the frontier's pairs is cached");
                if info.fraction == 0.0 {
                    continue;
                }
                let power = match q.tree.as_cluster() {
                    Some(c) => levels.power[c],
                    None => cache.brightness[&q].max(e_bar) * ctx.node_area(q),
                };
                if info.gap > 0.0 {
                    let delta = rho(p) * power * info.fraction
                        / (std::f64::consts::PI * info.gap * info.gap);
                    if delta <= budget {
                        linked.push((p, q));
                        continue;
                    }
                }
            }
            // Split the larger cluster end (never a surface: the seeds are
            // then root pairs, those of a scene without clusters).
            let split_p = match (p.is_cluster(), q.is_cluster()) {
                (true, false) => true,
                (false, true) => false,
                _ => diagonal(&bounds(p)) >= diagonal(&bounds(q)),
            };
            if split_p {
                for a in children_of::<W::Domain>(clusters, p) {
                    emit(a, q);
                }
            } else {
                for b in children_of::<W::Domain>(clusters, q) {
                    emit(p, b);
                }
            }
        }
        frontier = next;
    }
    cache.info.settle();
    linked.sort_unstable();
    for seeds in &mut phase.seeds {
        seeds.sort_unstable();
    }
    // The coefficients of the linked pairs not cached, in parallel.
    let todo: Vec<(NodeKey, NodeKey)> = linked
        .iter()
        .copied()
        .filter(|&(p, q)| !cache.coeffs.contains_key(&TreePair::new(p, q)))
        .collect();
    let computed: Vec<PairCoefficients> = todo
        .par_iter()
        .map(|&(p, q)| {
            let fraction = cache
                .info
                .get(&TreePair::new(p, q))
                .expect("a linked pair's geometry is cached")
                .fraction;
            world.cluster_coefficients(ctx.basis, &clusters.end(p), &clusters.end(q), fraction)
        })
        .collect();
    for (pair, c) in todo.into_iter().zip(computed) {
        cache.kernel_evaluations += c.kernel_evaluations;
        cache.rays += c.rays;
        cache.coeffs.insert(TreePair::new(pair.0, pair.1), c.k);
    }
    for (p, q) in linked {
        let k = &cache.coeffs[&TreePair::new(p, q)];
        match p.tree.as_surface() {
            Some(s) => {
                if let Some(k) = link_block(k, world.reflectance(s)) {
                    phase.surface_links[s].push(Link { recv: p, src: q, k });
                }
            }
            None => {
                if let Some(k) = link_block(k, 1.0) {
                    phase.cluster_links.push(Link { recv: p, src: q, k });
                }
            }
        }
    }
    phase
}

/// Links by the kinds of their ends (receiver–source), for stats.json.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct LinkKinds {
    pub cluster_cluster: u64,
    pub cluster_surface: u64,
    pub surface_cluster: u64,
    pub surface_surface: u64,
}

impl LinkKinds {
    /// The kinds of `links`.
    pub fn of<'a>(links: impl IntoIterator<Item = &'a Link>) -> LinkKinds {
        let mut k = LinkKinds::default();
        for l in links {
            match (l.recv.is_cluster(), l.src.is_cluster()) {
                (true, true) => k.cluster_cluster += 1,
                (true, false) => k.cluster_surface += 1,
                (false, true) => k.surface_cluster += 1,
                (false, false) => k.surface_surface += 1,
            }
        }
        k
    }
}
