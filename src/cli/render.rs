//! `wavrad render`: solve a quad scene ([`wavrad::quad::solve`]), then
//! ray-cast a picture of it evaluated from the basis functions (see
//! `wavrad::render`).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args as ClapArgs;
use wavrad::defaults;
use wavrad::io::write_atomic;
use wavrad::pipeline::{human_bytes, memory_budget};
use wavrad::quad::stats::{PlyStats, RenderStats};
use wavrad::quad::{Plan, Solved};
use wavrad::render::camera::Frame;
use wavrad::render::{self, ply, tone, Camera, Tracer};

use super::progress::{bar, say, RefineBar};
use super::quad_args::{warn_budget_cut, Defaults, QuadArgs, ViewArgs};
use super::{commit, input_error, parse_positive, stage};

/// Largest accepted `--width` and `--height`.
pub const MAX_SIDE: usize = 16384;
/// Largest accepted `--spp`.
pub const MAX_SPP: usize = 4096;
/// Bytes held per pixel while rendering: linear RGB (3 f64), the exposure
/// mask, 8-bit RGB and the PNG's worst case.
const BYTES_PER_PIXEL: u128 = 24 + 1 + 3 + 4;

/// `--eps` of `render` and `bench render`: the defaults per scene.
pub fn eps_help() -> String {
    format!(
        "Refinement threshold; 0 links every pair at the finest level (default: {:e} for the office, {:e} otherwise)",
        defaults::OFFICE_EPS,
        defaults::EPS
    )
}

/// `--max-level` of `render` and `bench render`: the defaults per scene.
pub fn level_help() -> String {
    format!(
        "Finest level L, elements of parameter size h = 2^-L (default: {} for the office, {} otherwise)",
        defaults::OFFICE_MAX_LEVEL,
        defaults::QUAD_MAX_LEVEL
    )
}

#[derive(Debug, ClapArgs)]
#[command(
    mut_arg("eps", |a| a.help(eps_help())),
    mut_arg("max_level", |a| a.help(level_help())),
    mut_arg("seed", |a| a.help("Seed of the visibility rays and of the pixel jitter")),
    after_help = "Examples:\n  \
    wavrad render --scene cube --basis m2 --eps 1e-4 --max-level 4 --out out/cube\n  \
    wavrad render --scene office --basis m2 --out out/office --export-ply out/office.ply\n  \
    wavrad render --scene cube --basis haar --camera 0.1,0.1,0.5,0.9,0.9,0.4,0,0,1,70 --out out/c\n\n\
    Writes DIR/render.png and DIR/stats.json. --camera is eye, target, up (z is up in the\n\
    built-in scenes) and the vertical field of view in degrees. Without it, a room is seen\n\
    from one corner at eye height across the room, an open scene from outside its\n\
    bounding box. --exposure auto maps the 95th percentile of the luminance of the lit\n\
    (non-emitting) surfaces to 0.6 before the sRGB gamma; lights come out white.\n\
    Default --eps and --max-level: 5e-5 and 3 for the office (its documented defaults),\n\
    1e-4 and 4 otherwise."
)]
pub struct Args {
    #[command(flatten)]
    pub quad: QuadArgs,
    #[command(flatten)]
    pub view: ViewArgs,
    /// Exposure (a factor > 0 on the radiosity) or `auto`.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub exposure: String,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the leaf mesh with per-vertex colours as (binary) PLY.
    #[arg(long)]
    pub export_ply: Option<PathBuf>,
}

