//! Links and the storage of their coefficients.
//!
//! A link's n×n coefficients are a [`Block`]: a view of a shared chunk of
//! f64s. The blocks a receiver surface's refinement computes are laid out
//! in one chunk per surface, in the order of its pairs, and every holder of
//! a link (the refinement cache, the pass's links, the operator that
//! gathers through them and the result) shares that chunk. The
//! coefficients are stored once, with no allocation per link, and the
//! operator reads each surface's blocks in order from one place.

use std::ops::Deref;
use std::sync::Arc;

use super::NodeKey;

/// A link: receiver, source and its n×n φφ coefficients (ρ_p included).
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub recv: NodeKey,
    pub src: NodeKey,
    pub k: Block,
}

/// A block of coefficients: `len` values from `start` in a shared chunk.
#[derive(Clone)]
pub struct Block {
    chunk: Arc<[f64]>,
    start: u32,
    len: u32,
}

impl Block {
    /// A block in a chunk of its own.
    pub fn new(values: &[f64]) -> Block {
        let len = u32::try_from(values.len()).expect("a block fits in u32 values");
        Block {
            chunk: Arc::from(values),
            start: 0,
            len,
        }
    }

    /// The `len` values from `start` of `chunk`.
    pub(super) fn in_chunk(chunk: &Arc<[f64]>, start: usize, len: usize) -> Block {
        assert!(start + len <= chunk.len(), "a block lies within its chunk");
        Block {
            chunk: chunk.clone(),
            start: start as u32,
            len: len as u32,
        }
    }

    /// The chunk and where in it the block starts.
    pub(super) fn place(&self) -> (&Arc<[f64]>, usize) {
        (&self.chunk, self.start as usize)
    }
}

impl Deref for Block {
    type Target = [f64];
    #[inline]
    fn deref(&self) -> &[f64] {
        &self.chunk[self.start as usize..(self.start + self.len) as usize]
    }
}

impl PartialEq for Block {
    fn eq(&self, other: &Block) -> bool {
        **self == **other
    }
}

impl std::fmt::Debug for Block {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_of_one_chunk_read_back_their_values() {
        let chunk: Arc<[f64]> = Arc::from(vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        let a = Block::in_chunk(&chunk, 0, 2);
        let b = Block::in_chunk(&chunk, 2, 3);
        assert_eq!(&a[..], &[1.0, 2.0]);
        assert_eq!(&b[..], &[3.0, 4.0, 5.0]);
        assert!(Arc::ptr_eq(a.place().0, b.place().0));
        assert_eq!((b.place().0.len(), b.place().1), (5, 2));
        assert_eq!(a, Block::new(&[1.0, 2.0]));
        assert_ne!(a, b);
    }

    #[test]
    #[should_panic(expected = "within its chunk")]
    fn a_block_past_its_chunk_is_refused() {
        let chunk: Arc<[f64]> = Arc::from(vec![1.0, 2.0]);
        let _ = Block::in_chunk(&chunk, 1, 2);
    }
}
