//! The `wavrad bench` cases as library functions, for the notebook's
//! benchmark table (`benchmarks.csv`): each case is timed here, in the run
//! that writes the notebook, as the median of repeats with no I/O.
//!
//! The measurements are the same as `wavrad bench`'s (src/cli/bench.rs):
//! the 3D cases call [`super::quad_bench`], the office ones
//! [`super::office`]. `quick` uses reduced sizes; a reduced case reports
//! its time but no verdict against the full-size target. The suite's table
//! and CSV are [`super::bench_table`]'s.

use std::time::Instant;

use ndarray::Array2;

use super::flatland_solve::{reference_solution, scene_l1};
use super::office::{office_size, office_solve};
use super::quad_bench;
use super::scenes::{PARALLEL_JSON, ROOM_JSON};
use crate::basis::Basis;
use crate::flatland::{solve_scene, Options, Scene, Visibility};
use crate::hierarchy::{HierarchicalSolve, Solution, Split};
use crate::quad::Scene as QuadScene;
use crate::render::{default_camera, render, tone, RenderParams, Tracer};
use crate::transform::{nonstandard_up, CoeffKind};

/// One measured case.
#[derive(Debug, Clone, Default)]
pub struct BenchRow {
    /// The `wavrad bench` subcommand (transform, assembly, refine, solve, quad, …).
    pub name: String,
    /// What is measured, in words.
    pub case: String,
    pub basis: String,
    pub eps: Option<f64>,
    pub max_level: Option<u8>,
    pub n: Option<usize>,
    pub links: Option<usize>,
    /// Timed repetitions; `seconds` is their median.
    pub repeats: usize,
    pub seconds: f64,
    pub relative_l1_error: Option<f64>,
    /// For the 3D cases: the basis's best-approximation error at this level.
    pub floor_l1_error: Option<f64>,
    /// The goal (from the issues), empty when there is none.
    pub target: String,
    /// Whether the goal was met; None without a goal or for a reduced case.
    pub met: Option<bool>,
    /// The command that measures this case alone.
    pub command: String,
}

/// Every case of one run, with the parallelism it ran under.
#[derive(Debug, Clone)]
pub struct BenchSuite {
    pub rows: Vec<BenchRow>,
    /// rayon's worker threads (`RAYON_NUM_THREADS` or the core count).
    pub threads: usize,
    /// The machine's cores (`std::thread::available_parallelism`).
    pub cores: usize,
    pub quick: bool,
}

