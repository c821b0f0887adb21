//! Refinement under a link cap (`RefineParams::max_links`).
//!
//! A capped pass first runs as an ordinary pass (`refine_pass`) that is
//! abandoned once its linked pairs pass the cap. When it stays within the
//! cap its links are exactly the budgeted pass's (which never cuts then,
//! tests/refine_budget.rs), and it is faster. When it passes the cap, every
//! cache is dropped, so that the budgeted pass sees the same state for any
//! thread count, and this and every later pass refine from one global queue
//! ordered by δ (`refine_pass_budgeted`), which stops cleanly when the
//! next split would exceed the cap.

use rayon::prelude::*;

use std::sync::Arc;

use super::params::Observer;
use super::project::{
    child_pairs, decide, links_of, refine_pass, Ctx, Decision, Link, SurfaceCache,
};
use super::{NodeKey, World};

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
    seeds: Option<&[Vec<u32>]>,
) -> (Vec<Arc<Vec<Link>>>, bool) {
    let world = ctx.world;
    let mut linked: Vec<Vec<(NodeKey, NodeKey)>> = vec![Vec::new(); caches.len()];
    let mut heap = std::collections::BinaryHeap::new();
    let consider = |p: NodeKey,
                    q: NodeKey,
                    caches: &mut [SurfaceCache],
                    linked: &mut Vec<Vec<(NodeKey, NodeKey)>>,
                    heap: &mut std::collections::BinaryHeap<Queued>| {
        match decide(ctx, &mut caches[p.surface()], p, q) {
            Decision::Link => linked[p.surface()].push((p, q)),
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
        c.start_budgeted_pass();
    }
    for p in 0..world.surface_count() {
        if world.reflectance(p) == 0.0 {
            continue;
        }
        match seeds {
            Some(seeds) => {
                for &q in &seeds[p] {
                    let (a, b) = (NodeKey::root(p), NodeKey::root(q as usize));
                    consider(a, b, caches, &mut linked, &mut heap);
                }
            }
            None => {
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
        }
    }
    let mut count: usize = linked.iter().map(Vec::len).sum::<usize>() + heap.len();
    let mut cut = count > max_links;
    while !cut {
        let Some(item) = heap.pop() else { break };
        let children = child_pairs::<W::Domain>(item.p, item.q, item.split_p, item.split_q);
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
        linked[item.p.surface()].push((item.p, item.q));
    }
    let links = caches
        .par_iter_mut()
        .zip(linked.par_iter_mut())
        .enumerate()
        .map(|(ps, (cache, pairs))| {
            pairs.sort();
            Arc::new(links_of(ctx, cache, ps, pairs))
        })
        .collect();
    (links, cut)
}

/// The links of one pass, as [`Passes::next`] made them.
pub(super) struct PassLinks {
    /// Per receiver surface, sorted by (receiver, source), shared with
    /// the surface's cache (which reuses them in the next pass).
    pub links: Vec<Arc<Vec<Link>>>,
    /// Every surface's links are the last pass's (an unbudgeted pass only).
    pub reused: bool,
    /// The cap cut refinement short.
    pub budget_cut: bool,
}

/// The passes of one solve, with or without a link cap: an ordinary pass
/// while it stays within the cap; once one passes it (or without any
/// attempt, after that), the δ-ordered queue.
#[derive(Debug, Default)]
pub(super) struct Passes {
    queue_only: bool,
}

impl Passes {
    /// One refinement pass. When an ordinary pass passes the cap it is
    /// abandoned and its work (whose extent depends on the thread count)
    /// is dropped with every cache, and not counted; this and every later
    /// pass then go straight to the queue.
    pub(super) fn next<W: World + ?Sized>(
        &mut self,
        ctx: &Ctx<'_, W>,
        caches: &mut [SurfaceCache],
        observer: &dyn Observer,
        max_links: Option<usize>,
        seeds: Option<&[Vec<u32>]>,
    ) -> PassLinks {
        if !self.queue_only {
            if let Some((links, reused)) = refine_pass(ctx, caches, observer, max_links, seeds) {
                return PassLinks {
                    links,
                    reused,
                    budget_cut: false,
                };
            }
            for c in caches.iter_mut() {
                *c = SurfaceCache::default();
            }
            self.queue_only = true;
        }
        let max = max_links.expect("only a capped pass is abandoned");
        let (links, budget_cut) = refine_pass_budgeted(ctx, caches, max, seeds);
        PassLinks {
            links,
            reused: false,
            budget_cut,
        }
    }
}
