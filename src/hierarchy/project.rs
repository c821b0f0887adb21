//! ProjectKernel (§6.2, §7.3): the oracle's decision on a pair, and the
//! links of one receiver surface.
//!
//! ```text
//! ProjectKernel(p, q):
//!   if ask_oracle(p, q) says smooth, or neither can split (level L, or
//!   children below RefineParams::min_area): link(p, q)
//!   else recurse on the children (both nodes, or the larger one)
//! ```
//!
//! The pair (p, q) is linked iff `δ = ρ_p · max|B_q| · ∫∫|G − Ĝ| ≤ eps · Φ`
//! (Φ = Σ E_i A_i; with the transfer oracle `δ = ρ_p · (max|B_q| ·
//! ∫_p|∫_q (G − Ĝ)| + osc_q B · ∫∫|G − Ĝ|)`, [`Oracle::Transfer`]), no
//! partially visible transfer `ρ_p·max|B_q|·∫∫G` exceeds
//! `eps · Φ`, and, where the basis asks for it
//! ([`Basis::splits_singular_pairs`], M_M), the pair is not at the kernel's
//! singularity (there the oracle forces subdivision to level L). Pairs with
//! ρ_p = 0 or G ≡ 0 get nothing.
//!
//! Work runs in parallel per receiver surface; each surface keeps its own
//! cache of oracle measures and link coefficients, so results do not depend
//! on the thread count.

use std::sync::Arc;

use rustc_hash::FxHashMap as HashMap;

use rayon::prelude::*;

use super::oracle::{
    ask_geometric, ask_oracle, ask_oracle_sampled, ask_transfer, OracleMeasure, OracleRule,
    OracleSamples,
};
use super::params::{Observer, Oracle, RefineParams, Split};
use super::settled::Settled;
use super::solution::Solution;
use super::{Domain, NodeKey, Visibility, World};
use crate::basis::Basis;

pub use super::link::{Block, Link};

/// What the oracle measured of a pair, kept for its link: the kernel at
/// the tensor nodes of both, the transfer oracle's closed-form transfer at
/// the receiver's, and the pair's visibility with the occluders the world
/// found for it ([`World::visibility_seen`]), so that the link need not
/// look for them again.
#[derive(Debug)]
struct PairSamples {
    kernel: Vec<f64>,
    transfer: Option<Vec<f64>>,
    seen: Option<(Visibility, Vec<usize>)>,
}

#[derive(Debug, Clone, Copy)]
struct PairInfo {
    measure: OracleMeasure,
    vis: Visibility,
    near_singular: bool,
    /// `measure.transfer` is the world's closed form ([`ask_transfer`]).
    closed_form: bool,
}

/// A pair's cached link coefficients: the quadrature tolerance they were
/// computed to, and where ρ_p times them lie in the surface's chunk
/// ([`SurfaceCache::chunk`]; `NO_BLOCK`: all zero, no link).
#[derive(Debug, Clone, Copy)]
struct CachedCoefficients {
    tolerance: f64,
    start: u32,
    /// They took the transfer oracle's samples on the strength of a
    /// constant source: a pass whose source varies recomputes them.
    from_constant: bool,
}

/// Coefficients just computed for a pair, to be cached.
struct Computed {
    pair: (NodeKey, NodeKey),
    tolerance: f64,
    /// ρ_p times the world's coefficients (None: all zero).
    values: Option<Vec<f64>>,
    /// They came from a constant source ([`CachedCoefficients::from_constant`]).
    from_constant: bool,
}

/// [`CachedCoefficients::start`] of coefficients that are all zero.
const NO_BLOCK: u32 = u32::MAX;

/// What a receiver surface's cache keeps of a pair: the oracle's measures
/// (once it has been asked) and the link's coefficients (once linked).
#[derive(Debug, Clone, Copy, Default)]
struct PairEntry {
    info: Option<CachedInfo>,
    coeffs: Option<CachedCoefficients>,
}

