//! Dot plots of matrices, after the paper's Figs 5–7: one filled dot per
//! entry c, rows running down the page as in a printed matrix (row 0 on top).
//!
//! The dot's size encodes r = |c| / max|c| through a [`DotScale`]:
//! - [`DotScale::Log`] (the default), over D decades (D = 6): the dot's
//!   *diameter* ∝ D + log₁₀ r, so the largest entry gets a full dot, each
//!   decade down takes 1/D of the full diameter off (10⁻³·max: half the
//!   diameter, 10⁻⁴·max: a third), and nothing is drawn under 10⁻ᴰ·max.
//!   A wavelet tableau's coefficients span many decades; this shows every
//!   block holding coefficients above 10⁻⁴·max, and still shows the decay
//!   from level to level (about a factor 4 per level for Haar's β and γ)
//!   as shrinking dots. (Area linear in log₁₀ r would show even smaller
//!   entries, but makes every dot from 10⁻³·max up look alike.)
//! - [`DotScale::Area`]: area ∝ r, the paper's mapping. Darkness is
//!   faithful, but everything under about 10⁻³·max is invisible.
//!
//! Sign is colour: dark blue for c > 0, dark red for c < 0, both darker than
//! half of white, so a full dot counts as ink on a grey-scale print. With
//! `strong = Some(eps)` the entries with |c| > eps·max keep the dark colours
//! (exactly those that bottom-up thresholding keeps,
//! [`crate::transform::threshold`]) and the others are drawn in light ones.
//!
//! With `tableau = Some(M)` the matrix is a non-standard tableau
//! ([`crate::transform::tableau`]): each block is outlined in light grey,
//! β_j are named above their columns, φφ and γ_j beside their rows, and a
//! key beside the plot names every block, the α_j in the middle included.
//! Labels, ticks and the legend (reference dots of the mapping at true size)
//! stay outside the cells: inside them there is nothing but dots.
//!
//! The dots are rasterised after plotters has drawn the rest, straight into
//! the pixel buffer with sub-pixel centres and radii and anti-aliased edges
//! (plotters' circles have whole-pixel radii). A dot smaller than a pixel
//! deposits its exact area of colour, so darkness stays proportional to area
//! however small the dots.

use std::path::Path;

use ndarray::Array2;
use plotters::prelude::*;

use super::canvas::{bold, centered_text, render_png_bytes, write_png, PlotError, FONT};
use super::dots_decor::{self, LegendDot};
use super::raster::Canvas;
use crate::transform::tableau_blocks;

pub use super::dots_layout::{dot_plot_size, dot_plot_size_for, DotLayout, PixelRect};
pub use super::dots_scale::{DotScale, NEGATIVE, NEGATIVE_FAINT, POSITIVE, POSITIVE_FAINT};

/// Options for [`dot_plot_with`].
#[derive(Debug, Clone, PartialEq)]
pub struct DotPlotOptions {
    /// Indices at which a new block starts, in both rows and columns: a thin
    /// grey line across the whole matrix before each listed row and column;
    /// 0 and values ≥ the size are ignored. Not used with `tableau`, whose
    /// blocks are outlined one by one.
    pub block_edges: Vec<usize>,
    /// Entries with |entry| < `threshold · max |entry|` are not drawn.
    pub threshold: f64,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
    /// The largest dot's diameter as a fraction of the cell size.
    pub max_dot: f64,
    /// How dot size encodes magnitude.
    pub scale: DotScale,
    /// Draw entries with |c| > strong·max dark and the others light.
    pub strong: Option<f64>,
    /// The matrix is a non-standard tableau of an M-shape basis: outline,
    /// label and key its blocks.
    pub tableau: Option<usize>,
}

impl Default for DotPlotOptions {
    fn default() -> Self {
        DotPlotOptions {
            block_edges: Vec::new(),
            threshold: 1e-6,
            size: DEFAULT_SIZE,
            max_dot: 0.92,
            scale: DotScale::default(),
            strong: None,
            tableau: None,
        }
    }
}

impl DotPlotOptions {
    /// The default plot of a `rows × cols` matrix: the default scale, in an
    /// image sized by [`dot_plot_size`].
    pub fn for_matrix(rows: usize, cols: usize) -> DotPlotOptions {
        DotPlotOptions {
            size: dot_plot_size(rows, cols, DEFAULT_SIZE),
            ..DotPlotOptions::default()
        }
    }

    /// The default plot of a `size × size` non-standard tableau of an
    /// M-shape basis: [`DotPlotOptions::for_matrix`] with its blocks named.
    pub fn for_tableau(size: usize, m: usize) -> DotPlotOptions {
        DotPlotOptions {
            tableau: Some(m),
            ..DotPlotOptions::for_matrix(size, size)
        }
    }
}

