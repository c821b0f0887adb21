//! Dot plots of matrices, after the paper's Figs 5–7: one filled black dot per
//! entry, its *area* proportional to |entry| / max |entry|, rows running down
//! the page as in a printed matrix (row 0 at the top).
//!
//! plotters draws the frame, the axes and the optional grey lines between the
//! level blocks of a wavelet tableau. The dots themselves are rasterised
//! afterwards straight into the pixel buffer, with sub-pixel centres and radii
//! and anti-aliased edges: plotters' circles have whole-pixel radii, which
//! would make the small dots of a 256×256 matrix all the same size. A dot
//! smaller than a pixel deposits its exact area of ink as grey, so the
//! picture's darkness stays proportional to the magnitudes even where dots
//! are tiny.

use std::path::Path;

use ndarray::Array2;
use plotters::prelude::*;

use super::raster::Canvas;
use super::{bold, centered_text, render_png, PlotError, FONT};

/// Options for [`dot_plot_with`].
#[derive(Debug, Clone, PartialEq)]
pub struct DotPlotOptions {
    /// Indices at which a new block starts, in both rows and columns (for a
    /// tableau of n = 2^L: `[1, 2, 4, …, n/2]`). A thin grey line is drawn
    /// before each listed row and column; 0 and values ≥ the size are ignored.
    pub block_edges: Vec<usize>,
    /// Entries with |entry| < `threshold · max |entry|` are not drawn.
    pub threshold: f64,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
    /// The largest dot's diameter as a fraction of the cell size.
    pub max_dot: f64,
}

impl Default for DotPlotOptions {
    fn default() -> Self {
        DotPlotOptions {
            block_edges: Vec::new(),
            threshold: 1e-6,
            size: DEFAULT_SIZE,
            max_dot: 1.0,
        }
    }
}

/// The default image size of a dot plot: a square plotting area with room for
/// three lines of title above and the axes.
pub const DEFAULT_SIZE: (u32, u32) = (900, 980);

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
/// `block_edges` (the level blocks of a wavelet tableau).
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

