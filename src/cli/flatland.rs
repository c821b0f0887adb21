//! `wavrad flatland matrix|pyramid|solve|compare|project-pair`: the
//! subcommands, and the pair matrix and its PyramidUp steps
//! (`solve` and `compare` are in `flatland_solve.rs`).

use std::path::PathBuf;

use clap::{Args as ClapArgs, Subcommand};
use wavrad::basis::Basis;
use wavrad::flatland::{dense_bytes, Visibility};
use wavrad::io::{fmt_f64, write_csv_atomic, write_matrix_csv_atomic};
use wavrad::pipeline::{human_bytes, memory_budget};
use wavrad::plot::{dot_plot_with, DotPlotOptions, DotScale};
use wavrad::study::pyramid_steps::write_steps;
use wavrad::study::sparsity::pair_matrices;
use wavrad::transform::significant_count;

use super::flatland_scene::{load_scene, parse_pair};
use super::progress::say;
use super::{commit, input_error, parse_basis, parse_nonneg, parse_pow2, stage};

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The finest-level kernel matrix of a segment pair, its non-standard
    /// wavelet transform, the sparsity table and dot plots (Figs 5–7).
    Matrix(MatrixArgs),
    /// The non-standard PyramidUp step by step, from the kernel (Fig 5) to
    /// its transform (Fig 6): one dot plot and CSV per XformUp, and a strip.
    Pyramid(PyramidArgs),
    /// Solve a scene with one projection: solution.csv, stats.json,
    /// solution.png and links.png.
    Solve(super::flatland_solve::SolveArgs),
    /// Bottom-up against top-down over an eps sweep: compare.csv, compare.png.
    Compare(super::flatland_solve::CompareArgs),
    /// Bottom-up against top-down on one pair's matrix: the links and the
    /// same number of kept coefficients in the (s, t) square, and the kernel
    /// error against retained coefficients.
    ProjectPair(super::project_pair::ProjectPairArgs),
}

#[derive(Debug, ClapArgs)]
#[command(after_help = "Examples:\n  \
    wavrad flatland matrix --scene flatland_scenes/parallel.json --n 64 --basis f2 --out out/f2\n  \
    wavrad flatland matrix --scene flatland_scenes/parallel.json --n 64 --basis haar --eps 1e-3 --out out/haar\n  \
    wavrad flatland matrix --scene flatland_scenes/parallel.json --n 64 --basis haar --dots area --out out/haar-paper")]
pub struct MatrixArgs {
    /// Flatland scene (JSON).
    #[arg(long)]
    pub scene: PathBuf,
    /// Elements per segment (a power of two).
    #[arg(long, value_parser = parse_pow2)]
    pub n: usize,
    /// Basis: haar, m2, m3, m4, f2, f3.
    #[arg(long, value_parser = parse_basis)]
    pub basis: Basis,
    /// Receiver and source segment, 0-based.
    #[arg(long, default_value = "0,1")]
    pub pair: String,
    /// How dot size shows |c|: `log` (diameter ∝ 6 + log10(|c|/max): six
    /// decades, no dot below 1e-6·max) or `area` (area ∝ |c|/max, the
    /// paper's mapping: little under 1e-3·max shows).
    #[arg(long, value_enum, default_value = "log")]
    pub dots: DotsArg,
    /// In dots_wavelet.png draw the coefficients with |c| > eps·max dark
    /// (those bottom-up thresholding keeps at eps) and the others faint.
    #[arg(long, value_parser = parse_nonneg, allow_negative_numbers = true)]
    pub eps: Option<f64>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// The dot mappings of `flatland matrix --dots`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DotsArg {
    Log,
    Area,
}

impl DotsArg {
    pub fn scale(self) -> DotScale {
        match self {
            DotsArg::Log => DotScale::default(),
            DotsArg::Area => DotScale::Area,
        }
    }
}

pub fn run(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Matrix(a) => matrix(a),
        Command::Pyramid(a) => pyramid(a),
        Command::Solve(a) => super::flatland_solve::solve(a),
        Command::Compare(a) => super::flatland_solve::compare(a),
        Command::ProjectPair(a) => super::project_pair::run(a),
    }
}

