//! Top-down projection with brightness refinement (§6.2, §7.2, §7.3): the
//! driver.
//!
//! Refinement alternates with solving, as in Hanrahan et al.: each pass
//! runs ProjectKernel ([`super::project`]) from every receiver surface's
//! root pairs, with B_q the emission on the first pass and the solved
//! radiosity later, until no link changes. A link cap
//! ([`RefineParams::max_links`]) runs the passes through the budget queue
//! ([`super::budget`]). Each pass's links make one
//! [`HierarchicalOperator`], which every colour channel solves.

use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use super::budget::Passes;
use super::cluster::{cluster_phase, ClusterCache, Clusters};
use super::operator::{ClusterInput, HierarchicalOperator};
use super::oracle::OracleRule;
pub use super::params::{Observer, Oracle, RefineParams, Silent, Split};
pub use super::project::Link;
use super::project::{Ctx, SurfaceCache};
use super::solution::Solution;
use super::solve::{scale_blocks, solve_from, Operator, ScaledOperator, SolveParams};
use super::{Counters, Domain, NodeKey, World};
use crate::basis::Basis;

/// The outcome of refine + solve.
pub struct HierarchicalSolve<D> {
    /// Channel 0 (the whole solution of a grey scene).
    pub solution: Solution<D>,
    /// One solution per colour channel: 1 for grey scenes, 3 (r, g, b) for
    /// colour scenes. The links are shared by the channels.
    pub channels: Vec<Solution<D>>,
    pub links: Vec<Link>,
    pub counters: Counters,
    pub converged: bool,
    /// True when `max_links` cut refinement short (in the last pass).
    pub budget_cut: bool,
}

/// The reference counts in front of an `Arc`'s data.
const ARC_HEADER_BYTES: usize = 2 * size_of::<usize>();

/// What the links' chunks hold beyond their blocks: a header each, and
/// the blocks no link uses (counted once per chunk).
fn chunks_bytes(links: &[Link]) -> u64 {
    let mut seen = rustc_hash::FxHashMap::<*const f64, (usize, usize)>::default();
    for l in links {
        let chunk = l.k.place().0;
        let e = seen.entry(chunk.as_ptr()).or_insert((chunk.len(), 0));
        e.1 += l.k.len();
    }
    seen.values()
        .map(|&(chunk, used)| (ARC_HEADER_BYTES + 8 * (chunk - used)) as u64)
        .sum()
}

/// Bytes held by a solve's nodes and links (stats.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct MemoryUse {
    /// Node arenas and index, and every channel's B and G coefficients.
    pub node_bytes: u64,
    /// Links and their coefficients.
    pub link_bytes: u64,
}

impl<D: Domain> HierarchicalSolve<D> {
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
            .sum::<u64>()
            + chunks_bytes(&self.links);
        MemoryUse {
            node_bytes,
            link_bytes,
        }
    }
}

/// The number of a pass's link (or seed) pairs and a hash of them in
/// order: whether a pass changed anything, without keeping the pairs (on
/// 100 000 quads two passes' keys were 560 MB).
type Digest = (usize, u64);

fn digest(pairs: impl Iterator<Item = (NodeKey, NodeKey)>) -> Digest {
    use std::hash::{Hash, Hasher};
    let mut h = rustc_hash::FxHasher::default();
    let mut n = 0usize;
    for pair in pairs {
        pair.hash(&mut h);
        n += 1;
    }
    (n, h.finish())
}

/// Φ = Σ E_i A_i, the emitted power the tolerance eps is relative to.
pub(super) fn total_power<W: World + ?Sized>(world: &W) -> f64 {
    (0..world.surface_count())
        .map(|s| world.emission(s) * world.area(s))
        .sum()
}

/// Channel `c`'s ratio to the largest channel, per surface: of the
/// reflectance (scaling the links) and of the emission.
pub(super) fn channel_ratios<W: World + ?Sized>(world: &W, c: usize) -> (Vec<f64>, Vec<f64>) {
    let surfaces = 0..world.surface_count();
    (
        surfaces
            .clone()
            .map(|s| world.reflectance_colour(s).ratio(c))
            .collect(),
        surfaces
            .map(|s| world.emission_colour(s).ratio(c))
            .collect(),
    )
}

