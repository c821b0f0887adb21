//! Figures as PNG files: dot plots of matrices (Figs 5–7), basis shapes
//! (Figs 2–4) and line plots with optional log axes (Figs 9–11).
//!
//! Every figure is rendered into an in-memory RGB buffer with plotters'
//! [`BitMapBackend::with_buffer`], encoded as PNG with the `image` crate and
//! written with [`crate::io::write_atomic`], so no half-written PNG ever
//! exists. Text uses DejaVu Sans, embedded through the `dejavu` crate and
//! registered with plotters once per process, so the pictures do not depend
//! on the fonts installed on the machine.
//!
//! The submodules hold one plot family each:
//! - [`dots`]: [`dot_plot`], [`dot_plot_with`] — one dot per matrix entry, its area by
//!   a stated [`DotScale`] (log over six decades by default), its sign by colour;
//! - [`shapes`]: [`basis_plot`], [`haar_construction_plot`] — φ and ψ on the node;
//! - [`lines`]: [`line_plot`] — curves with legend, notes and log axes;
//! - [`links`]: [`links_plot`] — interaction patterns of links (Fig 8);
//! - [`squares`]: [`squares_plot`] — valued squares in the (s, t) square (links, supports);
//! - [`panels`]: [`panel_grid_plot`] — a grid of small styled line plots;
//! - [`picture`]: [`image_plot`] — grey images of scalar fields (Fig 12);
//! - [`heightfield`]: [`heightfield_plot`] — 3D surface plots (Fig 13).

mod axis;
mod boxes;
pub mod dots;
mod dots_decor;
mod dots_layout;
mod field;
pub mod heightfield;
pub mod lines;
pub mod links;
pub mod panels;
pub mod picture;
pub mod pyramid;
mod raster;
pub mod shapes;
pub mod squares;
mod stroke;

use std::io::Cursor;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub use dots::{
    dot_plot, dot_plot_png, dot_plot_size, dot_plot_size_for, dot_plot_with, dot_plot_with_blocks,
    DotLayout, DotPlot, DotPlotOptions, DotScale, PixelRect,
};
pub use heightfield::{heightfield_plot, heightfield_plot_size, HeightPanel, HeightfieldPlot};
pub use lines::{line_plot, Corner, LinePlot, Series};
pub use links::{links_plot, links_plot_size, LinkRect, LinksPlot};
pub use panels::{panel_grid_plot, panel_grid_size, Curve, Panel, PanelGrid, Stroke};
pub use picture::{image_plot, image_plot_size, ImagePanel, ImagePlot};
pub use shapes::{basis_plot, basis_plot_size, haar_construction_plot, haar_construction_size};
pub use squares::{squares_plot, squares_plot_size, Patch, SquarePanel, SquaresPlot};

/// A figure that could not be produced. The causes are kept as strings: the
/// plotting and encoding libraries' error types are generic or foreign.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlotError {
    /// The data cannot be drawn (empty, non-finite, wrong shape, …).
    #[error("cannot plot: {0}")]
    InvalidInput(String),
    /// The embedded font could not be registered with plotters.
    #[error("font registration failed: {0}")]
    Font(String),
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    /// Writing the file failed.
    #[error("writing `{path}` failed: {message}")]
    Io { path: String, message: String },
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Draw(e.to_string())
    }
}

/// The drawing area every plot function draws on.
pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// The font family name used for all text (registered to DejaVu Sans).
pub(crate) const FONT: &str = "sans-serif";

/// The bold face of [`FONT`] at `size` pixels. (plotters' `FontDesc::style`
/// keeps the regular glyphs, so bold text must be asked for this way.)
pub(crate) fn bold(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::SansSerif, size, FontStyle::Bold)
}

/// Registers DejaVu Sans (regular, bold, oblique) as plotters' `sans-serif`
/// (and, as a fallback, `serif` and `monospace`), once per process.
pub fn ensure_fonts() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let faces: [(&str, FontStyle, &'static [u8]); 6] = [
                ("sans-serif", FontStyle::Normal, dejavu::sans::regular()),
                ("sans-serif", FontStyle::Bold, dejavu::sans::bold()),
                ("sans-serif", FontStyle::Oblique, dejavu::sans::oblique()),
                ("sans-serif", FontStyle::Italic, dejavu::sans::oblique()),
                ("serif", FontStyle::Normal, dejavu::sans::regular()),
                ("monospace", FontStyle::Normal, dejavu::sans_mono::regular()),
            ];
            for (name, style, bytes) in faces {
                plotters::style::register_font(name, style, bytes)
                    .map_err(|_| format!("DejaVu Sans is not a valid font for `{name}`"))?;
            }
            Ok(())
        })
        .clone()
        .map_err(PlotError::Font)
}

