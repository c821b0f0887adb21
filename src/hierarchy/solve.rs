//! One operator interface and the iterative solvers over it (§6.1).
//!
//! The projected equation is `x = e + A x`, with x the coefficients of B in
//! the solver's representation. [`Operator::apply_block`] evaluates the rows
//! of one receiver surface, so the same code runs Jacobi (all blocks from the
//! old x) and block Gauss–Seidel (each block from the newest x) over the dense
//! finest-level matrix, the bottom-up thresholded wavelet operator and the
//! top-down link hierarchy alike.

use std::ops::Range;

use ndarray::Array2;

/// A linear operator split into row blocks (one per receiver surface).
pub trait Operator: Sync {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Row ranges of the blocks, in order, covering `0..len()`.
    fn blocks(&self) -> Vec<Range<usize>>;
    /// `out = (A x)[block]`, `out.len() == block.len()`.
    fn apply_block(&self, block: usize, x: &[f64], out: &mut [f64]);
    /// `out = A x`.
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (b, r) in self.blocks().into_iter().enumerate() {
            self.apply_block(b, x, &mut out[r]);
        }
    }
    /// One block Gauss–Seidel sweep in block order:
    /// `x[b] = e[b] + scale[b] · (A x)[b]`, each block seeing the blocks
    /// updated before it. Operators with cheaper incremental updates
    /// (the link hierarchy re-pulls only the block just updated) override it.
    fn gauss_seidel_sweep(&self, e: &[f64], x: &mut [f64], scale: &[f64]) {
        for (b, r) in self.blocks().into_iter().enumerate() {
            let mut out = vec![0.0; r.len()];
            self.apply_block(b, x, &mut out);
            let f = scale[b];
            for (i, o) in r.zip(out) {
                x[i] = e[i] + if f == 1.0 { o } else { f * o };
            }
        }
    }
}

/// A dense matrix as an operator (classical radiosity at the finest level).
#[derive(Debug, Clone)]
pub struct DenseOperator {
    pub matrix: Array2<f64>,
    pub blocks: Vec<Range<usize>>,
}

impl Operator for DenseOperator {
    fn len(&self) -> usize {
        self.matrix.nrows()
    }
    fn blocks(&self) -> Vec<Range<usize>> {
        self.blocks.clone()
    }
    fn apply_block(&self, block: usize, x: &[f64], out: &mut [f64]) {
        let r = self.blocks[block].clone();
        for (o, i) in out.iter_mut().zip(r) {
            let row = self.matrix.row(i);
            *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }
}

/// Which sweep to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sweep {
    Jacobi,
    GaussSeidel,
}

/// Stopping rule: relative L1 change of x under `tol`, at most `max_iterations`.
#[derive(Debug, Clone, Copy)]
pub struct SolveParams {
    pub tol: f64,
    pub max_iterations: usize,
    pub sweep: Sweep,
}

impl Default for SolveParams {
    fn default() -> Self {
        SolveParams {
            tol: crate::defaults::TOL,
            max_iterations: 10_000,
            sweep: Sweep::GaussSeidel,
        }
    }
}

/// An operator whose output is scaled per block (receiver surface): colour
/// channel `c` of an operator built with the largest-channel reflectance
/// ρ_max scales receiver `s` by `ρ_c(s) / ρ_max(s)`. Links and kernel
/// coefficients are shared by the channels; a scale of exactly 1 (grey)
/// leaves the output untouched, so grey scenes solve exactly as before.
pub struct ScaledOperator<'a> {
    pub inner: &'a dyn Operator,
    /// One factor per block.
    pub scale: Vec<f64>,
}

impl ScaledOperator<'_> {
    fn scale_block(&self, block: usize, out: &mut [f64]) {
        let f = self.scale[block];
        if f != 1.0 {
            out.iter_mut().for_each(|v| *v *= f);
        }
    }
}

