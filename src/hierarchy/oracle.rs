//! AskOracle (§7.3): is the kernel over p × q close to a polynomial of
//! degree M − 1 per axis?
//!
//! The kernel (with both Jacobians, `G·J_p·J_q`) is sampled on the basis's
//! sample rule in each of the 2D parameter axes: M Gauss points for M_M, two
//! per box for F_M, two for Haar. A degree-(M−1) polynomial Ĝ is fitted per
//! axis — interpolation (Neville's polynomial) when there are M samples, least
//! squares otherwise — and `∫_p ∫_q |G − Ĝ| dA dA` is measured with the
//! (n+1)-point Gauss rule, whose nodes lie between the n sample nodes. The
//! same pass gives `∫∫ G dA dA`, the transport used for partial visibility.
//!
//! The same samples also give the **transfer misfit** of the `transfer`
//! oracle ([`super::Oracle::Transfer`]): `∫_p |g − ĝ| dA` with `g(x) =
//! ∫_q G(x, y) dA_y` (the (n+1)-point rule over q) and `ĝ(x) = ∫_q Ĝ(x, y)
//! dA_y`, the error the receiver's projection makes of what a constant
//! source on q sends it. It needs no kernel evaluation more, and it is at
//! most the misfit (the triangle inequality under the integral over q).

use super::{Domain, NodeKey, World};
use crate::basis::Basis;
use crate::quadrature::{orthonormal_legendre, GaussLegendre};

/// The per-axis sampling and fitting rule of a basis.
#[derive(Debug, Clone)]
pub struct OracleRule {
    pub samples: Vec<f64>,
    pub eval_nodes: Vec<f64>,
    pub eval_weights: Vec<f64>,
    /// `fit[j·n + i]`: weight of sample i in Ĝ at eval node j.
    pub fit: Vec<f64>,
}

impl OracleRule {
    pub fn new(basis: &Basis) -> OracleRule {
        let samples = basis.sample_rule().nodes;
        let n = samples.len();
        let m = basis.m();
        let eval = GaussLegendre::new(n + 1);
        // Least-squares fit in the orthonormal Legendre basis: C = (VᵀV)⁻¹Vᵀ.
        let mut v = vec![0.0; n * m];
        let mut row = vec![0.0; m];
        for (i, &x) in samples.iter().enumerate() {
            orthonormal_legendre(x, &mut row);
            v[i * m..(i + 1) * m].copy_from_slice(&row);
        }
        let mut vtv = ndarray::Array2::<f64>::zeros((m, m));
        for a in 0..m {
            for b in 0..m {
                vtv[[a, b]] = (0..n).map(|i| v[i * m + a] * v[i * m + b]).sum();
            }
        }
        let inv = crate::basis::invert(&vtv);
        let ne = eval.len();
        let mut fit = vec![0.0; ne * n];
        for (j, &x) in eval.nodes.iter().enumerate() {
            orthonormal_legendre(x, &mut row);
            for i in 0..n {
                // Σ_a E[j,a] Σ_b inv[a,b] V[i,b]
                let mut acc = 0.0;
                for a in 0..m {
                    let c: f64 = (0..m).map(|b| inv[[a, b]] * v[i * m + b]).sum();
                    acc += row[a] * c;
                }
                fit[j * n + i] = acc;
            }
        }
        OracleRule {
            samples,
            eval_nodes: eval.nodes,
            eval_weights: eval.weights,
            fit,
        }
    }
}

/// What the oracle measured over a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OracleMeasure {
    /// `∫_p ∫_q |G − Ĝ| dA dA`.
    pub misfit: f64,
    /// `∫_p ∫_q G dA dA` (unoccluded transport).
    pub transport: f64,
    /// `∫_p |∫_q (G − Ĝ) dA_q| dA_p`: the misfit of what a constant source
    /// on q sends to p (at most `misfit`).
    pub transfer: f64,
    pub kernel_evaluations: u64,
}

