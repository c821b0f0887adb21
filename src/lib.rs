//! wavrad: a research workbench for wavelet radiosity (Gortler, Schröder,
//! Cohen, Hanrahan, SIGGRAPH 1993).
//!
//! The radiosity equation `B = E + ρ K B` is projected into a tree-wavelet
//! basis. Everything here is one of five things: a [`basis`] (M smooth
//! functions per node and its two-scale relation), a domain (the parameter
//! interval of a segment or the square of a quadrilateral, as a binary tree or
//! quadtree, [`hierarchy`]), a world's kernel with visibility ([`flatland`],
//! [`quad`]), a projection (bottom-up via [`transform`], or top-down via the
//! oracle of [`hierarchy`]) and a solver ([`hierarchy::solve`]). Around them:
//! [`render`] (pictures from the basis functions), [`plot`], [`study`] (the
//! paper's figures) and [`io`] / [`outdir`] (atomic outputs).
//!
//! Both worlds, [`flatland`] (segments in a plane) and [`quad`] (planar
//! quadrilaterals in 3D), run one pipeline of the same shape:
//! `flatland::solve(&scene, &options)` and `quad::solve(&scene, &options)`
//! check the options, cap the links at the memory, solve, and return a
//! `Solved` with its `stats` (stats.json) and `samples()`; `Solved::write`
//! writes the files of `wavrad flatland solve` and `wavrad solve`. Every
//! default is in [`defaults`]; `examples/` holds a study written this way.
//!
//! The library never prints; it returns values and typed errors.

pub mod basis;
pub mod colour;
pub mod defaults;
pub mod enclosure;
pub mod flatland;
pub mod geometry_scale;
pub mod hierarchy;
pub mod io;
mod locate;
pub mod outdir;
pub mod pipeline;
pub mod plot;
pub mod quad;
pub mod quadrature;
pub mod render;
pub mod scene_error;
pub mod study;
pub mod transform;
pub mod vector;
