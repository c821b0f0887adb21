//! The shared element-pair integrator and the dense Galerkin matrices built
//! from it.
//!
//! **What a pair coefficient is** (DESIGN, "Galerkin coefficients"): for a
//! receiver node covering `[a, a + w_s]` of segment A and a source node
//! covering `[c, c + w_t]` of segment B, with node functions
//! `φ_a^recv(s) = w_s^{-1/2} φ_a((s − a)/w_s)` (parameter-orthonormal),
//!
//! ```text
//!   k_ab = ∫∫ G(x(s), y(t)) φ_a^recv(s) φ_b^src(t) L_B ds dt  ·  V,
//! ```
//!
//! i.e. `K/ρ`: the source Jacobian L_B is in, the receiver's ρ is not. V is
//! the visible fraction of the pair (HR-style attenuation, §7.3; see
//! `visibility`).
//!
//! **Boxes are form factors.** For a receiver box of width w_s and a source
//! box of width w_t, the functions are constants w_s^{-1/2} and w_t^{-1/2},
//! so with dx = L_A ds, dy = L_B dt:
//! `k = (w_s w_t)^{-1/2} ∫∫ G L_B ds dt = (w_s w_t)^{-1/2} X / L_A`, where
//! `X = ∫_{A_box} ∫_{B_box} G dy dx`. The box form factor is
//! `F_ab = X / (L_A w_s)`, hence `k = F_ab · √(w_s / w_t)`, which is F_ab for
//! equal widths. X comes exactly from crossed strings (`kernel::exchange`);
//! this covers Haar and every flatlet basis. One closed form is counted as
//! one kernel evaluation.
//!
//! **Polynomials (M_M, M ≥ 2)** are integrated by `pair_quadrature` (Gauss
//! with orders chosen from size/gap, adaptive halving near contacts, Duffy at
//! contact corners) over the rectangle clipped to the kernel's support.
//!
//! **Zero pairs.** Same segment, collinear, back-facing — any pair whose
//! clipped support is empty — gives zeros at no kernel evaluation and no ray.

use ndarray::{Array1, Array2};
use rayon::prelude::*;

use crate::basis::Basis;
use crate::hierarchy::{Interval, NodeKey};

use super::geom::{clip_front, lerp};
use super::kernel::exchange;
use super::pair_quadrature::{PolyIntegrator, PolyPair, Scratch, MAX_M};
use super::scene::Scene;
use super::visibility::Visibility;

pub use crate::hierarchy::PairCoefficients;

/// Counters of one pair (the allocation-free core's result).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PairStats {
    pub kernel_evaluations: usize,
    pub rays: usize,
    pub visibility: f64,
}

/// The coefficients of the node pair `(recv, src)` of `scene` in `basis`:
/// `k[a*M + b] = ∫∫ G φ_a^recv φ_b^src L_src ds dt · V` (ρ-free), V the
/// pair's visible fraction under `vis`, with the pair's kernel evaluations
/// and rays.
///
/// Panics if a node's segment index is out of range or M > 8 for M_M.
pub fn pair_coefficients(
    scene: &Scene,
    basis: &Basis,
    recv: NodeKey,
    src: NodeKey,
    vis: &Visibility,
) -> PairCoefficients {
    let m = basis.m();
    let mut k = vec![0.0; m * m];
    let mut scratch = Scratch::new();
    let st = pair_into(scene, basis, recv, src, vis, &mut scratch, &mut k);
    PairCoefficients {
        k,
        kernel_evaluations: st.kernel_evaluations as u64,
        rays: st.rays as u64,
    }
}

