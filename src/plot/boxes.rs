//! The legend and notes boxes of [`super::line_plot`], and where they go.
//!
//! A box in [`Corner::Auto`] is put where it covers no curve: the pixels the
//! curves and markers occupy are marked in an [`Occupancy`] map, and of the
//! positions along the edges of the plotting area (on a 4-pixel grid) whose
//! box, widened by [`CLEARANCE`], holds no marked pixel and does not meet
//! the boxes already placed, the one nearest a corner wins (ties: upper
//! right, upper left, lower right, lower left). When there is no such
//! position the box goes below the plot, outside the axes
//! ([`Corner::Below`]). (Boxes are kept to the edges: one floating between
//! the curves reads as part of the data.)

use plotters::prelude::*;

use super::canvas::{PlotError, FONT};
use super::line_spec::{draw_marker, series_color, Corner};

/// One line of a legend or notes box: text, and for a legend entry the
/// series index and whether it has markers.
pub(crate) struct BoxRow {
    pub text: String,
    pub key: Option<(usize, bool)>,
}

const BOX_LINE: i32 = 24;
const BOX_PAD: i32 = 10;
/// Pixels between a box and the edge of the plotting area (or another box).
pub(crate) const BOX_MARGIN: i32 = 12;
/// Pixels a box keeps from any curve or marker.
pub(crate) const CLEARANCE: i32 = 8;
/// The grid of candidate box positions, pixels.
const GRID: i32 = 4;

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
pub(crate) fn box_size<DB: DrawingBackend>(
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

/// The upper-left pixel of a box of `size` in `corner` of an area of
/// `dims`, `offset` further in vertically (to stack two boxes).
pub(crate) fn corner_origin(
    (w, h): (i32, i32),
    (box_w, box_h): (i32, i32),
    corner: Corner,
    offset: i32,
) -> (i32, i32) {
    let x0 = match corner {
        Corner::UpperLeft | Corner::LowerLeft => BOX_MARGIN,
        _ => w - BOX_MARGIN - box_w,
    };
    let y0 = match corner {
        Corner::LowerRight | Corner::LowerLeft => h - BOX_MARGIN - box_h - offset,
        _ => BOX_MARGIN + offset,
    };
    (x0, y0)
}

/// A white box of `rows` with its upper-left pixel at `(x0, y0)` of `area`.
pub(crate) fn draw_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    rows: &[BoxRow],
    (x0, y0): (i32, i32),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    if rows.is_empty() {
        return Ok(());
    }
    let font = box_font();
    let (line_h, pad, key_w) = (BOX_LINE, BOX_PAD, key_width(rows));
    let (box_w, box_h) = box_size(area, rows);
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
    Ok(())
}

/// The pixels of a plotting area that curves and markers cover, with a
/// summed-area table for counting them in any rectangle.
pub(crate) struct Occupancy {
    w: i32,
    h: i32,
    marked: Vec<bool>,
    /// `sat[(y + 1) * (w + 1) + x + 1]` = marked pixels in [0, x] × [0, y].
    sat: Vec<u32>,
}

impl Occupancy {
    pub(crate) fn new((w, h): (i32, i32)) -> Occupancy {
        let (w, h) = (w.max(1), h.max(1));
        Occupancy {
            w,
            h,
            marked: vec![false; (w * h) as usize],
            sat: Vec::new(),
        }
    }

    fn mark(&mut self, (x, y): (i32, i32)) {
        if (0..self.w).contains(&x) && (0..self.h).contains(&y) {
            self.marked[(y * self.w + x) as usize] = true;
        }
    }

    /// Marks the straight segment from `a` to `b`, one pixel per step.
    pub(crate) fn segment(&mut self, a: (i32, i32), b: (i32, i32)) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).max(1);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            self.mark((
                (a.0 as f64 + t * (b.0 - a.0) as f64).round() as i32,
                (a.1 as f64 + t * (b.1 - a.1) as f64).round() as i32,
            ));
        }
    }

    /// Marks the square of half-side `r` around `c` (a marker).
    pub(crate) fn square(&mut self, c: (i32, i32), r: i32) {
        for y in c.1 - r..=c.1 + r {
            for x in c.0 - r..=c.0 + r {
                self.mark((x, y));
            }
        }
    }

    /// Builds the summed-area table; call once, after marking.
    pub(crate) fn finish(&mut self) {
        let (w, h) = (self.w as usize, self.h as usize);
        let mut sat = vec![0u32; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0u32;
            for x in 0..w {
                row += self.marked[y * w + x] as u32;
                sat[(y + 1) * (w + 1) + x + 1] = sat[y * (w + 1) + x + 1] + row;
            }
        }
        self.sat = sat;
    }

    /// Marked pixels in the rectangle [x0, x1] × [y0, y1] (clipped).
    pub(crate) fn count(&self, (x0, y0): (i32, i32), (x1, y1): (i32, i32)) -> u32 {
        let (x0, y0) = (x0.max(0), y0.max(0));
        let (x1, y1) = (x1.min(self.w - 1), y1.min(self.h - 1));
        if x0 > x1 || y0 > y1 || self.sat.is_empty() {
            return 0;
        }
        let w1 = (self.w + 1) as usize;
        let at = |x: i32, y: i32| self.sat[y as usize * w1 + x as usize];
        at(x1 + 1, y1 + 1) + at(x0, y0) - at(x0, y1 + 1) - at(x1 + 1, y0)
    }

    /// Marked pixels under a box of `size` at `origin`, widened by [`CLEARANCE`].
    pub(crate) fn hits(&self, origin: (i32, i32), size: (i32, i32)) -> u32 {
        self.count(
            (origin.0 - CLEARANCE, origin.1 - CLEARANCE),
            (origin.0 + size.0 + CLEARANCE, origin.1 + size.1 + CLEARANCE),
        )
    }

    pub(crate) fn dims(&self) -> (i32, i32) {
        (self.w, self.h)
    }
}

