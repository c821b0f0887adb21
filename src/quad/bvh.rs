//! Bounding-volume hierarchies over the scene's quads.
//!
//! * [`Bvh`] (`segment.rs`): segment queries for visibility (does the open
//!   segment x→y cross a quad?) and a closest-hit query, on a median-split
//!   tree.
//! * [`RayBvh`] (`ray.rs`): primary rays of the renderer, on a flat tree
//!   with surface-area-heuristic splits and precomputed edge planes.
//! * `hit.rs`: the per-quad tests both share, and [`RayHit`].

mod hit;
mod ray;
mod segment;

pub use hit::{ray_hits_quad, segment_hits_quad, RayHit};
pub use ray::RayBvh;
pub use segment::{Bvh, LastBlocker};
