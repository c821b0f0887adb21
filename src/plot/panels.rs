//! A grid of small line plots sharing one title, for families of curves
//! that one panel cannot hold (the O(n) growth study: a pair and a method
//! per row, an eps per column).
//!
//! Each curve has its own colour and stroke (solid, dashed, dotted), so
//! reference lines (∝ log n, n, n²) read apart from measured curves. Axes
//! are [`super::axis::Axis`] (decades on log axes), the legend sits in a
//! white box in the corner each panel names, and a footer holds a few lines
//! of text (fits, notes).

use std::path::Path;

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::axis::Axis;
use super::canvas::{bold, draw_header, render_png, Area, PlotError, FONT};
use super::line_spec::Corner;

/// How a curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stroke {
    #[default]
    Solid,
    Dashed,
    Dotted,
}

/// One curve of a [`Panel`].
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text; empty leaves the curve out of the legend.
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub colour: RGBColor,
    pub stroke: Stroke,
    /// Line width in pixels.
    pub width: u32,
    pub marker: bool,
}

/// One panel of a [`PanelGrid`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub curves: Vec<Curve>,
    /// Room above the curves for the legend: the y range grows by this
    /// fraction of itself at the top (of its decades on a log axis).
    pub headroom: f64,
    /// Where the legend box goes ([`Corner::Auto`]: the corner covering the
    /// fewest curve pixels; ties go to upper left).
    pub legend: Corner,
}

/// What [`panel_grid_plot`] draws.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PanelGrid {
    pub title: String,
    pub subtitle: String,
    pub info: Option<String>,
    pub columns: usize,
    /// Pixel size of each panel.
    pub panel_size: (u32, u32),
    pub panels: Vec<Panel>,
    /// Lines of text under the panels.
    pub footer: Vec<String>,
}

const HEADER: u32 = 104;
const FOOTER_LINE: u32 = 22;

/// The image size of `plot`.
pub fn panel_grid_size(plot: &PanelGrid) -> (u32, u32) {
    let cols = plot.columns.max(1) as u32;
    let rows = plot.panels.len().div_ceil(plot.columns.max(1)).max(1) as u32;
    let (pw, ph) = plot.panel_size;
    (
        (cols * pw).max(700),
        HEADER + rows * ph + 16 + FOOTER_LINE * plot.footer.len() as u32,
    )
}

fn valid(p: &(f64, f64), log_x: bool, log_y: bool) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!log_x || p.0 > 0.0) && (!log_y || p.1 > 0.0)
}

/// Draws `plot` as a PNG at `path`.
pub fn panel_grid_plot(path: &Path, plot: &PanelGrid) -> Result<(), PlotError> {
    if plot.panels.is_empty() || plot.columns == 0 {
        return Err(PlotError::InvalidInput(
            "a panel grid needs panels and at least one column".into(),
        ));
    }
    let (w, h) = panel_grid_size(plot);
    let draw = |root: &Area| -> Result<(), PlotError> {
        draw_header(root, &plot.title, &plot.subtitle, plot.info.as_deref())?;
        let (pw, ph) = plot.panel_size;
        let x_start = (w - plot.columns as u32 * pw) / 2;
        for (k, p) in plot.panels.iter().enumerate() {
            let (c, r) = ((k % plot.columns) as u32, (k / plot.columns) as u32);
            let area = root
                .clone()
                .shrink((x_start + c * pw, HEADER + r * ph), (pw, ph));
            panel(&area, p)?;
        }
        let rows = plot.panels.len().div_ceil(plot.columns) as u32;
        let y0 = HEADER + rows * ph + 8;
        let font = (FONT, 15).into_font().color(&BLACK);
        for (i, line) in plot.footer.iter().enumerate() {
            root.draw_text(line, &font, (24, (y0 + i as u32 * FOOTER_LINE) as i32))?;
        }
        Ok(())
    };
    render_png(path, (w, h), draw, |_, _| {})
}

