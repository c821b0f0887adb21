//! Line plots with a legend, corner notes and optional log axes, for the
//! paper's error curves (Figs 9–11: relative L1 error against interactions
//! or work, on log–log axes).
//!
//! Axes and ticks come from [`super::axis`]. Non-positive values cannot be
//! shown on a log axis: they are dropped, and the curve is broken there
//! rather than drawn across the gap. The legend and the notes sit in white
//! boxes in corners of the plotting area; [`Corner::Auto`] picks the corner
//! covering the fewest curve points.

use std::path::Path;

use plotters::prelude::*;

use super::axis::Axis;
use super::{bold, render_png, Area, PlotError, FONT};

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The legend entry; an empty name is left out of the legend.
    pub name: String,
    /// The points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Draw a marker at every point as well as the line.
    pub marker: bool,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, marker: bool) -> Series {
        Series {
            name: name.into(),
            points,
            marker,
        }
    }
}

/// A corner of the plotting area, for the legend and the notes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corner {
    /// The corner whose box covers the fewest curve points (the legend picks
    /// first; the notes then avoid the legend's corner).
    #[default]
    Auto,
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

/// A line plot: several [`Series`], optional log axes, a legend and a few
/// lines of notes (e.g. fitted slopes) in a corner.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    /// Text lines drawn in a box in `notes_corner`.
    pub notes: Vec<String>,
    pub legend_corner: Corner,
    pub notes_corner: Corner,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl Default for LinePlot {
    fn default() -> Self {
        LinePlot {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            notes: Vec::new(),
            legend_corner: Corner::Auto,
            notes_corner: Corner::Auto,
            size: DEFAULT_SIZE,
        }
    }
}

/// The default image size of a line plot.
pub const DEFAULT_SIZE: (u32, u32) = (900, 700);

/// Series colours: distinct, and distinguishable by most colour-blind readers
/// (Okabe–Ito, then a few more).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(170, 50, 50),
    RGBColor(110, 110, 110),
    RGBColor(120, 80, 170),
];

/// The colour of series `i`.
pub fn series_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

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

/// The marker half-size in pixels.
const MARKER_SIZE: i32 = 5;

/// The corners of a diamond of half-diagonal `r` around `at`.
fn diamond(at: (i32, i32), r: i32) -> Vec<(i32, i32)> {
    vec![
        (at.0, at.1 - r),
        (at.0 + r, at.1),
        (at.0, at.1 + r),
        (at.0 - r, at.1),
    ]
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

/// The body of [`line_plot`], a named function so its lifetimes are explicit.
fn draw_lines<'a>(
    root: &Area<'a>,
    plot: &LinePlot,
    runs: &[Vec<Vec<(f64, f64)>>],
    x_axis: &Axis,
    y_axis: &Axis,
) -> Result<(), PlotError> {
    {
        let mut builder = ChartBuilder::on(root);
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

        for (i, (series, runs)) in plot.series.iter().zip(runs).enumerate() {
            let color = series_color(i);
            for run in runs {
                chart.draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(3)))?;
                if series.marker {
                    let style = color.filled();
                    let s = MARKER_SIZE;
                    match i % 4 {
                        0 => chart.draw_series(run.iter().map(|&p| Circle::new(p, s, style)))?,
                        1 => chart.draw_series(run.iter().map(|&p| {
                            EmptyElement::at(p) + Rectangle::new([(-s, -s), (s, s)], style)
                        }))?,
                        2 => chart.draw_series(
                            run.iter().map(|&p| TriangleMarker::new(p, s + 1, style)),
                        )?,
                        _ => chart.draw_series(run.iter().map(|&p| {
                            EmptyElement::at(p) + Polygon::new(diamond((0, 0), s + 1), style)
                        }))?,
                    };
                }
            }
        }

        let area = chart.plotting_area().strip_coord_spec();
        let base = chart.plotting_area().get_base_pixel();
        let mut occupied: Vec<(i32, i32)> = Vec::new();
        for run in runs.iter().flatten() {
            for w in run.windows(2) {
                let (a, b) = (chart.backend_coord(&w[0]), chart.backend_coord(&w[1]));
                let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 6).max(1);
                for k in 0..=steps {
                    let t = k as f64 / steps as f64;
                    occupied.push((
                        (a.0 as f64 + t * (b.0 - a.0) as f64) as i32 - base.0,
                        (a.1 as f64 + t * (b.1 - a.1) as f64) as i32 - base.1,
                    ));
                }
            }
            if let [p] = run.as_slice() {
                let q = chart.backend_coord(p);
                occupied.push((q.0 - base.0, q.1 - base.1));
            }
        }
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
        let legend_corner = choose_corner(&area, &legend, plot.legend_corner, &occupied, None);
        let legend_h = corner_box(&area, &legend, legend_corner, 0)?;
        let notes: Vec<BoxRow> = plot
            .notes
            .iter()
            .map(|n| BoxRow {
                text: n.clone(),
                key: None,
            })
            .collect();
        let avoid = (legend_h > 0).then_some(legend_corner);
        let notes_corner = choose_corner(&area, &notes, plot.notes_corner, &occupied, avoid);
        let offset = if notes_corner == legend_corner && legend_h > 0 {
            legend_h + 10
        } else {
            0
        };
        corner_box(&area, &notes, notes_corner, offset)?;
        Ok(())
    }
}

