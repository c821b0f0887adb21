//! Flatland against exact mathematics: crossed strings and the point form
//! factor against independent quadrature of the point kernel, closed-room
//! row sums and reciprocity, the M_M pair integrator against brute-force and
//! graded references, visibility determinism, and scene validation messages.

use std::path::{Path, PathBuf};

use wavrad::basis::{composite_rule, Basis};
use wavrad::flatland::{
    dense_galerkin, exchange, form_factor, full_galerkin, pair_coefficients, point_to_segment,
    Scene, Segment, Visibility,
};
use wavrad::hierarchy::NodeKey;
use wavrad::quadrature::{orthonormal_legendre, GaussLegendre};

type P = [f64; 2];

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("flatland_scenes")
        .join(name)
}

fn load(name: &str) -> Scene {
    Scene::load(&scene_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn lerp(a: P, b: P, u: f64) -> P {
    [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
}

fn normal(a: P, b: P) -> P {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l = d[0].hypot(d[1]);
    [-d[1] / l, d[0] / l]
}

/// The test's own point kernel (independent of the library's).
fn g(x: P, nx: P, y: P, ny: P) -> f64 {
    let d = [y[0] - x[0], y[1] - x[1]];
    let r = d[0].hypot(d[1]);
    let cx = (nx[0] * d[0] + nx[1] * d[1]) / r;
    let cy = -(ny[0] * d[0] + ny[1] * d[1]) / r;
    if cx <= 0.0 || cy <= 0.0 {
        0.0
    } else {
        cx * cy / (2.0 * r)
    }
}

/// `∫_A ∫_B G dy dx` by a composite Gauss rule on both segments.
fn exchange_by_quadrature(a0: P, a1: P, b0: P, b1: P, rule: &GaussLegendre) -> f64 {
    let (na, nb) = (normal(a0, a1), normal(b0, b1));
    let la = (a1[0] - a0[0]).hypot(a1[1] - a0[1]);
    let lb = (b1[0] - b0[0]).hypot(b1[1] - b0[1]);
    let mut sum = 0.0;
    for (&s, &ws) in rule.nodes.iter().zip(&rule.weights) {
        for (&t, &wt) in rule.nodes.iter().zip(&rule.weights) {
            sum += ws * wt * g(lerp(a0, a1, s), na, lerp(b0, b1, t), nb);
        }
    }
    sum * la * lb
}

/// Separated pairs, each fully in front of the other.
fn separated_pairs() -> Vec<(P, P, P, P)> {
    vec![
        ([0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]),
        ([0.0, 0.0], [1.0, 0.0], [1.7, 2.0], [0.2, 1.1]),
        ([0.3, -0.2], [2.0, 0.5], [1.5, 3.0], [-0.5, 2.0]),
        ([0.0, 0.0], [0.1, 0.0], [0.1, 0.5], [0.0, 0.5]),
        ([0.0, 0.0], [1.0, 0.0], [2.0, 0.3], [1.5, 1.0]),
    ]
}

#[test]
fn crossed_strings_match_quadrature() {
    let rule = composite_rule(8, 16);
    for (a0, a1, b0, b1) in separated_pairs() {
        let x = exchange(a0, a1, b0, b1);
        let q = exchange_by_quadrature(a0, a1, b0, b1, &rule);
        assert!(x > 0.0);
        assert!(
            (x - q).abs() <= 1e-10 * q,
            "{a0:?}{a1:?}{b0:?}{b1:?}: {x} vs {q}"
        );
        // Symmetry of the exchange and the form-factor definition.
        assert!((exchange(b0, b1, a0, a1) - x).abs() <= 1e-14 * x);
        let la = (a1[0] - a0[0]).hypot(a1[1] - a0[1]);
        assert!((form_factor(a0, a1, b0, b1) * la - x).abs() <= 1e-14 * x);
    }
}

#[test]
fn crossed_strings_partially_behind() {
    // B straddles A's line: only its upper part is seen. The reference
    // integrates over the visible part (where G is smooth) explicitly.
    let (a0, a1) = ([0.0, 0.0], [1.0, 0.0]);
    let (b0, b1) = ([2.0, -1.0], [1.5, 1.0]);
    let x = exchange(a0, a1, b0, b1);
    let u = 0.5; // b(u) crosses y = 0 at u = 0.5
    let q = exchange_by_quadrature(a0, a1, lerp(b0, b1, u), b1, &composite_rule(8, 16));
    assert!(x > 0.0 && (x - q).abs() <= 1e-10 * q, "{x} vs {q}");
    // Entirely behind: zero.
    assert_eq!(exchange(a0, a1, [0.0, -1.0], [1.0, -1.0]), 0.0);
    // Shared endpoint at a right angle: (1 + 1 − √2)/2.
    let x = exchange([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]);
    assert!((x - (2.0 - 2f64.sqrt()) / 2.0).abs() < 1e-15);
}

#[test]
fn point_to_segment_matches_quadrature() {
    let rule = composite_rule(8, 16);
    let cases: [(P, P, P, P); 4] = [
        ([0.5, 0.0], [0.0, 1.0], [1.0, 1.0], [0.0, 1.0]),
        ([0.1, 0.2], [0.6, 0.8], [2.0, 1.0], [0.5, 2.0]),
        ([0.0, 0.0], [0.0, 1.0], [3.0, 0.5], [-1.0, 2.0]),
        // Partly behind x's tangent line: clipped to y > 0 (at u = 0.5).
        ([0.0, 0.0], [0.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]),
    ];
    for (i, (x, nx, b0, b1)) in cases.into_iter().enumerate() {
        let f = point_to_segment(x, nx, b0, b1);
        let (lo, hi) = if i == 3 { (0.0, 0.5) } else { (0.0, 1.0) };
        let nb = normal(b0, b1);
        let lb = (b1[0] - b0[0]).hypot(b1[1] - b0[1]);
        let q: f64 = rule
            .mapped(lo, hi)
            .map(|(t, w)| w * g(x, nx, lerp(b0, b1, t), nb) * lb)
            .sum();
        assert!(
            f > 0.0 && (f - q).abs() <= 1e-11 * q,
            "case {i}: {f} vs {q}"
        );
    }
}

#[test]
fn closed_room_rows_sum_to_one_and_reciprocity() {
    let scene = load("room.json");
    let haar = Basis::from_name("haar").unwrap();
    let n = 8;
    let full = full_galerkin(&scene, &haar, n, &Visibility::default());
    assert_eq!(full.rays, 0, "a convex room needs no rays");
    let ns = scene.segments.len();
    let len = |i: usize| scene.segments[i / n].length() / n as f64;
    for i in 0..ns * n {
        let rho = scene.segments[i / n].reflectance.max();
        let row: f64 = full.k.row(i).iter().sum::<f64>() / rho;
        assert!((row - 1.0).abs() < 1e-12, "row {i}: {row}");
        for j in 0..ns * n {
            let fij = full.k[[i, j]] / rho;
            let fji = full.k[[j, i]] / scene.segments[j / n].reflectance.max();
            assert!((len(i) * fij - len(j) * fji).abs() < 1e-14, "{i},{j}");
        }
    }
    // Emission vector: e·√w on each light element.
    let light = scene.index_of("light").unwrap();
    assert!((full.e[light * n] - (1.0 / n as f64).sqrt()).abs() < 1e-15);
}

/// `∫∫ G φ_a(σ) φ_b(τ) L_B ds dt` over the nodes (Legendre, unit-node
/// orthonormal, scaled by (w_s w_t)^{-1/2}) by the tensor of two rules given
/// in the nodes' local coordinates.
fn poly_reference(
    scene: &Scene,
    m: usize,
    r: NodeKey,
    q: NodeKey,
    rs: &[(f64, f64)],
    rt: &[(f64, f64)],
) -> Vec<f64> {
    let a: &Segment = &scene.segments[r.surface()];
    let b: &Segment = &scene.segments[q.surface()];
    let (s0, s1) = interval(r);
    let (t0, t1) = interval(q);
    let (ws, wt) = (s1 - s0, t1 - t0);
    let mut k = vec![0.0; m * m];
    let mut pa = vec![0.0; m];
    let mut pb = vec![0.0; m];
    for &(sig, wsig) in rs {
        orthonormal_legendre(sig, &mut pa);
        let x = a.point(s0 + sig * ws);
        for &(tau, wtau) in rt {
            orthonormal_legendre(tau, &mut pb);
            let y = b.point(t0 + tau * wt);
            let gv = g(x, a.normal(), y, b.normal()) * wsig * wtau;
            for i in 0..m {
                for j in 0..m {
                    k[i * m + j] += gv * pa[i] * pb[j];
                }
            }
        }
    }
    // ds dt = ws wt dσ dτ; node scaling (ws wt)^{-1/2}; Jacobian L_B.
    k.iter()
        .map(|v| v * (ws * wt).sqrt() * b.length())
        .collect()
}

fn interval(n: NodeKey) -> (f64, f64) {
    let w = 1.0 / (1u64 << n.level) as f64;
    (n.index as f64 * w, (n.index + 1) as f64 * w)
}

fn rule_pairs(rule: &GaussLegendre) -> Vec<(f64, f64)> {
    rule.nodes
        .iter()
        .copied()
        .zip(rule.weights.iter().copied())
        .collect()
}

/// A rule on [0, 1] graded geometrically towards 0 (or 1 if `at_one`):
/// panels [2^-(k+1), 2^-k] for k < levels, each with `n` Gauss points.
fn graded(levels: u32, n: usize, at_one: bool) -> Vec<(f64, f64)> {
    let g = GaussLegendre::new(n);
    let mut out = Vec::new();
    for k in 0..levels {
        let hi = (-(k as f64)).exp2();
        let lo = hi / 2.0;
        for (x, w) in g.mapped(lo, hi) {
            out.push((if at_one { 1.0 - x } else { x }, w));
        }
    }
    out
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

#[test]
fn m2_separated_pairs_match_brute_force() {
    let vis = Visibility::new(0, 0);
    let fine = rule_pairs(&composite_rule(16, 20));
    for (scene_name, pairs) in [
        (
            "parallel.json",
            vec![
                ((0, 0, 0), (1, 0, 0)),
                ((0, 3, 2), (1, 3, 5)),
                ((0, 6, 0), (1, 6, 63)),
                ((0, 10, 511), (1, 10, 512)),
            ],
        ),
        // Room: floor vs right wall, away from the corner; floor vs light.
        (
            "room.json",
            vec![
                ((0, 2, 0), (1, 2, 3)),
                ((0, 3, 1), (1, 3, 2)),
                ((0, 0, 0), (3, 0, 0)),
                ((0, 4, 7), (3, 2, 1)),
            ],
        ),
    ] {
        let scene = load(scene_name);
        for m in [2usize, 3, 4] {
            let basis = Basis::from_name(&format!("m{m}")).unwrap();
            for &((rs, rl, ri), (qs, ql, qi)) in &pairs {
                let r = NodeKey::new(rs, rl, ri);
                let q = NodeKey::new(qs, ql, qi);
                let got = pair_coefficients(&scene, &basis, r, q, &vis);
                let want = poly_reference(&scene, m, r, q, &fine, &fine);
                let scale = max_abs(&want);
                for (x, y) in got.k.iter().zip(&want) {
                    assert!(
                        (x - y).abs() <= 1e-10 * scale,
                        "{scene_name} m{m} {r:?} {q:?}: {x} vs {y}"
                    );
                }
                assert!(got.kernel_evaluations > 0);
            }
        }
    }
}

#[test]
fn m2_touching_pairs_match_graded_reference() {
    let vis = Visibility::new(0, 0);
    for scene_name in ["room.json", "corners.json"] {
        let scene = load(scene_name);
        let ns = scene.segments.len();
        for m in [2usize, 3] {
            let basis = Basis::from_name(&format!("m{m}")).unwrap();
            for i in 0..ns {
                // Segment i ends where segment i+1 starts.
                let j = (i + 1) % ns;
                for level in [0u8, 2] {
                    let last = (1u64 << level) - 1;
                    let r = NodeKey::new(i, level, last);
                    let q = NodeKey::new(j, level, 0);
                    let got = pair_coefficients(&scene, &basis, r, q, &vis);
                    let want = poly_reference(
                        &scene,
                        m,
                        r,
                        q,
                        &graded(44, 12, true),
                        &graded(44, 12, false),
                    );
                    let scale = max_abs(&want);
                    if scale == 0.0 {
                        assert!(got.k.iter().all(|&x| x == 0.0));
                        assert_eq!(got.kernel_evaluations, 0);
                        continue;
                    }
                    for (x, y) in got.k.iter().zip(&want) {
                        assert!(
                            (x - y).abs() <= 1e-8 * scale,
                            "{scene_name} m{m} {r:?} {q:?}: {x} vs {y}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn haar_and_flatlet_pairs_are_form_factors() {
    let scene = load("parallel.json");
    let vis = Visibility::default();
    let haar = Basis::from_name("haar").unwrap();
    let r = NodeKey::root(0);
    let q = NodeKey::root(1);
    let c = pair_coefficients(&scene, &haar, r, q, &vis);
    assert!((c.k[0] - (2f64.sqrt() - 1.0)).abs() < 1e-15);
    // Different levels: F · √(w_s / w_t).
    let q2 = NodeKey::new(1, 2, 1);
    let c = pair_coefficients(&scene, &haar, r, q2, &vis);
    let s = &scene.segments;
    let f = form_factor(s[0].from, s[0].to, s[1].point(0.25), s[1].point(0.5));
    assert!((c.k[0] - f * 2.0).abs() < 1e-14);
    // F2 node = two boxes of half width.
    let f2 = Basis::from_name("f2").unwrap();
    let c = pair_coefficients(&scene, &f2, r, q, &vis);
    let f01 = form_factor(
        s[0].point(0.0),
        s[0].point(0.5),
        s[1].point(0.5),
        s[1].point(1.0),
    );
    assert!((c.k[1] - f01).abs() < 1e-15);
    // Same segment and back-facing: nothing, for free.
    let c = pair_coefficients(&scene, &f2, r, NodeKey::root(0), &vis);
    assert!(c.k.iter().all(|&x| x == 0.0) && c.kernel_evaluations == 0);
}

#[test]
fn dense_matrix_layout_and_determinism() {
    let scene = load("parallel.json");
    let m2 = Basis::from_name("m2").unwrap();
    let vis = Visibility::default();
    let d = dense_galerkin(&scene, &m2, 0, 1, 8, &vis);
    assert_eq!(d.matrix.dim(), (16, 16));
    let c = pair_coefficients(
        &scene,
        &m2,
        NodeKey::new(0, 3, 5),
        NodeKey::new(1, 3, 2),
        &vis,
    );
    for a in 0..2 {
        for b in 0..2 {
            assert_eq!(d.matrix[[5 * 2 + a, 2 * 2 + b]], c.k[a * 2 + b]);
        }
    }
    let again = dense_galerkin(&scene, &m2, 0, 1, 8, &vis);
    assert_eq!(d, again);
    assert_eq!(wavrad::flatland::dense_bytes(1024, 2), 2048u128 * 2048 * 8);
}

#[test]
fn visibility_unoccluded_is_exact() {
    let scene = load("room.json");
    let vis = Visibility::new(32, 7);
    let e = vis.fraction(&scene, NodeKey::root(0), NodeKey::root(3));
    assert_eq!((e.fraction, e.rays), (1.0, 0));
    let scene = load("occluded.json");
    // The upper quarters of the side walls (above the panel) see each other
    // (the left wall runs downwards, so its index 0 is the top).
    let e = vis.fraction(&scene, NodeKey::new(1, 2, 3), NodeKey::new(5, 2, 0));
    assert_eq!((e.fraction, e.rays), (1.0, 0));
}

#[test]
fn visibility_blocked_and_partial() {
    let text = r#"{"segments": [
        {"name": "a", "from": [0.4, 0.0], "to": [0.6, 0.0], "emission": 0, "reflectance": 0.5},
        {"name": "b", "from": [0.6, 2.0], "to": [0.4, 2.0], "emission": 1, "reflectance": 0},
        {"name": "wall", "from": [-5.0, 1.0], "to": [5.0, 1.0], "emission": 0, "reflectance": 0.5}
    ]}"#;
    let scene = Scene::from_json_str(text, "inline").unwrap();
    let vis = Visibility::new(64, 1);
    let e = vis.fraction(&scene, NodeKey::root(0), NodeKey::root(1));
    assert_eq!((e.fraction, e.rays), (0.0, 64));
    let c = pair_coefficients(
        &scene,
        &Basis::from_name("m2").unwrap(),
        NodeKey::root(0),
        NodeKey::root(1),
        &vis,
    );
    // The estimator's fraction is 0 (above), so the pair carries nothing.
    assert!(c.k.iter().all(|&x| x == 0.0));
    // Occluded room: the floor sees the light partly past the panel.
    let scene = load("occluded.json");
    let e = vis.fraction(&scene, NodeKey::root(0), NodeKey::root(3));
    assert!(
        e.rays == 64 && e.fraction > 0.0 && e.fraction < 1.0,
        "{e:?}"
    );
}

#[test]
fn visibility_is_seeded_by_keys_only() {
    let scene = load("occluded.json");
    let vis = Visibility::new(16, 42);
    let level = 3;
    let mut pairs = Vec::new();
    for i in 0..8u64 {
        for j in 0..8u64 {
            pairs.push((NodeKey::new(0, level, i), NodeKey::new(3, 1, j % 2)));
        }
    }
    let forward: Vec<f64> = pairs
        .iter()
        .map(|&(r, q)| vis.fraction(&scene, r, q).fraction)
        .collect();
    let backward: Vec<f64> = pairs
        .iter()
        .rev()
        .map(|&(r, q)| vis.fraction(&scene, r, q).fraction)
        .collect();
    let mut backward = backward;
    backward.reverse();
    assert_eq!(forward, backward);
    // Symmetric in the pair, and a different seed changes something.
    for &(r, q) in &pairs {
        assert_eq!(vis.fraction(&scene, r, q), vis.fraction(&scene, q, r));
    }
    let other = Visibility::new(16, 43);
    let changed = pairs
        .iter()
        .any(|&(r, q)| other.fraction(&scene, r, q) != vis.fraction(&scene, r, q));
    assert!(changed);
    // Threads do not matter: the dense matrix is the same run twice.
    let m2 = Basis::from_name("m2").unwrap();
    let d1 = dense_galerkin(&scene, &m2, 0, 3, 16, &vis);
    let d2 = dense_galerkin(&scene, &m2, 0, 3, 16, &vis);
    assert_eq!(d1, d2);
    assert!(d1.rays > 0);
}

#[test]
fn shipped_scenes_load() {
    for name in [
        "parallel.json",
        "room.json",
        "occluded.json",
        "corners.json",
    ] {
        let s = load(name);
        assert!(s.has_emitter() && s.total_power() > 0.0, "{name}");
    }
    let p = load("parallel.json");
    assert_eq!(p.segments[0].normal(), [0.0, 1.0]);
    assert_eq!(p.segments[1].normal(), [0.0, -1.0]);
    assert_eq!(p.total_power(), 1.0);
}

#[test]
fn bad_scenes_name_file_and_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/flatland_bad");
    let cases = [
        ("malformed.json", 4, "expected"),
        ("unknown_field.json", 4, "colour"),
        ("missing_field.json", 4, "reflectance"),
        ("zero_length.json", 6, "zero-length"),
        (
            "reflectance.json",
            5,
            "reflectance must lie in [0, 1], got 1.5",
        ),
        (
            "negative_emission.json",
            5,
            "emission must be finite and ≥ 0, got -1",
        ),
        ("nan.json", 4, "NaN"),
        ("empty.json", 2, "no segments"),
    ];
    for (file, line, needle) in cases {
        let path = dir.join(file);
        let err = Scene::load(&path).expect_err(file);
        let msg = err.to_string();
        let prefix = format!("{}:{line}:", path.display());
        assert!(msg.starts_with(&prefix), "{file}: {msg}");
        assert!(msg.contains(needle), "{file}: {msg}");
        assert!(!msg.contains('\n'), "{file}: {msg}");
        assert_eq!(err.line(), Some(line));
    }
    let err = Scene::load(&dir.join("does_not_exist.json")).unwrap_err();
    assert!(err.to_string().contains("does_not_exist.json"));
}

/// Timing of the performance target (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn time_dense_parallel_m2_1024() {
    let scene = load("parallel.json");
    let m2 = Basis::from_name("m2").unwrap();
    let vis = Visibility::default();
    let _ = dense_galerkin(&scene, &m2, 0, 1, 64, &vis);
    let t = std::time::Instant::now();
    let d = dense_galerkin(&scene, &m2, 0, 1, 1024, &vis);
    let secs = t.elapsed().as_secs_f64();
    println!(
        "dense_galerkin parallel m2 n=1024: {secs:.3} s, {} kernel evaluations, {} threads",
        d.kernel_evaluations,
        rayon::current_num_threads()
    );
}
