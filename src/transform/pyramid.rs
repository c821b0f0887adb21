//! One-dimensional pyramid transforms (§4, §6.1).
//!
//! A level-i vector holds 2^i nodes × M coefficients, node-major. XformUp maps
//! level i to level i − 1's smooth and detail vectors; PyramidUp repeats it on
//! the smooth half and returns the tableau `[φ_0 | ψ_0 | ψ_1 | … | ψ_{L−1}]`
//! (ψ_i has 2^i · M entries). Pull keeps the smooth coefficients of every
//! level as well (§6.1); Push adds every level's contribution back down.

use super::{CoeffKind, Filters};
use crate::basis::Basis;

/// XformUp: one level of analysis. `v.len()` must be a multiple of 2M.
pub fn xform_up(f: &Filters, v: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let m = f.m;
    let parents = v.len() / (2 * m);
    let mut smooth = vec![0.0; parents * m];
    let mut detail = vec![0.0; parents * m];
    let mut out = vec![0.0; 2 * m];
    for j in 0..parents {
        f.up_one(&v[2 * j * m..2 * (j + 1) * m], &mut out);
        smooth[j * m..(j + 1) * m].copy_from_slice(&out[..m]);
        detail[j * m..(j + 1) * m].copy_from_slice(&out[m..]);
    }
    (smooth, detail)
}

/// XformDown: one level of synthesis, the inverse of [`xform_up`].
pub fn xform_down(f: &Filters, smooth: &[f64], detail: &[f64]) -> Vec<f64> {
    let m = f.m;
    let parents = smooth.len() / m;
    let mut v = vec![0.0; 2 * parents * m];
    let mut inp = vec![0.0; 2 * m];
    for j in 0..parents {
        inp[..m].copy_from_slice(&smooth[j * m..(j + 1) * m]);
        inp[m..].copy_from_slice(&detail[j * m..(j + 1) * m]);
        f.down_one(&inp, &mut v[2 * j * m..2 * (j + 1) * m]);
    }
    v
}

/// Number of levels L of a finest vector of `len = 2^L · M` entries, if valid.
pub fn levels_of(len: usize, m: usize) -> Option<u32> {
    if m == 0 || !len.is_multiple_of(m) || !(len / m).is_power_of_two() {
        return None;
    }
    Some((len / m).trailing_zeros())
}

/// PyramidUp: the tableau `[φ_0 | ψ_0 | ψ_1 | … | ψ_{L−1}]` of a finest vector.
pub fn pyramid_up(basis: &Basis, kind: CoeffKind, finest: &[f64]) -> Vec<f64> {
    let f = Filters::new(basis, kind);
    let m = basis.m();
    let l = levels_of(finest.len(), m).expect("length must be 2^L · M");
    let mut out = vec![0.0; finest.len()];
    let mut smooth = finest.to_vec();
    for i in (1..=l).rev() {
        let (s, d) = xform_up(&f, &smooth);
        let half = (1usize << (i - 1)) * m;
        out[half..2 * half].copy_from_slice(&d);
        smooth = s;
    }
    out[..m].copy_from_slice(&smooth);
    out
}

/// PyramidDown: the inverse of [`pyramid_up`].
pub fn pyramid_down(basis: &Basis, kind: CoeffKind, tableau: &[f64]) -> Vec<f64> {
    let f = Filters::new(basis, kind);
    let m = basis.m();
    let l = levels_of(tableau.len(), m).expect("length must be 2^L · M");
    let mut smooth = tableau[..m].to_vec();
    for i in 0..l {
        let half = (1usize << i) * m;
        smooth = xform_down(&f, &smooth, &tableau[half..2 * half]);
    }
    smooth
}

/// The smooth coefficients of every level 0..=L and the details of levels 0..L.
#[derive(Debug, Clone, PartialEq)]
pub struct Pyramid {
    /// `phi[i]`: 2^i · M smooth coefficients of level i.
    pub phi: Vec<Vec<f64>>,
    /// `psi[i]`: 2^i · M detail coefficients of level i (i < L).
    pub psi: Vec<Vec<f64>>,
}

impl Pyramid {
    /// A pyramid of zeros with L levels.
    pub fn zeros(levels: u32, m: usize) -> Pyramid {
        Pyramid {
            phi: (0..=levels).map(|i| vec![0.0; (1 << i) * m]).collect(),
            psi: (0..levels).map(|i| vec![0.0; (1 << i) * m]).collect(),
        }
    }

    pub fn levels(&self) -> u32 {
        self.psi.len() as u32
    }
}

/// Pull (§6.1): like PyramidUp, but keeps the φ and ψ coefficients of every level.
pub fn pull(f: &Filters, finest: &[f64]) -> Pyramid {
    let l = levels_of(finest.len(), f.m).expect("length must be 2^L · M");
    let mut phi = vec![Vec::new(); l as usize + 1];
    let mut psi = vec![Vec::new(); l as usize];
    phi[l as usize] = finest.to_vec();
    for i in (0..l as usize).rev() {
        let (s, d) = xform_up(f, &phi[i + 1]);
        phi[i] = s;
        psi[i] = d;
    }
    Pyramid { phi, psi }
}

/// Push (§6.1): `φ_{i+1} += XformDown(φ_i, ψ_i)` from the root down; returns
/// the finest-level coefficients.
pub fn push(f: &Filters, mut p: Pyramid) -> Vec<f64> {
    let l = p.levels() as usize;
    for i in 0..l {
        let down = xform_down(f, &p.phi[i], &p.psi[i]);
        p.phi[i + 1]
            .iter_mut()
            .zip(&down)
            .for_each(|(a, b)| *a += b);
    }
    p.phi.pop().unwrap_or_default()
}
