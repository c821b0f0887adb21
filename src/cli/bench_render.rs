//! `wavrad bench render`: the render phase of `wavrad render` alone.

use clap::Args as ClapArgs;
use wavrad::render::{self, tone, Tracer};

use super::quad_args::{QuadArgs, ViewArgs};
use super::render::{eps_help, image_size, level_help, parse_camera, plan, solve, view_frame};

#[derive(Debug, ClapArgs)]
#[command(
    mut_arg("basis", |a| a
        .default_value("m2")
        .required(false)
        .help("Basis of the (untimed) solve: haar (= m1 = f1), m2, m3, m4, f2, f3")),
    mut_arg("eps", |a| a.help(eps_help())),
    mut_arg("max_level", |a| a.help(level_help())),
    mut_arg("seed", |a| a.help("Seed of the visibility rays and of the pixel jitter")),
    mut_arg("camera", |a| a.help("Camera as for `wavrad render` (default: the scene's default view)")),
    after_help = "Examples:\n  \
    wavrad bench render --scene cube --width 800 --height 600 --spp 4\n  \
    wavrad bench render --scene office --basis m2 --eps 5e-5 --max-level 3 --width 800 --height 600 --spp 4"
)]
pub struct BenchArgs {
    #[command(flatten)]
    pub quad: QuadArgs,
    #[command(flatten)]
    pub view: ViewArgs,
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
    let plan = plan(&a.quad)?;
    image_size(&a.view)?;
    let camera = parse_camera(a.view.camera.as_deref())?;
    let solved = solve(plan);
    let o = &solved.options;
    let tracer = Tracer::new(&solved.world.scene);
    let (_, frame) = view_frame(camera, &tracer)?;
    let params = a.view.render_params(o.seed);
    let channels = &solved.result.channels;
    let cpu0 = process_cpu_seconds();
    let secs = wavrad::study::bench_suite::median_seconds(a.repeat, || {
        let img = render::render(&tracer, &frame, channels, &params);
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
        o.name,
        o.basis.name(),
        wavrad::io::fmt_f64(o.eps),
        o.max_level,
        solved.world.scene.quads.len(),
        solved.result.counters.links,
        params.width,
        params.height,
        params.spp,
        rayon::current_num_threads()
    );
    Ok(())
}
