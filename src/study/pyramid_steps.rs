//! The pyramid step by step: the non-standard PyramidUp of a kernel matrix
//! one XformUp at a time (§5, from Fig 5 to Fig 6), and the 1D pyramid of
//! one sampled function (Fig 2's construction, run on data).
//!
//! The 2D steps are those of [`crate::transform::nonstandard_up`]: on the
//! current smooth block (side `b = 2^ℓ·M`, the coefficients of level ℓ),
//! XformUp along every row (the source index t), then along every column
//! (the receiver index s); the block's top-left quarter is then the φφ block
//! of level ℓ − 1, and the recursion goes on there. The kernel's
//! coefficients are inner products with the primal functions, so both
//! indices move up with the primal synthesis filter S
//! ([`CoeffKind::Dual`]); one step is undone by XformDown with Dᵀ = S⁻¹ on
//! the same rows or columns ([`step_down`]).
//!
//! The notebook's figures are made by
//! [`super::pyramid_figures::notebook_entries`].

use std::path::Path;

use ndarray::Array2;

use super::sparsity::tableau_edges;
use crate::basis::{composite_rule, Basis};
use crate::flatland::kernel::point_to_segment;
use crate::flatland::Scene;
use crate::io::{fmt_f64, write_csv_atomic, write_matrix_csv_atomic};
use crate::plot::pyramid::image_grid;
use crate::plot::{dot_plot_with, DotPlotOptions, PlotError};
use crate::transform::{pull, xform_down, xform_up, CoeffKind, Filters};

/// What one step of the tableau did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// Step 0: the finest-level kernel matrix itself (Fig 5).
    Kernel,
    /// XformUp along every row of the current block (transforms the source index t).
    Rows,
    /// XformUp along every column of the current block (the receiver index s).
    Columns,
}

impl StepKind {
    pub fn name(self) -> &'static str {
        match self {
            StepKind::Kernel => "kernel",
            StepKind::Rows => "rows",
            StepKind::Columns => "columns",
        }
    }
}

/// One tableau of the step-by-step pyramid.
#[derive(Debug, Clone, PartialEq)]
pub struct PyramidStep {
    /// 0 for the kernel, then 1, 2, … in the order of the transform.
    pub index: usize,
    pub kind: StepKind,
    /// The level ℓ whose coefficients the step transformed (into φ and ψ of
    /// level ℓ − 1); the finest level L for the kernel.
    pub level: u32,
    /// The side of the block the step transformed, 2^ℓ·M (n·M for the kernel).
    pub block: usize,
    /// The whole tableau after the step.
    pub matrix: Array2<f64>,
}

impl PyramidStep {
    /// The file stem: `step_00_kernel`, `step_01_rows_level_5`, `step_02_columns_level_5`, …
    pub fn stem(&self) -> String {
        match self.kind {
            StepKind::Kernel => format!("step_{:02}_kernel", self.index),
            k => format!("step_{:02}_{}_level_{}", self.index, k.name(), self.level),
        }
    }

    /// A short label: `kernel (level 5)`, `rows: level 5 → 4`.
    pub fn label(&self) -> String {
        match self.kind {
            StepKind::Kernel => format!("kernel, level {}", self.level),
            k => format!("{}: level {} → {}", k.name(), self.level, self.level - 1),
        }
    }

    /// What the step did, in one short sentence.
    pub fn description(&self) -> String {
        let (b, h) = (self.block, self.block / 2);
        let (l, lower) = (self.level, self.level.saturating_sub(1));
        match self.kind {
            StepKind::Kernel => format!(
                "the finest-level Galerkin matrix of level {l} (rows: receiver s, columns: source t)"
            ),
            StepKind::Rows => format!(
                "XformUp of rows 0–{}: columns 0–{} now hold φ(t), {h}–{} ψ(t) of level {lower}",
                b - 1,
                h - 1,
                b - 1
            ),
            StepKind::Columns => format!(
                "XformUp of columns 0–{}: rows 0–{} now hold φ(s), {h}–{} ψ(s) of level {lower}",
                b - 1,
                h - 1,
                b - 1
            ),
        }
    }

    /// The tableau's block edges finished so far (drawn as grey lines).
    pub fn finished_edges(&self, m: usize) -> Vec<usize> {
        let size = self.matrix.nrows();
        let done = match self.kind {
            StepKind::Columns => self.block / 2,
            _ => self.block,
        };
        tableau_edges(size, m)
            .into_iter()
            .filter(|&e| e >= done)
            .collect()
    }
}

