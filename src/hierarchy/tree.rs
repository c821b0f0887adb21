//! The node arena and the per-child filter blocks.
//!
//! The arena holds every link endpoint and its ancestors; a subdivided node
//! always has all 2^D children, so the leaves tile each surface. Node
//! coefficients are stored flat: node `id` owns `[id·n, (id+1)·n)`, n = M^D.
//! Surface nodes take the ids from 0, surface by surface, breadth first;
//! cluster nodes ([`Tree::add_cluster`]) are appended after them, so adding
//! clusters moves no surface node.

use std::collections::HashMap;
use std::marker::PhantomData;

use super::domain::Domain;
use super::key::NodeKey;
use crate::basis::Basis;

/// One node of the arena.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub key: NodeKey,
    /// The parent's id: the node above in the surface's tree, or the
    /// cluster that holds a surface root or a cluster.
    pub parent: Option<u32>,
    /// Index of the first of the 2^D consecutive children of a subdivided
    /// surface node (None for a surface leaf and for a cluster, whose
    /// children are [`Tree::cluster_children`]).
    pub first_child: Option<u32>,
}

/// The per-child blocks of the dual filter, `P_c = D_D[φ rows, child c columns]`.
///
/// Pull (primal coefficients, analysis with D): `b_parent = Σ_c P_c b_c`.
/// Push (inner products, synthesis with Dᵀ restricted to the φ part):
/// `g_c += P_cᵀ g_parent`.
#[derive(Debug, Clone)]
pub struct ChildBlocks {
    pub n: usize,
    pub blocks: Vec<Vec<f64>>,
}

impl ChildBlocks {
    /// The blocks of `basis` on domain `D`.
    pub fn new<D: Domain>(basis: &Basis) -> ChildBlocks {
        let d = D::dual_filter(basis);
        let n = D::coeffs(basis);
        let blocks = (0..D::CHILDREN)
            .map(|c| {
                let mut b = vec![0.0; n * n];
                for r in 0..n {
                    for k in 0..n {
                        b[r * n + k] = d[[r, c * n + k]];
                    }
                }
                b
            })
            .collect();
        ChildBlocks { n, blocks }
    }

    /// `parent += P_c · child`.
    #[inline]
    pub fn pull_add(&self, c: usize, child: &[f64], parent: &mut [f64]) {
        let b = &self.blocks[c];
        for (r, p) in parent.iter_mut().enumerate() {
            *p += (0..self.n)
                .map(|k| b[r * self.n + k] * child[k])
                .sum::<f64>();
        }
    }

    /// `child += P_cᵀ · parent`.
    #[inline]
    pub fn push_add(&self, c: usize, parent: &[f64], child: &mut [f64]) {
        let b = &self.blocks[c];
        for (k, ch) in child.iter_mut().enumerate() {
            *ch += (0..self.n)
                .map(|r| b[r * self.n + k] * parent[r])
                .sum::<f64>();
        }
    }
}

/// The node arena of every surface's tree (and of any clusters above them).
#[derive(Debug, Clone)]
pub struct Tree<D> {
    pub nodes: Vec<Node>,
    /// Root node id of each surface.
    pub roots: Vec<u32>,
    /// The node id of each cluster and the ids of its children.
    clusters: Vec<(u32, Vec<u32>)>,
    index: HashMap<NodeKey, u32>,
    domain: PhantomData<D>,
}

