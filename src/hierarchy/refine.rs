//! Top-down ProjectKernel with brightness refinement (§6.2, §7.2, §7.3).
//!
//! ```text
//! ProjectKernel(p, q):
//!   if ask_oracle(p, q) says smooth, or both are at level L: link(p, q)
//!   else recurse on the children (both nodes, or the larger one)
//! ```
//!
//! The pair (p, q) is linked iff `δ = ρ_p · max|B_q| · ∫∫|G − Ĝ| ≤ eps · Φ`
//! (Φ = Σ E_i A_i), no partially visible transfer `ρ_p·max|B_q|·∫∫G` exceeds
//! `eps · Φ`, and, for M_M, the pair is not near the kernel's singularity
//! (there the oracle forces subdivision to level L). Pairs with ρ_p = 0 or
//! G ≡ 0 get nothing. Refinement alternates with solving, as in Hanrahan et
//! al.: B_q is the emission on the first pass and the solved radiosity later,
//! until no link changes.
//!
//! Work runs in parallel per receiver surface; each surface keeps its own
//! cache of oracle measures and link coefficients, so results do not depend
//! on the thread count.

use std::time::Instant;

use rustc_hash::FxHashMap as HashMap;

use rayon::prelude::*;

use super::oracle::{ask_geometric, ask_oracle, OracleMeasure, OracleRule};
use super::solution::{constant_coefficients, Solution};
use super::solve::{scale_blocks, solve_from, Operator, ScaledOperator, SolveParams};
use super::tree::{ChildBlocks, NodeKey, Tree};
use super::{coeffs_per_node, Counters, Visibility, World};
use crate::basis::{Basis, Family};

/// How ProjectKernel subdivides a pair that is not smooth enough.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    /// All child pairs, as in the paper's pseudocode.
    Both,
    /// Only the larger node, as in HR.
    Larger,
}

/// Which smoothness test decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Oracle {
    /// Interpolation error of the kernel samples (§7.3).
    Kernel,
    /// Size over distance, as in the original HR.
    Geometric,
}

/// Parameters of top-down refinement.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct RefineParams {
    pub eps: f64,
    pub max_level: u8,
    pub split: Split,
    pub oracle: Oracle,
    /// Refine–solve passes at most (brightness refinement).
    pub max_passes: usize,
    /// A cap on the links (memory): refinement then runs from one queue
    /// ordered by δ and stops cleanly when the next split would exceed it.
    pub max_links: Option<usize>,
}

impl Default for RefineParams {
    fn default() -> Self {
        RefineParams {
            eps: 1e-4,
            max_level: 8,
            split: Split::Both,
            oracle: Oracle::Kernel,
            max_passes: 8,
            max_links: None,
        }
    }
}

/// Progress of a long refine + solve, for progress bars. Methods are called
/// from worker threads; the default does nothing.
pub trait Observer: Sync {
    /// A refinement pass begins over `surfaces` receiver surfaces.
    fn pass_started(&self, _pass: usize, _surfaces: usize) {}
    /// One receiver surface of the current pass is refined.
    fn surface_refined(&self) {}
    /// The pass's links are built; channel `channel` of `channels` is solving.
    fn solving(&self, _pass: usize, _links: usize, _channel: usize, _channels: usize) {}
}

/// An observer that ignores everything.
pub struct Silent;
impl Observer for Silent {}

/// A link: receiver, source and its n×n φφ coefficients (ρ_p included).
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub recv: NodeKey,
    pub src: NodeKey,
    pub k: Vec<f64>,
}

#[derive(Debug, Clone, Copy)]
struct PairInfo {
    measure: OracleMeasure,
    vis: Visibility,
    near_singular: bool,
}

/// Per-receiver-surface caches, kept across refinement passes (but
/// `brightness`, which depends on the previous solution, per pass).
#[derive(Debug, Default)]
pub(super) struct SurfaceCache {
    info: HashMap<(NodeKey, NodeKey), PairInfo>,
    /// Link coefficients and the quadrature tolerance they were computed to.
    coeffs: HashMap<(NodeKey, NodeKey), (f64, Vec<f64>)>,
    brightness: HashMap<NodeKey, f64>,
    /// The links (and linked pairs) of the last unbudgeted pass, kept to
    /// be reused as they are when no brightness it read has changed.
    last_links: Option<(Vec<Link>, usize)>,
    pub(super) kernel_evaluations: u64,
    pub(super) rays: u64,
}

pub(super) struct Ctx<'a, W: World + ?Sized> {
    pub(super) world: &'a W,
    pub(super) basis: &'a Basis,
    pub(super) rule: &'a OracleRule,
    pub(super) params: &'a RefineParams,
    pub(super) phi_total: f64,
    /// The previous pass's solution, one per colour channel.
    pub(super) previous: Option<&'a [Solution]>,
}

