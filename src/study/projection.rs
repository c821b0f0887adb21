//! Bottom-up against top-down projection of one kernel matrix (§6.1 against
//! §6.2), measured on the finest-level Galerkin matrix of one segment pair.
//!
//! **The matrix.** For receiver segment r and source segment q cut into n
//! elements each, `K = ρ_r · dense_galerkin(r, q)`: the (n·M)² Galerkin
//! matrix `K_ij = ⟨φ_i, k φ_j⟩` of the parameter-space kernel
//! `k(s, t) = ρ_r G(x(s), y(t)) V L_q` (DESIGN: the source Jacobian and the
//! receiver's reflectance are in). Rows are the receiver (s), element-major.
//! A top-down [`Link`] stores exactly this for its node pair:
//! `link.k[a·M + b] = ρ_p ⟨φ_{p,a}, G V L_q φ_{q,b}⟩ = ⟨φ_{p,a}, k φ_{q,b}⟩`,
//! a the receiver's function and b the source's, so links and K share one
//! convention (checked at eps = 0, where every link is an entry of K).
//!
//! **Top-down K̂.** Each link's M×M block is pushed to the finest level with
//! the dual synthesis of inner products (`pyramid_down`, [`CoeffKind::Dual`],
//! Dᵀ per level), on both indices: `K̂ = Pₚᵀ k P_q` on the link's block. This
//! is the finest-level matrix of the top-down operator (push ∘ gather ∘ pull).
//!
//! **Bottom-up K̂.** The non-standard PyramidUp W of K; keep the N entries of
//! largest |W| and PyramidDown.
//!
//! **Why bottom-up wins at equal N (orthonormal bases).** With `--split
//! both` a pair's links are node pairs of equal level, and a complete set of
//! them tiles the (s, t) square with dyadic squares: the leaves of a
//! quadtree. The piecewise polynomials (degree < M per axis) on those leaves
//! are spanned exactly by the root's φφ and, for each internal node, its
//! φψ, ψφ and ψψ functions: M² + 3M²·(internal nodes) = M²·(leaves), since a
//! quadtree with ℓ leaves has (ℓ − 1)/3 internal nodes. Each tableau entry of
//! W on that set ([`span_mask`]) is an exact Galerkin product computed from
//! the children's φφ, so the tableau of the top-down K̂ is W on the mask and
//! 0 elsewhere, for every basis. For an orthonormal basis (Haar, M_M) the
//! transform is orthogonal: K̂ is the orthogonal projection of K onto the
//! span of N = links·M² tableau functions, and ‖K − K̂‖_F² is the sum of the
//! W² outside the mask. Keeping the N largest |W| minimises that sum over
//! all sets of N: bottom-up ≤ top-down at equal N. Flatlets (F_M, M > 1) are
//! not orthonormal, so there the inequality is only measured.

use ndarray::Array2;

use crate::basis::Basis;
use crate::flatland::{dense_galerkin, phi_means, solve_scene, Options, Scene, Visibility};
use crate::hierarchy::refine::Link;
use crate::hierarchy::{Domain, Interval, Split};
use crate::transform::{nonstandard_down_slice, nonstandard_up_slice, pyramid_down, CoeffKind};

/// The corner pair of `flatland_scenes/room.json`: the floor (the room's
/// bottom wall) receives from the right wall; they meet at s = 1, t = 0.
pub const CORNER_PAIR: (&str, &str) = ("floor", "right");

/// The index of the segment named `name`.
pub fn segment_index(scene: &Scene, name: &str) -> Option<usize> {
    scene.segments.iter().position(|s| s.name == name)
}

/// The visibility estimator of a default solve (16 rays, seed 0), shared by
/// K and the links so that both see the same fractions.
pub fn default_visibility() -> Visibility {
    let c = Options::new(Basis::from_name("haar").expect("haar exists"));
    Visibility::new(c.rays, c.seed)
}

/// `K = ρ_recv · dense_galerkin(recv, src)` at n elements per segment.
pub fn pair_kernel(
    scene: &Scene,
    basis: &Basis,
    recv: usize,
    src: usize,
    n: usize,
    vis: &Visibility,
) -> Array2<f64> {
    let rho = scene.segments[recv].reflectance.max();
    let mut k = dense_galerkin(scene, basis, recv, src, n, vis).matrix;
    k.mapv_inplace(|x| x * rho);
    k
}

/// The top-down links of one pair, from a solve of the whole scene.
#[derive(Debug, Clone)]
pub struct PairLinks {
    pub links: Vec<Link>,
    /// Links and leaves of the whole scene.
    pub scene_links: u64,
    pub leaves: u64,
}