/// A pair (p, q) of a receiver surface's cache, packed in 128 bits: p's
/// level and index (p is on the cache's surface), q's surface, level and
/// index. Indices are below 2^40 (flatland's 40 levels; a quad's 4^12),
/// levels below 256. Packed keys order as the pairs do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct PairKey(u128);

impl PairKey {
    const INDEX_BITS: u32 = 40;

    #[inline]
    fn new(p: NodeKey, q: NodeKey) -> PairKey {
        debug_assert!(!p.is_cluster() && !q.is_cluster());
        debug_assert!(p.index < 1 << Self::INDEX_BITS && q.index < 1 << Self::INDEX_BITS);
        let node = |level: u8, index: u64| ((level as u128) << Self::INDEX_BITS) | index as u128;
        PairKey(
            node(p.level, p.index) << 80 | (q.tree.raw() as u128) << 48 | node(q.level, q.index),
        )
    }
}

/// A hash table's bytes by its capacity: an entry and a control byte a
/// slot (a profiling aid, WAVRAD_TRACE).
pub(super) fn table_bytes<K, V>(m: &HashMap<K, V>) -> usize {
    m.capacity() * (std::mem::size_of::<(K, V)>() + 1)
}

/// Per-receiver-surface caches, kept across refinement passes (but
/// `brightness`, which depends on the previous solution, per pass).
///
/// The pairs of earlier passes lie in a sorted vector ([`Settled`]); a
/// pass's new ones are merged into it when the surface's pass ends.
#[derive(Debug, Default)]
pub(super) struct SurfaceCache {
    /// Per pair the oracle has seen: its measures and, once linked, the
    /// link's coefficients (ρ_p times the world's) and the quadrature
    /// tolerance they were computed to.
    pairs: Settled<PairKey, PairEntry>,
    /// Every cached block of this surface, one after another: the links
    /// made from them share it ([`Block`]).
    chunk: Option<Arc<[f64]>>,
    /// This pass's brightness of the source nodes read so far.
    brightness: HashMap<NodeKey, Brightness>,
    /// The brightness the last unbudgeted pass read (what its links depend
    /// on), sorted.
    brightness_read: Vec<(NodeKey, Brightness)>,
    /// The kernel oracle's samples of the pairs this pass linked, for
    /// [`World::link_coefficients_sampled`] (dropped once used).
    samples: HashMap<(NodeKey, NodeKey), PairSamples>,
    /// The links (and linked pairs) of the last unbudgeted pass, kept to
    /// be reused as they are when no brightness it read has changed.
    last_links: Option<(Arc<Vec<Link>>, usize)>,
    /// The seeds the clusters gave the last unbudgeted pass (None without
    /// clusters): its links are reused only for the same seeds.
    last_seeds: Option<(usize, u64)>,
    pub(super) kernel_evaluations: u64,
    pub(super) rays: u64,
}

impl SurfaceCache {
    /// Entries of each cache: (pairs with oracle measures, pairs with
    /// coefficients, brightness, kept samples, last links) — a profiling
    /// aid (WAVRAD_TRACE).
    pub(super) fn sizes(&self) -> [usize; 5] {
        [
            self.pairs.iter().filter(|(_, e)| e.info.is_some()).count(),
            self.pairs
                .iter()
                .filter(|(_, e)| e.coeffs.is_some())
                .count(),
            self.brightness.len() + self.brightness_read.len(),
            self.samples.len(),
            self.last_links.as_ref().map_or(0, |(l, _)| l.len()),
        ]
    }

    /// Bytes by capacity of the pairs (vector and table), the brightness
    /// (table and vector), the coefficient chunk and the last links — a
    /// profiling aid.
    pub(super) fn bytes(&self) -> [usize; 4] {
        use std::mem::size_of;
        [
            self.pairs.bytes(),
            table_bytes(&self.brightness)
                + self.brightness_read.capacity() * size_of::<(NodeKey, Brightness)>(),
            self.chunk.as_ref().map_or(0, |c| 8 * c.len()),
            self.last_links
                .as_ref()
                .map_or(0, |(l, _)| l.capacity() * size_of::<Link>()),
        ]
    }

