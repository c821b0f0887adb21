//! A renderer from the basis functions (issue 5; the paper's Fig 14 is
//! "rendered directly from the basis functions"): ray-cast every pixel
//! through the BVH, find the hit quad and its parameter point (u, v), and
//! evaluate the radiosity of the leaf there, `Σ_a B_a φ_a(u, v)`, with no
//! Gouraud smoothing. Radiance is radiosity (Lambertian surfaces).
//!
//! * [`camera`]: pinhole camera, `--camera` parsing, default views.
//! * [`trace`]: jittered seeded primary rays, hits, per-channel radiosity.
//! * [`tone`]: exposure (given or automatic), clamp, sRGB, PNG bytes.
//! * [`ply`]: the leaf mesh with per-vertex colours.

pub mod camera;
pub mod ply;
pub mod tone;
pub mod trace;

pub use camera::{default_camera, Camera, CameraError};
pub use trace::{radiance, render, render_observed, LinearImage, RenderParams, SurfaceHit, Tracer};
