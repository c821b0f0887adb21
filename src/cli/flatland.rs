//! `wavrad flatland matrix|pyramid|solve|compare|project-pair`.

use std::path::{Path, PathBuf};

use clap::{Args as ClapArgs, Subcommand};
use wavrad::basis::Basis;
use wavrad::flatland::{dense_bytes, Projection, Scene, SolveConfig, Visibility};
use wavrad::hierarchy::solve::Sweep;
use wavrad::hierarchy::{Oracle, Split};
use wavrad::io::{fmt_f64, write_csv_atomic, write_matrix_csv_atomic};
use wavrad::plot::{dot_plot_with, DotPlotOptions, DotScale};
use wavrad::study::flatland_solve::{compare_study, write_solve_outputs, CompareConfig};
use wavrad::study::pyramid_steps::write_steps;
use wavrad::study::sparsity::pair_matrices;
use wavrad::transform::significant_count;

use super::progress::{say, warn};
use super::{
    commit, human_bytes, input_error, memory_budget, parse_basis, parse_nonneg, parse_positive,
    parse_pow2, stage,
};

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
    Solve(SolveArgs),
    /// Bottom-up against top-down over an eps sweep: compare.csv, compare.png.
    Compare(CompareArgs),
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
        Command::Solve(a) => solve(a),
        Command::Compare(a) => compare(a),
        Command::ProjectPair(a) => super::project_pair::run(a),
    }
}

/// Loads a scene, turning every scene error into an input error.
pub fn load_scene(path: &Path) -> anyhow::Result<Scene> {
    Scene::load(path).map_err(|e| input_error(e.to_string()))
}