    fn entry_mut(&mut self, key: PairKey) -> &mut PairEntry {
        self.pairs.get_or_default(key)
    }

    fn info(&self, p: NodeKey, q: NodeKey) -> Option<CachedInfo> {
        self.pairs.get(&PairKey::new(p, q)).and_then(|e| e.info)
    }

    fn coefficients(&self, p: NodeKey, q: NodeKey) -> Option<CachedCoefficients> {
        self.pairs.get(&PairKey::new(p, q)).and_then(|e| e.coeffs)
    }

    /// Stores the coefficients just computed, `computed` (sorted by pair),
    /// and lays every cached block of this surface out in one new chunk:
    /// those of the `linked` pairs (sorted) first and in their order, so
    /// that the operator reads a surface's links as one run. The old chunk
    /// is freed as its last holders (the last pass's links) go.
    fn store_coefficients(
        &mut self,
        linked: &[(NodeKey, NodeKey)],
        computed: Vec<Computed>,
        len: usize,
    ) {
        /// The start of a block not in the chunk yet.
        const PENDING: u32 = NO_BLOCK - 1;
        if computed.is_empty() {
            return;
        }
        let mut staged: Vec<(PairKey, Vec<f64>)> = Vec::with_capacity(computed.len());
        for Computed {
            pair: (p, q),
            tolerance,
            values,
            from_constant,
        } in computed
        {
            let key = PairKey::new(p, q);
            self.entry_mut(key).coeffs = Some(CachedCoefficients {
                tolerance,
                start: if values.is_some() { PENDING } else { NO_BLOCK },
                from_constant,
            });
            staged.extend(values.map(|v| (key, v)));
        }
        let mut rest: Vec<(PairKey, u32)> = self
            .pairs
            .iter()
            .filter_map(|(&key, e)| {
                e.coeffs
                    .and_then(|c| (c.start != NO_BLOCK).then_some((key, c.start)))
            })
            .collect();
        rest.sort_unstable_by_key(|&(k, _)| k);
        let find = |list: &[(PairKey, u32)], key: PairKey| {
            list.binary_search_by_key(&key, |&(k, _)| k).ok()
        };
        let mut order: Vec<(PairKey, u32)> = linked
            .iter()
            .filter_map(|&(p, q)| find(&rest, PairKey::new(p, q)).map(|i| rest[i]))
            .collect();
        rest.retain(|&(key, _)| find(&order, key).is_none());
        order.extend(rest);
        // Written in place (a TrustedLen iterator allocates the Arc at its
        // size): no second copy of the surface's blocks.
        let mut chunk: Arc<[f64]> = std::iter::repeat_n(0.0, order.len() * len).collect();
        let slots = Arc::get_mut(&mut chunk).expect("a new chunk is not shared");
        let mut starts: Vec<u32> = Vec::with_capacity(order.len());
        for (&(key, start), to) in order.iter().zip(slots.chunks_exact_mut(len.max(1))) {
            starts.push(u32::try_from(starts.len() * len).expect("a chunk fits in u32 values"));
            if start == PENDING {
                let i = staged
                    .binary_search_by_key(&key, |(k, _)| *k)
                    .expect("a pending block is staged");
                to.copy_from_slice(&staged[i].1);
            } else {
                let old = self.chunk.as_ref().expect("a cached block has a chunk");
                to.copy_from_slice(&old[start as usize..start as usize + len]);
            }
        }
        drop(staged);
        self.chunk = Some(chunk);
        for (&(key, _), start) in order.iter().zip(starts) {
            if let Some(c) = self.entry_mut(key).coeffs.as_mut() {
                c.start = start;
            }
        }
    }

    /// Drops this pass's brightness and the last links: a budgeted pass
    /// reads its own brightness, and its links are not an unbudgeted
    /// pass's to reuse.
    pub(super) fn start_budgeted_pass(&mut self) {
        self.brightness.clear();
        self.brightness_read = Vec::new();
        self.last_links = None;
    }
}

