//! The non-standard 2D pyramid transform of a finest-level matrix (§5).
//!
//! PyramidUp: XformUp on every row of the current smooth block, then on
//! every column, then recurse on the φφ quarter. Rows index the receiver (s),
//! columns the source (t). After one step on a k×k block the quarters are
//!
//! ```text
//!   [ φφ  | φψ (kβ) ]
//!   [ ψφ (kγ) | ψψ (kα) ]
//! ```
//!
//! so the result is a tableau in the layout of pywt's `wavedec2`: φφ of the
//! root in the top-left M×M corner, and each level's three blocks around it.
//! The kernel transforms as [`CoeffKind::Dual`] on both indices (S on rows and
//! columns), whose coefficients are the primal Galerkin products ⟨f_a, K f_b⟩.

use ndarray::Array2;

use super::{CoeffKind, Filters};
use crate::basis::Basis;

fn check_square(a: &Array2<f64>, m: usize) -> usize {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "the non-standard transform needs a square matrix");
    assert!(
        n % m == 0 && (n / m).is_power_of_two(),
        "matrix size must be 2^L · M"
    );
    n
}

/// Non-standard 2D PyramidUp, in place.
pub fn nonstandard_up(basis: &Basis, kind: CoeffKind, a: &mut Array2<f64>) {
    let f = Filters::new(basis, kind);
    let m = basis.m();
    let n = check_square(a, m);
    let mut a_std = a.as_standard_layout().into_owned();
    let data = a_std.as_slice_mut().expect("standard layout");
    let mut scratch = vec![0.0; n * n];
    let mut size = n;
    while size > m {
        rows_up(&f, data, n, size);
        cols_up(&f, data, n, size, &mut scratch);
        size /= 2;
    }
    *a = a_std;
}

/// Non-standard 2D PyramidDown, in place: the inverse of [`nonstandard_up`].
pub fn nonstandard_down(basis: &Basis, kind: CoeffKind, a: &mut Array2<f64>) {
    let f = Filters::new(basis, kind);
    let m = basis.m();
    let n = check_square(a, m);
    let mut a_std = a.as_standard_layout().into_owned();
    let data = a_std.as_slice_mut().expect("standard layout");
    let mut scratch = vec![0.0; n * n];
    let mut size = 2 * m;
    while size <= n {
        cols_down(&f, data, n, size, &mut scratch);
        rows_down(&f, data, n, size);
        size *= 2;
    }
    *a = a_std;
}

/// XformUp along each of the first `size` rows, over columns `0..size`.
fn rows_up(f: &Filters, data: &mut [f64], stride: usize, size: usize) {
    let m = f.m;
    let half = size / 2;
    let mut tmp = vec![0.0; size];
    let mut out = vec![0.0; 2 * m];
    for r in 0..size {
        let row = &mut data[r * stride..r * stride + size];
        for j in 0..half / m {
            f.up_one(&row[2 * j * m..2 * (j + 1) * m], &mut out);
            tmp[j * m..(j + 1) * m].copy_from_slice(&out[..m]);
            tmp[half + j * m..half + (j + 1) * m].copy_from_slice(&out[m..]);
        }
        row.copy_from_slice(&tmp);
    }
}

/// XformDown along each of the first `size` rows, over columns `0..size`.
fn rows_down(f: &Filters, data: &mut [f64], stride: usize, size: usize) {
    let m = f.m;
    let half = size / 2;
    let mut tmp = vec![0.0; size];
    let mut inp = vec![0.0; 2 * m];
    for r in 0..size {
        let row = &mut data[r * stride..r * stride + size];
        for j in 0..half / m {
            inp[..m].copy_from_slice(&row[j * m..(j + 1) * m]);
            inp[m..].copy_from_slice(&row[half + j * m..half + (j + 1) * m]);
            f.down_one(&inp, &mut tmp[2 * j * m..2 * (j + 1) * m]);
        }
        row.copy_from_slice(&tmp);
    }
}

/// XformUp along each of the first `size` columns: whole rows combine, so the
/// inner loop runs over contiguous memory.
fn cols_up(f: &Filters, data: &mut [f64], stride: usize, size: usize, scratch: &mut [f64]) {
    let m = f.m;
    let half = size / 2;
    let w = 2 * m;
    for j in 0..half / m {
        for o in 0..w {
            let dest_row = if o < m { j * m + o } else { half + j * m + (o - m) };
            let dest = &mut scratch[dest_row * stride..dest_row * stride + size];
            dest.fill(0.0);
            for c in 0..w {
                let coef = f.up[o * w + c];
                if coef == 0.0 {
                    continue;
                }
                let src_row = 2 * j * m + c;
                let src = &data[src_row * stride..src_row * stride + size];
                dest.iter_mut().zip(src).for_each(|(d, s)| *d += coef * s);
            }
        }
    }
    for r in 0..size {
        data[r * stride..r * stride + size]
            .copy_from_slice(&scratch[r * stride..r * stride + size]);
    }
}

/// XformDown along each of the first `size` columns.
fn cols_down(f: &Filters, data: &mut [f64], stride: usize, size: usize, scratch: &mut [f64]) {
    let m = f.m;
    let half = size / 2;
    let w = 2 * m;
    for j in 0..half / m {
        for o in 0..w {
            let dest_row = 2 * j * m + o;
            let dest = &mut scratch[dest_row * stride..dest_row * stride + size];
            dest.fill(0.0);
            for c in 0..w {
                let coef = f.down[o * w + c];
                if coef == 0.0 {
                    continue;
                }
                let src_row = if c < m { j * m + c } else { half + j * m + (c - m) };
                let src = &data[src_row * stride..src_row * stride + size];
                dest.iter_mut().zip(src).for_each(|(d, s)| *d += coef * s);
            }
        }
    }
    for r in 0..size {
        data[r * stride..r * stride + size]
            .copy_from_slice(&scratch[r * stride..r * stride + size]);
    }
}

/// The number of coefficients with `|c| > eps · max|c|`.
pub fn significant_count(a: &[f64], eps: f64) -> usize {
    let max = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().filter(|x| x.abs() > eps * max).count()
}

/// Zeroes every coefficient with `|c| ≤ eps · max|c|`; returns how many remain.
pub fn threshold(a: &mut [f64], eps: f64) -> usize {
    let max = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut kept = 0;
    for x in a.iter_mut() {
        if x.abs() > eps * max {
            kept += 1;
        } else {
            *x = 0.0;
        }
    }
    kept
}
