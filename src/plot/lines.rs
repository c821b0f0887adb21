//! Line plots with a legend, corner notes and optional log axes, for the
//! paper's error curves (Figs 9–11: relative L1 error against interactions
//! or work, on log–log axes).
//!
//! What a plot shows (its [`Series`], [`Corner`]s, colours and markers) is
//! [`super::line_spec`]'s; axes and ticks come from [`super::axis`]. Non-positive values cannot be
//! shown on a log axis: they are dropped, and the curve is broken there
//! rather than drawn across the gap. The legend and the notes sit in white
//! boxes; [`Corner::Auto`] puts each where it covers no curve, nearest a
//! corner of the plotting area, or below the plot when no such place exists
//! (see [`super::boxes`]). Lines are antialiased strokes through sub-pixel
//! positions (see [`super::stroke`]), so densely sampled curves stay smooth.

use std::path::Path;

use plotters::prelude::*;

use super::axis::Axis;
use super::boxes::{
    box_size, corner_origin, draw_box, fewest_hits_corner, free_spot, BoxRow, Occupancy, Placed,
    BOX_MARGIN,
};
use super::canvas::{bold, render_png, Area, PlotError, FONT};
use super::line_spec::{draw_marker, MARKER_SIZE};
pub use super::line_spec::{series_color, Corner, LinePlot, Series, DEFAULT_SIZE};
use super::stroke::stroke;

/// Splits a series into runs of points drawable on the axes: finite, and
/// positive on a log axis. A dropped point breaks the curve.
fn drawable_runs(points: &[(f64, f64)], log_x: bool, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let ok = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (!log_x || x > 0.0) && (!log_y || y > 0.0)
    };
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur = Vec::new();
    for p in points {
        if ok(p) {
            cur.push(*p);
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Draws `plot` as a PNG at `path`.
pub fn line_plot(path: &Path, plot: &LinePlot) -> Result<(), PlotError> {
    let runs: Vec<Vec<Vec<(f64, f64)>>> = plot
        .series
        .iter()
        .map(|s| drawable_runs(&s.points, plot.log_x, plot.log_y))
        .collect();
    let xs: Vec<f64> = runs.iter().flatten().flatten().map(|p| p.0).collect();
    let ys: Vec<f64> = runs.iter().flatten().flatten().map(|p| p.1).collect();
    let x_axis = Axis::covering(&xs, plot.log_x);
    let y_axis = Axis::covering(&ys, plot.log_y);

    render_png(
        path,
        plot.size,
        |root| draw_lines(root, plot, &runs, &x_axis, &y_axis),
        |_, _| {},
    )
}

/// The body of [`line_plot`]: draws the chart with every [`Corner::Auto`]
/// box inside the plotting area, and when one finds no free place, draws it
/// again with that box below the plot.
fn draw_lines<'a>(
    root: &Area<'a>,
    plot: &LinePlot,
    runs: &[Vec<Vec<(f64, f64)>>],
    x_axis: &Axis,
    y_axis: &Axis,
) -> Result<(), PlotError> {
    let legend: Vec<BoxRow> = plot
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.name.is_empty())
        .map(|(i, s)| BoxRow {
            text: s.name.clone(),
            key: Some((i, s.marker)),
        })
        .collect();
    let notes: Vec<BoxRow> = plot
        .notes
        .iter()
        .map(|n| BoxRow {
            text: n.clone(),
            key: None,
        })
        .collect();
    let boxes = [
        (legend.as_slice(), plot.legend_corner),
        (notes.as_slice(), plot.notes_corner),
    ];
    let mut below = boxes.map(|(rows, c)| c == Corner::Below && !rows.is_empty());
    // Each pass moves at least one more box below, so three passes suffice;
    // the last one places a box that still fits nowhere in its least-covered corner.
    for pass in 0..3 {
        if pass > 0 {
            root.fill(&WHITE)?;
        }
        let failed = draw_chart(root, plot, runs, (x_axis, y_axis), &boxes, below, pass == 2)?;
        if failed == [false, false] {
            break;
        }
        for k in 0..2 {
            below[k] |= failed[k];
        }
    }
    Ok(())
}

