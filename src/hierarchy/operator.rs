//! The link hierarchy as an operator: pull → gather → push (§6.1, §7.2).

use std::sync::Arc;

use rayon::prelude::*;

use super::cluster::{Child, Clusters};
use super::domain::Domain;
use super::key::NodeKey;
use super::project::Link;
use super::solution::Solution;
use super::solve::Operator;
use super::tree::{ChildBlocks, Tree};
use super::World;
use crate::basis::Basis;

/// The links of one receiver surface: their ends as tree ids, and where
/// their n×n coefficients are. The blocks are read where refinement
/// stored them ([`super::link`]): mostly one chunk per surface, in the
/// order of the links.
#[derive(Debug, Clone, Default)]
struct SurfaceLinks {
    ends: Vec<(u32, u32)>,
    /// Per link, its chunk (an index into `chunks`) and its block's start.
    at: Vec<(u32, u32)>,
    chunks: Vec<Arc<[f64]>>,
    /// n².
    len: usize,
    /// The blocks lie one after another in the one chunk, from `at[0]`
    /// (then `at` holds that entry alone).
    contiguous: bool,
}

impl SurfaceLinks {
    fn new(ends: Vec<(u32, u32)>, links: &[Link]) -> SurfaceLinks {
        let mut chunks: Vec<Arc<[f64]>> = Vec::new();
        let at: Vec<(u32, u32)> = links
            .iter()
            .map(|l| {
                let (chunk, start) = l.k.place();
                let i = match chunks.iter().rposition(|c| Arc::ptr_eq(c, chunk)) {
                    Some(i) => i,
                    None => {
                        chunks.push(chunk.clone());
                        chunks.len() - 1
                    }
                };
                (i as u32, start as u32)
            })
            .collect();
        let len = links.first().map_or(0, |l| l.k.len());
        // One chunk with the blocks one after another in the links' order
        // (refinement lays them out so): the spans are not needed.
        let contiguous = chunks.len() == 1
            && at
                .iter()
                .enumerate()
                .all(|(i, &(_, start))| start as usize == at[0].1 as usize + i * len);
        SurfaceLinks {
            ends,
            at: if contiguous { at[..1].to_vec() } else { at },
            chunks,
            len,
            contiguous,
        }
    }

    /// `f(receiver, source, coefficients)` for every link, in order.
    #[inline]
    fn for_each(&self, mut f: impl FnMut(u32, u32, &[f64])) {
        if self.contiguous {
            let start = self.at[0].1 as usize;
            let blocks = &self.chunks[0][start..start + self.ends.len() * self.len];
            for (&(r, s), k) in self.ends.iter().zip(blocks.chunks_exact(self.len)) {
                f(r, s, k);
            }
        } else {
            for (&(r, s), &(c, start)) in self.ends.iter().zip(&self.at) {
                let start = start as usize;
                f(r, s, &self.chunks[c as usize][start..start + self.len]);
            }
        }
    }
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

/// What the operator keeps of the clusters: their node ids, the moments
/// that make a surface's power from its root coefficients, and the links
/// whose receiver is a cluster.
struct ClusterPart {
    /// The node id of cluster 0; cluster c is node `first + c` (the arena
    /// holds their children and parents).
    first: u32,
    /// The number of clusters.
    count: usize,
    /// `moments[s·n + a] = ∫ φ_a J du` over surface s's root.
    moments: Vec<f64>,
    /// The root coefficients of the constant 1.
    constant: Vec<f64>,
    /// The largest-channel reflectance of each surface (the push's ρ).
    rho: Vec<f64>,
    /// Links whose receiver is a cluster.
    links: SurfaceLinks,
}

/// The clusters an operator is built with ([`HierarchicalOperator::new_clustered`]).
pub struct ClusterInput<'a> {
    pub clusters: &'a Clusters,
    /// The links whose receiver is a cluster.
    pub links: &'a [Link],
    /// `∫ φ_a J du` per surface root, surface-major ([`super::World::power_moments`]).
    pub moments: &'a [f64],
    /// The largest-channel reflectance per surface.
    pub rho: &'a [f64],
}

