//! Node keys: which tree a node belongs to, its level and its Morton index.
//!
//! A key names a tree ([`TreeId`]) and a node within it. A tree is either a
//! surface's 2^D-tree over its parameter domain or a cluster (a node above
//! the surface roots, see the module docs of [`super`]). Surface trees take
//! the ids `0..2^31` (the surface index), clusters the ids from `2^31` up, so
//! every surface key sorts before every cluster key and surface keys sort
//! exactly as (surface, level, index).
//!
//! The arithmetic of levels and indices (children, parent, the node
//! containing a point, the parameter box) depends on the domain and lives in
//! [`super::Domain`]; it applies to surface keys only.

/// The tree a node belongs to: a surface's or a cluster's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct TreeId(u32);

/// The bit that marks a cluster id.
const CLUSTER_BIT: u32 = 1 << 31;

impl TreeId {
    /// The tree of surface `s`.
    #[inline]
    pub fn surface(s: usize) -> TreeId {
        debug_assert!(s < CLUSTER_BIT as usize, "surface index {s} too large");
        TreeId(s as u32)
    }

    /// The tree of cluster `c` (a single node whose children are listed in
    /// the arena, [`super::Tree::add_cluster`]).
    #[inline]
    pub fn cluster(c: usize) -> TreeId {
        debug_assert!(c < CLUSTER_BIT as usize, "cluster index {c} too large");
        TreeId(CLUSTER_BIT | c as u32)
    }

    #[inline]
    pub fn is_cluster(self) -> bool {
        self.0 & CLUSTER_BIT != 0
    }

    /// The surface index, or None for a cluster.
    #[inline]
    pub fn as_surface(self) -> Option<usize> {
        (!self.is_cluster()).then_some(self.0 as usize)
    }

    /// The cluster index, or None for a surface.
    #[inline]
    pub fn as_cluster(self) -> Option<usize> {
        self.is_cluster()
            .then_some((self.0 & !CLUSTER_BIT) as usize)
    }

    /// The place of this tree in a per-tree table holding the `surfaces`
    /// surfaces first, then the clusters: `s` for surface s, `surfaces + c`
    /// for cluster c.
    #[inline]
    pub fn slot(self, surfaces: usize) -> usize {
        match self.as_cluster() {
            Some(c) => surfaces + c,
            None => self.0 as usize,
        }
    }

    /// The id's 32 bits: the surface index for a surface. The visibility
    /// streams hash these, so a surface node's stream depends on (surface,
    /// level, index) alone.
    #[inline]
    pub fn raw(self) -> u32 {
        self.0
    }
}

/// A node: its tree, level and Morton index within the level.
///
/// Surface keys order as (surface, level, index), which fixes the order of
/// linked pairs, the budget queue's tie-break and the canonical order of a
/// visibility stream's two keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct NodeKey {
    pub tree: TreeId,
    pub level: u8,
    pub index: u64,
}

impl NodeKey {
    /// The node `index` at `level` of surface `surface`'s tree.
    #[inline]
    pub fn new(surface: usize, level: u8, index: u64) -> NodeKey {
        NodeKey {
            tree: TreeId::surface(surface),
            level,
            index,
        }
    }

    /// The root of surface `surface`'s tree (its whole parameter domain).
    #[inline]
    pub fn root(surface: usize) -> NodeKey {
        NodeKey::new(surface, 0, 0)
    }

    /// The key of cluster `c`.
    #[inline]
    pub fn cluster(c: usize) -> NodeKey {
        NodeKey {
            tree: TreeId::cluster(c),
            level: 0,
            index: 0,
        }
    }

    /// The surface of a surface node (a cluster key is a logic error).
    #[inline]
    pub fn surface(self) -> usize {
        debug_assert!(!self.tree.is_cluster(), "{self:?} is a cluster");
        self.tree.0 as usize
    }

    #[inline]
    pub fn is_cluster(self) -> bool {
        self.tree.is_cluster()
    }
}
