//! The default dot plots show every level (issue #10): rasterise the
//! tableau dot plots of Haar, M2 and F2 for the parallel scene (n = 64,
//! pair 0,1), decode the PNG and look for ink.
//!
//! A pixel has ink when its Rec. 709 luminance 0.2126 R + 0.7152 G +
//! 0.0722 B is under half of white (127.5), whatever its colour. Cells are
//! mapped to pixels through the layout the plot returns, never through
//! pixel numbers written here.

mod common;

use std::path::Path;

use common::wavrad;

use image::RgbImage;
use ndarray::Array2;
use wavrad::basis::Basis;
use wavrad::flatland::{Scene, Visibility};
use wavrad::plot::{dot_plot_png, DotLayout, DotPlotOptions, DotScale, PixelRect};
use wavrad::study::sparsity::pair_matrices;
use wavrad::transform::tableau_blocks;

/// Coefficients above this fraction of max|c| must show.
const VISIBLE: f64 = 1e-4;

fn ink(img: &RgbImage, x: u32, y: u32) -> bool {
    let [r, g, b] = img.get_pixel(x, y).0;
    let luminance = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
    luminance < 127.5
}

fn has_ink(img: &RgbImage, rect: &PixelRect) -> bool {
    rect.pixels().any(|(x, y)| ink(img, x, y))
}

fn parallel() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("flatland_scenes/parallel.json");
    Scene::load(&path).unwrap()
}

fn render(matrix: &Array2<f64>, options: &DotPlotOptions) -> (RgbImage, DotLayout) {
    let plot = dot_plot_png(matrix, "test", "", options).unwrap();
    let img = image::load_from_memory_with_format(&plot.png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), options.size);
    (img, plot.layout)
}

/// What the ink criteria find in one plot.
#[derive(Debug)]
struct Ink {
    /// Blocks holding a coefficient above VISIBLE·max, and how many of them have ink.
    blocks: usize,
    blocks_inked: usize,
    /// The first block without ink, if any.
    blank_block: Option<String>,
    /// Coefficients above VISIBLE·max, and how many have ink in their own cell.
    coefficients: usize,
    coefficients_inked: usize,
}

impl Ink {
    fn cell_fraction(&self) -> f64 {
        self.coefficients_inked as f64 / self.coefficients as f64
    }
}

fn measure(w: &Array2<f64>, m: usize, img: &RgbImage, layout: &DotLayout) -> Ink {
    let max = w.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let big = |v: f64| v.abs() > VISIBLE * max;
    let mut out = Ink {
        blocks: 0,
        blocks_inked: 0,
        blank_block: None,
        coefficients: 0,
        coefficients_inked: 0,
    };
    for b in tableau_blocks(w.nrows(), m).unwrap() {
        let holds = b
            .rows
            .clone()
            .any(|r| b.cols.clone().any(|c| big(w[[r, c]])));
        if holds {
            out.blocks += 1;
            if has_ink(img, &layout.block_rect(b.rows.clone(), b.cols.clone())) {
                out.blocks_inked += 1;
            } else if out.blank_block.is_none() {
                out.blank_block = Some(b.label());
            }
        }
    }
    for ((r, c), &v) in w.indexed_iter() {
        if big(v) {
            out.coefficients += 1;
            if has_ink(img, &layout.cell_rect(r, c)) {
                out.coefficients_inked += 1;
            }
        }
    }
    out
}

