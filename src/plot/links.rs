//! Interaction patterns, after the paper's Fig 8: for a pair of surfaces
//! (receiver, source), the (s, t) unit square of their parameters with every
//! link between a receiver node [s0, s1] and a source node [t0, t1] drawn as
//! an outlined rectangle. The receiver parameter s runs down the page like a
//! matrix row index, the source parameter t across, so a panel reads like
//! the (block) matrix of the kernel between the two surfaces: small
//! rectangles pile up where the kernel varies fast (near a shared edge), big
//! ones cover the smooth far field.
//!
//! Rectangles are filled with a colour for their level, viridis from yellow
//! (coarse) to dark violet (fine), spread over the levels present so that
//! neighbouring levels differ clearly; the key under the panels names them.
//! Outlines are one pixel wide and drawn after all fills, smaller blocks
//! first, so an edge shared by neighbours is one line in the colour of the
//! larger block. Their weight follows the block's size on screen: dark on
//! blocks of [`OUTLINE_FULL_PX`] pixels and more, fading towards the fill
//! below that, and none below [`OUTLINE_MIN_PX`] pixels, where outlines
//! would only merge into a solid blot: there the fill colour alone shows the
//! dense, finely refined part of the pattern.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{bold, draw_header, render_png, Area, PlotError, FONT};
use super::field::{grid_shape, lighten, viridis};

/// One link: the receiver node `[s0, s1]` on surface `recv` gathers from the
/// source node `[t0, t1]` on surface `src` (parameter intervals in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkRect {
    pub recv: usize,
    pub src: usize,
    pub s0: f64,
    pub s1: f64,
    pub t0: f64,
    pub t1: f64,
}

impl LinkRect {
    /// The link's level: log₂ of 1 / √(receiver width × source width), which
    /// is log₂(1/(s1 − s0)) for the square links of a uniform subdivision.
    pub fn level(&self) -> f64 {
        let area = (self.s1 - self.s0) * (self.t1 - self.t0);
        0.5 * (1.0 / area).log2()
    }
}

/// What [`links_plot`] draws.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinksPlot {
    pub title: String,
    pub subtitle: String,
    /// Surface names, indexed by [`LinkRect::recv`] and [`LinkRect::src`].
    pub surfaces: Vec<String>,
    /// The (receiver, source) surface pairs to show, one panel each, in order
    /// (row by row). At most [`MAX_PANELS`].
    pub pairs: Vec<(usize, usize)>,
    /// The links; those of pairs not in `pairs` are not drawn.
    pub links: Vec<LinkRect>,
}

/// The most panels [`links_plot`] lays out.
pub const MAX_PANELS: usize = 16;

/// Pixels of layout around the panels.
const HEADER: i32 = 108;
const FOOTER: i32 = 56;
const SIDE: i32 = 20;
const CELL_LEFT: i32 = 66;
const CELL_RIGHT: i32 = 18;
const CELL_TOP: i32 = 36;
const CELL_BOTTOM: i32 = 64;

/// The side in pixels of each square panel for `n` panels.
fn panel_side(n: usize) -> i32 {
    match n {
        0..=1 => 640,
        2..=4 => 430,
        5..=9 => 330,
        _ => 270,
    }
}

/// The image size of [`links_plot`] for `plot` (it depends only on the
/// number of panels).
pub fn links_plot_size(plot: &LinksPlot) -> (u32, u32) {
    let n = plot.pairs.len().max(1);
    let (cols, rows) = grid_shape(n);
    let p = panel_side(n);
    let w = 2 * SIDE + cols as i32 * (CELL_LEFT + p + CELL_RIGHT);
    let h = HEADER + rows as i32 * (CELL_TOP + p + CELL_BOTTOM) + FOOTER;
    (w.max(760) as u32, h as u32)
}

/// The fill colour of a link at `level`, with the levels `lo..=hi` present
/// spread evenly over viridis (slightly lightened): coarse links yellow,
/// fine ones dark violet.
fn level_fill(level: usize, (lo, hi): (usize, usize)) -> RGBColor {
    let t = if hi <= lo {
        0.5
    } else {
        1.0 - (level.saturating_sub(lo)) as f64 / (hi - lo) as f64
    };
    lighten(viridis(0.02 + 0.96 * t), 0.9)
}