/// A matrix the step-by-step pyramid cannot take.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StepsError {
    #[error("the pyramid needs a square matrix of side 2^L·M (M = {m}); got {rows}×{cols}")]
    Shape { rows: usize, cols: usize, m: usize },
    #[error("a plot failed: {0}")]
    Plot(#[from] PlotError),
    #[error("writing `{path}` failed: {message}")]
    Io { path: String, message: String },
}

fn io_err(path: &Path, e: std::io::Error) -> StepsError {
    StepsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The side of `a` if it is a square 2^L·M matrix.
fn check(a: &Array2<f64>, m: usize) -> Result<usize, StepsError> {
    let (rows, cols) = a.dim();
    let n = rows;
    if rows != cols || rows == 0 || !n.is_multiple_of(m) || !(n / m).is_power_of_two() {
        return Err(StepsError::Shape { rows, cols, m });
    }
    Ok(n)
}

/// One step on the top-left `block`×`block` corner of `a`, in place: XformUp
/// (`up = true`) or XformDown of the first `block` entries of rows (or
/// columns) 0..block, with the filters of the kernel ([`CoeffKind::Dual`]).
/// Up writes `[smooth | detail]`; down reads that layout back.
///
/// # Panics
/// If `block` is not a multiple of 2M or exceeds the matrix.
pub fn step(f: &Filters, a: &mut Array2<f64>, kind: StepKind, block: usize, up: bool) {
    let m = f.m;
    assert!(
        block.is_multiple_of(2 * m) && block <= a.nrows() && block <= a.ncols(),
        "block {block} must be a multiple of 2M = {} within the matrix",
        2 * m
    );
    let h = block / 2;
    let mut v = vec![0.0; block];
    for i in 0..block {
        for (k, x) in v.iter_mut().enumerate() {
            *x = match kind {
                StepKind::Columns => a[[k, i]],
                _ => a[[i, k]],
            };
        }
        let out = if up {
            let (s, d) = xform_up(f, &v);
            [s, d].concat()
        } else {
            xform_down(f, &v[..h], &v[h..])
        };
        for (k, x) in out.into_iter().enumerate() {
            match kind {
                StepKind::Columns => a[[k, i]] = x,
                _ => a[[i, k]] = x,
            }
        }
    }
}

/// Undoes `s` (a Rows or Columns step) on a copy of its tableau: XformDown
/// on the same rows or columns. The result is the previous step's tableau.
pub fn step_down(basis: &Basis, s: &PyramidStep) -> Array2<f64> {
    let f = Filters::new(basis, CoeffKind::Dual);
    let mut a = s.matrix.clone();
    if s.kind != StepKind::Kernel {
        step(&f, &mut a, s.kind, s.block, false);
    }
    a
}

/// Calls `visit` with every tableau of the non-standard PyramidUp of
/// `kernel`: the kernel (step 0), then rows and columns level by level
/// down to the root's M×M φφ block. The last tableau is the non-standard
/// transform of [`crate::transform::nonstandard_up`] (to rounding).
/// Only the current tableau is kept in memory.
pub fn for_each_step<E: From<StepsError>>(
    basis: &Basis,
    kernel: &Array2<f64>,
    mut visit: impl FnMut(&PyramidStep) -> Result<(), E>,
) -> Result<(), E> {
    let m = basis.m();
    let n = check(kernel, m)?;
    let levels = (n / m).trailing_zeros();
    let f = Filters::new(basis, CoeffKind::Dual);
    let mut cur = PyramidStep {
        index: 0,
        kind: StepKind::Kernel,
        level: levels,
        block: n,
        matrix: kernel.as_standard_layout().into_owned(),
    };
    visit(&cur)?;
    let mut block = n;
    for level in (1..=levels).rev() {
        for kind in [StepKind::Rows, StepKind::Columns] {
            step(&f, &mut cur.matrix, kind, block, true);
            cur.index += 1;
            cur.kind = kind;
            cur.level = level;
            cur.block = block;
            visit(&cur)?;
        }
        block /= 2;
    }
    Ok(())
}

/// Every tableau of the pyramid at once (2L + 1 matrices; see [`for_each_step`]).
pub fn pyramid_steps(basis: &Basis, kernel: &Array2<f64>) -> Result<Vec<PyramidStep>, StepsError> {
    let mut v = Vec::new();
    for_each_step::<StepsError>(basis, kernel, |s| {
        v.push(s.clone());
        Ok(())
    })?;
    Ok(v)
}

/// What [`write_steps`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct StepsWritten {
    /// The file stems of the steps, in order.
    pub stems: Vec<String>,
    /// The largest |c| of each step's tableau.
    pub max_abs: Vec<f64>,
}