/// One line of a legend or notes box: text, and for a legend entry the
/// series index and whether it has markers.
struct BoxRow {
    text: String,
    key: Option<(usize, bool)>,
}

/// A marker of series `i`'s shape (circle, square, triangle, diamond) in pixels.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    i: usize,
    at: (i32, i32),
    color: RGBColor,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let s = MARKER_SIZE;
    let style = color.filled();
    match i % 4 {
        0 => area.draw(&Circle::new(at, s, style)),
        1 => area.draw(&Rectangle::new(
            [(at.0 - s, at.1 - s), (at.0 + s, at.1 + s)],
            style,
        )),
        2 => area.draw(&TriangleMarker::new(at, s + 1, style)),
        _ => area.draw(&Polygon::new(diamond(at, s + 1), style)),
    }
    .map_err(|e| PlotError::Draw(e.to_string()))
}

/// Resolves [`Corner::Auto`]: the corner (other than `avoid`) whose box would
/// cover the fewest of the `occupied` pixels; ties go to upper right, upper
/// left, lower right, lower left in that order.
fn choose_corner<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    rows: &[BoxRow],
    wanted: Corner,
    occupied: &[(i32, i32)],
    avoid: Option<Corner>,
) -> Corner {
    if wanted != Corner::Auto {
        return wanted;
    }
    let candidates = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ];
    let (w, h) = box_size(area, rows);
    let mut best = (usize::MAX, Corner::UpperRight);
    for c in candidates.into_iter().filter(|&c| Some(c) != avoid) {
        let (x0, y0) = box_origin(area, (w, h), c, 0);
        let pad = 8;
        let hits = occupied
            .iter()
            .filter(|&&(x, y)| {
                x >= x0 - pad && x <= x0 + w + pad && y >= y0 - pad && y <= y0 + h + pad
            })
            .count();
        if hits < best.0 {
            best = (hits, c);
        }
    }
    best.1
}

const BOX_LINE: i32 = 24;
const BOX_PAD: i32 = 10;
const BOX_MARGIN: i32 = 12;

fn box_font() -> TextStyle<'static> {
    (FONT, 16).into_font().color(&BLACK)
}

fn key_width(rows: &[BoxRow]) -> i32 {
    if rows.iter().any(|r| r.key.is_some()) {
        44
    } else {
        0
    }
}

/// The (width, height) in pixels of the box holding `rows`.
fn box_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    rows: &[BoxRow],
) -> (i32, i32) {
    let font = box_font();
    let text_w = rows
        .iter()
        .map(|r| {
            area.estimate_text_size(&r.text, &font)
                .map(|(w, _)| w)
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0) as i32;
    (
        key_width(rows) + text_w + 2 * BOX_PAD,
        BOX_LINE * rows.len() as i32 + 2 * BOX_PAD - 6,
    )
}

/// The upper-left pixel of a box of `size` in `corner`, `offset` further in.
fn box_origin<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (box_w, box_h): (i32, i32),
    corner: Corner,
    offset: i32,
) -> (i32, i32) {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let x0 = match corner {
        Corner::UpperLeft | Corner::LowerLeft => BOX_MARGIN,
        _ => w - BOX_MARGIN - box_w,
    };
    let y0 = match corner {
        Corner::UpperLeft | Corner::UpperRight | Corner::Auto => BOX_MARGIN + offset,
        _ => h - BOX_MARGIN - box_h - offset,
    };
    (x0, y0)
}

/// A white box of `rows` in `corner` of `area`, pushed `offset` pixels away
/// from the corner vertically (to stack two boxes). Returns its height (0 for
/// no rows).
fn corner_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    rows: &[BoxRow],
    corner: Corner,
    offset: i32,
) -> Result<i32, PlotError>
where
    DB::ErrorType: 'static,
{
    if rows.is_empty() {
        return Ok(0);
    }
    let font = box_font();
    let (line_h, pad, key_w) = (BOX_LINE, BOX_PAD, key_width(rows));
    let (box_w, box_h) = box_size(area, rows);
    let (x0, y0) = box_origin(area, (box_w, box_h), corner, offset);
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Draw(e.to_string());
    let rect = [(x0, y0), (x0 + box_w, y0 + box_h)];
    area.draw(&Rectangle::new(rect, WHITE.mix(0.9).filled()))
        .map_err(err)?;
    area.draw(&Rectangle::new(rect, RGBColor(160, 160, 160)))
        .map_err(err)?;
    for (k, row) in rows.iter().enumerate() {
        let y = y0 + pad + line_h * k as i32;
        let mid = y + 9;
        if let Some((i, with_marker)) = row.key {
            let color = series_color(i);
            area.draw(&PathElement::new(
                vec![(x0 + pad, mid), (x0 + pad + 34, mid)],
                color.stroke_width(3),
            ))
            .map_err(err)?;
            if with_marker {
                draw_marker(area, i, (x0 + pad + 17, mid), color)?;
            }
        }
        area.draw(&Text::new(
            row.text.clone(),
            (x0 + pad + key_w, y),
            font.clone(),
        ))
        .map_err(err)?;
    }
    Ok(box_h)
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{check_png, scratch};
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

    #[test]
    fn runs_break_at_bad_points() {
        let pts = [(1.0, 1.0), (2.0, -1.0), (3.0, 2.0), (4.0, 3.0)];
        assert_eq!(drawable_runs(&pts, false, true).len(), 2);
        assert_eq!(drawable_runs(&pts, false, false).len(), 1);
    }
}