impl<D: Domain> Tree<D> {
    /// The arena holding the roots of `surfaces` surfaces and every key in
    /// `keys` with its ancestors; subdivided nodes get all their children.
    /// Node ids are assigned in a deterministic (breadth-first, key) order.
    pub fn from_keys(surfaces: usize, keys: impl IntoIterator<Item = NodeKey>) -> Tree<D> {
        let mut wanted: std::collections::BTreeSet<NodeKey> = std::collections::BTreeSet::new();
        for s in 0..surfaces {
            wanted.insert(NodeKey::root(s));
        }
        for k in keys {
            let mut cur = Some(k);
            while let Some(c) = cur {
                if !wanted.insert(c) {
                    break;
                }
                cur = D::parent(c);
            }
        }
        // Complete sibling sets.
        let parents: Vec<NodeKey> = wanted.iter().filter_map(|&k| D::parent(k)).collect();
        for p in parents {
            wanted.extend(D::children(p));
        }
        let mut tree = Tree {
            nodes: Vec::with_capacity(wanted.len()),
            roots: Vec::with_capacity(surfaces),
            clusters: Vec::new(),
            index: HashMap::with_capacity(wanted.len()),
            domain: PhantomData,
        };
        // Breadth-first per surface so that children are consecutive.
        for s in 0..surfaces {
            let root = NodeKey::root(s);
            let id = tree.push(root, None);
            tree.roots.push(id);
            let mut queue = std::collections::VecDeque::from([id]);
            while let Some(id) = queue.pop_front() {
                let key = tree.nodes[id as usize].key;
                let first = D::children(key).next().expect("at least one child");
                if wanted.contains(&first) {
                    let first_id = tree.nodes.len() as u32;
                    for c in D::children(key) {
                        let cid = tree.push(c, Some(id));
                        queue.push_back(cid);
                    }
                    tree.nodes[id as usize].first_child = Some(first_id);
                }
            }
        }
        tree
    }

    fn push(&mut self, key: NodeKey, parent: Option<u32>) -> u32 {
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            key,
            parent,
            first_child: None,
        });
        self.index.insert(key, id);
        id
    }

    /// Appends a cluster node over `children` (surface roots or clusters
    /// without a parent yet), keyed [`NodeKey::cluster`] with the next
    /// cluster index, and returns its id. No surface node moves.
    pub fn add_cluster(&mut self, children: Vec<u32>) -> u32 {
        let key = NodeKey::cluster(self.clusters.len());
        let id = self.push(key, None);
        for &c in &children {
            let node = &mut self.nodes[c as usize];
            assert!(node.parent.is_none(), "node {c} already has a parent");
            assert!(
                node.key.is_cluster() || node.key.level == 0,
                "a cluster holds surface roots and clusters"
            );
            node.parent = Some(id);
        }
        self.clusters.push((id, children));
        id
    }

    /// The children of a cluster node (empty for a surface node).
    pub fn cluster_children(&self, id: u32) -> &[u32] {
        match self.nodes[id as usize].key.tree.as_cluster() {
            Some(c) => &self.clusters[c].1,
            None => &[],
        }
    }

    /// The node id of each cluster, by cluster index.
    pub fn clusters(&self) -> impl Iterator<Item = u32> + '_ {
        self.clusters.iter().map(|&(id, _)| id)
    }

    pub fn id(&self, key: NodeKey) -> Option<u32> {
        self.index.get(&key).copied()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Ids of the 2^D children of surface node `id`, if it is subdivided.
    #[inline]
    pub fn children(&self, id: u32) -> Option<std::ops::Range<u32>> {
        self.nodes[id as usize]
            .first_child
            .map(|f| f..f + D::CHILDREN as u32)
    }

    /// Is `id` a surface leaf (an element: a surface node not subdivided)?
    #[inline]
    pub fn is_leaf(&self, id: u32) -> bool {
        let node = &self.nodes[id as usize];
        node.first_child.is_none() && !node.key.is_cluster()
    }

    /// Leaf ids of the whole arena, in id order.
    pub fn leaves(&self) -> Vec<u32> {
        (0..self.nodes.len() as u32)
            .filter(|&i| self.is_leaf(i))
            .collect()
    }

    /// Node ids of one surface's tree, parents before children.
    pub fn surface_nodes(&self, surface: usize) -> Vec<u32> {
        let mut out = vec![self.roots[surface]];
        let mut i = 0;
        while i < out.len() {
            if let Some(ch) = self.children(out[i]) {
                out.extend(ch);
            }
            i += 1;
        }
        out
    }

    /// The deepest existing node whose box contains parameter point `p`.
    #[inline]
    pub fn leaf_at(&self, surface: usize, p: super::Param) -> u32 {
        let mut id = self.roots[surface];
        let (mut lo, mut w) = ([0.0f64, 0.0f64], 1.0f64);
        while let Some(ch) = self.children(id) {
            w *= 0.5;
            id = ch.start + D::descend(p, &mut lo, w) as u32;
        }
        id
    }
}
