//! The notebook's pyramid figures (study::pyramid_steps): the strips of
//! Haar and F2 on the parallel pair (from Fig 5 to Figs 6 and 7), and the
//! 1D pyramid of the parallel receiver's irradiance (Fig 2 on data).

use std::path::Path;

use super::notebook::Entry;
use super::pyramid_steps::{
    finest_inner_products, function_pyramid, parallel_irradiance, projection_at, write_steps_as,
};
use super::sparsity::pair_matrices;
use crate::basis::Basis;
use crate::flatland::{Scene, Visibility};
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::pyramid::{pyramid_1d_plot, Pyramid1dColumn, Pyramid1dRow};

/// The notebook's pyramid figures: the strips of Haar and F2 on the
/// parallel pair at `n` elements, and the 1D pyramid of the receiver's
/// irradiance at 2^levels elements.
pub fn notebook_entries(out: &Path, scene: &Scene, n: usize) -> anyhow::Result<Vec<Entry>> {
    let mut entries = Vec::new();
    let vis = Visibility::default();
    for name in ["haar", "f2"] {
        let basis = Basis::from_name(name)?;
        let pm = pair_matrices(scene, &basis, 0, 1, n, &vis);
        let suffix = format!("_{name}");
        let w = write_steps_as(
            out,
            &suffix,
            &basis,
            &pm.kernel,
            &format!("parallel.json receiver × emitter, n = {n}"),
            false,
        )?;
        let size = n * basis.m();
        let last = pm.wavelet.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        entries.push(Entry {
            image: format!("pyramid_strip{suffix}.png"),
            csv: vec![format!("pyramid_steps{suffix}.csv")],
            title: format!(
                "The {} pyramid step by step, from Fig 5 to Fig {}",
                display(name),
                if name == "haar" { 6 } else { 7 }
            ),
            paper: "§5: the non-standard decomposition applies XformUp to every row, then to every column, \
                    and recurses on the smooth–smooth quarter (Figs 5 → 6, 7)."
                .into(),
            measured: format!(
                "{} tableaux of {size}×{size}: the kernel, then rows and columns for each of {} levels. \
                 The last equals the Fig {} tableau to rounding (max |c| = {}); each step is undone \
                 by XformDown on the same rows or columns to 1e-12 (tests/pyramid_steps.rs). \
                 Each φ block keeps the smooth kernel's look; the ψ blocks beside it are small.",
                w.stems.len(),
                (size / basis.m()).trailing_zeros(),
                if name == "haar" { 6 } else { 7 },
                fmt_f64(last)
            ),
            command: format!(
                "wavrad flatland pyramid --scene flatland_scenes/parallel.json --pair 0,1 --n {n} --basis {name} --out out/pyramid_{name}"
            ),
        });
    }
    entries.push(pyramid_1d_figure(out, scene, 4)?);
    Ok(entries)
}

