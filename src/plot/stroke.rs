//! Wide, antialiased polylines for [`super::line_plot`].
//!
//! plotters strokes a wide line through integer pixel coordinates and joins
//! the segments by mitres. With many points per pixel (a densely sampled
//! function, like a radiosity solution at 64 points per element), the
//! segments between neighbouring pixels point every which way and their
//! mitres stick out of the line as a saw-tooth edge. Here a line is instead
//! drawn from sub-pixel positions as the set of pixels near the polyline:
//! each pixel gets the coverage `clamp(w/2 + ½ − d, 0, 1)` for its distance
//! `d` from the nearest segment, once per stroke (no double blending at the
//! joins). Before that the polyline is thinned to the fewest of its points
//! that keep every point within [`TOLERANCE`] pixels (Douglas–Peucker).

use plotters::prelude::*;

use super::canvas::PlotError;

/// How far, in pixels, the thinned polyline may pass from its points.
pub(crate) const TOLERANCE: f64 = 0.25;

/// Distance in pixels from `p` to the segment `a`–`b`.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// The indices of `pts` to draw through: the first and last, and enough
/// between them that every point lies within [`TOLERANCE`] of the result.
pub(crate) fn thin(pts: &[(f64, f64)]) -> Vec<usize> {
    let n = pts.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0, n - 1)];
    while let Some((a, b)) = stack.pop() {
        let (mut far, mut d_max) = (a, 0.0);
        for (i, &p) in pts.iter().enumerate().take(b).skip(a + 1) {
            let d = segment_distance(p, pts[a], pts[b]);
            if d > d_max {
                (far, d_max) = (i, d);
            }
        }
        if d_max > TOLERANCE {
            keep[far] = true;
            stack.push((a, far));
            stack.push((far, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Per-pixel coverage of a polyline of `width` pixels through `pts`
/// (sub-pixel positions, pixel (i, j) centred at (i, j)), clipped to
/// `[0, w) × [0, h)`: `(x0, y0, bw, coverage)` of its bounding box.
pub(crate) fn coverage(
    pts: &[(f64, f64)],
    width: f64,
    (w, h): (i32, i32),
) -> Option<(i32, i32, usize, Vec<f32>)> {
    let r = 0.5 * width;
    let reach = r + 1.0;
    let finite: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    if finite.is_empty() {
        return None;
    }
    let (mut lo, mut hi) = (finite[0], finite[0]);
    for p in &finite {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    let x0 = ((lo.0 - reach).floor() as i32).max(0);
    let y0 = ((lo.1 - reach).floor() as i32).max(0);
    let x1 = ((hi.0 + reach).ceil() as i32).min(w - 1);
    let y1 = ((hi.1 + reach).ceil() as i32).min(h - 1);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    let (bw, bh) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
    let mut cov = vec![0f32; bw * bh];
    let segs: Vec<((f64, f64), (f64, f64))> = if finite.len() == 1 {
        vec![(finite[0], finite[0])]
    } else {
        finite.windows(2).map(|s| (s[0], s[1])).collect()
    };
    for (a, b) in segs {
        let sx0 = ((a.0.min(b.0) - reach).floor() as i32).max(x0);
        let sx1 = ((a.0.max(b.0) + reach).ceil() as i32).min(x1);
        let sy0 = ((a.1.min(b.1) - reach).floor() as i32).max(y0);
        let sy1 = ((a.1.max(b.1) + reach).ceil() as i32).min(y1);
        for y in sy0..=sy1 {
            for x in sx0..=sx1 {
                let d = segment_distance((x as f64, y as f64), a, b);
                let c = (r + 0.5 - d).clamp(0.0, 1.0) as f32;
                let k = (y - y0) as usize * bw + (x - x0) as usize;
                if c > cov[k] {
                    cov[k] = c;
                }
            }
        }
    }
    Some((x0, y0, bw, cov))
}

/// Draws the polyline through `pts` (sub-pixel positions in `area`) with
/// `width` pixels in `color`, thinned and antialiased (module docs).
pub(crate) fn stroke<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pts: &[(f64, f64)],
    color: RGBColor,
    width: f64,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let keep: Vec<(f64, f64)> = thin(pts).into_iter().map(|i| pts[i]).collect();
    let (w, h) = area.dim_in_pixel();
    let Some((x0, y0, bw, cov)) = coverage(&keep, width, (w as i32, h as i32)) else {
        return Ok(());
    };
    for (k, &c) in cov.iter().enumerate() {
        if c > 0.0 {
            let (x, y) = (x0 + (k % bw) as i32, y0 + (k / bw) as i32);
            area.draw_pixel((x, y), &color.mix(c as f64))
                .map_err(|e| PlotError::Draw(e.to_string()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_shape() {
        // A dense straight line thins to its two ends.
        let line: Vec<(f64, f64)> = (0..1000)
            .map(|i| (i as f64 * 0.1, i as f64 * 0.05))
            .collect();
        assert_eq!(thin(&line), vec![0, 999]);
        // A spike one sample wide survives.
        let mut spike = line.clone();
        spike[500].1 += 5.0;
        assert!(thin(&spike).contains(&500));
        // Every point stays within the tolerance of the thinned polyline.
        let curve: Vec<(f64, f64)> = (0..2000)
            .map(|i| {
                let x = i as f64 * 0.3;
                (x, 100.0 + 40.0 * (x / 30.0).sin())
            })
            .collect();
        let keep = thin(&curve);
        assert!(keep.len() < 200, "{}", keep.len());
        for p in &curve {
            let d = keep
                .windows(2)
                .map(|w| segment_distance(*p, curve[w[0]], curve[w[1]]))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= TOLERANCE + 1e-12, "{d}");
        }
    }

    #[test]
    fn coverage_is_a_band_of_the_width() {
        // A horizontal line at y = 10.0, 3 px wide: rows 9–11 full, 8 and 12 half.
        let (x0, y0, bw, cov) = coverage(&[(5.0, 10.0), (50.0, 10.0)], 3.0, (100, 40)).unwrap();
        let at = |x: i32, y: i32| cov[(y - y0) as usize * bw + (x - x0) as usize];
        for y in 9..=11 {
            assert_eq!(at(20, y), 1.0);
        }
        assert_eq!(at(20, 8), 0.0);
        assert_eq!(at(20, 12), 0.0);
        // A line at y = 10.5 covers rows 9 and 12 half.
        let (_, y0, bw, cov) = coverage(&[(5.0, 10.5), (50.0, 10.5)], 3.0, (100, 40)).unwrap();
        let at = |x: i32, y: i32| cov[(y - y0) as usize * bw + (x - x0) as usize];
        assert!((at(20, 9) - 0.5).abs() < 1e-6 && (at(20, 12) - 0.5).abs() < 1e-6);
        assert_eq!(at(20, 10), 1.0);
        // Clipped away entirely: nothing.
        assert!(coverage(&[(-50.0, -50.0), (-20.0, -30.0)], 3.0, (100, 40)).is_none());
    }
}
