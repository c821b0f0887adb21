//! Basis shapes on the unit node: the smooth and detail functions of a basis
//! (the paper's Figs 3 and 4) and the construction of the Haar basis from
//! boxes (Fig 2).

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{bold, centered_text, render_png, subscript, Area, PlotError, FONT};
use super::raster::{Canvas, PixelMap, Stroke};
use crate::basis::Basis;

/// Samples per function in [`basis_plot`]: at the midpoints (i + ½)/N, so a
/// jump between samples is drawn as a (nearly) vertical segment and never
/// sampled exactly on a box edge.
const SAMPLES: usize = 800;

/// Splits `text` into lines of at most about `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The image size of [`basis_plot`] for a basis with M functions per node.
pub fn basis_plot_size(m: usize) -> (u32, u32) {
    let w = (150 + 250 * m as u32).clamp(700, 1160);
    (w, 720)
}

/// Figs 3–4: the M smooth functions φ_1..φ_M (top row) and the M detail
/// functions ψ_1..ψ_M (bottom row) of `basis` on the unit node [0, 1], all
/// on one vertical scale, with `caption` (wrapped) below. A dashed line marks
/// s = ½, where the two children of the node meet.
pub fn basis_plot(path: &Path, basis: &Basis, caption: &str) -> Result<(), PlotError> {
    let m = basis.m();
    let (width, height) = basis_plot_size(m);
    let xs: Vec<f64> = (0..SAMPLES)
        .map(|i| (i as f64 + 0.5) / SAMPLES as f64)
        .collect();
    let mut phi = vec![vec![0.0; SAMPLES]; m];
    let mut psi = vec![vec![0.0; SAMPLES]; m];
    let mut buf = vec![0.0; m];
    for (k, &s) in xs.iter().enumerate() {
        basis.eval_phi(s, &mut buf);
        for a in 0..m {
            phi[a][k] = buf[a];
        }
        basis.eval_psi(s, &mut buf);
        for a in 0..m {
            psi[a][k] = buf[a];
        }
    }
    let ymax = phi
        .iter()
        .chain(psi.iter())
        .flatten()
        .fold(0.0f64, |acc, v| acc.max(v.abs()));
    if !ymax.is_finite() || ymax == 0.0 {
        return Err(PlotError::InvalidInput(format!(
            "basis `{}` evaluates to zero or non-finite values",
            basis.name()
        )));
    }
    let ylim = nice_limit(ymax * 1.08);
    let title = format!(
        "{} basis ({}), M = {}",
        basis.display_name(),
        basis.family_description(),
        m
    );
    let caption_lines = wrap(caption, (width as usize / 10).max(40));

    let draw = |root: &Area| -> Result<Vec<Stroke>, PlotError> {
        centered_text(root, &title, 12, &bold(24.0).color(&BLACK))?;
        let caption_h = 14 + 24 * caption_lines.len() as i32;
        let (_, body) = root.split_vertically(52);
        let (body, foot) = body.split_vertically(height as i32 - 52 - caption_h);
        for (i, line) in caption_lines.iter().enumerate() {
            centered_text(
                &foot,
                line,
                4 + 24 * i as i32,
                &(FONT, 17).into_font().color(&BLACK),
            )?;
        }
        let (labels, grid) = body.split_horizontally(44);
        let rows = grid.split_evenly((2, m));
        let (_, lh) = labels.dim_in_pixel();
        let row_label = (FONT, 20)
            .into_font()
            .transform(FontTransform::Rotate270)
            .color(&BLACK);
        let row_label = row_label.pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
        labels.draw_text("smooth φ", &row_label, (22, lh as i32 / 4))?;
        labels.draw_text("detail ψ", &row_label, (22, 3 * lh as i32 / 4))?;
        let mut strokes = Vec::with_capacity(2 * m);
        for a in 0..m {
            let phi_label = format!("φ{}", subscript(a + 1));
            let psi_label = format!("ψ{}", subscript(a + 1));
            strokes.push(panel(&rows[a], &phi_label, &xs, &phi[a], ylim, false)?);
            strokes.push(panel(&rows[m + a], &psi_label, &xs, &psi[a], ylim, true)?);
        }
        Ok(strokes)
    };
    let post = |strokes: Vec<Stroke>, buf: &mut [u8]| {
        let mut canvas = Canvas::new(buf, width, height);
        for s in &strokes {
            canvas.stroke(s);
        }
    };
    render_png(path, (width, height), draw, post)
}

/// A limit ≥ `x` that is a round number (1, 1.5, 2, 2.5, 3, 4, 5, 6, 8 × 10^k).
fn nice_limit(x: f64) -> f64 {
    let e = x.log10().floor();
    let base = 10f64.powf(e);
    for k in [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0] {
        if k * base >= x {
            return k * base;
        }
    }
    10.0 * base
}