/// Median of `repeat` timings of `f` (after one untimed warm-up run).
pub fn median_seconds(repeat: usize, mut f: impl FnMut()) -> f64 {
    f();
    median(
        (0..repeat.max(1))
            .map(|_| {
                let t0 = Instant::now();
                f();
                t0.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

/// The median of a non-empty list (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `wavrad bench transform`: median seconds of the non-standard 2D
/// transform of an (n·M)² smooth matrix, the matrix copy subtracted.
pub fn transform(n: usize, basis: &Basis, repeat: usize) -> f64 {
    let size = n * basis.m();
    let base = Array2::from_shape_fn((size, size), |(i, j)| {
        1.0 / (1.0 + (i as f64 - j as f64).abs() / size as f64)
    });
    let secs = median_seconds(repeat, || {
        let mut m = base.clone();
        nonstandard_up(basis, CoeffKind::Dual, &mut m);
        std::hint::black_box(&m);
    });
    let clone = median_seconds(repeat, || {
        std::hint::black_box(base.clone());
    });
    (secs - clone).max(0.0)
}

/// `wavrad bench assembly`: median seconds of the dense Galerkin assembly of
/// the parallel-segments pair plus its transform.
pub fn assembly(n: usize, basis: &Basis, repeat: usize) -> anyhow::Result<f64> {
    let scene = Scene::from_json_str(PARALLEL_JSON, "flatland_scenes/parallel.json")?;
    let vis = Visibility::default();
    Ok(median_seconds(repeat, || {
        let pm = super::sparsity::pair_matrices(&scene, basis, 0, 1, n, &vis);
        std::hint::black_box(&pm);
    }))
}

/// A flatland refine + solve measurement.
#[derive(Debug, Clone, Copy)]
pub struct FlatlandBench {
    /// Median wall-clock seconds of the whole solve.
    pub seconds: f64,
    pub refine_seconds: f64,
    pub solve_seconds: f64,
    pub links: usize,
}

/// `wavrad bench refine|solve`: `repeat` solves of `scene`, the median one's
/// numbers, and its relative L1 error against `reference` (a dense M2
/// solution at `reference.1`), if given.
pub fn flatland(
    scene: &Scene,
    config: &Options,
    repeat: usize,
    reference: Option<(&crate::hierarchy::Solution<crate::hierarchy::Interval>, u8)>,
) -> anyhow::Result<(FlatlandBench, Option<f64>)> {
    let mut runs = Vec::new();
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        let r = solve_scene(scene, config, u128::MAX)?;
        runs.push((t.elapsed().as_secs_f64(), r));
    }
    runs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (secs, r) = &runs[runs.len() / 2];
    let err = reference.map(|(s, l)| scene_l1(scene, &r.solution, s, l.max(config.max_level)));
    Ok((
        FlatlandBench {
            seconds: *secs,
            refine_seconds: r.counters.refine_seconds,
            solve_seconds: r.counters.solve_seconds,
            links: r.counters.links as usize,
        },
        err,
    ))
}

pub fn fmt_eps(e: f64) -> String {
    crate::io::fmt_f64(e)
}

/// Runs every case: the sizes of the README's table, or reduced ones under
/// `quick`. `progress` hears the name of each case before it runs.
///
/// `office`: whether to time the office cases (refine + solve on every
/// thread and on one, and the render); `solved` is the office solve of this
/// run (seconds on every thread and the solve) if one was made already.
pub fn run_suite(
    quick: bool,
    office: bool,
    solved: Option<(f64, &HierarchicalSolve<crate::hierarchy::Square>)>,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<BenchSuite> {
    let full = !quick;
    let verdict = |ok: bool| full.then_some(ok);
    let mut rows = Vec::new();

    // The transform and the dense assembly.
    for (basis, n_full, n_quick, target) in
        [("haar", 2048, 512, Some(0.040)), ("m2", 1024, 256, None)]
    {
        let n = if quick { n_quick } else { n_full };
        progress(format!("transform {basis} n = {n}"));
        let b = Basis::from_name(basis)?;
        let repeat = if quick { 5 } else { 11 };
        let s = transform(n, &b, repeat);
        rows.push(BenchRow {
            name: "transform".into(),
            case: format!("non-standard 2D transform, ({n}·{})² matrix", b.m()),
            basis: basis.into(),
            n: Some(n),
            repeats: repeat,
            seconds: s,
            target: target.map(|t| format!("< {t:.3} s")).unwrap_or_default(),
            met: target.and_then(|t| verdict(s < t)),
            command: format!("wavrad bench transform --n {n} --basis {basis}"),
            ..BenchRow::default()
        });
    }
    let n = if quick { 256 } else { 1024 };
    progress(format!("assembly m2 n = {n}"));
    let repeat = if quick { 3 } else { 5 };
    let s = assembly(n, &Basis::from_name("m2")?, repeat)?;
    rows.push(BenchRow {
        name: "assembly".into(),
        case: format!("dense Galerkin assembly + transform, parallel segments, n = {n}"),
        basis: "m2".into(),
        n: Some(n),
        repeats: repeat,
        seconds: s,
        target: "< 2 s".into(),
        met: verdict(s < 2.0),
        command: format!("wavrad bench assembly --n {n} --basis m2"),
        ..BenchRow::default()
    });

    // Flatland: the closed room against a dense M2 reference.
    let scene = Scene::from_json_str(ROOM_JSON, "flatland_scenes/room.json")?;
    let ref_level: u8 = if quick { 8 } else { 10 };
    progress(format!(
        "dense M2 reference, n = {} per wall (untimed)",
        1u32 << ref_level
    ));
    let reference = reference_solution(&scene, ref_level);
    let repeat = if quick { 3 } else { 5 };
    struct Flat {
        basis: &'static str,
        level: u8,
        split: Split,
        max_err: Option<f64>,
        max_s: f64,
    }
    let big = if quick { 10 } else { 12 };
    for f in [
        Flat {
            basis: "haar",
            level: 7,
            split: Split::Larger,
            max_err: Some(2e-3),
            max_s: 0.2,
        },
        Flat {
            basis: "m2",
            level: 7,
            split: Split::Both,
            max_err: Some(2e-4),
            max_s: 0.2,
        },
        Flat {
            basis: "haar",
            level: big,
            split: Split::Both,
            max_err: None,
            max_s: 1.0,
        },
    ] {
        let eps = 1e-6;
        progress(format!("flatland room {} L = {}", f.basis, f.level));
        let mut c = Options::new(Basis::from_name(f.basis)?);
        c.eps = eps;
        c.max_level = f.level;
        c.split = f.split;
        let with_err = f.max_err.is_some();
        let (r, err) = flatland(
            &scene,
            &c,
            repeat,
            with_err.then_some((&reference, ref_level)),
        )?;
        let split = if f.split == Split::Larger {
            " --split larger"
        } else {
            ""
        };
        let (name, refarg) = if with_err {
            ("refine", format!(" --reference-level {ref_level}"))
        } else {
            ("solve", String::new())
        };
        let target = match f.max_err {
            Some(e) => format!("≤ {e:.0e} in < {} s", f.max_s),
            None => format!("< {} s", f.max_s),
        };
        let ok = r.seconds < f.max_s && f.max_err.is_none_or(|m| err.is_some_and(|e| e <= m));
        rows.push(BenchRow {
            name: name.into(),
            case: format!(
                "closed room, top-down refine {:.3} s + solve {:.3} s{}{}",
                r.refine_seconds,
                r.solve_seconds,
                if f.split == Split::Larger { ", split larger" } else { "" },
                if with_err {
                    format!(", error vs dense M2 n = {} per wall", 1u32 << ref_level)
                } else {
                    String::new()
                }
            ),
            basis: f.basis.into(),
            eps: Some(eps),
            max_level: Some(f.level),
            links: Some(r.links),
            repeats: repeat,
            seconds: r.seconds,
            relative_l1_error: err,
            target,
            // Reduced runs (and the n = 256 reference of `quick`) get no verdict.
            met: verdict(ok),
            command: format!(
                "wavrad bench {name} --scene flatland_scenes/room.json --basis {} --eps {}  --max-level {}{split}{refarg}",
                f.basis,
                fmt_eps(eps),
                f.level
            )
            .replace("  ", " "),
            ..BenchRow::default()
        });
    }

    // 3D: parallel with M2 and the cube with Haar (src/study/quad_bench.rs).
    let repeat = if quick { 1 } else { 3 };
    let (level, eps) = if quick {
        (3, 1e-5)
    } else {
        (5, quad_bench::PARALLEL_M2_EPS)
    };
    progress(format!("quad parallel-m2 L = {level}"));
    let mut runs: Vec<(f64, f64, f64)> = (0..repeat)
        .map(|_| quad_bench::parallel_m2(level, eps))
        .collect();
    runs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (s, e, fl) = runs[runs.len() / 2];
    rows.push(BenchRow {
        name: "quad".into(),
        case: format!(
            "3D parallel, refine + solve; error {:.2}× the floor",
            e / fl
        ),
        basis: "m2".into(),
        eps: Some(eps),
        max_level: Some(level),
        repeats: repeat,
        seconds: s,
        relative_l1_error: Some(e),
        floor_l1_error: Some(fl),
        target: "≤ 1.5× floor in < 0.3 s".into(),
        met: verdict(s < 0.3 && e <= 1.5 * fl),
        command: format!(
            "wavrad bench quad --case parallel-m2 --max-level {level} --eps {}",
            fmt_eps(eps)
        ),
        ..BenchRow::default()
    });
    let (level, eps) = if quick { (3, 1e-4) } else { (6, 1e-5) };
    progress(format!("quad cube-haar L = {level}"));
    let s = median(
        (0..repeat)
            .map(|_| quad_bench::cube_haar(level, eps))
            .collect(),
    );
    rows.push(BenchRow {
        name: "quad".into(),
        case: "3D cube, refine + solve".into(),
        basis: "haar".into(),
        eps: Some(eps),
        max_level: Some(level),
        repeats: repeat,
        seconds: s,
        target: "< 2 s".into(),
        met: verdict(s < 2.0),
        command: format!(
            "wavrad bench quad --case cube-haar --max-level {level} --eps {}",
            fmt_eps(eps)
        ),
        ..BenchRow::default()
    });

    if office {
        office_cases(quick, solved, &mut rows, progress)?;
    }
    Ok(BenchSuite {
        rows,
        threads: rayon::current_num_threads(),
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        quick,
    })
}

/// The office (Fig 14): refine + solve on every thread and on one, and the
/// render from the basis functions.
fn office_cases(
    quick: bool,
    solved: Option<(f64, &HierarchicalSolve<crate::hierarchy::Square>)>,
    rows: &mut Vec<BenchRow>,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<()> {
    let verdict = |ok: bool| (!quick).then_some(ok);
    let (level, eps) = office_size(quick);
    let m2 = Basis::from_name("m2")?;
    let threads = rayon::current_num_threads();
    let own;
    let (s_all, hs) = match solved {
        Some(x) => x,
        None => {
            progress(format!("office m2 L = {level}, {threads} threads"));
            own = office_solve(&m2, eps, level, None)?;
            (own.0, &own.1)
        }
    };
    let links = Some(hs.counters.links as usize);
    let bench_cmd = format!(
        "wavrad bench quad --case office-m2 --eps {} --max-level {level} --repeat 1",
        fmt_eps(eps)
    );
    rows.push(BenchRow {
        name: "office".into(),
        case: format!(
            "office refine {:.1} s + solve {:.1} s, {threads} threads",
            hs.counters.refine_seconds, hs.counters.solve_seconds
        ),
        basis: "m2".into(),
        eps: Some(eps),
        max_level: Some(level),
        links,
        repeats: 1,
        seconds: s_all,
        target: "< 6 s on 2 threads".into(),
        met: verdict(s_all < 6.0),
        command: bench_cmd.clone(),
        ..BenchRow::default()
    });
    progress(format!("office m2 L = {level}, 1 thread"));
    let (s_one, _) = office_solve(&m2, eps, level, Some(1))?;
    rows.push(BenchRow {
        name: "office".into(),
        case: format!(
            "office refine + solve, 1 thread: speed-up {:.2}× on {threads} threads",
            s_one / s_all
        ),
        basis: "m2".into(),
        eps: Some(eps),
        max_level: Some(level),
        links,
        repeats: 1,
        seconds: s_one,
        target: "speed-up ≥ 1.7× on 2 threads".into(),
        met: if threads == 2 {
            verdict(s_one / s_all >= 1.7)
        } else {
            None
        },
        command: format!("{bench_cmd} (prints both)"),
        ..BenchRow::default()
    });
    let (w, h, spp) = if quick { (400, 300, 4) } else { (800, 600, 4) };
    progress(format!("render office {w}×{h}, {spp} spp"));
    let scene = QuadScene::builtin("office")?;
    let repeat = 3;
    let s = render_seconds(&scene, &hs.channels, w, h, spp, repeat)?;
    rows.push(BenchRow {
        name: "render".into(),
        case: format!("office {w}×{h}, {spp} samples per pixel, from the basis functions"),
        basis: "m2".into(),
        eps: Some(eps),
        max_level: Some(level),
        links,
        repeats: repeat,
        seconds: s,
        target: "< 5 s".into(),
        met: verdict(s < 5.0),
        command: format!(
            "wavrad bench render --scene office --basis m2 --eps {} --max-level {level} --width {w} --height {h} --spp {spp}",
            fmt_eps(eps)
        ),
        ..BenchRow::default()
    });
    Ok(())
}

/// `wavrad bench render`: median seconds of rendering and tone mapping
/// `scene` (already solved) from its default camera.
pub fn render_seconds(
    scene: &QuadScene,
    channels: &[Solution<crate::hierarchy::Square>],
    width: usize,
    height: usize,
    spp: usize,
    repeat: usize,
) -> anyhow::Result<f64> {
    let tracer = Tracer::new(scene);
    let frame = default_camera(tracer.geoms(), tracer.bvh()).frame()?;
    let params = RenderParams {
        width,
        height,
        spp,
        seed: 0,
    };
    Ok(median_seconds(repeat, || {
        let img = render(&tracer, &frame, channels, &params);
        std::hint::black_box(tone::to_rgb8(&img, tone::auto_exposure(&img)));
    }))
}
