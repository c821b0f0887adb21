//! The options of a 3D solve, shared by `solve`, `render` and `bench
//! render`, and their conversion into [`wavrad::quad::Options`]; the
//! command line's wording of the library's refusals.

use std::sync::LazyLock;

use clap::Args as ClapArgs;
use wavrad::defaults;
use wavrad::hierarchy::ClusterMode;
use wavrad::pipeline::{human_bytes, LinkCap};
use wavrad::quad::pipeline::{MAX_LEVEL, MAX_SAMPLES, MAX_SAMPLE_ROWS, SAMPLE_ROW_BYTES};
use wavrad::quad::{Options, Plan, Scene, SolveError};

use super::flatland_solve::OracleArg;
use super::progress::{say, warn};
use super::{input_error, parse_basis, parse_nonneg, parse_positive, TOL_TEXT};

/// `--max-level` as `wavrad solve` shows its default.
pub static LEVEL_TEXT: LazyLock<String> = LazyLock::new(|| defaults::QUAD_MAX_LEVEL.to_string());

/// The options of one 3D solve.
#[derive(Debug, Clone, ClapArgs)]
pub struct QuadArgs {
    /// Built-in scene (parallel, perpendicular, cube, office) or a scene file (.json, .obj or .mgf).
    #[arg(long)]
    pub scene: String,
    #[arg(long, help = super::basis_help())]
    pub basis: String,
    /// Refinement threshold; 0 links every pair at the finest level (the full matrix).
    #[arg(long, allow_hyphen_values = true)]
    pub eps: Option<String>,
    /// Finest level L (elements of parameter size h = 2^-L), or `auto`: no
    /// preset depth, as deep as the oracle asks down to --min-element-area
    /// (needs eps > 0).
    #[arg(long, value_parser = parse_level_arg)]
    pub max_level: Option<LevelArg>,
    /// With --max-level auto: the smallest element, as a fraction of the
    /// scene's total area [default: 1e-6].
    #[arg(long)]
    pub min_element_area: Option<String>,
    /// Relative tolerance of the iterative solver.
    #[arg(long, default_value = TOL_TEXT.as_str(), allow_hyphen_values = true)]
    pub tol: String,
    /// Cap on the links (memory): refinement stops cleanly, with a warning.
    #[arg(long)]
    pub max_links: Option<usize>,
    /// Seed of the visibility rays.
    #[arg(long, default_value_t = defaults::SEED)]
    pub seed: u64,
    /// The smoothness test: kernel (the paper's §7.3: the kernel's misfit
    /// weighted by max|B| of the source), transfer (the same samples aimed
    /// at the receiver's error: the misfit of what the source's level sends,
    /// plus the kernel misfit weighted by the source's variation) or
    /// geometric (size over distance, as in HR).
    #[arg(long, value_enum, default_value_t = OracleArg::Kernel)]
    pub oracle: OracleArg,
    /// Cluster the surfaces: on, off (every surface pair is a root pair, as
    /// before clustering) or auto (on for scenes of more than 64 surfaces).
    #[arg(long, value_enum, default_value_t = ClustersArg::Auto)]
    pub clusters: ClustersArg,
}

/// `--clusters`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ClustersArg {
    On,
    Off,
    Auto,
}

impl From<ClustersArg> for ClusterMode {
    fn from(a: ClustersArg) -> ClusterMode {
        match a {
            ClustersArg::On => ClusterMode::On,
            ClustersArg::Off => ClusterMode::Off,
            ClustersArg::Auto => ClusterMode::Auto,
        }
    }
}

/// `--max-level`: a level or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LevelArg {
    Fixed(u8),
    Auto,
}

fn parse_level_arg(s: &str) -> Result<LevelArg, String> {
    if s == "auto" {
        return Ok(LevelArg::Auto);
    }
    s.parse::<u8>()
        .map(LevelArg::Fixed)
        .map_err(|_| format!("`{s}`: expected a level 0..={MAX_LEVEL} or `auto`"))
}

/// Where an omitted `--eps` and `--max-level` come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defaults {
    /// [`defaults::EPS`] and [`defaults::QUAD_MAX_LEVEL`] for every scene
    /// (`wavrad solve`).
    Fixed,
    /// The scene's own where it has them, the office's (`wavrad render`).
    PerScene,
}

impl QuadArgs {
    /// The library options (the scene is not read yet): one-line errors
    /// naming `--basis`, `--eps` or `--tol`.
    pub fn options(&self, defaults: Defaults) -> anyhow::Result<Options> {
        let basis = parse_basis(&self.basis).map_err(|e| input_error(format!("--basis: {e}")))?;
        let mut o = match defaults {
            Defaults::Fixed => Options::new(self.scene.clone(), basis),
            Defaults::PerScene => Options::for_scene(self.scene.clone(), basis),
        };
        if let Some(eps) = &self.eps {
            o.eps = parse_nonneg(eps).map_err(|e| input_error(format!("--eps: {e}")))?;
        }
        match self.max_level {
            Some(LevelArg::Fixed(level)) => o.max_level = level,
            Some(LevelArg::Auto) => {
                let area = match &self.min_element_area {
                    Some(t) => parse_positive(t)
                        .map_err(|e| input_error(format!("--min-element-area: {e}")))?,
                    None => defaults::MIN_ELEMENT_AREA,
                };
                o.min_element_area = Some(area);
            }
            None => {}
        }
        if self.min_element_area.is_some() && o.min_element_area.is_none() {
            return Err(input_error(
                "--min-element-area: only with --max-level auto".to_string(),
            ));
        }
        o.tol = parse_positive(&self.tol).map_err(|e| input_error(format!("--tol: {e}")))?;
        o.seed = self.seed;
        o.max_links = self.max_links;
        o.oracle = self.oracle.into();
        o.clusters = self.clusters.into();
        Ok(o)
    }