impl<W: World + ?Sized> Ctx<'_, W> {
    fn brightness(&self, q: NodeKey) -> f64 {
        match self.previous {
            None => self.world.emission(q.surface as usize).abs(),
            Some(sols) => sols
                .iter()
                .map(|sol| sol.max_abs_over(q, &self.rule.samples))
                .fold(0.0, f64::max),
        }
    }

    fn area(&self, key: NodeKey) -> f64 {
        let dim = self.world.dim();
        let (_, w) = key.param_box(dim);
        self.world.area(key.surface as usize) * w.powi(dim as i32)
    }
}

/// The quadrature error a link from `q` may have this pass: a tenth of the
/// power the oracle lets a link neglect, eps · Φ / (10 ρ max|B_q|) in
/// ∫∫ G dA dA (eps = 0: exact; infinite where ρ B_q = 0, the cheapest rule,
/// recomputed once B_q > 0).
pub(super) fn link_tolerance<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    q: NodeKey,
    rho: f64,
) -> f64 {
    let bq = brightness(ctx, cache, q);
    let tolerance = 0.1 * ctx.params.eps * ctx.phi_total / (rho * bq);
    if ctx.params.eps > 0.0 && tolerance >= 0.0 {
        tolerance
    } else {
        0.0
    }
}

/// The quadrature tolerance to compute (p, q)'s coefficients to, or None
/// when the cached ones suffice ([`link_tolerance`]). Coefficients are
/// computed to half of it, so that the next passes (whose brightness
/// differs a little) reuse them.
fn coefficients_needed<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    p: NodeKey,
    q: NodeKey,
    rho: f64,
) -> Option<f64> {
    let tolerance = link_tolerance(ctx, cache, q, rho);
    match cache.coeffs.get(&(p, q)) {
        Some(&(used, _)) if used <= tolerance => None,
        _ => Some(0.5 * tolerance),
    }
}

/// Appends the link (p, q) with ρ_p times its cached coefficients, unless
/// they are all zero.
fn push_link(cache: &SurfaceCache, p: NodeKey, q: NodeKey, rho: f64, out: &mut Vec<Link>) {
    if let Some(k) = link_block(&cache.coeffs[&(p, q)].1, rho) {
        out.push(Link { recv: p, src: q, k });
    }
}

/// A link's coefficients, ρ_p times the world's, or None when they are all
/// zero (no link is made).
pub(super) fn link_block(coefficients: &[f64], rho: f64) -> Option<Vec<f64>> {
    let k: Vec<f64> = coefficients.iter().map(|x| x * rho).collect();
    k.iter().any(|&x| x != 0.0).then_some(k)
}

/// max|B_q| of this pass, cached.
fn brightness<W: World + ?Sized>(ctx: &Ctx<'_, W>, cache: &mut SurfaceCache, q: NodeKey) -> f64 {
    *cache
        .brightness
        .entry(q)
        .or_insert_with(|| ctx.brightness(q))
}

/// Caches the brightness of every node in `nodes` not cached yet, computed
/// in parallel.
pub(super) fn prefetch_brightness<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    nodes: impl Iterator<Item = NodeKey>,
) {
    let mut todo: Vec<NodeKey> = nodes
        .filter(|q| !cache.brightness.contains_key(q))
        .collect();
    todo.sort_unstable();
    todo.dedup();
    let values: Vec<f64> = todo.par_iter().map(|&q| ctx.brightness(q)).collect();
    cache.brightness.extend(todo.into_iter().zip(values));
}

/// The oracle's measures of a pair (no caching).
fn pair_info<W: World + ?Sized>(ctx: &Ctx<'_, W>, p: NodeKey, q: NodeKey) -> PairInfo {
    let world = ctx.world;
    let vis = world.visibility(p, q);
    let measure = match ctx.params.oracle {
        Oracle::Kernel => ask_oracle(world, ctx.rule, p, q),
        Oracle::Geometric => ask_geometric(world, ctx.basis, p, q),
    };
    PairInfo {
        measure,
        vis,
        near_singular: world.touching(p, q),
    }
}

/// Caches `info` for (p, q) and counts its work.
fn store_info(cache: &mut SurfaceCache, p: NodeKey, q: NodeKey, info: PairInfo) {
    cache.kernel_evaluations += info.measure.kernel_evaluations;
    cache.rays += info.vis.rays;
    cache.info.insert((p, q), info);
}

/// What ProjectKernel does with a pair.
#[derive(Debug, Clone, Copy)]
enum Decision {
    /// Link the pair here.
    Link,
    /// Subdivide the receiver and/or the source. `priority` is the pair's
    /// δ (or, where it is forced or eps = 0, the energy it carries): the
    /// order in which a link budget refines.
    Split {
        split_p: bool,
        split_q: bool,
        priority: f64,
    },
}

