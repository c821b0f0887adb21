//! M5 end to end, as the other bases are tested: a 3D parallel solve and a
//! flatland parallel solve against their exact one-bounce radiosity (more
//! accurate than M4 at the same level, and equal to the best approximation
//! at eps = 0), and a touching pair against M4. The flatland furnace of M5
//! is in tests/flatland_solve.rs with the other bases'.

use wavrad::basis::Basis;
use wavrad::flatland::{point_to_segment, solve_scene, FlatlandSolve, Options, Projection};
use wavrad::hierarchy::{project_kernel, NodeKey, RefineParams, SolveParams, World};
use wavrad::quad::analytic::{exact_receiver, floor_l1_error, relative_l1_error};
use wavrad::quad::{QuadWorld, Scene};
use wavrad::quadrature::GaussLegendre;

fn basis(name: &str) -> Basis {
    Basis::from_name(name).unwrap()
}

/// The 3D `parallel` scene at `eps` and level `level`: (relative L1 error
/// against the exact radiosity, the basis's floor at that level).
fn parallel_3d(name: &str, eps: f64, level: u8) -> (f64, f64) {
    let scene = Scene::builtin("parallel").unwrap();
    let exact = exact_receiver("parallel", &scene).unwrap();
    let world = QuadWorld::new(scene.clone(), 1);
    let b = basis(name);
    let rp = RefineParams {
        eps,
        max_level: level,
        ..Default::default()
    };
    let sol = project_kernel(&world, &b, &rp, &SolveParams::default());
    assert!(sol.converged, "{name}: not converged");
    let err = relative_l1_error(|u| sol.solution.eval(0, u), &exact, level);
    let floor = floor_l1_error(&b, &exact, level);
    eprintln!("3D parallel {name} eps {eps} L={level}: error {err:.4e}, floor {floor:.4e}");
    (err, floor)
}

#[test]
fn m5_3d_parallel_is_more_accurate_than_m4() {
    // At eps = 0 the receiver's one bounce is the L2 projection of the
    // exact radiosity: the error is the floor.
    let (e4, f4) = parallel_3d("m4", 0.0, 2);
    let (e5, f5) = parallel_3d("m5", 0.0, 2);
    assert!((e4 - f4).abs() < 1e-3 * f4, "m4: {e4} vs floor {f4}");
    assert!((e5 - f5).abs() < 1e-3 * f5, "m5: {e5} vs floor {f5}");
    assert!(e5 < 0.5 * e4, "eps 0: m5 {e5} against m4 {e4}");
    // Refined by the oracle at eps = 1e-4, both stay near their floors.
    let (e4, f4) = parallel_3d("m4", 1e-4, 3);
    let (e5, f5) = parallel_3d("m5", 1e-4, 3);
    assert!(e4 < 1.2 * f4 && e5 < 1.2 * f5, "m4 {e4}/{f4}, m5 {e5}/{f5}");
    assert!(e5 < e4, "eps 1e-4: m5 {e5} against m4 {e4}");
}

/// The touching root pair of `perpendicular` (the emitter stands on the
/// receiver's edge): M5's coefficients between the Legendre functions of
/// degree < 4, which M4 shares, equal M4's. k[0,0] (φ_0 is constant, so the
/// singular rule has no remainder) agrees to rounding; the others carry the
/// remainder rule's error (M + 1 Gauss points per cell axis), which is
/// M4's here (about 1e-4 of k[0,0]; M5's own is smaller).
#[test]
fn m5_touching_coefficients_agree_with_m4() {
    let world = QuadWorld::new(Scene::builtin("perpendicular").unwrap(), 1);
    let (r, s) = (NodeKey::root(0), NodeKey::root(1));
    let k4 = world.link_coefficients(&basis("m4"), r, s).k;
    let c5 = world.link_coefficients(&basis("m5"), r, s);
    let k5 = c5.k;
    assert_eq!(k5.len(), 25 * 25);
    assert!(k5.iter().all(|x| x.is_finite()));
    let scale = k4[0].abs();
    assert!(scale > 0.0 && (k4[0] - k5[0]).abs() < 1e-9 * scale);
    let mut worst = 0.0f64;
    for a in 0..16 {
        for b in 0..16 {
            let (au, av, bu, bv) = (a / 4, a % 4, b / 4, b % 4);
            let x4 = k4[a * 16 + b];
            let x5 = k5[(au * 5 + av) * 25 + bu * 5 + bv];
            worst = worst.max((x4 - x5).abs() / scale);
        }
    }
    eprintln!(
        "perpendicular root pair: max |k5 − k4| = {worst:.2e} of k[0,0], {} kernel evaluations",
        c5.kernel_evaluations
    );
    assert!(worst < 5e-4, "{worst}");
}

fn flatland_scene(name: &str) -> wavrad::flatland::Scene {
    wavrad::flatland::Scene::load(std::path::Path::new(&format!(
        "flatland_scenes/{name}.json"
    )))
    .unwrap()
}

fn flatland_run(
    scene: &wavrad::flatland::Scene,
    name: &str,
    projection: Projection,
    eps: f64,
    level: u8,
) -> FlatlandSolve {
    let mut c = Options::new(basis(name));
    c.projection = projection;
    c.eps = eps;
    c.max_level = level;
    c.tol = 1e-14;
    let r = solve_scene(scene, &c, u128::MAX).unwrap();
    assert!(r.converged, "{name} {projection:?}: not converged");
    r
}

/// `∫|B̂ − B| / ∫|B|` on the receiver (segment 0) of the flatland parallel
/// scene, B its exact one bounce `ρ E F(x → emitter)`; 4 sub-cells with a
/// 6-point Gauss rule per finest element.
fn flatland_parallel_error(name: &str, eps: f64, level: u8) -> f64 {
    let scene = flatland_scene("parallel");
    let r = flatland_run(&scene, name, Projection::TopDown, eps, level);
    let (recv, emit) = (&scene.segments[0], &scene.segments[1]);
    let c = recv.reflectance.max() * emit.emission.max();
    let g = GaussLegendre::new(6);
    let cells = 4usize << level;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..cells {
        for (s, w) in g.mapped(k as f64 / cells as f64, (k + 1) as f64 / cells as f64) {
            let exact = c * point_to_segment(recv.point(s), recv.normal(), emit.from, emit.to);
            num += w * (r.solution.eval(0, [s, 0.0]) - exact).abs();
            den += w * exact.abs();
        }
    }
    let err = num / den;
    eprintln!("flatland parallel {name} eps {eps} L={level}: error {err:.4e}");
    err
}

#[test]
fn m5_flatland_parallel_is_more_accurate_than_m4() {
    for level in [1u8, 2] {
        let e4 = flatland_parallel_error("m4", 0.0, level);
        let e5 = flatland_parallel_error("m5", 0.0, level);
        assert!(e5 < 0.5 * e4, "L={level}: m5 {e5} against m4 {e4}");
    }
    // So does the default top-down refinement (eps = 1e-4, L = 8).
    let e4 = flatland_parallel_error("m4", 1e-4, 8);
    let e5 = flatland_parallel_error("m5", 1e-4, 8);
    assert!(e5 < 0.5 * e4, "eps 1e-4: m5 {e5} against m4 {e4}");
}
