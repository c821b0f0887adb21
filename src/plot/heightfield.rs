//! Heightfields over the unit square, after the paper's Fig 13 (the exact
//! radiosity on the receiver, and the errors of the Haar, F2 and F3
//! solutions, as surfaces): a grid of 3D surface plots.
//!
//! plotters' [`SurfaceSeries`] cuts each grid into quadrilaterals; they are
//! then drawn far to near (plotters itself paints in the series' order,
//! which hides the wrong faces from some view angles), each filled with a
//! colour for its height, lit from the upper left so the shape reads, and
//! outlined with thin dark lines when the grid is coarse enough for a mesh
//! to help. Signed data (z range below and above 0) gets a diverging
//! blue–white–red map centred on 0, other data viridis.

use std::path::Path;

use plotters::element::PointCollection;
use plotters::prelude::*;

use super::canvas::{bold, centered_text, draw_header, render_png, Area, PlotError, FONT};
use super::field::{diverging, grid_shape, shade, short, tick_label, ticks, viridis};

/// One surface of a [`HeightfieldPlot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeightPanel {
    /// The caption above the surface.
    pub label: String,
    /// Samples along u (across a row).
    pub nx: usize,
    /// Samples along v (rows).
    pub ny: usize,
    /// `nx × ny` samples, row-major: `values[j * nx + i]` is the value at
    /// the centre `((i + ½)/nx, (j + ½)/ny)` of cell (i, j) of the unit square.
    pub values: Vec<f64>,
    /// The vertical range; values outside it are clipped to it. `None`:
    /// round limits covering the values and 0. Give several panels the same
    /// range to compare them (e.g. the error surfaces of Fig 13).
    pub z_range: Option<(f64, f64)>,
}

/// What [`heightfield_plot`] draws: a 2×2 grid for four panels, one row for
/// up to three, otherwise as square a grid as fits.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeightfieldPlot {
    pub title: String,
    pub subtitle: String,
    pub panels: Vec<HeightPanel>,
}

const HEADER: i32 = 96;
const SIDE: i32 = 16;
const CELL_W: i32 = 600;
const CELL_H: i32 = 520;
const LABEL: i32 = 34;

/// The most panels [`heightfield_plot`] lays out.
pub const MAX_PANELS: usize = 9;

/// The image size of [`heightfield_plot`] for `plot` (it depends only on
/// the number of panels).
pub fn heightfield_plot_size(plot: &HeightfieldPlot) -> (u32, u32) {
    let (cols, rows) = grid_shape(plot.panels.len().max(1));
    let w = 2 * SIDE + cols as i32 * CELL_W;
    let h = HEADER + rows as i32 * CELL_H + SIDE;
    (w.max(700) as u32, h as u32)
}

/// Round limits covering `values` and 0 (a flat field gets ±1 or ±10 %).
fn auto_range(values: &[f64]) -> (f64, f64) {
    let lo = values.iter().fold(0.0f64, |m, &v| m.min(v));
    let hi = values.iter().fold(0.0f64, |m, &v| m.max(v));
    if hi - lo <= 0.0 {
        return (-1.0, 1.0);
    }
    let t = ticks(lo, hi, 4);
    let step = if t.len() > 1 { t[1] - t[0] } else { hi - lo };
    ((lo / step).floor() * step, (hi / step).ceil() * step)
}

