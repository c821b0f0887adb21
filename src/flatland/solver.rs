//! Flatland solves: one entry point over the three projections.
//!
//! * `dense`: the finest-level Galerkin matrix (classical radiosity for Haar);
//! * `bottom-up`: each pair's dense block → non-standard PyramidUp →
//!   threshold at `eps · max|c|` → pull/gather/push (§6.1);
//! * `top-down`: ProjectKernel with the oracle (§6.2, §7.2).
//!
//! All three run the same solver over the [`Operator`] interface and return a
//! [`Solution`] evaluated from the basis functions. [`solve_scene`] makes no
//! checks beyond the dense matrices' memory; [`super::solve`] is the whole
//! pipeline of `wavrad flatland solve`.

use std::time::Instant;

use super::galerkin::{dense_bytes, dense_galerkin, full_galerkin};
use super::scene::Scene;
use super::visibility::Visibility;
use super::world::FlatlandWorld;
use crate::basis::Basis;
use crate::defaults;
use crate::hierarchy::refine::Link;
use crate::hierarchy::solve::{scale_blocks, solve, Operator, ScaledOperator, SolveReport, Sweep};
use crate::hierarchy::{
    Counters, DenseOperator, Oracle, RefineParams, Solution, SolveParams, Split,
};
use crate::transform::BottomUpOperator;

/// Which kernel projection to use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Projection {
    #[default]
    TopDown,
    BottomUp,
    Dense,
}

impl Projection {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Projection::TopDown => "top-down",
            Projection::BottomUp => "bottom-up",
            Projection::Dense => "dense",
        }
    }
}

/// Everything a flatland solve depends on: all but `name` and
/// `memory_budget` are recorded in stats.json, in this order.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Options {
    /// The scene as the caller names it (stats.json's `scene`).
    #[serde(skip)]
    pub name: String,
    #[serde(serialize_with = "basis_name")]
    pub basis: Basis,
    pub projection: Projection,
    pub eps: f64,
    pub max_level: u8,
    pub tol: f64,
    pub seed: u64,
    pub rays: usize,
    pub split: Split,
    pub oracle: Oracle,
    pub sweep: Sweep,
    /// Top-down only: a cap on the links (see [`RefineParams::max_links`]).
    pub max_links: Option<usize>,
    /// Bytes [`super::solve`] may take; None: [`crate::pipeline::memory_budget`].
    #[serde(skip)]
    pub memory_budget: Option<u128>,
}

fn basis_name<S: serde::Serializer>(b: &Basis, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(b.name())
}

impl Options {
    /// The defaults of `wavrad flatland solve` ([`crate::defaults`]): the
    /// top-down projection, and refinement and sweeps as
    /// [`RefineParams::default`] and [`SolveParams::default`] (both nodes
    /// split, the kernel oracle, Gauss–Seidel).
    pub fn new(basis: Basis) -> Options {
        let (refine, sweep) = (RefineParams::default(), SolveParams::default().sweep);
        Options {
            name: String::new(),
            basis,
            projection: Projection::default(),
            eps: defaults::EPS,
            max_level: defaults::FLATLAND_MAX_LEVEL,
            tol: defaults::TOL,
            seed: defaults::SEED,
            rays: defaults::RAYS,
            split: refine.split,
            oracle: refine.oracle,
            sweep,
            max_links: None,
            memory_budget: None,
        }
    }
}

/// A solve's result.
pub struct FlatlandSolve {
    /// Channel 0 (the whole solution of a grey scene).
    pub solution: Solution<crate::hierarchy::Interval>,
    /// One solution per colour channel (1 for grey scenes, 3 for colour).
    pub channels: Vec<Solution<crate::hierarchy::Interval>>,
    pub counters: Counters,
    /// Top-down links (empty for the other projections).
    pub links: Vec<Link>,
    /// Retained and total coefficients of the bottom-up operator.
    pub coefficients: Option<(usize, usize)>,
    pub converged: bool,
    /// True when `max_links` cut refinement short.
    pub budget_cut: bool,
}

