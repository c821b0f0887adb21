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
use crate::basis::{Basis, MAX_M};

fn check_square(a: &Array2<f64>, m: usize) -> usize {
    let n = a.nrows();
    assert_eq!(
        n,
        a.ncols(),
        "the non-standard transform needs a square matrix"
    );
    assert!(
        n.is_multiple_of(m) && (n / m).is_power_of_two(),
        "matrix size must be 2^L · M"
    );
    n
}

/// Non-standard 2D PyramidUp, in place.
///
/// Each level is one streaming pass over groups of 2M rows (one parent's
/// children): XformUp along each row of the group, then the group's 2M rows
/// combine into M smooth rows (written in place, above the group) and M
/// detail rows (staged, then copied into the lower half). Rows stay in cache
/// between the two directions.
pub fn nonstandard_up(basis: &Basis, kind: CoeffKind, a: &mut Array2<f64>) {
    let n = check_square(a, basis.m());
    match a.as_slice_mut() {
        Some(data) => nonstandard_up_slice(basis, kind, data, n),
        None => {
            let mut a_std = a.as_standard_layout().into_owned();
            let data = a_std.as_slice_mut().expect("standard layout");
            nonstandard_up_slice(basis, kind, data, n);
            *a = a_std;
        }
    }
}

/// [`nonstandard_up`] of a row-major `side × side` matrix held in `data`,
/// in place: the only scratch is half a matrix (the detail rows of the
/// first level), so an (n·M)² matrix peaks at 1.5× its own size.
///
/// Panics unless `data.len() = side²` and `side = 2^L · M`.
pub fn nonstandard_up_slice(basis: &Basis, kind: CoeffKind, data: &mut [f64], side: usize) {
    let f = Filters::new(basis, kind);
    let m = basis.m();
    check_side(data, side, m);
    let n = side;
    let mut size = n;
    let mut group = vec![0.0; 2 * m * n];
    let mut detail = vec![0.0; n / 2 * n];
    while size > m {
        level_up(&f, data, n, size, &mut group, &mut detail);
        size /= 2;
    }
}

/// Non-standard 2D PyramidDown, in place: the inverse of [`nonstandard_up`].
pub fn nonstandard_down(basis: &Basis, kind: CoeffKind, a: &mut Array2<f64>) {
    let n = check_square(a, basis.m());
    match a.as_slice_mut() {
        Some(data) => nonstandard_down_slice(basis, kind, data, n),
        None => {
            let mut a_std = a.as_standard_layout().into_owned();
            let data = a_std.as_slice_mut().expect("standard layout");
            nonstandard_down_slice(basis, kind, data, n);
            *a = a_std;
        }
    }
}

/// [`nonstandard_down`] of a row-major `side × side` matrix held in `data`,
/// in place (the inverse of [`nonstandard_up_slice`]).
pub fn nonstandard_down_slice(basis: &Basis, kind: CoeffKind, data: &mut [f64], side: usize) {
    let f = Filters::new(basis, kind);
    let m = basis.m();
    check_side(data, side, m);
    let n = side;
    let mut group = vec![0.0; 2 * m * n];
    let mut detail = vec![0.0; n / 2 * n];
    let mut tmp = vec![0.0; n];
    let mut size = 2 * m;
    while size <= n {
        level_down(&f, data, n, size, &mut group, &mut detail, &mut tmp);
        size *= 2;
    }
}

fn check_side(data: &[f64], side: usize, m: usize) {
    assert_eq!(data.len(), side * side, "data must hold side² entries");
    assert!(
        side.is_multiple_of(m) && (side / m).is_power_of_two(),
        "matrix size must be 2^L · M"
    );
}

