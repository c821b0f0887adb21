//! The flatland solvers against exact mathematics and each other: top-down
//! with eps = 0 and bottom-up with nothing thresholded equal the dense
//! finest-level Galerkin solution; the furnace; energy balance.

use wavrad::basis::Basis;
use wavrad::flatland::{solve_scene, FlatlandSolve, Options, Projection, Scene};
use wavrad::hierarchy::Solution;

fn scene(name: &str) -> Scene {
    Scene::load(std::path::Path::new(&format!(
        "flatland_scenes/{name}.json"
    )))
    .unwrap()
}

fn run(scene: &Scene, basis: &str, projection: Projection, eps: f64, level: u8) -> FlatlandSolve {
    let mut c = Options::new(Basis::from_name(basis).unwrap());
    c.projection = projection;
    c.eps = eps;
    c.max_level = level;
    c.tol = 1e-14;
    solve_scene(scene, &c, u128::MAX).unwrap()
}

/// max |a − b| / max |b| over 64 points per finest element of every segment.
fn max_rel_diff(
    a: &Solution<wavrad::hierarchy::Interval>,
    b: &Solution<wavrad::hierarchy::Interval>,
    segments: usize,
    level: u8,
) -> f64 {
    let pts = 64usize << level;
    let (mut d, mut m) = (0.0f64, 0.0f64);
    for s in 0..segments {
        for i in 0..pts {
            let u = [(i as f64 + 0.5) / pts as f64, 0.0];
            let (x, y) = (a.eval(s, u), b.eval(s, u));
            d = d.max((x - y).abs());
            m = m.max(y.abs());
        }
    }
    d / m
}

macro_rules! equal_to_dense {
    ($($name:ident: $scene:literal, $basis:literal;)*) => {$(
        #[test]
        fn $name() {
            let sc = scene($scene);
            let level = 4;
            let dense = run(&sc, $basis, Projection::Dense, 0.0, level);
            let top = run(&sc, $basis, Projection::TopDown, 0.0, level);
            let bottom = run(&sc, $basis, Projection::BottomUp, 0.0, level);
            let n = sc.segments.len();
            let dt = max_rel_diff(&top.solution, &dense.solution, n, level);
            let db = max_rel_diff(&bottom.solution, &dense.solution, n, level);
            assert!(dt < 1e-10, "top-down vs dense: {dt}");
            assert!(db < 1e-10, "bottom-up vs dense: {db}");
            // eps = 0 links every interacting pair at the finest level.
            let interacting: u64 = (0..n)
                .flat_map(|p| (0..n).map(move |q| (p, q)))
                .filter(|&(p, q)| p != q && sc.segments[p].reflectance.max() > 0.0)
                .count() as u64;
            assert!(top.counters.links <= interacting << (2 * level));
        }
    )*};
}

equal_to_dense! {
    room_haar_top_down_equals_dense: "room", "haar";
    room_m2_top_down_equals_dense: "room", "m2";
    room_f2_top_down_equals_dense: "room", "f2";
    occluded_haar_top_down_equals_dense: "occluded", "haar";
    occluded_m2_top_down_equals_dense: "occluded", "m2";
    occluded_f2_top_down_equals_dense: "occluded", "f2";
    corners_m2_top_down_equals_dense: "corners", "m2";
}

/// A closed convex room with uniform E and ρ: B = E/(1−ρ) everywhere, to
/// `tol` relative.
fn furnace(basis: &str, projection: Projection, eps: f64, tol: f64) {
    let mut sc = scene("room");
    for s in &mut sc.segments {
        s.emission = 1.0.into();
        s.reflectance = 0.5.into();
    }
    let r = run(&sc, basis, projection, eps, 4);
    for s in 0..sc.segments.len() {
        for i in 0..200 {
            let u = [(i as f64 + 0.5) / 200.0, 0.0];
            let b = r.solution.eval(s, u);
            assert!(
                (b - 2.0).abs() < tol * 2.0,
                "{basis} {projection:?} eps {eps}: B({s}, {u:?}) = {b}"
            );
        }
    }
}

macro_rules! furnace_tests {
    ($($name:ident: $basis:literal;)*) => {$(
        #[test]
        fn $name() {
            // Exact (to 1e-6) at the finest level, through either code path.
            furnace($basis, Projection::Dense, 0.0, 1e-6);
            furnace($basis, Projection::TopDown, 0.0, 1e-6);
            furnace($basis, Projection::BottomUp, 0.0, 1e-6);
            // Coarser links project the kernel, so the furnace holds only to
            // the oracle's tolerance there.
            furnace($basis, Projection::TopDown, 1e-6, 1e-3);
        }
    )*};
}

furnace_tests! {
    furnace_haar: "haar"; furnace_m2: "m2"; furnace_m3: "m3"; furnace_m4: "m4"; furnace_m5: "m5"; furnace_f2: "f2"; furnace_f3: "f3";
}

/// Power balance of a closed room: emitted = absorbed,
/// `Σ ∫ E dA = Σ (1−ρ_i)/ρ_i ∫ (B − E) dA` (every ρ_i > 0).
#[test]
fn energy_balance_in_a_closed_room() {
    let sc = scene("room");
    for basis in ["haar", "m2", "f2"] {
        let r = run(&sc, basis, Projection::TopDown, 1e-5, 6);
        let g = wavrad::quadrature::GaussLegendre::new(4);
        let (mut emitted, mut absorbed) = (0.0, 0.0);
        for (s, seg) in sc.segments.iter().enumerate() {
            let cells = 1024;
            let mut integral = 0.0;
            for c in 0..cells {
                for (u, w) in g.mapped(c as f64 / cells as f64, (c + 1) as f64 / cells as f64) {
                    integral += w * (r.solution.eval(s, [u, 0.0]) - seg.emission.max());
                }
            }
            emitted += seg.emission.max() * seg.length();
            absorbed +=
                (1.0 - seg.reflectance.max()) / seg.reflectance.max() * integral * seg.length();
        }
        assert!(
            (emitted - absorbed).abs() < 1e-3 * emitted,
            "{basis}: emitted {emitted}, absorbed {absorbed}"
        );
    }
}

/// Errors fall as eps falls, against a finer dense reference.
#[test]
fn top_down_error_falls_with_eps() {
    let sc = scene("room");
    let reference = run(&sc, "m2", Projection::Dense, 0.0, 7);
    let areas: Vec<f64> = sc.segments.iter().map(|s| s.length()).collect();
    let all: Vec<usize> = (0..sc.segments.len()).collect();
    let mut last = f64::INFINITY;
    for eps in [1e-2, 1e-4, 1e-6] {
        let r = run(&sc, "m2", Projection::TopDown, eps, 7);
        let e = r.solution.relative_l1(&reference.solution, &all, &areas, 7);
        assert!(e < last, "eps {eps}: error {e} not below {last}");
        last = e;
    }
    assert!(last < 3e-4, "{last}");
}
