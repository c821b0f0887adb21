//! The two comparisons of the study: relative kernel errors of top-down
//! and bottom-up against the number of coefficients ([`error_study`]), and
//! the link squares against the kept supports at one count ([`panels`]).

use crate::basis::Basis;
use crate::flatland::Scene;
use crate::hierarchy::{Domain, Interval};

use super::pair::{default_visibility, link_mean, links_to_finest, pair_kernel, pair_links};
use super::tableau::{
    from_tableau, keep_first, order_by_magnitude, relative_frobenius, support_of, tableau, Kind,
    Support,
};

/// Which method a point of the error study comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    TopDown,
    BottomUp,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::TopDown => "top-down",
            Method::BottomUp => "bottom-up",
        }
    }
}

/// One point of the error study.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorPoint {
    pub basis: String,
    pub method: Method,
    /// The top-down eps (for bottom-up: the eps of the top-down point whose
    /// count it matches, if any).
    pub eps: Option<f64>,
    /// Links of the pair (top-down) or of the matched top-down point.
    pub links: Option<usize>,
    /// Retained coefficients: links·M² (top-down) or N (bottom-up).
    pub coefficients: usize,
    /// ‖K − K̂‖_F / ‖K‖_F.
    pub error: f64,
}

/// What [`error_study`] measures.
#[derive(Debug, Clone)]
pub struct ErrorConfig {
    pub basis: Basis,
    /// Elements per segment (a power of two); top-down runs at L = log₂ n.
    pub n: usize,
    /// The top-down eps sweep.
    pub eps: Vec<f64>,
    pub recv: usize,
    pub src: usize,
}

/// Relative kernel errors of one basis: top-down at each eps, bottom-up at
/// each top-down count (matched) and at counts M²·⌈2^{k/2}⌉ up to the whole
/// tableau.
pub fn error_study(
    scene: &Scene,
    cfg: &ErrorConfig,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<Vec<ErrorPoint>> {
    let basis = &cfg.basis;
    let m = basis.m();
    let level = cfg.n.trailing_zeros() as u8;
    let k = pair_kernel(
        scene,
        basis,
        cfg.recv,
        cfg.src,
        cfg.n,
        &default_visibility(),
    );
    let w = tableau(basis, &k);
    let order = order_by_magnitude(w.as_slice().expect("standard"));
    let bottom_up =
        |keep: usize| relative_frobenius(&k, &from_tableau(basis, &keep_first(&w, &order, keep)));
    let name = basis.name().to_string();
    let mut out = Vec::new();
    for &eps in &cfg.eps {
        progress(format!("{name}: top-down eps = {eps:e}"));
        let pl = pair_links(scene, basis, eps, level, cfg.recv, cfg.src)?;
        let k_hat = links_to_finest(basis, &pl.links, cfg.n);
        let count = pl.links.len() * m * m;
        out.push(ErrorPoint {
            basis: name.clone(),
            method: Method::TopDown,
            eps: Some(eps),
            links: Some(pl.links.len()),
            coefficients: count,
            error: relative_frobenius(&k, &k_hat),
        });
        out.push(ErrorPoint {
            basis: name.clone(),
            method: Method::BottomUp,
            eps: Some(eps),
            links: Some(pl.links.len()),
            coefficients: count,
            error: bottom_up(count),
        });
    }
    let total = w.len();
    let mut kk = 0u32;
    loop {
        let keep = (m * m * (2f64.powf(kk as f64 / 2.0)).ceil() as usize).min(total);
        if out
            .iter()
            .all(|p| p.method != Method::BottomUp || p.coefficients != keep || p.eps.is_some())
        {
            out.push(ErrorPoint {
                basis: name.clone(),
                method: Method::BottomUp,
                eps: None,
                links: None,
                coefficients: keep,
                error: bottom_up(keep),
            });
        }
        if keep == total {
            break;
        }
        kk += 1;
    }
    Ok(out)
}

/// A link of the top-down panel: its square and the mean of k over it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkSquare {
    pub level: u32,
    pub s0: f64,
    pub s1: f64,
    pub t0: f64,
    pub t1: f64,
    pub mean: f64,
}