/// The link hierarchy as an operator: pull → gather → push (§6.1, §7.2).
///
/// With clusters, pull goes on from the surface roots to the clusters (a
/// cluster's φ_0 coefficient is its power), the links ending on clusters
/// gather their irradiance, and push gives each surface root ρ_s times the
/// irradiance of every cluster above it, as a constant. Gauss–Seidel reads
/// the clusters' powers and irradiance as they were at the start of the
/// sweep (the surfaces' nodes as they are updated).
///
/// The unknowns are the leaf coefficients of every surface, surface-major.
pub struct HierarchicalOperator<D> {
    pub tree: Tree<D>,
    blocks: ChildBlocks,
    n: usize,
    /// Per receiver surface, its links.
    links: Vec<SurfaceLinks>,
    /// Leaf ids of each surface, and their offset in the unknown vector.
    pub leaves: Vec<Vec<u32>>,
    pub(super) offsets: Vec<usize>,
    /// Every node id of each surface, parents before children.
    pub(super) order: Vec<Vec<u32>>,
    clusters: Option<ClusterPart>,
}

impl<D: Domain> HierarchicalOperator<D> {
    /// Bytes of the surfaces' link ends (by capacity; the links are
    /// refinement's) — a profiling aid (WAVRAD_TRACE).
    pub fn bytes(&self) -> usize {
        self.links
            .iter()
            .map(|l| {
                (l.ends.capacity() + l.at.capacity()) * std::mem::size_of::<(u32, u32)>()
                    + l.chunks.capacity() * std::mem::size_of::<Arc<[f64]>>()
            })
            .sum()
    }

    pub fn new(basis: &Basis, surfaces: usize, links: &[Arc<Vec<Link>>]) -> Self {
        Self::new_clustered(basis, surfaces, links, None)
    }

    /// [`HierarchicalOperator::new`] with the clusters above the surfaces
    /// and the links ending on them (`links` per receiver surface may have
    /// clusters as sources).
    pub fn new_clustered(
        basis: &Basis,
        surfaces: usize,
        links: &[Arc<Vec<Link>>],
        clusters: Option<ClusterInput<'_>>,
    ) -> Self {
        let keys = links
            .iter()
            .flat_map(|l| l.iter())
            .chain(clusters.iter().flat_map(|c| c.links))
            .flat_map(|l| [l.recv, l.src].into_iter());
        let mut op = Self::without_links(basis, surfaces, keys);
        if let Some(input) = clusters {
            let cl = input.clusters;
            let mut ids = Vec::with_capacity(cl.len());
            for node in &cl.nodes {
                let children = node
                    .children
                    .iter()
                    .map(|&c| match c {
                        Child::Surface(s) => op.tree.roots[s as usize],
                        Child::Cluster(d) => ids[d as usize],
                    })
                    .collect();
                ids.push(op.tree.add_cluster(children));
            }
            let mut constant = vec![0.0; op.n];
            basis.project_constant(D::DIM, 1.0, 1.0, &mut constant);
            let mut part = ClusterPart {
                first: ids.first().copied().unwrap_or(0),
                count: ids.len(),
                moments: input.moments.to_vec(),
                constant,
                rho: input.rho.to_vec(),
                links: SurfaceLinks::default(),
            };
            part.links = SurfaceLinks::new(op.ends(input.links), input.links);
            op.clusters = Some(part);
        }
        for (s, list) in links.iter().enumerate() {
            debug_assert!(list.iter().all(|l| l.recv.surface() == s));
            op.links[s] = SurfaceLinks::new(op.ends(list), list);
        }
        op
    }

    /// The tree ids of the links' ends.
    fn ends(&self, links: &[Link]) -> Vec<(u32, u32)> {
        links
            .iter()
            .map(|l| {
                let r = self
                    .tree
                    .id(l.recv)
                    .expect("link endpoints are in the tree");
                let s = self.tree.id(l.src).expect("link endpoints are in the tree");
                (r, s)
            })
            .collect()
    }