/// Channel `c`'s emission per surface.
pub(super) fn channel_emission<W: World + ?Sized>(world: &W, c: usize) -> Vec<f64> {
    (0..world.surface_count())
        .map(|s| world.emission_colour(s).channel(c))
        .collect()
}

/// WAVRAD_TRACE: the resident memory and its peak so far, at `when`.
fn trace_resident(when: &str) {
    eprintln!(
        "wavrad trace: resident {:.3} GB (peak {:.3} GB) {when}",
        crate::io::resident_bytes().unwrap_or(0) as f64 / 1e9,
        crate::io::peak_resident_bytes().unwrap_or(0) as f64 / 1e9,
    );
}

/// WAVRAD_TRACE: the cluster phase's cache and the seeds it gave the pass.
fn trace_cluster_memory(cache: &ClusterCache, seeds: Option<&[Vec<u32>]>) {
    let b = cache.bytes();
    let seed_bytes: usize = seeds.map_or(0, |s| {
        s.iter()
            .map(|v| v.capacity() * std::mem::size_of::<u32>())
            .sum()
    });
    eprintln!(
        "wavrad trace: cluster cache MB: info {:.0} coeffs {:.0} brightness {:.0}; seeds {:.0} MB",
        b[0] as f64 / 1e6,
        b[1] as f64 / 1e6,
        b[2] as f64 / 1e6,
        seed_bytes as f64 / 1e6
    );
}

/// WAVRAD_TRACE: the receivers' caches (bytes and entries), the
/// operator's links and the resident memory after a pass's solve.
fn trace_memory<D: Domain>(caches: &[SurfaceCache], op: &HierarchicalOperator<D>) {
    let mut sizes = [0usize; 5];
    let mut bytes = [0usize; 4];
    for c in caches {
        for (s, v) in sizes.iter_mut().zip(c.sizes()) {
            *s += v;
        }
        for (s, v) in bytes.iter_mut().zip(c.bytes()) {
            *s += v;
        }
    }
    let mb = |b: usize| b as f64 / 1e6;
    eprintln!(
        "wavrad trace: cache MB: pairs {:.0} brightness {:.0} blocks {:.0} last links {:.0}; \
         operator MB {:.0} (surfaces read as one run: {:?})",
        mb(bytes[0]),
        mb(bytes[1]),
        mb(bytes[2]),
        mb(bytes[3]),
        mb(op.bytes()),
        op.contiguous_surfaces(),
    );
    eprintln!(
        "wavrad trace: caches: info {} coeffs {} brightness {} samples {} last links {}; \
         resident {:.2} GB (peak {:.2} GB)",
        sizes[0],
        sizes[1],
        sizes[2],
        sizes[3],
        sizes[4],
        crate::io::resident_bytes().unwrap_or(0) as f64 / 1e9,
        crate::io::peak_resident_bytes().unwrap_or(0) as f64 / 1e9,
    );
}

/// The kernel evaluations and rays counted by caches that are gone.
#[derive(Default)]
struct WorkTotals {
    kernel_evaluations: u64,
    rays: u64,
}

