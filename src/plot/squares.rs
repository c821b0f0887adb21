//! Squares in the (s, t) parameter square of a surface pair, each filled by
//! a value on a log colour scale: the top-down links of a pair as the blocks
//! of the kernel they stand for, or the supports of the bottom-up
//! coefficients kept. As in [`super::links`], s (the receiver) runs down the
//! page like a matrix row and t (the source) across.
//!
//! Patches are filled in the order given (callers put coarse before fine,
//! so fine supports lie on top), with viridis over log₁₀ of the value
//! (dark: small, yellow: large; non-positive values grey). Outlines are
//! drawn after every fill, and only for squares at least 4 pixels wide, so
//! the finest squares show their colour rather than merging into ink. Under
//! each panel a colour bar gives the scale in decades.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{bold, draw_header, render_png, Area, PlotError, FONT};
use super::field::viridis;

/// One filled square `[s0, s1] × [t0, t1]` of the unit square.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    pub s0: f64,
    pub s1: f64,
    pub t0: f64,
    pub t1: f64,
    pub value: f64,
}

/// One panel: a label above, the patches, the colour bar's caption below.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SquarePanel {
    pub label: String,
    pub patches: Vec<Patch>,
    pub colour_label: String,
    /// The part of the unit square shown, (s0, s1, t0, t1); None: all of it.
    pub view: Option<(f64, f64, f64, f64)>,
    /// The colour scale in decades (log₁₀ lo, log₁₀ hi); None: the patches' range.
    pub decades: Option<(f64, f64)>,
}

/// What [`squares_plot`] draws: panels side by side.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SquaresPlot {
    pub title: String,
    pub subtitle: String,
    pub info: Option<String>,
    pub panels: Vec<SquarePanel>,
    /// Panels per row (0: all in one row).
    pub columns: usize,
    /// Lines of text under the panels.
    pub footer: Vec<String>,
}

const HEADER: i32 = 104;
const SIDE: i32 = 540;
const LEFT: i32 = 70;
const RIGHT: i32 = 24;
const TOP: i32 = 34;
const AXIS: i32 = 48;
const BAR: i32 = 76;
const FOOTER_LINE: i32 = 22;

/// (columns, rows) of the panel grid.
fn grid(plot: &SquaresPlot) -> (i32, i32) {
    let n = plot.panels.len().max(1);
    let cols = if plot.columns == 0 {
        n
    } else {
        plot.columns.min(n)
    };
    (cols as i32, n.div_ceil(cols) as i32)
}

const CELL_H: i32 = TOP + SIDE + AXIS + BAR;

/// The image size of `plot`.
pub fn squares_plot_size(plot: &SquaresPlot) -> (u32, u32) {
    let (cols, rows) = grid(plot);
    let w = 20 + cols * (LEFT + SIDE + RIGHT);
    let h = HEADER + rows * CELL_H + 10 + FOOTER_LINE * plot.footer.len() as i32;
    (w as u32, h as u32)
}

/// The decade range [lo, hi] of the positive values (at least one decade).
fn log_range(patches: &[Patch]) -> (f64, f64) {
    let pos = patches
        .iter()
        .map(|p| p.value)
        .filter(|v| *v > 0.0 && v.is_finite());
    let (lo, hi) = pos.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v.log10()), b.max(v.log10()))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1.0 {
        let mid = 0.5 * (lo + hi);
        return (mid - 0.5, mid + 0.5);
    }
    (lo, hi)
}

fn colour_of(v: f64, (lo, hi): (f64, f64)) -> RGBColor {
    if !(v > 0.0 && v.is_finite()) {
        return RGBColor(190, 190, 190);
    }
    viridis((v.log10() - lo) / (hi - lo))
}

