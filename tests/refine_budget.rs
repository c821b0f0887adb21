//! `--max-links`: refinement under a link budget runs from one queue
//! ordered by δ. A budget that does not bind gives exactly the unbudgeted
//! links; one that binds stops within it, cleanly, and deterministically.

use wavrad::basis::Basis;
use wavrad::flatland::{solve_scene, Options, Projection, Scene};
use wavrad::hierarchy::{project_kernel, HierarchicalSolve, RefineParams, SolveParams};
use wavrad::quad::{QuadWorld, Scene as QuadScene};

fn cube(max_links: Option<usize>) -> HierarchicalSolve<wavrad::hierarchy::Square> {
    let world = QuadWorld::new(QuadScene::builtin("cube").unwrap(), 2);
    let params = RefineParams {
        eps: 1e-4,
        max_level: 3,
        max_links,
        ..RefineParams::default()
    };
    project_kernel(
        &world,
        &Basis::from_name("haar").unwrap(),
        &params,
        &SolveParams::default(),
    )
}

fn keys(r: &HierarchicalSolve<wavrad::hierarchy::Square>) -> Vec<String> {
    r.links
        .iter()
        .map(|l| format!("{:?}{:?}", l.recv, l.src))
        .collect()
}

#[test]
fn a_budget_that_does_not_bind_changes_nothing() {
    let free = cube(None);
    let n = free.links.len();
    assert!(n > 300, "{n} links");
    // The cube is unoccluded, so every linked pair is a link: a budget of
    // exactly the unbudgeted links does not bind either, and one less does.
    for cap in [usize::MAX, n] {
        let roomy = cube(Some(cap));
        assert!(!free.budget_cut && !roomy.budget_cut, "cap {cap}");
        assert_eq!(keys(&free), keys(&roomy), "cap {cap}");
        for s in 0..6 {
            let p = [0.3, 0.6];
            assert_eq!(free.solution.eval(s, p), roomy.solution.eval(s, p));
        }
    }
    let tight = cube(Some(n - 1));
    assert!(tight.budget_cut);
    assert!(tight.links.len() < n);
}

#[test]
fn a_binding_budget_stops_within_it_deterministically() {
    let n = cube(None).links.len();
    let cap = n / 4;
    let a = cube(Some(cap));
    assert!(a.budget_cut);
    assert!(a.links.len() <= cap, "{} links > {cap}", a.links.len());
    assert!(
        a.links.len() > cap / 2,
        "{} links, far below {cap}",
        a.links.len()
    );
    // Same links and bytes with one thread.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| cube(Some(cap)));
    assert_eq!(keys(&a), keys(&b));
    // The coarser operator still solves: radiosity stays positive.
    for s in 0..6 {
        assert!(a.solution.eval(s, [0.5, 0.5]) > 0.0);
    }
}

#[test]
fn flatland_budget_caps_links() {
    let scene = Scene::load(std::path::Path::new("flatland_scenes/room.json")).unwrap();
    let mut c = Options::new(Basis::from_name("m2").unwrap());
    c.projection = Projection::TopDown;
    c.eps = 1e-6;
    c.max_level = 8;
    let free = solve_scene(&scene, &c, u128::MAX).unwrap();
    c.max_links = Some(free.links.len() / 3);
    let capped = solve_scene(&scene, &c, u128::MAX).unwrap();
    assert!(capped.links.len() <= free.links.len() / 3);
    assert!(capped.budget_cut);
}