impl WorkTotals {
    fn add_caches(&mut self, caches: &[SurfaceCache], cluster_cache: &ClusterCache) {
        self.kernel_evaluations += caches.iter().map(|c| c.kernel_evaluations).sum::<u64>()
            + cluster_cache.kernel_evaluations;
        self.rays += caches.iter().map(|c| c.rays).sum::<u64>() + cluster_cache.rays;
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
) -> HierarchicalSolve<W::Domain> {
    project_kernel_observed(world, basis, params, solve_params, &Silent)
}

/// [`project_kernel`], reporting progress to `observer`.
pub fn project_kernel_observed<W: World>(
    world: &W,
    basis: &Basis,
    params: &RefineParams,
    solve_params: &SolveParams,
    observer: &dyn Observer,
) -> HierarchicalSolve<W::Domain> {
    let surfaces = world.surface_count();
    let channels = world.channels();
    let rule = OracleRule::new(basis);
    let phi_total = total_power(world);
    let mut caches: Vec<SurfaceCache> = (0..surfaces).map(|_| SurfaceCache::default()).collect();
    let mut counters = Counters::default();
    let mut previous: Option<Vec<Solution<W::Domain>>> = None;
    let mut previous_keys: Option<Digest> = None;
    // The links of the pass before the last: with clusters, passes may
    // alternate between two sets of links (a 10 000-quad floor did from its
    // fourth pass to the eighth, the last); the run stops at the repeat.
    let mut keys_two_back: Option<Digest> = None;
    let mut result = None;
    let mut budget_cut = false;
    let mut passes = Passes::default();
    let n = W::Domain::coeffs(basis);
    let clusters = if params.clusters {
        Clusters::of_world(world)
    } else {
        None
    };
    let (moments, rho_max): (Vec<f64>, Vec<f64>) = match &clusters {
        Some(_) => (
            (0..surfaces)
                .into_par_iter()
                .flat_map_iter(|s| {
                    let mut m = vec![0.0; n];
                    world.power_moments(basis, s, &mut m);
                    m
                })
                .collect(),
            (0..surfaces).map(|s| world.reflectance(s)).collect(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    let source_floor = match &clusters {
        Some(_) => phi_total / (0..surfaces).map(|s| world.area(s)).sum::<f64>(),
        None => 0.0,
    };
    let mut cluster_cache = ClusterCache::default();
    let mut totals = WorkTotals::default();
    // Per-pass phase times on stderr (a profiling aid: WAVRAD_TRACE=1).
    let trace = std::env::var_os("WAVRAD_TRACE").is_some();
    let mut previous_phase: Option<Digest> = None;
    for pass in 0..params.max_passes.max(1) {
        let t0 = Instant::now();
        observer.pass_started(pass, surfaces);
        // The last pass's links go before this pass makes its own (their
        // coefficients are shared with the caches): where this pass reuses
        // them all, its links are the same.
        let last_converged = result.take().map(|(_, _, converged)| converged);
        let ctx = Ctx {
            world,
            basis,
            rule: &rule,
            params,
            phi_total,
            previous: previous.as_deref(),
            source_floor,
        };
        let phase = clusters
            .as_ref()
            .map(|cl| cluster_phase(&ctx, cl, &mut cluster_cache, observer, pass));
        let seeds = phase.as_ref().map(|p| &p.seeds[..]);
        if trace {
            trace_cluster_memory(&cluster_cache, seeds);
            trace_resident("after the cluster phase");
        }
        let made = passes.next(&ctx, &mut caches, observer, params.max_links, seeds);
        if trace {
            trace_resident("after the surfaces' refinement");
        }
        budget_cut = made.budget_cut;
        // The cluster phase's links and seeds, to tell whether it changed.
        let phase_keys: Option<Digest> = phase.as_ref().map(|p| {
            digest(
                p.cluster_links
                    .iter()
                    .chain(p.surface_links.iter().flatten())
                    .map(|l| (l.recv, l.src))
                    .chain(p.seeds.iter().enumerate().flat_map(|(s, sources)| {
                        sources
                            .iter()
                            .map(move |&q| (NodeKey::root(s), NodeKey::root(q as usize)))
                    })),
            )
        });
        let phase_same = phase_keys == previous_phase;
        previous_phase = phase_keys;
        let mut links = made.links;
        let mut cluster_links = Vec::new();
        if let Some(phase) = phase {
            for (mine, extra) in links.iter_mut().zip(phase.surface_links) {
                if !extra.is_empty() {
                    let mine = Arc::make_mut(mine);
                    mine.extend(extra);
                    mine.sort_by_key(|l| (l.recv, l.src));
                }
            }
            cluster_links = phase.cluster_links;
        }
        if let (true, true, Some(converged)) = (made.reused, phase_same, last_converged) {
            // The last pass's links, and so its solution.
            result = Some((links, cluster_links, converged));
            counters.refine_seconds += t0.elapsed().as_secs_f64();
            break;
        }
        let with_clusters = if trace {
            links
                .iter()
                .flat_map(|l| l.iter())
                .chain(&cluster_links)
                .filter(|l| l.recv.is_cluster() || l.src.is_cluster())
                .count()
        } else {
            0
        };
        let keys = digest(
            links
                .iter()
                .flat_map(|l| l.iter())
                .chain(&cluster_links)
                .map(|l| (l.recv, l.src)),
        );
        // Without clusters the passes run as they always have (their results
        // are kept bit for bit).
        let cycled = clusters.is_some() && keys_two_back == Some(keys);
        let unchanged = previous_keys == Some(keys) || cycled;
        if unchanged {
            // This pass is the last: the caches are of no more use, and
            // freeing them before the operator is built keeps the peak down.
            totals.add_caches(&caches, &cluster_cache);
            caches = Vec::new();
            cluster_cache = ClusterCache::default();
            crate::io::release_free_memory();
        }
        let op = HierarchicalOperator::<W::Domain>::new_clustered(
            basis,
            surfaces,
            &links,
            clusters.as_ref().map(|cl| ClusterInput {
                clusters: cl,
                links: &cluster_links,
                moments: &moments,
                rho: &rho_max,
            }),
        );
        if trace {
            trace_resident("after the operator");
        }
        counters.refine_seconds += t0.elapsed().as_secs_f64();
        counters.refine_passes += 1;
        let t1 = Instant::now();
        let e_max = op.emission(basis, world);
        let blocks = op.blocks();
        // The colour channels are independent solves of the same links:
        // in parallel (each is the same arithmetic whatever the threads).
        let solved: Vec<(Solution<W::Domain>, usize, bool, f64)> = (0..channels)
            .into_par_iter()
            .map(|c| {
                observer.solving(pass, keys.0, c, channels);
                let (rho_scale, e_scale) = channel_ratios(world, c);
                let op_c = ScaledOperator {
                    inner: &op,
                    scale: rho_scale,
                };
                let e = scale_blocks(&blocks, &e_max, &e_scale);
                let x0 = previous
                    .as_ref()
                    .map(|prev| op.project(basis, &prev[c.min(prev.len() - 1)]));
                let report = solve_from(&op_c, &e, x0.as_deref(), solve_params);
                let b_nodes = op.pull(&report.x);
                let g_nodes = op.gather_push_all(&b_nodes);
                (
                    op.channel_solution(
                        basis,
                        params.max_level,
                        channel_emission(world, c),
                        &op_c.scale,
                        b_nodes,
                        g_nodes,
                    ),
                    report.iterations,
                    report.converged,
                    report.last_change,
                )
            })
            .collect();
        let mut solutions = Vec::with_capacity(channels);
        let mut converged = true;
        let mut residual = 0.0f64;
        for (solution, iterations, ok, last) in solved {
            counters.iterations += iterations as u64;
            converged &= ok;
            residual = residual.max(last);
            solutions.push(solution);
        }
        counters.solve_seconds += t1.elapsed().as_secs_f64();
        if trace {
            trace_memory(&caches, &op);
            eprintln!(
                "wavrad trace: pass {}: {} links ({} from or to clusters), refine {:.2} s, \
                 solve {:.2} s ({} iterations so far)",
                pass + 1,
                keys.0,
                with_clusters,
                t1.duration_since(t0).as_secs_f64(),
                t1.elapsed().as_secs_f64(),
                counters.iterations
            );
        }
        counters.residual = residual;
        counters.links = keys.0 as u64;
        counters.leaves = op.leaves.iter().map(|l| l.len() as u64).sum();
        result = Some((links, cluster_links, converged));
        previous = Some(solutions);
        // The pass's transient tables (the oracle's samples, the frontiers)
        // are free now: back to the system before the next pass grows.
        crate::io::release_free_memory();
        keys_two_back = previous_keys;
        previous_keys = Some(keys);
        if unchanged {
            break;
        }
    }
    totals.add_caches(&caches, &cluster_cache);
    drop(caches);
    drop(cluster_cache);
    crate::io::release_free_memory();
    counters.kernel_evaluations = totals.kernel_evaluations;
    counters.visibility_rays = totals.rays;
    let (per_surface, cluster_links, converged) = result.expect("at least one pass");
    // One exact allocation, each surface's links freed as they are moved.
    let mut links = Vec::with_capacity(
        per_surface.iter().map(|l| l.len()).sum::<usize>() + cluster_links.len(),
    );
    for surface in per_surface {
        links.extend(Arc::unwrap_or_clone(surface));
    }
    links.extend(cluster_links);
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
