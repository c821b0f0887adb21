//! The defaults of a solve, in one place. The library's option structs
//! (`flatland::Options`, `quad::Options`) start from them, and the command
//! line's `default_value`s read them, so that a run from Rust and a run from
//! the command line agree unless told otherwise.

/// Refinement threshold eps of both worlds (`wavrad solve`, `render` and
/// `flatland solve`): a pair is linked when its brightness-weighted kernel
/// misfit is at most eps · Φ.
pub const EPS: f64 = 1e-4;

/// Relative L1 change of B per sweep under which the iterative solver stops.
pub const TOL: f64 = 1e-6;

/// Seed of the visibility rays (and of `render`'s pixel jitter).
pub const SEED: u64 = 0;

/// Finest level L of a 3D solve: elements of parameter size 2^-L.
pub const QUAD_MAX_LEVEL: u8 = 4;

/// Smallest element of `--max-level auto`, as a fraction of the scene's
/// total area (RenderPark's default minimum element area).
pub const MIN_ELEMENT_AREA: f64 = 1e-6;

/// Finest level L of a flatland solve.
pub const FLATLAND_MAX_LEVEL: u8 = 8;

/// Rays per partially occluded pair, in both worlds.
pub const RAYS: usize = crate::quad::DEFAULT_RAYS;

/// The office's documented refinement (eps and L), the defaults of
/// `wavrad render` and Fig 14 for it (see `quad::office`).
pub use crate::quad::office::{
    OFFICE_DEFAULT_EPS as OFFICE_EPS, OFFICE_DEFAULT_LEVEL as OFFICE_MAX_LEVEL,
};

/// Samples per axis and surface of `samples.csv`.
pub const SAMPLES: usize = 64;

/// Samples per axis and surface of `samples.csv` for scenes of more than
/// [`SAMPLES_MANY_SURFACES`] surfaces (the office: 526 · 8² rows).
pub const SAMPLES_LARGE_SCENE: usize = 8;

/// Surfaces above which a scene gets [`SAMPLES_LARGE_SCENE`].
pub const SAMPLES_MANY_SURFACES: usize = 16;

/// Render image size and jittered samples per pixel.
pub const WIDTH: usize = 800;
pub const HEIGHT: usize = 600;
pub const SPP: usize = 4;

/// Samples per axis of `samples.csv` for a scene of `surfaces` surfaces.
/// Larger scenes take the most per axis that keep `samples.csv` within
/// [`crate::quad::pipeline::MAX_SAMPLE_ROWS`] rows (at least 1).
pub fn samples(surfaces: usize) -> usize {
    let n = if surfaces > SAMPLES_MANY_SURFACES {
        SAMPLES_LARGE_SCENE
    } else {
        SAMPLES
    };
    let fit =
        ((crate::quad::pipeline::MAX_SAMPLE_ROWS as f64 / surfaces.max(1) as f64).sqrt()) as usize;
    n.min(fit.max(1))
}

/// eps of a 3D scene with its own settings: the office's, else [`EPS`]
/// (`wavrad render`; `wavrad solve` takes [`EPS`] for every scene).
pub fn scene_eps(scene: &str) -> f64 {
    if scene == "office" {
        OFFICE_EPS
    } else {
        EPS
    }
}

/// L of a 3D scene with its own settings: the office's, else
/// [`QUAD_MAX_LEVEL`] (as [`scene_eps`]).
pub fn scene_max_level(scene: &str) -> u8 {
    if scene == "office" {
        OFFICE_MAX_LEVEL
    } else {
        QUAD_MAX_LEVEL
    }
}
