//! Where a dot plot puts things, in pixels: the matrix cells, the margins for
//! block labels and axes, and the legend panel on the right.
//!
//! Coordinates are continuous pixels: pixel (i, j) covers [i, i+1) × [j, j+1),
//! and it belongs to a rectangle when its centre (i + ½, j + ½) does. Cells
//! are square; their side is a whole number of pixels whenever it is at least
//! 2 (every dot then sits at the same sub-pixel phase: no moiré), and an odd
//! one from 3 to 11 pixels, so that every dot centre is a pixel centre and
//! the smallest dots stay one crisp pixel rather than four grey ones. Nothing but
//! dots and light block outlines is drawn inside the cells: the frame lies one
//! pixel outside, labels, ticks and legend in the margins.

use std::ops::Range;

/// Space above the cells: three lines of title and the top block labels.
pub(crate) const TOP: f64 = 130.0;
/// Left of the cells: the γ block labels.
pub(crate) const LEFT: f64 = 86.0;
/// Right of the cells: row ticks, their numbers and the axis name.
pub(crate) const RIGHT_AXIS: f64 = 74.0;
/// The legend and block key, right of the row axis.
pub(crate) const PANEL: f64 = 300.0;
/// Below the cells: column ticks, numbers and the axis name.
pub(crate) const BOTTOM: f64 = 72.0;
const PAD: f64 = 12.0;

/// A rectangle in continuous pixel coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl PixelRect {
    /// Whether pixel (x, y) belongs to the rectangle (its centre lies inside).
    pub fn contains_pixel(&self, x: u32, y: u32) -> bool {
        let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
        self.x0 <= cx && cx < self.x1 && self.y0 <= cy && cy < self.y1
    }

    /// The pixels that belong to the rectangle, row by row.
    pub fn pixels(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        // Pixel i belongs when v0 ≤ i + ½ < v1, i.e. ⌈v0 − ½⌉ ≤ i < ⌈v1 − ½⌉.
        let first = |v: f64| (v - 0.5).ceil().max(0.0) as u32;
        let (xa, xb, ya, yb) = (
            first(self.x0),
            first(self.x1),
            first(self.y0),
            first(self.y1),
        );
        (ya..yb).flat_map(move |y| (xa..xb).map(move |x| (x, y)))
    }
}

/// The pixel layout of one dot plot.
#[derive(Debug, Clone, PartialEq)]
pub struct DotLayout {
    /// Image size (width, height).
    pub size: (u32, u32),
    pub rows: usize,
    pub cols: usize,
    /// Top-left corner of cell (0, 0).
    pub x0: f64,
    pub y0: f64,
    /// Side of a cell.
    pub cell: f64,
}

impl DotLayout {
    /// The layout of a `rows × cols` matrix in an image of `size` pixels.
    pub fn new(rows: usize, cols: usize, size: (u32, u32)) -> DotLayout {
        let avail_w = (size.0 as f64 - LEFT - RIGHT_AXIS - PANEL - PAD).max(10.0);
        let avail_h = (size.1 as f64 - TOP - BOTTOM).max(10.0);
        let mut cell = (avail_w / cols.max(1) as f64).min(avail_h / rows.max(1) as f64);
        if cell >= 2.0 {
            cell = cell.floor();
            if (4.0..12.0).contains(&cell) && cell % 2.0 == 0.0 {
                cell -= 1.0;
            }
        }
        DotLayout {
            size,
            rows,
            cols,
            x0: LEFT,
            y0: TOP,
            cell,
        }
    }

    /// The pixels of cell (row, col).
    pub fn cell_rect(&self, row: usize, col: usize) -> PixelRect {
        self.block_rect(row..row + 1, col..col + 1)
    }

    /// The centre of cell (row, col).
    pub fn cell_centre(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.x0 + (col as f64 + 0.5) * self.cell,
            self.y0 + (row as f64 + 0.5) * self.cell,
        )
    }

    /// The pixels of the cells in `rows × cols`.
    pub fn block_rect(&self, rows: Range<usize>, cols: Range<usize>) -> PixelRect {
        PixelRect {
            x0: self.x0 + cols.start as f64 * self.cell,
            y0: self.y0 + rows.start as f64 * self.cell,
            x1: self.x0 + cols.end as f64 * self.cell,
            y1: self.y0 + rows.end as f64 * self.cell,
        }
    }

    /// The pixels of all cells.
    pub fn matrix_rect(&self) -> PixelRect {
        self.block_rect(0..self.rows, 0..self.cols)
    }

    /// The left edge of the legend panel.
    pub fn panel_x(&self) -> f64 {
        self.matrix_rect().x1 + RIGHT_AXIS
    }
}

/// An image size whose cells are `cell` pixels for a `rows × cols` matrix
/// (the inverse of [`DotLayout::new`]), at least `min`.
pub fn dot_plot_size_for(rows: usize, cols: usize, cell: f64, min: (u32, u32)) -> (u32, u32) {
    let w = (LEFT + RIGHT_AXIS + PANEL + PAD + cols as f64 * cell).ceil() as u32;
    let h = (TOP + BOTTOM + rows as f64 * cell).ceil() as u32;
    (w.max(min.0), h.max(min.1))
}

/// The image size for a `rows × cols` dot plot: `default` while its cells
/// are at least 5 pixels, then larger, for 5-pixel cells, up to a cell area
/// of 1600 pixels, beyond which the cells shrink.
pub fn dot_plot_size(rows: usize, cols: usize, default: (u32, u32)) -> (u32, u32) {
    if DotLayout::new(rows, cols, default).cell >= 5.0 {
        return default;
    }
    let n = rows.max(cols).max(1) as f64;
    dot_plot_size_for(rows, cols, (1600.0 / n).min(5.0), default)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_tile_the_matrix_in_whole_pixels() {
        let l = DotLayout::new(128, 128, (1372, 1102));
        assert_eq!(l.cell, 7.0);
        let a = l.cell_rect(3, 5);
        assert_eq!(a.pixels().count(), 49);
        assert!(a.contains_pixel((l.x0 + 5.0 * 7.0) as u32, (l.y0 + 3.0 * 7.0) as u32));
        assert!(!a.contains_pixel((l.x0 + 6.0 * 7.0) as u32, (l.y0 + 3.0 * 7.0) as u32));
        // Odd cells: every dot centre is a pixel centre.
        let (cx, cy) = l.cell_centre(3, 5);
        assert_eq!((cx.fract(), cy.fract()), (0.5, 0.5));
        assert_eq!(l.matrix_rect().pixels().count(), 896 * 896);
        assert!(l.panel_x() + PANEL <= 1372.0);
        assert_eq!(DotLayout::new(128, 128, (1260, 1000)).cell, 5.0);
        assert_eq!(DotLayout::new(64, 64, (1372, 1102)).cell, 14.0);
        assert_eq!(dot_plot_size(128, 128, (1372, 1102)), (1372, 1102));
        let big = dot_plot_size(256, 256, (1372, 1102));
        assert_eq!(DotLayout::new(256, 256, big).cell, 5.0);
    }
}
