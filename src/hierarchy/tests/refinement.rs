//! Refinement on the toy world: links and coefficients by hand, eps = 0
//! linking every pair at the finest level, the link cap, the streamed
//! full matrix.

use super::toy::Toy;
use crate::basis::Basis;
use crate::hierarchy::{
    project_full_matrix_streamed, project_kernel, Domain, HierarchicalSolve, Interval,
    RefineParams, Silent, SolveParams, Square,
};

fn solve_params() -> SolveParams {
    SolveParams {
        tol: 1e-15,
        ..SolveParams::default()
    }
}

/// max over a few points of every surface of |B − B_exact| / B_exact.
fn worst_error<D: Domain>(hs: &HierarchicalSolve<D>, exact: [f64; 2]) -> f64 {
    let mut worst = 0.0f64;
    for (s, &want) in exact.iter().enumerate() {
        for p in [[0.1, 0.2], [0.5, 0.5], [0.93, 0.61], [0.999, 0.001]] {
            let got = hs.solution.eval(s, p);
            worst = worst.max((got - want).abs() / want);
        }
    }
    worst
}

/// A constant kernel is a polynomial of every degree: the oracle links the
/// two root pairs, with `k = ρ_p g A_q (∫φ_a)(∫φ_b)`, and B is the closed
/// form.
fn constant_kernel<D: Domain>(basis: &Basis) {
    let toy = Toy::<D>::two(0.3, 0.0);
    let hs = project_kernel(&toy, basis, &RefineParams::new(1e-3, 4), &solve_params());
    assert_eq!(hs.links.len(), 2, "{}", basis.name());
    let n = D::coeffs(basis);
    // ∫ φ_a over the root: 1 on φ_0 for M_M, M^{−D/2} on every box for F_M.
    let mean = |a: usize| {
        if basis.has_box_functions() {
            (basis.m() as f64).powf(-(D::DIM as f64) / 2.0)
        } else if a == 0 {
            1.0
        } else {
            0.0
        }
    };
    for link in &hs.links {
        assert_eq!((link.recv.level, link.src.level), (0, 0));
        let (p, q) = (link.recv.surface(), link.src.surface());
        assert_ne!(p, q);
        let f = toy.rho[p] * toy.g * toy.area[q];
        for a in 0..n {
            for b in 0..n {
                let want = f * mean(a) * mean(b);
                let got = link.k[a * n + b];
                assert!(
                    (got - want).abs() < 1e-14,
                    "{} k[{a},{b}] {got} vs {want}",
                    basis.name()
                );
            }
        }
    }
    let err = worst_error(&hs, toy.constant_solution());
    assert!(err < 1e-12, "{} D = {}: {err}", basis.name(), D::DIM);
    assert_eq!(hs.counters.links, 2);
    assert_eq!(hs.counters.leaves, 2);
}

#[test]
fn constant_kernel_links_the_roots() {
    for basis in Basis::all() {
        constant_kernel::<Interval>(&basis);
        constant_kernel::<Square>(&basis);
    }
}

/// `G = g (1 + u₀)(1 + v₀)` is linear per axis: M2 links the roots, with
/// `k[(a,·),(b,·)] = ρ_p g A_q c_a c_b`, `c = (∫(1+u)φ_0, ∫(1+u)φ_1) =
/// (3/2, √3/6)` on the first axis and `∫φ_a = δ_a0` on the second.
fn linear_kernel<D: Domain>() {
    let m2 = Basis::from_name("m2").unwrap();
    let toy = Toy::<D>::two(0.2, 1.0);
    let hs = project_kernel(&toy, &m2, &RefineParams::new(1e-3, 4), &solve_params());
    assert_eq!(hs.links.len(), 2);
    let c = [1.5, 3f64.sqrt() / 6.0];
    let n = D::coeffs(&m2);
    for link in &hs.links {
        assert_eq!((link.recv.level, link.src.level), (0, 0));
        let f = toy.rho[link.recv.surface()] * toy.g * toy.area[link.src.surface()];
        for a in 0..n {
            for b in 0..n {
                // (a_u, a_v) = (a / 2, a % 2) for D = 2.
                let (au, av, bu, bv) = if D::DIM == 1 {
                    (a, 0, b, 0)
                } else {
                    (a / 2, a % 2, b / 2, b % 2)
                };
                let want = if av == 0 && bv == 0 {
                    f * c[au] * c[bu]
                } else {
                    0.0
                };
                let got = link.k[a * n + b];
                assert!(
                    (got - want).abs() < 1e-14,
                    "D = {} k[{a},{b}] {got} vs {want}",
                    D::DIM
                );
            }
        }
    }
    // Haar's constant fit misses the slope: it must subdivide.
    let haar = Basis::from_name("haar").unwrap();
    let hs = project_kernel(&toy, &haar, &RefineParams::new(1e-4, 4), &solve_params());
    assert!(hs.links.len() > 2);
    assert!(hs.links.iter().any(|l| l.recv.level > 0 || l.src.level > 0));
}