/// One function on [0, 1] in its own small chart: plotters draws the frame,
/// grid and guides; the curve comes back as a [`Stroke`] to paint afterwards
/// (anti-aliased, and without the mitre spikes plotters draws at a jump).
fn panel(
    area: &Area,
    label: &str,
    xs: &[f64],
    ys: &[f64],
    ylim: f64,
    mark_half: bool,
) -> Result<Stroke, PlotError> {
    let mut chart = ChartBuilder::on(area)
        .caption(label, (FONT, 24))
        .margin(8)
        .margin_right(16)
        .x_label_area_size(30)
        .y_label_area_size(46)
        .build_cartesian_2d(0.0..1.0, -ylim..ylim)?;
    chart
        .configure_mesh()
        .x_labels(3)
        .y_labels(5)
        .max_light_lines(1)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_label_formatter(&|v| trim_float(*v))
        .y_label_formatter(&|v| trim_float(*v))
        .label_style((FONT, 15))
        .draw()?;
    let grey = RGBColor(120, 120, 120);
    chart.draw_series(LineSeries::new(
        [(0.0, 0.0), (1.0, 0.0)],
        grey.stroke_width(1),
    ))?;
    if mark_half {
        chart.draw_series(DashedLineSeries::new(
            [(0.5, -ylim), (0.5, ylim)],
            5,
            4,
            grey.stroke_width(1),
        ))?;
    }
    let map = PixelMap::new(
        (0.0, -ylim),
        chart.backend_coord(&(0.0, -ylim)),
        (1.0, ylim),
        chart.backend_coord(&(1.0, ylim)),
    );
    Ok(Stroke {
        points: xs.iter().zip(ys).map(|(&x, &y)| map.map((x, y))).collect(),
        color: RGBColor(20, 60, 160),
        width: 3.2,
        clip: map.clip(2.0),
    })
}

/// A tick label without trailing zeros: `0`, `0.5`, `-1.5`.
fn trim_float(v: f64) -> String {
    let s = format!("{:.2}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The image size of [`haar_construction_plot`] for `n` boxes.
pub fn haar_construction_size(n: usize) -> (u32, u32) {
    let stages = n.max(2).trailing_zeros() + 1;
    let w = (140 + 230 * stages).clamp(700, 1400);
    let h = (120 + 90 * n as u32).clamp(400, 1600);
    (w, h)
}

/// One Haar function as an exact step polyline over [0, 1]: `(level, j, detail)`.
fn haar_steps(level: u32, j: usize, detail: bool) -> Vec<(f64, f64)> {
    let w = 0.5f64.powi(level as i32);
    let h = 2f64.powf(level as f64 / 2.0);
    let (a, b) = (j as f64 * w, (j + 1) as f64 * w);
    let mid = 0.5 * (a + b);
    let mut pts = vec![(0.0, 0.0), (a, 0.0), (a, h)];
    if detail {
        pts.extend([(mid, h), (mid, -h), (b, -h)]);
    } else {
        pts.push((b, h));
    }
    pts.extend([(b, 0.0), (1.0, 0.0)]);
    pts
}

/// Fig 2: the construction of the Haar basis from `n` = 2^L boxes.
///
/// Column k (k = 0..L) is a complete basis of the same space: the smooth
/// functions φ_{L−k, j} of level L − k, then the detail functions ψ_{i, j}
/// of levels i = L − k .. L − 1. Column 0 is the boxes φ_{L,j}; each step
/// (g: pairwise differencing, h: pairwise averaging) turns the smooth
/// functions of one column into the wider smooth and the detail functions of
/// the next; the last column is the Haar wavelet basis φ_0, ψ_{i,j}. All
/// panels share one vertical scale, so a function half as wide is √2 taller.
/// `n` must be a power of two between 2 and 16.
pub fn haar_construction_plot(path: &Path, n: usize) -> Result<(), PlotError> {
    if !(2..=16).contains(&n) || !n.is_power_of_two() {
        return Err(PlotError::InvalidInput(format!(
            "the Haar construction needs n = 2, 4, 8 or 16 boxes, not {n}"
        )));
    }
    let levels = n.trailing_zeros();
    let (width, height) = haar_construction_size(n);
    let hmax = 2f64.powf(levels as f64 / 2.0);
    // stages[k] = list of (label, level, j, detail).
    let stages: Vec<Vec<(String, u32, usize, bool)>> = (0..=levels)
        .map(|k| {
            let top = levels - k;
            let mut fns: Vec<(String, u32, usize, bool)> = (0..1usize << top)
                .map(|j| (fn_label('φ', top, j, top == 0), top, j, false))
                .collect();
            for i in top..levels {
                fns.extend((0..1usize << i).map(|j| (fn_label('ψ', i, j, i == 0), i, j, true)));
            }
            fns
        })
        .collect();

    let draw = |root: &Area| -> Result<(), PlotError> {
        centered_text(
            root,
            &format!("Haar construction from {n} boxes"),
            10,
            &bold(24.0).color(&BLACK),
        )?;
        centered_text(
            root,
            "each step: h = pairwise averaging → wider φ,  g = pairwise differencing → ψ",
            44,
            &(FONT, 16).into_font().color(&RGBColor(70, 70, 70)),
        )?;
        let (_, body) = root.split_vertically(76);
        let columns = body.split_evenly((1, stages.len()));
        for (k, (col, fns)) in columns.iter().zip(&stages).enumerate() {
            let header = if k == 0 {
                format!("level {levels}: boxes")
            } else if k as u32 == levels {
                "Haar wavelet basis".to_string()
            } else {
                format!("after {k} step{}", if k == 1 { "" } else { "s" })
            };
            let (cw, _) = col.dim_in_pixel();
            let (head, cells) = col.split_vertically(34);
            head.draw_text(
                &header,
                &bold(18.0)
                    .color(&BLACK)
                    .pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Top,
                    )),
                (cw as i32 / 2 + 22, 4),
            )?;
            if k > 0 {
                head.draw_text(
                    "g,h →",
                    &(FONT, 16).into_font().color(&RGBColor(150, 40, 40)),
                    (0, 8),
                )?;
            }
            let rows = cells.split_evenly((n, 1));
            for (cell, (label, level, j, detail)) in rows.iter().zip(fns) {
                step_panel(cell, label, &haar_steps(*level, *j, *detail), hmax, *detail)?;
            }
        }
        Ok(())
    };
    render_png(path, (width, height), draw, |_, _| {})
}