/// Renders a `width × height` figure on a white background with `draw`, then
/// encodes it as PNG and writes it to `path` whole or not at all.
///
/// `post` runs on the raw RGB buffer (row-major, 3 bytes per pixel) after
/// plotters has finished, for rasterisation plotters cannot do well (the
/// area-exact dots of [`dot_plot`]).
pub(crate) fn render_png<T>(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<T, PlotError>,
    post: impl FnOnce(T, &mut [u8]),
) -> Result<(), PlotError> {
    let bytes = render_png_bytes(size, draw, post)?;
    write_png(path, &bytes)
}

/// [`render_png`] without the file: the PNG's bytes.
pub(crate) fn render_png_bytes<T>(
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area) -> Result<T, PlotError>,
    post: impl FnOnce(T, &mut [u8]),
) -> Result<Vec<u8>, PlotError> {
    ensure_fonts()?;
    if width == 0 || height == 0 {
        return Err(PlotError::InvalidInput(format!(
            "figure size {width}×{height} is empty"
        )));
    }
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    let state = {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let state = draw(&root)?;
        root.present()?;
        state
    };
    post(state, &mut buf);
    let img = image::RgbImage::from_raw(width, height, buf)
        .ok_or_else(|| PlotError::Encode("pixel buffer has the wrong length".into()))?;
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| PlotError::Encode(e.to_string()))?;
    Ok(bytes)
}

/// Writes PNG bytes to `path` whole or not at all.
pub(crate) fn write_png(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    crate::io::write_atomic(path, bytes).map_err(|e| PlotError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The common header of the multi-panel plots: a bold title, a subtitle and
/// an optional grey information line, centred at rows 12, 48 and 80.
pub(crate) fn draw_header(
    area: &Area,
    title: &str,
    subtitle: &str,
    info: Option<&str>,
) -> Result<(), PlotError> {
    use plotters::style::{IntoFont, RGBColor, BLACK};
    centered_text(area, title, 12, &bold(26.0).color(&BLACK))?;
    centered_text(area, subtitle, 48, &(FONT, 18).into_font().color(&BLACK))?;
    if let Some(info) = info {
        centered_text(
            area,
            info,
            80,
            &(FONT, 15).into_font().color(&RGBColor(90, 90, 90)),
        )?;
    }
    Ok(())
}

/// Draws a line of text centred horizontally at pixel row `y` of `area`.
pub(crate) fn centered_text(
    area: &Area,
    text: &str,
    y: i32,
    style: &TextStyle,
) -> Result<(), PlotError> {
    let (w, _) = area.dim_in_pixel();
    let style = style.pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Top,
    ));
    area.draw_text(text, &style, (w as i32 / 2, y))?;
    Ok(())
}

/// Unicode subscript digits for panel labels (`φ₁`, `ψ₂,₃`).
pub(crate) fn subscript(n: usize) -> String {
    const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    n.to_string()
        .chars()
        .map(|c| SUB[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

#[cfg(test)]
pub(crate) mod test_util {
    use std::path::{Path, PathBuf};

    /// A fresh scratch directory for one test.
    pub fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("wavrad-plot-{}-{}", name, std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Decodes the PNG at `path`, checks its size, and returns it.
    pub fn check_png(path: &Path, size: (u32, u32)) -> image::RgbImage {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(
            &bytes[..8],
            b"\x89PNG\r\n\x1a\n",
            "not a PNG: {}",
            path.display()
        );
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .unwrap()
            .to_rgb8();
        assert_eq!(img.dimensions(), size);
        // Something was drawn: not every pixel is white.
        assert!(img.pixels().any(|p| p.0 != [255, 255, 255]));
        // Keep a copy for eyes when asked to (WAVRAD_PLOT_SAMPLES=/some/dir).
        if let Ok(dir) = std::env::var("WAVRAD_PLOT_SAMPLES") {
            let dest = Path::new(&dir).join(path.file_name().unwrap());
            crate::io::write_atomic(&dest, &bytes).unwrap();
        }
        img
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fonts_register_once() {
        ensure_fonts().unwrap();
        ensure_fonts().unwrap();
    }

    #[test]
    fn subscripts() {
        assert_eq!(subscript(0), "₀");
        assert_eq!(subscript(12), "₁₂");
    }
}
