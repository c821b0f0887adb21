//! Anti-aliased drawing straight into the RGB buffer, for what plotters'
//! bitmap backend does poorly: discs with sub-pixel radii (the dots of
//! [`super::dot_plot`]) and thick polylines with sharp turns (plotters joins
//! wide segments with mitres, which shoot long spikes out of a jump).
//!
//! Coordinates are continuous pixels: pixel (i, j) covers [i, i+1) × [j, j+1),
//! so its centre is (i + ½, j + ½).

use plotters::prelude::*;

/// An RGB buffer (row-major, 3 bytes per pixel) to paint into.
pub(crate) struct Canvas<'a> {
    buf: &'a mut [u8],
    width: usize,
    height: usize,
}

impl<'a> Canvas<'a> {
    pub(crate) fn new(buf: &'a mut [u8], width: u32, height: u32) -> Canvas<'a> {
        debug_assert_eq!(buf.len(), width as usize * height as usize * 3);
        Canvas {
            buf,
            width: width as usize,
            height: height as usize,
        }
    }

    /// Blends `color` over pixel (x, y) with weight `coverage` ∈ [0, 1].
    pub(crate) fn blend(&mut self, x: i64, y: i64, coverage: f64, color: RGBColor) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            return;
        }
        let a = coverage.clamp(0.0, 1.0);
        let i = 3 * (y as usize * self.width + x as usize);
        for (ch, c) in self.buf[i..i + 3]
            .iter_mut()
            .zip([color.0, color.1, color.2])
        {
            *ch = (*ch as f64 * (1.0 - a) + c as f64 * a).round() as u8;
        }
    }

    /// A filled disc in `color` of radius `r` pixels centred at (cx, cy).
    ///
    /// Discs of radius ≥ 0.6 px get an anti-aliased edge (coverage
    /// `clamp(r + ½ − d)` at distance d of a pixel centre). Smaller ones put
    /// their area π r² of ink, split bilinearly, on the four nearest pixels,
    /// so darkness stays proportional to area however small the dot.
    pub(crate) fn disc_in(&mut self, cx: f64, cy: f64, r: f64, color: RGBColor) {
        if r < 0.6 {
            let ink = std::f64::consts::PI * r * r;
            let (fx, fy) = (cx - 0.5, cy - 0.5);
            let (ix, iy) = (fx.floor(), fy.floor());
            let (tx, ty) = (fx - ix, fy - iy);
            let (ix, iy) = (ix as i64, iy as i64);
            self.blend(ix, iy, ink * (1.0 - tx) * (1.0 - ty), color);
            self.blend(ix + 1, iy, ink * tx * (1.0 - ty), color);
            self.blend(ix, iy + 1, ink * (1.0 - tx) * ty, color);
            self.blend(ix + 1, iy + 1, ink * tx * ty, color);
            return;
        }
        let x_lo = (cx - r - 1.0).floor() as i64;
        let x_hi = (cx + r + 1.0).ceil() as i64;
        let y_lo = (cy - r - 1.0).floor() as i64;
        let y_hi = (cy + r + 1.0).ceil() as i64;
        for y in y_lo..=y_hi {
            for x in x_lo..=x_hi {
                let dx = x as f64 + 0.5 - cx;
                let dy = y as f64 + 0.5 - cy;
                let cov = r + 0.5 - (dx * dx + dy * dy).sqrt();
                if cov > 0.0 {
                    self.blend(x, y, cov, color);
                }
            }
        }
    }

    /// A polyline of width `width` pixels with round joins and caps, clipped
    /// to `clip` = (x0, y0, x1, y1). Each pixel takes the largest coverage
    /// of any segment, so overlapping segments never darken twice.
    pub(crate) fn stroke(&mut self, s: &Stroke) {
        if s.points.is_empty() {
            return;
        }
        let hw = 0.5 * s.width;
        let (cx0, cy0, cx1, cy1) = s.clip;
        let bound = |v: f64, lo: f64, hi: f64| v.clamp(lo, hi);
        let (mut bx0, mut by0, mut bx1, mut by1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &(x, y) in &s.points {
            bx0 = bx0.min(x);
            by0 = by0.min(y);
            bx1 = bx1.max(x);
            by1 = by1.max(y);
        }
        let x_lo = bound((bx0 - hw - 1.0).floor(), cx0, cx1) as i64;
        let x_hi = bound((bx1 + hw + 1.0).ceil(), cx0, cx1) as i64;
        let y_lo = bound((by0 - hw - 1.0).floor(), cy0, cy1) as i64;
        let y_hi = bound((by1 + hw + 1.0).ceil(), cy0, cy1) as i64;
        if x_hi <= x_lo || y_hi <= y_lo {
            return;
        }
        let bw = (x_hi - x_lo) as usize;
        let bh = (y_hi - y_lo) as usize;
        let mut cov = vec![0.0f32; bw * bh];
        let segments: Vec<((f64, f64), (f64, f64))> = if s.points.len() == 1 {
            vec![(s.points[0], s.points[0])]
        } else {
            s.points.windows(2).map(|w| (w[0], w[1])).collect()
        };
        for (a, b) in segments {
            let sx0 = ((a.0.min(b.0) - hw - 1.0).floor() as i64).max(x_lo);
            let sx1 = ((a.0.max(b.0) + hw + 1.0).ceil() as i64).min(x_hi);
            let sy0 = ((a.1.min(b.1) - hw - 1.0).floor() as i64).max(y_lo);
            let sy1 = ((a.1.max(b.1) + hw + 1.0).ceil() as i64).min(y_hi);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            for y in sy0..sy1 {
                for x in sx0..sx1 {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    let t = if len2 > 0.0 {
                        (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let (ex, ey) = (a.0 + t * dx - px, a.1 + t * dy - py);
                    let c = (hw + 0.5 - (ex * ex + ey * ey).sqrt()).clamp(0.0, 1.0) as f32;
                    let k = (y - y_lo) as usize * bw + (x - x_lo) as usize;
                    if c > cov[k] {
                        cov[k] = c;
                    }
                }
            }
        }
        for y in 0..bh {
            for x in 0..bw {
                let c = cov[y * bw + x];
                if c > 0.0 {
                    self.blend(x_lo + x as i64, y_lo + y as i64, c as f64, s.color);
                }
            }
        }
    }
}

/// A polyline to paint after plotters has finished, in continuous pixels.
#[derive(Debug, Clone)]
pub(crate) struct Stroke {
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub width: f64,
    /// (x0, y0, x1, y1): nothing is painted outside.
    pub clip: (f64, f64, f64, f64),
}

/// The affine map from a chart's data coordinates to continuous pixels,
/// read off two opposite corners of its plotting range.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PixelMap {
    x: (f64, f64, f64, f64),
    y: (f64, f64, f64, f64),
}

impl PixelMap {
    /// From two data points and the pixels (as plotters maps them) they land on.
    pub(crate) fn new(
        (xa, ya): (f64, f64),
        pa: (i32, i32),
        (xb, yb): (f64, f64),
        pb: (i32, i32),
    ) -> PixelMap {
        PixelMap {
            x: (xa, xb, pa.0 as f64 + 0.5, pb.0 as f64 + 0.5),
            y: (ya, yb, pa.1 as f64 + 0.5, pb.1 as f64 + 0.5),
        }
    }

    pub(crate) fn map(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let lin = |(a, b, pa, pb): (f64, f64, f64, f64), v: f64| pa + (v - a) / (b - a) * (pb - pa);
        (lin(self.x, x), lin(self.y, y))
    }

    /// The pixel rectangle spanned by the two reference points, as a clip box.
    pub(crate) fn clip(&self, pad: f64) -> (f64, f64, f64, f64) {
        let (x0, x1) = (self.x.2.min(self.x.3), self.x.2.max(self.x.3));
        let (y0, y1) = (self.y.2.min(self.y.3), self.y.2.max(self.y.3));
        (x0 - pad, y0 - pad, x1 + pad, y1 + pad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_paints_without_spikes() {
        let (w, h) = (60u32, 60u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        let mut c = Canvas::new(&mut buf, w, h);
        // A very sharp turn: a mitred join would shoot far above y = 10.
        c.stroke(&Stroke {
            points: vec![(10.0, 50.0), (30.0, 10.0), (31.0, 50.0)],
            color: BLACK,
            width: 3.0,
            clip: (0.0, 0.0, 60.0, 60.0),
        });
        for y in 0..7usize {
            for x in 0..60usize {
                assert_eq!(buf[3 * (y * 60 + x)], 255, "ink at ({x}, {y})");
            }
        }
        assert!(buf[3 * (11 * 60 + 30)] < 128);
    }

    #[test]
    fn pixel_map_is_affine() {
        let m = PixelMap::new((0.0, 1.0), (10, 100), (1.0, -1.0), (110, 300));
        assert_eq!(m.map((0.5, 0.0)), (60.5, 200.5));
    }
}
