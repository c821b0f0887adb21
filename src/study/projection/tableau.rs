//! The non-standard tableau W of a pair's matrix: where each entry lives
//! (its support square and kind), the entries a set of links spans, the
//! transform and its inverse, best-N truncation and the relative error.

use ndarray::Array2;

use crate::basis::Basis;
use crate::hierarchy::refine::Link;
use crate::transform::{nonstandard_down_slice, nonstandard_up_slice, CoeffKind};

/// The kind of a non-standard tableau entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// The root's φφ.
    PhiPhi,
    /// ψ(s) ψ(t): the paper's α.
    PsiPsi,
    /// φ(s) ψ(t): β.
    PhiPsi,
    /// ψ(s) φ(t): γ.
    PsiPhi,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::PhiPhi => "phiphi",
            Kind::PsiPsi => "psipsi",
            Kind::PhiPsi => "phipsi",
            Kind::PsiPhi => "psiphi",
        }
    }
}

/// The support of a tableau entry: the node pair (s node, t node) of one
/// level, whose square `[s/2^level, (s+1)/2^level] × [t/2^level, …]` it lives on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Support {
    pub level: u32,
    pub s: u64,
    pub t: u64,
    pub kind: Kind,
}

impl Support {
    /// (s0, s1, t0, t1) in the unit square.
    pub fn square(&self) -> (f64, f64, f64, f64) {
        let w = 1.0 / (1u64 << self.level) as f64;
        (
            self.s as f64 * w,
            (self.s + 1) as f64 * w,
            self.t as f64 * w,
            (self.t + 1) as f64 * w,
        )
    }
}

/// The level of a tableau row or column `x` (None for the root's φ) and its node.
fn index_level(x: usize, m: usize) -> Option<u32> {
    let node = x / m;
    (node >= 1).then(|| usize::BITS - 1 - node.leading_zeros())
}

/// Where tableau entry (r, c) lives. The tableau is [`nonstandard_up`]'s
/// layout: level λ's ψ rows are `[2^λ M, 2^{λ+1} M)`; with ψ columns of the
/// same level they are ψψ, with columns below `2^λ M` (the level's φ) ψφ.
///
/// [`nonstandard_up`]: crate::transform::nonstandard_up
pub fn support_of(r: usize, c: usize, m: usize) -> Support {
    let (lr, lc) = (index_level(r, m), index_level(c, m));
    let level = lr.max(lc);
    let Some(lv) = level else {
        return Support {
            level: 0,
            s: 0,
            t: 0,
            kind: Kind::PhiPhi,
        };
    };
    let node = |x: usize, l: Option<u32>| -> u64 {
        let k = (x / m) as u64;
        if l == Some(lv) {
            k - (1u64 << lv)
        } else {
            k
        }
    };
    let kind = match (lr == level, lc == level) {
        (true, true) => Kind::PsiPsi,
        (true, false) => Kind::PsiPhi,
        _ => Kind::PhiPsi,
    };
    Support {
        level: lv,
        s: node(r, lr),
        t: node(c, lc),
        kind,
    }
}

/// The tableau entries (row-major, side n·M) spanned by a set of links: the
/// root's φφ and the φψ, ψφ and ψψ blocks of every strict ancestor pair of a
/// link. For a complete set of equal-level links their number is links·M².
///
/// Panics if a link pairs nodes of different levels or lies below log₂ n.
pub fn span_mask(links: &[Link], n: usize, m: usize) -> Vec<bool> {
    let side = n * m;
    let mut mask = vec![false; side * side];
    let mut internal = std::collections::BTreeSet::new();
    for l in links {
        assert_eq!(
            l.recv.level, l.src.level,
            "span_mask needs --split both links (equal levels)"
        );
        assert!(1usize << l.recv.level <= n, "link below the finest level");
        let lv = l.recv.level as u32;
        for up in 1..=lv {
            internal.insert((lv - up, l.recv.index >> up, l.src.index >> up));
        }
    }
    let mut set = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| {
        for r in rows {
            mask[r * side + cols.start..r * side + cols.end].fill(true);
        }
    };
    set(0..m, 0..m);
    for (lv, a, b) in internal {
        let off = (1usize << lv) * m;
        let (a, b) = (a as usize * m, b as usize * m);
        set(off + a..off + a + m, off + b..off + b + m);
        set(a..a + m, off + b..off + b + m);
        set(off + a..off + a + m, b..b + m);
    }
    mask
}

/// The non-standard transform W of K (S on both indices, [`CoeffKind::Dual`]).
pub fn tableau(basis: &Basis, k: &Array2<f64>) -> Array2<f64> {
    transformed(k, |data, side| {
        nonstandard_up_slice(basis, CoeffKind::Dual, data, side)
    })
}

/// The inverse of [`tableau`].
pub fn from_tableau(basis: &Basis, w: &Array2<f64>) -> Array2<f64> {
    transformed(w, |data, side| {
        nonstandard_down_slice(basis, CoeffKind::Dual, data, side)
    })
}

/// A standard-layout copy of the square matrix `a`, transformed in place
/// by `f(entries, side)`.
fn transformed(a: &Array2<f64>, f: impl FnOnce(&mut [f64], usize)) -> Array2<f64> {
    let mut out = a.as_standard_layout().into_owned();
    let side = out.nrows();
    f(out.as_slice_mut().expect("standard"), side);
    out
}

/// Indices of `w` by decreasing |w| (ties: lower index first).
pub fn order_by_magnitude(w: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..w.len()).collect();
    order.sort_by(|&i, &j| w[j].abs().total_cmp(&w[i].abs()).then(i.cmp(&j)));
    order
}

/// `w` with only its first `keep` entries in `order` left.
pub fn keep_first(w: &Array2<f64>, order: &[usize], keep: usize) -> Array2<f64> {
    let src = w.as_slice().expect("standard layout");
    let mut out = Array2::<f64>::zeros(w.raw_dim());
    let dst = out.as_slice_mut().expect("standard layout");
    for &i in order.iter().take(keep) {
        dst[i] = src[i];
    }
    out
}

/// ‖K − K̂‖_F / ‖K‖_F.
pub fn relative_frobenius(k: &Array2<f64>, k_hat: &Array2<f64>) -> f64 {
    let (mut d2, mut k2) = (0.0, 0.0);
    for (a, b) in k.iter().zip(k_hat.iter()) {
        d2 += (a - b) * (a - b);
        k2 += a * a;
    }
    (d2 / k2).sqrt()
}
