//! Figs 5–7 of the notebook: the parallel-segments kernel, its non-standard
//! transforms in every basis as labelled dot plots, and the sparsity table.
//!
//! Every dot plot uses the default [`DotScale`] (area by log₁₀ |c|/max over
//! six decades), so each level's blocks show their structure; each caption
//! states the mapping and what the plot shows.

use std::path::Path;

use super::notebook::{Entry, Section};
use super::scenes::PARALLEL_JSON;
use super::sparsity::{pair_matrices, PairMatrices, SparsityRow};
use crate::basis::Basis;
use crate::flatland::{Scene, Visibility};
use crate::io::{fmt_f64, write_csv_atomic, write_matrix_csv_atomic};
use crate::plot::{dot_plot_with, DotPlotOptions};
use crate::transform::{tableau_blocks, BlockKind};

/// The bases of the sparsity study, in notebook order.
const BASES: [&str; 6] = ["haar", "m2", "m3", "f2", "f3", "m4"];

pub use super::notebook::Claim as ClaimRow;

/// What the sparsity part adds to the notebook.
#[derive(Debug, Clone)]
pub struct SparsityFigures {
    pub entries: Vec<Entry>,
    pub section: Section,
    pub claims: Vec<ClaimRow>,
}

/// Writes Figs 5–7 (and the extra bases) with their CSVs into `out`, at
/// `n` elements per segment.
pub fn figures(out: &Path, n: usize) -> anyhow::Result<SparsityFigures> {
    let scene = Scene::from_json_str(PARALLEL_JSON, "flatland_scenes/parallel.json")?;
    let vis = Visibility::default();
    let scale = DotPlotOptions::default().scale;
    let mut entries = Vec::new();
    let mut haar_decay = None;
    let mut table: Vec<(String, Vec<SparsityRow>)> = Vec::new();
    let cmd = |b: &str| {
        format!("wavrad flatland matrix --scene flatland_scenes/parallel.json --n {n} --basis {b} --out out/{b}")
    };
    for name in BASES {
        let basis = Basis::from_name(name)?;
        let pm = pair_matrices(&scene, &basis, 0, 1, n, &vis);
        let size = n * basis.m();
        if name == "haar" {
            let options = DotPlotOptions::for_matrix(n, n);
            entries.push(kernel_figure(out, &pm, n, &options, cmd("haar"))?);
        }
        let (fig, what) = match name {
            "haar" => ("fig06", "Fig 6: the kernel in the 2D Haar basis"),
            "f2" => ("fig07", "Fig 7: the kernel in the F2 basis"),
            "m2" => ("fig06", "(extra) the kernel in the M2 basis"),
            "m3" => ("fig06", "(extra) the kernel in the M3 basis"),
            "f3" => ("fig07", "(extra) the kernel in the F3 basis"),
            _ => ("fig06", "(extra) the kernel in the M4 basis"),
        };
        let stem = format!("{fig}_{name}_dots");
        let s = |e: f64| significant(&pm.sparsity, e);
        let options = DotPlotOptions::for_tableau(size, basis.m());
        dot_plot_with(
            &out.join(format!("{stem}.png")),
            &pm.wavelet,
            what,
            &format!(
                "non-standard {name} transform, {size}×{size}; significant at 1e-2/1e-3/1e-4: {}/{}/{}",
                s(1e-2),
                s(1e-3),
                s(1e-4)
            ),
            &options,
        )?;
        write_matrix_csv_atomic(&out.join(format!("{stem}.csv")), &pm.wavelet)?;
        let paper = match name {
            "haar" => "The matrix of Fig 5 in the 2D (non-standard) Haar basis: many coefficients are small.",
            "f2" => "The same matrix in the F2 basis: even more of the coefficients are negligible.",
            _ => "Not in the paper.",
        };
        if name == "haar" {
            haar_decay = decay(&pm, 1, BlockKind::Beta).zip(decay(&pm, 1, BlockKind::Alpha));
        }
        let levels = per_level(&pm, basis.m(), 1e-4)
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        entries.push(Entry {
            image: format!("{stem}.png"),
            csv: vec![format!("{stem}.csv"), "sparsity_parallel.csv".into()],
            title: what.into(),
            paper: paper.into(),
            measured: format!(
                "Of the {} {} coefficients, {}, {} and {} have |c| > eps·max|c| at eps = 1e-2, 1e-3 and 1e-4. \
                 Above 1e-4·max, by block level (φφ, then levels 0 to {}): {levels}. Dots: {}; blue c > 0, red c < 0. \
                 β_j (φψ) are named above their columns, φφ and γ_j (ψφ) left of their rows, and the key on the \
                 right names every block, the α_j (ψψ) on the diagonal included. {}",
                size * size,
                if name == "haar" { "Haar".to_string() } else { name.to_uppercase() },
                s(1e-2),
                s(1e-3),
                s(1e-4),
                n.trailing_zeros() - 1,
                scale.describe(),
                look_for(name, &pm, basis.m(), haar_decay)
            ),
            command: cmd(name),
        });
        table.push((name.to_string(), pm.sparsity));
    }
    write_csv_atomic(
        &out.join("sparsity_parallel.csv"),
        Some(&["basis", "eps", "significant", "total"]),
        table.iter().flat_map(|(name, sp)| {
            sp.iter().map(move |r| {
                vec![
                    name.clone(),
                    fmt_f64(r.eps),
                    r.significant.to_string(),
                    r.total.to_string(),
                ]
            })
        }),
    )?;
    let get = |b: &str, e: f64| {
        table
            .iter()
            .find(|(n, _)| n == b)
            .and_then(|(_, sp)| sp.iter().find(|r| r.eps == e))
            .map(|r| (r.significant, r.total))
            .unwrap_or((0, 0))
    };
    let header = ["basis", "total", "eps = 1e-2", "eps = 1e-3", "eps = 1e-4"]
        .map(String::from)
        .to_vec();
    let rows: Vec<Vec<String>> = table
        .iter()
        .map(|(b, sp)| {
            let mut r = vec![b.clone(), sp[0].total.to_string()];
            for e in [1e-2, 1e-3, 1e-4] {
                r.push(get(b, e).0.to_string());
            }
            r
        })
        .collect();
    let section = Section {
        id: "sparsity".into(),
        title: format!("Sparsity of the parallel-segments kernel (Figs 5–7), n = {n} elements per segment"),
        note: "Significant coefficients |c| > eps·max|c| of the non-standard transform. The matrix is (n·M)², \
               so the two-shape bases have 4× and the three-shape bases 9× as many entries as Haar."
            .into(),
        header,
        rows,
        csv: vec!["sparsity_parallel.csv".into()],
    };
    // One claim row per basis: fewer significant coefficients than Haar.
    let mut claims = Vec::new();
    for b in ["m2", "f2", "m3", "f3", "m4"] {
        let counts: Vec<(usize, usize)> = [1e-2, 1e-3, 1e-4]
            .iter()
            .map(|&e| (get(b, e).0, get("haar", e).0))
            .collect();
        let holds = counts.iter().all(|(x, h)| x < h);
        let figure = if b == "m2" || b == "f2" {
            "Figs 6–7"
        } else {
            "extra, not in the paper"
        };
        let join = |f: fn(&(usize, usize)) -> usize| {
            counts
                .iter()
                .map(|c| f(c).to_string())
                .collect::<Vec<_>>()
                .join("/")
        };
        claims.push((
            format!(
                "{} is sparser than Haar ({figure}), n = {n}",
                b.to_uppercase()
            ),
            "fewer significant coefficients".into(),
            format!(
                "significant at eps = 1e-2/1e-3/1e-4: {b} {} vs Haar {} (of {} and {} entries)",
                join(|c| c.0),
                join(|c| c.1),
                get(b, 1e-2).1,
                get("haar", 1e-2).1
            ),
            Some(holds),
        ));
    }
    Ok(SparsityFigures {
        entries,
        section,
        claims,
    })
}

