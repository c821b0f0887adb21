//! One 3D solve of a quad scene, as `wavrad solve` runs it: the checks a
//! solve needs before it starts (level, samples, memory), the link cap in
//! force, refine + solve, and what it reports ([`super::stats`]:
//! `stats.json`, `samples.csv`, `render.png`).
//!
//! ```text
//! let scene = Scene::builtin("parallel")?;
//! let solved = quad::solve(&scene, &quad::Options::new("parallel", Basis::from_name("m2")?))?;
//! println!("{} links, error {:?}", solved.stats.work.links, solved.stats.relative_l1_error);
//! solved.write(Path::new("out/parallel"))?; // stats.json, samples.csv, render.png
//! ```
//!
//! [`Plan::new`] makes every check and fixes the link cap; [`Plan::run`]
//! solves. The command line stages its output directory in between.

use crate::basis::Basis;
use crate::defaults;
use crate::hierarchy::{
    project_kernel_observed, ClusterMode, HierarchicalSolve, Observer, Oracle, RefineParams,
    Silent, SolveParams,
};
use crate::pipeline::{
    self, full_matrix_pairs, link_bytes, memory_budget, LinkCap, Lossless, WriteError,
};

use super::analytic::{exact_receiver, floor_l1_error, grid_errors, relative_l1_error};
use super::stats::{write_outputs, Samples, Stats};
use super::{QuadWorld, Scene};

/// Deepest accepted level (node indices and memory, even for eps > 0).
pub const MAX_LEVEL: u8 = 12;

/// Largest accepted samples per axis.
pub const MAX_SAMPLES: usize = 4096;

/// Most rows `samples.csv` may have (surfaces × samples²): about 1 GiB of
/// rows held as text while they are written.
pub const MAX_SAMPLE_ROWS: u128 = 1 << 22;

/// Bytes a row of `samples.csv` takes in memory while it is written.
pub const SAMPLE_ROW_BYTES: u128 = 256;

/// Everything a 3D solve depends on. [`Options::new`] starts from
/// [`crate::defaults`].
#[derive(Debug, Clone)]
pub struct Options {
    /// The scene's name as given (`stats.json`'s `scene`): `parallel` and
    /// `perpendicular` add the receiver's error against their exact radiosity.
    pub name: String,
    pub basis: Basis,
    /// Refinement threshold; 0 links every pair at the finest level (the full matrix).
    pub eps: f64,
    /// Finest level L (elements of parameter size 2^-L).
    pub max_level: u8,
    /// Relative tolerance of the iterative solver.
    pub tol: f64,
    /// Seed of the visibility rays.
    pub seed: u64,
    /// A cap on the links; None lets memory decide ([`Plan::link_cap`]).
    pub max_links: Option<usize>,
    /// Samples per axis and surface of [`Solved::samples`]; None:
    /// [`defaults::samples`].
    pub samples: Option<usize>,
    /// Bytes the solve may take; None: [`memory_budget`].
    pub memory_budget: Option<u128>,
    /// How the receiver's error of `parallel` and `perpendicular` is measured.
    pub error: ErrorRule,
    /// Refine without a preset depth (`--max-level auto`): elements no
    /// smaller than this fraction of the scene's total area, as deep as the
    /// oracle asks. [`Plan::new`] sets `max_level` to the deepest level an
    /// element of the largest surface can reach (at most [`MAX_LEVEL`]).
    /// Needs eps > 0.
    pub min_element_area: Option<f64>,
    /// The oracle's smoothness test (the paper's kernel oracle by default).
    pub oracle: Oracle,
    /// Cluster the surfaces (`auto`: scenes of more than 64).
    pub clusters: ClusterMode,
}

/// How a solve of `parallel` or `perpendicular` measures its receiver's
/// error against the closed form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorRule {
    /// Relative L1 and L2 at the centres of a fixed 251² grid: 10–20 ms
    /// at any L.
    #[default]
    Grid,
    /// The grid, and the composite rule per finest element with the
    /// basis's floor at L (4× the work a level: seconds at L = 7).
    Composite,
    /// No error evaluation.
    Off,
}