/// A support of the bottom-up panel: its square, the kept coefficients on
/// it and the largest |c| among them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportSquare {
    pub level: u32,
    pub s0: f64,
    pub s1: f64,
    pub t0: f64,
    pub t1: f64,
    pub kept: usize,
    pub max_abs: f64,
}

/// The two panels of one pair at n elements per segment.
#[derive(Debug, Clone)]
pub struct Panels {
    pub basis: String,
    pub n: usize,
    pub eps: f64,
    pub links: Vec<LinkSquare>,
    /// Coefficients the bottom-up panel keeps: links·M².
    pub kept: usize,
    /// The smallest kept |c| over max|c|: the relative threshold that keeps them.
    pub threshold: f64,
    pub supports: Vec<SupportSquare>,
    /// ‖K − K̂‖_F/‖K‖_F of the links and of the kept coefficients.
    pub top_down_error: f64,
    pub bottom_up_error: f64,
}

/// Top-down links at `eps` and the same number of bottom-up coefficients.
pub fn panels(
    scene: &Scene,
    basis: &Basis,
    n: usize,
    eps: f64,
    recv: usize,
    src: usize,
) -> anyhow::Result<Panels> {
    let m = basis.m();
    let level = n.trailing_zeros() as u8;
    let pl = pair_links(scene, basis, eps, level, recv, src)?;
    let mut links: Vec<LinkSquare> = pl
        .links
        .iter()
        .map(|l| {
            let (a, w) = <Interval as Domain>::param_box(l.recv);
            let (b, v) = <Interval as Domain>::param_box(l.src);
            LinkSquare {
                level: l.recv.level as u32,
                s0: a[0],
                s1: a[0] + w,
                t0: b[0],
                t1: b[0] + v,
                mean: link_mean(basis, l),
            }
        })
        .collect();
    links.sort_by(|a, b| {
        (a.level, a.s0, a.t0)
            .partial_cmp(&(b.level, b.s0, b.t0))
            .expect("finite")
    });
    let k = pair_kernel(scene, basis, recv, src, n, &default_visibility());
    let w = tableau(basis, &k);
    let data = w.as_slice().expect("standard");
    let order = order_by_magnitude(data);
    let kept = (pl.links.len() * m * m).min(data.len());
    let side = n * m;
    let max = data[order[0]].abs();
    let threshold = if kept == 0 {
        1.0
    } else {
        data[order[kept - 1]].abs() / max
    };
    let mut by_support: std::collections::BTreeMap<(u32, u64, u64), (usize, f64)> =
        Default::default();
    for &i in order.iter().take(kept) {
        let s = support_of(i / side, i % side, m);
        let e = by_support.entry((s.level, s.s, s.t)).or_insert((0, 0.0));
        e.0 += 1;
        e.1 = e.1.max(data[i].abs());
    }
    let supports = by_support
        .into_iter()
        .map(|((level, s, t), (count, max_abs))| {
            let sq = Support {
                level,
                s,
                t,
                kind: Kind::PsiPsi,
            }
            .square();
            SupportSquare {
                level,
                s0: sq.0,
                s1: sq.1,
                t0: sq.2,
                t1: sq.3,
                kept: count,
                max_abs,
            }
        })
        .collect();
    let top_down_error = relative_frobenius(&k, &links_to_finest(basis, &pl.links, n));
    let bottom_up_error =
        relative_frobenius(&k, &from_tableau(basis, &keep_first(&w, &order, kept)));
    Ok(Panels {
        basis: basis.name().to_string(),
        n,
        eps,
        links,
        kept,
        threshold,
        supports,
        top_down_error,
        bottom_up_error,
    })
}
