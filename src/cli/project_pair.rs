//! `wavrad flatland project-pair`: bottom-up against top-down on the matrix
//! of one segment pair (links and kept coefficients in the (s, t) square,
//! kernel error against retained coefficients).

use std::path::PathBuf;

use clap::Args as ClapArgs;
use wavrad::basis::Basis;
use wavrad::flatland::{dense_bytes, FlatlandWorld, Visibility};
use wavrad::hierarchy::World;
use wavrad::study::projection_figures::{write_projection_figures, ProjectionFigures};

use super::flatland_scene::{load_scene, parse_pair};
use super::progress::say;
use super::{
    commit, human_bytes, input_error, memory_budget, parse_basis, parse_nonneg, parse_pow2,
};
use wavrad::flatland::pipeline::MAX_LEVEL;

#[derive(Debug, ClapArgs)]
#[command(
    after_help = "Writes flatland_projection_panels.png/.csv, flatland_projection_error.png/.csv \
and flatland_projection_matched.csv. The defaults are the notebook's (the room's floor ← right wall \
is --pair 0,1); --quick takes the notebook's quick settings (n = 128, five eps).\n\n\
Example:\n  \
    wavrad flatland project-pair --scene flatland_scenes/room.json --pair 0,1 --n 256 --out out/project-pair"
)]
pub struct ProjectPairArgs {
    /// Flatland scene (JSON); it needs an emitter (top-down refines by brightness).
    #[arg(long)]
    pub scene: PathBuf,
    /// Receiver and source segment, 0-based.
    #[arg(long, default_value = "0,1")]
    pub pair: String,
    /// Elements per segment of the error study's matrix (a power of two ≥ 2);
    /// top-down runs at L = log₂ n. Default 256 (128 with --quick).
    #[arg(long, value_parser = parse_pow2)]
    pub n: Option<usize>,
    /// Bases of the error study, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "haar,m2,f2", value_parser = parse_basis)]
    pub bases: Vec<Basis>,
    /// Top-down eps sweep of the error study (default: the notebook's).
    #[arg(long, value_delimiter = ',', value_parser = parse_nonneg, allow_negative_numbers = true)]
    pub eps: Option<Vec<f64>>,
    /// Basis of the two panels.
    #[arg(long, default_value = "m2", value_parser = parse_basis)]
    pub panel_basis: Basis,
    /// Elements per segment of the two panels (a power of two ≥ 2).
    #[arg(long, default_value = "128", value_parser = parse_pow2)]
    pub panel_n: usize,
    /// Top-down eps of the two panels; bottom-up keeps as many coefficients.
    #[arg(long, default_value = "1e-4", value_parser = parse_nonneg, allow_negative_numbers = true)]
    pub panel_eps: f64,
    /// The notebook's quick settings.
    #[arg(long)]
    pub quick: bool,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: ProjectPairArgs) -> anyhow::Result<()> {
    let scene = load_scene(&a.scene)?;
    let pair = parse_pair(&a.pair, scene.segments.len())?;
    if !scene.has_emitter() {
        return Err(input_error(format!(
            "{}: no segment emits; top-down refinement has nothing to refine by",
            a.scene.display()
        )));
    }
    let (recv, src) = pair;
    let (rn, sn) = (&scene.segments[recv].name, &scene.segments[src].name);
    if scene.segments[recv].reflectance.max() == 0.0 {
        return Err(input_error(format!(
            "--pair {}: the receiver `{rn}` has reflectance 0, so its kernel ρ·G is zero",
            a.pair
        )));
    }
    let world = FlatlandWorld::new(scene.clone(), Visibility::default());
    if !world.can_interact(recv, src) {
        return Err(input_error(format!(
            "--pair {}: `{rn}` and `{sn}` do not face each other; their kernel is zero",
            a.pair
        )));
    }
    let mut cfg = ProjectionFigures::notebook(pair, a.quick);
    if let Some(n) = a.n {
        cfg.error_n = n;
    }
    if let Some(eps) = a.eps {
        if eps.is_empty() {
            return Err(input_error("--eps: expected at least one value"));
        }
        cfg.eps = eps;
    }
    cfg.bases = a.bases;
    if cfg.bases.is_empty() {
        return Err(input_error("--bases: expected at least one basis"));
    }
    cfg.panel_basis = a.panel_basis;
    cfg.panel_n = a.panel_n;
    cfg.panel_eps = a.panel_eps;
    let budget = memory_budget();
    for (opt, n, bases) in [
        ("--n", cfg.error_n, cfg.bases.clone()),
        ("--panel-n", cfg.panel_n, vec![cfg.panel_basis.clone()]),
    ] {
        if n < 2 {
            return Err(input_error(format!("{opt} {n}: expected at least 2")));
        }
        if n.trailing_zeros() > MAX_LEVEL as u32 {
            return Err(input_error(format!("{opt} {n}: too many levels")));
        }
        let m = bases.iter().map(Basis::m).max().unwrap_or(1);
        // K, its tableau, a thresholded copy, its reconstruction, the order.
        let need = 5 * dense_bytes(n, m);
        if need > budget {
            return Err(input_error(format!(
                "{opt} {n}: the study's {}×{} matrices need {}, more than the {} this machine allows",
                n * m,
                n * m,
                human_bytes(need),
                human_bytes(budget)
            )));
        }
    }
    let staged = super::stage(&a.out)?;
    let t0 = std::time::Instant::now();
    let s = write_projection_figures(staged.path(), &scene, &cfg, &mut |m| say(m))?;
    commit(staged)?;
    for (b, eps, links, n, td, bu) in s.matched() {
        say(format!(
            "{b} eps {eps:e}: {links} links = {n} coefficients: top-down {td:.3e}, bottom-up {bu:.3e}"
        ));
    }
    say(format!(
        "flatland project-pair: {rn} ← {sn}, {:.1} s -> {} (flatland_projection_panels.png/.csv, flatland_projection_error.png/.csv, flatland_projection_matched.csv)",
        t0.elapsed().as_secs_f64(),
        a.out.display()
    ));
    Ok(())
}
