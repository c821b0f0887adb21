//! Flatland (D = 1): radiosity in a plane (the paper's Fig. 5 environment,
//! "Flatland [13] is radiosity in a plane").
//!
//! - [`scene`]: JSON scenes of directed segments, validated with positions.
//! - [`kernel`]: the point kernel `G = cosθx cosθy / (2r)`, the exact
//!   point-to-segment form factor and Hottel's crossed strings.
//! - [`visibility`]: exact unoccluded test, then seeded stratified rays.
//! - [`galerkin`]: the one element-pair integrator ([`pair_coefficients`])
//!   used by the dense matrices and by top-down links at any level, and the
//!   dense pair / whole-scene Galerkin matrices.
//! - [`solver`]: one solve with any of the three projections
//!   ([`solve_scene`]); [`pipeline`]: the whole `wavrad flatland solve`
//!   ([`solve`]: its checks, memory cap and outputs, [`stats`]).
//!
//! Conventions are DESIGN's ("Conventions every part shares"): parameter
//! s ∈ [0, 1] from `from` to `to`, parameter-orthonormal node functions,
//! front normal = tangent rotated +90°.

pub mod galerkin;
pub mod geom;
pub mod kernel;
mod pair_quadrature;
pub mod pipeline;
pub mod scene;
pub mod solver;
pub mod stats;
pub mod visibility;
pub mod world;

pub use galerkin::{
    dense_bytes, dense_galerkin, full_galerkin, pair_coefficients, phi_means, DenseMatrix,
    FullGalerkin, PairCoefficients,
};
pub use kernel::{exchange, form_factor, point_kernel, point_to_segment};
pub use pipeline::{solve, Plan, SolveError, Solved};
pub use scene::{Scene, SceneError, Segment};
pub use solver::{solve_scene, solve_scene_observed, FlatlandSolve, Options, Projection};
pub use stats::{Samples, Stats};
pub use visibility::{Visibility, VisibilityEstimate};
pub use world::FlatlandWorld;