/// The oracle's verdict on (p, q), cached per receiver surface.
fn decide<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    p: NodeKey,
    q: NodeKey,
) -> Decision {
    let world = ctx.world;
    let l = ctx.params.max_level;
    if p.level >= l && q.level >= l {
        return Decision::Link;
    }
    let rho = world.reflectance(p.surface as usize);
    let info = match cache.info.get(&(p, q)) {
        Some(&info) => info,
        None => {
            let info = pair_info(ctx, p, q);
            store_info(cache, p, q, info);
            info
        }
    };
    let bq = brightness(ctx, cache, q);
    let budget = ctx.params.eps * ctx.phi_total;
    // M_M pairs at the singularity split down to L, except where all the
    // light they can carry is within the budget: their transport is at
    // most min(A_p, A_q) (F ≤ 1 both ways), whatever the oracle's samples
    // say near the singularity.
    let forced = ctx.basis.family() == Family::Multiwavelet
        && ctx.basis.m() > 1
        && info.near_singular
        && (ctx.params.eps == 0.0 || rho * bq * ctx.area(p).min(ctx.area(q)) > budget);
    let delta = rho * bq * info.measure.misfit * info.vis.fraction;
    let energy = rho * bq * info.measure.transport.abs();
    let partial = if info.vis.exact { 0.0 } else { energy };
    // eps = 0 links every pair that carries light at the finest level,
    // even where the oracle's samples happen to see no kernel at all.
    let smooth = if ctx.params.eps == 0.0 {
        bq == 0.0
    } else {
        delta <= budget && partial <= budget
    };
    if !forced && smooth {
        return Decision::Link;
    }
    let split_p = p.level < l
        && (q.level >= l || ctx.params.split == Split::Both || ctx.area(p) >= ctx.area(q));
    let split_q = q.level < l && (p.level >= l || ctx.params.split == Split::Both || !split_p);
    let priority = if forced || ctx.params.eps == 0.0 {
        energy.max(delta)
    } else {
        delta.max(partial)
    };
    Decision::Split {
        split_p,
        split_q,
        priority,
    }
}

/// The child pairs of a split.
fn child_pairs(
    dim: usize,
    p: NodeKey,
    q: NodeKey,
    split_p: bool,
    split_q: bool,
) -> Vec<(NodeKey, NodeKey)> {
    match (split_p, split_q) {
        (true, true) => p
            .children(dim)
            .flat_map(|c| q.children(dim).map(move |d| (c, d)))
            .collect(),
        (true, false) => p.children(dim).map(|c| (c, q)).collect(),
        (false, true) => q.children(dim).map(|d| (p, d)).collect(),
        (false, false) => unreachable!("a pair below level L is always split"),
    }
}

/// ProjectKernel(p, q) for every source of receiver surface `ps`, then the
/// coefficients of every linked pair ([`links_of`]). Each pair's measures
/// and coefficients depend on the pair and the pass alone, so the links
/// (sorted by receiver, then source) do not depend on the thread count.
fn project_surface<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    ps: usize,
) -> (Vec<Link>, usize) {
    let linked = linked_pairs(ctx, cache, ps);
    (links_of(ctx, cache, ps, &linked), linked.len())
}

/// The pairs ProjectKernel links for every source of receiver surface
/// `ps`, sorted, breadth first: the oracle measures and brightnesses a
/// level of pairs needs are computed in parallel; the decisions in between
/// are taken in order.
pub(super) fn linked_pairs<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    ps: usize,
) -> Vec<(NodeKey, NodeKey)> {
    let world = ctx.world;
    let (dim, l) = (world.dim(), ctx.params.max_level);
    let mut frontier: Vec<(NodeKey, NodeKey)> = (0..world.surface_count())
        .filter(|&q| q != ps && world.can_interact(ps, q))
        .map(|q| (NodeKey::root(ps), NodeKey::root(q)))
        .collect();
    let mut linked = Vec::new();
    while !frontier.is_empty() {
        let missing: Vec<(NodeKey, NodeKey)> = frontier
            .iter()
            .copied()
            .filter(|&(p, q)| (p.level < l || q.level < l) && !cache.info.contains_key(&(p, q)))
            .collect();
        let infos: Vec<PairInfo> = missing
            .par_iter()
            .map(|&(p, q)| pair_info(ctx, p, q))
            .collect();
        for (&(p, q), info) in missing.iter().zip(infos) {
            store_info(cache, p, q, info);
        }
        prefetch_brightness(ctx, cache, frontier.iter().map(|&(_, q)| q));
        let mut next = Vec::new();
        for (p, q) in frontier {
            match decide(ctx, cache, p, q) {
                Decision::Link => linked.push((p, q)),
                Decision::Split {
                    split_p, split_q, ..
                } => next.extend(child_pairs(dim, p, q, split_p, split_q)),
            }
        }
        frontier = next;
    }
    linked.sort_unstable();
    linked
}

