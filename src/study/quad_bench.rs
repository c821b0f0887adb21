//! 3D bench cases for `wavrad bench`: refine plus solve, no I/O, as the
//! studies solve (the full matrix of a one-bounce scene streamed).
//!
//! * [`parallel_m2`]: `parallel` with M2, its error and floor (its target,
//!   in the benchmark table: at L = 5, relative L1 ≤ 1.5× the floor).
//! * [`cube_haar`]: `cube` with Haar (at L = 6, eps = 1e-5).

use std::time::Instant;

use super::convergence::{floor, solve};
use crate::basis::Basis;
use crate::quad::analytic::{exact_receiver, relative_l1_error};
use crate::quad::{QuadWorld, Scene};

/// The largest round eps at which `parallel` with M2 at L = 5 reaches
/// ≤ 1.5× its floor (3e-6 does not).
pub const PARALLEL_M2_EPS: f64 = 2e-6;

/// Seconds of refine plus solve of `parallel` with M2 at `level`, `eps`,
/// and the relative L1 error and floor it reached (measured after timing).
pub fn parallel_m2(level: u8, eps: f64) -> (f64, f64, f64) {
    let basis = Basis::from_name("m2").expect("m2");
    let scene = Scene::builtin("parallel").expect("built-in");
    let world = QuadWorld::new(scene.clone(), 0);
    let t0 = Instant::now();
    let hs = solve(&world, &basis, level, eps);
    let seconds = t0.elapsed().as_secs_f64();
    let exact = exact_receiver("parallel", &scene).expect("analytic");
    let err = relative_l1_error(|u| hs.solution.eval(0, u), exact, level);
    (seconds, err, floor("parallel", &scene, &basis, level))
}

/// Seconds of refine plus solve of `cube` with Haar at `level`, `eps`.
pub fn cube_haar(level: u8, eps: f64) -> f64 {
    let basis = Basis::from_name("haar").expect("haar");
    let world = QuadWorld::new(Scene::builtin("cube").expect("built-in"), 0);
    let t0 = Instant::now();
    let hs = solve(&world, &basis, level, eps);
    let seconds = t0.elapsed().as_secs_f64();
    std::hint::black_box(&hs);
    seconds
}
