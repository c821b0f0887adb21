//! Clustering (`src/hierarchy/cluster.rs`, `src/quad/cluster.rs`): the
//! hierarchy covers every surface once; `auto` leaves small scenes alone;
//! at eps = 0 the clustered solve is the unclustered one bit for bit; the
//! isotropic coefficients are the closed forms of a distant pair; the
//! furnace keeps its energy; and on generated floors clustering agrees with
//! `--clusters off` while no surface pair crosses between rooms.

use wavrad::basis::Basis;
use wavrad::hierarchy::cluster::{diagonal, Bounds, Child, ClusterView};
use wavrad::hierarchy::{ClusterMode, Clusters, End, NodeKey, World};
use wavrad::quad::generate::{floor, furnace};
use wavrad::quad::{self, Options, Quad, QuadWorld, Scene};

fn options(scene: &str, basis: &str, eps: f64, level: u8, clusters: ClusterMode) -> Options {
    Options {
        eps,
        max_level: level,
        clusters,
        ..Options::new(scene, Basis::from_name(basis).expect("a basis"))
    }
}

/// The radiosity (channel 0) at every sample point.
fn values(solved: &quad::Solved) -> Vec<f64> {
    solved.samples().rows.iter().map(|r| r.values[0]).collect()
}

/// Per-surface mean radiosity (channel 0) at the sample points.
fn means(solved: &quad::Solved) -> Vec<f64> {
    let k = solved.world.scene.quads.len();
    let (mut sum, mut count) = (vec![0.0; k], vec![0usize; k]);
    for r in &solved.samples().rows {
        sum[r.surface] += r.values[0];
        count[r.surface] += 1;
    }
    sum.iter().zip(&count).map(|(s, &c)| s / c as f64).collect()
}

fn area_mean(scene: &Scene, m: &[f64]) -> f64 {
    let a: Vec<f64> = scene.quads.iter().map(|q| q.geom.area()).collect();
    a.iter().zip(m).map(|(a, b)| a * b).sum::<f64>() / a.iter().sum::<f64>()
}

#[test]
fn the_hierarchy_covers_every_surface_once() {
    let scene = floor(300, 1).scene;
    let world = QuadWorld::new(scene.clone(), 0);
    let cl = Clusters::of_world(&world).expect("a clustering world");
    let k = scene.quads.len();
    let mut seen = vec![false; k];
    for &s in &cl.order {
        assert!(!seen[s as usize], "surface {s} twice");
        seen[s as usize] = true;
    }
    assert!(seen.iter().all(|&x| x));
    let root = &cl.nodes[cl.root()];
    assert_eq!((root.start, root.end), (0, k as u32));
    let total: f64 = scene.quads.iter().map(|q| q.geom.area()).sum();
    assert!((root.area - total).abs() <= 1e-9 * total);
    let inside = |outer: &Bounds, inner: &Bounds| {
        (0..3).all(|i| outer.0[i] <= inner.0[i] + 1e-12 && inner.1[i] <= outer.1[i] + 1e-12)
    };
    for (c, node) in cl.nodes.iter().enumerate() {
        // Its children's surfaces are its range, in order.
        let mut covered = Vec::new();
        for &child in &node.children {
            match child {
                Child::Surface(s) => {
                    assert_eq!(cl.surface_parent[s as usize] as usize, c);
                    assert!(inside(
                        &node.bounds,
                        &world.node_bounds(NodeKey::root(s as usize)).unwrap()
                    ));
                    covered.push(s);
                }
                Child::Cluster(d) => {
                    let child = &cl.nodes[d as usize];
                    assert_eq!(child.parent, Some(c as u32));
                    assert!((d as usize) < c, "children come first");
                    assert!(inside(&node.bounds, &child.bounds));
                    assert!(diagonal(&child.bounds) <= diagonal(&node.bounds));
                    covered.extend_from_slice(cl.surfaces(d as usize));
                }
            }
        }
        assert_eq!(covered, cl.surfaces(c));
        assert!(node.children.len() >= 2);
    }
}

#[test]
fn auto_leaves_small_scenes_alone_and_off_is_the_old_path() {
    let scene = Scene::builtin("cube").unwrap();
    assert!(scene.quads.len() <= ClusterMode::AUTO_SURFACES);
    let run = |mode| {
        let s = quad::solve(&scene, &options("cube", "m2", 1e-4, 3, mode)).unwrap();
        assert!(!s.stats.clusters);
        (values(&s), s.stats.work.links)
    };
    assert_eq!(run(ClusterMode::Auto), run(ClusterMode::Off));
    assert!(ClusterMode::Auto.clusters(ClusterMode::AUTO_SURFACES + 1));
}

#[test]
fn at_eps_zero_clustering_changes_nothing() {
    let scene = floor(120, 2).scene;
    let run = |mode| quad::solve(&scene, &options("floor", "haar", 0.0, 0, mode)).unwrap();
    let (on, off) = (run(ClusterMode::On), run(ClusterMode::Off));
    assert!(on.stats.clusters && !off.stats.clusters);
    let keys = |s: &quad::Solved| {
        s.result
            .links
            .iter()
            .map(|l| (l.recv, l.src, l.k.to_vec()))
            .collect::<Vec<_>>()
    };
    assert_eq!(keys(&on), keys(&off));
    assert_eq!(on.stats.links_by_kind.surface_surface, off.stats.work.links);
    assert_eq!(values(&on), values(&off));
}