/// [`pair_coefficients`] into `out` (length M²), reusing `scratch`.
pub(crate) fn pair_into(
    scene: &Scene,
    basis: &Basis,
    recv: NodeKey,
    src: NodeKey,
    vis: &Visibility,
    scratch: &mut Scratch,
    out: &mut [f64],
) -> PairStats {
    let m = basis.m();
    debug_assert_eq!(out.len(), m * m);
    out.fill(0.0);
    let zero = PairStats {
        kernel_evaluations: 0,
        rays: 0,
        visibility: 1.0,
    };
    if recv.tree == src.tree {
        return zero;
    }
    let a = &scene.segments[recv.surface()];
    let b = &scene.segments[src.surface()];
    let (la, lb) = (a.length(), b.length());
    let (na, nb) = (a.normal(), b.normal());
    let tol = 1e-12 * la.max(lb);
    let (s0, s1) = Interval::interval(recv);
    let (t0, t1) = Interval::interval(src);
    let Some(si) = clip_front(a.from, a.to, s0, s1, b.from, nb, tol) else {
        return zero;
    };
    let Some(ti) = clip_front(b.from, b.to, t0, t1, a.from, na, tol) else {
        return zero;
    };
    let ws = s1 - s0;
    let wt = t1 - t0;
    let evals = if basis.has_box_functions() {
        // Boxes: exact crossed strings per box pair.
        let (bs, bt) = (ws / m as f64, wt / m as f64);
        let norm = 1.0 / (la * (bs * bt).sqrt());
        let mut evals = 0;
        for i in 0..m {
            let (u0, u1) = (s0 + i as f64 * bs, s0 + (i + 1) as f64 * bs);
            if u1 <= si.0 || u0 >= si.1 {
                continue;
            }
            let (p0, p1) = (lerp(a.from, a.to, u0), lerp(a.from, a.to, u1));
            for j in 0..m {
                let (v0, v1) = (t0 + j as f64 * bt, t0 + (j + 1) as f64 * bt);
                if v1 <= ti.0 || v0 >= ti.1 {
                    continue;
                }
                let (q0, q1) = (lerp(b.from, b.to, v0), lerp(b.from, b.to, v1));
                out[i * m + j] = exchange(p0, p1, q0, q1) * norm;
                evals += 1;
            }
        }
        evals
    } else {
        assert!(m <= MAX_M, "M_M quadrature supports M ≤ {MAX_M}");
        let pair = PolyPair {
            m,
            x0: a.from,
            dx: [a.to[0] - a.from[0], a.to[1] - a.from[1]],
            nx: na,
            lx: la,
            y0: b.from,
            dy: [b.to[0] - b.from[0], b.to[1] - b.from[1]],
            ny: nb,
            ly: lb,
            s_node: (s0, ws),
            t_node: (t0, wt),
        };
        let mut integ = PolyIntegrator::new(&pair, scratch);
        integ.rect(si.0, si.1, ti.0, ti.1, 0);
        let norm = lb / (ws * wt).sqrt();
        for (o, v) in out.iter_mut().zip(&integ.acc[..m * m]) {
            *o = v * norm;
        }
        integ.evals
    };
    let v = vis.fraction_clipped(scene, recv, si, src, ti);
    if v.fraction != 1.0 {
        out.iter_mut().for_each(|x| *x *= v.fraction);
    }
    PairStats {
        kernel_evaluations: evals,
        rays: v.rays,
        visibility: v.fraction,
    }
}

/// The dense finest-level Galerkin matrix of one segment pair.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseMatrix {
    /// (n·M) × (n·M): rows = receiver elements × M (element-major), columns
    /// = source elements × M; entries are `pair_coefficients` (ρ-free).
    pub matrix: Array2<f64>,
    pub kernel_evaluations: usize,
    pub rays: usize,
}

/// Bytes of an (n·M)² matrix of f64.
pub fn dense_bytes(n: usize, m: usize) -> u128 {
    let side = n as u128 * m as u128;
    side * side * 8
}

fn level_of(n: usize) -> u8 {
    assert!(
        n >= 1 && n.is_power_of_two(),
        "n = {n} must be a power of two"
    );
    n.trailing_zeros() as u8
}

/// The ρ-free Galerkin matrix between receiver segment `recv_seg` and source
/// segment `src_seg`, each cut into `n` elements (n a power of two: level
/// log₂ n). Parallel over receiver elements; deterministic.
pub fn dense_galerkin(
    scene: &Scene,
    basis: &Basis,
    recv_seg: usize,
    src_seg: usize,
    n: usize,
    vis: &Visibility,
) -> DenseMatrix {
    let level = level_of(n);
    let m = basis.m();
    let side = n * m;
    let mut data = vec![0.0; side * side];
    let (evals, rays) = data
        .par_chunks_mut(m * side)
        .enumerate()
        .map(|(i, rows)| {
            let recv = NodeKey::new(recv_seg, level, i as u64);
            fill_block_row(scene, basis, recv, src_seg, level, n, vis, rows, side, 0)
        })
        .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1));
    DenseMatrix {
        matrix: Array2::from_shape_vec((side, side), data).expect("shape matches"),
        kernel_evaluations: evals,
        rays,
    }
}