/// Superscript form of an integer exponent: 10⁻³.
fn power_label(e: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| SUP[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("10{}{digits}", if e < 0 { "⁻" } else { "" })
}

/// Draws `plot` as a PNG at `path`.
pub fn squares_plot(path: &Path, plot: &SquaresPlot) -> Result<(), PlotError> {
    if plot.panels.is_empty() {
        return Err(PlotError::InvalidInput(
            "a squares plot needs a panel".into(),
        ));
    }
    for p in plot.panels.iter().flat_map(|p| &p.patches) {
        let ok = |a: f64, b: f64| {
            a.is_finite() && b.is_finite() && a >= -1e-9 && b <= 1.0 + 1e-9 && b > a
        };
        if !ok(p.s0, p.s1) || !ok(p.t0, p.t1) {
            return Err(PlotError::InvalidInput(format!(
                "bad square {p:?}: intervals must be non-empty in [0, 1]"
            )));
        }
    }
    let (w, h) = squares_plot_size(plot);
    let draw = |root: &Area| -> Result<(), PlotError> {
        draw_header(root, &plot.title, &plot.subtitle, plot.info.as_deref())?;
        let cell_w = LEFT + SIDE + RIGHT;
        let (cols, rows) = grid(plot);
        let x_start = (w as i32 - cols * cell_w) / 2;
        for (k, p) in plot.panels.iter().enumerate() {
            let (c, r) = (k as i32 % cols, k as i32 / cols);
            let cell = root.clone().shrink(
                (x_start + c * cell_w, HEADER + r * CELL_H),
                (cell_w as u32, CELL_H as u32),
            );
            panel(&cell, p)?;
        }
        let font = (FONT, 15).into_font().color(&BLACK);
        let y0 = HEADER + rows * CELL_H + 4;
        for (i, line) in plot.footer.iter().enumerate() {
            root.draw_text(line, &font, (24, y0 + i as i32 * FOOTER_LINE))?;
        }
        Ok(())
    };
    render_png(path, (w, h), draw, |_, _| {})
}

fn panel(cell: &Area, p: &SquarePanel) -> Result<(), PlotError> {
    let centre = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Top,
    );
    cell.draw_text(
        &p.label,
        &bold(16.0).color(&BLACK).pos(centre),
        (LEFT + SIDE / 2, 6),
    )?;
    let (top, rest) = cell.split_vertically(TOP + SIDE + AXIS);
    let (vs0, vs1, vt0, vt1) = p.view.unwrap_or((0.0, 1.0, 0.0, 1.0));
    let mut chart = ChartBuilder::on(&top)
        .margin_top(TOP as u32)
        .margin_right(RIGHT as u32)
        .x_label_area_size(AXIS as u32)
        .y_label_area_size(LEFT as u32)
        .build_cartesian_2d(vt0..vt1, vs1..vs0)?;
    let digits = (-(vs1 - vs0).min(vt1 - vt0).log10()).ceil().max(0.0) as usize + 2;
    let fmt = move |v: &f64| {
        let s = format!("{:.*}", digits, v);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .x_desc("t (source)")
        .y_desc("s (receiver)")
        .draw()?;
    let range = p.decades.unwrap_or_else(|| log_range(&p.patches));
    // Clip to the view (outlines of clipped sides fall on the frame).
    let shown: Vec<Patch> = p
        .patches
        .iter()
        .filter(|q| q.s1 > vs0 && q.s0 < vs1 && q.t1 > vt0 && q.t0 < vt1)
        .map(|q| Patch {
            s0: q.s0.max(vs0),
            s1: q.s1.min(vs1),
            t0: q.t0.max(vt0),
            t1: q.t1.min(vt1),
            value: q.value,
        })
        .collect();
    chart.draw_series(shown.iter().map(|q| {
        Rectangle::new(
            [(q.t0, q.s0), (q.t1, q.s1)],
            colour_of(q.value, range).filled(),
        )
    }))?;
    let px = SIDE as f64 / (vs1 - vs0).min(vt1 - vt0);
    let outline = RGBColor(25, 25, 25).mix(0.55);
    chart.draw_series(
        shown
            .iter()
            .filter(|q| (q.s1 - q.s0).min(q.t1 - q.t0) * px >= 4.0)
            .map(|q| Rectangle::new([(q.t0, q.s0), (q.t1, q.s1)], outline.stroke_width(1))),
    )?;
    chart.plotting_area().draw(&Rectangle::new(
        [(vt0, vs0), (vt1, vs1)],
        BLACK.stroke_width(1),
    ))?;
    colour_bar(&rest, range, &p.colour_label)
}

/// A horizontal colour bar over the decades `range`, with its caption.
fn colour_bar(area: &Area, (lo, hi): (f64, f64), caption: &str) -> Result<(), PlotError> {
    let (x0, y0, bar_h) = (LEFT, 10, 16);
    let steps = SIDE;
    for i in 0..steps {
        let f = (i as f64 + 0.5) / steps as f64;
        area.draw(&Rectangle::new(
            [(x0 + i, y0), (x0 + i + 1, y0 + bar_h)],
            viridis(f).filled(),
        ))?;
    }
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + SIDE, y0 + bar_h)],
        BLACK.stroke_width(1),
    ))?;
    let font = (FONT, 13).into_font().color(&BLACK);
    let decades = (hi - lo).max(1e-9);
    let every = (decades / 8.0).ceil().max(1.0) as i32;
    let mut e = lo.ceil() as i32;
    while e as f64 <= hi + 1e-9 {
        if e % every == 0 {
            let x = x0 + ((e as f64 - lo) / decades * SIDE as f64).round() as i32;
            area.draw(&PathElement::new(
                vec![(x, y0 + bar_h), (x, y0 + bar_h + 4)],
                BLACK.stroke_width(1),
            ))?;
            let label = power_label(e);
            let tw = area
                .estimate_text_size(&label, &font)
                .map(|s| s.0 as i32)
                .unwrap_or(20);
            area.draw_text(&label, &font, (x - tw / 2, y0 + bar_h + 6))?;
        }
        e += 1;
    }
    let cf = (FONT, 14).into_font().color(&BLACK);
    let tw = area
        .estimate_text_size(caption, &cf)
        .map(|s| s.0 as i32)
        .unwrap_or(200);
    area.draw_text(caption, &cf, (x0 + SIDE / 2 - tw / 2, y0 + bar_h + 28))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, quadtree, scratch, Cell};
    use super::*;

    /// A quadtree refined towards the corner s = 1, t = 0, valued 1/distance.
    fn corner_tree(max_level: u32) -> Vec<Patch> {
        let leaf =
            |(s0, s1, t0, _, _): Cell| ((1.0 - s1).powi(2) + t0.powi(2)).sqrt() > 1.5 * (s1 - s0);
        quadtree(max_level, leaf)
            .into_iter()
            .map(|(s0, s1, t0, t1, _)| {
                let (sc, tc) = (0.5 * (s0 + s1), 0.5 * (t0 + t1));
                let r = ((1.0 - sc).powi(2) + tc.powi(2)).sqrt();
                Patch {
                    s0,
                    s1,
                    t0,
                    t1,
                    value: 1.0 / r,
                }
            })
            .collect()
    }

    #[test]
    fn two_panels_png() {
        let dir = scratch("squares");
        let path = dir.join("squares.png");
        let plot = SquaresPlot {
            title: "Squares".into(),
            subtitle: "a corner quadtree twice".into(),
            info: Some("grey line".into()),
            panels: vec![
                SquarePanel {
                    label: "left".into(),
                    patches: corner_tree(8),
                    colour_label: "value".into(),
                    ..SquarePanel::default()
                },
                SquarePanel {
                    label: "right".into(),
                    patches: corner_tree(5),
                    colour_label: "value".into(),
                    ..SquarePanel::default()
                },
            ],
            columns: 0,
            footer: vec!["footer".into()],
        };
        squares_plot(&path, &plot).unwrap();
        let img = check_png(&path, squares_plot_size(&plot));
        // The corner (s = 1, t = 0: bottom-left of each square) is yellow: large.
        let x = (10 + LEFT + 3) as u32;
        let y = (HEADER + TOP + SIDE - 3) as u32;
        let px = img.get_pixel(x, y).0;
        assert!(px[0] > 150 && px[1] > 150 && px[2] < 120, "{px:?}");
        assert!(squares_plot(&dir.join("none.png"), &SquaresPlot::default()).is_err());
        // A 2×2 grid with zoomed views on a shared colour scale.
        let mut grid = plot.clone();
        grid.columns = 2;
        for p in plot.panels.iter() {
            let mut z = p.clone();
            z.view = Some((0.875, 1.0, 0.0, 0.125));
            z.decades = Some((-0.5, 3.0));
            grid.panels.push(z);
        }
        let path = dir.join("squares_zoom.png");
        squares_plot(&path, &grid).unwrap();
        check_png(&path, squares_plot_size(&grid));
        assert_eq!(power_label(-3), "10⁻³");
        assert_eq!(power_label(12), "10¹²");
    }
}