/// The corners in order of preference.
const CORNERS: [Corner; 4] = [
    Corner::UpperRight,
    Corner::UpperLeft,
    Corner::LowerRight,
    Corner::LowerLeft,
];

/// A placed box: its upper-left pixel and its size.
pub(crate) type Placed = ((i32, i32), (i32, i32));

/// Whether two boxes come within [`BOX_MARGIN`] of each other.
fn near(a: Placed, b: Placed) -> bool {
    let m = BOX_MARGIN;
    a.0 .0 < b.0 .0 + b.1 .0 + m
        && b.0 .0 < a.0 .0 + a.1 .0 + m
        && a.0 .1 < b.0 .1 + b.1 .1 + m
        && b.0 .1 < a.0 .1 + a.1 .1 + m
}

/// The upper-left pixel of a box of `size` that covers no occupied pixel
/// and keeps clear of the `placed` boxes, nearest a corner (module docs);
/// None when there is none.
pub(crate) fn free_spot(
    occ: &Occupancy,
    size: (i32, i32),
    placed: &[Placed],
) -> Option<(i32, i32)> {
    let (w, h) = occ.dims();
    let (bw, bh) = size;
    let (x_max, y_max) = (w - BOX_MARGIN - bw, h - BOX_MARGIN - bh);
    if x_max < BOX_MARGIN || y_max < BOX_MARGIN {
        return None;
    }
    // Candidate coordinates on the grid, always including both ends.
    let coords = |max: i32| -> Vec<i32> {
        let mut v: Vec<i32> = (BOX_MARGIN..max).step_by(GRID as usize).collect();
        v.push(max);
        v
    };
    let (xs, ys) = (coords(x_max), coords(y_max));
    let mut best: Option<(f64, (i32, i32))> = None;
    for &y in &ys {
        for &x in &xs {
            // Only along the edges: a box floating among the curves reads as data.
            let on_edge = x == BOX_MARGIN || x == x_max || y == BOX_MARGIN || y == y_max;
            if !on_edge {
                continue;
            }
            if occ.hits((x, y), size) > 0 || placed.iter().any(|&p| near(p, ((x, y), size))) {
                continue;
            }
            let score = CORNERS
                .iter()
                .enumerate()
                .map(|(k, &c)| {
                    let (cx, cy) = corner_origin((w, h), size, c, 0);
                    (((x - cx).pow(2) + (y - cy).pow(2)) as f64).sqrt() + 1e-3 * k as f64
                })
                .fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(s, _)| score < s) {
                best = Some((score, (x, y)));
            }
        }
    }
    best.map(|b| b.1)
}

/// The corner (other than `avoid`) whose box of `size` covers the fewest
/// occupied pixels: the last resort when a box fits nowhere else.
pub(crate) fn fewest_hits_corner(
    occ: &Occupancy,
    size: (i32, i32),
    avoid: Option<Corner>,
) -> Corner {
    let mut best = (u32::MAX, Corner::UpperRight);
    for c in CORNERS.into_iter().filter(|&c| Some(c) != avoid) {
        let hits = occ.hits(corner_origin(occ.dims(), size, c, 0), size);
        if hits < best.0 {
            best = (hits, c);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occupancy_counts_and_free_spots() {
        let mut occ = Occupancy::new((200, 100));
        occ.segment((0, 10), (199, 10));
        occ.square((100, 80), 2);
        occ.finish();
        assert_eq!(occ.count((0, 0), (199, 99)), 200 + 25);
        assert_eq!(occ.count((0, 11), (199, 70)), 0);
        assert_eq!(occ.hits((50, 20), (40, 30)), 0);
        assert!(occ.hits((50, 12), (40, 30)) > 0);
        // The free spot keeps clear of the line at y = 10 and nears the
        // upper right corner.
        let spot = free_spot(&occ, (40, 30), &[]).unwrap();
        assert!(spot.1 >= 10 + CLEARANCE, "{spot:?}");
        assert_eq!(spot.0, 200 - BOX_MARGIN - 40);
        assert_eq!(occ.hits(spot, (40, 30)), 0);
        // A box that fits the area but no free region of it gets no spot.
        assert_eq!(free_spot(&occ, (100, 70), &[]), None);
        // A placed box is avoided.
        let other = free_spot(&occ, (40, 30), &[(spot, (40, 30))]).unwrap();
        assert!(!near((spot, (40, 30)), (other, (40, 30))));
    }
}
