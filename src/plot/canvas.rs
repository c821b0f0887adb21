//! What every plot of [`super`] draws with: the error type, the embedded
//! font, PNG rendering into memory and writing it whole, and the header and
//! text helpers the figures share.

use std::io::Cursor;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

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

/// `10⁻⁴`: a power of ten with a superscript exponent.
pub(crate) fn pow10(k: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits: String = k
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| SUP[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("10{}{digits}", if k < 0 { "⁻" } else { "" })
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

    /// A square `[s0, s1] × [t0, t1]` of the unit square at `level`.
    pub type Cell = (f64, f64, f64, f64, u32);

    /// The leaves of the quadtree over the unit square that splits a cell
    /// until `leaf(cell)` holds or it reaches `max_level`.
    pub fn quadtree(max_level: u32, leaf: impl Fn(Cell) -> bool) -> Vec<Cell> {
        let mut out = Vec::new();
        let mut stack = vec![(0.0f64, 1.0f64, 0.0f64, 1.0f64, 0u32)];
        while let Some(cell @ (s0, s1, t0, t1, lv)) = stack.pop() {
            if lv == max_level || leaf(cell) {
                out.push(cell);
            } else {
                let (sm, tm) = (0.5 * (s0 + s1), 0.5 * (t0 + t1));
                for (a, b) in [(s0, sm), (sm, s1)] {
                    for (c, e) in [(t0, tm), (tm, t1)] {
                        stack.push((a, b, c, e, lv + 1));
                    }
                }
            }
        }
        out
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