impl Options {
    /// `wavrad solve`'s defaults (the same eps and L for every scene).
    pub fn new(name: impl Into<String>, basis: Basis) -> Options {
        Options {
            name: name.into(),
            basis,
            eps: defaults::EPS,
            max_level: defaults::QUAD_MAX_LEVEL,
            tol: defaults::TOL,
            seed: defaults::SEED,
            max_links: None,
            samples: None,
            memory_budget: None,
            error: ErrorRule::default(),
            min_element_area: None,
            oracle: Oracle::Kernel,
            clusters: ClusterMode::Auto,
        }
    }

    /// `wavrad render`'s defaults: [`Options::new`] with the scene's own eps
    /// and L where it has them (the office's).
    pub fn for_scene(name: impl Into<String>, basis: Basis) -> Options {
        let name = name.into();
        Options {
            eps: defaults::scene_eps(&name),
            max_level: defaults::scene_max_level(&name),
            ..Options::new(name, basis)
        }
    }

    /// The refinement parameters with the link cap `cap`.
    /// (`surfaces`: the scene's, which `auto` clustering reads).
    pub fn refine_params(&self, cap: LinkCap, surfaces: usize) -> RefineParams {
        RefineParams {
            eps: self.eps,
            max_level: self.max_level,
            max_links: cap.links(),
            oracle: self.oracle,
            clusters: self.clusters.clusters(surfaces),
            ..RefineParams::default()
        }
    }

    /// The iterative solver's parameters.
    pub fn solve_params(&self) -> SolveParams {
        SolveParams {
            tol: self.tol,
            ..SolveParams::default()
        }
    }
}

/// Why a 3D solve cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error(transparent)]
    Lossless(#[from] Lossless),
    #[error("max_level {level}: at most {MAX_LEVEL} is supported")]
    LevelTooDeep { level: u8 },
    #[error("an automatic max_level needs eps > 0 (eps = 0 links every pair at the finest level)")]
    AutoLevelNeedsEps,
    #[error("min_element_area {area}: expected a fraction of the scene's area in (0, 1)")]
    MinElementArea { area: f64 },
    #[error("{samples} samples per axis: expected 1..={MAX_SAMPLES}")]
    SamplesOutOfRange { samples: usize },
    #[error(
        "{samples} samples per axis on {surfaces} surfaces make {rows} rows, more than {MAX_SAMPLE_ROWS}"
    )]
    TooManySampleRows {
        samples: usize,
        surfaces: usize,
        rows: u128,
    },
    #[error("max_links 0: expected at least 1")]
    NoLinks,
    #[error("{links} links of {basis} need {need} bytes, more than the budget of {budget}")]
    LinksTooLarge {
        links: usize,
        basis: String,
        need: u128,
        budget: u128,
    },
    #[error(
        "the full matrix (eps = 0) of {basis} at level {level} needs {need} bytes, more than \
         the budget of {budget}"
    )]
    FullMatrixTooLarge {
        level: u8,
        basis: String,
        surfaces: usize,
        /// Linked surface pairs of the full matrix
        /// ([`crate::pipeline::full_matrix_pairs`]).
        pairs: u128,
        need: u128,
        budget: u128,
    },
}

/// Bytes refinement holds for the full matrix at `level` (eps = 0, stored
/// links): 4^L × 4^L links per linked surface pair, each of M⁴ coefficients
/// ([`crate::pipeline::full_matrix_bytes`]). The streamed full matrix of a
/// one-bounce scene ([`crate::hierarchy::stream`]) stores no coefficients.
pub fn full_matrix_bytes(world: &QuadWorld, basis: &Basis, level: u8) -> u128 {
    pipeline::full_matrix_bytes(world, 1u128 << (4 * level as u32), basis.m().pow(4))
}