/// Writes `step_XX_*.png` and `step_XX.csv` for every step of the pyramid
/// of `kernel` into `dir`, then `pyramid_strip.png` (every step side by
/// side, small) and `steps.csv` (step, name, kind, level, block, max_abs).
/// `what` names the pair in the captions (e.g. "parallel.json receiver × emitter").
pub fn write_steps(
    dir: &Path,
    basis: &Basis,
    kernel: &Array2<f64>,
    what: &str,
) -> Result<StepsWritten, StepsError> {
    write_steps_as(dir, "", basis, kernel, what, true)
}

/// [`write_steps`] with a suffix on the strip's name (`pyramid_strip{suffix}.png`);
/// `per_step = false` writes only the strip and the long-format CSV
/// `pyramid_steps{suffix}.csv` (step, row, col, value), for the notebook.
pub(crate) fn write_steps_as(
    dir: &Path,
    suffix: &str,
    basis: &Basis,
    kernel: &Array2<f64>,
    what: &str,
    per_step: bool,
) -> Result<StepsWritten, StepsError> {
    let m = basis.m();
    let size = check(kernel, m)?;
    let name = if basis.name() == "haar" {
        "Haar".to_string()
    } else {
        basis.name().to_uppercase()
    };
    let total = 2 * (size / m).trailing_zeros() as usize;
    let mut panels: Vec<image::RgbImage> = Vec::new();
    let mut written = StepsWritten {
        stems: Vec::new(),
        max_abs: Vec::new(),
    };
    let mut long_rows: Vec<Vec<String>> = Vec::new();
    let result = for_each_step::<StepsError>(basis, kernel, |s| {
        let edges = s.finished_edges(m);
        let max = s.matrix.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if per_step {
            let png = dir.join(format!("{}.png", s.stem()));
            let options = DotPlotOptions {
                block_edges: edges.clone(),
                ..DotPlotOptions::default()
            };
            dot_plot_with(
                &png,
                &s.matrix,
                &format!("{name} pyramid of {what}, step {} of {total}", s.index),
                &format!("{}: {}", s.kind.name(), s.description()),
                &options,
            )?;
            let csv = dir.join(format!("step_{:02}.csv", s.index));
            write_matrix_csv_atomic(&csv, &s.matrix).map_err(|e| io_err(&csv, e))?;
        } else {
            for ((r, c), &v) in s.matrix.indexed_iter() {
                long_rows.push(vec![
                    s.index.to_string(),
                    r.to_string(),
                    c.to_string(),
                    fmt_f64(v),
                ]);
            }
        }
        // The strip's panel: the same dot plot with the matrix large, cropped
        // before its legend (the step PNGs carry it), its header redrawn as
        // the step's title centred on the crop, then scaled by 3/4.
        let options = DotPlotOptions {
            block_edges: edges,
            size: (800, 520),
            ..DotPlotOptions::default()
        };
        let plot = crate::plot::dot_plot_png(&s.matrix, "", "", &options)?;
        let img = image::load_from_memory(&plot.png)
            .map_err(|e| StepsError::Io {
                path: format!("{} (strip panel)", s.stem()),
                message: e.to_string(),
            })?
            .to_rgb8();
        let width = (plot.layout.panel_x().ceil() as u32).min(img.width());
        let crop = image::imageops::crop_imm(&img, 0, 0, width, img.height()).to_image();
        let crop =
            crate::plot::pyramid::retitle(&crop, 100, &format!("{}  {}", s.index, s.label()))?;
        panels.push(image::imageops::resize(
            &crop,
            crop.width() * 3 / 4,
            crop.height() * 3 / 4,
            image::imageops::FilterType::Triangle,
        ));
        written.stems.push(s.stem());
        written.max_abs.push(max);
        Ok(())
    });
    result?;
    let columns = if panels.len() <= 6 {
        panels.len()
    } else {
        panels.len().div_ceil(2)
    };
    image_grid(
        &dir.join(format!("pyramid_strip{suffix}.png")),
        &format!(
            "The non-standard {name} pyramid step by step: from the kernel (Fig 5) to {}",
            match basis.name() {
                "haar" => "Fig 6",
                "f2" => "Fig 7",
                _ => "its transform",
            }
        ),
        &format!(
            "{what}, {size}×{size}; each level: XformUp of every row, then of every column; grey lines: finished blocks"
        ),
        &panels,
        columns,
    )?;
    if per_step {
        let csv = dir.join("steps.csv");
        let mut sizes = Vec::new();
        for_each_step::<StepsError>(basis, kernel, |s| {
            sizes.push((s.kind, s.level, s.block));
            Ok(())
        })?;
        write_csv_atomic(
            &csv,
            Some(&["step", "name", "kind", "level", "block", "max_abs"]),
            written
                .stems
                .iter()
                .zip(&written.max_abs)
                .zip(&sizes)
                .enumerate()
                .map(|(i, ((stem, max), (kind, level, block)))| {
                    vec![
                        i.to_string(),
                        stem.clone(),
                        kind.name().to_string(),
                        level.to_string(),
                        block.to_string(),
                        fmt_f64(*max),
                    ]
                }),
        )
        .map_err(|e| io_err(&csv, e))?;
    } else {
        let csv = dir.join(format!("pyramid_steps{suffix}.csv"));
        write_csv_atomic(&csv, Some(&["step", "row", "col", "value"]), long_rows)
            .map_err(|e| io_err(&csv, e))?;
    }
    Ok(written)
}