/// Why a solve could not run.
#[derive(Debug, thiserror::Error)]
pub enum FlatlandSolveError {
    #[error("--max-level {level}: the dense {what} would need {bytes} bytes, more than the {budget} allowed")]
    TooLarge {
        level: u8,
        what: &'static str,
        bytes: u128,
        budget: u128,
    },
}

/// Solves `scene` as `config` says. `memory_budget` bounds dense matrices.
pub fn solve_scene(
    scene: &Scene,
    config: &Options,
    memory_budget: u128,
) -> Result<FlatlandSolve, FlatlandSolveError> {
    solve_scene_observed(scene, config, memory_budget, &crate::hierarchy::Silent)
}

/// [`solve_scene`], telling `observer` how the top-down refinement goes.
pub fn solve_scene_observed(
    scene: &Scene,
    config: &Options,
    memory_budget: u128,
    observer: &dyn crate::hierarchy::Observer,
) -> Result<FlatlandSolve, FlatlandSolveError> {
    let basis = &config.basis;
    let vis = Visibility::new(config.rays, config.seed);
    let sp = SolveParams {
        tol: config.tol,
        max_iterations: 100_000,
        sweep: config.sweep,
    };
    let surfaces = scene.segments.len();
    let channels = scene.channels();
    let emission_of = |c: usize| -> Vec<f64> {
        scene
            .segments
            .iter()
            .map(|s| s.emission.channel(c))
            .collect()
    };
    let level = config.max_level;
    if !scene.has_emitter() {
        // Nothing emits: B = 0 solves B = E + ρKB exactly; skip the work.
        let per = basis.m();
        let zeros = vec![0.0; surfaces * per];
        let channels: Vec<Solution<crate::hierarchy::Interval>> = (0..channels)
            .map(|c| Solution::uniform(basis, surfaces, 0, emission_of(c), &zeros, &zeros))
            .collect();
        return Ok(FlatlandSolve {
            solution: channels[0].clone(),
            channels,
            counters: Counters {
                leaves: surfaces as u64,
                ..Counters::default()
            },
            links: Vec::new(),
            coefficients: None,
            converged: true,
            budget_cut: false,
        });
    }
    match config.projection {
        Projection::TopDown => {
            let world = FlatlandWorld::new(scene.clone(), vis);
            let rp = RefineParams {
                eps: config.eps,
                max_level: level,
                split: config.split,
                oracle: config.oracle,
                max_links: config.max_links,
                ..RefineParams::default()
            };
            let r = crate::hierarchy::project_kernel_observed(&world, basis, &rp, &sp, observer);
            Ok(FlatlandSolve {
                solution: r.solution,
                channels: r.channels,
                counters: r.counters,
                links: r.links,
                coefficients: None,
                converged: r.converged,
                budget_cut: r.budget_cut,
            })
        }
        Projection::Dense => {
            let n = 1usize << level;
            let bytes = dense_bytes(n * surfaces, basis.m());
            if bytes > memory_budget {
                return Err(FlatlandSolveError::TooLarge {
                    level,
                    what: "scene matrix",
                    bytes,
                    budget: memory_budget,
                });
            }
            let t0 = Instant::now();
            let full = full_galerkin(scene, basis, n, &vis);
            let per = n * basis.m();
            let op = DenseOperator {
                matrix: full.k,
                blocks: (0..surfaces).map(|s| s * per..(s + 1) * per).collect(),
            };
            let refine_seconds = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let e = full.e.to_vec();
            let (solutions, rep) = solve_channels(scene, &op, &e, &sp, |c, x, e| {
                Solution::uniform(basis, surfaces, level, emission_of(c), x, e)
            });
            let counters = Counters {
                links: (0..surfaces)
                    .filter(|&p| scene.segments[p].reflectance.max() > 0.0)
                    .map(|_| (surfaces as u64 - 1) * (n as u64).pow(2))
                    .sum(),
                kernel_evaluations: full.kernel_evaluations as u64,
                visibility_rays: full.rays as u64,
                leaves: (surfaces * n) as u64,
                iterations: rep.iterations as u64,
                refine_passes: 0,
                refine_seconds,
                solve_seconds: t1.elapsed().as_secs_f64(),
                residual: rep.last_change,
            };
            Ok(FlatlandSolve {
                solution: solutions[0].clone(),
                channels: solutions,
                counters,
                links: Vec::new(),
                coefficients: None,
                converged: rep.converged,
                budget_cut: false,
            })
        }
        Projection::BottomUp => {
            let n = 1usize << level;
            let pairs: Vec<(usize, usize)> = (0..surfaces)
                .flat_map(|p| (0..surfaces).map(move |q| (p, q)))
                .filter(|&(p, q)| p != q && scene.segments[p].reflectance.max() > 0.0)
                .collect();
            let bytes = dense_bytes(n, basis.m()) * pairs.len().max(1) as u128;
            if bytes > memory_budget {
                return Err(FlatlandSolveError::TooLarge {
                    level,
                    what: "pair blocks",
                    bytes,
                    budget: memory_budget,
                });
            }
            let t0 = Instant::now();
            let (mut evals, mut rays) = (0u64, 0u64);
            let blocks: Vec<_> = pairs
                .iter()
                .map(|&(p, q)| {
                    let d = dense_galerkin(scene, basis, p, q, n, &vis);
                    evals += d.kernel_evaluations as u64;
                    rays += d.rays as u64;
                    (p, q, d.matrix * scene.segments[p].reflectance.max())
                })
                .collect();
            let op = BottomUpOperator::new(basis, level as u32, surfaces, blocks, config.eps);
            let refine_seconds = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let e = super::galerkin::emission_vector(scene, basis, n);
            let (solutions, rep) = solve_channels(scene, &op, &e, &sp, |c, x, e| {
                Solution::uniform(basis, surfaces, level, emission_of(c), x, e)
            });
            let counters = Counters {
                links: op.retained as u64,
                kernel_evaluations: evals,
                visibility_rays: rays,
                leaves: (surfaces * n) as u64,
                iterations: rep.iterations as u64,
                refine_passes: 0,
                refine_seconds,
                solve_seconds: t1.elapsed().as_secs_f64(),
                residual: rep.last_change,
            };
            Ok(FlatlandSolve {
                solution: solutions[0].clone(),
                channels: solutions,
                counters,
                links: Vec::new(),
                coefficients: Some((op.retained, op.total)),
                converged: rep.converged,
                budget_cut: false,
            })
        }
    }
}

