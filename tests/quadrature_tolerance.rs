//! The link quadrature meets the tolerance it is given: with an absolute
//! tolerance τ on a pair's `∫∫ G dA dA`, every coefficient, scaled to that
//! integral's units, is within τ of the exact (tolerance 0) coefficients.
//! Pairs of `parallel` (the emitter 0.1 above the receiver: separated, near
//! and nearly touching pairs at levels 1–5) and `perpendicular` (sharing
//! an edge: touching and near pairs).

use wavrad::basis::Basis;
use wavrad::hierarchy::oracle::{OracleRule, OracleSamples};
use wavrad::hierarchy::{Domain, NodeKey, Square, World};
use wavrad::quad::quadrature::link_coefficients_within;
use wavrad::quad::{QuadWorld, Scene};

/// Every pair the tests check: on `parallel` and `perpendicular`, M2–M4,
/// levels 1–5, the receiver node under the emitter's corner and its
/// neighbours and source nodes near them, with the world, its quads and
/// the factor that puts coefficients in units of ∫∫ G dA dA (k is per
/// receiver parameter measure and per source node function: × w_r w_s and
/// the receiver's area).
fn for_each_pair(mut f: impl FnMut(&Pair<'_>)) {
    for scene in ["parallel", "perpendicular"] {
        let world = QuadWorld::new(Scene::builtin(scene).unwrap(), 0);
        let geoms: Vec<_> = world.scene.quads.iter().map(|q| q.geom).collect();
        for name in ["m2", "m3", "m4"] {
            let basis = Basis::from_name(name).unwrap();
            for level in 1..=5u8 {
                let per = 1u64 << level;
                for (ri, si) in [
                    (0, 0),
                    (per / 2, 0),
                    (per * per / 2, per - 1),
                    (per + 1, per),
                ] {
                    let r = NodeKey::new(0, level, ri % (per * per));
                    let s = NodeKey::new(1, level, si % (per * per));
                    let scale = Square::param_box(r).1
                        * Square::param_box(s).1
                        * world.scene.quads[r.surface()].geom.area();
                    f(&Pair {
                        label: format!("{scene} {name} level {level} ({ri}, {si})"),
                        world: &world,
                        geoms: &geoms,
                        basis: &basis,
                        r,
                        s,
                        scale,
                    });
                }
            }
        }
    }
}

struct Pair<'a> {
    label: String,
    world: &'a QuadWorld,
    geoms: &'a [wavrad::quad::geom::QuadGeom],
    basis: &'a Basis,
    r: NodeKey,
    s: NodeKey,
    scale: f64,
}

/// max |a − b| over the coefficients, in units of ∫∫ G dA dA.
fn error(p: &Pair<'_>, a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        * p.scale
}

/// The tolerances checked: these fractions of the pair's transport T.
const RELATIVE: [f64; 3] = [1e-2, 1e-3, 1e-4];

#[test]
fn coefficients_are_within_the_tolerance() {
    let mut worst: f64 = 0.0;
    for_each_pair(|p| {
        let exact = link_coefficients_within(p.basis, p.geoms, p.r, p.s, 1.0, 0.0);
        let t = exact.k[0] * p.scale;
        for rel in RELATIVE {
            let tau = rel * t.abs();
            let got = link_coefficients_within(p.basis, p.geoms, p.r, p.s, 1.0, tau);
            let err = error(p, &exact.k, &got.k);
            worst = worst.max(err / tau);
            assert!(
                err <= tau,
                "{} τ = {rel:e}·T: error {err:.3e} > τ {tau:.3e}",
                p.label
            );
        }
    });
    eprintln!("worst error / tolerance {worst:.3}");
}

/// The oracle's samples of (r, s) at its (M+1)-point tensor grid, as the
/// refinement hands them to the link.
fn oracle_samples(w: &QuadWorld, b: &Basis, r: NodeKey, s: NodeKey) -> (Vec<f64>, OracleRule) {
    let rule = OracleRule::new(b);
    let (lr, wr) = Square::param_box(r);
    let (ls, ws) = Square::param_box(s);
    let (mut up, mut uq) = (Vec::new(), Vec::new());
    Square::points(lr, wr, &rule.eval_nodes, &mut up);
    Square::points(ls, ws, &rule.eval_nodes, &mut uq);
    let mut g = vec![0.0; up.len() * uq.len()];
    w.transport_grid(r.surface(), &up, s.surface(), &uq, &mut g);
    (g, rule)
}

/// Reference coefficients: a 10-point tensor Gauss rule on the whole pair
/// where the pair is separated enough for it (the world's own full-accuracy
/// rule takes as few as M points on far pairs, about 1e-4 of the transport
/// in the highest coefficients), else the world's own at full accuracy.
fn reference(
    w: &QuadWorld,
    b: &Basis,
    geoms: &[wavrad::quad::geom::QuadGeom],
    r: NodeKey,
    s: NodeKey,
) -> wavrad::hierarchy::PairCoefficients {
    let g10 = wavrad::quadrature::GaussLegendre::new(10);
    let (lr, wr) = Square::param_box(r);
    let (ls, ws) = Square::param_box(s);
    let (mut up, mut uq) = (Vec::new(), Vec::new());
    Square::points(lr, wr, &g10.nodes, &mut up);
    Square::points(ls, ws, &g10.nodes, &mut uq);
    let mut g = vec![0.0; up.len() * uq.len()];
    w.transport_grid(r.surface(), &up, s.surface(), &uq, &mut g);
    wavrad::quad::quadrature::link_coefficients_from_samples(
        b,
        geoms,
        r,
        s,
        1.0,
        1e-300,
        &OracleSamples {
            values: &g,
            nodes: &g10.nodes,
            weights: &g10.weights,
            transfer: None,
            source_constant: false,
            seen: None,
        },
    )
    .unwrap_or_else(|| link_coefficients_within(b, geoms, r, s, 1.0, 0.0))
}

#[test]
fn coefficients_from_the_oracles_samples_are_within_the_tolerance() {
    let (mut worst, mut reused): (f64, usize) = (0.0, 0);
    for_each_pair(|p| {
        let exact = reference(p.world, p.basis, p.geoms, p.r, p.s);
        let t = exact.k[0] * p.scale;
        let (g, rule) = oracle_samples(p.world, p.basis, p.r, p.s);
        let samples = OracleSamples {
            values: &g,
            nodes: &rule.eval_nodes,
            weights: &rule.eval_weights,
            transfer: None,
            source_constant: false,
            seen: None,
        };
        for rel in RELATIVE {
            let tau = rel * t.abs();
            let got = p
                .world
                .link_coefficients_sampled(p.basis, p.r, p.s, tau, &samples);
            if got.kernel_evaluations == 0 {
                reused += 1;
            }
            let err = error(p, &exact.k, &got.k);
            worst = worst.max(err / tau);
            assert!(
                err <= tau,
                "{} τ = {rel:e}·T: error {err:.3e} > τ {tau:.3e}",
                p.label
            );
        }
    });
    eprintln!("oracle samples reused for {reused} of 360; worst error / tolerance {worst:.3}");
    assert!(reused > 100, "the samples were reused {reused} times");
}