/// The 1D pyramid of one function: its inner products with the φ of every
/// level and the ψ of every level below (Fig 2's averaging and
/// differencing, with the kernel's filters S: [`CoeffKind::Dual`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionPyramid {
    /// `phi[i]`: ⟨f, φ_{i,j,a}⟩, 2^i·M entries (node-major), i = 0..=L.
    pub phi: Vec<Vec<f64>>,
    /// `psi[i]`: ⟨f, ψ_{i,j,a}⟩, 2^i·M entries, i = 0..L.
    pub psi: Vec<Vec<f64>>,
}

/// ⟨f, φ_{L,j,a}⟩ for every node j of level L and smooth function a, by a
/// composite Gauss rule (exact for polynomial pieces of degree < 16 on
/// every sub-box of width 2^-L/(2M), so flatlets' boxes are respected).
pub fn finest_inner_products(basis: &Basis, levels: u32, f: impl Fn(f64) -> f64) -> Vec<f64> {
    let m = basis.m();
    let n = 1usize << levels;
    let h = 1.0 / n as f64;
    let rule = composite_rule(2 * m, 8);
    let mut phi = vec![0.0; m];
    let mut out = vec![0.0; n * m];
    for j in 0..n {
        for (&u, &w) in rule.nodes.iter().zip(&rule.weights) {
            basis.eval_phi(u, &mut phi);
            let fx = f((j as f64 + u) * h);
            for a in 0..m {
                out[j * m + a] += w * fx * phi[a] * h.sqrt();
            }
        }
    }
    out
}

/// The pyramid of the finest inner products `finest` (2^L·M entries).
pub fn function_pyramid(basis: &Basis, finest: &[f64]) -> FunctionPyramid {
    let p = pull(&Filters::new(basis, CoeffKind::Dual), finest);
    FunctionPyramid {
        phi: p.phi,
        psi: p.psi,
    }
}

/// The orthogonal projection P_i f = Σ ⟨f, φ_{i,j,a}⟩ φ_{i,j,a} at `s`
/// (the φ of one level are orthonormal for both families).
pub fn projection_at(basis: &Basis, level: u32, coeffs: &[f64], s: f64) -> f64 {
    let m = basis.m();
    let n = 1usize << level;
    let x = s.clamp(0.0, 1.0) * n as f64;
    let j = (x.floor() as usize).min(n - 1);
    let mut phi = vec![0.0; m];
    basis.eval_phi(x - j as f64, &mut phi);
    let scale = (n as f64).sqrt();
    (0..m).map(|a| coeffs[j * m + a] * phi[a] * scale).sum()
}

/// The irradiance of the parallel scene's receiver from its emitter, at
/// parameter s: the exact point-to-segment form factor (emission 1).
pub fn parallel_irradiance(scene: &Scene, s: f64) -> f64 {
    let (r, e) = (&scene.segments[0], &scene.segments[1]);
    point_to_segment(r.point(s), r.normal(), e.from, e.to)
}
