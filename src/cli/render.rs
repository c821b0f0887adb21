//! `wavrad render`: solve a quad scene, then ray-cast a picture of it
//! evaluated from the basis functions (see `wavrad::render`), and the
//! `render` case of `wavrad bench`.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args as ClapArgs;
use wavrad::basis::Basis;
use wavrad::hierarchy::{
    project_kernel_observed, HierarchicalSolve, RefineParams, SolveParams, Square,
};
use wavrad::io::write_atomic;
use wavrad::quad::analytic::{exact_receiver, relative_l1_error};
use wavrad::quad::office::{OFFICE_DEFAULT_EPS, OFFICE_DEFAULT_LEVEL};
use wavrad::quad::{QuadWorld, Scene};
use wavrad::render::{self, ply, tone, Camera, RenderParams, Tracer};

use super::progress::{bar, say, RefineBar};
use super::solve::MAX_LEVEL;
use super::{
    commit, human_bytes, input_error, memory_budget, parse_basis, parse_nonneg, parse_positive,
    stage,
};

/// Largest accepted `--width` and `--height`.
pub const MAX_SIDE: usize = 16384;
/// Largest accepted `--spp`.
pub const MAX_SPP: usize = 4096;
/// Bytes held per pixel while rendering: linear RGB (3 f64), the exposure
/// mask, 8-bit RGB and the PNG's worst case.
const BYTES_PER_PIXEL: u128 = 24 + 1 + 3 + 4;
/// Default eps and L: the office's documented settings, else `wavrad solve`'s.
const DEFAULT_EPS: f64 = 1e-4;
const DEFAULT_LEVEL: u8 = 4;

#[derive(Debug, ClapArgs)]
#[command(after_help = "Examples:\n  \
    wavrad render --scene cube --basis m2 --eps 1e-4 --max-level 4 --out out/cube\n  \
    wavrad render --scene office --basis m2 --out out/office --export-ply out/office.ply\n  \
    wavrad render --scene cube --basis haar --camera 0.1,0.1,0.5,0.9,0.9,0.4,0,0,1,70 --out out/c\n\n\
    Writes DIR/render.png and DIR/stats.json. --camera is eye, target, up (z is up in the\n\
    built-in scenes) and the vertical field of view in degrees. Without it, a room is seen\n\
    from one corner at eye height across the room, an open scene from outside its\n\
    bounding box. --exposure auto maps the 95th percentile of the luminance of the lit\n\
    (non-emitting) surfaces to 0.6 before the sRGB gamma; lights come out white.\n\
    Default --eps and --max-level: 5e-5 and 3 for the office (its documented defaults),\n\
    1e-4 and 4 otherwise.")]
pub struct Args {
    /// Built-in scene (parallel, perpendicular, cube, office) or a scene file (.json or .obj).
    #[arg(long)]
    pub scene: String,
    /// Basis: haar (= m1 = f1), m2, m3, m4, f2, f3.
    #[arg(long)]
    pub basis: String,
    /// Refinement threshold; 0 links every pair at the finest level
    /// (default: 5e-5 for the office, 1e-4 otherwise).
    #[arg(long, allow_hyphen_values = true)]
    pub eps: Option<String>,
    /// Finest level L, elements of parameter size h = 2^-L (default: 3 for
    /// the office, 4 otherwise).
    #[arg(long)]
    pub max_level: Option<u8>,
    /// Relative tolerance of the iterative solver.
    #[arg(long, default_value = "1e-6", allow_hyphen_values = true)]
    pub tol: String,
    /// Cap on the links (memory): refinement stops cleanly, with a warning.
    #[arg(long)]
    pub max_links: Option<usize>,
    /// Camera ex,ey,ez,tx,ty,tz,ux,uy,uz,fov (fov vertical, degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 800)]
    pub width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    pub height: usize,
    /// Jittered samples per pixel (stratified when a perfect square).
    #[arg(long, default_value_t = 4)]
    pub spp: usize,
    /// Exposure (a factor > 0 on the radiosity) or `auto`.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub exposure: String,
    /// Seed of the visibility rays and of the pixel jitter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the leaf mesh with per-vertex colours as (binary) PLY.
    #[arg(long)]
    pub export_ply: Option<PathBuf>,
}

