//! The pyramid step by step: a grid of ready-made panels (the strip of the
//! 2D pyramid's tableaux, each a [`super::dot_plot_with`] picture) and the
//! 1D pyramid of one function (Fig 2's construction on data).

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{bold, centered_text, render_png, Area, PlotError, FONT};

/// Gap between panels, in pixels.
const GAP: u32 = 10;
/// Height of the title and subtitle above the panels.
const HEADER: u32 = 84;

/// The image size of [`image_grid`] for `count` panels of `panel` pixels.
pub fn image_grid_size(count: usize, columns: usize, panel: (u32, u32)) -> (u32, u32) {
    let columns = columns.clamp(1, count.max(1)) as u32;
    let rows = (count.max(1) as u32).div_ceil(columns);
    (
        GAP + columns * (panel.0 + GAP),
        HEADER + GAP + rows * (panel.1 + GAP),
    )
}

/// Writes the `panels` (equal sizes) in a grid of `columns`, in reading
/// order, under a title and a subtitle, each panel in a thin grey frame.
pub fn image_grid(
    path: &Path,
    title: &str,
    subtitle: &str,
    panels: &[image::RgbImage],
    columns: usize,
) -> Result<(), PlotError> {
    let Some(first) = panels.first() else {
        return Err(PlotError::InvalidInput("an image grid of no panels".into()));
    };
    let panel = first.dimensions();
    if let Some(p) = panels.iter().find(|p| p.dimensions() != panel) {
        return Err(PlotError::InvalidInput(format!(
            "grid panels differ in size: {:?} and {:?}",
            panel,
            p.dimensions()
        )));
    }
    let columns = columns.clamp(1, panels.len());
    let size = image_grid_size(panels.len(), columns, panel);
    let place = |i: usize| -> (u32, u32) {
        let (r, c) = ((i / columns) as u32, (i % columns) as u32);
        (
            GAP + c * (panel.0 + GAP),
            HEADER + GAP + r * (panel.1 + GAP),
        )
    };
    let draw = |root: &Area| -> Result<(), PlotError> {
        header(root, title, subtitle, 16)?;
        for i in 0..panels.len() {
            let (x, y) = place(i);
            root.draw(&Rectangle::new(
                [
                    (x as i32 - 1, y as i32 - 1),
                    ((x + panel.0) as i32, (y + panel.1) as i32),
                ],
                RGBColor(200, 200, 200).stroke_width(1),
            ))?;
        }
        Ok(())
    };
    let post = |_: (), buf: &mut [u8]| {
        let w = size.0 as usize;
        for (i, p) in panels.iter().enumerate() {
            let (x0, y0) = place(i);
            for (x, y, px) in p.enumerate_pixels() {
                let at = 3 * ((y0 + y) as usize * w + (x0 + x) as usize);
                buf[at..at + 3].copy_from_slice(&px.0);
            }
        }
    };
    render_png(path, size, draw, post)
}

/// One row of a [`Pyramid1dColumn`]: one level of the pyramid.
#[derive(Debug, Clone, PartialEq)]
pub struct Pyramid1dRow {
    /// Left of the row, e.g. `level 3: 16 φ`.
    pub label: String,
    /// P_i f sampled on [0, 1].
    pub approx: Vec<(f64, f64)>,
    /// The detail coefficients taken out at this level: (position, value).
    pub stems: Vec<(f64, f64)>,
    /// The caption of the stems panel.
    pub stem_label: String,
}

/// One basis of [`pyramid_1d_plot`]: its rows, finest level first.
#[derive(Debug, Clone, PartialEq)]
pub struct Pyramid1dColumn {
    pub name: String,
    pub rows: Vec<Pyramid1dRow>,
}

const PANEL: (u32, u32) = (330, 132);
const LABEL: u32 = 112;

/// The image size of [`pyramid_1d_plot`].
pub fn pyramid_1d_size(columns: &[Pyramid1dColumn]) -> (u32, u32) {
    let rows = columns.iter().map(|c| c.rows.len()).max().unwrap_or(0) as u32;
    let w = columns.len() as u32 * (LABEL + 2 * PANEL.0 + 3 * GAP) + GAP;
    (w, HEADER + 40 + rows * (PANEL.1 + GAP) + 30)
}