/// The default image size of a dot plot: a 900-pixel square for the cells,
/// titles above, axes below and right, the legend and block key on the right.
pub const DEFAULT_SIZE: (u32, u32) = (1372, 1102);

/// A rendered dot plot: the PNG and where its cells are.
#[derive(Debug, Clone)]
pub struct DotPlot {
    pub png: Vec<u8>,
    pub layout: DotLayout,
}

/// A dot plot of `matrix` (Figs 5–7) with a title and a subtitle line (for
/// example the basis name and the size), written as a PNG to `path`.
pub fn dot_plot(
    path: &Path,
    matrix: &Array2<f64>,
    title: &str,
    subtitle: &str,
) -> Result<(), PlotError> {
    dot_plot_with(path, matrix, title, subtitle, &DotPlotOptions::default())
}

/// [`dot_plot`] with thin grey lines before the rows and columns in
/// `block_edges`.
pub fn dot_plot_with_blocks(
    path: &Path,
    matrix: &Array2<f64>,
    title: &str,
    subtitle: &str,
    block_edges: &[usize],
) -> Result<(), PlotError> {
    let options = DotPlotOptions {
        block_edges: block_edges.to_vec(),
        ..DotPlotOptions::default()
    };
    dot_plot_with(path, matrix, title, subtitle, &options)
}

/// A dot plot with explicit [`DotPlotOptions`], written to `path`.
pub fn dot_plot_with(
    path: &Path,
    matrix: &Array2<f64>,
    title: &str,
    subtitle: &str,
    options: &DotPlotOptions,
) -> Result<(), PlotError> {
    let plot = dot_plot_png(matrix, title, subtitle, options)?;
    write_png(path, &plot.png)
}

/// Renders a dot plot in memory: the PNG's bytes and the layout of its cells.
pub fn dot_plot_png(
    matrix: &Array2<f64>,
    title: &str,
    subtitle: &str,
    options: &DotPlotOptions,
) -> Result<DotPlot, PlotError> {
    let (nr, nc) = matrix.dim();
    check(matrix, options)?;
    let max = matrix.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = options.scale;
    let cut = options.threshold.max(scale.floor()) * max;
    let drawn =
        |v: f64| v.abs() >= cut && v.abs() > 0.0 && scale.area_fraction(v.abs() / max) > 0.0;
    let count = matrix.iter().filter(|&&v| drawn(v)).count();
    let strong_cut = options.strong.map(|e| e * max);
    let mut info = format!(
        "max |c| = {};  {} of {} entries drawn;  {}",
        short(max),
        count,
        nr * nc,
        scale.describe()
    );
    if let (Some(e), Some(cut)) = (options.strong, strong_cut) {
        let strong = matrix.iter().filter(|v| v.abs() > cut).count();
        info.push_str(&format!(
            ";  dark: the {strong} with |c| > {}·max",
            short(e)
        ));
    }
    let layout = DotLayout::new(nr, nc, options.size);
    let blocks = match options.tableau {
        Some(m) => tableau_blocks(nr, m).unwrap_or_default(),
        None => Vec::new(),
    };
    let rmax = 0.5 * options.max_dot * layout.cell;

    let draw = |root: &super::canvas::Area| -> Result<Vec<LegendDot>, PlotError> {
        centered_text(root, title, 12, &bold(26.0).color(&BLACK))?;
        centered_text(root, subtitle, 48, &(FONT, 18).into_font().color(&BLACK))?;
        centered_text(
            root,
            &info,
            80,
            &(FONT, 14).into_font().color(&RGBColor(80, 80, 80)),
        )?;
        if blocks.is_empty() {
            dots_decor::edge_lines(root, &layout, &options.block_edges)?;
        } else {
            dots_decor::block_outlines(root, &layout, &blocks)?;
            dots_decor::block_labels(root, &layout, &blocks)?;
        }
        let ticks = match options.tableau {
            Some(m) => tableau_ticks(nr.max(nc), m),
            None => even_ticks(nr.max(nc)),
        };
        dots_decor::axes(root, &layout, &ticks)?;
        let mut legend = dots_decor::legend(root, &layout, scale, options.strong, rmax)?;
        if let Some(m) = options.tableau {
            let y = legend.bottom + 26.0;
            dots_decor::block_key(root, &layout, &blocks, m, y)?;
        }
        Ok(std::mem::take(&mut legend.dots))
    };

    let post = |legend: Vec<LegendDot>, buf: &mut [u8]| {
        let (width, height) = options.size;
        let mut canvas = Canvas::new(buf, width, height);
        for d in legend {
            canvas.disc_in(d.cx, d.cy, d.r, d.color);
        }
        if max <= 0.0 {
            return;
        }
        for ((r, c), &v) in matrix.indexed_iter() {
            if !drawn(v) {
                continue;
            }
            let faint = strong_cut.is_some_and(|cut| v.abs() <= cut);
            let color = match (v > 0.0, faint) {
                (true, false) => POSITIVE,
                (false, false) => NEGATIVE,
                (true, true) => POSITIVE_FAINT,
                (false, true) => NEGATIVE_FAINT,
            };
            let (cx, cy) = layout.cell_centre(r, c);
            let radius = rmax * scale.area_fraction(v.abs() / max).sqrt();
            canvas.disc_in(cx, cy, radius, color);
        }
    };

    let png = render_png_bytes(options.size, draw, post)?;
    Ok(DotPlot { png, layout })
}