const OUTLINE: RGBColor = RGBColor(35, 35, 45);

/// Blocks narrower than this many pixels get no outline.
pub const OUTLINE_MIN_PX: f64 = 4.0;
/// Blocks at least this many pixels wide get the full dark outline.
pub const OUTLINE_FULL_PX: f64 = 16.0;

/// The outline of a block `px` pixels wide (its narrower side) filled with
/// `fill`: None below [`OUTLINE_MIN_PX`], else [`OUTLINE`] mixed into the
/// fill from 40% (at the minimum) to 90% (at [`OUTLINE_FULL_PX`] and above).
fn outline_for(px: f64, fill: RGBColor) -> Option<RGBColor> {
    if px.is_nan() || px < OUTLINE_MIN_PX {
        return None;
    }
    let a =
        0.4 + 0.5 * ((px - OUTLINE_MIN_PX) / (OUTLINE_FULL_PX - OUTLINE_MIN_PX)).clamp(0.0, 1.0);
    let m = |f: u8, o: u8| (f as f64 + a * (o as f64 - f as f64)).round() as u8;
    Some(RGBColor(
        m(fill.0, OUTLINE.0),
        m(fill.1, OUTLINE.1),
        m(fill.2, OUTLINE.2),
    ))
}

/// Fig 8: one panel per (receiver, source) pair of `plot.pairs`, each the
/// (s, t) unit square with every link of that pair as an outlined rectangle,
/// written as a PNG to `path`.
pub fn links_plot(path: &Path, plot: &LinksPlot) -> Result<(), PlotError> {
    let n = plot.pairs.len();
    if n == 0 {
        return Err(PlotError::InvalidInput("links plot with no pairs".into()));
    }
    if n > MAX_PANELS {
        return Err(PlotError::InvalidInput(format!(
            "links plot of {n} pairs; at most {MAX_PANELS} panels fit"
        )));
    }
    let ns = plot.surfaces.len();
    if let Some(&(r, s)) = plot.pairs.iter().find(|&&(r, s)| r >= ns || s >= ns) {
        return Err(PlotError::InvalidInput(format!(
            "pair ({r}, {s}) names a surface beyond the {ns} given"
        )));
    }
    let tol = 1e-9;
    for l in &plot.links {
        let ok_iv =
            |a: f64, b: f64| a.is_finite() && b.is_finite() && a >= -tol && b <= 1.0 + tol && b > a;
        if l.recv >= ns || l.src >= ns || !ok_iv(l.s0, l.s1) || !ok_iv(l.t0, l.t1) {
            return Err(PlotError::InvalidInput(format!(
                "bad link {l:?}: surfaces must be below {ns} and intervals non-empty in [0, 1]"
            )));
        }
    }
    // The links of each panel, and the levels present.
    let per_panel: Vec<Vec<&LinkRect>> = plot
        .pairs
        .iter()
        .map(|&(r, s)| {
            plot.links
                .iter()
                .filter(|l| l.recv == r && l.src == s)
                .collect()
        })
        .collect();
    let level_of = |l: &LinkRect| l.level().round().max(0.0) as usize;
    let levels = per_panel
        .iter()
        .flatten()
        .map(|l| level_of(l))
        .fold(None, |acc: Option<(usize, usize)>, lv| match acc {
            None => Some((lv, lv)),
            Some((a, b)) => Some((a.min(lv), b.max(lv))),
        })
        .unwrap_or((0, 0));
    let shown: usize = per_panel.iter().map(Vec::len).sum();
    let info = format!(
        "{shown} links in {n} panel{}{};  s = receiver parameter (down), t = source parameter (across)",
        if n == 1 { "" } else { "s" },
        if shown < plot.links.len() {
            format!(" ({} of other pairs not shown)", plot.links.len() - shown)
        } else {
            String::new()
        }
    );

    let (width, height) = links_plot_size(plot);
    let (cols, _) = grid_shape(n);
    let p = panel_side(n);
    let cell_w = CELL_LEFT + p + CELL_RIGHT;
    let cell_h = CELL_TOP + p + CELL_BOTTOM;
    let x_start = (width as i32 - cols as i32 * cell_w) / 2;

    let draw = |root: &Area| -> Result<(), PlotError> {
        draw_header(root, &plot.title, &plot.subtitle, Some(&info))?;
        for (k, (&(r, s), links)) in plot.pairs.iter().zip(&per_panel).enumerate() {
            let (col, row) = ((k % cols) as i32, (k / cols) as i32);
            let x0 = x_start + col * cell_w;
            let y0 = HEADER + row * cell_h;
            let cell = root
                .clone()
                .shrink((x0, y0), (cell_w as u32, cell_h as u32));
            let label = format!(
                "{} ← {}   ({} link{})",
                plot.surfaces[r],
                plot.surfaces[s],
                links.len(),
                if links.len() == 1 { "" } else { "s" }
            );
            panel(&cell, &label, links, p, &|l| {
                level_fill(level_of(l), levels)
            })?;
        }
        legend(root, levels, height as i32 - FOOTER + 14)?;
        Ok(())
    };
    render_png(path, (width, height), draw, |_, _| {})
}