/// The links of the sorted pairs `linked` of receiver surface `ps`: ρ_p
/// times the world's coefficients, those not cached to the tolerance the
/// pass needs computed in parallel (each depends on its pair and tolerance
/// alone). The world's integrator applies visibility itself; a pair it
/// finds fully hidden, or with G ≡ 0, gets no link.
fn links_of<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    ps: usize,
    linked: &[(NodeKey, NodeKey)],
) -> Vec<Link> {
    let rho = ctx.world.reflectance(ps);
    prefetch_brightness(ctx, cache, linked.iter().map(|&(_, q)| q));
    let todo: Vec<((NodeKey, NodeKey), f64)> = linked
        .iter()
        .filter_map(|&(p, q)| coefficients_needed(ctx, cache, p, q, rho).map(|t| ((p, q), t)))
        .collect();
    let computed: Vec<_> = todo
        .par_iter()
        .map(|&((p, q), t)| ctx.world.link_coefficients_within(ctx.basis, p, q, t))
        .collect();
    for (&(key, t), c) in todo.iter().zip(computed) {
        cache.kernel_evaluations += c.kernel_evaluations;
        cache.rays += c.rays;
        cache.coeffs.insert(key, (t, c.k));
    }
    let mut links = Vec::with_capacity(linked.len());
    for &(p, q) in linked {
        push_link(cache, p, q, rho, &mut links);
    }
    links
}

/// A pair waiting in the budgeted refinement queue: largest δ first, ties
/// broken by the node keys (deterministic).
#[derive(Debug, Clone, Copy)]
struct Queued {
    priority: f64,
    p: NodeKey,
    q: NodeKey,
    split_p: bool,
    split_q: bool,
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Queued {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.priority
            .total_cmp(&other.priority)
            .then_with(|| (other.p, other.q).cmp(&(self.p, self.q)))
    }
}

/// Refinement under a link budget: pairs are refined in order of δ from
/// one global queue; when splitting the next pair would take the number of
/// links (linked pairs plus queued ones) past `max_links`, every queued pair
/// is linked where it stands. Returns the links per receiver surface and
/// whether the budget cut refinement short.
fn refine_pass_budgeted<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    caches: &mut [SurfaceCache],
    max_links: usize,
) -> (Vec<Vec<Link>>, bool) {
    let world = ctx.world;
    let dim = world.dim();
    let mut linked: Vec<Vec<(NodeKey, NodeKey)>> = vec![Vec::new(); caches.len()];
    let mut heap = std::collections::BinaryHeap::new();
    let consider = |p: NodeKey,
                    q: NodeKey,
                    caches: &mut [SurfaceCache],
                    linked: &mut Vec<Vec<(NodeKey, NodeKey)>>,
                    heap: &mut std::collections::BinaryHeap<Queued>| {
        match decide(ctx, &mut caches[p.surface as usize], p, q) {
            Decision::Link => linked[p.surface as usize].push((p, q)),
            Decision::Split {
                split_p,
                split_q,
                priority,
            } => heap.push(Queued {
                priority,
                p,
                q,
                split_p,
                split_q,
            }),
        }
    };
    for c in caches.iter_mut() {
        c.brightness.clear();
        // Its links are not an unbudgeted pass's to reuse.
        c.last_links = None;
    }
    for p in 0..world.surface_count() {
        if world.reflectance(p) == 0.0 {
            continue;
        }
        for q in 0..world.surface_count() {
            if q != p && world.can_interact(p, q) {
                consider(
                    NodeKey::root(p),
                    NodeKey::root(q),
                    caches,
                    &mut linked,
                    &mut heap,
                );
            }
        }
    }
    let mut count: usize = linked.iter().map(Vec::len).sum::<usize>() + heap.len();
    let mut cut = count > max_links;
    while !cut {
        let Some(item) = heap.pop() else { break };
        let children = child_pairs(dim, item.p, item.q, item.split_p, item.split_q);
        if count - 1 + children.len() > max_links {
            heap.push(item);
            cut = true;
            break;
        }
        // Each child is either linked or queued: one pair becomes n.
        count = count - 1 + children.len();
        for (c, d) in children {
            consider(c, d, caches, &mut linked, &mut heap);
        }
    }
    for item in heap.into_vec() {
        linked[item.p.surface as usize].push((item.p, item.q));
    }
    let links = caches
        .par_iter_mut()
        .zip(linked.par_iter_mut())
        .enumerate()
        .map(|(ps, (cache, pairs))| {
            pairs.sort();
            links_of(ctx, cache, ps, pairs)
        })
        .collect();
    (links, cut)
}

