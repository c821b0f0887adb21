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

/// max |k_τ − k_0| in units of ∫∫ G dA dA (k is per receiver parameter
/// measure and per source node function: × w_r w_s and the receiver's
/// area), and the pair's ∫∫ G dA dA.
fn error_and_transport(w: &QuadWorld, b: &Basis, r: NodeKey, s: NodeKey, tau: f64) -> (f64, f64) {
    let geoms: Vec<_> = w.scene.quads.iter().map(|q| q.geom).collect();
    let exact = link_coefficients_within(b, &geoms, r, s, 1.0, 0.0);
    let got = link_coefficients_within(b, &geoms, r, s, 1.0, tau);
    let scale =
        Square::param_box(r).1 * Square::param_box(s).1 * w.scene.quads[r.surface()].geom.area();
    let err = exact
        .k
        .iter()
        .zip(&got.k)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (err * scale, exact.k[0] * scale)
}

#[test]
fn coefficients_are_within_the_tolerance() {
    let mut worst: f64 = 0.0;
    for scene in ["parallel", "perpendicular"] {
        let w = QuadWorld::new(Scene::builtin(scene).unwrap(), 0);
        for name in ["m2", "m3", "m4"] {
            let b = Basis::from_name(name).unwrap();
            for level in 1..=5u8 {
                let per = 1u64 << level;
                // The receiver node under the emitter's corner and its
                // neighbours; the source nodes near it.
                for (ri, si) in [
                    (0, 0),
                    (per / 2, 0),
                    (per * per / 2, per - 1),
                    (per + 1, per),
                ] {
                    let r = NodeKey::new(0, level, ri % (per * per));
                    let s = NodeKey::new(1, level, si % (per * per));
                    let (_, t) = error_and_transport(&w, &b, r, s, 0.0);
                    for rel in [1e-2, 1e-3, 1e-4] {
                        let tau = rel * t.abs();
                        let (err, _) = error_and_transport(&w, &b, r, s, tau);
                        worst = worst.max(err / tau);
                        assert!(
                            err <= tau,
                            "{scene} {name} level {level} ({ri}, {si}) τ = {rel:e}·T: error {err:.3e} > τ {tau:.3e}"
                        );
                    }
                }
            }
        }
    }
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
        },
    )
    .unwrap_or_else(|| link_coefficients_within(b, geoms, r, s, 1.0, 0.0))
}

#[test]
fn coefficients_from_the_oracles_samples_are_within_the_tolerance() {
    let (mut worst, mut reused): (f64, usize) = (0.0, 0);
    for scene in ["parallel", "perpendicular"] {
        let w = QuadWorld::new(Scene::builtin(scene).unwrap(), 0);
        let geoms: Vec<_> = w.scene.quads.iter().map(|q| q.geom).collect();
        for name in ["m2", "m3", "m4"] {
            let b = Basis::from_name(name).unwrap();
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
                    let exact = reference(&w, &b, &geoms, r, s);
                    let scale = Square::param_box(r).1
                        * Square::param_box(s).1
                        * w.scene.quads[0].geom.area();
                    let t = exact.k[0] * scale;
                    let (g, rule) = oracle_samples(&w, &b, r, s);
                    for rel in [1e-2, 1e-3, 1e-4] {
                        let tau = rel * t.abs();
                        let got = w.link_coefficients_sampled(
                            &b,
                            r,
                            s,
                            tau,
                            &OracleSamples {
                                values: &g,
                                nodes: &rule.eval_nodes,
                                weights: &rule.eval_weights,
                            },
                        );
                        if got.kernel_evaluations == 0 {
                            reused += 1;
                        }
                        let err = exact
                            .k
                            .iter()
                            .zip(&got.k)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max)
                            * scale;
                        worst = worst.max(err / tau);
                        assert!(
                            err <= tau,
                            "{scene} {name} level {level} ({ri}, {si}) τ = {rel:e}·T: error {err:.3e} > τ {tau:.3e}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("oracle samples reused for {reused} of 360; worst error / tolerance {worst:.3}");
    assert!(reused > 100, "the samples were reused {reused} times");
}