/// One panel: the label above, the unit square with ticks, the links.
fn panel(
    cell: &Area,
    label: &str,
    links: &[&LinkRect],
    side: i32,
    fill: &dyn Fn(&LinkRect) -> RGBColor,
) -> Result<(), PlotError> {
    cell.draw_text(
        label,
        &bold(17.0)
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            )),
        (CELL_LEFT + side / 2, 6),
    )?;
    let mut chart = ChartBuilder::on(cell)
        .margin_top(CELL_TOP as u32)
        .margin_right(CELL_RIGHT as u32)
        .margin_bottom((CELL_BOTTOM - 48) as u32)
        .x_label_area_size(48)
        .y_label_area_size((CELL_LEFT) as u32)
        .build_cartesian_2d(0.0..1.0, 1.0..0.0)?;
    let fmt = |v: &f64| {
        let s = format!("{:.2}", v);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    let n_ticks = if side >= 400 { 5 } else { 3 };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(n_ticks)
        .y_labels(n_ticks)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .x_desc("t (source)")
        .y_desc("s (receiver)")
        .draw()?;
    chart.draw_series(
        links
            .iter()
            .map(|l| Rectangle::new([(l.t0, l.s0), (l.t1, l.s1)], fill(l).filled())),
    )?;
    // Outlines by the block's size on screen, smallest first so the edges
    // of larger blocks stay on top.
    let px = |l: &LinkRect| (l.t1 - l.t0).min(l.s1 - l.s0) * side as f64;
    let mut outlined: Vec<(&LinkRect, RGBColor)> = links
        .iter()
        .filter_map(|&l| outline_for(px(l), fill(l)).map(|c| (l, c)))
        .collect();
    outlined.sort_by(|a, b| px(a.0).total_cmp(&px(b.0)));
    chart.draw_series(
        outlined
            .iter()
            .map(|(l, c)| Rectangle::new([(l.t0, l.s0), (l.t1, l.s1)], c.stroke_width(1))),
    )?;
    chart.plotting_area().draw(&Rectangle::new(
        [(0.0, 0.0), (1.0, 1.0)],
        BLACK.stroke_width(1),
    ))?;
    Ok(())
}

