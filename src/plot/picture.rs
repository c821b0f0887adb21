//! Grey images of scalar fields on the unit square, after the paper's
//! Fig 12 ("computed image of perpendicular emitter and receiver"): each
//! sample is one flat square of grey, no smoothing, so the picture shows the
//! piecewise constant answer exactly as computed.
//!
//! All panels share one scale: 0 is black, the largest value over all
//! panels is white, and linear values in between are sRGB-encoded (the
//! usual display gamma), so grey levels look like the radiosity they show.
//! Negative values are drawn black. A colour bar at the right gives the
//! scale. A panel is enlarged by a whole factor (crisp square samples) or,
//! when larger than its box, reduced by area averaging.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{bold, draw_header, render_png, Area, PlotError, FONT};
use super::field::{short, srgb_byte, tick_label, ticks};

/// One image of an [`ImagePlot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImagePanel {
    /// The caption above the image.
    pub label: String,
    pub width: usize,
    pub height: usize,
    /// `width × height` samples, row-major, row 0 at the top.
    pub values: Vec<f64>,
}

/// What [`image_plot`] draws: panels side by side on one grey scale.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImagePlot {
    pub title: String,
    pub subtitle: String,
    pub panels: Vec<ImagePanel>,
}

const HEADER: i32 = 108;
const LABEL: i32 = 34;
const CAPTION: i32 = 34;
const SIDE: i32 = 24;
const GAP: i32 = 30;
const BAR_GAP: i32 = 34;
const BAR_W: i32 = 24;
const BAR_LABELS: i32 = 96;

/// The side of the square box each panel is fitted into.
fn box_side(n: usize) -> i32 {
    match n {
        0..=2 => 440,
        3 => 380,
        _ => 320,
    }
}

/// The image size of [`image_plot`] for `plot` (it depends only on the
/// number of panels).
pub fn image_plot_size(plot: &ImagePlot) -> (u32, u32) {
    let n = plot.panels.len().max(1) as i32;
    let d = box_side(n as usize);
    let w = 2 * SIDE + n * d + (n - 1) * GAP + BAR_GAP + BAR_W + BAR_LABELS;
    let h = HEADER + LABEL + d + CAPTION + 8;
    (w.max(640) as u32, h as u32)
}

/// Where a panel's pixels go: upper-left corner and size in pixels.
#[derive(Debug, Clone, Copy)]
struct Placement {
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
}

/// The display size of a `w × h` image fitted into a `d × d` box: a whole
/// enlargement factor when it is smaller, proportional reduction otherwise.
fn fit(w: usize, h: usize, d: i32) -> (i32, i32) {
    let m = w.max(h) as f64;
    let scale = if m <= d as f64 {
        (d as f64 / m).floor()
    } else {
        d as f64 / m
    };
    (
        ((w as f64 * scale).round() as i32).max(1),
        ((h as f64 * scale).round() as i32).max(1),
    )
}

/// The area-weighted mean of `panel` over the source rectangle covered by
/// output pixel (px, py) of a `dw × dh` display.
fn sample(panel: &ImagePanel, (dw, dh): (i32, i32), px: i32, py: i32) -> f64 {
    let (w, h) = (panel.width as f64, panel.height as f64);
    let (x0, x1) = (px as f64 * w / dw as f64, (px + 1) as f64 * w / dw as f64);
    let (y0, y1) = (py as f64 * h / dh as f64, (py + 1) as f64 * h / dh as f64);
    let mut sum = 0.0;
    let mut area = 0.0;
    let mut y = y0.floor();
    while y < y1 {
        let wy = (y + 1.0).min(y1) - y.max(y0);
        let mut x = x0.floor();
        while x < x1 {
            let wx = (x + 1.0).min(x1) - x.max(x0);
            let (i, j) = (x as usize, y as usize);
            if wx > 0.0 && wy > 0.0 && i < panel.width && j < panel.height {
                sum += wx * wy * panel.values[j * panel.width + i].max(0.0);
                area += wx * wy;
            }
            x += 1.0;
        }
        y += 1.0;
    }
    if area > 0.0 {
        sum / area
    } else {
        0.0
    }
}