/// Checks `--width`, `--height` and `--spp` (one-line errors).
pub fn image_size(width: usize, height: usize, spp: usize) -> anyhow::Result<()> {
    for (name, v) in [("--width", width), ("--height", height)] {
        if v == 0 || v > MAX_SIDE {
            return Err(input_error(format!("{name} {v}: expected 1..={MAX_SIDE}")));
        }
    }
    if spp == 0 || spp > MAX_SPP {
        return Err(input_error(format!("--spp {spp}: expected 1..={MAX_SPP}")));
    }
    let need = width as u128 * height as u128 * BYTES_PER_PIXEL;
    let budget = memory_budget();
    if need > budget {
        return Err(input_error(format!(
            "--width {width} --height {height}: the image needs {}, more than the {} this machine allows",
            human_bytes(need),
            human_bytes(budget)
        )));
    }
    Ok(())
}

/// A validated solve of a scene, shared by `render` and `bench render`.
pub struct Setup {
    pub scene: Scene,
    pub basis: Basis,
    /// `max_links` is the cap in force: `--max-links` or the memory's.
    pub params: RefineParams,
    pub solve_params: SolveParams,
    /// `--max-links` as given.
    pub max_links_given: Option<usize>,
}

/// Validates the solve options as `wavrad solve` does (one-line errors);
/// `eps` and `max_level` default per scene (see `Args`).
pub fn setup(
    scene_arg: &str,
    basis: &str,
    eps: Option<&str>,
    max_level: Option<u8>,
    tol: &str,
    max_links: Option<usize>,
) -> anyhow::Result<Setup> {
    let basis = parse_basis(basis).map_err(|e| input_error(format!("--basis: {e}")))?;
    let office = scene_arg == "office";
    let eps = match eps {
        Some(e) => parse_nonneg(e).map_err(|e| input_error(format!("--eps: {e}")))?,
        None if office => OFFICE_DEFAULT_EPS,
        None => DEFAULT_EPS,
    };
    let max_level = max_level.unwrap_or(if office {
        OFFICE_DEFAULT_LEVEL
    } else {
        DEFAULT_LEVEL
    });
    let tol = parse_positive(tol).map_err(|e| input_error(format!("--tol: {e}")))?;
    if max_links == Some(0) {
        return Err(input_error("--max-links 0: expected at least 1"));
    }
    let scene =
        Scene::by_name_or_path(scene_arg).map_err(|e| input_error(format!("--scene: {e}")))?;
    super::refuse_lossless(scene_arg, scene.lossless_enclosure())?;
    if max_level > MAX_LEVEL {
        return Err(input_error(format!(
            "--max-level {max_level}: at most {MAX_LEVEL} is supported"
        )));
    }
    let given = max_links;
    let max_links = super::solve::link_cap(scene.quads.len(), max_level, &basis, eps, given)?;
    Ok(Setup {
        scene,
        basis,
        params: RefineParams {
            max_links,
            ..RefineParams::new(eps, max_level)
        },
        max_links_given: given,
        solve_params: SolveParams {
            tol,
            ..SolveParams::default()
        },
    })
}

impl Setup {
    /// Refine and solve, with a progress bar and a warning when `--max-links` cut it.
    pub fn solve(&self, seed: u64) -> HierarchicalSolve<Square> {
        let world = QuadWorld::new(self.scene.clone(), seed);
        let bar = RefineBar::new();
        let hs =
            project_kernel_observed(&world, &self.basis, &self.params, &self.solve_params, &bar);
        bar.finish();
        if hs.budget_cut {
            super::solve::warn_budget_cut(
                self.max_links_given,
                self.params.max_links.unwrap_or(0),
                hs.links.len(),
            );
        }
        hs
    }
}

/// `--camera`, if given (one-line error).
fn parse_camera(s: Option<&str>) -> anyhow::Result<Option<Camera>> {
    s.map(Camera::parse)
        .transpose()
        .map_err(|e| input_error(format!("--camera: {e}")))
}