/// What a refinement pass reads: the world, the basis and its oracle rule,
/// the parameters, Φ and the previous pass's solution.
pub(super) struct Ctx<'a, W: World + ?Sized> {
    pub(super) world: &'a W,
    pub(super) basis: &'a Basis,
    pub(super) rule: &'a OracleRule,
    pub(super) params: &'a RefineParams,
    pub(super) phi_total: f64,
    /// The previous pass's solution, one per colour channel.
    pub(super) previous: Option<&'a [Solution<W::Domain>]>,
    /// The least brightness a source is taken to have for its links'
    /// quadrature tolerance and the cluster bounds: Ē = Φ / A with
    /// clusters, 0 without (so that `--clusters off` is unchanged). With 0,
    /// a dark source's links take the cheapest rule on the first pass; on a
    /// floor of 30 000 quads some of those (furniture nearly touching)
    /// carried more than they can, and the first solve diverged.
    pub(super) source_floor: f64,
}

/// What the oracle reads of a source node's radiosity this pass: max|B_q|
/// and, for the transfer oracle, its variation over q (0 otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Brightness {
    pub(super) max: f64,
    pub(super) variation: f64,
}

impl Brightness {
    /// Whether `other` is bit for bit the same.
    fn same_bits(self, other: Brightness) -> bool {
        self.max.to_bits() == other.max.to_bits()
            && self.variation.to_bits() == other.variation.to_bits()
    }
}

impl<W: World + ?Sized> Ctx<'_, W> {
    /// max|B| over q's sample points (over the channels) and, with the
    /// transfer oracle, max − min (the largest over the channels; 0 before
    /// the first solve, when B = E is constant per surface), both over the
    /// sample points of every leaf below q ([`Solution::range_below`]): the
    /// detail a link from q does not see lies there.
    fn brightness(&self, q: NodeKey) -> Brightness {
        match self.previous {
            None => Brightness {
                max: self.world.emission(q.surface()).abs(),
                variation: 0.0,
            },
            Some(sols) => {
                let (mut max, mut variation) = (0.0f64, 0.0f64);
                for sol in sols {
                    if self.transfer() {
                        let (lo, hi, abs) = sol.range_below(q, &self.rule.samples);
                        max = max.max(abs);
                        variation = variation.max(hi - lo);
                    } else {
                        max = max.max(sol.max_abs_over(q, &self.rule.samples));
                    }
                }
                Brightness { max, variation }
            }
        }
    }

    /// Whether the transfer oracle decides: asked for, and eps > 0 (at
    /// eps = 0 every oracle takes the kernel oracle's rules, so that a
    /// budgeted full matrix is refined in the same order).
    fn transfer(&self) -> bool {
        self.params.oracle == Oracle::Transfer && self.params.eps > 0.0
    }

    /// max|B| over q's sample points this pass (the oracle's brightness).
    pub(super) fn source_max(&self, q: NodeKey) -> f64 {
        self.brightness(q).max
    }

    /// The physical measure of a surface node.
    pub(super) fn node_area(&self, key: NodeKey) -> f64 {
        self.area(key)
    }

    fn area(&self, key: NodeKey) -> f64 {
        let (_, w) = W::Domain::param_box(key);
        self.world.area(key.surface()) * W::Domain::measure(w)
    }

    /// Whether refinement may split `key`: above level L, and its children
    /// no smaller than [`RefineParams::min_area`].
    pub(super) fn splittable(&self, key: NodeKey) -> bool {
        key.level < self.params.max_level
            && (self.params.min_area == 0.0
                || self.area(key) >= self.params.min_area * (1u32 << W::Domain::DIM) as f64)
    }
}

