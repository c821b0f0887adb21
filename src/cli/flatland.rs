//! `wavrad flatland matrix|solve|compare`.

use std::path::{Path, PathBuf};

use clap::{Args as ClapArgs, Subcommand};
use wavrad::basis::Basis;
use wavrad::flatland::{dense_bytes, Scene, Visibility};
use wavrad::io::{fmt_f64, write_csv_atomic, write_matrix_csv_atomic};
use wavrad::plot::dot_plot_with_blocks;
use wavrad::study::sparsity::{pair_matrices, tableau_edges};

use super::{ensure_dir, human_bytes, input_error, memory_budget, parse_basis, parse_pow2};

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The finest-level kernel matrix of a segment pair, its non-standard
    /// wavelet transform, the sparsity table and dot plots (Figs 5–7).
    Matrix(MatrixArgs),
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