/// Fig 5: the finest-level kernel itself, with its real range stated.
fn kernel_figure(
    out: &Path,
    pm: &PairMatrices,
    n: usize,
    options: &DotPlotOptions,
    command: String,
) -> anyhow::Result<Entry> {
    let (lo, hi) = pm.kernel.iter().fold((f64::INFINITY, 0.0f64), |(a, b), v| {
        (a.min(v.abs()), b.max(v.abs()))
    });
    let ratio = if hi > 0.0 { lo / hi } else { 0.0 };
    let least = options.scale.area_fraction(ratio).sqrt();
    dot_plot_with(
        &out.join("fig05_kernel_dots.png"),
        &pm.kernel,
        "Fig 5: flatland form factors of two parallel segments",
        &format!(
            "{n}×{n} boxes (Haar φ at the finest level); every entry between {:.3}·max and max",
            ratio
        ),
        options,
    )?;
    write_matrix_csv_atomic(&out.join("fig05_kernel_dots.csv"), &pm.kernel)?;
    Ok(Entry {
        image: "fig05_kernel_dots.png".into(),
        csv: vec!["fig05_kernel_dots.csv".into()],
        title: "Fig 5: the kernel matrix of two parallel segments".into(),
        paper: "The flatland form-factor matrix of two parallel segments; dot size indicates magnitude. \
                Every entry is significant."
            .into(),
        measured: format!(
            "{n}×{n} exact crossed-strings form factors, all positive: the smallest is {:.3} of the largest \
             (min {:.4e}, max {:.4e}), so every one of the {} entries is significant at any eps below {:.2}: the kernel \
             is dense. Dots: {}; under it the smallest entry still gets {:.0}% of the largest dot's diameter, so the \
             plot is uniformly dark (the same mapping as Figs 6 and 7, whose blocks hold coefficients down to \
             1e-6·max). \
             The emitter runs right to left (its front must face the receiver), so the largest entries lie on \
             the anti-diagonal (visible with `--dots area`, the paper's mapping).",
            ratio,
            lo,
            hi,
            n * n,
            ratio,
            options.scale.describe(),
            100.0 * least
        ),
        command,
    })
}

