//! Everything of a dot plot but the dots: the frame and ticks, the block
//! outlines and margin labels of a tableau, the legend of dot sizes and the
//! block key. All of it stays outside the cells except the light outlines
//! (luminance above half of white: never ink).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{bold, pow10, Area, PlotError, FONT};
use super::dots_layout::{DotLayout, PANEL};
use super::dots_scale::{DotScale, NEGATIVE, NEGATIVE_FAINT, POSITIVE, POSITIVE_FAINT};
use crate::transform::{BlockKind, TableauBlock};

/// Light grey block outlines (luminance 200) and the dark frame.
const OUTLINE: RGBColor = RGBColor(200, 200, 200);
const FRAME: RGBColor = RGBColor(60, 60, 60);
const GREY_TEXT: RGBColor = RGBColor(80, 80, 80);

/// A reference dot of the legend, painted with the matrix's dots.
pub(crate) struct LegendDot {
    pub cx: f64,
    pub cy: f64,
    pub r: f64,
    pub color: RGBColor,
}

/// The legend's dots and the pixel row under its last line.
pub(crate) struct Legend {
    pub dots: Vec<LegendDot>,
    pub bottom: f64,
}

fn px(v: f64) -> i32 {
    v.round() as i32
}

fn text(
    root: &Area,
    s: &str,
    (x, y): (f64, f64),
    font: TextStyle,
    (h, v): (HPos, VPos),
) -> Result<(), PlotError> {
    root.draw_text(s, &font.pos(Pos::new(h, v)), (px(x), px(y)))?;
    Ok(())
}

fn plain(size: f64, color: RGBColor) -> TextStyle<'static> {
    (FONT, size).into_font().color(&color)
}

fn extent(root: &Area, s: &str, font: &TextStyle) -> (f64, f64) {
    root.estimate_text_size(s, font)
        .map(|(w, h)| (w as f64, h as f64))
        .unwrap_or((f64::INFINITY, f64::INFINITY))
}

fn line(root: &Area, a: (i32, i32), b: (i32, i32), color: RGBColor) -> Result<(), PlotError> {
    root.draw(&PathElement::new(vec![a, b], color.stroke_width(1)))?;
    Ok(())
}

/// Thin grey lines across the whole matrix before each listed index.
pub(crate) fn edge_lines(root: &Area, l: &DotLayout, edges: &[usize]) -> Result<(), PlotError> {
    let m = l.matrix_rect();
    for &e in edges.iter().filter(|&&e| e > 0) {
        if e < l.cols {
            let x = px(l.x0 + e as f64 * l.cell);
            line(root, (x, px(m.y0)), (x, px(m.y1) - 1), OUTLINE)?;
        }
        if e < l.rows {
            let y = px(l.y0 + e as f64 * l.cell);
            line(root, (px(m.x0), y), (px(m.x1) - 1, y), OUTLINE)?;
        }
    }
    Ok(())
}

/// The top and left edge of every block not on the frame: together they are
/// every boundary between two blocks, each drawn once.
pub(crate) fn block_outlines(
    root: &Area,
    l: &DotLayout,
    blocks: &[TableauBlock],
) -> Result<(), PlotError> {
    for b in blocks {
        let r = l.block_rect(b.rows.clone(), b.cols.clone());
        if b.rows.start > 0 {
            line(
                root,
                (px(r.x0), px(r.y0)),
                (px(r.x1) - 1, px(r.y0)),
                OUTLINE,
            )?;
        }
        if b.cols.start > 0 {
            line(
                root,
                (px(r.x0), px(r.y0)),
                (px(r.x0), px(r.y1) - 1),
                OUTLINE,
            )?;
        }
    }
    Ok(())
}