/// The level key: a swatch per level present, starting at row `y`.
fn legend(root: &Area, (lo, hi): (usize, usize), y: i32) -> Result<(), PlotError> {
    let (w, _) = root.dim_in_pixel();
    let font = (FONT, 15).into_font().color(&BLACK);
    let levels = hi - lo + 1;
    let sw = 26;
    let item = sw + 36;
    let head = "fill = link level  log₂(1/size)  (outlined from 4 px):";
    let head_w = root
        .estimate_text_size(head, &font)
        .map(|(w, _)| w as i32)
        .unwrap_or(260);
    let total = head_w + 12 + levels as i32 * item;
    let mut x = (w as i32 - total).max(0) / 2;
    root.draw_text(head, &font, (x, y + 4))?;
    x += head_w + 12;
    for lv in lo..=hi {
        root.draw(&Rectangle::new(
            [(x, y), (x + sw, y + 22)],
            level_fill(lv, (lo, hi)).filled(),
        ))?;
        root.draw(&Rectangle::new(
            [(x, y), (x + sw, y + 22)],
            OUTLINE.stroke_width(1),
        ))?;
        root.draw_text(&lv.to_string(), &font, (x + sw + 6, y + 4))?;
        x += item;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, quadtree, scratch, Cell};
    use super::*;

    /// Links of a hierarchical refinement of the kernel between two
    /// surfaces that meet at s = 1, t = 0 (flatland: perpendicular segments
    /// sharing an endpoint): refine while the nodes are close to the corner
    /// relative to their size.
    fn refine(recv: usize, src: usize, corner: (f64, f64), max_level: u32) -> Vec<LinkRect> {
        let leaf = |(s0, s1, t0, t1, _): Cell| {
            let ds = (s0 - corner.0).abs().min((s1 - corner.0).abs());
            let dt = (t0 - corner.1).abs().min((t1 - corner.1).abs());
            (ds * ds + dt * dt).sqrt() > 1.5 * (s1 - s0)
        };
        rects(recv, src, quadtree(max_level, leaf))
    }

    /// Links refined along the diagonal s = t (a kernel singular where the
    /// two parameters meet): O(2^max_level) links.
    fn refine_diagonal(recv: usize, src: usize, max_level: u32) -> Vec<LinkRect> {
        let leaf = |(s0, s1, t0, t1, lv): Cell| {
            let gap = (0.5 * (s0 + s1) - 0.5 * (t0 + t1)).abs();
            lv >= 2 && gap > 1.6 * (s1 - s0)
        };
        rects(recv, src, quadtree(max_level, leaf))
    }

    fn rects(recv: usize, src: usize, cells: Vec<Cell>) -> Vec<LinkRect> {
        cells
            .into_iter()
            .map(|(s0, s1, t0, t1, _)| LinkRect {
                recv,
                src,
                s0,
                s1,
                t0,
                t1,
            })
            .collect()
    }

    #[test]
    fn links_plot_four_pairs() {
        let dir = scratch("links");
        let path = dir.join("links_fig8.png");
        let surfaces = vec!["floor".to_string(), "wall".to_string(), "light".into()];
        let mut links = refine(0, 1, (1.0, 0.0), 9);
        links.extend(refine(1, 0, (0.0, 1.0), 9));
        links.extend(refine(0, 2, (0.3, 0.6), 6));
        links.extend(refine(2, 0, (2.0, 2.0), 4));
        let plot = LinksPlot {
            title: "Interaction patterns".into(),
            subtitle: "two perpendicular segments sharing an edge, Haar, ε = 0.01".into(),
            surfaces,
            pairs: vec![(0, 1), (1, 0), (0, 2), (2, 0)],
            links,
        };
        links_plot(&path, &plot).unwrap();
        let img = check_png(&path, links_plot_size(&plot));
        assert_eq!(img.dimensions(), links_plot_size(&plot));
    }

    #[test]
    fn links_plot_dense_single_and_many() {
        let dir = scratch("links-dense");
        // ~20k rectangles: one panel refined along its diagonal, one near a corner.
        let mut all = refine_diagonal(0, 1, 11);
        all.extend(refine(1, 0, (1.0, 0.0), 12));
        let n_all = all.len();
        assert!(n_all > 15_000, "{n_all}");
        let plot = LinksPlot {
            title: "Dense links".into(),
            subtitle: format!("{n_all} rectangles"),
            surfaces: vec!["A".into(), "B".into()],
            pairs: vec![(0, 1), (1, 0)],
            links: all,
        };
        let path = dir.join("links_dense.png");
        links_plot(&path, &plot).unwrap();
        check_png(&path, links_plot_size(&plot));

        // Nine panels of one surface pair each.
        let names: Vec<String> = (0..9).map(|i| format!("S{i}")).collect();
        let mut pairs = Vec::new();
        let mut links = Vec::new();
        for i in 0..9 {
            let j = (i + 1) % 9;
            pairs.push((i, j));
            links.extend(refine(i, j, (i as f64 / 8.0, 1.0 - i as f64 / 8.0), 7));
        }
        let plot = LinksPlot {
            title: "Nine pairs".into(),
            subtitle: "grid layout".into(),
            surfaces: names,
            pairs,
            links,
        };
        let path = dir.join("links_nine.png");
        links_plot(&path, &plot).unwrap();
        check_png(&path, links_plot_size(&plot));
    }

    #[test]
    fn links_plot_rejects_bad_input() {
        let dir = scratch("links-bad");
        let p = dir.join("x.png");
        let base = LinksPlot {
            surfaces: vec!["a".into(), "b".into()],
            pairs: vec![(0, 1)],
            ..LinksPlot::default()
        };
        let bad_pair = LinksPlot {
            pairs: vec![(0, 2)],
            ..base.clone()
        };
        assert!(matches!(
            links_plot(&p, &bad_pair),
            Err(PlotError::InvalidInput(_))
        ));
        let bad_link = LinksPlot {
            links: vec![LinkRect {
                recv: 0,
                src: 1,
                s0: 0.5,
                s1: 0.5,
                t0: 0.0,
                t1: 1.0,
            }],
            ..base.clone()
        };
        assert!(links_plot(&p, &bad_link).is_err());
        let none = LinksPlot {
            pairs: vec![],
            ..base.clone()
        };
        assert!(links_plot(&p, &none).is_err());
        assert!(!p.exists());
        // No links at all is fine: empty panels.
        links_plot(&p, &base).unwrap();
        check_png(&p, links_plot_size(&base));
    }

    #[test]
    fn outlines_fade_with_block_size() {
        let fill = RGBColor(200, 220, 60);
        assert_eq!(outline_for(2.0, fill), None);
        assert_eq!(outline_for(f64::NAN, fill), None);
        let dark = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        let (small, mid, big) = (
            outline_for(4.0, fill).unwrap(),
            outline_for(10.0, fill).unwrap(),
            outline_for(100.0, fill).unwrap(),
        );
        assert!(dark(small) > dark(mid) && dark(mid) > dark(big));
        assert_eq!(big, outline_for(16.0, fill).unwrap());
    }

    /// CIELAB (D65) of an sRGB colour.
    fn lab(c: RGBColor) -> [f64; 3] {
        let lin = |v: u8| {
            let v = v as f64 / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        let (r, g, b) = (lin(c.0), lin(c.1), lin(c.2));
        let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
        let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
        let f = |t: f64| {
            if t > 0.008856 {
                t.cbrt()
            } else {
                7.787 * t + 16.0 / 116.0
            }
        };
        [
            116.0 * f(y) - 16.0,
            500.0 * (f(x) - f(y)),
            200.0 * (f(y) - f(z)),
        ]
    }

    /// The levels are told apart: neighbouring fills of the nine levels
    /// 2..=10 are at least ΔE = 15 apart in CIELAB. (A viridis ramp lightened
    /// by half, the obvious choice, puts levels 5–10 only 10–11 apart: hard
    /// to tell from each other; the test checks that it fails.)
    #[test]
    fn level_fills_are_distinct() {
        let fills: Vec<[f64; 3]> = (2..=10).map(|l| lab(level_fill(l, (2, 10)))).collect();
        for (i, w) in fills.windows(2).enumerate() {
            let de = (0..3)
                .map(|k| (w[0][k] - w[1][k]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(de >= 15.0, "levels {} and {}: ΔE {de:.1}", i + 2, i + 3);
        }
        // The half-lightened ramp fails this.
        let half_lightened = |l: usize| {
            lab(lighten(
                viridis(0.05 + 0.9 * (1.0 - (l - 2) as f64 / 8.0)),
                0.5,
            ))
        };
        assert!((2..10).any(|l| {
            let (a, b) = (half_lightened(l), half_lightened(l + 1));
            (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt() < 15.0
        }));
    }

    #[test]
    fn levels() {
        let l = LinkRect {
            recv: 0,
            src: 0,
            s0: 0.0,
            s1: 0.25,
            t0: 0.5,
            t1: 0.75,
        };
        assert!((l.level() - 2.0).abs() < 1e-12);
    }
}