/// The 1D pyramid: per basis, one row per level (finest first); left the
/// function (grey) and its projection P_i f (blue), right the ψ
/// coefficients that the step to this level took out (orange stems, each
/// panel on its own symmetric scale, stated in its caption).
pub fn pyramid_1d_plot(
    path: &Path,
    title: &str,
    subtitle: &str,
    function: &[(f64, f64)],
    columns: &[Pyramid1dColumn],
) -> Result<(), PlotError> {
    if columns.is_empty() || columns.iter().any(|c| c.rows.is_empty()) {
        return Err(PlotError::InvalidInput(
            "a 1D pyramid with no levels".into(),
        ));
    }
    let all = function.iter().chain(
        columns
            .iter()
            .flat_map(|c| c.rows.iter().flat_map(|r| r.approx.iter())),
    );
    if let Some(p) = all.clone().find(|p| !p.0.is_finite() || !p.1.is_finite()) {
        return Err(PlotError::InvalidInput(format!(
            "a non-finite point {p:?} in the 1D pyramid"
        )));
    }
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    let pad = 0.08 * (hi - lo).max(1e-12);
    let (ylo, yhi) = (lo - pad, hi + pad);
    let size = pyramid_1d_size(columns);
    let blue = RGBColor(20, 70, 170);
    let orange = RGBColor(215, 100, 20);
    let draw = |root: &Area| -> Result<(), PlotError> {
        header(root, title, subtitle, 15)?;
        let col_w = LABEL + 2 * PANEL.0 + 3 * GAP;
        for (ci, col) in columns.iter().enumerate() {
            let x0 = GAP + ci as u32 * col_w;
            root.draw(&Text::new(
                col.name.clone(),
                ((x0 + LABEL + PANEL.0) as i32, HEADER as i32 + 8),
                bold(20.0).color(&BLACK),
            ))?;
            for (ri, row) in col.rows.iter().enumerate() {
                let y0 = HEADER + 40 + ri as u32 * (PANEL.1 + GAP);
                root.draw(&Text::new(
                    row.label.clone(),
                    (x0 as i32, (y0 + PANEL.1 / 2 - 8) as i32),
                    (FONT, 15).into_font().color(&BLACK),
                ))?;
                let last = ri + 1 == col.rows.len();
                let left = root.clone().shrink(
                    (x0 + LABEL, y0),
                    (PANEL.0, PANEL.1 + if last { 22 } else { 0 }),
                );
                let mut chart = ChartBuilder::on(&left)
                    .margin(2)
                    .x_label_area_size(if last { 22 } else { 0 })
                    .y_label_area_size(40)
                    .build_cartesian_2d(0.0..1.0, ylo..yhi)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(if last { 3 } else { 0 })
                    .y_labels(3)
                    .y_label_formatter(&|v| format!("{v:.2}"))
                    .x_label_formatter(&|v| format!("{v:.1}"))
                    .label_style((FONT, 12))
                    .draw()?;
                chart.draw_series(LineSeries::new(
                    function.iter().copied(),
                    RGBColor(150, 150, 150).stroke_width(3),
                ))?;
                chart.draw_series(LineSeries::new(
                    row.approx.iter().copied(),
                    blue.stroke_width(2),
                ))?;
                let right = root
                    .clone()
                    .shrink((x0 + LABEL + PANEL.0 + GAP, y0), (PANEL.0, PANEL.1));
                right.fill(&RGBColor(250, 250, 250))?;
                right.draw(&Text::new(
                    row.stem_label.clone(),
                    (6, 4),
                    (FONT, 12).into_font().color(&RGBColor(60, 60, 60)),
                ))?;
                if row.stems.is_empty() {
                    continue;
                }
                let dmax = row.stems.iter().fold(0.0f64, |a, s| a.max(s.1.abs()));
                let dmax = if dmax > 0.0 { dmax * 1.15 } else { 1.0 };
                let mut chart = ChartBuilder::on(&right)
                    .margin_top(20)
                    .margin_left(6)
                    .margin_right(6)
                    .margin_bottom(4)
                    .build_cartesian_2d(0.0..1.0, -dmax..dmax)?;
                chart.draw_series(LineSeries::new(
                    [(0.0, 0.0), (1.0, 0.0)],
                    RGBColor(150, 150, 150).stroke_width(1),
                ))?;
                let bar = (0.3 / row.stems.len() as f64).min(0.02);
                chart.draw_series(row.stems.iter().map(|&(x, d)| {
                    Rectangle::new([(x - bar, 0.0), (x + bar, d)], orange.filled())
                }))?;
            }
        }
        Ok(())
    };
    render_png(path, size, draw, |_, _| {})
}