/// The 1D pyramid figure (`pyramid_1d.png` and `.csv`).
fn pyramid_1d_figure(out: &Path, scene: &Scene, levels: u32) -> anyhow::Result<Entry> {
    let f = |s: f64| parallel_irradiance(scene, s);
    let samples: Vec<(f64, f64)> = (0..=400)
        .map(|i| {
            let s = i as f64 / 400.0;
            (s, f(s))
        })
        .collect();
    let mut columns = Vec::new();
    let mut rows_csv = Vec::new();
    let mut decay = Vec::new();
    let mut dmaxes: Vec<(&str, u32, f64)> = Vec::new();
    for name in ["haar", "f2"] {
        let basis = Basis::from_name(name)?;
        let m = basis.m();
        let p = function_pyramid(&basis, &finest_inner_products(&basis, levels, f));
        let mut rows = Vec::new();
        for level in (0..=levels).rev() {
            let c = &p.phi[level as usize];
            let approx: Vec<(f64, f64)> = (0..=800)
                .map(|i| {
                    let s = i as f64 / 800.0;
                    (s, projection_at(&basis, level, c, s))
                })
                .collect();
            let nodes = 1usize << level;
            let stems: Vec<(f64, f64)> = if level < levels {
                p.psi[level as usize]
                    .iter()
                    .enumerate()
                    .map(|(i, &d)| {
                        let (j, a) = (i / m, i % m);
                        ((j as f64 + (a as f64 + 0.5) / m as f64) / nodes as f64, d)
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let dmax = stems.iter().fold(0.0f64, |a, s| a.max(s.1.abs()));
            if level < levels {
                decay.push(format!("{name} level {level}: {}", short(dmax)));
                dmaxes.push((name, level, dmax));
            }
            for (kind, v) in [("phi", c), ("psi", p.psi.get(level as usize).unwrap_or(c))] {
                if kind == "psi" && level == levels {
                    continue;
                }
                for (i, x) in v.iter().enumerate() {
                    rows_csv.push(vec![
                        name.to_string(),
                        level.to_string(),
                        kind.to_string(),
                        (i / m).to_string(),
                        (i % m + 1).to_string(),
                        fmt_f64(*x),
                    ]);
                }
            }
            rows.push(Pyramid1dRow {
                label: format!("level {level}: {} φ", nodes * m),
                approx,
                stems,
                stem_label: if level < levels {
                    format!(
                        "{} ψ of level {level}, max |⟨f,ψ⟩| = {}",
                        nodes * m,
                        short(dmax)
                    )
                } else {
                    format!("the data: {} inner products ⟨f, φ⟩", nodes * m)
                },
            });
        }
        columns.push(Pyramid1dColumn {
            name: display(name),
            rows,
        });
    }
    pyramid_1d_plot(
        &out.join("pyramid_1d.png"),
        "The 1D pyramid of one function (Fig 2's construction on data)",
        "f = irradiance of the parallel scene's receiver (grey); blue: P_i f from the φ of level i; orange: the ψ coefficients each step takes out",
        &samples,
        &columns,
    )?;
    // How much the largest detail shrinks from level L−2 to level L−1.
    let ratio = |name: &str| {
        let at = |l: u32| {
            dmaxes
                .iter()
                .find(|d| d.0 == name && d.1 == l)
                .map_or(f64::NAN, |d| d.2)
        };
        at(levels - 2) / at(levels - 1)
    };
    let (rh, rf) = (ratio("haar"), ratio("f2"));
    write_csv_atomic(
        &out.join("pyramid_1d.csv"),
        Some(&[
            "basis",
            "level",
            "kind",
            "node",
            "function",
            "inner_product",
        ]),
        rows_csv,
    )?;
    Ok(Entry {
        image: "pyramid_1d.png".into(),
        csv: vec!["pyramid_1d.csv".into()],
        title: "The 1D pyramid of the parallel receiver's irradiance (Fig 2 on data), Haar and F2".into(),
        paper: "Fig 2: pairwise averaging (h) and differencing (g) turn the boxes of level L into the \
                average φ0 and the details ψ of every level. Run here on the inner products of a \
                smooth function."
            .into(),
        measured: format!(
            "f(s) = the exact point-to-segment form factor from the receiver's point s to the emitter. \
             {} boxes (Haar) and {} (F2) at level {levels}; each step up halves the nodes. \
             Largest |⟨f, ψ⟩| per level: {}. From level {} to level {} the largest detail shrinks \
             {rh:.2}× for Haar and {rf:.2}× for F2; a smooth f gives 2^1.5 = 2.83 (one vanishing moment) \
             and 2^2.5 = 5.66 (two).",
            1 << levels,
            2 << levels,
            decay.join("; "),
            levels - 2,
            levels - 1
        ),
        command: "wavrad figures --only sparsity --out out/figures_sparsity".into(),
    })
}

/// Four significant digits.
fn short(x: f64) -> String {
    format!("{x:.3e}")
}

/// `Haar`, `F2`: the basis as the captions name it.
fn display(name: &str) -> String {
    if name == "haar" {
        "Haar".into()
    } else {
        name.to_uppercase()
    }
}
