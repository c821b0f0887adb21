//! Unit tests of the shared core, on a toy world whose transport is known in
//! closed form, for both domains.
//!
//! * [`toy`]: the toy world (two or three surfaces, constant Jacobians,
//!   `G = g·(1 + α u)(1 + α v)` in the first parameter of each end).
//! * [`domain`]: key arithmetic, parameter boxes, tensor rules, node
//!   functions, the arena and its cluster slots.
//! * [`filters`]: pull and push against the filter definitions, and the
//!   projection of a constant.
//! * [`refinement`]: links and coefficients by hand, eps = 0, the link cap,
//!   the streamed full matrix.

mod domain;
mod filters;
mod refinement;
mod toy;