    /// The tree of the link endpoints `keys`, its leaves and node order,
    /// with no links stored (the streamed solve gathers without them).
    pub(super) fn without_links(
        basis: &Basis,
        surfaces: usize,
        keys: impl IntoIterator<Item = NodeKey>,
    ) -> Self {
        let tree = Tree::<D>::from_keys(surfaces, keys.into_iter().filter(|k| !k.is_cluster()));
        let order: Vec<Vec<u32>> = (0..surfaces).map(|s| tree.surface_nodes(s)).collect();
        let leaves: Vec<Vec<u32>> = order
            .iter()
            .map(|o| o.iter().copied().filter(|&i| tree.is_leaf(i)).collect())
            .collect();
        let n = D::coeffs(basis);
        let mut offsets = vec![0; surfaces + 1];
        for s in 0..surfaces {
            offsets[s + 1] = offsets[s] + leaves[s].len() * n;
        }
        HierarchicalOperator {
            blocks: ChildBlocks::new::<D>(basis),
            tree,
            n,
            links: vec![SurfaceLinks::default(); surfaces],
            leaves,
            offsets,
            order,
            clusters: None,
        }
    }

    /// Receiver surfaces whose blocks are one run in one chunk, and all
    /// with links — a profiling aid (WAVRAD_TRACE).
    pub fn contiguous_surfaces(&self) -> (usize, usize) {
        let with = self.links.iter().filter(|l| !l.ends.is_empty());
        (with.clone().filter(|l| l.contiguous).count(), with.count())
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
        if let Some(cl) = &self.clusters {
            for c in 0..cl.count {
                self.pull_cluster(cl, c, &mut b);
            }
        }
        b
    }

    /// A cluster's power from its children's (surface roots: `Σ_a m_a b_a`).
    fn pull_cluster(&self, cl: &ClusterPart, c: usize, b: &mut [f64]) {
        let n = self.n;
        let id = cl.first as usize + c;
        let mut power = 0.0;
        for &child in self.tree.cluster_children(id as u32) {
            let (child, key) = (child as usize, self.tree.nodes[child as usize].key);
            power += match key.tree.as_surface() {
                Some(s) => cl.moments[s * n..(s + 1) * n]
                    .iter()
                    .zip(&b[child * n..(child + 1) * n])
                    .map(|(x, y)| x * y)
                    .sum(),
                None => b[child * n],
            };
        }
        b[id * n] = power;
    }

    /// The cluster index of the cluster above node `id` (None at the root).
    fn cluster_above(&self, cl: &ClusterPart, id: u32) -> Option<usize> {
        self.tree.nodes[id as usize]
            .parent
            .map(|p| (p - cl.first) as usize)
    }

