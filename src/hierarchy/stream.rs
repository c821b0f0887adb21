//! The full matrix (eps = 0) of a one-bounce scene, gathered link by link
//! without storing it (§6.1, §7.2).
//!
//! When no source of a reflecting receiver reflects itself (ρ_q = 0 for
//! every surface q that a surface with ρ_p > 0 can see), no link ends on a
//! source, so `B_q = E_q` exactly and the projected equation `B = E + K B`
//! has `K² = 0`: its solution is one gather,
//!
//! ```text
//! B_p = E_p + Σ_{links (p, q)} K_pq E_q,   then push, then pull.
//! ```
//!
//! The stored solve reaches the same B in its first Gauss–Seidel sweep (its
//! second only confirms it). Here each receiver's linked pairs are made in
//! chunks, gathered in their sorted order (the stored operator's order, so
//! the sums agree to the last bit where the sources are leaves, as they are
//! at eps = 0 with `Split::Both`) and dropped. What is kept is the linked
//! pairs' keys (32 bytes a link) and the receivers' node sums, not the
//! M^(2D) coefficients of each link: at L = 5 in 3D with M4, 32 MiB of keys
//! instead of 2 GiB of coefficients, which the stored path holds four
//! times (its cache, the links, the last pass's links and the operator).
//!
//! A source node's B is its emission's coefficients at the node's width
//! ([`Basis::project_constant`]); the stored solve pulls interior source
//! nodes from the leaves, which equals it to rounding.
//!
//! The counters are the stored solve's. Refinement is the same traversal,
//! and one pass is all the stored solve makes: at eps = 0 a decision reads
//! the brightness only through `max|B_q| = 0`, which the solution (`B_q =
//! E_q`) does not change, so the brightness pass that follows links the
//! same pairs with the same (exact) coefficients. `links` counts the
//! nonzero blocks, kernel evaluations and rays those of the oracle and of
//! each link's quadrature, once; `iterations` counts the one sweep per
//! colour channel.

use std::time::Instant;

use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

use super::operator::{gather_link, HierarchicalOperator};
use super::oracle::OracleRule;
use super::params::{Observer, RefineParams};
use super::project::{
    link_block, link_tolerance, linked_pairs, prefetch_brightness, Ctx, SurfaceCache,
};
use super::refine::{channel_emission, channel_ratios, total_power, HierarchicalSolve};
use super::solve::{scale_blocks, Operator, SolveParams};
use super::{Counters, Domain, NodeKey, World};
use crate::basis::Basis;

/// Linked pairs whose coefficients are computed (in parallel) and gathered
/// at a time: 32 MiB of M4 links in 3D.
const CHUNK: usize = 1 << 14;

/// Why a solve cannot be streamed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StreamError {
    #[error("eps = {eps}: only the full matrix (eps = 0) is streamed")]
    NotFullMatrix { eps: f64 },
    #[error("a link cap needs the stored, budgeted refinement")]
    Capped,
    #[error(
        "surface {seen} reflects and reflecting surface {receiver} sees it: \
         light bounces more than once"
    )]
    SourceReflects { receiver: usize, seen: usize },
}

/// Ok when no surface that a reflecting surface can see reflects itself,
/// so that every source's radiosity is its emission.
pub fn one_bounce<W: World + ?Sized>(world: &W) -> Result<(), StreamError> {
    let n = world.surface_count();
    for receiver in (0..n).filter(|&p| world.reflectance(p) > 0.0) {
        for seen in (0..n).filter(|&q| q != receiver) {
            if world.reflectance(seen) > 0.0 && world.can_interact(receiver, seen) {
                return Err(StreamError::SourceReflects { receiver, seen });
            }
        }
    }
    Ok(())
}

/// Ok when [`project_full_matrix_streamed`] applies: eps = 0, no link cap,
/// and a one-bounce scene.
pub fn can_stream<W: World + ?Sized>(world: &W, params: &RefineParams) -> Result<(), StreamError> {
    if params.eps != 0.0 {
        return Err(StreamError::NotFullMatrix { eps: params.eps });
    }
    if params.max_links.is_some() {
        return Err(StreamError::Capped);
    }
    one_bounce(world)
}

/// [`super::project_kernel_observed`], streaming the full matrix where
/// [`can_stream`] allows; the result's `links` is then empty
/// (`counters.links` still counts them).
pub fn project_kernel_streaming<W: World>(
    world: &W,
    basis: &Basis,
    params: &RefineParams,
    solve_params: &SolveParams,
    observer: &dyn Observer,
) -> HierarchicalSolve<W::Domain> {
    match project_full_matrix_streamed(world, basis, params, observer) {
        Ok(hs) => hs,
        Err(_) => super::project_kernel_observed(world, basis, params, solve_params, observer),
    }
}

