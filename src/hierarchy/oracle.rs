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

use super::{NodeKey, World};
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
    pub kernel_evaluations: u64,
}

/// Points of a node for a per-axis rule: D = 1 gives `x`, D = 2 the tensor grid.
fn node_points(key: NodeKey, dim: usize, axis: &[f64]) -> Vec<[f64; 2]> {
    let (lo, w) = key.param_box(dim);
    if dim == 1 {
        axis.iter().map(|&x| [lo[0] + w * x, 0.0]).collect()
    } else {
        let mut out = Vec::with_capacity(axis.len() * axis.len());
        for &x in axis {
            for &y in axis {
                out.push([lo[0] + w * x, lo[1] + w * y]);
            }
        }
        out
    }
}

/// Applies the per-axis fit along every one of the `axes` axes of a tensor
/// of `n^axes` samples, giving `ne^axes` fitted values.
fn fit_tensor(rule: &OracleRule, samples: &[f64], axes: usize) -> Vec<f64> {
    let n = rule.samples.len();
    let ne = rule.eval_nodes.len();
    let mut cur = samples.to_vec();
    let mut dims = vec![n; axes];
    for ax in 0..axes {
        let outer: usize = dims[..ax].iter().product();
        let inner: usize = dims[ax + 1..].iter().product();
        let mut next = vec![0.0; outer * ne * inner];
        for o in 0..outer {
            for j in 0..ne {
                for i in 0..n {
                    let f = rule.fit[j * n + i];
                    if f == 0.0 {
                        continue;
                    }
                    let src = &cur[(o * n + i) * inner..(o * n + i + 1) * inner];
                    let dst = &mut next[(o * ne + j) * inner..(o * ne + j + 1) * inner];
                    dst.iter_mut().zip(src).for_each(|(d, s)| *d += f * s);
                }
            }
        }
        dims[ax] = ne;
        cur = next;
    }
    cur
}

/// The kernel-smoothness measure of §7.3 over the pair (p, q).
pub fn ask_oracle<W: World + ?Sized>(
    world: &W,
    rule: &OracleRule,
    p: NodeKey,
    q: NodeKey,
) -> OracleMeasure {
    let dim = world.dim();
    let (ps, qs) = (p.surface as usize, q.surface as usize);
    let sp = node_points(p, dim, &rule.samples);
    let sq = node_points(q, dim, &rule.samples);
    let mut samples = Vec::with_capacity(sp.len() * sq.len());
    for &u in &sp {
        for &v in &sq {
            samples.push(world.transport(ps, u, qs, v));
        }
    }
    let fitted = fit_tensor(rule, &samples, 2 * dim);
    let ep = node_points(p, dim, &rule.eval_nodes);
    let eq = node_points(q, dim, &rule.eval_nodes);
    let weights: Vec<f64> = if dim == 1 {
        rule.eval_weights.clone()
    } else {
        let w = &rule.eval_weights;
        w.iter()
            .flat_map(|a| w.iter().map(move |b| a * b))
            .collect()
    };
    let (_, wp) = p.param_box(dim);
    let (_, wq) = q.param_box(dim);
    let measure = (wp * wq).powi(dim as i32);
    let (mut misfit, mut transport) = (0.0, 0.0);
    for (i, &u) in ep.iter().enumerate() {
        for (j, &v) in eq.iter().enumerate() {
            let g = world.transport(ps, u, qs, v);
            let w = weights[i] * weights[j];
            misfit += w * (g - fitted[i * eq.len() + j]).abs();
            transport += w * g;
        }
    }
    OracleMeasure {
        misfit: misfit * measure,
        transport: transport * measure,
        kernel_evaluations: (samples.len() + ep.len() * eq.len()) as u64,
    }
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
    let dim = world.dim();
    let (cp, dp) = world.centre_and_diameter(p);
    let (cq, dq) = world.centre_and_diameter(q);
    let dist = ((cp[0] - cq[0]).powi(2) + (cp[1] - cq[1]).powi(2) + (cp[2] - cq[2]).powi(2)).sqrt();
    let (lp, wp) = p.param_box(dim);
    let (lq, wq) = q.param_box(dim);
    let mid = |lo: [f64; 2], w: f64| [lo[0] + 0.5 * w, lo[1] + 0.5 * w];
    let g = world.transport(
        p.surface as usize,
        mid(lp, wp),
        q.surface as usize,
        mid(lq, wq),
    );
    let measure = (wp * wq).powi(dim as i32);
    let transport = g * measure;
    let ratio = if dist > 0.0 {
        (dp + dq) / dist
    } else {
        f64::INFINITY
    };
    OracleMeasure {
        misfit: transport * ratio.powi(basis.m() as i32),
        transport,
        kernel_evaluations: 1,
    }
}
