//! Node keys and the node arena.
//!
//! A node is keyed by (surface, level, Morton index). At level ℓ a D = 1 node
//! with index i covers `[i/2^ℓ, (i+1)/2^ℓ]`; a D = 2 node's index interleaves
//! the u index (even bits) and v index (odd bits). Children of index i are
//! `2^D·i + c`, with c in Morton order (bit 0 = upper u half, bit 1 = upper v half).
//!
//! The arena holds every link endpoint and its ancestors; a subdivided node
//! always has all 2^D children, so the leaves tile each surface. Node
//! coefficients are stored flat: node `id` owns `[id·n, (id+1)·n)`, n = M^D.

use std::collections::HashMap;

use ndarray::Array2;

use crate::basis::Basis;

/// A node of a surface's tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct NodeKey {
    pub surface: u32,
    pub level: u8,
    pub index: u64,
}

impl NodeKey {
    pub fn root(surface: usize) -> NodeKey {
        NodeKey {
            surface: surface as u32,
            level: 0,
            index: 0,
        }
    }

    /// The 2^D children in Morton order.
    pub fn children(self, dim: usize) -> impl Iterator<Item = NodeKey> {
        let k = 1u64 << dim;
        (0..k).map(move |c| NodeKey {
            surface: self.surface,
            level: self.level + 1,
            index: self.index * k + c,
        })
    }

    pub fn parent(self, dim: usize) -> Option<NodeKey> {
        (self.level > 0).then(|| NodeKey {
            surface: self.surface,
            level: self.level - 1,
            index: self.index >> dim,
        })
    }

    /// Which child of its parent this node is.
    pub fn child_slot(self, dim: usize) -> usize {
        (self.index & ((1 << dim) - 1)) as usize
    }

    /// Integer (u, v) cell coordinates at this level.
    pub fn cell(self, dim: usize) -> (u64, u64) {
        if dim == 1 {
            return (self.index, 0);
        }
        let (mut u, mut v) = (0u64, 0u64);
        for b in 0..self.level as u64 {
            u |= ((self.index >> (2 * b)) & 1) << b;
            v |= ((self.index >> (2 * b + 1)) & 1) << b;
        }
        (u, v)
    }

    /// The parameter box `(lo, width)`; for D = 1 the second entries are 0 and 1.
    pub fn param_box(self, dim: usize) -> ([f64; 2], f64) {
        let w = 0.5f64.powi(self.level as i32);
        let (u, v) = self.cell(dim);
        if dim == 1 {
            ([u as f64 * w, 0.0], w)
        } else {
            ([u as f64 * w, v as f64 * w], w)
        }
    }

    /// The key at `level` whose box contains parameter point `p` of this surface.
    pub fn containing(surface: usize, level: u8, p: [f64; 2], dim: usize) -> NodeKey {
        let n = 1u64 << level;
        let cell = |x: f64| ((x * n as f64).floor().max(0.0) as u64).min(n - 1);
        let (u, v) = (cell(p[0]), if dim == 2 { cell(p[1]) } else { 0 });
        let index = if dim == 1 {
            u
        } else {
            let mut idx = 0u64;
            for b in 0..level as u64 {
                idx |= ((u >> b) & 1) << (2 * b);
                idx |= ((v >> b) & 1) << (2 * b + 1);
            }
            idx
        };
        NodeKey {
            surface: surface as u32,
            level,
            index,
        }
    }

    /// Does this node's box contain `other`'s?
    pub fn is_ancestor_or_self(self, other: NodeKey, dim: usize) -> bool {
        self.surface == other.surface
            && self.level <= other.level
            && other.index >> (dim * (other.level - self.level) as usize) == self.index
    }
}

/// One node of the arena.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub key: NodeKey,
    pub parent: Option<u32>,
    /// Index of the first of the 2^D consecutive children, if subdivided.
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
    pub fn new(basis: &Basis, dim: usize) -> ChildBlocks {
        let d: Array2<f64> = if dim == 1 {
            basis.dual().clone()
        } else {
            basis.dual_2d()
        };
        let n = basis.m().pow(dim as u32);
        let blocks = (0..1usize << dim)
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

/// The node arena of every surface's tree.
#[derive(Debug, Clone)]
pub struct Tree {
    pub dim: usize,
    pub nodes: Vec<Node>,
    /// Root node id of each surface.
    pub roots: Vec<u32>,
    index: HashMap<NodeKey, u32>,
}

impl Tree {
    /// The arena holding the roots of `surfaces` surfaces and every key in
    /// `keys` with its ancestors; subdivided nodes get all their children.
    /// Node ids are assigned in a deterministic (breadth-first, key) order.
    pub fn from_keys(dim: usize, surfaces: usize, keys: impl IntoIterator<Item = NodeKey>) -> Tree {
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
                cur = c.parent(dim);
            }
        }
        // Complete sibling sets.
        let parents: Vec<NodeKey> = wanted.iter().filter_map(|k| k.parent(dim)).collect();
        for p in parents {
            for c in p.children(dim) {
                wanted.insert(c);
            }
        }
        let mut tree = Tree {
            dim,
            nodes: Vec::with_capacity(wanted.len()),
            roots: Vec::with_capacity(surfaces),
            index: HashMap::with_capacity(wanted.len()),
        };
        // Breadth-first per surface so that children are consecutive.
        for s in 0..surfaces {
            let root = NodeKey::root(s);
            let id = tree.push(root, None);
            tree.roots.push(id);
            let mut queue = std::collections::VecDeque::from([id]);
            while let Some(id) = queue.pop_front() {
                let key = tree.nodes[id as usize].key;
                let first = key.children(dim).next().expect("at least one child");
                if wanted.contains(&first) {
                    let first_id = tree.nodes.len() as u32;
                    for c in key.children(dim) {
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

    pub fn id(&self, key: NodeKey) -> Option<u32> {
        self.index.get(&key).copied()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Ids of the children of `id`, if any.
    pub fn children(&self, id: u32) -> Option<std::ops::Range<u32>> {
        self.nodes[id as usize]
            .first_child
            .map(|f| f..f + (1u32 << self.dim))
    }

    /// Leaf ids of the whole arena, in id order.
    pub fn leaves(&self) -> Vec<u32> {
        (0..self.nodes.len() as u32)
            .filter(|&i| self.nodes[i as usize].first_child.is_none())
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
    pub fn leaf_at(&self, surface: usize, p: [f64; 2]) -> u32 {
        let mut id = self.roots[surface];
        let (mut lo, mut w) = ([0.0f64, 0.0f64], 1.0f64);
        while let Some(ch) = self.children(id) {
            w *= 0.5;
            let mut slot = 0;
            if p[0] >= lo[0] + w {
                slot |= 1;
                lo[0] += w;
            }
            if self.dim == 2 && p[1] >= lo[1] + w {
                slot |= 2;
                lo[1] += w;
            }
            id = ch.start + slot;
        }
        id
    }
}
