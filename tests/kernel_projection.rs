//! Bottom-up against top-down on one matrix (`study::projection`): the
//! corner pair floor ← right of the room.
//!
//! What must hold exactly: keeping every coefficient rebuilds K; top-down
//! at eps = 0 and L = log₂ n rebuilds K; a complete set of `--split both`
//! links tiles the (s, t) square and spans links·M² tableau entries, and the
//! tableau of the top-down matrix is K's tableau on those entries and zero
//! elsewhere (every basis). For orthonormal bases (Haar, M2) that makes the
//! top-down matrix an orthogonal projection, so bottom-up best-N at the same
//! count is never worse; F2 is reported only.

use ndarray::Array2;
use wavrad::basis::Basis;
use wavrad::flatland::Scene;
use wavrad::study::projection::{
    default_visibility, from_tableau, keep_first, links_to_finest, order_by_magnitude, pair_kernel,
    pair_links, relative_frobenius, segment_index, span_mask, support_of, tableau, Kind,
    CORNER_PAIR,
};
use wavrad::transform::{nonstandard_up, nonstandard_up_slice, CoeffKind};

fn room() -> (Scene, usize, usize) {
    let scene = Scene::load(std::path::Path::new("flatland_scenes/room.json")).unwrap();
    let r = segment_index(&scene, CORNER_PAIR.0).unwrap();
    let s = segment_index(&scene, CORNER_PAIR.1).unwrap();
    (scene, r, s)
}

fn basis(name: &str) -> Basis {
    Basis::from_name(name).unwrap()
}

fn max_abs(a: &Array2<f64>) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Σ of w² over the entries where `keep` is false, over Σ w².
fn discarded_fraction(w: &Array2<f64>, keep: &[bool]) -> f64 {
    let (mut out, mut all) = (0.0, 0.0);
    for (x, &k) in w.iter().zip(keep) {
        all += x * x;
        if !k {
            out += x * x;
        }
    }
    out / all
}

#[test]
fn the_corner_pair_is_found_by_name() {
    let (scene, r, s) = room();
    assert_eq!(scene.segments[r].name, "floor");
    assert_eq!(scene.segments[s].name, "right");
    // They meet at s = 1 (floor's end), t = 0 (the right wall's start).
    assert_eq!(scene.segments[r].to, scene.segments[s].from);
}

#[test]
fn in_place_transform_matches_the_array_transform() {
    let (scene, r, s) = room();
    for b in ["haar", "m2", "f3"] {
        let b = basis(b);
        let k = pair_kernel(&scene, &b, r, s, 16, &default_visibility());
        let mut a = k.clone();
        nonstandard_up(&b, CoeffKind::Dual, &mut a);
        let mut v = k.as_standard_layout().into_owned();
        let side = v.nrows();
        nonstandard_up_slice(&b, CoeffKind::Dual, v.as_slice_mut().unwrap(), side);
        assert_eq!(a, v);
        // A transposed (non-standard-layout) input gives the same as its copy.
        let mut t = k.t().to_owned();
        nonstandard_up(&b, CoeffKind::Dual, &mut t);
        let mut tv = k.t().as_standard_layout().into_owned();
        nonstandard_up_slice(&b, CoeffKind::Dual, tv.as_slice_mut().unwrap(), side);
        assert_eq!(t, tv);
    }
}

#[test]
fn supports_follow_the_tableau_layout() {
    // Every (level, s, t) node pair holds 3M² detail entries; the root M² φφ.
    for (b, n) in [("haar", 16usize), ("m2", 8), ("f3", 4)] {
        let m = basis(b).m();
        let side = n * m;
        let mut count = std::collections::BTreeMap::new();
        for r in 0..side {
            for c in 0..side {
                let sp = support_of(r, c, m);
                assert!(sp.s < 1 << sp.level && sp.t < 1 << sp.level);
                *count.entry((sp.level, sp.s, sp.t, sp.kind)).or_insert(0) += 1;
            }
        }
        for (&(level, s, t, kind), &k) in &count {
            assert_eq!(k, m * m, "{b}: {level} {s} {t} {kind:?}");
            if kind == Kind::PhiPhi {
                assert_eq!((level, s, t), (0, 0, 0));
            }
        }
        let pairs: usize = (0..n.trailing_zeros()).map(|l| 1usize << (2 * l)).sum();
        assert_eq!(count.len(), 1 + 3 * pairs, "{b}");
    }
}

#[test]
fn keeping_every_coefficient_rebuilds_the_matrix() {
    let (scene, r, s) = room();
    for b in ["haar", "m2", "m3", "f2", "f3"] {
        let b = basis(b);
        let k = pair_kernel(&scene, &b, r, s, 64, &default_visibility());
        let w = tableau(&b, &k);
        let order = order_by_magnitude(w.as_slice().unwrap());
        let all = keep_first(&w, &order, w.len());
        let err = relative_frobenius(&k, &from_tableau(&b, &all));
        assert!(err < 1e-12, "{}: {err:e}", b.name());
        // Keeping none gives error 1; keeping fewer never gives less than more
        // in an orthonormal basis (checked below for Haar and M2).
        let none = keep_first(&w, &order, 0);
        assert_eq!(relative_frobenius(&k, &from_tableau(&b, &none)), 1.0);
    }
}