/// One refinement pass over every interacting surface pair, in parallel per
/// receiver surface. Returns the links sorted by (receiver, source), and
/// whether every surface's links are the last pass's.
///
/// A receiver's decisions and coefficients depend on the pass only through
/// the brightness of the source nodes it reads (the oracle's measures are
/// cached). When each of those is bit for bit what the last pass read, the
/// last pass's links are reused: the same links the traversal would build.
///
/// With `cap`, the pass is abandoned (None) as soon as its linked pairs
/// (counted as the budgeted queue counts them, zero links included) pass
/// `cap`; whether that happens does not depend on the thread count.
fn refine_pass<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    caches: &mut [SurfaceCache],
    observer: &dyn Observer,
    cap: Option<usize>,
) -> Option<(Vec<Vec<Link>>, bool)> {
    let world = ctx.world;
    let total = std::sync::atomic::AtomicUsize::new(0);
    let over = |t: usize| cap.is_some_and(|c| t > c);
    let passes: Vec<(Vec<Link>, bool)> = caches
        .par_iter_mut()
        .enumerate()
        .map(|(p, cache)| {
            if world.reflectance(p) == 0.0 {
                cache.brightness.clear();
                return (Vec::new(), true);
            }
            if over(total.load(std::sync::atomic::Ordering::Relaxed)) {
                return (Vec::new(), false);
            }
            let unchanged = cache.last_links.is_some()
                && cache
                    .brightness
                    .par_iter()
                    .all(|(&q, &b)| ctx.brightness(q).to_bits() == b.to_bits());
            let (links, pairs) = match (unchanged, &cache.last_links) {
                (true, Some((links, n))) => (links.clone(), *n),
                _ => {
                    cache.brightness.clear();
                    let (links, n) = project_surface(ctx, cache, p);
                    cache.last_links = Some((links.clone(), n));
                    (links, n)
                }
            };
            total.fetch_add(pairs, std::sync::atomic::Ordering::Relaxed);
            observer.surface_refined();
            (links, unchanged)
        })
        .collect();
    if over(total.into_inner()) {
        return None;
    }
    let all_reused = passes.iter().all(|(_, reused)| *reused);
    Some((
        passes.into_iter().map(|(links, _)| links).collect(),
        all_reused,
    ))
}

/// The links of one receiver surface as tree ids, their n×n coefficient
/// blocks stored one after another.
#[derive(Debug, Clone, Default)]
struct SurfaceLinks {
    ends: Vec<(u32, u32)>,
    k: Vec<f64>,
}

/// Gather of one link: `g_r += K b_s` (K row-major n×n).
pub(super) fn gather_link(k: &[f64], bs: &[f64], gr: &mut [f64]) {
    let n = bs.len();
    for (a, ga) in gr.iter_mut().enumerate() {
        *ga += k[a * n..(a + 1) * n]
            .iter()
            .zip(bs)
            .map(|(x, y)| x * y)
            .sum::<f64>();
    }
}

/// The link hierarchy as an operator: pull → gather → push (§6.1, §7.2).
///
/// The unknowns are the leaf coefficients of every surface, surface-major.
pub struct HierarchicalOperator {
    pub tree: Tree,
    blocks: ChildBlocks,
    n: usize,
    /// Per receiver surface, its links.
    links: Vec<SurfaceLinks>,
    /// Leaf ids of each surface, and their offset in the unknown vector.
    pub leaves: Vec<Vec<u32>>,
    pub(super) offsets: Vec<usize>,
    /// Every node id of each surface, parents before children.
    pub(super) order: Vec<Vec<u32>>,
}

impl HierarchicalOperator {
    pub fn new(basis: &Basis, dim: usize, surfaces: usize, links: &[Vec<Link>]) -> Self {
        let keys = links
            .iter()
            .flatten()
            .flat_map(|l| [l.recv, l.src].into_iter());
        let mut op = Self::without_links(basis, dim, surfaces, keys);
        for l in links.iter().flatten() {
            let r = op.tree.id(l.recv).expect("link endpoints are in the tree");
            let s = op.tree.id(l.src).expect("link endpoints are in the tree");
            let to = &mut op.links[l.recv.surface as usize];
            to.ends.push((r, s));
            to.k.extend_from_slice(&l.k);
        }
        op
    }

    /// The tree of the link endpoints `keys`, its leaves and node order,
    /// with no links stored (the streamed solve gathers without them).
    pub(super) fn without_links(
        basis: &Basis,
        dim: usize,
        surfaces: usize,
        keys: impl IntoIterator<Item = NodeKey>,
    ) -> Self {
        let tree = Tree::from_keys(dim, surfaces, keys);
        let order: Vec<Vec<u32>> = (0..surfaces).map(|s| tree.surface_nodes(s)).collect();
        let leaves: Vec<Vec<u32>> = order
            .iter()
            .map(|o| {
                o.iter()
                    .copied()
                    .filter(|&i| tree.nodes[i as usize].first_child.is_none())
                    .collect()
            })
            .collect();
        let n = coeffs_per_node(basis, dim);
        let mut offsets = vec![0; surfaces + 1];
        for s in 0..surfaces {
            offsets[s + 1] = offsets[s] + leaves[s].len() * n;
        }
        HierarchicalOperator {
            blocks: ChildBlocks::new(basis, dim),
            tree,
            n,
            links: vec![SurfaceLinks::default(); surfaces],
            leaves,
            offsets,
            order,
        }
    }

    pub fn link_count(&self) -> usize {
        self.links.iter().map(|l| l.ends.len()).sum()
    }