/// XformUp of `src` into `dst` (same length): `dst = [smooth | detail]`.
#[inline]
fn row_up(f: &Filters, src: &[f64], dst: &mut [f64]) {
    let m = f.m;
    let size = src.len();
    let half = size / 2;
    if m == 1 {
        let (a, b, c, d) = (f.up[0], f.up[1], f.up[2], f.up[3]);
        let (lo, hi) = dst.split_at_mut(half);
        for ((pair, l), h) in src.chunks_exact(2).zip(lo.iter_mut()).zip(hi.iter_mut()) {
            let (x, y) = (pair[0], pair[1]);
            *l = a * x + b * y;
            *h = c * x + d * y;
        }
    } else {
        let w = 2 * m;
        for j in 0..half / m {
            let x = &src[j * w..(j + 1) * w];
            for o in 0..w {
                let r = &f.up[o * w..(o + 1) * w];
                let v: f64 = r.iter().zip(x).map(|(p, q)| p * q).sum();
                let at = if o < m {
                    j * m + o
                } else {
                    half + j * m + o - m
                };
                dst[at] = v;
            }
        }
    }
}

/// XformDown along one row prefix of length `size`, the inverse of [`row_up`].
#[inline]
fn row_down(f: &Filters, row: &mut [f64], tmp: &mut [f64]) {
    let m = f.m;
    let size = row.len();
    let half = size / 2;
    let w = 2 * m;
    let mut inp = [0.0; 2 * MAX_M];
    for j in 0..half / m {
        inp[..m].copy_from_slice(&row[j * m..(j + 1) * m]);
        inp[m..w].copy_from_slice(&row[half + j * m..half + (j + 1) * m]);
        for o in 0..w {
            let r = &f.down[o * w..(o + 1) * w];
            tmp[j * w + o] = r.iter().zip(&inp[..w]).map(|(p, q)| p * q).sum();
        }
    }
    row.copy_from_slice(&tmp[..size]);
}

/// `dst = Σ_c coef[c] · rows[c]` over contiguous rows.
#[inline]
fn combine(dst: &mut [f64], coefs: &[f64], rows: &[f64], stride: usize) {
    dst.fill(0.0);
    for (c, &k) in coefs.iter().enumerate() {
        if k != 0.0 {
            let src = &rows[c * stride..c * stride + dst.len()];
            dst.iter_mut().zip(src).for_each(|(d, s)| *d += k * s);
        }
    }
}

fn level_up(
    f: &Filters,
    data: &mut [f64],
    stride: usize,
    size: usize,
    group: &mut [f64],
    detail: &mut [f64],
) {
    let m = f.m;
    let w = 2 * m;
    let half = size / 2;
    for j in 0..half / m {
        for c in 0..w {
            let r = j * w + c;
            row_up(
                f,
                &data[r * stride..r * stride + size],
                &mut group[c * size..(c + 1) * size],
            );
        }
        for o in 0..w {
            let coefs = &f.up[o * w..(o + 1) * w];
            if o < m {
                let r = j * m + o;
                combine(&mut data[r * stride..r * stride + size], coefs, group, size);
            } else {
                let r = j * m + o - m;
                combine(&mut detail[r * size..(r + 1) * size], coefs, group, size);
            }
        }
    }
    for r in 0..half {
        data[(half + r) * stride..(half + r) * stride + size]
            .copy_from_slice(&detail[r * size..(r + 1) * size]);
    }
}

fn level_down(
    f: &Filters,
    data: &mut [f64],
    stride: usize,
    size: usize,
    group: &mut [f64],
    detail: &mut [f64],
    tmp: &mut [f64],
) {
    let m = f.m;
    let w = 2 * m;
    let half = size / 2;
    for r in 0..half {
        detail[r * size..(r + 1) * size]
            .copy_from_slice(&data[(half + r) * stride..(half + r) * stride + size]);
    }
    let mut parent = vec![0.0; w * size];
    for j in (0..half / m).rev() {
        for k in 0..m {
            let r = j * m + k;
            parent[k * size..(k + 1) * size].copy_from_slice(&data[r * stride..r * stride + size]);
            parent[(m + k) * size..(m + k + 1) * size]
                .copy_from_slice(&detail[r * size..(r + 1) * size]);
        }
        for o in 0..w {
            let coefs = &f.down[o * w..(o + 1) * w];
            combine(&mut group[o * size..(o + 1) * size], coefs, &parent, size);
            row_down(f, &mut group[o * size..(o + 1) * size], tmp);
            let r = j * w + o;
            data[r * stride..r * stride + size].copy_from_slice(&group[o * size..(o + 1) * size]);
        }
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