/// Parses `--pair I,J` against a scene of `count` segments.
pub fn parse_pair(s: &str, count: usize) -> anyhow::Result<(usize, usize)> {
    let bad = || {
        input_error(format!(
            "--pair `{s}`: expected two 0-based segment indices `I,J`"
        ))
    };
    let (i, j) = s.split_once(',').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let j: usize = j.trim().parse().map_err(|_| bad())?;
    for k in [i, j] {
        if k >= count {
            return Err(input_error(format!(
                "--pair {s}: segment index {k} is out of range (the scene has {count} segments, 0..{})",
                count - 1
            )));
        }
    }
    if i == j {
        return Err(input_error(format!(
            "--pair {s}: receiver and source must be different segments"
        )));
    }
    Ok((i, j))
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

/// Arguments shared by `solve` and the benches.
#[derive(Debug, Clone, ClapArgs)]
pub struct SolveOptions {
    /// Flatland scene (JSON).
    #[arg(long)]
    pub scene: PathBuf,
    /// Basis: haar, m2, m3, m4, f2, f3.
    #[arg(long, value_parser = parse_basis)]
    pub basis: Basis,
    /// Oracle tolerance: a pair is linked when ρ·max|B|·∫∫|G−Ĝ| ≤ eps·Φ
    /// (top-down), or a coefficient kept when |c| > eps·max|c| (bottom-up).
    #[arg(long, default_value = "1e-4", value_parser = parse_nonneg, allow_negative_numbers = true)]
    pub eps: f64,
    /// Finest level L: elements of parameter size 2^-L.
    #[arg(long, default_value_t = 8)]
    pub max_level: u8,
    /// Kernel projection.
    #[arg(long, value_enum, default_value = "top-down")]
    pub projection: Projection,
    /// Stop when the relative L1 change of B falls under tol.
    #[arg(long, default_value = "1e-6", value_parser = parse_positive)]
    pub tol: f64,
    /// Seed of the jittered visibility rays.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rays per partially occluded pair.
    #[arg(long, default_value_t = 16)]
    pub rays: usize,
    /// How ProjectKernel splits a pair: both nodes (the paper) or the larger (HR).
    #[arg(long, value_enum, default_value = "both")]
    pub split: SplitArg,
    /// The smoothness test: kernel interpolation error (§7.3) or size/distance.
    #[arg(long, value_enum, default_value = "kernel")]
    pub oracle: OracleArg,
    /// Block Gauss–Seidel or Jacobi sweeps.
    #[arg(long, value_enum, default_value = "gauss-seidel")]
    pub sweep: SweepArg,
    /// Top-down only: cap on the links (memory); refinement stops cleanly
    /// with a warning, refining the pairs of largest δ first.
    #[arg(long)]
    pub max_links: Option<usize>,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SplitArg {
    Both,
    Larger,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum OracleArg {
    Kernel,
    Geometric,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SweepArg {
    GaussSeidel,
    Jacobi,
}

/// Deepest level a tree may reach: node indices are 64-bit.
pub const MAX_LEVEL: u8 = 40;

/// Most Galerkin entries a dense or bottom-up assembly may take on: about a
/// minute or two on this kind of machine (the closed room's bottom-up Haar
/// matrices at L = 10 are 31 M entries and take ~30 s on 2 busy cores).
pub const MAX_DENSE_ENTRIES: u128 = 1 << 27;

/// Most segment pairs a top-down solve may start from (flatland has no
/// clustering: every pair of segments is linked or refined).
pub const MAX_ROOT_PAIRS: u128 = 10_000_000;

/// Bytes a top-down link of `m` functions holds while refinement runs
/// (its M² coefficients and bookkeeping, five copies: as in 3D).
fn link_bytes(m: u128) -> u128 {
    5 * (m * m * 8 + 64)
}

/// The Galerkin entries of `what` (every reflecting pair's dense block, or
/// the whole scene matrix): refused beyond [`MAX_DENSE_ENTRIES`], with the
/// estimate.
pub fn check_dense_work(option: &str, level: u8, what: &str, entries: u128) -> anyhow::Result<()> {
    if entries > MAX_DENSE_ENTRIES {
        return Err(input_error(format!(
            "{option} {level}: the {what} would assemble {} M Galerkin entries (about {} min at ~1 M \
             entries/s), more than the {} M wavrad accepts; use a lower level or the top-down projection",
            entries / 1_000_000,
            (entries / 1_000_000).div_ceil(60),
            MAX_DENSE_ENTRIES / 1_000_000
        )));
    }
    Ok(())
}

impl SolveOptions {
    /// The library configuration, after checking the level against memory.
    pub fn config(&self, segments: usize) -> anyhow::Result<SolveConfig> {
        if self.max_level > MAX_LEVEL {
            return Err(input_error(format!(
                "--max-level {}: at most {MAX_LEVEL} levels are supported (a tree that deep would need 2^{} elements per segment)",
                self.max_level, self.max_level
            )));
        }
        let m = self.basis.m() as u128;
        let n = 1u128 << self.max_level;
        let s = segments as u128;
        // Worst case: every pair at the finest level (eps = 0), or the dense matrices.
        let need = match self.projection {
            Projection::Dense => (s * n * m).pow(2) * 8,
            Projection::BottomUp => s * s.saturating_sub(1) * (n * m).pow(2) * 8 * 2,
            Projection::TopDown if self.eps == 0.0 => {
                let links = s * s.saturating_sub(1) * n * n;
                let links = self.max_links.map_or(links, |c| links.min(c as u128));
                links * (m * m * 8 + 64)
            }
            Projection::TopDown => 0,
        };
        let budget = memory_budget();
        let pairs = s * s.saturating_sub(1);
        match self.projection {
            Projection::Dense => check_dense_work(
                "--max-level",
                self.max_level,
                "dense projection",
                (s * n * m).pow(2),
            )?,
            Projection::BottomUp => check_dense_work(
                "--max-level",
                self.max_level,
                "bottom-up projection",
                pairs * (n * m).pow(2),
            )?,
            Projection::TopDown if pairs > MAX_ROOT_PAIRS => {
                return Err(input_error(format!(
                    "--scene: {segments} segments make {pairs} segment pairs to link before any refinement, \
                     more than the {MAX_ROOT_PAIRS} the flatland solver (which has no clustering) accepts"
                )));
            }
            Projection::TopDown => {}
        }
        if need > budget {
            return Err(input_error(format!(
                "--max-level {}: the {} projection{} would need {}, more than the {} this machine allows",
                self.max_level,
                match self.projection {
                    Projection::Dense => "dense",
                    Projection::BottomUp => "bottom-up",
                    Projection::TopDown => "top-down",
                },
                if self.projection == Projection::TopDown { " with eps = 0" } else { "" },
                human_bytes(need),
                human_bytes(budget)
            )));
        }
        if self.max_links == Some(0) {
            return Err(input_error("--max-links 0: expected at least 1"));
        }
        if self.max_links.is_some() && self.projection != Projection::TopDown {
            return Err(input_error(format!(
                "--max-links: only the top-down projection has links (got --projection {})",
                self.projection.name()
            )));
        }
        let mut c = SolveConfig::new(self.basis.clone());
        c.max_links = self.max_links;
        // eps > 0: the links are capped at what fits, as in 3D.
        let worst = pairs * n * n * link_bytes(m);
        if self.projection == Projection::TopDown
            && self.eps > 0.0
            && self.max_links.is_none()
            && worst > budget
        {
            let cap = (budget / link_bytes(m)).min(usize::MAX as u128) as usize;
            say(format!(
                "note: every pair at --max-level {} would not fit in memory; refinement stops at \
                 {cap} links if it gets there (--max-links sets the cap)",
                self.max_level
            ));
            c.max_links = Some(cap);
        }
        c.projection = self.projection;
        c.eps = self.eps;
        c.max_level = self.max_level;
        c.tol = self.tol;
        c.seed = self.seed;
        c.rays = self.rays;
        c.split = match self.split {
            SplitArg::Both => Split::Both,
            SplitArg::Larger => Split::Larger,
        };
        c.oracle = match self.oracle {
            OracleArg::Kernel => Oracle::Kernel,
            OracleArg::Geometric => Oracle::Geometric,
        };
        c.sweep = match self.sweep {
            SweepArg::GaussSeidel => Sweep::GaussSeidel,
            SweepArg::Jacobi => Sweep::Jacobi,
        };
        Ok(c)
    }
}

#[derive(Debug, ClapArgs)]
#[command(after_help = "Examples:\n  \
    wavrad flatland solve --scene flatland_scenes/room.json --basis m2 --eps 1e-5 --max-level 8 --out out/room-m2\n  \
    wavrad flatland solve --scene flatland_scenes/room.json --basis haar --projection bottom-up --eps 1e-3 --max-level 6 --out out/bu")]
pub struct SolveArgs {
    #[command(flatten)]
    pub opts: SolveOptions,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, ClapArgs)]
#[command(after_help = "Example:\n  \
    wavrad flatland compare --scene flatland_scenes/room.json --basis m2 --max-level 7 --out out/compare")]
pub struct CompareArgs {
    /// Flatland scene (JSON).
    #[arg(long)]
    pub scene: PathBuf,
    /// Basis: haar, m2, m3, m4, f2, f3.
    #[arg(long, value_parser = parse_basis)]
    pub basis: Basis,
    /// Finest level of both projections.
    #[arg(long, default_value_t = 7)]
    pub max_level: u8,
    /// The eps values to sweep.
    #[arg(long, value_delimiter = ',', default_value = "1e-1,1e-2,1e-3,1e-4,1e-5,1e-6", value_parser = parse_nonneg)]
    pub eps: Vec<f64>,
    /// Level of the fine dense M2 reference (n = 2^level per segment).
    #[arg(long, default_value_t = 10)]
    pub reference_level: u8,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

fn solve(a: SolveArgs) -> anyhow::Result<()> {
    let scene = load_scene(&a.opts.scene)?;
    super::refuse_lossless(
        &a.opts.scene.display().to_string(),
        scene.lossless_enclosure(),
    )?;
    let config = a.opts.config(scene.segments.len())?;
    if !scene.has_emitter() {
        eprintln!(
            "warning: {}: no segment emits (every emission is 0); the solution is all zero",
            a.opts.scene.display()
        );
    }
    let staged = stage(&a.out)?;
    let out = staged.path().to_path_buf();
    let t0 = std::time::Instant::now();
    let bar = super::progress::RefineBar::new();
    let result = wavrad::flatland::solve_scene_observed(&scene, &config, memory_budget(), &bar)
        .map_err(|e| input_error(e.to_string()));
    bar.finish();
    let result = result?;
    if !result.converged {
        return Err(super::not_converged(
            config.tol,
            result.counters.iterations,
            result.counters.residual,
        ));
    }
    if result.budget_cut {
        warn(format!(
            "--max-links {}: refinement stopped at the budget ({} links); coarser than eps asks",
            config.max_links.unwrap_or(0),
            result.links.len()
        ));
    }
    write_solve_outputs(
        &out,
        &a.opts.scene.display().to_string(),
        &scene,
        &config,
        &result,
    )?;
    commit(staged)?;
    say(format!(
        "flatland solve: {} links, {} leaves, {} iterations, {:.3} s -> {}",
        result.counters.links,
        result.counters.leaves,
        result.counters.iterations,
        t0.elapsed().as_secs_f64(),
        a.out.display()
    ));
    Ok(())
}

fn compare(a: CompareArgs) -> anyhow::Result<()> {
    let scene = load_scene(&a.scene)?;
    if !scene.has_emitter() {
        return Err(input_error(format!(
            "{}: no segment emits; nothing to compare",
            a.scene.display()
        )));
    }
    if a.max_level > MAX_LEVEL {
        return Err(input_error(format!(
            "--max-level {}: at most {MAX_LEVEL} levels are supported",
            a.max_level
        )));
    }
    if a.reference_level > MAX_LEVEL {
        return Err(input_error(format!(
            "--reference-level {}: at most {MAX_LEVEL} levels are supported",
            a.reference_level
        )));
    }
    let s = scene.segments.len() as u128;
    let m = a.basis.m() as u128;
    let n = 1u128 << a.max_level;
    check_dense_work(
        "--max-level",
        a.max_level,
        "dense and bottom-up solves",
        (s * n * m).pow(2),
    )?;
    check_dense_work(
        "--reference-level",
        a.reference_level,
        "dense M2 reference",
        (s * (2u128 << a.reference_level)).pow(2),
    )?;
    let need = dense_bytes((scene.segments.len()) << a.reference_level, 2);
    if need > memory_budget() {
        return Err(input_error(format!(
            "--reference-level {}: the dense reference would need {}, more than this machine allows",
            a.reference_level,
            human_bytes(need)
        )));
    }
    let cfg = CompareConfig {
        basis: a.basis.clone(),
        max_level: a.max_level,
        eps: a.eps.clone(),
        reference_level: a.reference_level,
    };
    let staged = stage(&a.out)?;
    let out = staged.path().to_path_buf();
    let study = compare_study(&scene, &cfg, &mut |msg| eprintln!("{msg}"), None)?;
    study.write(&out, &scene)?;
    commit(staged)?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
