//! The office (Fig 14): solved with M2 at its defaults, and rendered from
//! the basis functions; its figure for the notebook.

use std::path::Path;
use std::time::Instant;

use super::notebook::Entry;
use crate::basis::Basis;
use crate::defaults;
use crate::hierarchy::{project_kernel, HierarchicalSolve, Solution};
use crate::io::{fmt_f64, write_atomic, write_csv_atomic};
use crate::pipeline::LinkCap;
use crate::quad::{Options, QuadWorld, Scene as QuadScene};
use crate::render::{default_camera, render, tone, RenderParams, Tracer};

/// The office's refinement (level, eps): the office's defaults, or under
/// `quick` the coarse L = 1 and eps = 1e-3.
pub fn office_size(quick: bool) -> (u8, f64) {
    if quick {
        (1, 1e-3)
    } else {
        (defaults::OFFICE_MAX_LEVEL, defaults::OFFICE_EPS)
    }
}

/// The office (Fig 14) refined and solved with `basis` at `eps`, `level`, as
/// `wavrad render` solves it (with no link cap): seconds of refine + solve,
/// and the solve. `threads`: None runs on rayon's global pool, `Some(n)` on
/// a pool of `n` threads.
pub fn office_solve(
    basis: &Basis,
    eps: f64,
    level: u8,
    threads: Option<usize>,
) -> anyhow::Result<(f64, HierarchicalSolve<crate::hierarchy::Square>)> {
    let options = Options {
        eps,
        max_level: level,
        ..Options::new("office", basis.clone())
    };
    let world = QuadWorld::new(QuadScene::builtin("office")?, options.seed);
    let params = options.refine_params(LinkCap::Unlimited, world.scene.quads.len());
    let run = || {
        let t = Instant::now();
        let hs = project_kernel(&world, basis, &params, &options.solve_params());
        (t.elapsed().as_secs_f64(), hs)
    };
    Ok(match threads {
        None => run(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()?
            .install(run),
    })
}

/// A picture rendered from the basis functions.
pub struct Picture {
    pub png: Vec<u8>,
    /// The default camera of the scene, as `--camera` takes it.
    pub camera: String,
    /// The automatic exposure.
    pub exposure: f64,
    /// Seconds of ray casting, evaluation and tone mapping (no PNG encoding).
    pub seconds: f64,
}

/// Renders `scene` solved as `channels` from its default camera, as
/// `wavrad render` does with `--exposure auto` and seed 0.
pub fn render_png(
    scene: &QuadScene,
    channels: &[Solution<crate::hierarchy::Square>],
    width: usize,
    height: usize,
    spp: usize,
) -> anyhow::Result<Picture> {
    render_png_from(scene, channels, None, width, height, spp)
}

/// [`render_png`] from `camera` (None: the scene's default camera).
pub fn render_png_from(
    scene: &QuadScene,
    channels: &[Solution<crate::hierarchy::Square>],
    camera: Option<crate::render::Camera>,
    width: usize,
    height: usize,
    spp: usize,
) -> anyhow::Result<Picture> {
    let tracer = Tracer::new(scene);
    let camera = camera.unwrap_or_else(|| default_camera(tracer.geoms(), tracer.bvh()));
    let frame = camera.frame()?;
    let params = RenderParams {
        width,
        height,
        spp,
        seed: 0,
    };
    let t = Instant::now();
    let img = render(&tracer, &frame, channels, &params);
    let exposure = tone::auto_exposure(&img);
    let rgb8 = tone::to_rgb8(&img, exposure);
    let seconds = t.elapsed().as_secs_f64();
    Ok(Picture {
        png: tone::png_bytes(width, height, &rgb8)?,
        camera: camera.to_arg(),
        exposure,
        seconds,
    })
}

/// Fig 14: the office solved with M2 at the office's default eps and level
/// (a reduced level under `quick`), rendered from the basis functions at
/// 800×600 with 4 samples per pixel (400×300 under `quick`):
/// `fig14_office_m2.png` and its stats, `fig14_office_m2.csv`.
///
/// Returns the notebook entry, and the seconds of refine + solve and the
/// solve (the benchmarks time the render of it).
pub fn office_figure(
    out: &Path,
    quick: bool,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<(Entry, f64, HierarchicalSolve<crate::hierarchy::Square>)> {
    let (level, eps) = office_size(quick);
    let (w, h, spp) = if quick { (400, 300, 4) } else { (800, 600, 4) };
    progress(format!("M2, eps = {}, L = {level}", fmt_f64(eps)));
    let m2 = Basis::from_name("m2")?;
    let (seconds, hs) = office_solve(&m2, eps, level, None)?;
    let scene = QuadScene::builtin("office")?;
    progress(format!("rendering {w}×{h}, {spp} samples per pixel"));
    let pic = render_png(&scene, &hs.channels, w, h, spp)?;
    write_atomic(&out.join("fig14_office_m2.png"), &pic.png)?;
    let c = hs.counters;
    let stats: Vec<(&str, String)> = vec![
        ("scene", "office".into()),
        ("quads", scene.quads.len().to_string()),
        ("basis", "m2".into()),
        ("eps", fmt_f64(eps)),
        ("max_level", level.to_string()),
        ("links", c.links.to_string()),
        ("leaves", c.leaves.to_string()),
        ("kernel_evaluations", c.kernel_evaluations.to_string()),
        ("visibility_rays", c.visibility_rays.to_string()),
        ("iterations", c.iterations.to_string()),
        ("converged", hs.converged.to_string()),
        ("refine_seconds", format!("{:.3}", c.refine_seconds)),
        ("solve_seconds", format!("{:.3}", c.solve_seconds)),
        ("refine_solve_seconds", format!("{seconds:.3}")),
        ("width", w.to_string()),
        ("height", h.to_string()),
        ("spp", spp.to_string()),
        ("render_seconds", format!("{:.3}", pic.seconds)),
        ("exposure", fmt_f64(pic.exposure)),
        ("camera", pic.camera.clone()),
        ("threads", rayon::current_num_threads().to_string()),
        (
            "cores",
            std::thread::available_parallelism()
                .map_or(1, |n| n.get())
                .to_string(),
        ),
    ];
    write_csv_atomic(
        &out.join("fig14_office_m2.csv"),
        Some(&["key", "value"]),
        stats.iter().map(|(k, v)| vec![k.to_string(), v.clone()]),
    )?;
    let entry = Entry {
        image: "fig14_office_m2.png".into(),
        csv: vec!["fig14_office_m2.csv".into()],
        title: "Fig 14: the office, M2, rendered from the basis functions".into(),
        paper: "An architectural scene computed with the M2 basis and rendered directly from the basis \
                functions, with no post-processing (no Gouraud smoothing)."
            .into(),
        measured: format!(
            "{} quads; M2 at eps = {}, L = {level}: {} links, {} leaves, refine {:.1} s + solve {:.1} s{}; \
             rendered {w}×{h} with {spp} jittered samples per pixel in {:.2} s, automatic exposure {:.3}, \
             camera {}.",
            scene.quads.len(),
            fmt_f64(eps),
            c.links,
            c.leaves,
            c.refine_seconds,
            c.solve_seconds,
            if hs.converged { "" } else { " (not converged)" },
            pic.seconds,
            pic.exposure,
            pic.camera
        ),
        command: format!(
            "wavrad render --scene office --basis m2 --eps {} --max-level {level} --width {w} --height {h} --spp {spp} --out out/office"
        , fmt_f64(eps)),
    };
    Ok((entry, seconds, hs))
}
