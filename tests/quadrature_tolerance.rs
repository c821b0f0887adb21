//! The link quadrature meets the tolerance it is given: with an absolute
//! tolerance τ on a pair's `∫∫ G dA dA`, every coefficient, scaled to that
//! integral's units, is within τ of the exact (tolerance 0) coefficients.
//! Pairs of `parallel` (the emitter 0.1 above the receiver: separated, near
//! and nearly touching pairs at levels 1–5) and `perpendicular` (sharing
//! an edge: touching and near pairs).

use wavrad::basis::Basis;
use wavrad::hierarchy::{Domain, NodeKey, Square};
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