/// Fills the M rows of receiver node `recv` against the `n` elements of
/// segment `src_seg`, at column offset `col0`; returns (evaluations, rays).
#[allow(clippy::too_many_arguments)]
fn fill_block_row(
    scene: &Scene,
    basis: &Basis,
    recv: NodeKey,
    src_seg: usize,
    level: u8,
    n: usize,
    vis: &Visibility,
    rows: &mut [f64],
    stride: usize,
    col0: usize,
) -> (usize, usize) {
    let m = basis.m();
    let mut scratch = Scratch::new();
    let mut buf = vec![0.0; m * m];
    let (mut evals, mut rays) = (0, 0);
    for j in 0..n {
        let src = NodeKey::new(src_seg, level, j as u64);
        let st = pair_into(scene, basis, recv, src, vis, &mut scratch, &mut buf);
        evals += st.kernel_evaluations;
        rays += st.rays;
        for a in 0..m {
            let row = &mut rows[a * stride + col0 + j * m..a * stride + col0 + (j + 1) * m];
            row.copy_from_slice(&buf[a * m..(a + 1) * m]);
        }
    }
    (evals, rays)
}

/// The whole-scene Galerkin system `B = E + K B` at `n` elements per segment.
#[derive(Debug, Clone, PartialEq)]
pub struct FullGalerkin {
    /// (S·n·M)²; row/column `(segment·n + element)·M + a`. Includes the
    /// receiver's reflectance: `K = ρ_recv · pair_coefficients`.
    pub k: Array2<f64>,
    /// Emission coefficients, same ordering.
    pub e: Array1<f64>,
    pub n: usize,
    pub m: usize,
    pub kernel_evaluations: usize,
    pub rays: usize,
}

/// Assembles the whole-scene matrix (receiver ρ multiplied in, receivers
/// with ρ = 0 skipped at no cost) and the emission vector: a constant e on a
/// node of width w has coefficients `e · √w · ∫₀¹ φ_a` (e√w on the degree-0
/// Legendre function, e√(w/M) on each flatlet box).
pub fn full_galerkin(scene: &Scene, basis: &Basis, n: usize, vis: &Visibility) -> FullGalerkin {
    let level = level_of(n);
    let m = basis.m();
    let ns = scene.segments.len();
    let side = ns * n * m;
    let mut data = vec![0.0; side * side];
    let (evals, rays) = data
        .par_chunks_mut(m * side)
        .enumerate()
        .map(|(row_block, rows)| {
            let (seg, elem) = (row_block / n, row_block % n);
            let rho = scene.segments[seg].reflectance.max();
            if rho == 0.0 {
                return (0, 0);
            }
            let recv = NodeKey::new(seg, level, elem as u64);
            let mut tot = (0, 0);
            for src_seg in 0..ns {
                if src_seg == seg {
                    continue;
                }
                let c = fill_block_row(
                    scene,
                    basis,
                    recv,
                    src_seg,
                    level,
                    n,
                    vis,
                    rows,
                    side,
                    src_seg * n * m,
                );
                tot = (tot.0 + c.0, tot.1 + c.1);
            }
            rows.iter_mut().for_each(|x| *x *= rho);
            tot
        })
        .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1));
    let e = Array1::from(emission_vector(scene, basis, n));
    FullGalerkin {
        k: Array2::from_shape_vec((side, side), data).expect("shape matches"),
        e,
        n,
        m,
        kernel_evaluations: evals,
        rays,
    }
}

/// The finest-level emission coefficients of every segment at `n` elements
/// per segment (segment-major, element-major): `e · √w · ∫₀¹ φ_a`.
pub fn emission_vector(scene: &Scene, basis: &Basis, n: usize) -> Vec<f64> {
    let m = basis.m();
    let means = phi_means(basis);
    let w = 1.0 / n as f64;
    let mut e = vec![0.0; scene.segments.len() * n * m];
    for (seg, s) in scene.segments.iter().enumerate() {
        for elem in 0..n {
            for a in 0..m {
                e[(seg * n + elem) * m + a] = s.emission.max() * w.sqrt() * means[a];
            }
        }
    }
    e
}

/// `∫₀¹ φ_a` for each smooth function (1, 0, 0, … for M_M; 1/√M per box).
pub fn phi_means(basis: &Basis) -> Vec<f64> {
    let m = basis.m();
    let rule = basis.product_rule(1);
    let mut v = vec![0.0; m];
    let mut out = vec![0.0; m];
    for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
        basis.eval_phi(x, &mut v);
        for a in 0..m {
            out[a] += w * v[a];
        }
    }
    out
}
