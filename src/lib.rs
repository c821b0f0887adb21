//! wavrad: a research workbench for wavelet radiosity (Gortler, Schröder,
//! Cohen, Hanrahan, SIGGRAPH 1993).
//!
//! The radiosity equation `B = E + ρ K B` is projected into a tree-wavelet
//! basis. Everything here is one of five things: a [`basis`] (M smooth
//! functions per node and its two-scale relation), a domain (the parameter
//! interval of a segment or the square of a quadrilateral, as a binary tree or
//! quadtree), a kernel with visibility ([`flatland`]), a projection (bottom-up
//! via [`transform`], or top-down via an oracle) and a solver.
//!
//! The library never prints; it returns values and typed errors.

pub mod basis;
pub mod colour;
pub mod enclosure;
pub mod flatland;
pub mod geometry_scale;
pub mod hierarchy;
pub mod io;
mod locate;
pub mod outdir;
pub mod plot;
pub mod quad;
pub mod quadrature;
pub mod render;
pub mod scene_error;
pub mod study;
pub mod transform;
pub mod vector;