fn check(matrix: &Array2<f64>, options: &DotPlotOptions) -> Result<(), PlotError> {
    let (nr, nc) = matrix.dim();
    let bad = |msg: String| Err(PlotError::InvalidInput(msg));
    if nr == 0 || nc == 0 {
        return bad(format!("dot plot of an empty {nr}×{nc} matrix"));
    }
    if let Some(v) = matrix.iter().find(|v| !v.is_finite()) {
        return bad(format!(
            "dot plot of a matrix with a non-finite entry ({v})"
        ));
    }
    if !(options.max_dot > 0.0 && options.max_dot <= 1.0) {
        return bad(format!(
            "dot size {} must lie in (0, 1] (a fraction of the cell)",
            options.max_dot
        ));
    }
    if !options.threshold.is_finite() {
        return bad(format!("threshold {} is not finite", options.threshold));
    }
    if let DotScale::Log { decades } = options.scale {
        if !(1..=15).contains(&decades) {
            return bad(format!(
                "log dot scale over {decades} decades: expected 1 to 15"
            ));
        }
    }
    if let Some(e) = options.strong {
        if !(e.is_finite() && e >= 0.0) {
            return bad(format!("strong threshold {e} must be a finite number ≥ 0"));
        }
    }
    if let Some(m) = options.tableau {
        if nr != nc || tableau_blocks(nr, m).is_none() {
            return bad(format!(
                "a {nr}×{nc} matrix is not a non-standard tableau of a {m}-shape basis (size M·2^L)"
            ));
        }
    }
    Ok(())
}

/// Tick positions of a tableau: the first index of every block band.
fn tableau_ticks(size: usize, m: usize) -> Vec<usize> {
    let mut t = vec![0];
    let mut e = m;
    while e <= size {
        t.push(e);
        e *= 2;
    }
    t
}

/// About eight evenly spaced ticks and the end.
fn even_ticks(size: usize) -> Vec<usize> {
    let step = (size / 8).max(1);
    let mut t: Vec<usize> = (0..=size).step_by(step).collect();
    if t.last() != Some(&size) {
        t.push(size);
    }
    t
}