/// Fig 13: each panel of `plot` as a lit, height-coloured 3D surface over
/// the unit square (u across, v into the page, the value up), written as a
/// PNG to `path`.
pub fn heightfield_plot(path: &Path, plot: &HeightfieldPlot) -> Result<(), PlotError> {
    let n = plot.panels.len();
    if n == 0 {
        return Err(PlotError::InvalidInput(
            "heightfield plot with no panels".into(),
        ));
    }
    if n > MAX_PANELS {
        return Err(PlotError::InvalidInput(format!(
            "heightfield plot of {n} panels; at most {MAX_PANELS} fit"
        )));
    }
    let mut ranges = Vec::with_capacity(n);
    for (k, p) in plot.panels.iter().enumerate() {
        if p.nx < 2 || p.ny < 2 || p.values.len() != p.nx * p.ny {
            return Err(PlotError::InvalidInput(format!(
                "heightfield panel {k} (`{}`) is {}×{} (each at least 2) with {} values",
                p.label,
                p.nx,
                p.ny,
                p.values.len()
            )));
        }
        if let Some(bad) = p.values.iter().find(|v| !v.is_finite()) {
            return Err(PlotError::InvalidInput(format!(
                "heightfield panel {k} (`{}`) has a non-finite value ({bad})",
                p.label
            )));
        }
        let r = match p.z_range {
            Some((a, b)) if a.is_finite() && b.is_finite() && b > a => (a, b),
            Some((a, b)) => {
                return Err(PlotError::InvalidInput(format!(
                    "heightfield panel {k} (`{}`) has an empty z range [{a}, {b}]",
                    p.label
                )))
            }
            None => auto_range(&p.values),
        };
        ranges.push(r);
    }
    let (width, height) = heightfield_plot_size(plot);
    let (cols, _) = grid_shape(n);
    let left = (width as i32 - cols as i32 * CELL_W) / 2;

    let draw = |root: &Area| -> Result<(), PlotError> {
        draw_header(root, &plot.title, &plot.subtitle, None)?;
        for (k, (p, &range)) in plot.panels.iter().zip(&ranges).enumerate() {
            let (c, r) = ((k % cols) as i32, (k / cols) as i32);
            let cell = root.clone().shrink(
                (left + c * CELL_W, HEADER + r * CELL_H),
                (CELL_W as u32, CELL_H as u32),
            );
            surface_panel(&cell, p, range)?;
        }
        Ok(())
    };
    render_png(path, (width, height), draw, |_, _| {})
}