/// Fig 12: the panels of `plot` side by side as grey images on one shared
/// scale (0 black, the overall maximum white, sRGB gamma in between), with a
/// colour bar, written as a PNG to `path`.
pub fn image_plot(path: &Path, plot: &ImagePlot) -> Result<(), PlotError> {
    let n = plot.panels.len();
    if n == 0 {
        return Err(PlotError::InvalidInput("image plot with no panels".into()));
    }
    for (k, p) in plot.panels.iter().enumerate() {
        if p.width == 0 || p.height == 0 || p.values.len() != p.width * p.height {
            return Err(PlotError::InvalidInput(format!(
                "image panel {k} (`{}`) is {}×{} but has {} values",
                p.label,
                p.width,
                p.height,
                p.values.len()
            )));
        }
        if let Some(bad) = p.values.iter().find(|v| !v.is_finite()) {
            return Err(PlotError::InvalidInput(format!(
                "image panel {k} (`{}`) has a non-finite value ({bad})",
                p.label
            )));
        }
    }
    let max = plot
        .panels
        .iter()
        .flat_map(|p| p.values.iter())
        .fold(0.0f64, |m, &v| m.max(v));
    let min = plot
        .panels
        .iter()
        .flat_map(|p| p.values.iter())
        .fold(f64::INFINITY, |m, &v| m.min(v));
    let scale = if max > 0.0 { max } else { 1.0 };
    let info = format!(
        "grey = value / max, sRGB-encoded;  0 = black, max = {} = white;  min = {}{}",
        short(max),
        short(min),
        if min < 0.0 {
            " (negative values black)"
        } else {
            ""
        }
    );

    let (width, height) = image_plot_size(plot);
    let d = box_side(n);
    let content_w = n as i32 * d + (n as i32 - 1) * GAP + BAR_GAP + BAR_W + BAR_LABELS;
    let left = (width as i32 - content_w) / 2;
    let top = HEADER + LABEL;
    let places: Vec<Placement> = plot
        .panels
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (w, h) = fit(p.width, p.height, d);
            let bx = left + k as i32 * (d + GAP);
            Placement {
                x0: bx + (d - w) / 2,
                y0: top + (d - h) / 2,
                w,
                h,
            }
        })
        .collect();
    // The bar is as tall as the tallest image and level with it.
    let bar_h = places.iter().map(|p| p.h).max().unwrap_or(d).max(120);
    let bar = Placement {
        x0: left + n as i32 * d + (n as i32 - 1) * GAP + BAR_GAP,
        y0: top + (d - bar_h) / 2,
        w: BAR_W,
        h: bar_h,
    };

    let draw = |root: &Area| -> Result<(), PlotError> {
        draw_header(root, &plot.title, &plot.subtitle, Some(&info))?;
        let centre_top = |x: i32, y: i32, text: &str, style: TextStyle| {
            root.draw_text(
                text,
                &style.pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                )),
                (x, y),
            )
        };
        for (p, pl) in plot.panels.iter().zip(&places) {
            let cx = pl.x0 + pl.w / 2;
            centre_top(cx, pl.y0 - LABEL + 6, &p.label, bold(18.0).color(&BLACK))?;
            centre_top(
                cx,
                pl.y0 + pl.h + 8,
                &format!("{} × {} samples", p.width, p.height),
                (FONT, 15).into_font().color(&RGBColor(90, 90, 90)),
            )?;
            frame(root, pl)?;
        }
        frame(root, &bar)?;
        // Ticks and labels of the colour bar.
        let font = (FONT, 15).into_font().color(&BLACK);
        let tv = ticks(0.0, scale, 5);
        let step = if tv.len() > 1 { tv[1] - tv[0] } else { scale };
        for v in tv {
            let y = bar.y0 + bar.h - 1 - ((v / scale) * (bar.h - 1) as f64).round() as i32;
            let x = bar.x0 + bar.w;
            root.draw(&PathElement::new(
                vec![(x, y), (x + 6, y)],
                BLACK.stroke_width(1),
            ))?;
            root.draw_text(
                &tick_label(v, step),
                &font.pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                )),
                (x + 10, y),
            )?;
        }
        centre_top(
            bar.x0 + bar.w / 2,
            bar.y0 + bar.h + 8,
            "value",
            (FONT, 15).into_font().color(&RGBColor(90, 90, 90)),
        )?;
        Ok(())
    };

    let post = |_: (), buf: &mut [u8]| {
        let wpx = width as usize;
        let mut put = |x: i32, y: i32, g: u8| {
            if x >= 0 && y >= 0 && (x as u32) < width && (y as u32) < height {
                let i = 3 * (y as usize * wpx + x as usize);
                buf[i..i + 3].copy_from_slice(&[g, g, g]);
            }
        };
        for (p, pl) in plot.panels.iter().zip(&places) {
            for py in 0..pl.h {
                for px in 0..pl.w {
                    let v = sample(p, (pl.w, pl.h), px, py);
                    put(pl.x0 + px, pl.y0 + py, srgb_byte(v / scale));
                }
            }
        }
        for py in 0..bar.h {
            let t = 1.0 - (py as f64 + 0.5) / bar.h as f64;
            let g = srgb_byte(t);
            for px in 0..bar.w {
                put(bar.x0 + px, bar.y0 + py, g);
            }
        }
    };
    render_png(path, (width, height), draw, post)
}

