//! Colour: links and kernel coefficients are shared by the channels; gather,
//! push and pull run per channel.
//!
//! * A grey scene written as `[ρ, ρ, ρ]` gives three identical channels,
//!   equal to the grey solution (flatland: all three projections; 3D).
//! * At eps = 0 (every pair linked at the finest level, so the links do not
//!   depend on colour) channel c equals the grey solve of the scene with
//!   channel c's reflectance and emission.
//! * The coloured furnace: B_c = E_c / (1 − ρ_c) in every channel.

use wavrad::basis::Basis;
use wavrad::colour::Colour;
use wavrad::flatland::{solve_scene, FlatlandSolve, Options, Projection, Scene};
use wavrad::hierarchy::{project_kernel, RefineParams, Solution, SolveParams};
use wavrad::quad::{QuadWorld, Scene as QuadScene};

fn room() -> Scene {
    Scene::load(std::path::Path::new("flatland_scenes/room.json")).unwrap()
}

fn run(scene: &Scene, basis: &str, projection: Projection, eps: f64, level: u8) -> FlatlandSolve {
    let mut c = Options::new(Basis::from_name(basis).unwrap());
    c.projection = projection;
    c.eps = eps;
    c.max_level = level;
    c.tol = 1e-13;
    solve_scene(scene, &c, u128::MAX).unwrap()
}

/// max |a − b| / max |b| at 200 points per segment.
fn max_rel_diff_1d(
    a: &Solution<wavrad::hierarchy::Interval>,
    b: &Solution<wavrad::hierarchy::Interval>,
    segments: usize,
) -> f64 {
    let (mut d, mut m) = (0.0f64, 0.0f64);
    for s in 0..segments {
        for i in 0..200 {
            let u = [(i as f64 + 0.5) / 200.0, 0.0];
            d = d.max((a.eval(s, u) - b.eval(s, u)).abs());
            m = m.max(b.eval(s, u).abs());
        }
    }
    d / m
}

fn as_triples(scene: &Scene) -> Scene {
    let mut c = scene.clone();
    for s in &mut c.segments {
        s.emission = Colour::Rgb(s.emission.rgb());
        s.reflectance = Colour::Rgb(s.reflectance.rgb());
    }
    c
}

#[test]
fn flatland_grey_as_triples_gives_three_grey_channels() {
    let grey = room();
    let rgb = as_triples(&grey);
    assert_eq!(grey.channels(), 1);
    assert_eq!(rgb.channels(), 3);
    for projection in [Projection::TopDown, Projection::Dense, Projection::BottomUp] {
        let eps = if projection == Projection::TopDown {
            1e-4
        } else {
            0.0
        };
        let g = run(&grey, "m2", projection, eps, 4);
        let c = run(&rgb, "m2", projection, eps, 4);
        assert_eq!(g.channels.len(), 1);
        assert_eq!(c.channels.len(), 3);
        assert_eq!(g.counters.links, c.counters.links, "{projection:?}");
        for ch in &c.channels {
            let d = max_rel_diff_1d(ch, &g.solution, grey.segments.len());
            assert!(
                d <= 1e-14,
                "{projection:?}: channel differs from grey by {d:e}"
            );
        }
    }
}

#[test]
fn flatland_channel_equals_grey_solve_of_that_channel_at_eps_zero() {
    let mut rgb = room();
    let rho = [[0.7, 0.2, 0.1], [0.2, 0.6, 0.3], [0.8, 0.8, 0.8]];
    for (i, s) in rgb.segments.iter_mut().enumerate() {
        s.reflectance = Colour::Rgb(rho[i % 3]);
        if s.emission.max() > 0.0 {
            s.emission = Colour::Rgb([1.0, 0.9, 0.5]);
        }
    }
    for projection in [Projection::TopDown, Projection::Dense] {
        let c = run(&rgb, "f2", projection, 0.0, 3);
        for ch in 0..3 {
            let mut grey = rgb.clone();
            for s in &mut grey.segments {
                s.reflectance = Colour::Grey(s.reflectance.channel(ch));
                s.emission = Colour::Grey(s.emission.channel(ch));
            }
            let g = run(&grey, "f2", projection, 0.0, 3);
            let d = max_rel_diff_1d(&c.channels[ch], &g.solution, rgb.segments.len());
            assert!(d < 1e-11, "{projection:?} channel {ch}: {d:e}");
        }
        // The channels really differ.
        let d = max_rel_diff_1d(&c.channels[0], &c.channels[2], rgb.segments.len());
        assert!(d > 0.1, "{projection:?}: red and blue agree to {d:e}");
    }
}