/// The cap on the links of a solve. `max_links` is the cap when that many
/// links fit in `budget`. Without it: no cap when the full matrix at level
/// L fits; an error when it does not and eps = 0 (the full matrix is then
/// certain); otherwise, eps > 0, the links that fit.
pub fn link_cap(
    world: &QuadWorld,
    basis: &Basis,
    level: u8,
    eps: f64,
    max_links: Option<usize>,
    budget: u128,
) -> Result<LinkCap, SolveError> {
    let per_link = link_bytes(basis.m().pow(4));
    if let Some(n) = max_links {
        let need = n as u128 * per_link;
        if need > budget {
            return Err(SolveError::LinksTooLarge {
                links: n,
                basis: basis.name().to_string(),
                need,
                budget,
            });
        }
        return Ok(LinkCap::Given(n));
    }
    // Per linked surface pair; the pairs are counted only as far as the
    // budget needs (a scene of 10⁵ surfaces has 10¹⁰ pairs).
    let node_pairs = 1u128 << (4 * level as u32);
    let per_pair = node_pairs * link_bytes(basis.m().pow(4));
    let receiver = pipeline::receiver_bytes(world, node_pairs, basis.m().pow(4));
    let room = budget.saturating_sub(receiver);
    if receiver <= budget
        && pipeline::full_matrix_pairs_up_to(world, room / per_pair) * per_pair <= room
    {
        return Ok(LinkCap::Unlimited);
    }
    if eps == 0.0 {
        let need = full_matrix_bytes(world, basis, level);
        return Err(SolveError::FullMatrixTooLarge {
            level,
            basis: basis.name().to_string(),
            surfaces: world.scene.quads.len(),
            pairs: full_matrix_pairs(world),
            need,
            budget,
        });
    }
    Ok(LinkCap::memory(budget, per_link))
}

/// The deepest level an element of the largest surface of `scene` reaches
/// with an area of at least `fraction` of the scene's total area (each level
/// quarters it), at most [`MAX_LEVEL`].
pub fn auto_level(scene: &Scene, fraction: f64) -> u8 {
    let areas = scene.quads.iter().map(|q| q.geom.area());
    let total: f64 = areas.clone().sum();
    let largest = areas.fold(0.0, f64::max);
    let min_area = fraction * total;
    let mut level = 0u8;
    while level < MAX_LEVEL && largest / 4f64.powi(level as i32 + 1) >= min_area {
        level += 1;
    }
    level
}

/// A 3D solve that passed every check: its world and the link cap in force.
pub struct Plan {
    pub world: QuadWorld,
    pub options: Options,
    pub link_cap: LinkCap,
    /// Samples per axis of [`Solved::samples`].
    pub samples: usize,
    /// Smallest element area in world units ([`Options::min_element_area`]
    /// of the scene's area; 0: none).
    pub min_area: f64,
}

impl Plan {
    /// Checks `options` against `scene` (in this order: the scene has a
    /// steady state, the level, the samples, the link cap) and fixes the cap.
    pub fn new(scene: &Scene, options: &Options) -> Result<Plan, SolveError> {
        if let Some(channel) = scene.lossless_enclosure() {
            return Err(Lossless { channel }.into());
        }
        let mut options = options.clone();
        if let Some(a) = options.min_element_area {
            if !(a > 0.0 && a < 1.0) {
                return Err(SolveError::MinElementArea { area: a });
            }
            if options.eps == 0.0 {
                return Err(SolveError::AutoLevelNeedsEps);
            }
            options.max_level = auto_level(scene, a);
        }
        let options = &options;
        if options.max_level > MAX_LEVEL {
            return Err(SolveError::LevelTooDeep {
                level: options.max_level,
            });
        }
        let surfaces = scene.quads.len();
        let samples = options
            .samples
            .unwrap_or_else(|| defaults::samples(surfaces));
        if samples == 0 || samples > MAX_SAMPLES {
            return Err(SolveError::SamplesOutOfRange { samples });
        }
        let rows = surfaces as u128 * (samples as u128).pow(2);
        if rows > MAX_SAMPLE_ROWS {
            return Err(SolveError::TooManySampleRows {
                samples,
                surfaces,
                rows,
            });
        }
        if options.max_links == Some(0) {
            return Err(SolveError::NoLinks);
        }
        let world = QuadWorld::new(scene.clone(), options.seed);
        let budget = options.memory_budget.unwrap_or_else(memory_budget);
        let link_cap = link_cap(
            &world,
            &options.basis,
            options.max_level,
            options.eps,
            options.max_links,
            budget,
        )?;
        let min_area = options.min_element_area.map_or(0.0, |a| {
            a * scene.quads.iter().map(|q| q.geom.area()).sum::<f64>()
        });
        Ok(Plan {
            world,
            options: options.clone(),
            link_cap,
            samples,
            min_area,
        })
    }

