//! push ∘ gather ∘ pull against the dense operator, for every basis.

use ndarray::Array2;
use wavrad::basis::Basis;
use wavrad::hierarchy::{DenseOperator, Operator};
use wavrad::transform::BottomUpOperator;

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Surface-pair blocks `(receiver, source, K_pq)` and the assembled matrix.
type System = (Vec<(usize, usize, Array2<f64>)>, Array2<f64>);

/// Random blocks between 3 surfaces (the diagonal empty, as in radiosity).
fn random_system(basis: &Basis, levels: u32, seed: u64) -> System {
    let n = basis.m() << levels;
    let s = 3;
    let mut r = lcg(seed);
    let mut blocks = Vec::new();
    let mut dense = Array2::zeros((s * n, s * n));
    for p in 0..s {
        for q in 0..s {
            if p == q {
                continue;
            }
            let k = Array2::from_shape_fn((n, n), |_| r());
            dense
                .slice_mut(ndarray::s![p * n..(p + 1) * n, q * n..(q + 1) * n])
                .assign(&k);
            blocks.push((p, q, k));
        }
    }
    (blocks, dense)
}

#[test]
fn bottom_up_unthresholded_equals_dense_for_every_basis() {
    for basis in Basis::all() {
        for levels in [0u32, 1, 3, 4] {
            let (blocks, dense) = random_system(&basis, levels, 42 + levels as u64);
            let n = basis.m() << levels;
            let bu = BottomUpOperator::new(&basis, levels, 3, blocks, 0.0);
            let d = DenseOperator {
                matrix: dense,
                blocks: (0..3).map(|s| s * n..(s + 1) * n).collect(),
            };
            let mut r = lcg(7);
            let x: Vec<f64> = (0..3 * n).map(|_| r()).collect();
            let (mut y0, mut y1) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
            d.apply(&x, &mut y0);
            bu.apply(&x, &mut y1);
            let err = y0
                .iter()
                .zip(&y1)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-11, "{} L={levels}: {err}", basis.name());
            // The block interface agrees with the whole.
            let mut yb = vec![0.0; n];
            bu.apply_block(1, &x, &mut yb);
            let err_b = yb
                .iter()
                .zip(&y1[n..2 * n])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err_b < 1e-13);
            assert_eq!(bu.retained, bu.total, "eps = 0 keeps every nonzero");
        }
    }
}

#[test]
fn thresholding_drops_coefficients_and_bounds_the_error() {
    // Haar, so that point samples of a smooth kernel are (scaled) Galerkin
    // coefficients; most wavelet coefficients are then small.
    let basis = Basis::from_name("haar").unwrap();
    let levels = 5;
    let n = basis.m() << levels;
    let k = Array2::from_shape_fn((n, n), |(i, j)| {
        let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
        1.0 / (1.0 + (s - t).powi(2))
    });
    let blocks = vec![(0, 1, k.clone()), (1, 0, k)];
    let full = BottomUpOperator::new(&basis, levels, 2, blocks.clone(), 0.0);
    let thin = BottomUpOperator::new(&basis, levels, 2, blocks, 1e-3);
    assert!(
        thin.retained < full.retained / 2,
        "{} of {}",
        thin.retained,
        full.retained
    );
    let x = vec![1.0; 2 * n];
    let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    full.apply(&x, &mut a);
    thin.apply(&x, &mut b);
    let rel = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).sum::<f64>()
        / a.iter().map(|p| p.abs()).sum::<f64>();
    assert!(rel < 1e-2 && rel > 0.0, "relative change {rel}");
}