/// The runs of one series joined into strokes where a break between two
/// runs is under a pixel wide (the end of one and the start of the next in
/// the same or a neighbouring pixel): such a break, e.g. the jump of a
/// discontinuous function between two elements too small to see, would only
/// show as the round ends of two short strokes. Takes and returns pixel
/// positions.
fn strokes(pixels: &[Vec<(f64, f64)>]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    for px in pixels {
        let joins = match (out.last().and_then(|p| p.last()), px.first()) {
            (Some(&b), Some(&a)) => (a.0 - b.0).abs() <= 1.0 && (a.1 - b.1).abs() <= 1.0,
            _ => false,
        };
        match out.last_mut() {
            Some(p) if joins => p.extend_from_slice(px),
            _ => out.push(px.clone()),
        }
    }
    out
}

/// One drawing of the line plot with the boxes of `below` under the plot.
/// Returns which Auto boxes found no free place inside (nothing was left
/// half-done that matters: the caller redraws); with `force` every box is
/// drawn somewhere and the result is all false.
fn draw_chart<'a>(
    root: &Area<'a>,
    plot: &LinePlot,
    runs: &[Vec<Vec<(f64, f64)>>],
    (x_axis, y_axis): (&Axis, &Axis),
    boxes: &[(&[BoxRow], Corner); 2],
    below: [bool; 2],
    force: bool,
) -> Result<[bool; 2], PlotError> {
    // The strip under the plot for the boxes that go below: side by side if
    // they fit, else stacked.
    let (root_w, root_h) = root.dim_in_pixel();
    let (root_w, root_h) = (root_w as i32, root_h as i32);
    let strip: Vec<(&[BoxRow], (i32, i32))> = boxes
        .iter()
        .zip(below)
        .filter(|(_, b)| *b)
        .map(|((rows, _), _)| (*rows, box_size(root, rows)))
        .collect();
    let gap = 2 * BOX_MARGIN;
    let row_w: i32 =
        strip.iter().map(|s| s.1 .0).sum::<i32>() + gap * (strip.len() as i32 - 1).max(0);
    let side_by_side = row_w <= root_w - 2 * BOX_MARGIN;
    let strip_h = if strip.is_empty() {
        0
    } else if side_by_side {
        strip.iter().map(|s| s.1 .1).max().unwrap_or(0) + BOX_MARGIN
    } else {
        strip.iter().map(|s| s.1 .1 + BOX_MARGIN).sum()
    };
    let (top, bottom) = root.split_vertically(root_h - strip_h);

    let mut builder = ChartBuilder::on(&top);
    if !plot.title.is_empty() {
        builder.caption(&plot.title, bold(24.0));
    }
    let mut chart = builder
        .margin(18)
        .margin_right(30)
        .x_label_area_size(62)
        .y_label_area_size(92)
        .build_cartesian_2d(x_axis.clone(), y_axis.clone())?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(236, 236, 236))
        .bold_line_style(RGBColor(200, 200, 200))
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .draw()?;

    let area = chart.plotting_area().strip_coord_spec();
    let base = chart.plotting_area().get_base_pixel();
    let (aw, ah) = area.dim_in_pixel();
    let mut occ = Occupancy::new((aw as i32, ah as i32));
    // Data to sub-pixel positions in `area`, from the pixels of the axis ends
    // (where the chart's own rounding map is exact).
    let (p_lo, p_hi) = (
        chart.backend_coord(&(x_axis.range().start, y_axis.range().start)),
        chart.backend_coord(&(x_axis.range().end, y_axis.range().end)),
    );
    let to_px = |x: f64, y: f64| {
        (
            p_lo.0 as f64 + x_axis.frac(x) * (p_hi.0 - p_lo.0) as f64 - base.0 as f64,
            p_lo.1 as f64 + y_axis.frac(y) * (p_hi.1 - p_lo.1) as f64 - base.1 as f64,
        )
    };
    for (i, (series, runs)) in plot.series.iter().zip(runs).enumerate() {
        let color = series_color(i);
        // Sub-pixel positions in the plotting area, for the strokes; the
        // rounded ones for the occupancy map.
        let sub: Vec<Vec<(f64, f64)>> = runs
            .iter()
            .map(|run| run.iter().map(|&(x, y)| to_px(x, y)).collect())
            .collect();
        for stroke_px in strokes(&sub) {
            stroke(&area, &stroke_px, color, 3.0)?;
        }
        for run_px in &sub {
            let pixels: Vec<(i32, i32)> = run_px
                .iter()
                .map(|p| (p.0.round() as i32, p.1.round() as i32))
                .collect();
            for w in pixels.windows(2) {
                occ.segment(w[0], w[1]);
            }
            if let [p] = pixels.as_slice() {
                occ.square(*p, 1);
            }
            if series.marker {
                // At the strokes' own (rounded) positions, so that a marker
                // sits centred on its line.
                for &p in &pixels {
                    occ.square(p, MARKER_SIZE + 1);
                    draw_marker(&area, i, p, color)?;
                }
            }
        }
    }
    occ.finish();

    // The boxes inside: legend first, then the notes clear of it.
    let mut failed = [false, false];
    let mut placed: Vec<Placed> = Vec::new();
    let mut legend_corner = None;
    for (k, &(rows, corner)) in boxes.iter().enumerate() {
        if rows.is_empty() || below[k] {
            continue;
        }
        let size = box_size(&area, rows);
        let origin = match corner {
            Corner::Auto => match free_spot(&occ, size, &placed) {
                Some(o) => o,
                None if force => corner_origin(
                    occ.dims(),
                    size,
                    fewest_hits_corner(&occ, size, legend_corner),
                    0,
                ),
                None => {
                    failed[k] = true;
                    continue;
                }
            },
            c => {
                // Stack under (or over) a legend in the same corner.
                let offset = if k == 1 && legend_corner == Some(c) {
                    placed.first().map_or(0, |p| p.1 .1 + 10)
                } else {
                    0
                };
                corner_origin(occ.dims(), size, c, offset)
            }
        };
        if k == 0 {
            legend_corner = Some(corner);
        }
        draw_box(&area, rows, origin)?;
        placed.push((origin, size));
    }
    if failed != [false, false] && !force {
        return Ok(failed);
    }
    // The boxes below.
    let mut x = if side_by_side {
        (root_w - row_w) / 2
    } else {
        0
    };
    let mut y = 0;
    for (rows, (w, h)) in strip {
        if side_by_side {
            draw_box(&bottom, rows, (x, 0))?;
            x += w + gap;
        } else {
            draw_box(&bottom, rows, ((root_w - w) / 2, y))?;
            y += h + BOX_MARGIN;
        }
    }
    Ok([false, false])
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    fn convergence_plot() -> LinePlot {
        // Error ~ C · links^(−p) over many decades, like Figs 9–11.
        let series = [
            (1.0, 1.0, "Haar"),
            (2.0, 0.3, "M2"),
            (3.0, 0.05, "M3"),
            (4.0, 0.02, "M4"),
        ]
        .iter()
        .map(|&(p, c, name)| {
            let pts = (0..9)
                .map(|k| {
                    let n = 10f64.powf(1.0 + 0.5 * k as f64);
                    (n, c * n.powf(-p / 2.0))
                })
                .collect();
            Series::new(name, pts, true)
        })
        .collect();
        LinePlot {
            title: "Relative L1 error against interactions".into(),
            x_label: "number of interactions".into(),
            y_label: "relative L1 error".into(),
            log_x: true,
            log_y: true,
            series,
            notes: vec![
                "fitted slopes:".into(),
                "Haar −0.50,  M2 −1.00".into(),
                "M3 −1.50,  M4 −2.00".into(),
            ],
            ..LinePlot::default()
        }
    }

    #[test]
    fn log_log_plot_png() {
        let dir = scratch("lines");
        let path = dir.join("line_loglog.png");
        line_plot(&path, &convergence_plot()).unwrap();
        check_png(&path, DEFAULT_SIZE);
    }

    #[test]
    fn linear_plot_with_bad_values_png() {
        let dir = scratch("lines-lin");
        let path = dir.join("line_linear.png");
        let sine: Vec<(f64, f64)> = (0..200)
            .map(|i| {
                let x = i as f64 / 20.0;
                (x, x.sin())
            })
            .collect();
        let mut gappy: Vec<(f64, f64)> = (0..40)
            .map(|i| (i as f64 / 4.0, 0.5 * (i as f64 / 8.0).cos()))
            .collect();
        gappy[10].1 = f64::NAN;
        let plot = LinePlot {
            title: "Linear axes".into(),
            x_label: "s".into(),
            y_label: "value".into(),
            series: vec![
                Series::new("sin", sine, false),
                Series::new("cos/2 (gap)", gappy, true),
            ],
            notes: vec!["a NaN breaks the orange curve".into()],
            ..LinePlot::default()
        };
        line_plot(&path, &plot).unwrap();
        check_png(&path, DEFAULT_SIZE);
        // Log y with non-positive values: those are dropped, not an error.
        let path = dir.join("line_logy_nonpositive.png");
        let plot = LinePlot {
            log_y: true,
            series: vec![Series::new(
                "x²−1",
                (0..30).map(|i| (i as f64, (i * i) as f64 - 1.0)).collect(),
                true,
            )],
            ..LinePlot::default()
        };
        line_plot(&path, &plot).unwrap();
        check_png(&path, DEFAULT_SIZE);
    }

    #[test]
    fn empty_plot_is_fine() {
        let dir = scratch("lines-empty");
        let path = dir.join("empty.png");
        line_plot(
            &path,
            &LinePlot {
                title: "nothing".into(),
                ..LinePlot::default()
            },
        )
        .unwrap();
        check_png(&path, DEFAULT_SIZE);
    }

    /// The ink (darker than half white) of column `x` between rows `y0..y1`.
    fn column_ink(img: &image::RgbImage, x: u32, rows: std::ops::Range<u32>) -> usize {
        rows.filter(|&y| {
            let p = img.get_pixel(x, y).0;
            let lum = 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
            lum < 200.0
        })
        .count()
    }

    /// A densely sampled gentle curve (about 25 points per pixel column)
    /// is drawn as an even band: the ink per column varies by at most one
    /// pixel. (plotters' mitred wide lines would give it a saw-tooth edge.)
    #[test]
    fn dense_curve_has_even_width() {
        let dir = scratch("lines-dense");
        let path = dir.join("dense.png");
        let pts: Vec<(f64, f64)> = (0..20_000)
            .map(|i| {
                let s = i as f64 / 19_999.0;
                (s, 0.5 + 0.05 * (3.0 * s).sin())
            })
            .collect();
        // Two lone points in the corners stretch the y axis to [0, 1], so the
        // curve is nearly level (slope under 0.1 pixel per pixel).
        let corners = vec![(0.0, 0.0), (f64::NAN, f64::NAN), (1.0, 1.0)];
        let plot = LinePlot {
            series: vec![Series::new("", pts, false), Series::new("", corners, false)],
            ..LinePlot::default()
        };
        line_plot(&path, &plot).unwrap();
        let img = check_png(&path, DEFAULT_SIZE);
        // Columns well inside the plotting area, rows clear of the axes.
        let widths: Vec<usize> = (250..750).map(|x| column_ink(&img, x, 40..600)).collect();
        let (lo, hi) = (widths.iter().min().unwrap(), widths.iter().max().unwrap());
        assert!(*lo >= 2 && hi - lo <= 1, "ink per column from {lo} to {hi}");
    }

    /// Notes that fit nowhere free inside go below the plot: with the
    /// plotting area crossed by curves everywhere, the notes' grey border
    /// shows in the bottom rows of the image, under the axis label.
    #[test]
    fn crowded_notes_go_below() {
        let dir = scratch("lines-below");
        let path = dir.join("below.png");
        let series = (0..12)
            .map(|k| {
                let pts = (0..200)
                    .map(|i| {
                        let x = i as f64 / 199.0;
                        (x, k as f64 + 3.0 * (25.0 * x + k as f64).sin())
                    })
                    .collect();
                Series::new("", pts, false)
            })
            .collect();
        let plot = LinePlot {
            series,
            x_label: "x".into(),
            notes: vec!["a note".into(), "another note".into(), "and a third".into()],
            ..LinePlot::default()
        };
        line_plot(&path, &plot).unwrap();
        let img = check_png(&path, DEFAULT_SIZE);
        let grey = |y: u32| (0..DEFAULT_SIZE.0).any(|x| img.get_pixel(x, y).0 == [160, 160, 160]);
        assert!((DEFAULT_SIZE.1 - 30..DEFAULT_SIZE.1).any(grey));
        // Without notes the bottom rows are white.
        let plot = LinePlot {
            notes: vec![],
            ..plot
        };
        line_plot(&path, &plot).unwrap();
        let img = check_png(&path, DEFAULT_SIZE);
        let white = (DEFAULT_SIZE.1 - 10..DEFAULT_SIZE.1)
            .all(|y| (0..DEFAULT_SIZE.0).all(|x| img.get_pixel(x, y).0 == [255, 255, 255]));
        assert!(white);
    }

    #[test]
    fn runs_break_at_bad_points() {
        let pts = [(1.0, 1.0), (2.0, -1.0), (3.0, 2.0), (4.0, 3.0)];
        assert_eq!(drawable_runs(&pts, false, true).len(), 2);
        assert_eq!(drawable_runs(&pts, false, false).len(), 1);
    }
}