fn matrix(a: MatrixArgs) -> anyhow::Result<()> {
    if let Some(e) = a.eps.filter(|&e| e > 1.0) {
        return Err(input_error(format!(
            "--eps {e}: expected a fraction of max|c| between 0 and 1"
        )));
    }
    let scene = load_scene(&a.scene)?;
    let (recv, src) = parse_pair(&a.pair, scene.segments.len())?;
    let m = a.basis.m();
    // The matrix, its transform and the transform's scratch copy.
    let need = 3 * dense_bytes(a.n, m);
    let budget = memory_budget();
    if need > budget {
        return Err(input_error(format!(
            "--n {} with {}: the {}×{} matrix and its transform need {}, more than the {} this machine allows",
            a.n,
            a.basis.name(),
            a.n * m,
            a.n * m,
            human_bytes(need),
            human_bytes(budget)
        )));
    }
    let staged = stage(&a.out)?;
    let out = staged.path().to_path_buf();
    let pm = pair_matrices(&scene, &a.basis, recv, src, a.n, &Visibility::default());
    write_matrix_csv_atomic(&out.join("kernel.csv"), &pm.kernel)?;
    write_matrix_csv_atomic(&out.join("wavelet.csv"), &pm.wavelet)?;
    write_csv_atomic(
        &out.join("sparsity.csv"),
        Some(&["eps", "significant", "total"]),
        pm.sparsity.iter().map(|r| {
            vec![
                fmt_f64(r.eps),
                r.significant.to_string(),
                r.total.to_string(),
            ]
        }),
    )?;
    let (rn, sn) = (&scene.segments[recv].name, &scene.segments[src].name);
    let size = a.n * m;
    let scale = a.dots.scale();
    let kernel_options = DotPlotOptions {
        scale,
        ..DotPlotOptions::for_matrix(size, size)
    };
    dot_plot_with(
        &out.join("dots_kernel.png"),
        &pm.kernel,
        &format!("Kernel matrix K/ρ ({} basis)", a.basis.name()),
        &format!(
            "rows: receiver s on segment “{rn}”, columns: source t on “{sn}”; {} elements each, {size}×{size}",
            a.n
        ),
        &kernel_options,
    )?;
    let eps = a.eps.unwrap_or(1e-3);
    let coeffs = pm.wavelet.as_slice().expect("standard layout");
    let sig = significant_count(coeffs, eps);
    let wavelet_options = DotPlotOptions {
        scale,
        strong: a.eps,
        ..DotPlotOptions::for_tableau(size, m)
    };
    dot_plot_with(
        &out.join("dots_wavelet.png"),
        &pm.wavelet,
        &format!("Non-standard {} transform", a.basis.name()),
        &format!(
            "rows: receiver s on “{rn}”, columns: source t on “{sn}”; {sig} of {} coefficients have |c| > {}·max",
            size * size,
            fmt_f64(eps)
        ),
        &wavelet_options,
    )?;
    commit(staged)?;
    say(format!(
        "wrote {} (kernel.csv, wavelet.csv, sparsity.csv, dots_kernel.png, dots_wavelet.png; {}; {sig} coefficients above {}·max)",
        a.out.display(),
        scale.describe(),
        fmt_f64(eps)
    ));
    Ok(())
}

/// The largest `--n` of `flatland pyramid`: every step is drawn as a dot plot.
pub const PYRAMID_MAX_N: usize = 256;

#[derive(Debug, ClapArgs)]
#[command(
    after_help = "Writes step_00_kernel.png, step_01_rows_level_L.png, step_02_columns_level_L.png, …\n\
    (rows, then columns, level by level down to the root), step_XX.csv for each step\n\
    (the format of `flatland matrix`'s wavelet.csv; the last equals it), steps.csv and\n\
    pyramid_strip.png (all steps side by side).\n\n\
    Example:\n  wavrad flatland pyramid --scene flatland_scenes/parallel.json --pair 0,1 --n 16 --basis f2 --out out/pyramid_f2"
)]
pub struct PyramidArgs {
    /// Flatland scene (JSON).
    #[arg(long)]
    pub scene: PathBuf,
    /// Receiver and source segment, 0-based.
    #[arg(long, default_value = "0,1")]
    pub pair: String,
    /// Elements per segment (a power of two, at most 256).
    #[arg(long, value_parser = parse_pow2)]
    pub n: usize,
    /// Basis: haar, m2, m3, m4, f2, f3.
    #[arg(long, value_parser = parse_basis)]
    pub basis: Basis,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

fn pyramid(a: PyramidArgs) -> anyhow::Result<()> {
    if a.n > PYRAMID_MAX_N {
        return Err(input_error(format!(
            "--n {}: at most {PYRAMID_MAX_N} elements per segment (each of the {} steps is drawn as a dot plot; use `flatland matrix` for larger n)",
            a.n,
            2 * (a.n * a.basis.m()).trailing_zeros() + 1
        )));
    }
    let scene = load_scene(&a.scene)?;
    let (recv, src) = parse_pair(&a.pair, scene.segments.len())?;
    let staged = stage(&a.out)?;
    let pm = pair_matrices(&scene, &a.basis, recv, src, a.n, &Visibility::default());
    let (rn, sn) = (&scene.segments[recv].name, &scene.segments[src].name);
    let what = format!("{rn} × {sn}, n = {}", a.n);
    let w = write_steps(staged.path(), &a.basis, &pm.kernel, &what)?;
    commit(staged)?;
    say(format!(
        "flatland pyramid: {} steps ({} … {}) -> {}",
        w.stems.len(),
        w.stems.first().map_or("", String::as_str),
        w.stems.last().map_or("", String::as_str),
        a.out.display()
    ));
    Ok(())
}