#[test]
fn linear_kernel_m2_links_the_roots_haar_subdivides() {
    linear_kernel::<Interval>();
    linear_kernel::<Square>();
}

/// Touching pairs: bases that split singular pairs (M_M) go down to L
/// while a pair can carry more than the budget; the others link the roots
/// of the constant kernel as before.
fn touching<D: Domain>() {
    let mut toy = Toy::<D>::two(0.3, 0.0);
    toy.touching = true;
    let level = 2;
    for basis in Basis::all() {
        let hs = project_kernel(
            &toy,
            &basis,
            &RefineParams::new(1e-6, level),
            &solve_params(),
        );
        if basis.splits_singular_pairs() {
            let per = 1usize << (D::DIM * level as usize);
            assert_eq!(hs.links.len(), 2 * per * per, "{}", basis.name());
            assert!(hs
                .links
                .iter()
                .all(|l| l.recv.level == level && l.src.level == level));
        } else {
            assert_eq!(hs.links.len(), 2, "{}", basis.name());
        }
    }
    // With a budget above all the light a pair can carry, nothing is forced.
    let m2 = Basis::from_name("m2").unwrap();
    let hs = project_kernel(&toy, &m2, &RefineParams::new(0.9, level), &solve_params());
    assert_eq!(hs.links.len(), 2);
}

#[test]
fn touching_pairs_split_where_the_basis_asks() {
    touching::<Interval>();
    touching::<Square>();
}

/// eps = 0 links every pair of finest-level nodes that carries light, in
/// both directions once the dark surface is lit: `2 · (2^{D L})²` links,
/// and the constant kernel's solution is still the closed form.
fn eps_zero<D: Domain>(basis: &Basis, level: u8) {
    let toy = Toy::<D>::two(0.3, 0.0);
    let hs = project_kernel(&toy, basis, &RefineParams::new(0.0, level), &solve_params());
    let per = 1usize << (D::DIM * level as usize);
    assert_eq!(
        hs.links.len(),
        2 * per * per,
        "{} D = {}",
        basis.name(),
        D::DIM
    );
    assert!(hs
        .links
        .iter()
        .all(|l| l.recv.level == level && l.src.level == level));
    let mut pairs: Vec<_> = hs.links.iter().map(|l| (l.recv, l.src)).collect();
    pairs.dedup();
    assert_eq!(pairs.len(), hs.links.len(), "every pair once, sorted");
    assert_eq!(hs.counters.leaves as usize, 2 * per);
    let err = worst_error(&hs, toy.constant_solution());
    assert!(err < 1e-12, "{} D = {}: {err}", basis.name(), D::DIM);
}

#[test]
fn eps_zero_links_every_finest_pair() {
    for name in ["haar", "m2", "f2"] {
        let basis = Basis::from_name(name).unwrap();
        eps_zero::<Interval>(&basis, 3);
        eps_zero::<Square>(&basis, 2);
    }
}

/// A cap below the full matrix cuts refinement short and is kept to.
#[test]
fn link_cap_is_kept() {
    let toy = Toy::<Interval>::two(0.3, 0.0);
    let m2 = Basis::from_name("m2").unwrap();
    let params = RefineParams {
        max_links: Some(40),
        ..RefineParams::new(0.0, 4)
    };
    let hs = project_kernel(&toy, &m2, &params, &solve_params());
    assert!(hs.budget_cut);
    assert!(
        hs.links.len() <= 40 && hs.links.len() > 2,
        "{}",
        hs.links.len()
    );
    let free = RefineParams {
        max_links: Some(usize::MAX),
        ..RefineParams::new(0.0, 4)
    };
    let hs = project_kernel(&toy, &m2, &free, &solve_params());
    assert!(!hs.budget_cut);
    assert_eq!(hs.links.len(), 2 * 16 * 16);
}

/// A one-bounce toy (the lit surface does not reflect): the streamed full
/// matrix gives the stored solve's coefficients.
fn streamed<D: Domain>(basis: &Basis) {
    let mut toy = Toy::<D>::two(0.3, 1.0);
    toy.rho = vec![0.0, 0.8];
    let params = RefineParams::new(0.0, 2);
    let stored = project_kernel(&toy, basis, &params, &solve_params());
    let streamed = project_full_matrix_streamed(&toy, basis, &params, &Silent).unwrap();
    assert_eq!(streamed.counters.links, stored.counters.links);
    assert_eq!(streamed.counters.leaves, stored.counters.leaves);
    let (a, b) = (&streamed.solution, &stored.solution);
    assert_eq!(a.b.len(), b.b.len());
    let scale = b.b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, y) in a.b.iter().zip(&b.b) {
        assert!(
            (x - y).abs() <= 1e-13 * scale,
            "{} D = {}: {x} vs {y}",
            basis.name(),
            D::DIM
        );
    }
}

#[test]
fn streamed_full_matrix_matches_the_stored_solve() {
    for name in ["haar", "m2", "f2"] {
        let basis = Basis::from_name(name).unwrap();
        streamed::<Interval>(&basis);
        streamed::<Square>(&basis);
    }
}
