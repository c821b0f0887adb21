//! `wavrad bench CASE`: median wall-clock seconds of one phase, no I/O.
//!
//! Prints CSV with a header; each case names its own columns before `seconds`.

use std::time::Instant;

use clap::{Args as ClapArgs, Subcommand};
use wavrad::basis::Basis;
use wavrad::study::bench_suite;

use super::{input_error, parse_basis, parse_pow2};

#[derive(Debug, Subcommand)]
#[command(after_help = "Examples:\n  \
    wavrad bench transform --n 2048 --basis haar\n  \
    wavrad bench assembly --n 1024 --basis m2\n  \
    wavrad bench refine --scene flatland_scenes/room.json --basis m2 --eps 1e-6 --max-level 7\n  \
    wavrad bench quad --case parallel-m2\n  \
    wavrad bench quad --case office-m2 --repeat 1\n  \
    wavrad bench render --scene cube --width 800 --height 600 --spp 4")]
pub enum Command {
    /// The non-standard 2D transform of an (n·M)² kernel matrix alone.
    #[command(after_help = "Example:\n  wavrad bench transform --n 2048 --basis haar")]
    Transform(TransformArgs),
    /// Dense Galerkin assembly of the parallel-segments pair plus its transform.
    #[command(after_help = "Example:\n  wavrad bench assembly --n 1024 --basis m2")]
    Assembly(TransformArgs),
    /// Flatland top-down refine + solve: prints both phases (refine case).
    #[command(
        after_help = "Example:\n  wavrad bench refine --scene flatland_scenes/room.json --basis m2 --eps 1e-6 --max-level 7 --reference-level 10"
    )]
    Refine(FlatBenchArgs),
    /// Flatland top-down refine + solve: prints both phases (solve case).
    #[command(
        after_help = "Example:\n  wavrad bench solve --scene flatland_scenes/room.json --basis haar --eps 1e-6 --max-level 12"
    )]
    Solve(FlatBenchArgs),
    /// 3D refine + solve: `parallel-m2` (L = 5), `cube-haar` (L = 6, eps = 1e-5) or `office-m2` (its defaults, all threads and 1).
    #[command(
        after_help = "Examples:\n  wavrad bench quad --case parallel-m2\n  wavrad bench quad --case cube-haar\n  wavrad bench quad --case office-m2 --repeat 1"
    )]
    Quad(QuadBenchArgs),
    /// Render phase alone (solve once, untimed): `--scene S --width 800 --height 600 --spp 4`.
    Render(super::bench_render::BenchArgs),
}

#[derive(Debug, ClapArgs)]
pub struct FlatBenchArgs {
    #[command(flatten)]
    pub opts: super::flatland_solve::SolveOptions,
    /// Level of the fine dense M2 reference for the error column (0: skip).
    #[arg(long, default_value_t = 0)]
    pub reference_level: u8,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
}

#[derive(Debug, ClapArgs)]
pub struct QuadBenchArgs {
    /// parallel-m2, cube-haar or office-m2.
    #[arg(long)]
    pub case: String,
    /// Override the level.
    #[arg(long)]
    pub max_level: Option<u8>,
    /// Override eps.
    #[arg(long, value_parser = super::parse_nonneg)]
    pub eps: Option<f64>,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
}

#[derive(Debug, ClapArgs)]
pub struct TransformArgs {
    /// Elements per segment (a power of two).
    #[arg(long, value_parser = parse_pow2, default_value = "2048")]
    pub n: usize,
    /// Basis: haar, m2, m3, m4, f2, f3.
    #[arg(long, value_parser = parse_basis, default_value = "haar")]
    pub basis: Basis,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 11)]
    pub repeat: usize,
}

pub fn run(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Assembly(a) => {
            let need = 3 * wavrad::flatland::dense_bytes(a.n, a.basis.m());
            if need > super::memory_budget() {
                return Err(input_error(format!(
                    "--n {}: the assembly needs {}, more than this machine allows",
                    a.n,
                    super::human_bytes(need)
                )));
            }
            let secs = bench_suite::assembly(a.n, &a.basis, a.repeat)?;
            println!("name,n,basis,seconds");
            println!("assembly+transform,{},{},{:.6}", a.n, a.basis.name(), secs);
            Ok(())
        }
        Command::Refine(a) | Command::Solve(a) => flat_bench(a),
        Command::Quad(a) => quad_bench(a),
        Command::Render(a) => super::bench_render::bench(a),
        Command::Transform(a) => {
            let size = a.n * a.basis.m();
            let bytes = (size as u128).pow(2) * 8 * 2;
            if bytes > super::memory_budget() {
                return Err(input_error(format!(
                    "--n {}: the {size}×{size} matrix and its scratch copy need {}, more than this machine allows",
                    a.n,
                    super::human_bytes(bytes)
                )));
            }
            // The clone of the matrix is timed alone and subtracted.
            let secs = bench_suite::transform(a.n, &a.basis, a.repeat);
            println!("name,n,basis,seconds");
            println!("transform,{},{},{:.6}", a.n, a.basis.name(), secs);
            Ok(())
        }
    }
}

