//! Tree nodes of a segment's parameter interval (DESIGN, "Determinism":
//! nodes are keyed by (surface, level, Morton index); in 1D the Morton index
//! is the plain index within the level).

/// A node of segment `segment`'s binary tree: it covers the parameter
/// interval `[index / 2^level, (index + 1) / 2^level]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeRef {
    pub segment: usize,
    pub level: u32,
    pub index: u64,
}

impl NodeRef {
    /// The root node (the whole segment).
    pub fn root(segment: usize) -> NodeRef {
        NodeRef {
            segment,
            level: 0,
            index: 0,
        }
    }

    /// The parameter width 2^-level.
    pub fn width(&self) -> f64 {
        if self.level < 64 {
            1.0 / (1u64 << self.level) as f64
        } else {
            (-(self.level as f64)).exp2()
        }
    }

    /// The parameter interval `(a, b)` it covers.
    pub fn interval(&self) -> (f64, f64) {
        let w = self.width();
        (self.index as f64 * w, (self.index + 1) as f64 * w)
    }

    /// The two children (left, right).
    pub fn children(&self) -> [NodeRef; 2] {
        let c = |i| NodeRef {
            segment: self.segment,
            level: self.level + 1,
            index: 2 * self.index + i,
        };
        [c(0), c(1)]
    }

    /// The key `(segment, level, index)` that seeds random streams.
    pub fn key(&self) -> (usize, u32, u64) {
        (self.segment, self.level, self.index)
    }
}