/// One surface in its cell: caption, 3D axes, the sorted, lit quads.
fn surface_panel(cell: &Area, p: &HeightPanel, (z_lo, z_hi): (f64, f64)) -> Result<(), PlotError> {
    let (min, max) = p
        .values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    centered_text(cell, &p.label, 4, &bold(18.0).color(&BLACK))?;
    centered_text(
        cell,
        &format!(
            "{}×{} samples,  min {},  max {}",
            p.nx,
            p.ny,
            short(min),
            short(max)
        ),
        28,
        &(FONT, 14).into_font().color(&RGBColor(90, 90, 90)),
    )?;
    let (_, body) = cell.split_vertically(LABEL + 14);
    let (bw, bh) = body.dim_in_pixel();
    let mut chart =
        ChartBuilder::on(&body)
            .margin(6)
            .build_cartesian_3d(0.0..1.0, z_lo..z_hi, 0.0..1.0)?;
    // A flat box (height ½ of the side), seen from the front left, above.
    let side = f64::from(bw.min(bh));
    chart.set_3d_pixel_range((
        (0.78 * side) as i32,
        (0.42 * side) as i32,
        (0.78 * side) as i32,
    ));
    chart.with_projection(|mut pb| {
        pb.yaw = 0.62;
        pb.pitch = 0.5;
        pb.scale = 0.95;
        pb.into_matrix()
    });
    let z_ticks = ticks(z_lo, z_hi, 4);
    let z_step = if z_ticks.len() > 1 {
        z_ticks[1] - z_ticks[0]
    } else {
        z_hi - z_lo
    };
    let z_fmt = move |v: &f64| tick_label(*v, z_step);
    let uv_fmt = |v: &f64| tick_label(*v, 0.5);
    chart
        .configure_axes()
        .x_labels(3)
        .z_labels(3)
        .y_labels(7)
        .max_light_lines(1)
        .light_grid_style(RGBColor(238, 238, 238))
        .bold_grid_style(RGBColor(205, 205, 205))
        .axis_panel_style(RGBColor(250, 250, 250).filled())
        .label_style((FONT, 14).into_font().color(&BLACK))
        .x_formatter(&uv_fmt)
        .z_formatter(&uv_fmt)
        .y_formatter(&z_fmt)
        .draw()?;

    // Axis names outside the middle of the nearer of each pair of bottom
    // edges, where plotters puts the tick labels.
    let name = (FONT, 17).into_font().color(&RGBColor(40, 40, 40));
    let coord = chart.as_coord_spec().clone();
    let nearer = |a: (f64, f64, f64), b: (f64, f64, f64)| {
        if coord.projected_depth(&a.0, &a.1, &a.2) <= coord.projected_depth(&b.0, &b.1, &b.2) {
            a
        } else {
            b
        }
    };
    let u_at = nearer((0.5, z_lo, -0.3), (0.5, z_lo, 1.3));
    let v_at = nearer((-0.3, z_lo, 0.5), (1.3, z_lo, 0.5));
    let centred = name.pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Center,
    ));
    chart.draw_series([
        Text::new("u", u_at, centred.clone()),
        Text::new("v", v_at, centred.clone()),
    ])?;

    let (nx, ny) = (p.nx, p.ny);
    let clip = |v: f64| v.clamp(z_lo, z_hi);
    let us: Vec<f64> = (0..nx).map(|i| (i as f64 + 0.5) / nx as f64).collect();
    let vs: Vec<f64> = (0..ny).map(|j| (j as f64 + 0.5) / ny as f64).collect();
    let index = |x: f64, m: usize| ((x * m as f64 - 0.5).round().max(0.0) as usize).min(m - 1);
    let values = &p.values;
    let quads: Vec<Polygon<(f64, f64, f64)>> =
        SurfaceSeries::xoz(us.iter().copied(), vs.iter().copied(), |u: f64, v: f64| {
            clip(values[index(v, ny) * nx + index(u, nx)])
        })
        .collect();

    let signed = z_lo < 0.0 && z_hi > 0.0;
    let half = z_lo.abs().max(z_hi.abs());
    let color_of = |h: f64| {
        if signed {
            diverging(0.5 + 0.5 * h / half)
        } else {
            viridis((h - z_lo) / (z_hi - z_lo))
        }
    };
    // Light from the upper left front, in the normalised unit cube.
    let light = {
        let (a, b, c) = (-0.45f64, 1.0f64, -0.55f64);
        let l = (a * a + b * b + c * c).sqrt();
        (a / l, b / l, c / l)
    };
    let mut faces: Vec<Face> = quads
        .iter()
        .map(|q| {
            let pts: Vec<(f64, f64, f64)> = q.point_iter().to_vec();
            let m = pts.len() as f64;
            let (cx, cy, cz) = pts.iter().fold((0.0, 0.0, 0.0), |a, p| {
                (a.0 + p.0 / m, a.1 + p.1 / m, a.2 + p.2 / m)
            });
            // Normal of the quad from its diagonals, heights normalised.
            let hn = |y: f64| (y - z_lo) / (z_hi - z_lo);
            let d1 = (
                pts[2].0 - pts[0].0,
                hn(pts[2].1) - hn(pts[0].1),
                pts[2].2 - pts[0].2,
            );
            let d2 = (
                pts[3].0 - pts[1].0,
                hn(pts[3].1) - hn(pts[1].1),
                pts[3].2 - pts[1].2,
            );
            let mut nrm = (
                d1.1 * d2.2 - d1.2 * d2.1,
                d1.2 * d2.0 - d1.0 * d2.2,
                d1.0 * d2.1 - d1.1 * d2.0,
            );
            if nrm.1 < 0.0 {
                nrm = (-nrm.0, -nrm.1, -nrm.2);
            }
            let len = (nrm.0 * nrm.0 + nrm.1 * nrm.1 + nrm.2 * nrm.2)
                .sqrt()
                .max(1e-300);
            let lambert = ((nrm.0 * light.0 + nrm.1 * light.1 + nrm.2 * light.2) / len).max(0.0);
            let color = shade(color_of(cy), 0.62 + 0.38 * lambert);
            (coord.projected_depth(&cx, &cy, &cz), pts, color)
        })
        .collect();
    // Far faces first.
    faces.sort_by_key(|f| std::cmp::Reverse(f.0));
    let mesh = nx.max(ny) <= 64;
    let edge = RGBColor(40, 40, 40).mix(0.55);
    for (_, pts, color) in &faces {
        chart.draw_series(std::iter::once(Polygon::new(pts.clone(), color.filled())))?;
        if mesh {
            let mut ring = pts.clone();
            ring.push(pts[0]);
            chart.draw_series(std::iter::once(PathElement::new(
                ring,
                edge.stroke_width(1),
            )))?;
        }
    }
    Ok(())
}