/// A magnitude with four significant digits, exponent form when far from 1.
fn short(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&x.abs()) {
        format!("{:.4}", x)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{:.0e}", x)
    }
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    /// A smooth kernel-like matrix with a strong diagonal, like Fig 5.
    fn sample(n: usize) -> Array2<f64> {
        Array2::from_shape_fn((n, n), |(i, j)| {
            let s = (i as f64 + 0.5) / n as f64;
            let t = (j as f64 + 0.5) / n as f64;
            let d = 0.1;
            d * d / (2.0 * ((s - t).powi(2) + d * d).powf(1.5)) / n as f64
        })
    }

    #[test]
    fn dot_plot_writes_png_of_requested_size() {
        let dir = scratch("dots");
        let path = dir.join("dots_64.png");
        dot_plot(&path, &sample(64), "Form factors", "box basis, 64 × 64").unwrap();
        check_png(&path, DEFAULT_SIZE);
    }

    #[test]
    fn dot_plot_256_with_blocks() {
        let dir = scratch("dots-blocks");
        let path = dir.join("dots_256_blocks.png");
        let n = 256;
        let mut m = sample(n);
        m[[0, 0]] *= -3.0;
        let edges: Vec<usize> = (0..8).map(|l| 1 << l).collect();
        dot_plot_with_blocks(&path, &m, "Blocks", "256 × 256", &edges).unwrap();
        check_png(&path, DEFAULT_SIZE);
    }

    #[test]
    fn paper_figures_5_to_7() {
        // Fig 5: the box-basis matrix; Figs 6, 7: its non-standard transform
        // into Haar and F2, as labelled tableaux.
        use crate::basis::Basis;
        use crate::transform::{nonstandard::nonstandard_up, CoeffKind};
        let dir = scratch("dots-paper");
        let n = 64;
        let k = sample(n);
        let p5 = dir.join("fig5_boxes.png");
        dot_plot(&p5, &k, "Flatland form factors", "box basis, 64 × 64").unwrap();
        check_png(&p5, DEFAULT_SIZE);
        for (name, fig) in [("haar", 6), ("f2", 7)] {
            let basis = Basis::from_name(name).unwrap();
            let mut w = k.clone();
            nonstandard_up(&basis, CoeffKind::Dual, &mut w);
            let path = dir.join(format!("fig{fig}_{name}.png"));
            let sub = format!("non-standard {} tableau, {n} × {n}", name.to_uppercase());
            let options = DotPlotOptions {
                tableau: Some(basis.m()),
                strong: Some(1e-3),
                ..DotPlotOptions::default()
            };
            dot_plot_with(&path, &w, "Flatland form factors", &sub, &options).unwrap();
            check_png(&path, DEFAULT_SIZE);
        }
    }

    #[test]
    fn dot_plot_rejects_bad_input() {
        let dir = scratch("dots-bad");
        let p = dir.join("x.png");
        assert!(matches!(
            dot_plot(&p, &Array2::zeros((0, 3)), "", ""),
            Err(PlotError::InvalidInput(_))
        ));
        let mut m = Array2::zeros((2, 2));
        m[[1, 1]] = f64::NAN;
        assert!(matches!(
            dot_plot(&p, &m, "", ""),
            Err(PlotError::InvalidInput(_))
        ));
        let bad_tableau = DotPlotOptions {
            tableau: Some(2),
            ..DotPlotOptions::default()
        };
        assert!(matches!(
            dot_plot_with(&p, &Array2::zeros((6, 6)), "", "", &bad_tableau),
            Err(PlotError::InvalidInput(_))
        ));
        let bad_scale = DotPlotOptions {
            scale: DotScale::Log { decades: 0 },
            ..DotPlotOptions::default()
        };
        assert!(matches!(
            dot_plot_with(&p, &Array2::ones((4, 4)), "", "", &bad_scale),
            Err(PlotError::InvalidInput(_))
        ));
        assert!(!p.exists());
    }

    #[test]
    fn log_scale_areas() {
        let s = DotScale::Log { decades: 6 };
        assert!((s.area_fraction(1.0) - 1.0).abs() < 1e-15);
        assert!((s.area_fraction(1e-3) - 0.25).abs() < 1e-15);
        assert!((s.area_fraction(1e-4) - 1.0 / 9.0).abs() < 1e-15);
        assert_eq!(s.area_fraction(1e-7), 0.0);
        assert_eq!(DotScale::Area.area_fraction(0.25), 0.25);
        assert_eq!(super::super::canvas::pow10(-6), "10⁻⁶");
    }

    /// The ink of the dot in the cell at (row, col): Σ (1 − luminance).
    fn cell_ink(img: &image::RgbImage, layout: &DotLayout, row: usize, col: usize) -> f64 {
        layout
            .cell_rect(row, col)
            .pixels()
            .map(|(x, y)| {
                let p = img.get_pixel(x, y).0;
                1.0 - (0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64) / 255.0
            })
            .sum()
    }

    #[test]
    fn dot_area_tracks_the_scale() {
        // Area scale: an entry of 1/4 has a quarter of the ink of the largest.
        // Log scale over six decades: an entry of 10⁻³ has half the diameter.
        let mut m = Array2::zeros((4, 4));
        m[[0, 0]] = 1.0;
        m[[3, 3]] = 0.25;
        m[[1, 2]] = -1e-3;
        for (scale, row, col, want) in [
            (DotScale::Area, 3, 3, 0.25),
            (DotScale::Log { decades: 6 }, 1, 2, 0.25),
        ] {
            let options = DotPlotOptions {
                scale,
                ..DotPlotOptions::default()
            };
            let plot = dot_plot_png(&m, "ink", "", &options).unwrap();
            let img = image::load_from_memory(&plot.png).unwrap().to_rgb8();
            let full = cell_ink(&img, &plot.layout, 0, 0);
            let part = cell_ink(&img, &plot.layout, row, col);
            let ratio = part / full;
            assert!((ratio - want).abs() < 0.02, "{scale:?}: ink ratio {ratio}");
        }
    }
}