/// β_j above their columns, φφ and γ_j left of their rows (the blocks that
/// touch the top and left of the frame), each where it fits; the α_j, in
/// the middle of the tableau, are named in the key.
pub(crate) fn block_labels(
    root: &Area,
    l: &DotLayout,
    blocks: &[TableauBlock],
) -> Result<(), PlotError> {
    let font = plain(14.0, BLACK);
    for b in blocks {
        let r = l.block_rect(b.rows.clone(), b.cols.clone());
        let long = match b.kind {
            BlockKind::PhiPhi => b.label(),
            k => format!("{} {}", b.label(), k.shapes()),
        };
        match b.kind {
            BlockKind::Beta => {
                // Each label stays inside its own columns, a little apart from the next.
                let room = r.x1 - r.x0 - 3.0;
                let short = b.label();
                let pick = [(&long, 14.0), (&short, 14.0), (&short, 11.0)]
                    .into_iter()
                    .find(|(s, size)| extent(root, s, &plain(*size, BLACK)).0 <= room);
                if let Some((s, size)) = pick {
                    let at = (0.5 * (r.x0 + r.x1), l.y0 - 7.0);
                    text(
                        root,
                        s,
                        at,
                        plain(size, BLACK),
                        (HPos::Center, VPos::Bottom),
                    )?;
                }
            }
            BlockKind::PhiPhi | BlockKind::Gamma if r.y1 - r.y0 >= 11.0 => {
                let at = (l.x0 - 9.0, 0.5 * (r.y0 + r.y1));
                text(root, &long, at, font.clone(), (HPos::Right, VPos::Center))?;
            }
            _ => {}
        }
    }
    Ok(())
}

/// The frame one pixel outside the cells, ticks at the cell boundaries
/// before the indices in `ticks` (columns below, rows on the right) and the
/// axis names.
pub(crate) fn axes(root: &Area, l: &DotLayout, ticks: &[usize]) -> Result<(), PlotError> {
    let m = l.matrix_rect();
    let (x0, y0, x1, y1) = (px(m.x0) - 1, px(m.y0) - 1, px(m.x1), px(m.y1));
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], FRAME.stroke_width(1)))?;
    let font = plain(13.0, BLACK);
    let mut last = f64::NEG_INFINITY;
    for &t in ticks.iter().filter(|&&t| t <= l.cols) {
        let x = l.x0 + t as f64 * l.cell;
        let s = t.to_string();
        let (w, _) = extent(root, &s, &font);
        line(root, (px(x), y1 + 1), (px(x), y1 + 5), FRAME)?;
        if x - 0.5 * w > last + 3.0 {
            text(
                root,
                &s,
                (x, y1 as f64 + 8.0),
                font.clone(),
                (HPos::Center, VPos::Top),
            )?;
            last = x + 0.5 * w;
        }
    }
    let mut last = f64::NEG_INFINITY;
    for &t in ticks.iter().filter(|&&t| t <= l.rows) {
        let y = l.y0 + t as f64 * l.cell;
        let s = t.to_string();
        let (_, h) = extent(root, &s, &font);
        line(root, (x1 + 1, px(y)), (x1 + 5, px(y)), FRAME)?;
        if y - 0.5 * h > last + 1.0 {
            text(
                root,
                &s,
                (x1 as f64 + 8.0, y),
                font.clone(),
                (HPos::Left, VPos::Center),
            )?;
            last = y + 0.5 * h;
        }
    }
    let name = plain(15.0, BLACK);
    text(
        root,
        "column index (source t)",
        (0.5 * (m.x0 + m.x1), y1 as f64 + 34.0),
        name.clone(),
        (HPos::Center, VPos::Top),
    )?;
    let rotated = name.transform(FontTransform::Rotate90);
    text(
        root,
        "row index (receiver s)",
        (x1 as f64 + 62.0, 0.5 * (m.y0 + m.y1)),
        rotated,
        (HPos::Center, VPos::Center),
    )?;
    Ok(())
}