fn panel(area: &Area, p: &Panel) -> Result<(), PlotError> {
    let pts: Vec<(f64, f64)> = p
        .curves
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .filter(|q| valid(q, p.log_x, p.log_y))
        .collect();
    let xs: Vec<f64> = pts.iter().map(|q| q.0).collect();
    let mut ys: Vec<f64> = pts.iter().map(|q| q.1).collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if p.headroom > 0.0 && lo.is_finite() && hi > lo {
        ys.push(if p.log_y {
            hi * (hi / lo).powf(p.headroom)
        } else {
            hi + p.headroom * (hi - lo)
        });
    }
    let (xa, ya) = (Axis::covering(&xs, p.log_x), Axis::covering(&ys, p.log_y));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, bold(16.0))
        .margin(8)
        .margin_right(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(xa, ya)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(205, 205, 205))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .draw()?;
    for c in &p.curves {
        let run: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|q| valid(q, p.log_x, p.log_y))
            .collect();
        let style = c.colour.stroke_width(c.width);
        match c.stroke {
            Stroke::Solid => {
                chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
            }
            Stroke::Dashed => {
                chart.draw_series(DashedLineSeries::new(run.iter().copied(), 9, 6, style))?;
            }
            Stroke::Dotted => {
                chart.draw_series(DashedLineSeries::new(run.iter().copied(), 2, 5, style))?;
            }
        }
        if c.marker {
            chart.draw_series(run.iter().map(|&q| Circle::new(q, 3, c.colour.filled())))?;
        }
    }
    let named: Vec<&Curve> = p.curves.iter().filter(|c| !c.name.is_empty()).collect();
    if named.is_empty() {
        return Ok(());
    }
    let plot_area = chart.plotting_area().strip_coord_spec();
    let (aw, ah) = plot_area.dim_in_pixel();
    let font = (FONT, 13).into_font().color(&BLACK);
    let text_w = named
        .iter()
        .map(|c| {
            plot_area
                .estimate_text_size(&c.name, &font)
                .map(|s| s.0)
                .unwrap_or(80)
        })
        .max()
        .unwrap_or(80) as i32;
    let line = 17;
    let (bw, bh) = (text_w + 44, line * named.len() as i32 + 8);
    let origin = |c: Corner| match c {
        Corner::UpperRight => (aw as i32 - bw - 6, 6),
        Corner::LowerLeft => (6, ah as i32 - bh - 6),
        Corner::LowerRight => (aw as i32 - bw - 6, ah as i32 - bh - 6),
        // A grid panel has no room below it: Below draws as UpperLeft.
        Corner::UpperLeft | Corner::Auto | Corner::Below => (6, 6),
    };
    let corner = if p.legend == Corner::Auto {
        // The corner whose box covers the fewest pixels of the curves.
        let base = chart.plotting_area().get_base_pixel();
        let mut ink: Vec<(i32, i32)> = Vec::new();
        for c in &p.curves {
            let run: Vec<(i32, i32)> = c
                .points
                .iter()
                .filter(|q| valid(q, p.log_x, p.log_y))
                .map(|q| {
                    let b = chart.backend_coord(q);
                    (b.0 - base.0, b.1 - base.1)
                })
                .collect();
            for w in run.windows(2) {
                let steps = ((w[1].0 - w[0].0).abs().max((w[1].1 - w[0].1).abs()) / 4).max(1);
                for k in 0..=steps {
                    let t = k as f64 / steps as f64;
                    ink.push((
                        w[0].0 + (t * (w[1].0 - w[0].0) as f64) as i32,
                        w[0].1 + (t * (w[1].1 - w[0].1) as f64) as i32,
                    ));
                }
            }
            ink.extend(run.first().copied());
        }
        [
            Corner::UpperLeft,
            Corner::UpperRight,
            Corner::LowerRight,
            Corner::LowerLeft,
        ]
        .into_iter()
        .min_by_key(|&c| {
            let (x0, y0) = origin(c);
            ink.iter()
                .filter(|&&(x, y)| {
                    x >= x0 - 4 && x <= x0 + bw + 4 && y >= y0 - 4 && y <= y0 + bh + 4
                })
                .count()
        })
        .unwrap_or(Corner::UpperLeft)
    } else {
        p.legend
    };
    let (x0, y0) = origin(corner);
    plot_area.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        WHITE.mix(0.9).filled(),
    ))?;
    plot_area.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        RGBColor(160, 160, 160),
    ))?;
    for (i, c) in named.iter().enumerate() {
        let y = y0 + 4 + line * i as i32 + line / 2;
        let seg = [(x0 + 6, y), (x0 + 34, y)];
        let style = c.colour.stroke_width(c.width.min(3));
        match c.stroke {
            Stroke::Solid => plot_area.draw(&PathElement::new(seg.to_vec(), style))?,
            Stroke::Dashed => plot_area.draw(&DashedPathElement::new(seg, 7, 4, style))?,
            Stroke::Dotted => plot_area.draw(&DashedPathElement::new(seg, 2, 4, style))?,
        }
        if c.marker {
            plot_area.draw(&Circle::new((x0 + 20, y), 3, c.colour.filled()))?;
        }
        plot_area.draw_text(&c.name, &font, (x0 + 40, y - 7))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    #[test]
    fn grid_of_log_panels() {
        let dir = scratch("panels");
        let path = dir.join("panels.png");
        let ns: Vec<f64> = (6..=12).map(|l| (1u64 << l) as f64).collect();
        let panels = (0..4)
            .map(|k| Panel {
                title: format!("panel {k}"),
                x_label: "n".into(),
                y_label: "count".into(),
                log_x: true,
                log_y: true,
                curves: vec![
                    Curve {
                        name: "measured".into(),
                        points: ns.iter().map(|&n| (n, 10.0 * n.ln())).collect(),
                        colour: RGBColor(0, 114, 178),
                        stroke: Stroke::Solid,
                        width: 2,
                        marker: true,
                    },
                    Curve {
                        name: "∝ n".into(),
                        points: ns.iter().map(|&n| (n, n)).collect(),
                        colour: RGBColor(120, 120, 120),
                        stroke: Stroke::Dashed,
                        width: 1,
                        marker: false,
                    },
                    Curve {
                        name: "∝ n²".into(),
                        points: ns.iter().map(|&n| (n, n * n / 64.0)).collect(),
                        colour: RGBColor(120, 120, 120),
                        stroke: Stroke::Dotted,
                        width: 1,
                        marker: false,
                    },
                ],
                headroom: 0.3,
                legend: if k % 2 == 0 {
                    Corner::UpperLeft
                } else {
                    Corner::LowerRight
                },
            })
            .collect();
        let plot = PanelGrid {
            title: "Panels".into(),
            subtitle: "four log–log panels".into(),
            info: None,
            columns: 2,
            panel_size: (420, 340),
            panels,
            footer: vec!["a footer line".into()],
        };
        panel_grid_plot(&path, &plot).unwrap();
        check_png(&path, panel_grid_size(&plot));
        let empty = PanelGrid {
            columns: 2,
            ..PanelGrid::default()
        };
        assert!(panel_grid_plot(&dir.join("x.png"), &empty).is_err());
    }
}