/// `img` with its top `header` rows made white and `title` written centred
/// across its width there (a strip panel cropped from a wider plot).
pub fn retitle(
    img: &image::RgbImage,
    header: u32,
    title: &str,
) -> Result<image::RgbImage, PlotError> {
    let (w, h) = img.dimensions();
    let mut buf = img.clone().into_raw();
    for y in 0..header.min(h) {
        let row = (y * w * 3) as usize..((y + 1) * w * 3) as usize;
        buf[row].iter_mut().for_each(|b| *b = 255);
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        centered_text(&root, title, 40, &bold(30.0).color(&BLACK))?;
        root.present()?;
    }
    image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| PlotError::InvalidInput("a panel's buffer changed size".into()))
}

/// The title (bold, 24 px) and the grey subtitle (`size` px) of a pyramid figure.
fn header(root: &Area, title: &str, subtitle: &str, size: u32) -> Result<(), PlotError> {
    centered_text(root, title, 12, &bold(24.0).color(&BLACK))?;
    let grey = (FONT, size).into_font().color(&RGBColor(70, 70, 70));
    centered_text(root, subtitle, 48, &grey)
}

#[cfg(test)]
mod tests {
    use super::super::canvas::test_util::{check_png, scratch};
    use super::*;

    #[test]
    fn grid_places_panels_and_rejects_bad_input() {
        let dir = scratch("grid");
        let mut a = image::RgbImage::from_pixel(20, 10, image::Rgb([0, 0, 0]));
        a.put_pixel(0, 0, image::Rgb([255, 0, 0]));
        let panels = vec![a.clone(), a.clone(), a];
        let path = dir.join("grid.png");
        image_grid(&path, "t", "s", &panels, 2).unwrap();
        let size = image_grid_size(3, 2, (20, 10));
        let img = check_png(&path, size);
        // The third panel starts the second row, its first pixel red.
        let (x, y) = (GAP, HEADER + GAP + 10 + GAP);
        assert_eq!(img.get_pixel(x, y).0, [255, 0, 0]);
        assert_eq!(img.get_pixel(x + 1, y).0, [0, 0, 0]);
        assert!(image_grid(&dir.join("x.png"), "", "", &[], 1).is_err());
        let b = image::RgbImage::new(3, 3);
        let c = image::RgbImage::new(4, 3);
        assert!(image_grid(&dir.join("x.png"), "", "", &[b, c], 1).is_err());
        assert!(!dir.join("x.png").exists());
    }

    #[test]
    fn pyramid_1d_png() {
        let dir = scratch("pyr1d");
        let f: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64 / 10.0, i as f64)).collect();
        let cols = vec![Pyramid1dColumn {
            name: "HAAR".into(),
            rows: vec![
                Pyramid1dRow {
                    label: "level 1".into(),
                    approx: f.clone(),
                    stems: vec![],
                    stem_label: "data".into(),
                },
                Pyramid1dRow {
                    label: "level 0".into(),
                    approx: vec![(0.0, 5.0), (1.0, 5.0)],
                    stems: vec![(0.5, -1.0)],
                    stem_label: "ψ".into(),
                },
            ],
        }];
        let path = dir.join("p.png");
        pyramid_1d_plot(&path, "t", "s", &f, &cols).unwrap();
        check_png(&path, pyramid_1d_size(&cols));
        let bad = vec![Pyramid1dColumn {
            name: "x".into(),
            rows: vec![],
        }];
        assert!(pyramid_1d_plot(&dir.join("q.png"), "", "", &f, &bad).is_err());
    }
}