/// Applies the per-axis fit along every one of the `axes` axes of a tensor
/// of `n^axes` samples (in `cur`), giving `ne^axes` fitted values (in
/// `cur` on return; `next` is scratch). Each value is `Σ_i fit[j,i] · s_i`
/// summed in the order of i, whatever the specialisation.
fn fit_tensor(rule: &OracleRule, cur: &mut Vec<f64>, next: &mut Vec<f64>, axes: usize) {
    let n = rule.samples.len();
    let ne = rule.eval_nodes.len();
    match (n, ne) {
        (2, 3) if axes == 4 => fit4_2_3(&rule.fit, cur),
        (2, 3) => fit_axes::<2, 3>(&rule.fit, cur, next, axes),
        (3, 4) => fit_axes::<3, 4>(&rule.fit, cur, next, axes),
        (4, 5) => fit_axes::<4, 5>(&rule.fit, cur, next, axes),
        (5, 6) => fit_axes::<5, 6>(&rule.fit, cur, next, axes),
        (6, 7) => fit_axes::<6, 7>(&rule.fit, cur, next, axes),
        _ => fit_axes_dyn(n, ne, &rule.fit, cur, next, axes),
    }
}

/// `Σ_i f_i x_i` over the terms with `f_i ≠ 0`, in the order of i.
#[inline(always)]
fn fit_sum<const N: usize>(f: &[f64; N], x: impl Fn(usize) -> f64) -> f64 {
    let mut acc = 0.0;
    for (i, &fi) in f.iter().enumerate() {
        if fi != 0.0 {
            acc += fi * x(i);
        }
    }
    acc
}

/// [`fit_tensor`] for 2 samples and 3 evaluation nodes per axis on 4 axes
/// (Haar and M2 in 3D), on the stack; the same sums in the same order.
fn fit4_2_3(fit: &[f64], cur: &mut Vec<f64>) {
    let f: [[f64; 2]; 3] = [[fit[0], fit[1]], [fit[2], fit[3]], [fit[4], fit[5]]];
    let s: &[f64] = &cur[..16];
    let mut t1 = [0.0; 24];
    for j in 0..3 {
        for r in 0..8 {
            t1[j * 8 + r] = fit_sum(&f[j], |i| s[i * 8 + r]);
        }
    }
    let mut t2 = [0.0; 36];
    for o in 0..3 {
        for j in 0..3 {
            for r in 0..4 {
                t2[(o * 3 + j) * 4 + r] = fit_sum(&f[j], |i| t1[(o * 2 + i) * 4 + r]);
            }
        }
    }
    let mut t3 = [0.0; 54];
    for o in 0..9 {
        for j in 0..3 {
            for r in 0..2 {
                t3[(o * 3 + j) * 2 + r] = fit_sum(&f[j], |i| t2[(o * 2 + i) * 2 + r]);
            }
        }
    }
    cur.clear();
    cur.resize(81, 0.0);
    for o in 0..27 {
        for j in 0..3 {
            cur[o * 3 + j] = fit_sum(&f[j], |i| t3[o * 2 + i]);
        }
    }
}

/// [`fit_tensor`] with the rule sizes known at compile time.
fn fit_axes<const N: usize, const NE: usize>(
    fit: &[f64],
    cur: &mut Vec<f64>,
    next: &mut Vec<f64>,
    axes: usize,
) {
    let mut f = [[0.0; N]; NE];
    for (j, row) in f.iter_mut().enumerate() {
        row.copy_from_slice(&fit[j * N..(j + 1) * N]);
    }
    for ax in 0..axes {
        let outer = NE.pow(ax as u32);
        let inner = N.pow((axes - ax - 1) as u32);
        next.clear();
        next.resize(outer * NE * inner, 0.0);
        for (src, dst) in cur
            .chunks_exact(N * inner)
            .zip(next.chunks_exact_mut(NE * inner))
        {
            for (row, d) in f.iter().zip(dst.chunks_exact_mut(inner)) {
                for (k, dk) in d.iter_mut().enumerate() {
                    let mut acc = 0.0;
                    for (i, &fi) in row.iter().enumerate() {
                        if fi != 0.0 {
                            acc += fi * src[i * inner + k];
                        }
                    }
                    *dk = acc;
                }
            }
        }
        std::mem::swap(cur, next);
    }
}