    /// The scene of `--scene` (a one-line error naming it).
    pub fn load_scene(&self) -> anyhow::Result<Scene> {
        Scene::by_name_or_path(&self.scene).map_err(|e| input_error(format!("--scene: {e}")))
    }

    /// The checked solve: a refusal in one line naming its option, and the
    /// note when memory caps the links.
    pub fn plan(&self, scene: &Scene, options: &Options) -> anyhow::Result<Plan> {
        let plan = Plan::new(scene, options).map_err(|e| refusal(&self.scene, e))?;
        if let LinkCap::Memory(cap) = plan.link_cap {
            say(format!(
                "note: the full matrix at --max-level {} would not fit in memory; \
                 refinement stops at {cap} links if it gets there (--max-links sets the cap)",
                plan.options.max_level
            ));
        }
        Ok(plan)
    }
}

/// A refusal of [`Plan::new`] in the command line's words.
pub fn refusal(scene: &str, e: SolveError) -> anyhow::Error {
    input_error(match e {
        SolveError::Lossless(l) => format!("--scene {scene}: {l}"),
        SolveError::LevelTooDeep { level } => {
            format!("--max-level {level}: at most {MAX_LEVEL} is supported")
        }
        SolveError::AutoLevelNeedsEps => "--max-level auto: needs --eps > 0 (eps = 0 links every \
            pair at the finest level, and auto has none)"
            .into(),
        SolveError::MinElementArea { area } => {
            format!("--min-element-area {area}: expected a fraction of the scene's area in (0, 1)")
        }
        SolveError::SamplesOutOfRange { samples } => {
            format!("--samples {samples}: expected 1..={MAX_SAMPLES}")
        }
        SolveError::TooManySampleRows {
            samples,
            surfaces,
            rows,
        } => {
            let most = ((MAX_SAMPLE_ROWS / surfaces.max(1) as u128) as f64).sqrt() as usize;
            format!(
                "--samples {samples}: {surfaces} surfaces × {samples}² = {rows} rows of samples.csv \
                 (about {} of text), more than the {MAX_SAMPLE_ROWS} rows wavrad writes; at most \
                 --samples {most} for this scene",
                human_bytes(rows * SAMPLE_ROW_BYTES)
            )
        }
        SolveError::NoLinks => "--max-links 0: expected at least 1".into(),
        SolveError::LinksTooLarge {
            links,
            basis,
            need,
            budget,
        } => format!(
            "--max-links {links}: {links} links of {basis} need {}, more than the {} this machine allows",
            human_bytes(need),
            human_bytes(budget)
        ),
        SolveError::FullMatrixTooLarge {
            level,
            basis,
            surfaces,
            pairs,
            need,
            budget,
        } => format!(
            "--max-level {level} with {basis} on {surfaces} surfaces: the full matrix (eps = 0) \
             needs up to {} ({pairs} surface pair{} · 4^{} links of {} bytes while refining), \
             more than the {} this machine allows",
            human_bytes(need),
            if pairs == 1 { "" } else { "s" },
            2 * level as u32,
            need / (pairs.max(1) << (4 * level as u32)),
            human_bytes(budget)
        ),
    })
}

/// The warning when a link cap (`--max-links`, `given`, or the memory's)
/// cut refinement short at `links`.
pub fn warn_budget_cut(given: Option<usize>, cap: LinkCap, links: usize) {
    let cap = cap.links().unwrap_or(0);
    let what = match given {
        Some(n) => format!("--max-links {n}"),
        None => format!("the memory cap of {cap} links"),
    };
    if links > cap {
        warn(format!(
            "{what}: below the {links} links of the unrefined surface pairs, which every solve needs; nothing was refined"
        ));
    } else {
        warn(format!(
            "{what}: refinement stopped at the budget ({links} links); coarser than eps asks"
        ));
    }
}

/// Options of the picture of a solved scene, shared by `render` and
/// `bench render`.
#[derive(Debug, Clone, ClapArgs)]
pub struct ViewArgs {
    /// Camera ex,ey,ez,tx,ty,tz,ux,uy,uz,fov (fov vertical, degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = defaults::WIDTH)]
    pub width: usize,
    /// Image height in pixels.
    #[arg(long, default_value_t = defaults::HEIGHT)]
    pub height: usize,
    /// Jittered samples per pixel (stratified when a perfect square).
    #[arg(long, default_value_t = defaults::SPP)]
    pub spp: usize,
}

impl ViewArgs {
    /// The renderer's parameters, its jitter seeded by `seed`.
    pub fn render_params(&self, seed: u64) -> wavrad::render::RenderParams {
        wavrad::render::RenderParams {
            width: self.width,
            height: self.height,
            spp: self.spp,
            seed,
        }
    }
}