    /// Pull: B at every node from the leaf coefficients (analysis with D).
    pub fn pull(&self, x: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; self.tree.len() * self.n];
        for s in 0..self.leaves.len() {
            self.pull_surface(s, x, &mut b);
        }
        b
    }

    /// Pull within surface `s` only (its nodes of `b`).
    fn pull_surface(&self, s: usize, x: &[f64], b: &mut [f64]) {
        let n = self.n;
        for (i, &leaf) in self.leaves[s].iter().enumerate() {
            let off = self.offsets[s] + i * n;
            b[leaf as usize * n..(leaf as usize + 1) * n].copy_from_slice(&x[off..off + n]);
        }
        let mut acc = vec![0.0; n];
        for &id in self.order[s].iter().rev() {
            if let Some(ch) = self.tree.children(id) {
                acc.iter_mut().for_each(|v| *v = 0.0);
                for (slot, c) in ch.enumerate() {
                    let child = &b[c as usize * n..(c as usize + 1) * n];
                    self.blocks.pull_add(slot, child, &mut acc);
                }
                b[id as usize * n..(id as usize + 1) * n].copy_from_slice(&acc);
            }
        }
    }

    /// Gather and push for receiver surface `s` into `g`, whose nodes of
    /// `s` are zeroed first (other surfaces' nodes are left alone).
    fn gather_push_surface(&self, s: usize, b: &[f64], g: &mut [f64]) {
        let n = self.n;
        for &id in &self.order[s] {
            g[id as usize * n..(id as usize + 1) * n]
                .iter_mut()
                .for_each(|v| *v = 0.0);
        }
        self.gather(s, b, g);
        self.push(s, g);
    }

    /// Gather over the links of receiver surface `s` into `g` (node-indexed).
    fn gather(&self, s: usize, b: &[f64], g: &mut [f64]) {
        let n = self.n;
        let links = &self.links[s];
        for (&(r, src), k) in links.ends.iter().zip(links.k.chunks_exact(n * n)) {
            let bs = &b[src as usize * n..(src as usize + 1) * n];
            gather_link(k, bs, &mut g[r as usize * n..(r as usize + 1) * n]);
        }
    }

    /// Push within surface `s`: `g_c += P_cᵀ g_parent` from the root down.
    pub(super) fn push(&self, s: usize, g: &mut [f64]) {
        let n = self.n;
        for &id in &self.order[s] {
            if let Some(ch) = self.tree.children(id) {
                let parent = g[id as usize * n..(id as usize + 1) * n].to_vec();
                for (slot, c) in ch.enumerate() {
                    self.blocks.push_add(
                        slot,
                        &parent,
                        &mut g[c as usize * n..(c as usize + 1) * n],
                    );
                }
            }
        }
    }

    /// The gathered-and-pushed inner products at every node of surface `s`.
    pub fn gathered(&self, s: usize, b: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.tree.len() * self.n];
        self.gather(s, b, &mut g);
        self.push(s, &mut g);
        g
    }

    /// The leaf coefficients of `prev`'s radiosity, projected onto this
    /// tree's leaves (a warm start for the next solve).
    pub fn project(&self, basis: &Basis, prev: &Solution) -> Vec<f64> {
        let n = self.n;
        let dim = self.tree.dim;
        let rule = basis.product_rule(1);
        let mut x = vec![0.0; self.len()];
        let mut phi = vec![0.0; n];
        for s in 0..self.leaves.len() {
            for (i, &leaf) in self.leaves[s].iter().enumerate() {
                let key = self.tree.nodes[leaf as usize].key;
                let (lo, w) = key.param_box(dim);
                let off = self.offsets[s] + i * n;
                let measure = w.powi(dim as i32);
                let mut add = |p: [f64; 2], wt: f64| {
                    let b = prev.eval(s, p);
                    prev.node_functions(key, p, &mut phi);
                    for a in 0..n {
                        x[off + a] += wt * measure * b * phi[a];
                    }
                };
                for (&u, &wu) in rule.nodes.iter().zip(&rule.weights) {
                    if dim == 1 {
                        add([lo[0] + w * u, 0.0], wu);
                    } else {
                        for (&v, &wv) in rule.nodes.iter().zip(&rule.weights) {
                            add([lo[0] + w * u, lo[1] + w * v], wu * wv);
                        }
                    }
                }
            }
        }
        x
    }

    /// The emission coefficients at the leaves.
    pub fn emission(&self, basis: &Basis, world: &dyn EmissionSource) -> Vec<f64> {
        let n = self.n;
        let dim = self.tree.dim;
        let mut e = vec![0.0; self.len()];
        for s in 0..self.leaves.len() {
            for (i, &leaf) in self.leaves[s].iter().enumerate() {
                let (_, w) = self.tree.nodes[leaf as usize].key.param_box(dim);
                let off = self.offsets[s] + i * n;
                constant_coefficients(basis, dim, w, world.emission_of(s), &mut e[off..off + n]);
            }
        }
        e
    }
}

/// Emission per surface (an object-safe slice of [`World`]).
pub trait EmissionSource {
    fn emission_of(&self, surface: usize) -> f64;
}

impl<W: World + ?Sized> EmissionSource for W {
    fn emission_of(&self, surface: usize) -> f64 {
        self.emission(surface)
    }
}

