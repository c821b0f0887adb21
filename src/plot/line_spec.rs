//! What a line plot ([`super::line_plot`]) shows: its [`Series`], where its
//! legend and notes go ([`Corner`]), the series colours and marker shapes.
//! Shared with the legend boxes ([`super::boxes`]), which draw the same
//! markers.

use plotters::prelude::*;

use super::canvas::PlotError;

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

/// Where the legend or the notes go: a corner of the plotting area, below
/// the plot, or [`Corner::Auto`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corner {
    /// A place inside the plotting area where the box covers no curve or
    /// marker, nearest a corner (the legend picks first, the notes then keep
    /// clear of it); below the plot when there is none.
    #[default]
    Auto,
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    /// Under the plot, outside the axes (the plotting area shrinks to make room).
    Below,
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

/// The marker half-size in pixels.
pub(crate) const MARKER_SIZE: i32 = 5;

/// The corners of a diamond of half-diagonal `r` around `at`.
fn diamond(at: (i32, i32), r: i32) -> Vec<(i32, i32)> {
    vec![
        (at.0, at.1 - r),
        (at.0 + r, at.1),
        (at.0, at.1 + r),
        (at.0 - r, at.1),
    ]
}

/// A marker of series `i`'s shape (circle, square, triangle, diamond) in pixels.
pub(crate) fn draw_marker<DB: DrawingBackend>(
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
