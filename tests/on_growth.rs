//! The fixed-tolerance O(n) study (`study::on_growth`): its counts agree
//! with the sparsity table's, its fits are exact on power laws, and the
//! measured exponents at a fixed eps are at most 1 for both methods.

use wavrad::basis::Basis;
use wavrad::flatland::{Scene, Visibility};
use wavrad::study::on_growth::{bottom_up_counts, fit_exponent, top_down_counts};
use wavrad::study::projection::{segment_index, CORNER_PAIR};
use wavrad::study::sparsity::pair_matrices;
use wavrad::transform::significant_count;

fn load(path: &str) -> Scene {
    Scene::load(std::path::Path::new(path)).unwrap()
}

fn corner(scene: &Scene) -> (usize, usize) {
    (
        segment_index(scene, CORNER_PAIR.0).unwrap(),
        segment_index(scene, CORNER_PAIR.1).unwrap(),
    )
}

#[test]
fn counts_match_the_sparsity_table() {
    let room = load("flatland_scenes/room.json");
    let (r, s) = corner(&room);
    let eps = [1e-3, 1e-4, 1e-5];
    for b in ["haar", "m2", "f2", "m3"] {
        let b = Basis::from_name(b).unwrap();
        let c = bottom_up_counts(&room, &b, r, s, 64, &eps);
        let pm = pair_matrices(&room, &b, r, s, 64, &Visibility::default());
        let w = pm.wavelet.as_slice().unwrap();
        for (e, &tol) in eps.iter().enumerate() {
            assert_eq!(c.significant[e], significant_count(w, tol), "{}", b.name());
            assert_eq!(c.per_level[e].iter().sum::<usize>(), c.significant[e]);
        }
        assert_eq!(c.total, w.len());
        // Looser thresholds keep fewer.
        assert!(c.significant[0] <= c.significant[1] && c.significant[1] <= c.significant[2]);
    }
}

#[test]
fn fits_are_exact_on_power_laws() {
    let pts: Vec<(f64, f64)> = (6..=12)
        .map(|l| {
            let n = (1u64 << l) as f64;
            (n, 3.0 * n.powf(0.75))
        })
        .collect();
    assert!((fit_exponent(&pts, 512.0).unwrap() - 0.75).abs() < 1e-12);
    assert!((fit_exponent(&pts, 0.0).unwrap() - 0.75).abs() < 1e-12);
    let flat: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, 42.0)).collect();
    assert!(fit_exponent(&flat, 64.0).unwrap().abs() < 1e-15);
    assert_eq!(fit_exponent(&pts, 4096.0), None, "one point has no slope");
    // log n has an exponent that falls towards 0: below 0.5 from n = 512 on.
    let log: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.0.ln())).collect();
    let a = fit_exponent(&log, 512.0).unwrap();
    assert!(a > 0.0 && a < 0.5, "{a}");
}

/// The corner kernel adds a fixed number of significant coefficients per
/// level (log n growth); the parallel kernel's count stops growing.
#[test]
fn bottom_up_counts_grow_at_most_linearly_at_a_fixed_eps() {
    let room = load("flatland_scenes/room.json");
    let parallel = load("flatland_scenes/parallel.json");
    let (r, s) = corner(&room);
    let m2 = Basis::from_name("m2").unwrap();
    let ns = [64usize, 128, 256, 512];
    let corner_counts: Vec<_> = ns
        .iter()
        .map(|&n| bottom_up_counts(&room, &m2, r, s, n, &[1e-4]))
        .collect();
    let pts: Vec<(f64, f64)> = ns
        .iter()
        .zip(&corner_counts)
        .map(|(&n, c)| (n as f64, c.significant[0] as f64))
        .collect();
    let alpha = fit_exponent(&pts, 128.0).unwrap();
    assert!(alpha > 0.0 && alpha <= 1.0, "corner m2: α = {alpha}");
    // The finest level holds as many as the one above it: log n growth.
    let last = &corner_counts[3].per_level[0];
    let k = last.len();
    assert_eq!(last[k - 1], last[k - 2], "per level: {last:?}");
    let steps: Vec<usize> = pts.windows(2).map(|w| (w[1].1 - w[0].1) as usize).collect();
    assert!(
        steps.windows(2).all(|w| w[0] == w[1]),
        "equal steps per doubling: {steps:?}"
    );
    let par: Vec<usize> = ns
        .iter()
        .map(|&n| bottom_up_counts(&parallel, &m2, 0, 1, n, &[1e-4]).significant[0])
        .collect();
    assert!(
        par.windows(2).all(|w| w[0] == w[1]),
        "parallel stops growing: {par:?}"
    );
}

#[test]
fn top_down_links_grow_at_most_linearly_at_a_fixed_eps() {
    let room = load("flatland_scenes/room.json");
    let pair = corner(&room);
    for b in ["haar", "m2"] {
        let b = Basis::from_name(b).unwrap();
        let counts: Vec<_> = (6..=9u8)
            .map(|l| top_down_counts(&room, &b, 1e-4, l, pair).unwrap())
            .collect();
        for (what, pts) in [
            (
                "links",
                counts
                    .iter()
                    .enumerate()
                    .map(|(i, c)| ((64usize << i) as f64, c.links as f64))
                    .collect::<Vec<_>>(),
            ),
            (
                "leaves",
                counts
                    .iter()
                    .enumerate()
                    .map(|(i, c)| ((64usize << i) as f64, c.leaves as f64))
                    .collect(),
            ),
        ] {
            let a = fit_exponent(&pts, 128.0).unwrap();
            assert!(a > -0.1 && a <= 1.0, "{} {what}: α = {a}", b.name());
        }
        assert!(counts
            .iter()
            .all(|c| c.pair_links > 0 && c.pair_links <= c.links));
    }
}