/// `φ₃,₀`-style label; the top-level φ_0 and ψ_0 drop the translate index.
fn fn_label(letter: char, level: u32, j: usize, top: bool) -> String {
    if top {
        format!("{letter}{}", subscript(level as usize))
    } else {
        format!("{letter}{},{}", subscript(level as usize), subscript(j))
    }
}

/// One step function in a small frameless panel with its label on the left.
fn step_panel(
    area: &Area,
    label: &str,
    pts: &[(f64, f64)],
    hmax: f64,
    detail: bool,
) -> Result<(), PlotError> {
    let (_, h) = area.dim_in_pixel();
    let (lab, plot) = area.split_horizontally(58);
    lab.draw_text(
        label,
        &(FONT, 19)
            .into_font()
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Right,
                plotters::style::text_anchor::VPos::Center,
            )),
        (52, h as i32 / 2),
    )?;
    let lim = hmax * 1.12;
    let mut chart = ChartBuilder::on(&plot)
        .margin_top(4)
        .margin_bottom(4)
        .margin_right(14)
        .build_cartesian_2d(0.0..1.0, -lim..lim)?;
    let fill = if detail {
        RGBColor(250, 205, 160)
    } else {
        RGBColor(175, 200, 240)
    };
    chart.plotting_area().draw(&Rectangle::new(
        [(0.0, -lim), (1.0, lim)],
        RGBColor(225, 225, 225).stroke_width(1),
    ))?;
    chart.draw_series(LineSeries::new(
        [(0.0, 0.0), (1.0, 0.0)],
        RGBColor(140, 140, 140).stroke_width(1),
    ))?;
    // Fill each constant piece down to zero, then the outline with its jumps.
    chart.draw_series(
        pts.windows(2)
            .filter(|w| w[0].1 == w[1].1 && w[0].1 != 0.0 && w[1].0 > w[0].0)
            .map(|w| Rectangle::new([(w[0].0, 0.0), (w[1].0, w[1].1)], fill.filled())),
    )?;
    chart.draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(2)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    #[test]
    fn basis_plots_for_every_basis() {
        let dir = scratch("basis");
        for b in Basis::all() {
            let path = dir.join(format!("basis_{}.png", b.name()));
            basis_plot(
                &path,
                &b,
                &format!("every ψ_j has {} vanishing moments", b.m()),
            )
            .unwrap();
            check_png(&path, basis_plot_size(b.m()));
        }
    }

    #[test]
    fn haar_construction_png() {
        let dir = scratch("haar");
        let path = dir.join("haar_construction_8.png");
        haar_construction_plot(&path, 8).unwrap();
        check_png(&path, haar_construction_size(8));
        let p4 = dir.join("haar_construction_4.png");
        haar_construction_plot(&p4, 4).unwrap();
        check_png(&p4, haar_construction_size(4));
        assert!(haar_construction_plot(&dir.join("x.png"), 6).is_err());
        assert!(haar_construction_plot(&dir.join("x.png"), 32).is_err());
    }

    #[test]
    fn haar_steps_are_orthonormal() {
        // ∫ f² = 1 for every step function of the construction.
        for level in 0..4u32 {
            for j in 0..1usize << level {
                for detail in [false, true] {
                    let pts = haar_steps(level, j, detail);
                    let mut integral = 0.0;
                    for w in pts.windows(2) {
                        if w[0].1 == w[1].1 {
                            integral += (w[1].0 - w[0].0) * w[0].1 * w[0].1;
                        }
                    }
                    assert!((integral - 1.0).abs() < 1e-12);
                }
            }
        }
    }
}