/// The legend: reference dots of the mapping at true size, both signs, and
/// the strong/faint colours when `strong` is set.
pub(crate) fn legend(
    root: &Area,
    l: &DotLayout,
    scale: DotScale,
    strong: Option<f64>,
    rmax: f64,
) -> Result<Legend, PlotError> {
    let x = l.panel_x() + 6.0;
    let mut y = l.y0 - 4.0;
    let mut dots = Vec::new();
    text(
        root,
        "Dot size: |c| / max|c|",
        (x, y),
        bold(15.0).color(&BLACK),
        (HPos::Left, VPos::Top),
    )?;
    y += 21.0;
    let sub = match scale {
        DotScale::Area => "area ∝ |c|/max (the paper's)".to_string(),
        DotScale::Log { decades } => format!("diameter ∝ {decades} + log₁₀(|c|/max)"),
    };
    text(
        root,
        &sub,
        (x, y),
        plain(13.0, GREY_TEXT),
        (HPos::Left, VPos::Top),
    )?;
    y += 17.0;
    text(
        root,
        "dots at true size:",
        (x, y),
        plain(13.0, GREY_TEXT),
        (HPos::Left, VPos::Top),
    )?;
    y += 19.0;
    let row = (2.0 * rmax + 4.0).max(18.0);
    let (c1, c2) = (x + 4.0 + rmax.max(5.0), x + 12.0 + 3.0 * rmax.max(5.0));
    let tx = x + 22.0 + 4.0 * rmax.max(5.0);
    let font = plain(13.0, BLACK);
    for v in scale.legend_values() {
        let cy = y + 0.5 * row;
        let frac = scale.area_fraction(v);
        let r = rmax * frac.sqrt();
        dots.push(LegendDot {
            cx: c1,
            cy,
            r,
            color: POSITIVE,
        });
        dots.push(LegendDot {
            cx: c2,
            cy,
            r,
            color: NEGATIVE,
        });
        let label = match scale {
            DotScale::Area => format!("{}·max   area {}%", value(v), percent(frac)),
            DotScale::Log { .. } => {
                format!("{}·max   diameter {:.0}%", value(v), 100.0 * frac.sqrt())
            }
        };
        text(
            root,
            &label,
            (tx, cy),
            font.clone(),
            (HPos::Left, VPos::Center),
        )?;
        y += row;
    }
    let floor = match scale {
        DotScale::Area => "entries under ~10⁻³·max leave no visible ink".to_string(),
        DotScale::Log { decades } => format!("|c| < {}·max: no dot", pow10(-(decades as i32))),
    };
    text(
        root,
        &floor,
        (x, y + 2.0),
        plain(13.0, GREY_TEXT),
        (HPos::Left, VPos::Top),
    )?;
    y += 24.0;
    let sign_r = rmax.clamp(3.0, 6.0);
    let cy = y + 9.0;
    dots.push(LegendDot {
        cx: x + 6.0,
        cy,
        r: sign_r,
        color: POSITIVE,
    });
    text(
        root,
        "c > 0",
        (x + 16.0, cy),
        font.clone(),
        (HPos::Left, VPos::Center),
    )?;
    dots.push(LegendDot {
        cx: x + 76.0,
        cy,
        r: sign_r,
        color: NEGATIVE,
    });
    text(
        root,
        "c < 0",
        (x + 86.0, cy),
        font.clone(),
        (HPos::Left, VPos::Center),
    )?;
    y += 22.0;
    if let Some(e) = strong {
        // A row per class: a positive and a negative dot, then the text.
        let rows = [
            (POSITIVE, NEGATIVE, "kept at this eps", '>', 20.0),
            (POSITIVE_FAINT, NEGATIVE_FAINT, "faint", '≤', 22.0),
        ];
        for (pos, neg, what, cmp, advance) in rows {
            let cy = y + 9.0;
            for (dx, color) in [(6.0, pos), (20.0, neg)] {
                dots.push(LegendDot {
                    cx: x + dx,
                    cy,
                    r: sign_r,
                    color,
                });
            }
            let s = format!("|c| {cmp} {}·max ({what})", eps_text(e));
            text(
                root,
                &s,
                (x + 30.0, cy),
                font.clone(),
                (HPos::Left, VPos::Center),
            )?;
            y += advance;
        }
    }
    Ok(Legend { dots, bottom: y })
}