    /// Refine and solve.
    pub fn run(self) -> Solved {
        self.run_observed(&Silent)
    }

    /// [`Plan::run`], telling `observer` how refinement goes.
    pub fn run_observed(self, observer: &dyn Observer) -> Solved {
        let o = &self.options;
        let params = RefineParams {
            min_area: self.min_area,
            ..o.refine_params(self.link_cap, self.world.scene.quads.len())
        };
        let result =
            project_kernel_observed(&self.world, &o.basis, &params, &o.solve_params(), observer);
        let mut stats = Stats::new(&o.name, &o.basis, &params, o.tol, o.seed, &result);
        stats.min_element_area = o.min_element_area;
        let scene = &self.world.scene;
        let t0 = std::time::Instant::now();
        let exact = exact_receiver(&o.name, scene).filter(|_| o.error != ErrorRule::Off);
        if let Some(exact) = &exact {
            let g = grid_errors(|u| result.solution.eval(0, u), exact);
            stats.grid_l1_error = Some(g.l1);
            stats.grid_l2_error = Some(g.l2);
        }
        if let Some(exact) = exact.filter(|_| o.error == ErrorRule::Composite) {
            stats.relative_l1_error = Some(relative_l1_error(
                |u| result.solution.eval(0, u),
                &exact,
                o.max_level,
            ));
            stats.floor_l1_error = Some(floor_l1_error(&o.basis, &exact, o.max_level));
        }
        if stats.grid_l1_error.is_some() {
            stats.error_seconds = Some(t0.elapsed().as_secs_f64());
        }
        Solved {
            world: self.world,
            options: self.options,
            link_cap: self.link_cap,
            samples: self.samples,
            result,
            stats,
        }
    }
}

/// Checks, refines and solves: [`Plan::new`] then [`Plan::run`].
pub fn solve(scene: &Scene, options: &Options) -> Result<Solved, SolveError> {
    Ok(Plan::new(scene, options)?.run())
}

/// A finished 3D solve.
pub struct Solved {
    pub world: QuadWorld,
    pub options: Options,
    pub link_cap: LinkCap,
    /// Samples per axis of [`Solved::samples`].
    pub samples: usize,
    pub result: HierarchicalSolve<crate::hierarchy::Square>,
    /// `stats.json`.
    pub stats: Stats,
}

impl Solved {
    /// The radiosity at the cell centres of every surface ([`Plan::samples`]
    /// per axis).
    pub fn samples(&self) -> Samples {
        Samples::new(&self.world, &self.result.channels, self.samples)
    }

    /// Writes `samples.csv`, `render.png` (every surface's radiosity at the
    /// sample points) and `stats.json` into `dir`: the files of `wavrad solve`.
    pub fn write(&self, dir: &std::path::Path) -> Result<(), WriteError> {
        write_outputs(dir, &self.world.scene, &self.stats, &self.samples())
    }

    /// The links a cap cut refinement short at, or None when it did not.
    pub fn budget_cut(&self) -> Option<usize> {
        self.result.budget_cut.then_some(self.result.links.len())
    }
}