fn significant(sparsity: &[SparsityRow], eps: f64) -> usize {
    sparsity
        .iter()
        .find(|r| r.eps == eps)
        .map(|r| r.significant)
        .unwrap_or(0)
}

/// Coefficients with |c| > eps·max per level: φφ first, then levels 0, 1, ….
pub fn per_level(pm: &PairMatrices, m: usize, eps: f64) -> Vec<usize> {
    let size = pm.wavelet.nrows();
    let max = pm.wavelet.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let Some(blocks) = tableau_blocks(size, m) else {
        return Vec::new();
    };
    let levels = blocks.iter().map(|b| b.level).max().unwrap_or(0) as usize + 1;
    let mut counts = vec![0usize; levels + 1];
    for b in &blocks {
        let slot = match b.kind {
            BlockKind::PhiPhi => 0,
            _ => b.level as usize + 1,
        };
        for r in b.rows.clone() {
            for c in b.cols.clone() {
                if pm.wavelet[[r, c]].abs() > eps * max {
                    counts[slot] += 1;
                }
            }
        }
    }
    counts
}

/// max|c| of the blocks of `kind` at `level`.
fn block_max(pm: &PairMatrices, m: usize, kind: BlockKind, level: u32) -> f64 {
    let size = pm.wavelet.nrows();
    tableau_blocks(size, m)
        .unwrap_or_default()
        .iter()
        .filter(|b| b.kind == kind && b.level == level)
        .flat_map(|b| {
            b.rows
                .clone()
                .flat_map(move |r| b.cols.clone().map(move |c| (r, c)))
        })
        .fold(0.0f64, |a, (r, c)| a.max(pm.wavelet[[r, c]].abs()))
}

/// How much the largest coefficient of `kind` falls from level L−2 to L−1.
fn decay(pm: &PairMatrices, m: usize, kind: BlockKind) -> Option<f64> {
    let levels = (pm.wavelet.nrows() / m).trailing_zeros();
    if levels < 2 {
        return None;
    }
    let (a, b) = (
        block_max(pm, m, kind, levels - 2),
        block_max(pm, m, kind, levels - 1),
    );
    (b > 0.0).then(|| a / b)
}

/// For a two-shape basis, the range over levels of the median |c| of the
/// first wavelet shape's rows of γ_j against the second's.
fn shape_ratio(pm: &PairMatrices, m: usize) -> Option<(f64, f64)> {
    if m != 2 {
        return None;
    }
    let levels = (pm.wavelet.nrows() / m).trailing_zeros();
    let median = |j: u32, a: usize| {
        let w = m << j;
        let mut v: Vec<f64> = (w + a..2 * w)
            .step_by(m)
            .flat_map(|r| (0..w).map(move |c| (r, c)))
            .map(|(r, c)| pm.wavelet[[r, c]].abs())
            .collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let ratios: Vec<f64> = (0..levels)
        .filter_map(|j| {
            let last = median(j, m - 1);
            (last > 0.0).then(|| median(j, 0) / last)
        })
        .collect();
    let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ratios.iter().copied().fold(0.0, f64::max);
    (!ratios.is_empty()).then_some((lo, hi))
}

/// What a student sees in the plot of `name`, with this run's numbers
/// (`haar`: Haar's β and α decay, for the comparison in Fig 7).
fn look_for(name: &str, pm: &PairMatrices, m: usize, haar: Option<(f64, f64)>) -> String {
    let levels = (pm.wavelet.nrows() / m).trailing_zeros();
    let falls = match (decay(pm, m, BlockKind::Beta), decay(pm, m, BlockKind::Alpha)) {
        (Some(b), Some(a)) => format!(
            "From level {} to level {} the largest β (and γ) coefficient falls {b:.1}× and the largest α {a:.1}×.",
            levels - 2,
            levels - 1
        ),
        _ => String::new(),
    };
    let shapes = match shape_ratio(pm, m) {
        Some((lo, hi)) => format!(
            " Rows of γ_j (and columns of β_j) alternate between the two wavelet shapes of a node: \
             the second shape's coefficients are {lo:.0}× to {hi:.0}× smaller than the first's (median per \
             level), so every other row is fainter."
        ),
        None => String::new(),
    };
    match name {
        "haar" => format!(
            "What to look for: every level's blocks carry ink, and the dots shrink level by level. {falls} \
             The finest α blocks are nearly blank. Inside each β_j and γ_j a white line of near-zero \
             coefficients runs along the block's anti-diagonal, red on one side and blue on the other: Haar's \
             single vanishing moment makes ψ measure the kernel's slope, which changes sign across the ridge \
             of Fig 5's anti-diagonal."
        ),
        "f2" => {
            let against = haar
                .map(|(b, a)| format!(" (Haar's fall {b:.1}× and {a:.1}×: F2's wavelets have two vanishing moments, Haar's one.)"))
                .unwrap_or_default();
            format!(
                "What to look for: compared with Fig 6 the ink gathers in the top-left, at the coarse levels. \
                 {falls}{against} The fine levels hold faint specks or nothing.{shapes}"
            )
        }
        _ => format!("{falls}{shapes}"),
    }
}