/// A schematic of the tableau with every block named, one equal band per
/// level (the real bands double), and what each kind of block holds.
pub(crate) fn block_key(
    root: &Area,
    l: &DotLayout,
    blocks: &[TableauBlock],
    m: usize,
    top: f64,
) -> Result<(), PlotError> {
    let x = l.panel_x() + 6.0;
    let mut y = top;
    text(
        root,
        "Blocks",
        (x, y),
        bold(15.0).color(&BLACK),
        (HPos::Left, VPos::Top),
    )?;
    text(
        root,
        "(one band per level, not to scale)",
        (x + 58.0, y + 2.0),
        plain(12.0, GREY_TEXT),
        (HPos::Left, VPos::Top),
    )?;
    y += 24.0;
    let levels = blocks.iter().map(|b| b.level + 1).max().unwrap_or(1) as f64;
    let bands = if blocks.len() > 1 { levels + 1.0 } else { 1.0 };
    let side = (PANEL - 40.0).min(230.0);
    let band = (side / bands).floor();
    for b in blocks {
        let j = b.level as f64;
        let (r0, r1, c0, c1) = match b.kind {
            BlockKind::PhiPhi => (0.0, 1.0, 0.0, 1.0),
            BlockKind::Beta => (0.0, j + 1.0, j + 1.0, j + 2.0),
            BlockKind::Gamma => (j + 1.0, j + 2.0, 0.0, j + 1.0),
            BlockKind::Alpha => (j + 1.0, j + 2.0, j + 1.0, j + 2.0),
        };
        let (bx0, by0) = (px(x + c0 * band), px(y + r0 * band));
        let (bx1, by1) = (px(x + c1 * band), px(y + r1 * band));
        root.draw(&Rectangle::new(
            [(bx0, by0), (bx1, by1)],
            tint(b.kind).filled(),
        ))?;
        root.draw(&Rectangle::new(
            [(bx0, by0), (bx1, by1)],
            RGBColor(120, 120, 120).stroke_width(1),
        ))?;
        let s = b.label();
        let (w, h) = ((bx1 - bx0) as f64, (by1 - by0) as f64);
        let pick = [14.0, 11.0].into_iter().find(|&size| {
            let (tw, th) = extent(root, &s, &plain(size, BLACK));
            tw + 2.0 <= w && th <= h + 2.0
        });
        if let Some(size) = pick {
            let at = (0.5 * (bx0 + bx1) as f64, 0.5 * (by0 + by1) as f64);
            text(
                root,
                &s,
                at,
                plain(size, BLACK),
                (HPos::Center, VPos::Center),
            )?;
        }
    }
    y += bands * band + 12.0;
    let lines = [
        "φφ  ⟨k, φ₀(s) φ₀(t)⟩, the root".to_string(),
        "βⱼ   ⟨k, φⱼ(s) ψⱼ(t)⟩   (φψ)".to_string(),
        "γⱼ   ⟨k, ψⱼ(s) φⱼ(t)⟩   (ψφ)".to_string(),
        "αⱼ   ⟨k, ψⱼ(s) ψⱼ(t)⟩   (ψψ)".to_string(),
        "s: receiver (rows), t: source (columns)".to_string(),
        format!("level j: indices M·2ʲ … M·2ʲ⁺¹ − 1 (M = {m});"),
        "its functions span 2⁻ʲ of the segment".to_string(),
    ];
    for s in &lines {
        text(root, s, (x, y), plain(13.0, BLACK), (HPos::Left, VPos::Top))?;
        y += 18.0;
    }
    Ok(())
}

fn tint(kind: BlockKind) -> RGBColor {
    match kind {
        BlockKind::PhiPhi => RGBColor(230, 230, 230),
        BlockKind::Alpha => RGBColor(222, 238, 222),
        BlockKind::Beta => RGBColor(250, 240, 205),
        BlockKind::Gamma => RGBColor(234, 226, 248),
    }
}

/// `1`, `0.25`, `10⁻³`: a legend value.
fn value(v: f64) -> String {
    let k = v.log10().round();
    if (v - 10f64.powf(k)).abs() < 1e-12 * v && k < -1.0 {
        pow10(k as i32)
    } else {
        format!("{v}")
    }
}

/// A fraction as a percentage, with a decimal under 1%.
fn percent(f: f64) -> String {
    if f < 0.01 {
        format!("{:.1}", 100.0 * f)
    } else {
        format!("{:.0}", 100.0 * f)
    }
}

fn eps_text(e: f64) -> String {
    let k = e.log10().round();
    if e > 0.0 && (e - 10f64.powf(k)).abs() < 1e-12 * e {
        pow10(k as i32)
    } else {
        format!("{e}")
    }
}