/// A one-pixel grey frame just outside placement `pl`.
fn frame(root: &Area, pl: &Placement) -> Result<(), PlotError> {
    root.draw(&Rectangle::new(
        [(pl.x0 - 1, pl.y0 - 1), (pl.x0 + pl.w, pl.y0 + pl.h)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    /// Point-to-polygon form factor-ish field on a receiver perpendicular to
    /// an emitter along its top edge: bright at the shared edge, falling off.
    fn field(n: usize, cells: usize) -> Vec<f64> {
        let mut v = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                // Piecewise constant on `cells` × `cells` blocks.
                let ci = (i * cells / n) as f64 + 0.5;
                let cj = (j * cells / n) as f64 + 0.5;
                let (x, y) = (ci / cells as f64, cj / cells as f64);
                let d = y + 0.02;
                let lateral = ((x - 0.5).abs() - 0.25).max(0.0);
                v[j * n + i] = 1.0 / (1.0 + (d / 0.15).powi(2)) * (-lateral * 8.0).exp();
            }
        }
        v
    }

    #[test]
    fn image_plot_two_panels() {
        let dir = scratch("image");
        let path = dir.join("image_fig12.png");
        let plot = ImagePlot {
            title: "Perpendicular emitter and receiver".into(),
            subtitle: "radiosity on the receiver, same work".into(),
            panels: vec![
                ImagePanel {
                    label: "Haar".into(),
                    width: 32,
                    height: 32,
                    values: field(32, 8),
                },
                ImagePanel {
                    label: "F2".into(),
                    width: 32,
                    height: 32,
                    values: field(32, 32),
                },
            ],
        };
        image_plot(&path, &plot).unwrap();
        let img = check_png(&path, image_plot_size(&plot));
        // The top rows of each panel are bright, the bottom ones darker.
        let d = box_side(2);
        let (w, _) = fit(32, 32, d);
        let content_w = 2 * d + GAP + BAR_GAP + BAR_W + BAR_LABELS;
        let left = (img.width() as i32 - content_w) / 2;
        let x = (left + (d - w) / 2 + w / 2) as u32;
        let y_top = (HEADER + LABEL + (d - w) / 2 + 3) as u32;
        let y_bot = y_top + w as u32 - 8;
        assert!(img.get_pixel(x, y_top).0[0] > img.get_pixel(x, y_bot).0[0] + 60);
    }

    #[test]
    fn image_plot_sizes_and_reduction() {
        let dir = scratch("image-many");
        // A large panel (reduced), a wide one and a tiny one with negatives.
        let big = 1000;
        let grad: Vec<f64> = (0..big * big)
            .map(|k| (k % big) as f64 / big as f64)
            .collect();
        let wide: Vec<f64> = (0..64 * 16)
            .map(|k| ((k % 64) as f64 / 8.0).sin())
            .collect();
        let plot = ImagePlot {
            title: "Three panels".into(),
            subtitle: "1000² reduced, 64×16 wide, 4×4 tiny".into(),
            panels: vec![
                ImagePanel {
                    label: "ramp".into(),
                    width: big,
                    height: big,
                    values: grad,
                },
                ImagePanel {
                    label: "sine".into(),
                    width: 64,
                    height: 16,
                    values: wide,
                },
                ImagePanel {
                    label: "tiny".into(),
                    width: 4,
                    height: 4,
                    values: (0..16).map(|k| k as f64 / 15.0).collect(),
                },
            ],
        };
        let path = dir.join("image_three.png");
        image_plot(&path, &plot).unwrap();
        check_png(&path, image_plot_size(&plot));
    }

    #[test]
    fn image_plot_rejects_bad_input() {
        let dir = scratch("image-bad");
        let p = dir.join("x.png");
        assert!(image_plot(&p, &ImagePlot::default()).is_err());
        let wrong = ImagePlot {
            panels: vec![ImagePanel {
                label: "x".into(),
                width: 2,
                height: 2,
                values: vec![1.0; 3],
            }],
            ..ImagePlot::default()
        };
        assert!(image_plot(&p, &wrong).is_err());
        let nan = ImagePlot {
            panels: vec![ImagePanel {
                label: "x".into(),
                width: 1,
                height: 1,
                values: vec![f64::NAN],
            }],
            ..ImagePlot::default()
        };
        assert!(image_plot(&p, &nan).is_err());
        assert!(!p.exists());
    }

    #[test]
    fn reduction_averages_area() {
        let p = ImagePanel {
            label: String::new(),
            width: 2,
            height: 1,
            values: vec![0.0, 1.0],
        };
        assert_eq!(sample(&p, (1, 1), 0, 0), 0.5);
        assert_eq!(fit(32, 32, 440), (416, 416));
        assert_eq!(fit(1000, 500, 440), (440, 220));
    }
}
