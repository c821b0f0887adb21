//! Key arithmetic, parameter boxes, tensor rules and node functions of both
//! domains; the arena's numbering and its cluster slots.

use crate::basis::Basis;
use crate::hierarchy::{Domain, Interval, NodeKey, Square, Tree, TreeId, MAX_COEFFS};
use crate::quadrature::GaussLegendre;

/// Every node down to `levels`: its box, the point lookup, parent, children
/// and ancestry agree with the definitions of the module docs.
fn key_round_trips<D: Domain>(levels: u8) {
    for level in 0..=levels {
        let count = 1u64 << (D::DIM * level as usize);
        let w = 0.5f64.powi(level as i32);
        for index in 0..count {
            let key = NodeKey::new(3, level, index);
            let (lo, bw) = D::param_box(key);
            assert_eq!(bw, w);
            let cell = D::cell(key);
            for axis in 0..2 {
                let want = if axis < D::DIM {
                    cell[axis] as f64 * w
                } else {
                    0.0
                };
                assert_eq!(lo[axis], want, "{key:?} axis {axis}");
                assert!(cell[axis] < 1 << level);
            }
            assert_eq!(D::from_cell(key.tree, level, cell), key);
            // The node containing its own centre and its own lower corner.
            let centre = [lo[0] + 0.5 * w, lo[1] + 0.5 * w];
            assert_eq!(D::containing(3, level, centre), key);
            assert_eq!(D::containing(3, level, lo), key);
            assert!(D::is_ancestor_or_self(key, key));
            assert_eq!(D::measure(w), w.powi(D::DIM as i32));
            // Children: Morton order, back to the parent, tiling its box.
            let children: Vec<NodeKey> = D::children(key).collect();
            assert_eq!(children.len(), D::CHILDREN);
            let mut area = 0.0;
            for (c, &child) in children.iter().enumerate() {
                assert_eq!(D::parent(child), Some(key));
                assert_eq!(D::child_slot(child), c);
                assert!(D::is_ancestor_or_self(key, child));
                assert!(!D::is_ancestor_or_self(child, key));
                let (clo, cw) = D::param_box(child);
                assert_eq!(cw, 0.5 * w);
                let upper = [c & 1, (c >> 1) & 1];
                for axis in 0..D::DIM {
                    assert_eq!(clo[axis], lo[axis] + upper[axis] as f64 * cw);
                }
                let mut at = lo;
                let ccentre = [clo[0] + 0.5 * cw, clo[1] + 0.5 * cw];
                assert_eq!(D::descend(ccentre, &mut at, cw), c);
                assert_eq!(&at[..D::DIM], &clo[..D::DIM]);
                // A child's lower corner is its own, as in `containing`.
                let mut at = lo;
                assert_eq!(D::descend(clo, &mut at, cw), c);
                area += D::measure(cw);
            }
            assert_eq!(area, D::measure(w));
            // Another surface's node of the same box is no descendant.
            assert!(!D::is_ancestor_or_self(key, NodeKey::new(4, level, index)));
        }
    }
    assert_eq!(D::parent(NodeKey::root(0)), None);
    // Points outside the domain go to the nearest cell.
    assert_eq!(D::containing(0, 2, [-1.0, -1.0]), NodeKey::new(0, 2, 0));
    let last = (1u64 << (2 * D::DIM)) - 1;
    assert_eq!(D::containing(0, 2, [1.0, 1.0]), NodeKey::new(0, 2, last));
}

#[test]
fn interval_keys_round_trip() {
    key_round_trips::<Interval>(6);
    assert_eq!(Interval::interval(NodeKey::new(0, 3, 5)), (0.625, 0.75));
}

#[test]
fn square_keys_round_trip() {
    key_round_trips::<Square>(4);
    // Morton: the u cell takes the even bits of the index, v the odd ones.
    assert_eq!(Square::cell(NodeKey::new(0, 2, 0b0101)), [3, 0]);
    assert_eq!(Square::cell(NodeKey::new(0, 2, 0b1010)), [0, 3]);
    assert_eq!(Square::cell(NodeKey::new(0, 2, 0b1001)), [1, 2]);
}

/// Tensor points and weights integrate `u^a v^b` over a box exactly.
fn tensor_rule_integrates<D: Domain>() {
    let rule = GaussLegendre::new(3);
    let (lo, w) = ([0.25, 0.5], 0.25);
    let exact = |a: i32, b: i32| {
        let int = |lo: f64, k: i32| ((lo + w).powi(k + 1) - lo.powi(k + 1)) / (k + 1) as f64;
        int(lo[0], a) * if D::DIM == 2 { int(lo[1], b) } else { 1.0 }
    };
    for (a, b) in [(0, 0), (1, 0), (2, 3), (5, 1)] {
        let b = if D::DIM == 2 { b } else { 0 };
        let mut sum = 0.0;
        D::for_each_point(lo, w, &rule.nodes, &rule.weights, |p, wt| {
            sum += wt * D::measure(w) * p[0].powi(a) * p[1].powi(b);
        });
        let (mut pts, mut wts) = (Vec::new(), Vec::new());
        D::points(lo, w, &rule.nodes, &mut pts);
        D::weights(&rule.weights, &mut wts);
        assert_eq!(pts.len(), rule.len().pow(D::DIM as u32));
        let listed: f64 = pts
            .iter()
            .zip(&wts)
            .map(|(p, wt)| wt * D::measure(w) * p[0].powi(a) * p[1].powi(b))
            .sum();
        let want = exact(a, b);
        assert!((sum - want).abs() < 1e-15, "u^{a} v^{b}: {sum} vs {want}");
        assert!((listed - want).abs() < 1e-15);
    }
}

