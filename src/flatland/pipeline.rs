//! One flatland solve of a scene, as `wavrad flatland solve` runs it: the
//! checks a solve needs before it starts (level, work, memory), the link
//! cap in force, the solve with one of the three projections
//! ([`super::solve_scene`]), and what it reports ([`super::stats`]:
//! `stats.json`, `solution.csv`, `solution.png`, `links.png`).
//!
//! ```text
//! let scene = flatland::Scene::load(Path::new("flatland_scenes/room.json"))?;
//! let solved = flatland::solve(&scene, &flatland::Options::new(Basis::from_name("m2")?))?;
//! println!("{} links", solved.stats.work.links);
//! solved.write(Path::new("out/room"))?;
//! ```
//!
//! [`Plan::new`] makes every check and fixes the link cap; [`Plan::run`]
//! solves. The command line stages its output directory in between.

use super::solver::{solve_scene_observed, FlatlandSolve, Options, Projection};
use super::stats::{write_outputs, Samples, Stats};
use super::{FlatlandWorld, Scene, Visibility};
use crate::hierarchy::{Observer, Silent};
use crate::pipeline::{self, link_bytes, memory_budget, LinkCap, Lossless, WriteError};

/// Deepest level a tree may reach: node indices are 64-bit.
pub const MAX_LEVEL: u8 = 40;

/// Most Galerkin entries a dense or bottom-up assembly may take on (the
/// command line's refusal estimates its time at ~1 M entries a second).
pub const MAX_DENSE_ENTRIES: u128 = 1 << 27;

/// Most segment pairs a top-down solve may start from (flatland has no
/// clustering: every pair of segments is linked or refined).
pub const MAX_ROOT_PAIRS: u128 = 10_000_000;

/// Why a flatland solve cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error(transparent)]
    Lossless(#[from] Lossless),
    #[error("max_level {level}: at most {MAX_LEVEL} levels are supported")]
    LevelTooDeep { level: u8 },
    #[error(
        "the {} projection would assemble {entries} Galerkin entries, more than {MAX_DENSE_ENTRIES}",
        projection.name()
    )]
    DenseWork {
        projection: Projection,
        entries: u128,
    },
    #[error(
        "{segments} segments make {pairs} segment pairs to link before any refinement, more \
         than {MAX_ROOT_PAIRS}"
    )]
    TooManyRootPairs { segments: usize, pairs: u128 },
    #[error(
        "the {} projection would need {need} bytes, more than the budget of {budget}",
        projection.name()
    )]
    TooLarge {
        projection: Projection,
        need: u128,
        budget: u128,
    },
    #[error("max_links 0: expected at least 1")]
    NoLinks,
    #[error("max_links: only the top-down projection has links (got {})", projection.name())]
    LinksNeedTopDown { projection: Projection },
}

/// Galerkin entries the dense or bottom-up projection of `options` assembles
/// on `segments` segments (0 for top-down).
pub fn dense_entries(options: &Options, segments: usize) -> u128 {
    let m = options.basis.m() as u128;
    let n = 1u128 << options.max_level;
    let s = segments as u128;
    match options.projection {
        Projection::Dense => (s * n * m).pow(2),
        Projection::BottomUp => s * s.saturating_sub(1) * (n * m).pow(2),
        Projection::TopDown => 0,
    }
}

/// A flatland solve that passed every check, with the link cap in force.
pub struct Plan {
    pub scene: Scene,
    pub options: Options,
    pub link_cap: LinkCap,
}