#[test]
fn coloured_furnace_in_the_cube() {
    let mut scene = QuadScene::builtin("cube").unwrap();
    let (e, rho) = ([1.0, 0.5, 0.25], [0.5, 0.25, 0.8]);
    for q in &mut scene.quads {
        q.emission = Colour::Rgb(e);
        q.reflectance = Colour::Rgb(rho);
    }
    let world = QuadWorld::new(scene, 1);
    let basis = Basis::from_name("m2").unwrap();
    let params = RefineParams {
        eps: 0.0,
        max_level: 2,
        ..RefineParams::default()
    };
    let sp = SolveParams {
        tol: 1e-10,
        ..SolveParams::default()
    };
    let r = project_kernel(&world, &basis, &params, &sp);
    assert_eq!(r.channels.len(), 3);
    for (c, sol) in r.channels.iter().enumerate() {
        let want = e[c] / (1.0 - rho[c]);
        for s in 0..6 {
            for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.93, 0.71)] {
                let b = sol.eval(s, [u, v]);
                assert!(
                    (b - want).abs() < 1e-4 * want,
                    "channel {c} surface {s}: {b} vs {want}"
                );
            }
        }
    }
}

#[test]
fn quad_grey_as_triples_gives_three_grey_channels() {
    let grey = QuadScene::builtin("cube").unwrap();
    let mut rgb = grey.clone();
    for q in &mut rgb.quads {
        q.emission = Colour::Rgb(q.emission.rgb());
        q.reflectance = Colour::Rgb(q.reflectance.rgb());
    }
    let basis = Basis::from_name("haar").unwrap();
    let params = RefineParams {
        eps: 1e-3,
        max_level: 3,
        ..RefineParams::default()
    };
    let sp = SolveParams::default();
    let g = project_kernel(&QuadWorld::new(grey, 3), &basis, &params, &sp);
    let c = project_kernel(&QuadWorld::new(rgb, 3), &basis, &params, &sp);
    assert_eq!(g.links.len(), c.links.len());
    for ch in &c.channels {
        for s in 0..6 {
            for i in 0..16 {
                let p = [(i as f64 + 0.5) / 16.0, (i as f64 * 0.37) % 1.0];
                assert_eq!(ch.eval(s, p), g.solution.eval(s, p), "surface {s} at {p:?}");
            }
        }
    }
}

#[test]
fn scene_files_accept_triples_and_reject_bad_ones() {
    let ok = r#"{"segments": [
        {"name": "a", "from": [0, 0], "to": [1, 0], "emission": [1, 0.5, 0], "reflectance": 0.5},
        {"name": "b", "from": [1, 1], "to": [0, 1], "emission": 0, "reflectance": [0.1, 0.2, 0.3]}
    ]}"#;
    let s = Scene::from_json_str(ok, "ok.json").unwrap();
    assert_eq!(s.channels(), 3);
    assert_eq!(s.segments[1].reflectance, Colour::Rgb([0.1, 0.2, 0.3]));
    let bad = ok.replace("[0.1, 0.2, 0.3]", "[0.1, 1.2, 0.3]");
    let msg = Scene::from_json_str(&bad, "bad.json")
        .unwrap_err()
        .to_string();
    assert!(msg.starts_with("bad.json:3:"), "{msg}");
    assert!(msg.contains("reflectance must lie in [0, 1]"), "{msg}");
    let short = ok.replace("[1, 0.5, 0]", "[1, 0.5]");
    let msg = Scene::from_json_str(&short, "short.json")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("[r, g, b]"), "{msg}");
}