/// `--exposure`: `auto` (None) or a finite factor > 0.
fn parse_exposure(s: &str) -> anyhow::Result<Option<f64>> {
    if s == "auto" {
        return Ok(None);
    }
    parse_positive(s)
        .map(Some)
        .map_err(|e| input_error(format!("--exposure: {e} (or `auto`)")))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    // Everything is validated before the output directory is created.
    let setup = setup(
        &a.scene,
        &a.basis,
        a.eps.as_deref(),
        a.max_level,
        &a.tol,
        a.max_links,
    )?;
    image_size(a.width, a.height, a.spp)?;
    let camera = parse_camera(a.camera.as_deref())?;
    let exposure = parse_exposure(&a.exposure)?;
    if let Some(p) = &a.export_ply {
        if p.file_name().is_none() || p.is_dir() {
            return Err(input_error(format!(
                "--export-ply {}: expected a file path",
                p.display()
            )));
        }
    }
    let staged = stage(&a.out)?;
    let out = staged.path().to_path_buf();

    let hs = setup.solve(a.seed);
    let c = hs.counters;
    if !hs.converged {
        return Err(super::not_converged(
            setup.solve_params.tol,
            c.iterations,
            c.residual,
        ));
    }
    let tracer = Tracer::new(&setup.scene);
    let camera = camera.unwrap_or_else(|| render::default_camera(tracer.geoms(), tracer.bvh()));
    let frame = camera
        .frame()
        .map_err(|e| input_error(format!("--camera: {e}")))?;
    let params = RenderParams {
        width: a.width,
        height: a.height,
        spp: a.spp,
        seed: a.seed,
    };
    let t0 = Instant::now();
    let rows = bar(a.height as u64, "render rows");
    let img = render::render_observed(&tracer, &frame, &hs.channels, &params, &|| rows.inc(1));
    rows.finish_and_clear();
    let x = exposure.unwrap_or_else(|| tone::auto_exposure(&img));
    let rgb8 = tone::to_rgb8(&img, x);
    let render_seconds = t0.elapsed().as_secs_f64();
    let png = tone::png_bytes(a.width, a.height, &rgb8)?;
    write_atomic(&out.join("render.png"), &png)?;
    let png_path = a.out.join("render.png");

    let mut stats = super::solve::solve_stats(
        &a.scene,
        &setup.basis,
        &setup.params,
        setup.solve_params.tol,
        a.seed,
        &hs,
    );
    let view = serde_json::json!({
        "width": a.width,
        "height": a.height,
        "spp": a.spp,
        "camera": camera.to_arg(),
        "exposure": x,
        "exposure_mode": if exposure.is_some() { "given" } else { "auto" },
        "render_seconds": render_seconds,
    });
    if let (Some(obj), serde_json::Value::Object(view)) = (stats.as_object_mut(), view) {
        obj.extend(view);
    }
    // The receiver's error where the scene has an exact solution, as in `wavrad solve`.
    let error = exact_receiver(&a.scene, &setup.scene)
        .map(|exact| relative_l1_error(|u| hs.solution.eval(0, u), &exact, setup.params.max_level));
    if let Some(e) = error {
        stats["relative_l1_error"] = serde_json::json!(e);
    }
    if let Some(p) = &a.export_ply {
        let cells = ply::default_cells(setup.basis.m());
        let (nv, nf) = ply::mesh_size(&hs.channels, cells);
        let comment = format!(
            "wavrad leaf mesh: scene {}, basis {}, eps {}, max level {}, exposure {}",
            a.scene,
            setup.basis.name(),
            setup.params.eps,
            setup.params.max_level,
            x
        );
        write_atomic(
            &staged.redirect(p),
            &ply::ply_bytes(tracer.geoms(), &hs.channels, x, cells, &comment),
        )
        .map_err(|e| {
            input_error(format!(
                "--export-ply {}: {e}; nothing was written",
                p.display()
            ))
        })?;
        stats["ply"] = serde_json::json!({
            "path": p.display().to_string(),
            "vertices": nv,
            "faces": nf,
            "cells_per_leaf": cells,
        });
    }
    let text = serde_json::to_string_pretty(&stats)? + "\n";
    write_atomic(&out.join("stats.json"), text.as_bytes())?;
    commit(staged).map_err(|e| match &a.export_ply {
        Some(p) => input_error(format!("{e:#} (the PLY {} was written)", p.display())),
        None => e,
    })?;
    let solve_seconds = c.refine_seconds + c.solve_seconds;
    say(format!(
        "render: {} links{}, solve {solve_seconds:.3} s, render {render_seconds:.3} s -> {}{}",
        c.links,
        error
            .map(|e| format!(", relative L1 error {e:.3e}"))
            .unwrap_or_default(),
        png_path.display(),
        a.export_ply
            .as_ref()
            .map(|p| format!(", {}", p.display()))
            .unwrap_or_default(),
    ));
    Ok(())
}