impl Plan {
    /// Checks `options` against `scene` (in this order: the scene has a
    /// steady state, the level, the work, the memory, the link cap) and
    /// fixes the cap.
    pub fn new(scene: &Scene, options: &Options) -> Result<Plan, SolveError> {
        if let Some(channel) = scene.lossless_enclosure() {
            return Err(Lossless { channel }.into());
        }
        let level = options.max_level;
        if level > MAX_LEVEL {
            return Err(SolveError::LevelTooDeep { level });
        }
        let projection = options.projection;
        let m = options.basis.m() as u128;
        let n = 1u128 << level;
        let segments = scene.segments.len();
        let s = segments as u128;
        let pairs = s * s.saturating_sub(1);
        let entries = dense_entries(options, segments);
        if entries > MAX_DENSE_ENTRIES {
            return Err(SolveError::DenseWork {
                projection,
                entries,
            });
        }
        if projection == Projection::TopDown && pairs > MAX_ROOT_PAIRS {
            return Err(SolveError::TooManyRootPairs { segments, pairs });
        }
        let world = FlatlandWorld::new(scene.clone(), Visibility::default());
        // Every pair at the finest level (eps = 0), as refinement holds it.
        let full = pipeline::full_matrix_bytes(&world, n * n, (m * m) as usize);
        // The worst case: the dense matrices, or the full matrix at eps = 0.
        let need = match projection {
            Projection::Dense => entries * 8,
            Projection::BottomUp => entries * 8 * 2,
            Projection::TopDown if options.eps == 0.0 => match options.max_links {
                Some(cap) => full.min(cap as u128 * link_bytes((m * m) as usize)),
                None => full,
            },
            Projection::TopDown => 0,
        };
        let budget = options.memory_budget.unwrap_or_else(memory_budget);
        if need > budget {
            return Err(SolveError::TooLarge {
                projection,
                need,
                budget,
            });
        }
        let link_cap = match options.max_links {
            Some(0) => return Err(SolveError::NoLinks),
            Some(_) if projection != Projection::TopDown => {
                return Err(SolveError::LinksNeedTopDown { projection })
            }
            Some(cap) => LinkCap::Given(cap),
            // eps > 0: the links are capped at what fits, as in 3D.
            None if projection == Projection::TopDown && options.eps > 0.0 && full > budget => {
                LinkCap::memory(budget, link_bytes((m * m) as usize))
            }
            None => LinkCap::Unlimited,
        };
        Ok(Plan {
            scene: scene.clone(),
            options: options.clone(),
            link_cap,
        })
    }

    /// The options to solve with: `max_links` the cap in force.
    pub fn solve_options(&self) -> Options {
        Options {
            max_links: self.link_cap.links(),
            ..self.options.clone()
        }
    }

    /// Solve.
    pub fn run(self) -> Solved {
        self.run_observed(&Silent)
    }

    /// [`Plan::run`], telling `observer` how the top-down refinement goes.
    pub fn run_observed(self, observer: &dyn Observer) -> Solved {
        let options = self.solve_options();
        // The dense matrices' memory is checked: no budget is left to refuse them.
        let result = solve_scene_observed(&self.scene, &options, u128::MAX, observer)
            .expect("no budget to exceed");
        let stats = Stats::new(&options, &result);
        Solved {
            scene: self.scene,
            options,
            link_cap: self.link_cap,
            result,
            stats,
        }
    }
}

/// Checks and solves: [`Plan::new`] then [`Plan::run`].
pub fn solve(scene: &Scene, options: &Options) -> Result<Solved, SolveError> {
    Ok(Plan::new(scene, options)?.run())
}

/// A finished flatland solve.
pub struct Solved {
    pub scene: Scene,
    /// The options solved with (`max_links` the cap in force).
    pub options: Options,
    pub link_cap: LinkCap,
    pub result: FlatlandSolve,
    /// `stats.json`.
    pub stats: Stats,
}

impl Solved {
    /// The radiosity at `stats::POINTS_PER_LEAF` points of every leaf element.
    pub fn samples(&self) -> Samples {
        Samples::new(&self.scene, &self.result.channels)
    }

    /// Writes `solution.csv`, `stats.json`, `solution.png` and (top-down)
    /// `links.png` into `dir`: the files of `wavrad flatland solve`.
    pub fn write(&self, dir: &std::path::Path) -> Result<(), WriteError> {
        write_outputs(dir, &self.scene, &self.options, &self.result, &self.stats)
    }

    /// The links a cap cut refinement short at, or None when it did not.
    pub fn budget_cut(&self) -> Option<usize> {
        self.result.budget_cut.then_some(self.result.links.len())
    }
}