/// A dot plot with explicit [`DotPlotOptions`].
pub fn dot_plot_with(
    path: &Path,
    matrix: &Array2<f64>,
    title: &str,
    subtitle: &str,
    options: &DotPlotOptions,
) -> Result<(), PlotError> {
    let (nr, nc) = matrix.dim();
    if nr == 0 || nc == 0 {
        return Err(PlotError::InvalidInput(format!(
            "dot plot of an empty {nr}×{nc} matrix"
        )));
    }
    if let Some(bad) = matrix.iter().find(|v| !v.is_finite()) {
        return Err(PlotError::InvalidInput(format!(
            "dot plot of a matrix with a non-finite entry ({bad})"
        )));
    }
    let max = matrix.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let cut = options.threshold.max(0.0) * max;
    let drawn = matrix
        .iter()
        .filter(|v| v.abs() >= cut && v.abs() > 0.0)
        .count();
    let info = format!(
        "dot area ∝ |entry| / max |entry|,  max |entry| = {},  {} of {} entries ≥ {:.0e}·max",
        short(max),
        drawn,
        nr * nc,
        options.threshold
    );

    let (width, height) = options.size;
    // Layout: three text lines on top, axes left and below, square cells.
    let (top, bottom, left, right) = (112i32, 78i32, 92i32, 28i32);
    let avail_w = (width as i32 - left - right).max(10) as f64;
    let avail_h = (height as i32 - top - bottom).max(10) as f64;
    let mut cell = (avail_w / nc as f64).min(avail_h / nr as f64);
    if cell >= 2.0 {
        // Whole-pixel cells put every dot at the same sub-pixel phase: no moiré.
        cell = cell.floor();
    }
    let (pw, ph) = (
        (cell * nc as f64).round() as i32,
        (cell * nr as f64).round() as i32,
    );
    let extra_x = (avail_w as i32 - pw).max(0);
    let extra_y = (avail_h as i32 - ph).max(0);

    let draw = |root: &super::Area| -> Result<Frame, PlotError> {
        centered_text(root, title, 12, &bold(26.0).color(&BLACK))?;
        centered_text(root, subtitle, 48, &(FONT, 18).into_font().color(&BLACK))?;
        centered_text(
            root,
            &info,
            78,
            &(FONT, 14).into_font().color(&RGBColor(90, 90, 90)),
        )?;

        let x_area = 58;
        let y_area = 70;
        let mut chart = ChartBuilder::on(root)
            .margin_top(top as u32)
            .margin_bottom((bottom - x_area) as u32 + extra_y as u32)
            .margin_left((left - y_area) as u32 + extra_x as u32 / 2)
            .margin_right(right as u32 + (extra_x - extra_x / 2) as u32)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(-0.5..nc as f64 - 0.5, nr as f64 - 0.5..-0.5)?;
        let int_label = |v: &f64| format!("{:.0}", v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(9)
            .y_labels(9)
            .x_label_formatter(&int_label)
            .y_label_formatter(&int_label)
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .x_desc("column index")
            .y_desc("row index")
            .draw()?;

        let grey = RGBColor(185, 185, 185);
        for &e in options.block_edges.iter().filter(|&&e| e > 0) {
            let p = e as f64 - 0.5;
            if e < nc {
                chart.draw_series(LineSeries::new(
                    [(p, -0.5), (p, nr as f64 - 0.5)],
                    grey.stroke_width(1),
                ))?;
            }
            if e < nr {
                chart.draw_series(LineSeries::new(
                    [(-0.5, p), (nc as f64 - 0.5, p)],
                    grey.stroke_width(1),
                ))?;
            }
        }
        let corner0 = chart.backend_coord(&(-0.5, -0.5));
        let corner1 = chart.backend_coord(&(nc as f64 - 0.5, nr as f64 - 0.5));
        // The frame around the matrix.
        chart.plotting_area().draw(&Rectangle::new(
            [(-0.5, -0.5), (nc as f64 - 0.5, nr as f64 - 0.5)],
            RGBColor(60, 60, 60).stroke_width(1),
        ))?;
        Ok(Frame {
            x0: corner0.0 as f64,
            y0: corner0.1 as f64,
            x1: corner1.0 as f64,
            y1: corner1.1 as f64,
        })
    };

    let post = |frame: Frame, buf: &mut [u8]| {
        if max <= 0.0 {
            return;
        }
        let mut canvas = Canvas::new(buf, width, height);
        let cw = (frame.x1 - frame.x0) / nc as f64;
        let ch = (frame.y1 - frame.y0) / nr as f64;
        let rmax = 0.5 * options.max_dot * cw.abs().min(ch.abs());
        for ((r, c), &v) in matrix.indexed_iter() {
            let a = v.abs();
            if a < cut || a == 0.0 {
                continue;
            }
            let cx = frame.x0 + (c as f64 + 0.5) * cw;
            let cy = frame.y0 + (r as f64 + 0.5) * ch;
            canvas.disc(cx, cy, rmax * (a / max).sqrt());
        }
    };

    render_png(path, (width, height), draw, post)
}

/// The pixel position of the matrix frame (continuous pixel coordinates:
/// pixel (i, j) covers [i, i+1) × [j, j+1)).
struct Frame {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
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
        format!("{:.3e}", x)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, scratch};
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
        // into Haar and F2, with the tableau's level blocks outlined.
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
            let m = basis.m();
            let edges: Vec<usize> = (0..).map(|l| m << l).take_while(|&e| e < n).collect();
            let path = dir.join(format!("fig{fig}_{name}.png"));
            let sub = format!("non-standard {} tableau, {n} × {n}", name.to_uppercase());
            dot_plot_with_blocks(&path, &w, "Flatland form factors", &sub, &edges).unwrap();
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
        assert!(!p.exists());
    }

    #[test]
    fn dot_area_tracks_magnitude() {
        // One entry 1, one entry 1/4: the second dot has a quarter of the ink.
        let dir = scratch("dots-ink");
        let path = dir.join("ink.png");
        let mut m = Array2::zeros((4, 4));
        m[[0, 0]] = 1.0;
        m[[3, 3]] = 0.25;
        dot_plot(&path, &m, "ink", "").unwrap();
        let img = check_png(&path, DEFAULT_SIZE);
        let (w, h) = img.dimensions();
        // Ink in the upper-left and lower-right quarters of the frame.
        let ink = |x0: u32, x1: u32, y0: u32, y1: u32| -> f64 {
            let mut s = 0.0;
            for y in y0..y1 {
                for x in x0..x1 {
                    s += 1.0 - img.get_pixel(x, y).0[0] as f64 / 255.0;
                }
            }
            s
        };
        let _ = h;
        // The frame spans roughly [92, w−28] × [112, 112 + that width].
        let (fx0, fx1, fy0) = (92u32, w - 28, 112u32);
        let cell = (fx1 - fx0) / 4;
        let a = ink(fx0 + 4, fx0 + cell - 4, fy0 + 4, fy0 + cell - 4);
        let b = ink(
            fx0 + 3 * cell + 4,
            fx1 - 4,
            fy0 + 3 * cell + 4,
            fy0 + 4 * cell - 4,
        );
        let ratio = b / a;
        assert!((ratio - 0.25).abs() < 0.02, "ink ratio {ratio}");
    }
}