#[derive(Debug, ClapArgs)]
#[command(after_help = "Examples:\n  \
    wavrad bench render --scene cube --width 800 --height 600 --spp 4\n  \
    wavrad bench render --scene office --basis m2 --eps 5e-5 --max-level 3 --width 800 --height 600 --spp 4")]
pub struct BenchArgs {
    /// Built-in scene (parallel, perpendicular, cube, office) or a scene file (.json or .obj).
    #[arg(long)]
    pub scene: String,
    /// Basis of the (untimed) solve: haar (= m1 = f1), m2, m3, m4, f2, f3.
    #[arg(long, default_value = "m2")]
    pub basis: String,
    /// Refinement threshold of the solve (default as for `wavrad render`).
    #[arg(long, allow_hyphen_values = true)]
    pub eps: Option<String>,
    /// Finest level L of the solve (default as for `wavrad render`).
    #[arg(long)]
    pub max_level: Option<u8>,
    /// Relative tolerance of the iterative solver.
    #[arg(long, default_value = "1e-6", allow_hyphen_values = true)]
    pub tol: String,
    /// Cap on the links of the solve (memory).
    #[arg(long)]
    pub max_links: Option<usize>,
    /// Camera as for `wavrad render` (default: the scene's default view).
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 800)]
    pub width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    pub height: usize,
    /// Jittered samples per pixel (stratified when a perfect square).
    #[arg(long, default_value_t = 4)]
    pub spp: usize,
    /// Seed of the visibility rays and of the pixel jitter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
}

/// CPU seconds (user + system, all threads) this process has used so far,
/// from Linux's /proc/self/stat (clock ticks of 1/100 s), if known.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name may hold spaces; fields restart after its ')'.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// `wavrad bench render`: the solve once, untimed; then the median
/// wall-clock seconds of ray casting, radiosity evaluation and tone mapping
/// (no PNG, no I/O), and the CPU seconds per repetition (all threads; on a
/// shared machine this is the steadier number).
pub fn bench(a: BenchArgs) -> anyhow::Result<()> {
    let setup = setup(
        &a.scene,
        &a.basis,
        a.eps.as_deref(),
        a.max_level,
        &a.tol,
        a.max_links,
    )?;
    image_size(a.width, a.height, a.spp)?;
    let camera = parse_camera(a.camera.as_deref())?;
    let hs = setup.solve(a.seed);
    let tracer = Tracer::new(&setup.scene);
    let camera = camera.unwrap_or_else(|| render::default_camera(tracer.geoms(), tracer.bvh()));
    let frame = camera
        .frame()
        .map_err(|e| input_error(format!("--camera: {e}")))?;
    let params = RenderParams {
        width: a.width,
        height: a.height,
        spp: a.spp,
        seed: a.seed,
    };
    let cpu0 = process_cpu_seconds();
    let secs = wavrad::study::bench_suite::median_seconds(a.repeat, || {
        let img = render::render(&tracer, &frame, &hs.channels, &params);
        let rgb8 = tone::to_rgb8(&img, tone::auto_exposure(&img));
        std::hint::black_box(rgb8);
    });
    // median_seconds runs one warm-up and `repeat` timed runs.
    let runs = a.repeat.max(1) + 1;
    let cpu = match (cpu0, process_cpu_seconds()) {
        (Some(t0), Some(t1)) => format!("{:.2}", (t1 - t0) / runs as f64),
        _ => String::new(),
    };
    println!(
        "name,scene,basis,eps,max_level,quads,links,width,height,spp,threads,cpu_seconds,seconds"
    );
    println!(
        "render,{},{},{},{},{},{},{},{},{},{},{cpu},{secs:.6}",
        a.scene,
        setup.basis.name(),
        wavrad::io::fmt_f64(setup.params.eps),
        setup.params.max_level,
        setup.scene.quads.len(),
        hs.counters.links,
        a.width,
        a.height,
        a.spp,
        rayon::current_num_threads()
    );
    Ok(())
}