#[test]
fn default_dot_plots_show_every_level() {
    let scene = parallel();
    let vis = Visibility::default();
    for name in ["haar", "m2", "f2"] {
        let basis = Basis::from_name(name).unwrap();
        let m = basis.m();
        let pm = pair_matrices(&scene, &basis, 0, 1, 64, &vis);
        let size = pm.wavelet.nrows();
        let options = DotPlotOptions::for_tableau(size, m);
        assert_eq!(
            options.scale,
            DotScale::Log { decades: 6 },
            "the default mapping"
        );
        let (img, layout) = render(&pm.wavelet, &options);
        let found = measure(&pm.wavelet, m, &img, &layout);
        eprintln!("{name} default: {found:?}");
        // (a) every block holding a coefficient above 1e-4·max has ink;
        assert!(found.blocks >= 4, "{name}: {found:?}");
        assert_eq!(
            found.blocks_inked, found.blocks,
            "{name}: block {:?} holds coefficients above 1e-4·max but shows no ink",
            found.blank_block
        );
        // (b) and 80% of those coefficients have ink in their own cell.
        assert!(
            found.cell_fraction() >= 0.8,
            "{name}: only {:.1}% of the coefficients above 1e-4·max show",
            100.0 * found.cell_fraction()
        );

        // The criterion can fail: the paper's area mapping leaves most of
        // those coefficients without ink.
        let area = DotPlotOptions {
            scale: DotScale::Area,
            ..options.clone()
        };
        let (img, layout) = render(&pm.wavelet, &area);
        let paper = measure(&pm.wavelet, m, &img, &layout);
        eprintln!("{name} area: {paper:?}");
        assert!(
            paper.cell_fraction() < 0.8,
            "{name}: the area mapping passes (b) too ({:.1}%): the test does not discriminate",
            100.0 * paper.cell_fraction()
        );
        if name == "haar" {
            // The observation: the fine Haar blocks are blank under area.
            assert!(paper.blocks_inked < paper.blocks, "{paper:?}");
        }
    }
}

/// Nothing but dots inside the cells: a zero matrix leaves every cell pixel
/// without ink although the labels, ticks, legend and key are all drawn.
#[test]
fn labels_and_legend_stay_outside_the_cells() {
    for (size, m) in [(64, 1), (128, 2)] {
        let zero = Array2::zeros((size, size));
        let options = DotPlotOptions {
            strong: Some(1e-3),
            ..DotPlotOptions::for_tableau(size, m)
        };
        let (img, layout) = render(&zero, &options);
        let cells = layout.matrix_rect();
        assert!(
            !has_ink(&img, &cells),
            "ink inside the cells of an empty tableau"
        );
        // Yet there is ink around them: the labels and the legend.
        let inked = (0..img.height())
            .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| ink(&img, x, y))
            .count();
        assert!(inked > 1000, "no labels drawn ({inked} ink pixels)");
    }
}

/// With `strong`, the coefficients at or under eps·max are drawn faint: no
/// ink, while those above stay dark.
#[test]
fn strong_and_faint() {
    let mut w = Array2::zeros((8, 8));
    w[[0, 0]] = 1.0;
    w[[3, 5]] = -0.5;
    w[[6, 2]] = 1e-3;
    w[[7, 7]] = -1e-3;
    let options = DotPlotOptions {
        strong: Some(1e-2),
        ..DotPlotOptions::for_tableau(8, 1)
    };
    let (img, layout) = render(&w, &options);
    for (r, c, dark) in [(0, 0, true), (3, 5, true), (6, 2, false), (7, 7, false)] {
        assert_eq!(has_ink(&img, &layout.cell_rect(r, c)), dark, "({r}, {c})");
        let (x, y) = layout.cell_centre(r, c);
        assert_ne!(
            img.get_pixel(x as u32, y as u32).0,
            [255, 255, 255],
            "({r}, {c}) not drawn"
        );
    }
    // Sign by colour: blue above, red below zero.
    let at = |r, c| {
        let (x, y) = layout.cell_centre(r, c);
        img.get_pixel(x as u32, y as u32).0
    };
    let (pos, neg) = (at(0, 0), at(3, 5));
    assert!(pos[2] > pos[0] && neg[0] > neg[2], "{pos:?} {neg:?}");
}

#[test]
fn flatland_matrix_dots_and_eps() {
    let dir = common::fresh("dots", "cli");
    let out = dir.to_str().unwrap();
    let base = [
        "flatland",
        "matrix",
        "--scene",
        "flatland_scenes/parallel.json",
        "--n",
        "16",
        "--basis",
        "m2",
        "--out",
        out,
    ];
    for extra in [
        &[][..],
        &["--dots", "area"][..],
        &["--eps", "1e-3", "--dots", "log"][..],
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let o = wavrad(&args);
        assert!(
            o.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        for f in ["dots_kernel.png", "dots_wavelet.png", "wavelet.csv"] {
            assert!(dir.join(f).is_file(), "{f} missing");
        }
    }
    for (extra, word) in [
        (&["--dots", "round"][..], "--dots"),
        (&["--eps", "2"][..], "--eps"),
        (&["--eps", "-1"][..], "--eps"),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let o = wavrad(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(word), "{extra:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