/// Solves `scene` top-down (`--split both`, default oracle, rays and seed)
/// at `eps` and finest level `level`, and returns the links of (recv, src).
pub fn pair_links(
    scene: &Scene,
    basis: &Basis,
    eps: f64,
    level: u8,
    recv: usize,
    src: usize,
) -> anyhow::Result<PairLinks> {
    let mut c = Options::new(basis.clone());
    c.eps = eps;
    c.max_level = level;
    c.split = Split::Both;
    let r = solve_scene(scene, &c, u128::MAX)?;
    let links = r
        .links
        .into_iter()
        .filter(|l| l.recv.surface() == recv && l.src.surface() == src)
        .collect();
    Ok(PairLinks {
        links,
        scene_links: r.counters.links,
        leaves: r.counters.leaves,
    })
}

/// The finest-level coefficients of the unit smooth function `a` of a node
/// `levels` above the finest level, pushed down with the dual synthesis.
fn push_vectors(basis: &Basis, levels: u32) -> Vec<Vec<f64>> {
    let m = basis.m();
    let len = (1usize << levels) * m;
    (0..m)
        .map(|a| {
            let mut t = vec![0.0; len];
            t[a] = 1.0;
            pyramid_down(basis, CoeffKind::Dual, &t)
        })
        .collect()
}

/// The top-down K̂ of `links` at n elements per segment: each link's block
/// pushed down to the finest level on both indices.
///
/// Panics if a link lies below level log₂ n.
pub fn links_to_finest(basis: &Basis, links: &[Link], n: usize) -> Array2<f64> {
    let m = basis.m();
    let fine = n.trailing_zeros();
    let side = n * m;
    let mut out = Array2::<f64>::zeros((side, side));
    let mut cache: Vec<Option<Vec<Vec<f64>>>> = vec![None; fine as usize + 1];
    for l in links {
        for key in [l.recv, l.src] {
            assert!(
                key.level as u32 <= fine,
                "link at level {} below the finest level {fine}",
                key.level
            );
            let up = (fine - key.level as u32) as usize;
            if cache[up].is_none() {
                cache[up] = Some(push_vectors(basis, up as u32));
            }
        }
        let ps = cache[(fine - l.recv.level as u32) as usize]
            .as_ref()
            .expect("filled");
        let pt = cache[(fine - l.src.level as u32) as usize]
            .as_ref()
            .expect("filled");
        let (ls, lt) = (ps[0].len(), pt[0].len());
        let (r0, c0) = (l.recv.index as usize * ls, l.src.index as usize * lt);
        // row_a[y] = Σ_b k_ab P_t[b][y], then K̂[x, y] += Σ_a P_s[a][x] row_a[y].
        let mut row = vec![0.0; lt];
        for (a, psa) in ps.iter().enumerate() {
            row.fill(0.0);
            for (kab, ptb) in l.k[a * m..(a + 1) * m].iter().zip(pt) {
                if *kab != 0.0 {
                    row.iter_mut().zip(ptb).for_each(|(r, p)| *r += kab * p);
                }
            }
            for (x, &pa) in psa.iter().enumerate() {
                if pa == 0.0 {
                    continue;
                }
                let mut dst = out.row_mut(r0 + x);
                let dst = dst.as_slice_mut().expect("rows are contiguous");
                dst[c0..c0 + lt]
                    .iter_mut()
                    .zip(&row)
                    .for_each(|(d, r)| *d += pa * r);
            }
        }
    }
    out
}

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
    let mut w = k.as_standard_layout().into_owned();
    let side = w.nrows();
    nonstandard_up_slice(
        basis,
        CoeffKind::Dual,
        w.as_slice_mut().expect("standard"),
        side,
    );
    w
}

/// The inverse of [`tableau`].
pub fn from_tableau(basis: &Basis, w: &Array2<f64>) -> Array2<f64> {
    let mut k = w.as_standard_layout().into_owned();
    let side = k.nrows();
    nonstandard_down_slice(
        basis,
        CoeffKind::Dual,
        k.as_slice_mut().expect("standard"),
        side,
    );
    k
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

/// The mean of k over a link's square: `⟨1_p, k 1_q⟩ / (w_s w_t)`, with
/// `1_p = √w_s Σ_a (∫φ_a) φ_{p,a}` (the smooth functions of one node are
/// orthonormal in every basis).
pub fn link_mean(basis: &Basis, link: &Link) -> f64 {
    let m = basis.m();
    let mu = phi_means(basis);
    let ws = 1.0 / (1u64 << link.recv.level) as f64;
    let wt = 1.0 / (1u64 << link.src.level) as f64;
    let mut sum = 0.0;
    for a in 0..m {
        for b in 0..m {
            sum += mu[a] * mu[b] * link.k[a * m + b];
        }
    }
    sum / (ws * wt).sqrt()
}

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
            let (a, w) = Interval::param_box(l.recv);
            let (b, v) = Interval::param_box(l.src);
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