impl Operator for HierarchicalOperator {
    fn len(&self) -> usize {
        *self.offsets.last().unwrap_or(&0)
    }
    fn blocks(&self) -> Vec<std::ops::Range<usize>> {
        self.offsets.windows(2).map(|w| w[0]..w[1]).collect()
    }
    fn apply_block(&self, block: usize, x: &[f64], out: &mut [f64]) {
        let b = self.pull(x);
        let g = self.gathered(block, &b);
        let n = self.n;
        for (i, &leaf) in self.leaves[block].iter().enumerate() {
            out[i * n..(i + 1) * n].copy_from_slice(&g[leaf as usize * n..(leaf as usize + 1) * n]);
        }
    }
    /// Gather in parallel per receiver surface (each thread keeps one
    /// node-indexed buffer and touches only the receiver's nodes), then
    /// push; the output is independent of the thread count.
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        let b = self.pull(x);
        let n = self.n;
        let len = self.tree.len() * n;
        let parts: Vec<Vec<f64>> = (0..self.leaves.len())
            .into_par_iter()
            .map_init(
                || vec![0.0; len],
                |g, s| {
                    self.gather_push_surface(s, &b, g);
                    let mut part = Vec::with_capacity(self.leaves[s].len() * n);
                    for &leaf in &self.leaves[s] {
                        part.extend_from_slice(&g[leaf as usize * n..(leaf as usize + 1) * n]);
                    }
                    part
                },
            )
            .collect();
        for (s, part) in parts.into_iter().enumerate() {
            out[self.offsets[s]..self.offsets[s + 1]].copy_from_slice(&part);
        }
    }

    /// Gauss–Seidel with one pull per sweep: after block `s` is updated only
    /// surface `s` is pulled again, so a sweep costs O(links + nodes), not
    /// O(surfaces · nodes).
    fn gauss_seidel_sweep(&self, e: &[f64], x: &mut [f64], scale: &[f64]) {
        let n = self.n;
        let mut b = self.pull(x);
        let mut g = vec![0.0; self.tree.len() * n];
        for (s, &f) in scale.iter().enumerate().take(self.leaves.len()) {
            self.gather_push_surface(s, &b, &mut g);
            for (i, &leaf) in self.leaves[s].iter().enumerate() {
                let off = self.offsets[s] + i * n;
                for a in 0..n {
                    let o = g[leaf as usize * n + a];
                    x[off + a] = e[off + a] + if f == 1.0 { o } else { f * o };
                }
            }
            self.pull_surface(s, x, &mut b);
        }
    }
}

/// The outcome of refine + solve.
pub struct HierarchicalSolve {
    /// Channel 0 (the whole solution of a grey scene).
    pub solution: Solution,
    /// One solution per colour channel: 1 for grey scenes, 3 (r, g, b) for
    /// colour scenes. The links are shared by the channels.
    pub channels: Vec<Solution>,
    pub links: Vec<Link>,
    pub counters: Counters,
    pub converged: bool,
    /// True when `max_links` cut refinement short (in the last pass).
    pub budget_cut: bool,
}

/// Bytes held by a solve's nodes and links (stats.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct MemoryUse {
    /// Node arenas and index, and every channel's B and G coefficients.
    pub node_bytes: u64,
    /// Links and their coefficients.
    pub link_bytes: u64,
}

impl HierarchicalSolve {
    /// What the nodes and links hold (the trees are counted once per channel
    /// solution, as they are stored).
    pub fn memory(&self) -> MemoryUse {
        use std::mem::size_of;
        let node_bytes = self
            .channels
            .iter()
            .map(|sol| {
                let nodes = sol.tree.len() as u64;
                nodes * (size_of::<super::tree::Node>() + 2 * size_of::<(NodeKey, u32)>()) as u64
                    + 8 * (sol.b.len() + sol.g.len()) as u64
            })
            .sum();
        let link_bytes = self
            .links
            .iter()
            .map(|l| (size_of::<Link>() + 8 * l.k.len()) as u64)
            .sum();
        MemoryUse {
            node_bytes,
            link_bytes,
        }
    }
}

/// Top-down projection with brightness refinement, then a final solve.
///
/// The links carry the largest-channel reflectance; each colour channel
/// solves with them scaled per receiver by `ρ_c / ρ_max` and its own
/// emission. The oracle weights brightness by the largest channel.
pub fn project_kernel<W: World>(
    world: &W,
    basis: &Basis,
    params: &RefineParams,
    solve_params: &SolveParams,
) -> HierarchicalSolve {
    project_kernel_observed(world, basis, params, solve_params, &Silent)
}