/// A unit square at the origin facing +z, and two tiny squares far above
/// it facing down (one cluster).
fn distant_pair(r: f64) -> Scene {
    let square = |name: &str, z: f64, x: f64, size: f64, up: bool| {
        let (a, b) = (x - size / 2.0, x + size / 2.0);
        let (lo, hi) = (-size / 2.0, size / 2.0);
        let c = if up {
            [[a, lo, z], [b, lo, z], [b, hi, z], [a, hi, z]]
        } else {
            [[a, lo, z], [a, hi, z], [b, hi, z], [b, lo, z]]
        };
        Quad::new(name, c, 0.0, 0.5).unwrap()
    };
    Scene {
        quads: vec![
            square("receiver", 0.0, 0.0, 1.0, true),
            square("a", r, -0.005, 0.01, false),
            square("b", r, 0.005, 0.01, false),
        ],
    }
}

#[test]
fn isotropic_coefficients_are_the_closed_forms_of_a_distant_pair() {
    let r = 100.0;
    let world = QuadWorld::new(distant_pair(r), 0);
    let basis = Basis::from_name("haar").unwrap();
    // Surfaces 1 and 2 make one cluster.
    let (b1, b2) = (
        world.node_bounds(NodeKey::root(1)).unwrap(),
        world.node_bounds(NodeKey::root(2)).unwrap(),
    );
    let prefix = [0.0, world.area(1), world.area(1) + world.area(2)];
    let view = ClusterView {
        key: NodeKey::cluster(0),
        surfaces: &[1, 2],
        area_prefix: &prefix,
        bounds: (
            std::array::from_fn(|k| b1.0[k].min(b2.0[k])),
            std::array::from_fn(|k| b1.1[k].max(b2.1[k])),
        ),
    };
    let receiver = End::Node(NodeKey::root(0));
    // Surface ← isotropic source: ∫ cosθ / (4π r²) du over the unit square.
    let k = world
        .cluster_coefficients(&basis, &receiver, &End::Cluster(view), 1.0)
        .k;
    let expect = 1.0 / (4.0 * std::f64::consts::PI * r * r);
    assert!(
        (k[0] - expect).abs() <= 1e-4 * expect,
        "{} vs {expect}",
        k[0]
    );
    // Isotropic receiver ← surface: (1/4π) ∫ cosθ J / r² dv.
    let k = world
        .cluster_coefficients(&basis, &End::Cluster(view), &receiver, 1.0)
        .k;
    assert!(
        (k[0] - expect).abs() <= 1e-4 * expect,
        "{} vs {expect}",
        k[0]
    );
    // Two clusters: 1 / (16 π r²), times the visible fraction.
    let below = ClusterView {
        key: NodeKey::cluster(7),
        surfaces: &[0],
        area_prefix: &[0.0, 1.0],
        bounds: world.node_bounds(NodeKey::root(0)).unwrap(),
    };
    let k = world
        .cluster_coefficients(&basis, &End::Cluster(below), &End::Cluster(view), 0.5)
        .k;
    let expect = 0.5 / (16.0 * std::f64::consts::PI * r * r);
    assert!(
        (k[0] - expect).abs() <= 1e-12 * expect,
        "{} vs {expect}",
        k[0]
    );
    let vis = world.cluster_visibility(&receiver, &End::Cluster(view), 0);
    assert_eq!(vis.fraction, 1.0, "nothing blocks and both face each other");
}

#[test]
fn the_furnace_keeps_its_energy_with_clusters() {
    // 4 × 4 × 4 tiles: B = E / (1 − ρ) = 2 everywhere.
    let scene = furnace(96, 1.0, 0.5);
    assert_eq!(scene.quads.len(), 96);
    let run = |mode| quad::solve(&scene, &options("furnace", "m3", 1e-4, 2, mode)).unwrap();
    let (on, off) = (run(ClusterMode::On), run(ClusterMode::Off));
    let worst = |s: &quad::Solved| {
        values(s)
            .iter()
            .map(|b| (b - 2.0).abs() / 2.0)
            .fold(0.0, f64::max)
    };
    let (w_on, w_off) = (worst(&on), worst(&off));
    eprintln!("furnace 96: worst relative error on {w_on:.2e}, off {w_off:.2e}");
    assert!(w_on <= 1e-3, "{w_on}");
    assert!(w_on <= w_off * 1.01 + 1e-6);
}

#[test]
fn rooms_do_not_link_across_walls_and_the_answer_is_the_same() {
    let f = floor(300, 0);
    assert!(f.rooms.len() >= 2);
    let room_of: Vec<usize> = {
        let mut r = vec![0; f.scene.quads.len()];
        for (k, room) in f.rooms.iter().enumerate() {
            for i in room.quads.clone() {
                r[i] = k;
            }
        }
        r
    };
    let run = |mode| quad::solve(&f.scene, &options("floor", "m2", 1e-3, 2, mode)).unwrap();
    let (on, off) = (run(ClusterMode::On), run(ClusterMode::Off));
    let kinds = on.stats.links_by_kind;
    assert!(kinds.cluster_cluster + kinds.cluster_surface + kinds.surface_cluster > 0);
    for l in &on.result.links {
        if !l.recv.is_cluster() && !l.src.is_cluster() {
            assert_eq!(room_of[l.recv.surface()], room_of[l.src.surface()], "{l:?}");
        }
    }
    assert!(on.stats.work.links < off.stats.work.links);
    let (a, b) = (means(&off), means(&on));
    let (ma, mb) = (area_mean(&f.scene, &a), area_mean(&f.scene, &b));
    assert!((ma - mb).abs() <= 0.01 * ma, "{ma} vs {mb}");
    let brightest = a.iter().cloned().fold(0.0, f64::max);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        if *x > 0.1 * brightest {
            assert!(
                (x - y).abs() <= 0.05 * x,
                "{}: {x} vs {y}",
                f.scene.quads[i].name
            );
        }
    }
}