    /// The irradiance each surface gets through the clusters above it, from
    /// the node coefficients `b` (empty without clusters).
    pub(super) fn cluster_irradiance(&self, b: &[f64]) -> Vec<f64> {
        let Some(cl) = &self.clusters else {
            return Vec::new();
        };
        let n = self.n;
        let mut acc = vec![0.0; cl.count];
        cl.links.for_each(|r, src, k| {
            let bs = &b[src as usize * n..(src as usize + 1) * n];
            acc[(r - cl.first) as usize] += k[..n].iter().zip(bs).map(|(x, y)| x * y).sum::<f64>();
        });
        // Parents have the larger indices: accumulate from the root down.
        for c in (0..cl.count).rev() {
            if let Some(p) = self.cluster_above(cl, cl.first + c as u32) {
                acc[c] += acc[p];
            }
        }
        self.tree
            .roots
            .iter()
            .map(|&root| self.cluster_above(cl, root).map_or(0.0, |c| acc[c]))
            .collect()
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
    /// `s` are zeroed first (other surfaces' nodes are left alone); `h` is
    /// [`Self::cluster_irradiance`] (empty without clusters).
    pub(super) fn gather_push_surface(&self, s: usize, b: &[f64], h: &[f64], g: &mut [f64]) {
        let n = self.n;
        for &id in &self.order[s] {
            g[id as usize * n..(id as usize + 1) * n]
                .iter_mut()
                .for_each(|v| *v = 0.0);
        }
        self.gather(s, b, g);
        self.add_cluster_irradiance(s, h, g);
        self.push(s, g);
    }

    /// `g_root(s) += ρ_s h_s · 1` (the constant's root coefficients).
    fn add_cluster_irradiance(&self, s: usize, h: &[f64], g: &mut [f64]) {
        if let (Some(cl), Some(&hs)) = (&self.clusters, h.get(s)) {
            if hs != 0.0 {
                let root = self.tree.roots[s] as usize;
                let f = cl.rho[s] * hs;
                for (ga, c) in g[root * self.n..(root + 1) * self.n]
                    .iter_mut()
                    .zip(&cl.constant)
                {
                    *ga += f * c;
                }
            }
        }
    }

    /// Gather and push for every receiver surface: the inner products at
    /// every node.
    pub(super) fn gather_push_all(&self, b: &[f64]) -> Vec<f64> {
        let h = self.cluster_irradiance(b);
        let mut g = vec![0.0; self.tree.len() * self.n];
        for s in 0..self.leaves.len() {
            self.gather_push_surface(s, b, &h, &mut g);
        }
        g
    }

    /// Gather over the links of receiver surface `s` into `g` (node-indexed).
    fn gather(&self, s: usize, b: &[f64], g: &mut [f64]) {
        let n = self.n;
        self.links[s].for_each(|r, src, k| {
            let bs = &b[src as usize * n..(src as usize + 1) * n];
            gather_link(k, bs, &mut g[r as usize * n..(r as usize + 1) * n]);
        });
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
        self.add_cluster_irradiance(s, &self.cluster_irradiance(b), &mut g);
        self.push(s, &mut g);
        g
    }

    /// The leaf coefficients of `prev`'s radiosity, projected onto this
    /// tree's leaves (a warm start for the next solve).
    pub fn project(&self, basis: &Basis, prev: &Solution<D>) -> Vec<f64> {
        let n = self.n;
        let rule = basis.product_rule(1);
        let mut x = vec![0.0; self.len()];
        let mut phi = vec![0.0; n];
        for s in 0..self.leaves.len() {
            for (i, &leaf) in self.leaves[s].iter().enumerate() {
                let key = self.tree.nodes[leaf as usize].key;
                let (lo, w) = D::param_box(key);
                let off = self.offsets[s] + i * n;
                let measure = D::measure(w);
                D::for_each_point(lo, w, &rule.nodes, &rule.weights, |p, wt| {
                    let b = prev.eval(s, p);
                    prev.node_functions(key, p, &mut phi);
                    for a in 0..n {
                        x[off + a] += wt * measure * b * phi[a];
                    }
                });
            }
        }
        x
    }

    /// The emission coefficients at the leaves.
    pub fn emission(&self, basis: &Basis, world: &dyn EmissionSource) -> Vec<f64> {
        let n = self.n;
        let mut e = vec![0.0; self.len()];
        for s in 0..self.leaves.len() {
            for (i, &leaf) in self.leaves[s].iter().enumerate() {
                let (_, w) = D::param_box(self.tree.nodes[leaf as usize].key);
                let off = self.offsets[s] + i * n;
                basis.project_constant(D::DIM, w, world.emission_of(s), &mut e[off..off + n]);
            }
        }
        e
    }

    /// One colour channel's solution from its node coefficients `b` and
    /// the gathered inner products `g` of the largest-channel links, `g`
    /// scaled per receiver surface by the channel's reflectance ratio
    /// `rho_scale` (a ratio of exactly 1 leaves it untouched).
    pub(super) fn channel_solution(
        &self,
        basis: &Basis,
        max_level: u8,
        emission: Vec<f64>,
        rho_scale: &[f64],
        b: Vec<f64>,
        mut g: Vec<f64>,
    ) -> Solution<D> {
        let n = self.n;
        for (order, &f) in self.order.iter().zip(rho_scale) {
            if f != 1.0 {
                for &id in order {
                    let r = id as usize * n..(id as usize + 1) * n;
                    g[r].iter_mut().for_each(|v| *v *= f);
                }
            }
        }
        Solution::new(basis.clone(), self.tree.clone(), max_level, emission, b, g)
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

impl<D: Domain> Operator for HierarchicalOperator<D> {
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
        let h = self.cluster_irradiance(&b);
        let n = self.n;
        let len = self.tree.len() * n;
        let parts: Vec<Vec<f64>> = (0..self.leaves.len())
            .into_par_iter()
            .map_init(
                || vec![0.0; len],
                |g, s| {
                    self.gather_push_surface(s, &b, &h, g);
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
        let h = self.cluster_irradiance(&b);
        let mut g = vec![0.0; self.tree.len() * n];
        for (s, &f) in scale.iter().enumerate().take(self.leaves.len()) {
            self.gather_push_surface(s, &b, &h, &mut g);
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