/// [`project_kernel`], reporting progress to `observer`.
pub fn project_kernel_observed<W: World>(
    world: &W,
    basis: &Basis,
    params: &RefineParams,
    solve_params: &SolveParams,
    observer: &dyn Observer,
) -> HierarchicalSolve {
    let dim = world.dim();
    let surfaces = world.surface_count();
    let channels = world.channels();
    let rule = OracleRule::new(basis);
    let phi_total: f64 = (0..surfaces)
        .map(|s| world.emission(s) * world.area(s))
        .sum();
    let mut caches: Vec<SurfaceCache> = (0..surfaces).map(|_| SurfaceCache::default()).collect();
    let mut counters = Counters::default();
    let mut previous: Option<Vec<Solution>> = None;
    let mut previous_keys: Option<Vec<(NodeKey, NodeKey)>> = None;
    let mut result = None;
    let mut budget_cut = false;
    let mut queue_only = false;
    for pass in 0..params.max_passes.max(1) {
        let t0 = Instant::now();
        observer.pass_started(pass, surfaces);
        let ctx = Ctx {
            world,
            basis,
            rule: &rule,
            params,
            phi_total,
            previous: previous.as_deref(),
        };
        // With a budget, the unbudgeted pass first: when it stays within
        // the budget its links are exactly the budgeted pass's (that never
        // cuts then, tests/refine_budget.rs), and it is faster. When it
        // passes the budget, it is abandoned and every cache is dropped, so
        // that the budgeted pass sees the same state for any thread count.
        let attempt = if queue_only {
            None
        } else {
            refine_pass(&ctx, &mut caches, observer, params.max_links)
        };
        let links = match attempt {
            Some((links, reused)) => {
                budget_cut = false;
                if reused && result.is_some() {
                    // The last pass's links, and so its solution.
                    counters.refine_seconds += t0.elapsed().as_secs_f64();
                    break;
                }
                links
            }
            None => {
                let max = params.max_links.expect("only a capped pass is abandoned");
                if !queue_only {
                    // Its work is not counted either: how far it got
                    // depends on the thread count, and the counters must
                    // not. Later passes go straight to the queue.
                    for c in caches.iter_mut() {
                        *c = SurfaceCache::default();
                    }
                    queue_only = true;
                }
                let (links, cut) = refine_pass_budgeted(&ctx, &mut caches, max);
                budget_cut = cut;
                links
            }
        };
        let keys: Vec<(NodeKey, NodeKey)> =
            links.iter().flatten().map(|l| (l.recv, l.src)).collect();
        let op = HierarchicalOperator::new(basis, dim, surfaces, &links);
        counters.refine_seconds += t0.elapsed().as_secs_f64();
        counters.refine_passes += 1;
        let t1 = Instant::now();
        let e_max = op.emission(basis, world);
        let blocks = op.blocks();
        let n = coeffs_per_node(basis, dim);
        let mut solutions = Vec::with_capacity(channels);
        let mut converged = true;
        let mut residual = 0.0f64;
        for c in 0..channels {
            observer.solving(pass, keys.len(), c, channels);
            let rho_scale: Vec<f64> = (0..surfaces)
                .map(|s| world.reflectance_colour(s).ratio(c))
                .collect();
            let e_scale: Vec<f64> = (0..surfaces)
                .map(|s| world.emission_colour(s).ratio(c))
                .collect();
            let op_c = ScaledOperator {
                inner: &op,
                scale: rho_scale,
            };
            let e = scale_blocks(&blocks, &e_max, &e_scale);
            let x0 = previous
                .as_ref()
                .map(|prev| op.project(basis, &prev[c.min(prev.len() - 1)]));
            let report = solve_from(&op_c, &e, x0.as_deref(), solve_params);
            counters.iterations += report.iterations as u64;
            converged &= report.converged;
            residual = residual.max(report.last_change);
            let b_nodes = op.pull(&report.x);
            let mut g_nodes = vec![0.0; op.tree.len() * n];
            for s in 0..surfaces {
                op.gather_push_surface(s, &b_nodes, &mut g_nodes);
                let f = op_c.scale[s];
                if f != 1.0 {
                    for &id in &op.order[s] {
                        let r = id as usize * n..(id as usize + 1) * n;
                        g_nodes[r].iter_mut().for_each(|v| *v *= f);
                    }
                }
            }
            solutions.push(Solution::new(
                basis.clone(),
                op.tree.clone(),
                params.max_level,
                (0..surfaces)
                    .map(|s| world.emission_colour(s).channel(c))
                    .collect(),
                b_nodes,
                g_nodes,
            ));
        }
        counters.solve_seconds += t1.elapsed().as_secs_f64();
        counters.residual = residual;
        let unchanged = previous_keys.as_ref() == Some(&keys);
        counters.links = keys.len() as u64;
        counters.leaves = op.leaves.iter().map(|l| l.len() as u64).sum();
        result = Some((links.into_iter().flatten().collect::<Vec<_>>(), converged));
        previous = Some(solutions);
        previous_keys = Some(keys);
        if unchanged {
            break;
        }
    }
    counters.kernel_evaluations = caches.iter().map(|c| c.kernel_evaluations).sum();
    counters.visibility_rays = caches.iter().map(|c| c.rays).sum();
    let (links, converged) = result.expect("at least one pass");
    let channels = previous.expect("at least one pass");
    HierarchicalSolve {
        solution: channels[0].clone(),
        channels,
        links,
        counters,
        converged,
        budget_cut,
    }
}