/// The quadrature error a link from `q` may have this pass: a tenth of the
/// power the oracle lets a link neglect, eps · Φ / (10 ρ max|B_q|) in
/// ∫∫ G dA dA, B_q taken as at least [`Ctx::source_floor`] (eps = 0: exact;
/// infinite where ρ B_q = 0, the cheapest rule, recomputed once B_q > 0).
pub(super) fn link_tolerance<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    q: NodeKey,
    rho: f64,
) -> f64 {
    let bq = brightness(ctx, cache, q).max.max(ctx.source_floor);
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
    let constant = brightness(ctx, cache, q).variation == 0.0;
    match cache.coefficients(p, q) {
        Some(c) if c.tolerance <= tolerance && (constant || !c.from_constant) => None,
        _ => Some(0.5 * tolerance),
    }
}

/// Appends the link (p, q) with its cached coefficients (ρ_p included,
/// shared), unless they are all zero.
fn push_link(cache: &SurfaceCache, p: NodeKey, q: NodeKey, len: usize, out: &mut Vec<Link>) {
    let cached = cache
        .coefficients(p, q)
        .expect("a linked pair's coefficients are cached");
    if cached.start != NO_BLOCK {
        let chunk = cache.chunk.as_ref().expect("a cached block has a chunk");
        out.push(Link {
            recv: p,
            src: q,
            k: Block::in_chunk(chunk, cached.start as usize, len),
        });
    }
}

/// A link's coefficients, ρ_p times the world's, or None when they are all
/// zero (no link is made).
pub(super) fn link_values(coefficients: &[f64], rho: f64) -> Option<Vec<f64>> {
    let k: Vec<f64> = coefficients.iter().map(|x| x * rho).collect();
    k.iter().any(|&x| x != 0.0).then_some(k)
}

/// [`link_values`] as a block of its own.
pub(super) fn link_block(coefficients: &[f64], rho: f64) -> Option<Block> {
    link_values(coefficients, rho).map(|k| Block::new(&k))
}

/// max|B_q| (and its variation) of this pass, cached.
fn brightness<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    q: NodeKey,
) -> Brightness {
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
    let values: Vec<Brightness> = todo.par_iter().map(|&q| ctx.brightness(q)).collect();
    cache.brightness.extend(todo.into_iter().zip(values));
}

/// The oracle's measures of a pair (no caching).
fn pair_info<W: World + ?Sized>(ctx: &Ctx<'_, W>, p: NodeKey, q: NodeKey) -> PairInfo {
    pair_info_sampled(ctx, p, q).0
}

/// Whether a pass keeps the kernel oracle's samples for the links: the
/// world reuses them, and eps > 0 (at eps = 0 every link is the world's
/// own, as the dense matrix's are).
fn keeps_samples<W: World + ?Sized>(ctx: &Ctx<'_, W>) -> bool {
    ctx.params.eps > 0.0
        && matches!(ctx.params.oracle, Oracle::Kernel | Oracle::Transfer)
        && ctx.world.reuses_oracle_samples()
}

/// [`pair_info`], with the kernel oracle's samples where the pass keeps them.
fn pair_info_sampled<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    p: NodeKey,
    q: NodeKey,
) -> (PairInfo, Option<PairSamples>) {
    let world = ctx.world;
    let (vis, occluders) = if keeps_samples(ctx) {
        world.visibility_seen(p, q)
    } else {
        (world.visibility(p, q), None)
    };
    let (mut measure, samples) = match ctx.params.oracle {
        Oracle::Kernel | Oracle::Transfer if keeps_samples(ctx) => {
            let (m, g) = ask_oracle_sampled(world, ctx.rule, p, q);
            (m, Some(g))
        }
        Oracle::Kernel | Oracle::Transfer => (ask_oracle(world, ctx.rule, p, q), None),
        Oracle::Geometric => (ask_geometric(world, ctx.basis, p, q), None),
    };
    // The transfer oracle's receiver misfit from the world's closed form,
    // where it has one (the sampled estimate otherwise).
    let mut transfer_values = None;
    if ctx.params.oracle == Oracle::Transfer {
        if let Some((transfer, evaluations, t)) = ask_transfer(world, ctx.rule, p, q) {
            measure.transfer = transfer;
            measure.kernel_evaluations += evaluations;
            transfer_values = Some(t);
        }
    }
    let info = PairInfo {
        measure,
        vis,
        near_singular: world.touching(p, q),
        closed_form: transfer_values.is_some(),
    };
    let seen = occluders.map(|o| (vis, o));
    (
        info,
        samples.map(|kernel| PairSamples {
            kernel,
            transfer: transfer_values,
            seen,
        }),
    )
}

