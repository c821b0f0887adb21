//! `wavrad flatland matrix|solve|compare|project-pair`.

use std::path::{Path, PathBuf};

use clap::{Args as ClapArgs, Subcommand};
use wavrad::basis::Basis;
use wavrad::flatland::{dense_bytes, Projection, Scene, SolveConfig, Visibility};
use wavrad::hierarchy::solve::Sweep;
use wavrad::hierarchy::{Oracle, Split};
use wavrad::io::{fmt_f64, write_csv_atomic, write_matrix_csv_atomic};
use wavrad::plot::dot_plot_with_blocks;
use wavrad::study::flatland_solve::{compare_study, write_solve_outputs, CompareConfig};
use wavrad::study::sparsity::{pair_matrices, tableau_edges};

use super::progress::{say, warn};
use super::{
    ensure_dir, human_bytes, input_error, memory_budget, parse_basis, parse_nonneg, parse_positive,
    parse_pow2,
};

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The finest-level kernel matrix of a segment pair, its non-standard
    /// wavelet transform, the sparsity table and dot plots (Figs 5–7).
    Matrix(MatrixArgs),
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
#[command(
    after_help = "Example:\n  wavrad flatland matrix --scene flatland_scenes/parallel.json --n 64 --basis f2 --out out/f2"
)]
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
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Matrix(a) => matrix(a),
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
    let pm = pair_matrices(&scene, &a.basis, recv, src, a.n, &Visibility::default());
    ensure_dir(&a.out)?;
    write_matrix_csv_atomic(&a.out.join("kernel.csv"), &pm.kernel)?;
    write_matrix_csv_atomic(&a.out.join("wavelet.csv"), &pm.wavelet)?;
    write_csv_atomic(
        &a.out.join("sparsity.csv"),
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
    dot_plot_with_blocks(
        &a.out.join("dots_kernel.png"),
        &pm.kernel,
        &format!("Kernel matrix K/ρ ({} basis)", a.basis.name()),
        &format!(
            "receiver {rn} × source {sn}, {} elements, {size}×{size}",
            a.n
        ),
        &[],
    )?;
    let sig = pm
        .sparsity
        .iter()
        .find(|r| r.eps == 1e-3)
        .map(|r| r.significant);
    dot_plot_with_blocks(
        &a.out.join("dots_wavelet.png"),
        &pm.wavelet,
        &format!("Non-standard {} transform", a.basis.name()),
        &format!(
            "{size}×{size}; {} of {} coefficients above 1e-3·max",
            sig.unwrap_or(0),
            size * size
        ),
        &tableau_edges(size, m),
    )?;
    eprintln!(
        "wrote {} (kernel.csv, wavelet.csv, sparsity.csv, dots_kernel.png, dots_wavelet.png)",
        a.out.display()
    );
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
    let config = a.opts.config(scene.segments.len())?;
    if !scene.has_emitter() {
        eprintln!(
            "warning: {}: no segment emits (every emission is 0); the solution is all zero",
            a.opts.scene.display()
        );
    }
    let t0 = std::time::Instant::now();
    let result = wavrad::flatland::solve_scene(&scene, &config, memory_budget())
        .map_err(|e| input_error(e.to_string()))?;
    if !result.converged {
        anyhow::bail!(
            "the solver did not converge to --tol {} (a closed room with reflectance 1 everywhere has no solution)",
            config.tol
        );
    }
    if result.budget_cut {
        warn(format!(
            "--max-links {}: refinement stopped at the budget ({} links); coarser than eps asks",
            config.max_links.unwrap_or(0),
            result.links.len()
        ));
    }
    ensure_dir(&a.out)?;
    write_solve_outputs(
        &a.out,
        &a.opts.scene.display().to_string(),
        &scene,
        &config,
        &result,
    )?;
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
    let study = compare_study(&scene, &cfg, &mut |msg| eprintln!("{msg}"), None)?;
    ensure_dir(&a.out)?;
    study.write(&a.out, &scene)?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