/// The eps = 0 solve of a one-bounce scene, gathered link by link (see the
/// module docs). Its solution and counters are those of
/// [`super::project_kernel`] (B to rounding), but no link is kept: `links`
/// is empty and `counters.links` counts the links gathered.
pub fn project_full_matrix_streamed<W: World>(
    world: &W,
    basis: &Basis,
    params: &RefineParams,
    observer: &dyn Observer,
) -> Result<HierarchicalSolve<W::Domain>, StreamError> {
    can_stream(world, params)?;
    let t0 = Instant::now();
    let surfaces = world.surface_count();
    let channels = world.channels();
    let n = W::Domain::coeffs(basis);
    let rule = OracleRule::new(basis);
    let phi_total = total_power(world);
    let ctx = Ctx {
        world,
        basis,
        rule: &rule,
        params,
        phi_total,
        previous: None,
        source_floor: 0.0,
    };
    // e_scale[c][s]: channel c of surface s's emission over its largest channel.
    let e_scale: Vec<Vec<f64>> = (0..channels).map(|c| channel_ratios(world, c).1).collect();
    let mut caches: Vec<SurfaceCache> = (0..surfaces).map(|_| SurfaceCache::default()).collect();
    observer.pass_started(0, surfaces);
    // The nonzero links' keys, and per channel the gathered sums at each
    // receiver node (`slot` gives a node's place in them).
    let mut keys: Vec<(NodeKey, NodeKey)> = Vec::new();
    let mut slot: HashMap<NodeKey, usize> = HashMap::default();
    let mut sums: Vec<Vec<f64>> = vec![Vec::new(); channels];
    let mut bq = vec![0.0; n];
    for (ps, cache) in caches.iter_mut().enumerate() {
        let rho = world.reflectance(ps);
        if rho == 0.0 {
            observer.surface_refined();
            continue;
        }
        let linked = linked_pairs(&ctx, cache, ps, None);
        prefetch_brightness(&ctx, cache, linked.iter().map(|&(_, q)| q));
        let tolerance: Vec<f64> = linked
            .iter()
            .map(|&(_, q)| 0.5 * link_tolerance(&ctx, cache, q, rho))
            .collect();
        for (pairs, tols) in linked.chunks(CHUNK).zip(tolerance.chunks(CHUNK)) {
            let computed: Vec<_> = pairs
                .par_iter()
                .zip(tols)
                .map(|(&(p, q), &t)| world.link_coefficients_within(basis, p, q, t))
                .collect();
            for (&(p, q), c) in pairs.iter().zip(computed) {
                cache.kernel_evaluations += c.kernel_evaluations;
                cache.rays += c.rays;
                let Some(k) = link_block(&c.k, rho) else {
                    continue;
                };
                keys.push((p, q));
                let at = match slot.get(&p) {
                    Some(&i) => i,
                    None => {
                        let i = slot.len();
                        slot.insert(p, i);
                        sums.iter_mut().for_each(|s| s.resize((i + 1) * n, 0.0));
                        i
                    }
                };
                let (_, w) = W::Domain::param_box(q);
                for (channel, s) in sums.iter_mut().enumerate() {
                    basis.project_constant(W::Domain::DIM, w, world.emission(q.surface()), &mut bq);
                    let f = e_scale[channel][q.surface()];
                    if f != 1.0 {
                        bq.iter_mut().for_each(|v| *v *= f);
                    }
                    gather_link(&k, &bq, &mut s[at * n..(at + 1) * n]);
                }
            }
        }
        observer.surface_refined();
    }
    let links = keys.len();
    let op = HierarchicalOperator::<W::Domain>::without_links(
        basis,
        surfaces,
        keys.into_iter().flat_map(|(p, q)| [p, q]),
    );
    let refine_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let e_max = op.emission(basis, world);
    let blocks = op.blocks();
    let mut solutions = Vec::with_capacity(channels);
    for (c, sums) in sums.iter().enumerate() {
        observer.solving(0, links, c, channels);
        let (rho_scale, _) = channel_ratios(world, c);
        let e = scale_blocks(&blocks, &e_max, &e_scale[c]);
        let mut g = vec![0.0; op.tree.len() * n];
        for (&key, &i) in &slot {
            let id = op.tree.id(key).expect("link receivers are in the tree") as usize;
            g[id * n..(id + 1) * n].copy_from_slice(&sums[i * n..(i + 1) * n]);
        }
        for s in 0..surfaces {
            op.push(s, &mut g);
        }
        // The stored sweep's update, x = e + f · (gather, push)[leaf].
        let mut x = vec![0.0; e.len()];
        for (s, &f) in rho_scale.iter().enumerate() {
            for (i, &leaf) in op.leaves[s].iter().enumerate() {
                let off = op.offsets[s] + i * n;
                for a in 0..n {
                    let o = g[leaf as usize * n + a];
                    x[off + a] = e[off + a] + if f == 1.0 { o } else { f * o };
                }
            }
        }
        let b_nodes = op.pull(&x);
        solutions.push(op.channel_solution(
            basis,
            params.max_level,
            channel_emission(world, c),
            &rho_scale,
            b_nodes,
            g,
        ));
    }
    let counters = Counters {
        links: links as u64,
        kernel_evaluations: caches.iter().map(|c| c.kernel_evaluations).sum(),
        visibility_rays: caches.iter().map(|c| c.rays).sum(),
        leaves: op.leaves.iter().map(|l| l.len() as u64).sum(),
        iterations: channels as u64,
        refine_passes: 1,
        refine_seconds,
        solve_seconds: t1.elapsed().as_secs_f64(),
        // One exact gather: no iteration is left to converge.
        residual: 0.0,
    };
    Ok(HierarchicalSolve {
        solution: solutions[0].clone(),
        channels: solutions,
        links: Vec::new(),
        counters,
        converged: true,
        budget_cut: false,
    })
}
