//! Pull and push against the filter definitions, and the projection of a
//! constant against its integral.

use crate::basis::Basis;
use crate::hierarchy::tree::ChildBlocks;
use crate::hierarchy::{
    Domain, HierarchicalOperator, Interval, NodeKey, Operator, Square, MAX_COEFFS,
};

/// The coefficients `∫_node f · w^{−D/2} φ_a` of `f` on `key`.
fn coefficients_of<D: Domain>(
    basis: &Basis,
    key: NodeKey,
    f: impl Fn([f64; 2]) -> f64,
) -> Vec<f64> {
    let n = D::coeffs(basis);
    let rule = basis.product_rule(2);
    let (lo, w) = D::param_box(key);
    let mut out = vec![0.0; n];
    let mut phi = [0.0; MAX_COEFFS];
    D::for_each_point(lo, w, &rule.nodes, &rule.weights, |p, wt| {
        D::node_functions(basis, key, p, &mut phi[..n]);
        for (o, f_a) in out.iter_mut().zip(&phi[..n]) {
            *o += wt * D::measure(w) * f(p) * f_a;
        }
    });
    out
}

/// A function in the span of a root's smooth functions: a polynomial of
/// degree M − 1 per axis for M_M, constant on each of the M boxes per axis
/// for F_M (and Haar).
fn in_root_span(basis: &Basis, p: [f64; 2]) -> f64 {
    let m = basis.m();
    let axis = |x: f64| {
        if basis.has_box_functions() {
            1.0 + ((x * m as f64).floor().min(m as f64 - 1.0) + 1.0).powi(2)
        } else {
            (0..m).map(|k| (k as f64 + 1.0) * x.powi(k as i32)).sum()
        }
    };
    axis(p[0]) * (0.5 + axis(p[1]))
}

/// Pull of the children's coefficients of a function in the parent's span
/// gives the parent's (`b_parent = Σ_c P_c b_c`, the analysis with D), and
/// push is its transpose (`g_c = P_cᵀ g_parent`).
fn pull_and_push<D: Domain>(basis: &Basis) {
    let n = D::coeffs(basis);
    let root = NodeKey::root(0);
    let children: Vec<NodeKey> = D::children(root).collect();
    // One surface subdivided once: leaves are the children, surface-major.
    let op = HierarchicalOperator::<D>::new(basis, 1, &[Default::default()]);
    assert_eq!(op.len(), n, "no link: the root is the one leaf");
    let keys = children.iter().copied();
    let op = HierarchicalOperator::<D>::without_links(basis, 1, keys);
    assert_eq!(op.len(), D::CHILDREN * n);
    let f = |p: [f64; 2]| in_root_span(basis, if D::DIM == 1 { [p[0], 0.0] } else { p });
    let x: Vec<f64> = children
        .iter()
        .flat_map(|&c| coefficients_of::<D>(basis, c, f))
        .collect();
    let b = op.pull(&x);
    let root_id = op.tree.id(root).unwrap() as usize;
    let want = coefficients_of::<D>(basis, root, f);
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, (&got, &want)) in b[root_id * n..(root_id + 1) * n]
        .iter()
        .zip(&want)
        .enumerate()
    {
        assert!(
            (got - want).abs() < 1e-12 * scale,
            "{} D = {}: pull φ_{a} {got} vs {want}",
            basis.name(),
            D::DIM
        );
    }
    // Push = Pᵀ: ⟨push(g), x⟩ over the children = ⟨g, pull(x)⟩ at the root.
    let mut g = vec![0.0; op.tree.len() * n];
    let gp: Vec<f64> = (0..n)
        .map(|a| 1.0 + 0.25 * a as f64 - 0.1 * (a * a) as f64)
        .collect();
    g[root_id * n..(root_id + 1) * n].copy_from_slice(&gp);
    op.push(0, &mut g);
    let lhs: f64 = children
        .iter()
        .enumerate()
        .map(|(c, &key)| {
            let id = op.tree.id(key).unwrap() as usize;
            (0..n).map(|a| g[id * n + a] * x[c * n + a]).sum::<f64>()
        })
        .sum();
    let rhs: f64 = (0..n).map(|a| gp[a] * b[root_id * n + a]).sum();
    assert!(
        (lhs - rhs).abs() < 1e-12 * rhs.abs().max(1.0),
        "{lhs} vs {rhs}"
    );
    // The blocks are the φ rows of the dual filter, child by child.
    let blocks = ChildBlocks::new::<D>(basis);
    let dual = D::dual_filter(basis);
    for (c, block) in blocks.blocks.iter().enumerate() {
        for r in 0..n {
            for k in 0..n {
                assert_eq!(block[r * n + k], dual[[r, c * n + k]]);
            }
        }
    }
    // With D = S (orthonormal bases) push re-expresses the parent's
    // function in the children: their coefficients of the same function.
    if basis.is_orthonormal() {
        let mut g = vec![0.0; op.tree.len() * n];
        g[root_id * n..(root_id + 1) * n].copy_from_slice(&want);
        op.push(0, &mut g);
        for (c, &key) in children.iter().enumerate() {
            let id = op.tree.id(key).unwrap() as usize;
            for a in 0..n {
                let d = g[id * n + a] - x[c * n + a];
                assert!(
                    d.abs() < 1e-12 * scale,
                    "{} push child {c} φ_{a}",
                    basis.name()
                );
            }
        }
    }
}

#[test]
fn pull_reproduces_and_push_is_its_transpose() {
    for basis in Basis::all() {
        pull_and_push::<Interval>(&basis);
        pull_and_push::<Square>(&basis);
    }
}

/// `Basis::project_constant` equals the integral of the constant against
/// the node functions, and its closed forms: `e w^{D/2}` on φ_0 (M_M),
/// `e (w/M)^{D/2}` on every box (F_M).
fn constant_projection<D: Domain>(basis: &Basis) {
    let n = D::coeffs(basis);
    let key = NodeKey::new(0, 2, 1);
    let (_, w) = D::param_box(key);
    let e = 0.75;
    let mut got = vec![0.0; n];
    basis.project_constant(D::DIM, w, e, &mut got);
    let want = coefficients_of::<D>(basis, key, |_| e);
    let m = basis.m() as f64;
    for a in 0..n {
        assert!(
            (got[a] - want[a]).abs() < 1e-14,
            "{} D = {}",
            basis.name(),
            D::DIM
        );
        let closed = if basis.has_box_functions() {
            e * (w / m).powf(D::DIM as f64 / 2.0)
        } else if a == 0 {
            e * w.powf(D::DIM as f64 / 2.0)
        } else {
            0.0
        };
        assert!((got[a] - closed).abs() < 1e-15);
    }
}

#[test]
fn project_constant_is_the_integral() {
    for basis in Basis::all() {
        constant_projection::<Interval>(&basis);
        constant_projection::<Square>(&basis);
    }
}

#[test]
fn basis_queries_of_the_core() {
    let q = |name: &str| {
        let b = Basis::from_name(name).unwrap();
        (
            b.splits_singular_pairs(),
            b.reconstructs_at_finest_level(),
            b.has_box_functions(),
        )
    };
    assert_eq!(q("haar"), (false, false, true));
    for m in ["m2", "m3", "m4"] {
        assert_eq!(q(m), (true, false, false));
    }
    for f in ["f2", "f3"] {
        assert_eq!(q(f), (false, true, true));
    }
}