/// A quad ready to paint: projected depth, corners, fill colour.
type Face = (i32, Vec<(f64, f64, f64)>, RGBColor);

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    /// A stand-in for the radiosity on a receiver perpendicular to an
    /// emitter at v = 0, half as wide as the receiver.
    fn exact(u: f64, v: f64) -> f64 {
        let lateral = ((u - 0.5).abs() - 0.25).max(0.0);
        1.0 / (1.0 + (v / 0.2).powi(2)) * (-lateral * 10.0).exp()
    }

    /// `exact` averaged piecewise constant over `cells` × `cells` blocks,
    /// minus `exact`, sampled on an n × n grid: the error of a box solution.
    fn error(n: usize, cells: usize) -> Vec<f64> {
        let mut out = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                let (u, v) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                let (bu, bv) = (
                    ((u * cells as f64).floor() + 0.5) / cells as f64,
                    ((v * cells as f64).floor() + 0.5) / cells as f64,
                );
                out[j * n + i] = exact(u, v) - exact(bu, bv);
            }
        }
        out
    }

    fn grid(n: usize, f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                f((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64)
            })
            .collect()
    }

    #[test]
    fn heightfield_fig13_layout() {
        let dir = scratch("height");
        let path = dir.join("heightfield_fig13.png");
        let n = 32;
        let e = 0.3;
        let plot = HeightfieldPlot {
            title: "Perpendicular emitter and receiver".into(),
            subtitle: "exact radiosity and the errors of three solutions, ~8000 interactions"
                .into(),
            panels: vec![
                HeightPanel {
                    label: "exact".into(),
                    nx: n,
                    ny: n,
                    values: grid(n, exact),
                    z_range: None,
                },
                HeightPanel {
                    label: "error, Haar".into(),
                    nx: n,
                    ny: n,
                    values: error(n, 8),
                    z_range: Some((-e, e)),
                },
                HeightPanel {
                    label: "error, F2".into(),
                    nx: n,
                    ny: n,
                    values: error(n, 16).iter().map(|v| 0.6 * v).collect(),
                    z_range: Some((-e, e)),
                },
                HeightPanel {
                    label: "error, F3".into(),
                    nx: n,
                    ny: n,
                    values: error(n, 16).iter().map(|v| 0.25 * v).collect(),
                    z_range: Some((-e, e)),
                },
            ],
        };
        heightfield_plot(&path, &plot).unwrap();
        check_png(&path, heightfield_plot_size(&plot));
    }

    #[test]
    fn heightfield_row_and_fine_grid() {
        let dir = scratch("height-row");
        let path = dir.join("heightfield_row.png");
        let plot = HeightfieldPlot {
            title: "A row of two".into(),
            subtitle: "fine grid (no mesh lines), clipped z range".into(),
            panels: vec![
                HeightPanel {
                    label: "ripple 100×100".into(),
                    nx: 100,
                    ny: 100,
                    values: grid(100, |u, v| (8.0 * u).sin() * (5.0 * v).cos()),
                    z_range: None,
                },
                HeightPanel {
                    label: "tiny values, clipped at 2e-4".into(),
                    nx: 16,
                    ny: 24,
                    values: (0..16 * 24)
                        .map(|k| 3e-4 * ((k % 16) as f64 / 15.0) * ((k / 16) as f64 / 23.0))
                        .collect(),
                    z_range: Some((0.0, 2e-4)),
                },
            ],
        };
        heightfield_plot(&path, &plot).unwrap();
        check_png(&path, heightfield_plot_size(&plot));
    }

    #[test]
    fn heightfield_rejects_bad_input() {
        let dir = scratch("height-bad");
        let p = dir.join("x.png");
        assert!(heightfield_plot(&p, &HeightfieldPlot::default()).is_err());
        let panel = HeightPanel {
            label: "x".into(),
            nx: 2,
            ny: 2,
            values: vec![0.0; 4],
            z_range: Some((1.0, 1.0)),
        };
        let plot = HeightfieldPlot {
            panels: vec![panel.clone()],
            ..HeightfieldPlot::default()
        };
        assert!(heightfield_plot(&p, &plot).is_err());
        let plot = HeightfieldPlot {
            panels: vec![HeightPanel {
                values: vec![0.0; 3],
                z_range: None,
                ..panel
            }],
            ..HeightfieldPlot::default()
        };
        assert!(heightfield_plot(&p, &plot).is_err());
        assert!(!p.exists());
    }

    #[test]
    fn auto_ranges_cover_zero() {
        assert_eq!(auto_range(&[0.2, 0.9]), (0.0, 1.0));
        let (a, b) = auto_range(&[-0.013, 0.004]);
        assert!(a <= -0.013 && b >= 0.004 && a < 0.0);
        assert_eq!(auto_range(&[0.0, 0.0]), (-1.0, 1.0));
    }
}