impl Operator for ScaledOperator<'_> {
    fn len(&self) -> usize {
        self.inner.len()
    }
    fn blocks(&self) -> Vec<Range<usize>> {
        self.inner.blocks()
    }
    fn apply_block(&self, block: usize, x: &[f64], out: &mut [f64]) {
        self.inner.apply_block(block, x, out);
        self.scale_block(block, out);
    }
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        self.inner.apply(x, out);
        for (b, r) in self.inner.blocks().into_iter().enumerate() {
            self.scale_block(b, &mut out[r]);
        }
    }
    fn gauss_seidel_sweep(&self, e: &[f64], x: &mut [f64], scale: &[f64]) {
        let combined: Vec<f64> = self
            .scale
            .iter()
            .zip(scale)
            .map(|(a, b)| if *b == 1.0 { *a } else { a * b })
            .collect();
        self.inner.gauss_seidel_sweep(e, x, &combined);
    }
}

/// Scales the blocks of a largest-channel vector (emission) to channel `c`.
pub fn scale_blocks(blocks: &[Range<usize>], v: &[f64], scale: &[f64]) -> Vec<f64> {
    let mut out = v.to_vec();
    for (r, &f) in blocks.iter().zip(scale) {
        if f != 1.0 {
            out[r.clone()].iter_mut().for_each(|x| *x *= f);
        }
    }
    out
}

/// The solution and how it was reached.
#[derive(Debug, Clone)]
pub struct SolveReport {
    pub x: Vec<f64>,
    pub iterations: usize,
    pub converged: bool,
    pub last_change: f64,
}

fn rel_change(new: &[f64], old: &[f64]) -> f64 {
    let d: f64 = new.iter().zip(old).map(|(a, b)| (a - b).abs()).sum();
    let n: f64 = new.iter().map(|a| a.abs()).sum();
    if n == 0.0 {
        if d == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        d / n
    }
}

/// Jacobi iteration `x ← e + A x`, starting from `x0` (or `e`).
pub fn jacobi(
    op: &dyn Operator,
    e: &[f64],
    x0: Option<&[f64]>,
    params: &SolveParams,
) -> SolveReport {
    let mut x = x0.unwrap_or(e).to_vec();
    let mut ax = vec![0.0; e.len()];
    let mut last = f64::INFINITY;
    for it in 1..=params.max_iterations {
        op.apply(&x, &mut ax);
        let new: Vec<f64> = e.iter().zip(&ax).map(|(a, b)| a + b).collect();
        last = rel_change(&new, &x);
        x = new;
        if last < params.tol {
            return SolveReport {
                x,
                iterations: it,
                converged: true,
                last_change: last,
            };
        }
    }
    SolveReport {
        x,
        iterations: params.max_iterations,
        converged: false,
        last_change: last,
    }
}

/// Block Gauss–Seidel: each receiver block is updated from the newest x,
/// starting from `x0` (or `e`).
pub fn gauss_seidel(
    op: &dyn Operator,
    e: &[f64],
    x0: Option<&[f64]>,
    params: &SolveParams,
) -> SolveReport {
    let ones = vec![1.0; op.blocks().len()];
    let mut x = x0.unwrap_or(e).to_vec();
    let mut last = f64::INFINITY;
    let trace = std::env::var_os("WAVRAD_TRACE").is_some();
    for it in 1..=params.max_iterations {
        let old = x.clone();
        op.gauss_seidel_sweep(e, &mut x, &ones);
        last = rel_change(&x, &old);
        if trace && it % 50 == 0 {
            eprintln!("wavrad trace: Gauss-Seidel sweep {it}: relative change {last:.3e}");
        }
        if last < params.tol {
            return SolveReport {
                x,
                iterations: it,
                converged: true,
                last_change: last,
            };
        }
    }
    SolveReport {
        x,
        iterations: params.max_iterations,
        converged: false,
        last_change: last,
    }
}

/// Runs the sweep `params.sweep` asks for, from `x = e`.
pub fn solve(op: &dyn Operator, e: &[f64], params: &SolveParams) -> SolveReport {
    solve_from(op, e, None, params)
}

/// Runs the sweep `params.sweep` asks for, from `x0` (or `e`).
pub fn solve_from(
    op: &dyn Operator,
    e: &[f64],
    x0: Option<&[f64]>,
    params: &SolveParams,
) -> SolveReport {
    match params.sweep {
        Sweep::Jacobi => jacobi(op, e, x0, params),
        Sweep::GaussSeidel => gauss_seidel(op, e, x0, params),
    }
}
