//! 3D bench cases for `wavrad bench`: refine plus solve, no I/O.
//!
//! * [`parallel_m2`]: `parallel` with M2 (issue target: at L = 5, relative
//!   L1 ≤ 1.5× the floor in under 0.3 s on 2 cores).
//! * [`cube_haar`]: `cube` with Haar (target: L = 6, eps = 1e-5, under 2 s).

use std::time::Instant;

use super::convergence::{floor, solve};
use crate::basis::Basis;
use crate::quad::analytic::{exact_receiver, relative_l1_error};
use crate::quad::{QuadWorld, Scene};

/// The largest round eps at which `parallel` with M2 at L = 5 reaches
/// ≤ 1.5× its floor (measured: 1.18× the floor at 1e-6, 1.27× at 2e-6,
/// 1.61× at 3e-6, 2.6× at 1e-5).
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