/// Checks `--width`, `--height` and `--spp` (one-line errors).
pub fn image_size(view: &ViewArgs) -> anyhow::Result<()> {
    let (width, height, spp) = (view.width, view.height, view.spp);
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

/// The checked solve of `render` and `bench render` (one-line errors; the
/// scene's own eps and L where `--eps` and `--max-level` are not given).
pub fn plan(quad: &QuadArgs) -> anyhow::Result<Plan> {
    let options = quad.options(Defaults::PerScene)?;
    if options.max_links == Some(0) {
        return Err(input_error("--max-links 0: expected at least 1"));
    }
    let scene = quad.load_scene()?;
    quad.plan(&scene, &options)
}

/// Refine and solve with a progress bar, and a warning when a cap cut it.
pub fn solve(plan: Plan) -> Solved {
    let given = plan.options.max_links;
    let bar = RefineBar::new();
    let solved = plan.run_observed(&bar);
    bar.finish();
    if let Some(links) = solved.budget_cut() {
        warn_budget_cut(given, solved.link_cap, links);
    }
    solved
}

/// `--camera`, if given (one-line error).
pub fn parse_camera(s: Option<&str>) -> anyhow::Result<Option<Camera>> {
    s.map(Camera::parse)
        .transpose()
        .map_err(|e| input_error(format!("--camera: {e}")))
}

/// The camera of `--camera`, or the scene's default view, and its frame.
pub fn view_frame(camera: Option<Camera>, tracer: &Tracer) -> anyhow::Result<(Camera, Frame)> {
    let camera = camera.unwrap_or_else(|| render::default_camera(tracer.geoms(), tracer.bvh()));
    let frame = camera
        .frame()
        .map_err(|e| input_error(format!("--camera: {e}")))?;
    Ok((camera, frame))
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
    let plan = plan(&a.quad)?;
    image_size(&a.view)?;
    let camera = parse_camera(a.view.camera.as_deref())?;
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

    let solved = solve(plan);
    let (hs, o) = (&solved.result, &solved.options);
    let c = hs.counters;
    if !hs.converged {
        return Err(super::not_converged(o.tol, c.iterations, c.residual));
    }
    let tracer = Tracer::new(&solved.world.scene);
    let (camera, frame) = view_frame(camera, &tracer)?;
    let params = a.view.render_params(o.seed);
    let t0 = Instant::now();
    let rows = bar(params.height as u64, "render rows");
    let img = render::render_observed(&tracer, &frame, &hs.channels, &params, &|| rows.inc(1));
    rows.finish_and_clear();
    let x = exposure.unwrap_or_else(|| tone::auto_exposure(&img));
    let rgb8 = tone::to_rgb8(&img, x);
    let render_seconds = t0.elapsed().as_secs_f64();
    let png = tone::png_bytes(params.width, params.height, &rgb8)?;
    write_atomic(&out.join("render.png"), &png)?;
    let png_path = a.out.join("render.png");

    let mut stats = RenderStats {
        // The receiver's error where the scene has an exact solution, as
        // `wavrad solve` reports it by default (the 251² grid).
        solve: wavrad::quad::Stats {
            floor_l1_error: None,
            ..solved.stats.clone()
        },
        width: params.width,
        height: params.height,
        spp: params.spp,
        camera: camera.to_arg(),
        exposure: x,
        exposure_mode: if exposure.is_some() { "given" } else { "auto" },
        render_seconds,
        ply: None,
    };
    if let Some(p) = &a.export_ply {
        let cells = ply::default_cells(o.basis.m());
        let (nv, nf) = ply::mesh_size(&hs.channels, cells);
        let comment = format!(
            "wavrad leaf mesh: scene {}, basis {}, eps {}, max level {}, exposure {}",
            o.name,
            o.basis.name(),
            o.eps,
            o.max_level,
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
        stats.ply = Some(PlyStats {
            path: p.display().to_string(),
            vertices: nv,
            faces: nf,
            cells_per_leaf: cells,
        });
    }
    write_atomic(&out.join("stats.json"), stats.to_json().as_bytes())?;
    commit(staged).map_err(|e| match &a.export_ply {
        Some(p) => input_error(format!("{e:#} (the PLY {} was written)", p.display())),
        None => e,
    })?;
    let solve_seconds = c.refine_seconds + c.solve_seconds;
    say(format!(
        "render: {} links{}, solve {solve_seconds:.3} s, render {render_seconds:.3} s -> {}{}",
        c.links,
        stats
            .solve
            .grid_l1_error
            .map(|e| format!(", relative L1 error {e:.3e} (251² grid)"))
            .unwrap_or_default(),
        png_path.display(),
        a.export_ply
            .as_ref()
            .map(|p| format!(", {}", p.display()))
            .unwrap_or_default(),
    ));
    Ok(())
}