#[test]
fn tensor_rules_integrate_polynomials() {
    tensor_rule_integrates::<Interval>();
    tensor_rule_integrates::<Square>();
}

/// The node functions `w^{−D/2} φ_a` are orthonormal over their node.
fn node_functions_orthonormal<D: Domain>(basis: &Basis) {
    let n = D::coeffs(basis);
    assert_eq!(n, basis.m().pow(D::DIM as u32));
    let rule = basis.product_rule(1);
    let key = D::children(D::children(NodeKey::root(0)).last().unwrap())
        .nth(1)
        .unwrap();
    let (lo, w) = D::param_box(key);
    let mut gram = vec![0.0; n * n];
    let mut f = [0.0; MAX_COEFFS];
    D::for_each_point(lo, w, &rule.nodes, &rule.weights, |p, wt| {
        D::node_functions(basis, key, p, &mut f[..n]);
        for a in 0..n {
            for b in 0..n {
                gram[a * n + b] += wt * D::measure(w) * f[a] * f[b];
            }
        }
    });
    for a in 0..n {
        for b in 0..n {
            let want = if a == b { 1.0 } else { 0.0 };
            assert!(
                (gram[a * n + b] - want).abs() < 1e-12,
                "{} D = {} ({a}, {b}): {}",
                basis.name(),
                D::DIM,
                gram[a * n + b]
            );
        }
    }
}

#[test]
fn node_functions_are_orthonormal_on_their_node() {
    for basis in Basis::all() {
        node_functions_orthonormal::<Interval>(&basis);
        node_functions_orthonormal::<Square>(&basis);
    }
}

#[test]
fn keys_order_surfaces_first_then_clusters() {
    let mut keys = [
        NodeKey::cluster(0),
        NodeKey::new(1, 0, 0),
        NodeKey::new(0, 2, 3),
        NodeKey::cluster(1),
        NodeKey::new(0, 1, 1),
    ];
    keys.sort();
    let tuples: Vec<_> = keys
        .iter()
        .map(|k| (k.tree.as_surface(), k.tree.as_cluster(), k.level, k.index))
        .collect();
    assert_eq!(
        tuples,
        [
            (Some(0), None, 1, 1),
            (Some(0), None, 2, 3),
            (Some(1), None, 0, 0),
            (None, Some(0), 0, 0),
            (None, Some(1), 0, 0),
        ]
    );
    assert_eq!(TreeId::surface(7).raw(), 7);
    assert_eq!(TreeId::surface(7).slot(10), 7);
    assert_eq!(TreeId::cluster(2).slot(10), 12);
    assert!(NodeKey::cluster(2).is_cluster() && !NodeKey::root(2).is_cluster());
}

/// The arena: ancestors and siblings completed, ids breadth first per
/// surface with siblings consecutive, the deepest node at a point.
fn arena<D: Domain>() {
    let deep = D::children(D::children(NodeKey::root(1)).last().unwrap())
        .next()
        .unwrap();
    let tree = Tree::<D>::from_keys(2, [deep]);
    let k = D::CHILDREN;
    assert_eq!(tree.len(), 2 + 2 * k);
    assert_eq!(tree.roots, [0, 1]);
    assert_eq!(tree.children(0), None);
    let first = tree.children(1).expect("surface 1 is subdivided");
    assert_eq!(first, 2..2 + k as u32);
    for (slot, id) in first.clone().enumerate() {
        let key = tree.nodes[id as usize].key;
        assert_eq!(D::child_slot(key), slot);
        assert_eq!(tree.nodes[id as usize].parent, Some(1));
        assert_eq!(tree.id(key), Some(id));
    }
    let last = first.end - 1;
    let below = tree.children(last).expect("the last child is subdivided");
    assert_eq!(tree.nodes[below.start as usize].key, deep);
    assert_eq!(tree.leaves().len(), 1 + 2 * k - 1);
    assert_eq!(tree.surface_nodes(1).len(), 1 + 2 * k);
    let (lo, w) = D::param_box(deep);
    assert_eq!(
        tree.leaf_at(1, [lo[0] + 0.5 * w, lo[1] + 0.5 * w]),
        below.start
    );
    assert_eq!(tree.leaf_at(0, [0.9, 0.9]), 0);

    // A cluster over both roots takes the next slot and moves nothing.
    let mut clustered = tree.clone();
    let c = clustered.add_cluster(vec![0, 1]);
    assert_eq!(c as usize, tree.len());
    assert_eq!(clustered.nodes[c as usize].key, NodeKey::cluster(0));
    assert_eq!(clustered.id(NodeKey::cluster(0)), Some(c));
    assert_eq!(clustered.cluster_children(c), [0, 1]);
    assert_eq!(clustered.cluster_children(1), [] as [u32; 0]);
    assert_eq!(clustered.clusters().collect::<Vec<_>>(), [c]);
    assert_eq!(clustered.nodes[0].parent, Some(c));
    assert_eq!(clustered.leaves(), tree.leaves());
    assert_eq!(clustered.surface_nodes(1), tree.surface_nodes(1));
    let top = clustered.add_cluster(vec![c]);
    assert_eq!(clustered.nodes[top as usize].key, NodeKey::cluster(1));
    assert_eq!(clustered.nodes[c as usize].parent, Some(top));
}

#[test]
fn arena_numbering_and_cluster_slots() {
    arena::<Interval>();
    arena::<Square>();
}