/// Solves every colour channel of a finest-level operator built with the
/// largest-channel reflectance and emission `e_max`: channel `c` scales
/// receiver `s` by `ρ_c/ρ_max` and its emission by `E_c/E_max`. Returns the
/// solutions and a report whose iterations are summed over the channels.
fn solve_channels(
    scene: &Scene,
    op: &dyn Operator,
    e_max: &[f64],
    sp: &SolveParams,
    make: impl Fn(usize, &[f64], &[f64]) -> Solution<crate::hierarchy::Interval>,
) -> (Vec<Solution<crate::hierarchy::Interval>>, SolveReport) {
    let blocks = op.blocks();
    let mut total: Option<SolveReport> = None;
    let mut solutions = Vec::new();
    for c in 0..scene.channels() {
        let op_c = ScaledOperator {
            inner: op,
            scale: scene
                .segments
                .iter()
                .map(|s| s.reflectance.ratio(c))
                .collect(),
        };
        let e_scale: Vec<f64> = scene.segments.iter().map(|s| s.emission.ratio(c)).collect();
        let e = scale_blocks(&blocks, e_max, &e_scale);
        let rep = solve(&op_c, &e, sp);
        solutions.push(make(c, &rep.x, &e));
        total = Some(match total {
            None => rep,
            Some(t) => SolveReport {
                x: t.x,
                iterations: t.iterations + rep.iterations,
                converged: t.converged && rep.converged,
                last_change: t.last_change.max(rep.last_change),
            },
        });
    }
    (solutions, total.expect("at least one channel"))
}