#[test]
fn top_down_at_eps_zero_is_the_dense_matrix() {
    let (scene, r, s) = room();
    let n: usize = 32;
    for b in ["haar", "m2", "f2"] {
        let b = basis(b);
        let pl = pair_links(&scene, &b, 0.0, n.trailing_zeros() as u8, r, s).unwrap();
        assert_eq!(pl.links.len(), n * n, "{}", b.name());
        let k = pair_kernel(&scene, &b, r, s, n, &default_visibility());
        let k_hat = links_to_finest(&b, &pl.links, n);
        let err = relative_frobenius(&k, &k_hat);
        assert!(err < 1e-12, "{}: {err:e}", b.name());
    }
}

/// The links of the pair at `eps`, L = log₂ n, checked to tile the square.
fn tiling_links(
    scene: &Scene,
    b: &Basis,
    eps: f64,
    n: usize,
    r: usize,
    s: usize,
) -> Vec<wavrad::hierarchy::refine::Link> {
    let pl = pair_links(scene, b, eps, n.trailing_zeros() as u8, r, s).unwrap();
    let mut cover = vec![0u32; n * n];
    for l in &pl.links {
        assert_eq!(l.recv.level, l.src.level, "--split both links are squares");
        let w = n >> l.recv.level;
        let (i0, j0) = (l.recv.index as usize * w, l.src.index as usize * w);
        for i in i0..i0 + w {
            for j in j0..j0 + w {
                cover[i * n + j] += 1;
            }
        }
    }
    assert!(
        cover.iter().all(|&c| c == 1),
        "{} eps {eps:e}: the links do not tile the (s, t) square",
        b.name()
    );
    pl.links
}

#[test]
fn the_top_down_tableau_is_the_kernel_tableau_on_the_links_span() {
    let (scene, r, s) = room();
    let n = 64;
    for name in ["haar", "m2", "f2"] {
        let b = basis(name);
        let m = b.m();
        let k = pair_kernel(&scene, &b, r, s, n, &default_visibility());
        let w = tableau(&b, &k);
        let scale = max_abs(&w);
        for eps in [1e-2, 1e-3, 1e-4, 1e-5] {
            let links = tiling_links(&scene, &b, eps, n, r, s);
            let mask = span_mask(&links, n, m);
            // M² + 3M²·internal = M²·leaves.
            assert_eq!(
                mask.iter().filter(|&&x| x).count(),
                links.len() * m * m,
                "{name} eps {eps:e}"
            );
            let w_td = tableau(&b, &links_to_finest(&b, &links, n));
            let worst = w_td
                .iter()
                .zip(w.iter())
                .zip(&mask)
                .map(|((a, c), &on)| (a - if on { *c } else { 0.0 }).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-9 * scale,
                "{name} eps {eps:e}: top-down tableau differs from W on its span by {:e} of max|W|",
                worst / scale
            );
        }
    }
}

#[test]
fn bottom_up_is_never_worse_than_top_down_at_equal_counts_for_orthonormal_bases() {
    let (scene, r, s) = room();
    let n = 128;
    for name in ["haar", "m2", "f2"] {
        let b = basis(name);
        let m = b.m();
        let k = pair_kernel(&scene, &b, r, s, n, &default_visibility());
        let w = tableau(&b, &k);
        let order = order_by_magnitude(w.as_slice().unwrap());
        let mut last = f64::INFINITY;
        for eps in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
            let links = tiling_links(&scene, &b, eps, n, r, s);
            let count = links.len() * m * m;
            let td = relative_frobenius(&k, &links_to_finest(&b, &links, n));
            let kept = keep_first(&w, &order, count);
            let bu = relative_frobenius(&k, &from_tableau(&b, &kept));
            if !b.is_orthonormal() {
                eprintln!("{name} eps {eps:e}: N = {count}: top-down {td:.3e}, bottom-up {bu:.3e} (not orthonormal: reported only)");
                continue;
            }
            assert!(
                bu <= td * (1.0 + 1e-9),
                "{name} eps {eps:e}, N = {count}: bottom-up {bu:e} > top-down {td:e}"
            );
            // Parseval: both errors are the discarded tableau energy.
            let keep_bu: Vec<bool> = kept.iter().map(|&x| x != 0.0).collect();
            let parseval_bu = discarded_fraction(&w, &keep_bu).sqrt();
            assert!(
                (bu - parseval_bu).abs() <= 1e-9 * parseval_bu.max(1e-300),
                "{name}: {bu:e} vs {parseval_bu:e}"
            );
            let parseval_td = discarded_fraction(&w, &span_mask(&links, n, m)).sqrt();
            assert!(
                (td - parseval_td).abs() <= 1e-7 * td,
                "{name} eps {eps:e}: top-down {td:e} is not the projection error {parseval_td:e}"
            );
            // More links, less error.
            assert!(bu <= last * (1.0 + 1e-12));
            last = bu;
        }
    }
}