/// [`fit_tensor`] for any rule sizes.
fn fit_axes_dyn(
    n: usize,
    ne: usize,
    fit: &[f64],
    cur: &mut Vec<f64>,
    next: &mut Vec<f64>,
    axes: usize,
) {
    for ax in 0..axes {
        let outer = ne.pow(ax as u32);
        let inner = n.pow((axes - ax - 1) as u32);
        next.clear();
        next.resize(outer * ne * inner, 0.0);
        for (src, dst) in cur
            .chunks_exact(n * inner)
            .zip(next.chunks_exact_mut(ne * inner))
        {
            for (row, d) in fit.chunks_exact(n).zip(dst.chunks_exact_mut(inner)) {
                for (k, dk) in d.iter_mut().enumerate() {
                    let mut acc = 0.0;
                    for (i, &fi) in row.iter().enumerate() {
                        if fi != 0.0 {
                            acc += fi * src[i * inner + k];
                        }
                    }
                    *dk = acc;
                }
            }
        }
        std::mem::swap(cur, next);
    }
}

/// The kernel-smoothness measure of §7.3 over the pair (p, q).
pub fn ask_oracle<W: World + ?Sized>(
    world: &W,
    rule: &OracleRule,
    p: NodeKey,
    q: NodeKey,
) -> OracleMeasure {
    ask_oracle_sampled(world, rule, p, q).0
}

/// The kernel oracle's samples of a pair: `values[i·K + j] =
/// transport(recv, u_i, src, v_j)` at the tensor points (u-major, K per
/// node) of the per-axis rule `nodes`/`weights` on [0, 1] mapped into both
/// nodes.
#[derive(Debug, Clone, Copy)]
pub struct OracleSamples<'a> {
    pub values: &'a [f64],
    pub nodes: &'a [f64],
    pub weights: &'a [f64],
    /// The transfer oracle's closed-form transfer at the receiver's tensor
    /// points (`J_recv · ∫_src G dA`, [`ask_transfer`]): the link's
    /// constant-source column then comes from it.
    pub transfer: Option<&'a [f64]>,
    /// The source's radiosity is constant over the source node this pass
    /// (its variation is 0): the link's non-constant source columns then
    /// multiply nothing.
    pub source_constant: bool,
    /// The pair's visibility and the occluders the world found for it when
    /// the oracle asked ([`World::visibility_seen`]): the same pair and seed
    /// give the same again, so the world may take them instead of looking
    /// again. None: look.
    pub seen: Option<(super::Visibility, &'a [usize])>,
}

/// [`ask_oracle`], and its samples of the kernel at the tensor points of
/// `rule.eval_nodes` in both nodes (`g[i·K + j]`, u-major), which
/// [`World::link_coefficients_sampled`] may reuse.
pub fn ask_oracle_sampled<W: World + ?Sized>(
    world: &W,
    rule: &OracleRule,
    p: NodeKey,
    q: NodeKey,
) -> (OracleMeasure, Vec<f64>) {
    let (ps, qs) = (p.surface(), q.surface());
    let (lp, wp) = W::Domain::param_box(p);
    let (lq, wq) = W::Domain::param_box(q);
    let most = rule
        .eval_nodes
        .len()
        .max(rule.samples.len())
        .pow(W::Domain::DIM as u32);
    let (mut up, mut uq) = (Vec::with_capacity(most), Vec::with_capacity(most));
    W::Domain::points(lp, wp, &rule.samples, &mut up);
    W::Domain::points(lq, wq, &rule.samples, &mut uq);
    let sampled = up.len() * uq.len();
    let mut fitted = vec![0.0; sampled];
    world.transport_grid(ps, &up, qs, &uq, &mut fitted);
    let mut scratch = Vec::new();
    fit_tensor(rule, &mut fitted, &mut scratch, 2 * W::Domain::DIM);
    W::Domain::points(lp, wp, &rule.eval_nodes, &mut up);
    W::Domain::points(lq, wq, &rule.eval_nodes, &mut uq);
    let mut g = std::mem::take(&mut scratch);
    g.clear();
    g.resize(up.len() * uq.len(), 0.0);
    world.transport_grid(ps, &up, qs, &uq, &mut g);
    let mut weights = Vec::with_capacity(up.len());
    W::Domain::weights(&rule.eval_weights, &mut weights);
    let measure = W::Domain::measure(wp * wq);
    let (mut misfit, mut transport, mut transfer) = (0.0, 0.0, 0.0);
    let ne = uq.len();
    for (i, &wi) in weights.iter().enumerate() {
        let (gi, fi) = (&g[i * ne..(i + 1) * ne], &fitted[i * ne..(i + 1) * ne]);
        // Σ_j w_j (G − Ĝ)(x_i, y_j): ∫_q (G − Ĝ)(x_i, ·).
        let mut row = 0.0;
        for ((&gij, &fij), &wj) in gi.iter().zip(fi).zip(&weights) {
            let w = wi * wj;
            misfit += w * (gij - fij).abs();
            transport += w * gij;
            row += wj * (gij - fij);
        }
        transfer += wi * row.abs();
    }
    let measure = OracleMeasure {
        misfit: misfit * measure,
        transport: transport * measure,
        transfer: transfer * measure,
        kernel_evaluations: (sampled + g.len()) as u64,
    };
    (measure, g)
}