fn flat_bench(a: FlatBenchArgs) -> anyhow::Result<()> {
    let scene = super::flatland_scene::load_scene(&a.opts.scene)?;
    let config = a.opts.plan(&scene)?.solve_options();
    let mut runs = Vec::new();
    for _ in 0..a.repeat.max(1) {
        let t = Instant::now();
        let r = wavrad::flatland::solve_scene(&scene, &config, super::memory_budget())
            .map_err(|e| input_error(e.to_string()))?;
        runs.push((t.elapsed().as_secs_f64(), r));
    }
    runs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (secs, r) = &runs[runs.len() / 2];
    let err = if a.reference_level > 0 {
        let reference =
            wavrad::study::flatland_solve::reference_solution(&scene, a.reference_level);
        wavrad::io::fmt_f64(wavrad::study::flatland_solve::scene_l1(
            &scene,
            &r.solution,
            &reference,
            a.reference_level.max(config.max_level),
        ))
    } else {
        String::new()
    };
    println!("name,scene,basis,eps,max_level,links,refine_seconds,solve_seconds,seconds,relative_l1_error");
    println!(
        "flatland,{},{},{},{},{},{:.6},{:.6},{:.6},{}",
        a.opts.scene.display(),
        config.basis.name(),
        wavrad::io::fmt_f64(config.eps),
        config.max_level,
        r.counters.links,
        r.counters.refine_seconds,
        r.counters.solve_seconds,
        secs,
        err
    );
    Ok(())
}

fn quad_bench(a: QuadBenchArgs) -> anyhow::Result<()> {
    use wavrad::defaults::{OFFICE_EPS, OFFICE_MAX_LEVEL};
    use wavrad::quad::pipeline::MAX_LEVEL;
    use wavrad::study::quad_bench::{cube_haar, parallel_m2, PARALLEL_M2_EPS};
    // The checks of `wavrad solve`: the level, eps, and the full matrix at
    // eps = 0.
    let (scene, basis, level, eps) = match a.case.as_str() {
        "parallel-m2" => ("parallel", "m2", 5, PARALLEL_M2_EPS),
        "cube-haar" => ("cube", "haar", 6, 1e-5),
        "office-m2" => ("office", "m2", OFFICE_MAX_LEVEL, OFFICE_EPS),
        other => {
            return Err(input_error(format!(
                "--case `{other}`: expected parallel-m2, cube-haar or office-m2"
            )))
        }
    };
    let (level, eps) = (a.max_level.unwrap_or(level), a.eps.unwrap_or(eps));
    if level > MAX_LEVEL {
        return Err(input_error(format!(
            "--max-level {level}: at most {MAX_LEVEL} is supported"
        )));
    }
    if !(eps >= 0.0 && eps.is_finite()) {
        return Err(input_error(format!("--eps {eps}: expected a number >= 0")));
    }
    if eps == 0.0 {
        let world = wavrad::quad::QuadWorld::new(wavrad::quad::Scene::builtin(scene)?, 0);
        let basis = wavrad::basis::Basis::from_name(basis).expect("built-in basis");
        wavrad::quad::pipeline::link_cap(&world, &basis, level, eps, None, super::memory_budget())
            .map_err(|e| super::quad_args::refusal(scene, e))?;
    }
    println!("name,level,eps,seconds,relative_l1_error,floor_l1_error");
    match a.case.as_str() {
        "parallel-m2" => {
            let (l, eps) = (a.max_level.unwrap_or(5), a.eps.unwrap_or(PARALLEL_M2_EPS));
            let mut runs: Vec<(f64, f64, f64)> =
                (0..a.repeat.max(1)).map(|_| parallel_m2(l, eps)).collect();
            runs.sort_by(|x, y| x.0.total_cmp(&y.0));
            let (s, e, f) = runs[runs.len() / 2];
            println!(
                "parallel-m2,{l},{},{s:.6},{},{}",
                wavrad::io::fmt_f64(eps),
                wavrad::io::fmt_f64(e),
                wavrad::io::fmt_f64(f)
            );
        }
        "cube-haar" => {
            let (l, eps) = (a.max_level.unwrap_or(6), a.eps.unwrap_or(1e-5));
            let s = bench_suite::median((0..a.repeat.max(1)).map(|_| cube_haar(l, eps)).collect());
            println!("cube-haar,{l},{},{s:.6},,", wavrad::io::fmt_f64(eps));
        }
        "office-m2" => {
            // Refine + solve at the office's defaults on every thread and
            // on one, alternating, so that both medians see the same machine.
            let (l, eps) = (
                a.max_level.unwrap_or(OFFICE_MAX_LEVEL),
                a.eps.unwrap_or(OFFICE_EPS),
            );
            let basis = wavrad::basis::Basis::from_name("m2").expect("m2");
            let threads = rayon::current_num_threads();
            let (mut all, mut one) = (Vec::new(), Vec::new());
            let mut links = 0;
            for _ in 0..a.repeat.max(1) {
                let (s, hs) = wavrad::study::office::office_solve(&basis, eps, l, None)?;
                links = hs.counters.links;
                all.push(s);
                one.push(wavrad::study::office::office_solve(&basis, eps, l, Some(1))?.0);
            }
            let (s_all, s_one) = (bench_suite::median(all), bench_suite::median(one));
            println!(
                "office-m2,{l},{},{s_all:.6},,\n# {links} links; {threads} threads; 1 thread {s_one:.3} s; speed-up {:.2}x",
                wavrad::io::fmt_f64(eps),
                s_one / s_all
            );
        }
        other => {
            return Err(input_error(format!(
                "--case `{other}`: expected parallel-m2, cube-haar or office-m2"
            )))
        }
    }
    Ok(())
}
