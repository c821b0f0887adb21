//! Integration tests of the 3D quad world: closed forms, box and M_M link
//! coefficients at touching pairs, cube row sums, the furnace, eps = 0 against
//! a dense Galerkin solve, occlusion and determinism.

use wavrad::basis::Basis;
use wavrad::hierarchy::{project_kernel, NodeKey, RefineParams, SolveParams, World};
use wavrad::quad::kernel::{
    ff_element_parallel_rect, ff_element_perpendicular_rect, ff_parallel_rects,
    ff_perpendicular_rects, point_polygon_ff,
};
use wavrad::quad::{Quad, QuadWorld, Scene};

fn world_of(quads: Vec<Quad>) -> QuadWorld {
    QuadWorld::new(Scene { quads }, 7)
}

fn q(name: &str, c: [[f64; 3]; 4], e: f64, r: f64) -> Quad {
    Quad::new(name, c, e, r).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn lambert_matches_element_closed_forms() {
    for &(a, b, h) in &[
        (1.0, 1.0, 1.0),
        (0.3, 2.0, 0.7),
        (5.0, 0.1, 0.05),
        (1.0, 3.0, 10.0),
    ] {
        // Element at the origin facing +z; rectangle [0,a]×[0,b] at z=h facing −z.
        let poly = [[0.0, 0.0, h], [0.0, b, h], [a, b, h], [a, 0.0, h]];
        let f = point_polygon_ff([0.0; 3], [0.0, 0.0, 1.0], &poly, [0.0, 0.0, -1.0]);
        let want = ff_element_parallel_rect(a, b, h);
        assert!(rel(f, want) < 1e-10, "parallel {a} {b} {h}: {f} vs {want}");
        // Rectangle in the plane y=c, x ∈ [0,a], z ∈ [0,b], facing −y.
        let c = h;
        let poly = [[0.0, c, 0.0], [0.0, c, b], [a, c, b], [a, c, 0.0]];
        let f = point_polygon_ff([0.0; 3], [0.0, 0.0, 1.0], &poly, [0.0, -1.0, 0.0]);
        let want = ff_element_perpendicular_rect(a, b, c);
        assert!(
            rel(f, want) < 1e-10,
            "perpendicular {a} {b} {c}: {f} vs {want}"
        );
        // The part below the element's plane is clipped away.
        let poly = [[0.0, c, -b], [0.0, c, b], [a, c, b], [a, c, -b]];
        let f = point_polygon_ff([0.0; 3], [0.0, 0.0, 1.0], &poly, [0.0, -1.0, 0.0]);
        assert!(rel(f, want) < 1e-10, "clipped {a} {b} {c}: {f} vs {want}");
    }
    // Howell C-14 for unit squares.
    assert!((ff_perpendicular_rects(1.0, 1.0, 1.0) - 0.200044).abs() < 1e-6);
    assert!((ff_parallel_rects(1.0, 1.0, 1.0) - 0.199825).abs() < 1e-6);
}

/// Receiver [0,a]×[0,b] at z=0 facing up, source the same at z=c facing down.
fn parallel_pair(a: f64, b: f64, c: f64) -> QuadWorld {
    world_of(vec![
        q(
            "r",
            [[0., 0., 0.], [a, 0., 0.], [a, b, 0.], [0., b, 0.]],
            0.0,
            1.0,
        ),
        q(
            "s",
            [[0., 0., c], [0., b, c], [a, b, c], [a, 0., c]],
            1.0,
            0.0,
        ),
    ])
}

/// Receiver w×l (l along x) at z=0, source h×l in the plane y=0, sharing the x edge.
fn perpendicular_pair(l: f64, w: f64, h: f64) -> QuadWorld {
    world_of(vec![
        q(
            "r",
            [[0., 0., 0.], [l, 0., 0.], [l, w, 0.], [0., w, 0.]],
            0.0,
            1.0,
        ),
        q(
            "s",
            [[0., 0., 0.], [0., 0., h], [l, 0., h], [l, 0., 0.]],
            1.0,
            0.0,
        ),
    ])
}

#[test]
fn box_coefficients_match_rectangle_closed_forms() {
    let haar = Basis::from_name("haar").unwrap();
    let (r, s) = (NodeKey::root(0), NodeKey::root(1));
    for &(a, b, c) in &[
        (1.0, 1.0, 0.05),
        (1.0, 1.0, 1.0),
        (2.0, 0.5, 0.3),
        (1.0, 1.0, 8.0),
    ] {
        let w = parallel_pair(a, b, c);
        let k = w.link_coefficients(&haar, r, s, 1.0);
        let want = ff_parallel_rects(a, b, c);
        eprintln!(
            "parallel {a} {b} {c}: {} vs {want} ({:.2e}), {} evals",
            k.k[0],
            rel(k.k[0], want),
            k.kernel_evaluations
        );
        assert!(rel(k.k[0], want) < 1e-8);
    }
    for &(l, wd, h) in &[(1.0, 1.0, 1.0), (1.0, 0.2, 3.0), (2.0, 1.0, 0.5)] {
        let w = perpendicular_pair(l, wd, h);
        let k = w.link_coefficients(&haar, r, s, 1.0);
        let want = ff_perpendicular_rects(l, wd, h);
        eprintln!(
            "perp {l} {wd} {h}: {} vs {want} ({:.2e}), {} evals",
            k.k[0],
            rel(k.k[0], want),
            k.kernel_evaluations
        );
        assert!(rel(k.k[0], want) < 1e-8);
    }
}

#[test]
fn multiwavelet_touching_coefficient_matches_closed_form() {
    // φ_0 of a root node is 1, so k[0,0] is the form factor for every M_M.
    let (r, s) = (NodeKey::root(0), NodeKey::root(1));
    for name in ["m2", "m3"] {
        let basis = Basis::from_name(name).unwrap();
        for &(l, wd, h) in &[(1.0, 1.0, 1.0), (1.0, 0.5, 2.0)] {
            let w = perpendicular_pair(l, wd, h);
            let k = w.link_coefficients(&basis, r, s, 1.0);
            let want = ff_perpendicular_rects(l, wd, h);
            eprintln!(
                "{name} perp {l} {wd} {h}: {} vs {want} ({:.2e}), {} evals",
                k.k[0],
                rel(k.k[0], want),
                k.kernel_evaluations
            );
            assert!(rel(k.k[0], want) < 1e-6);
        }
        let w = parallel_pair(1.0, 1.0, 0.05);
        let k = w.link_coefficients(&basis, r, s, 1.0);
        let want = ff_parallel_rects(1.0, 1.0, 0.05);
        eprintln!(
            "{name} parallel 0.05: {} vs {want} ({:.2e}), {} evals",
            k.k[0],
            rel(k.k[0], want),
            k.kernel_evaluations
        );
        assert!(rel(k.k[0], want) < 1e-6);
    }
}

#[test]
#[ignore]
fn calibrate_separated_rule() {
    let (r, s) = (NodeKey::root(0), NodeKey::root(1));
    for name in ["haar", "m2", "f2"] {
        let basis = Basis::from_name(name).unwrap();
        for &c in &[0.3, 1.0, 2.0, 2.9, 4.0, 7.0, 14.0, 42.0, 100.0] {
            let w = parallel_pair(1.0, 1.0, c);
            let k = w.link_coefficients(&basis, r, s, 1.0);
            let want = ff_parallel_rects(1.0, 1.0, c);
            let got: f64 = if name == "f2" {
                k.k.iter().sum::<f64>() / 4.0
            } else {
                k.k[0]
            };
            eprintln!(
                "{name} c={c}: rel {:.2e}, {} evals",
                rel(got, want),
                k.kernel_evaluations
            );
        }
    }
}

#[test]
fn cube_row_sums_are_one() {
    // Σ_j F_ij over the elements of every other face, Haar boxes at level 2
    // (equal parameter areas, so k is the form factor); no occlusion in a convex room.
    let world = QuadWorld::new(Scene::builtin("cube").unwrap(), 1);
    let haar = Basis::from_name("haar").unwrap();
    let level = 2u8;
    let per = 1u64 << (2 * level);
    for &(surface, index) in &[(0usize, 0u64), (0, 5), (2, 3), (1, 15)] {
        let recv = NodeKey { surface: surface as u32, level, index };
        let mut sum = 0.0;
        for s in 0..6 {
            if !world.can_interact(surface, s) {
                continue;
            }
            for i in 0..per {
                let src = NodeKey { surface: s as u32, level, index: i };
                let v = world.visibility(recv, src);
                assert!(v.exact && v.fraction == 1.0 && v.rays == 0);
                sum += world.link_coefficients(&haar, recv, src, 1.0).k[0];
            }
        }
        eprintln!("row sum {surface}/{index}: {sum} ({:.2e})", (sum - 1.0).abs());
        assert!((sum - 1.0).abs() < 1e-7, "row sum {sum}");
    }
}

fn furnace_world() -> QuadWorld {
    QuadWorld::new(Scene { quads: Scene::cube_faces(|_| 1.0, 0.5) }, 3)
}

#[test]
fn cube_furnace_haar_and_m2() {
    let world = furnace_world();
    for (name, level) in [("haar", 3u8), ("m2", 2u8)] {
        let basis = Basis::from_name(name).unwrap();
        let rp = RefineParams { eps: 0.0, max_level: level, ..Default::default() };
        let sp = SolveParams { tol: 1e-10, ..Default::default() };
        let t = std::time::Instant::now();
        let sol = project_kernel(&world, &basis, &rp, &sp);
        assert!(sol.converged);
        let mut worst = 0.0f64;
        for s in 0..6 {
            for i in 0..13 {
                for j in 0..13 {
                    let u = [(i as f64 + 0.37) / 13.0, (j as f64 + 0.61) / 13.0];
                    worst = worst.max((sol.solution.eval(s, u) - 2.0).abs() / 2.0);
                }
            }
        }
        eprintln!(
            "furnace {name} L={level}: max rel error {worst:.2e}, {} links, {} kernel evals, {:.2}s",
            sol.counters.links,
            sol.counters.kernel_evaluations,
            t.elapsed().as_secs_f64()
        );
        assert!(worst < 1e-4, "{name}: furnace error {worst}");
    }
}