/// The transfer misfit of (p, q) from the world's closed form of what a
/// constant source on q sends ([`World::constant_transfer`]): `∫_p |t −
/// t̂| dA` with `t(x) = ∫_q G(x, y) dA_y` and `t̂` its per-axis fit from the
/// basis's sample points in p, measured at the (n+1)-point Gauss nodes.
/// Returns the misfit, the closed forms evaluated and `t` at the
/// (n+1)-point tensor nodes (u-major), or None where the world has no
/// closed form.
pub fn ask_transfer<W: World + ?Sized>(
    world: &W,
    rule: &OracleRule,
    p: NodeKey,
    q: NodeKey,
) -> Option<(f64, u64, Vec<f64>)> {
    let (lp, wp) = W::Domain::param_box(p);
    let mut up = Vec::new();
    W::Domain::points(lp, wp, &rule.samples, &mut up);
    let mut fitted = vec![0.0; up.len()];
    if !world.constant_transfer(p.surface(), &up, q, &mut fitted) {
        return None;
    }
    let sampled = up.len();
    let mut scratch = Vec::new();
    fit_tensor(rule, &mut fitted, &mut scratch, W::Domain::DIM);
    W::Domain::points(lp, wp, &rule.eval_nodes, &mut up);
    let mut t = vec![0.0; up.len()];
    world.constant_transfer(p.surface(), &up, q, &mut t);
    let mut weights = Vec::with_capacity(up.len());
    W::Domain::weights(&rule.eval_weights, &mut weights);
    let misfit: f64 = t
        .iter()
        .zip(&fitted)
        .zip(&weights)
        .map(|((&a, &b), &w)| w * (a - b).abs())
        .sum();
    let evaluations = (sampled + t.len()) as u64;
    Some((misfit * W::Domain::measure(wp), evaluations, t))
}

/// The cheaper geometric oracle (as in the original HR): the transport
/// estimate from one sample times `((diam_p + diam_q) / distance)^M`, the
/// size of the neglected degree-M Taylor term.
pub fn ask_geometric<W: World + ?Sized>(
    world: &W,
    basis: &Basis,
    p: NodeKey,
    q: NodeKey,
) -> OracleMeasure {
    let (cp, dp) = world.centre_and_diameter(p);
    let (cq, dq) = world.centre_and_diameter(q);
    let dist = ((cp[0] - cq[0]).powi(2) + (cp[1] - cq[1]).powi(2) + (cp[2] - cq[2]).powi(2)).sqrt();
    let (lp, wp) = W::Domain::param_box(p);
    let (lq, wq) = W::Domain::param_box(q);
    let mid = |lo: [f64; 2], w: f64| [lo[0] + 0.5 * w, lo[1] + 0.5 * w];
    let g = world.transport(p.surface(), mid(lp, wp), q.surface(), mid(lq, wq));
    let measure = W::Domain::measure(wp * wq);
    let transport = g * measure;
    let ratio = if dist > 0.0 {
        (dp + dq) / dist
    } else {
        f64::INFINITY
    };
    let misfit = transport * ratio.powi(basis.m() as i32);
    OracleMeasure {
        misfit,
        transport,
        transfer: misfit,
        kernel_evaluations: 1,
    }
}
