//! The streamed full matrix (hierarchy::stream) against the stored solve:
//! at eps = 0 on one-bounce scenes the two give the same tree, the same
//! node coefficients B and G to 1e-12 relative, and the same counters
//! (links, kernel evaluations, rays, leaves), while the streamed one keeps
//! no links. Scenes that bounce more than once, eps > 0 and a
//! link cap are refused.

use wavrad::basis::Basis;
use wavrad::colour::Colour;
use wavrad::hierarchy::{
    can_stream, project_full_matrix_streamed, project_kernel, project_kernel_streaming,
    HierarchicalSolve, RefineParams, Silent, SolveParams, Square, StreamError,
};
use wavrad::quad::analytic::{exact_receiver, relative_l1_error};
use wavrad::quad::{Quad, QuadWorld, Scene};

fn params(level: u8) -> RefineParams {
    RefineParams {
        eps: 0.0,
        max_level: level,
        ..RefineParams::default()
    }
}

/// max |a − b| over max |b|.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let m = b.iter().map(|y| y.abs()).fold(0.0, f64::max);
    assert!(m > 0.0);
    d / m
}

/// Streamed and stored solves of `world` agree; returns both.
fn compare(
    world: &QuadWorld,
    basis: &str,
    level: u8,
) -> (HierarchicalSolve<Square>, HierarchicalSolve<Square>) {
    let basis = Basis::from_name(basis).unwrap();
    let p = params(level);
    let stored = project_kernel(world, &basis, &p, &SolveParams::default());
    let streamed = project_full_matrix_streamed(world, &basis, &p, &Silent).unwrap();
    let what = format!("{} L{level}", basis.name());
    let (a, b) = (&streamed.counters, &stored.counters);
    assert_eq!(a.links, b.links, "{what}: links");
    assert_eq!(a.kernel_evaluations, b.kernel_evaluations, "{what}");
    assert_eq!(a.visibility_rays, b.visibility_rays, "{what}");
    assert_eq!(a.leaves, b.leaves, "{what}");
    assert_eq!(b.links as usize, stored.links.len());
    assert!(streamed.links.is_empty(), "{what}: no link is kept");
    // One pass and one sweep per channel are the solution. The stored
    // solve's second sweep confirms it, and so does its second pass where
    // the solved brightness of a source differs from its emission in the
    // last bit (flatlets).
    assert_eq!(a.refine_passes, 1, "{what}");
    assert_eq!(a.iterations, streamed.channels.len() as u64);
    assert!(b.iterations >= 2 * stored.channels.len() as u64, "{what}");
    assert!(streamed.converged && !streamed.budget_cut);
    assert_eq!(streamed.channels.len(), stored.channels.len());
    for (s, t) in streamed.channels.iter().zip(&stored.channels) {
        let ka: Vec<_> = s.tree.nodes.iter().map(|n| n.key).collect();
        let kb: Vec<_> = t.tree.nodes.iter().map(|n| n.key).collect();
        assert_eq!(ka, kb, "{what}: trees");
        let db = rel_diff(&s.b, &t.b);
        let dg = rel_diff(&s.g, &t.g);
        assert!(
            db <= 1e-12 && dg <= 1e-12,
            "{what}: B differs by {db:e}, G by {dg:e}"
        );
    }
    (streamed, stored)
}

#[test]
fn parallel_streamed_equals_stored() {
    let scene = Scene::builtin("parallel").unwrap();
    let world = QuadWorld::new(scene.clone(), 0);
    let exact = exact_receiver("parallel", &scene).unwrap();
    for (basis, level) in [
        ("haar", 2),
        ("haar", 3),
        ("m2", 2),
        ("m2", 3),
        ("m3", 2),
        ("f2", 2),
    ] {
        let (a, b) = compare(&world, basis, level);
        let ea = relative_l1_error(|u| a.solution.eval(0, u), &exact, level);
        let eb = relative_l1_error(|u| b.solution.eval(0, u), &exact, level);
        assert!(
            (ea - eb).abs() <= 1e-12 * eb,
            "{basis} L{level}: error {ea} vs {eb}"
        );
        // The full matrix: every finest pair linked.
        assert_eq!(a.counters.links, 1u64 << (4 * level as u32));
    }
}

#[test]
fn perpendicular_streamed_equals_stored() {
    let world = QuadWorld::new(Scene::builtin("perpendicular").unwrap(), 0);
    for (basis, level) in [("haar", 3), ("m2", 2), ("f3", 2)] {
        compare(&world, basis, level);
    }
}

/// `parallel` with a dark, black occluder between the quads: partial
/// visibility (rays), and links from a source whose radiosity is zero
/// (linked at the root at eps = 0).
#[test]
fn occluded_streamed_equals_stored() {
    let mut scene = Scene::builtin("parallel").unwrap();
    let occluder = [
        [-0.2, -0.1, 0.05],
        [-0.2, 0.3, 0.05],
        [0.2, 0.3, 0.05],
        [0.2, -0.1, 0.05],
    ];
    scene
        .quads
        .push(Quad::new("occluder", occluder, 0.0, 0.0).unwrap());
    let world = QuadWorld::new(scene, 7);
    for (basis, level) in [("haar", 3), ("m2", 2)] {
        let (a, _) = compare(&world, basis, level);
        assert!(
            a.counters.visibility_rays > 0,
            "{basis}: the occluder casts rays"
        );
    }
}

/// Colour: per-channel emission and reflectance ratios.
#[test]
fn coloured_streamed_equals_stored() {
    let mut scene = Scene::builtin("parallel").unwrap();
    scene.quads[0].reflectance = Colour::Rgb([0.3, 0.8, 0.5]);
    scene.quads[1].emission = Colour::Rgb([1.0, 0.5, 0.25]);
    let world = QuadWorld::new(scene, 0);
    let (a, _) = compare(&world, "m2", 2);
    assert_eq!(a.channels.len(), 3);
}

#[test]
fn only_one_bounce_full_matrices_stream() {
    let basis = Basis::from_name("haar").unwrap();
    let parallel = QuadWorld::new(Scene::builtin("parallel").unwrap(), 0);
    assert_eq!(can_stream(&parallel, &params(3)), Ok(()));
    let eps = RefineParams {
        eps: 1e-4,
        ..params(3)
    };
    assert_eq!(
        can_stream(&parallel, &eps),
        Err(StreamError::NotFullMatrix { eps: 1e-4 })
    );
    let capped = RefineParams {
        max_links: Some(100),
        ..params(3)
    };
    assert_eq!(can_stream(&parallel, &capped), Err(StreamError::Capped));
    let cube = QuadWorld::new(Scene::builtin("cube").unwrap(), 0);
    assert!(matches!(
        can_stream(&cube, &params(1)),
        Err(StreamError::SourceReflects { .. })
    ));
    assert!(project_full_matrix_streamed(&cube, &basis, &params(1), &Silent).is_err());
    // project_kernel_streaming falls back to the stored solve, links kept.
    let p = params(1);
    let fallback = project_kernel_streaming(&cube, &basis, &p, &SolveParams::default(), &Silent);
    let stored = project_kernel(&cube, &basis, &p, &SolveParams::default());
    assert_eq!(fallback.links, stored.links);
    assert_eq!(fallback.solution.b, stored.solution.b);
}