/// What the cache keeps of a pair's [`PairInfo`] (40 bytes: the cache of
/// a full matrix holds one per visited pair; the work is counted when it is
/// stored).
#[derive(Debug, Clone, Copy)]
struct CachedInfo {
    misfit: f64,
    transport: f64,
    transfer: f64,
    /// The visible fraction, and whether it is exact.
    fraction: f64,
    exact: bool,
    near_singular: bool,
    closed_form: bool,
}

/// Caches `info` for (p, q) and counts its work.
fn store_info(cache: &mut SurfaceCache, p: NodeKey, q: NodeKey, info: PairInfo) -> CachedInfo {
    cache.kernel_evaluations += info.measure.kernel_evaluations;
    cache.rays += info.vis.rays;
    let kept = CachedInfo {
        misfit: info.measure.misfit,
        transport: info.measure.transport,
        transfer: info.measure.transfer,
        fraction: info.vis.fraction,
        exact: info.vis.exact,
        near_singular: info.near_singular,
        closed_form: info.closed_form,
    };
    cache.entry_mut(PairKey::new(p, q)).info = Some(kept);
    kept
}

/// What ProjectKernel does with a pair.
#[derive(Debug, Clone, Copy)]
pub(super) enum Decision {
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
pub(super) fn decide<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    cache: &mut SurfaceCache,
    p: NodeKey,
    q: NodeKey,
) -> Decision {
    let world = ctx.world;
    let (can_p, can_q) = (ctx.splittable(p), ctx.splittable(q));
    if !can_p && !can_q {
        return Decision::Link;
    }
    let rho = world.reflectance(p.surface());
    let info = match cache.info(p, q) {
        Some(info) => info,
        None => {
            let info = pair_info(ctx, p, q);
            store_info(cache, p, q, info)
        }
    };
    let bright = brightness(ctx, cache, q);
    let bq = bright.max;
    let budget = ctx.params.eps * ctx.phi_total;
    // M_M pairs at the singularity split down to L, except where all the
    // light they can carry is within the budget: their transport is at
    // most min(A_p, A_q) (F ≤ 1 both ways), whatever the oracle's samples
    // say near the singularity.
    //
    // The transfer oracle, where its transfer is the world's closed form
    // (exact at the singularity too), forces only what the source's
    // variation can carry there: the closed form measures the rest.
    let carried = if ctx.transfer() && info.closed_form {
        bright.variation
    } else {
        bq
    };
    let forced = ctx.basis.splits_singular_pairs()
        && info.near_singular
        && (ctx.params.eps == 0.0 || rho * carried * ctx.area(p).min(ctx.area(q)) > budget);
    // The transfer oracle's two parts: what the source's level sends, and
    // the source's variation under the kernel's misfit.
    let (sent, varied) = if ctx.transfer() {
        (
            rho * bq * info.transfer * info.fraction,
            rho * bright.variation * info.misfit * info.fraction,
        )
    } else {
        (rho * bq * info.misfit * info.fraction, 0.0)
    };
    let delta = sent + varied;
    let energy = rho * bq * info.transport.abs();
    let partial = if info.exact { 0.0 } else { energy };
    let transfer = ctx.transfer() && !forced && partial <= budget;
    // eps = 0 links every pair that carries light at the finest level,
    // even where the oracle's samples happen to see no kernel at all. A
    // receiver at its finest size links once the part a split of the
    // source reduces is within the budget: what the transfer oracle finds
    // sent badly would not change.
    let smooth = if ctx.params.eps == 0.0 {
        bq == 0.0
    } else if transfer && !can_p {
        varied <= budget
    } else {
        delta <= budget && partial <= budget
    };
    if !forced && smooth {
        return Decision::Link;
    }
    // The transfer oracle splits only the receiver where what the source's
    // level sends is the larger part of δ: splitting the source does not
    // reduce the receiver's projection error of a constant source.
    let receiver_only = transfer && can_p && sent >= varied;
    let split_p = can_p
        && (receiver_only
            || !can_q
            || ctx.params.split == Split::Both
            || ctx.area(p) >= ctx.area(q));
    let split_q =
        can_q && !receiver_only && (!can_p || ctx.params.split == Split::Both || !split_p);
    // The order a link budget refines in: what the split can reduce (a
    // transfer split of the source alone leaves `sent` as it is).
    let priority = if forced || ctx.params.eps == 0.0 {
        energy.max(delta)
    } else if transfer && !can_p {
        varied.max(partial)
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
pub(super) fn child_pairs<D: Domain>(
    p: NodeKey,
    q: NodeKey,
    split_p: bool,
    split_q: bool,
) -> Vec<(NodeKey, NodeKey)> {
    match (split_p, split_q) {
        (true, true) => D::children(p)
            .flat_map(|c| D::children(q).map(move |d| (c, d)))
            .collect(),
        (true, false) => D::children(p).map(|c| (c, q)).collect(),
        (false, true) => D::children(q).map(|d| (p, d)).collect(),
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
    seeds: Option<&[u32]>,
) -> (Vec<Link>, usize) {
    let linked = linked_pairs(ctx, cache, ps, seeds);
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
    seeds: Option<&[u32]>,
) -> Vec<(NodeKey, NodeKey)> {
    let world = ctx.world;
    let mut frontier: Vec<(NodeKey, NodeKey)> = match seeds {
        Some(seeds) => seeds
            .iter()
            .map(|&q| (NodeKey::root(ps), NodeKey::root(q as usize)))
            .collect(),
        None => (0..world.surface_count())
            .filter(|&q| q != ps && world.can_interact(ps, q))
            .map(|q| (NodeKey::root(ps), NodeKey::root(q)))
            .collect(),
    };
    let mut linked = Vec::new();
    while !frontier.is_empty() {
        let missing: Vec<(NodeKey, NodeKey)> = frontier
            .iter()
            .copied()
            .filter(|&(p, q)| {
                (ctx.splittable(p) || ctx.splittable(q)) && cache.info(p, q).is_none()
            })
            .collect();
        let infos: Vec<(PairInfo, Option<PairSamples>)> = missing
            .par_iter()
            .map(|&(p, q)| pair_info_sampled(ctx, p, q))
            .collect();
        let mut fresh: HashMap<(NodeKey, NodeKey), PairSamples> = HashMap::default();
        for (&(p, q), (info, samples)) in missing.iter().zip(infos) {
            store_info(cache, p, q, info);
            if let Some(g) = samples {
                fresh.insert((p, q), g);
            }
        }
        prefetch_brightness(ctx, cache, frontier.iter().map(|&(_, q)| q));
        let mut next = Vec::new();
        for (p, q) in frontier {
            match decide(ctx, cache, p, q) {
                Decision::Link => {
                    if let Some(g) = fresh.remove(&(p, q)) {
                        cache.samples.insert((p, q), g);
                    }
                    linked.push((p, q));
                }
                Decision::Split {
                    split_p, split_q, ..
                } => next.extend(child_pairs::<W::Domain>(p, q, split_p, split_q)),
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
pub(super) fn links_of<W: World + ?Sized>(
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
    let constant: Vec<bool> = todo
        .iter()
        .map(|&((_, q), _)| brightness(ctx, cache, q).variation == 0.0)
        .collect();
    let samples: Vec<Option<PairSamples>> = todo
        .iter()
        .map(|(key, _)| cache.samples.remove(key))
        .collect();
    // Dropped, not cleared: a cleared table keeps its capacity (about
    // 130 bytes per linked pair of the surface, for the rest of the run).
    cache.samples = HashMap::default();
    let rule = ctx.rule;
    let computed: Vec<_> = todo
        .par_iter()
        .zip(samples.par_iter())
        .zip(constant.par_iter())
        .map(|((&((p, q), t), g), &source_constant)| match g {
            Some(g) => ctx.world.link_coefficients_sampled(
                ctx.basis,
                p,
                q,
                t,
                &OracleSamples {
                    values: &g.kernel,
                    nodes: &rule.eval_nodes,
                    weights: &rule.eval_weights,
                    transfer: g.transfer.as_deref(),
                    source_constant,
                    seen: g.seen.as_ref().map(|(v, o)| (*v, &o[..])),
                },
            ),
            None => ctx.world.link_coefficients_within(ctx.basis, p, q, t),
        })
        .collect();
    // Coefficients that may have taken the transfer samples because the
    // source was constant (a touching pair's other columns).
    let from_constant: Vec<bool> = samples
        .iter()
        .zip(&constant)
        .map(|(g, &c)| c && g.as_ref().is_some_and(|g| g.transfer.is_some()))
        .collect();
    drop(samples);
    let mut stored = Vec::with_capacity(todo.len());
    for ((&(key, t), c), from_constant) in todo.iter().zip(computed).zip(from_constant) {
        cache.kernel_evaluations += c.kernel_evaluations;
        cache.rays += c.rays;
        stored.push(Computed {
            pair: key,
            tolerance: t,
            values: link_values(&c.k, rho),
            from_constant,
        });
    }
    let n = W::Domain::coeffs(ctx.basis);
    cache.store_coefficients(linked, stored, n * n);
    let mut links = Vec::with_capacity(linked.len());
    for &(p, q) in linked {
        push_link(cache, p, q, n * n, &mut links);
    }
    cache.pairs.settle();
    links
}

/// The count and a hash of a receiver's seeds (kept instead of the seeds).
fn seeds_digest(seeds: &[u32]) -> (usize, u64) {
    use std::hash::{Hash, Hasher};
    let mut h = rustc_hash::FxHasher::default();
    seeds.hash(&mut h);
    (seeds.len(), h.finish())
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
pub(super) fn refine_pass<W: World + ?Sized>(
    ctx: &Ctx<'_, W>,
    caches: &mut [SurfaceCache],
    observer: &dyn Observer,
    cap: Option<usize>,
    seeds: Option<&[Vec<u32>]>,
) -> Option<(Vec<Arc<Vec<Link>>>, bool)> {
    let world = ctx.world;
    let total = std::sync::atomic::AtomicUsize::new(0);
    let over = |t: usize| cap.is_some_and(|c| t > c);
    let passes: Vec<(Arc<Vec<Link>>, bool)> = caches
        .par_iter_mut()
        .enumerate()
        .map(|(p, cache)| {
            if world.reflectance(p) == 0.0 {
                cache.brightness.clear();
                return (Arc::default(), true);
            }
            if over(total.load(std::sync::atomic::Ordering::Relaxed)) {
                return (Arc::default(), false);
            }
            let seeds = seeds.map(|s| &s[p][..]);
            let unchanged = cache.last_links.is_some()
                && cache.last_seeds == seeds.map(seeds_digest)
                && cache
                    .brightness_read
                    .par_iter()
                    .all(|&(q, b)| ctx.brightness(q).same_bits(b));
            let (links, pairs) = match (unchanged, &cache.last_links) {
                (true, Some((links, n))) => (links.clone(), *n),
                _ => {
                    cache.brightness.clear();
                    let (links, n) = project_surface(ctx, cache, p, seeds);
                    // What the links depend on, kept exactly sized.
                    let mut read: Vec<(NodeKey, Brightness)> =
                        std::mem::take(&mut cache.brightness).into_iter().collect();
                    read.sort_unstable_by_key(|&(q, _)| q);
                    cache.brightness_read = read;
                    let links = Arc::new(links);
                    cache.last_links = Some((links.clone(), n));
                    cache.last_seeds = seeds.map(seeds_digest);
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
