//! Figs 9–11: relative L1 error of `parallel` (or `perpendicular`) against
//! interactions (links) and kernel evaluations, for an eps sweep down to
//! eps = 0 (the full finest-level matrix) at several levels and bases.
//!
//! **Fitted slopes (Fig 10).** For one basis at one level the sweep's
//! points are ordered by eps, coarsest first. The *descending part* is the
//! run of points from the one with the largest error up to, but excluding,
//! the first point whose error is within [`PLATEAU_FACTOR`] (1.2×) of the
//! finest point's error (eps = 0 where it was run); the slope is the least
//! squares fit of `ln error` against `ln links` over it (negative: error
//! falls as links grow). Fewer than two points: no slope.
//!
//! **Budget.** eps = 0 at level 5 with M3/M4 is the full matrix of
//! 4⁵·4⁵ = 1 M links of M⁴ coefficients each (2 GiB for M4, which the stored
//! refinement holds once, with 250 bytes of bookkeeping a link and the
//! receiver being refined once more: [`crate::quad::full_matrix_bytes`]).
//! Where the configuration is one bounce (`parallel`, `perpendicular`: the
//! emitter does not reflect), the full matrix is gathered link by link and
//! never stored ([`crate::hierarchy::stream`]), with the same solution and
//! counters. Otherwise a point is skipped when its full matrix needs more
//! than [`Budget::bytes`]. The sweep of a (basis, level) stops once one point
//! took longer than [`Budget::seconds`]; the CSV's `note` column and the
//! figure notes say so.

use std::time::Instant;

use crate::basis::Basis;
use crate::hierarchy::{
    can_stream, project_kernel_streaming, HierarchicalSolve, RefineParams, Silent, SolveParams,
};
use crate::pipeline::human_bytes;
use crate::quad::analytic::{exact_receiver, floor_l1_error, relative_l1_error};
use crate::quad::{full_matrix_bytes, QuadWorld, Scene};

mod outputs;
pub use outputs::{bases_label, display_name, points_text, write_outputs, Summary};

/// A point within this factor of the finest error is on the plateau.
pub const PLATEAU_FACTOR: f64 = 1.2;

/// The default eps sweep (eps = 0 last: the full matrix).
pub const DEFAULT_EPS: [f64; 11] = [
    3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 0.0,
];

/// Limits of one sweep.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// Largest full matrix ([`full_matrix_bytes`]) a point may need.
    pub bytes: u128,
    /// A point slower than this ends the sweep of its (basis, level).
    pub seconds: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            bytes: 1 << 30,
            seconds: 60.0,
        }
    }
}

/// One solve of the sweep.
#[derive(Debug, Clone)]
pub struct Point {
    pub basis: String,
    pub level: u8,
    pub eps: f64,
    pub links: u64,
    pub kernel_evaluations: u64,
    pub relative_l1_error: f64,
    pub floor_l1_error: f64,
    /// Refine plus solve, seconds.
    pub seconds: f64,
}

/// A point left out, and why.
#[derive(Debug, Clone)]
pub struct Skipped {
    pub basis: String,
    pub level: u8,
    pub eps: f64,
    pub reason: String,
}

/// The refinement parameters every study uses: no link cap, the other
/// settings as `wavrad solve`'s.
pub fn refine_params(eps: f64, level: u8) -> RefineParams {
    RefineParams {
        eps,
        max_level: level,
        max_links: None,
        ..RefineParams::default()
    }
}

/// Refine plus solve of a world; the full matrix of a one-bounce world is
/// streamed, not stored (the result then holds no links).
pub fn solve(
    world: &QuadWorld,
    basis: &Basis,
    level: u8,
    eps: f64,
) -> HierarchicalSolve<crate::hierarchy::Square> {
    project_kernel_streaming(
        world,
        basis,
        &refine_params(eps, level),
        &SolveParams::default(),
        &Silent,
    )
}

/// True when the eps = 0 point of `level` is streamed: it needs no
/// storage for the full matrix.
pub fn full_matrix_streams(world: &QuadWorld, level: u8) -> bool {
    can_stream(world, &refine_params(0.0, level)).is_ok()
}

/// The floor of a basis at a level for an analytic configuration.
pub fn floor(config: &str, scene: &Scene, basis: &Basis, level: u8) -> f64 {
    let exact = exact_receiver(config, scene).expect("analytic configuration");
    floor_l1_error(basis, exact, level)
}

/// One solve of an analytic configuration (receiver = surface 0).
pub fn point(
    config: &str,
    world: &QuadWorld,
    basis: &Basis,
    level: u8,
    eps: f64,
    floor: f64,
) -> Point {
    let t0 = Instant::now();
    let hs = solve(world, basis, level, eps);
    let seconds = t0.elapsed().as_secs_f64();
    let exact = exact_receiver(config, &world.scene).expect("analytic configuration");
    let err = relative_l1_error(|u| hs.solution.eval(0, u), exact, level);
    Point {
        basis: basis.name().to_string(),
        level,
        eps,
        links: hs.counters.links,
        kernel_evaluations: hs.counters.kernel_evaluations,
        relative_l1_error: err,
        floor_l1_error: floor,
        seconds,
    }
}

/// What a sweep is doing, for progress reports.
#[derive(Debug, Clone, Copy)]
pub enum SweepEvent<'a> {
    /// The solve of (basis, level, eps) begins.
    Started { basis: &'a str, level: u8, eps: f64 },
    /// A point is solved.
    Solved(&'a Point),
}

/// The points [`sweep`] tries at most (before any is skipped).
pub fn sweep_len(bases: &[Basis], levels: &[u8], eps: &[f64]) -> usize {
    let mut eps: Vec<f64> = eps.to_vec();
    eps.sort_by(|a, b| b.total_cmp(a));
    eps.dedup();
    bases.len() * levels.len() * eps.len()
}

/// The eps sweep of every basis and level, finest eps last. Points whose
/// full-matrix bound exceeds the budget, and points after one that took
/// longer than the time budget, are skipped and listed. `progress` hears
/// each solved point.
pub fn sweep(
    config: &str,
    bases: &[Basis],
    levels: &[u8],
    eps: &[f64],
    budget: Budget,
    mut progress: impl FnMut(&Point),
) -> (Vec<Point>, Vec<Skipped>) {
    sweep_with(config, bases, levels, eps, budget, |e| {
        if let SweepEvent::Solved(p) = e {
            progress(p)
        }
    })
}

/// [`sweep`], telling `on` when each point starts and when it is solved.
pub fn sweep_with(
    config: &str,
    bases: &[Basis],
    levels: &[u8],
    eps: &[f64],
    budget: Budget,
    mut on: impl FnMut(SweepEvent<'_>),
) -> (Vec<Point>, Vec<Skipped>) {
    let scene = Scene::builtin(config).expect("built-in configuration");
    let world = QuadWorld::new(scene.clone(), 0);
    let mut eps: Vec<f64> = eps.to_vec();
    eps.sort_by(|a, b| b.total_cmp(a));
    eps.dedup();
    let (mut points, mut skipped) = (Vec::new(), Vec::new());
    for basis in bases {
        for &level in levels {
            let fl = floor(config, &scene, basis, level);
            let full = if full_matrix_streams(&world, level) {
                0
            } else {
                full_matrix_bytes(&world, basis, level)
            };
            let mut stop: Option<String> = None;
            for &e in &eps {
                if let Some(r) = &stop {
                    skipped.push(Skipped {
                        basis: basis.name().into(),
                        level,
                        eps: e,
                        reason: r.clone(),
                    });
                    continue;
                }
                if e == 0.0 && full > budget.bytes {
                    skipped.push(Skipped {
                        basis: basis.name().into(),
                        level,
                        eps: e,
                        reason: format!(
                            "full matrix needs {} of links (> budget {})",
                            human_bytes(full),
                            human_bytes(budget.bytes)
                        ),
                    });
                    continue;
                }
                on(SweepEvent::Started {
                    basis: basis.name(),
                    level,
                    eps: e,
                });
                let p = point(config, &world, basis, level, e, fl);
                on(SweepEvent::Solved(&p));
                if p.seconds > budget.seconds {
                    stop = Some(format!(
                        "eps {} took {:.1} s (> budget {:.0} s)",
                        e, p.seconds, budget.seconds
                    ));
                }
                points.push(p);
            }
        }
    }
    (points, skipped)
}

/// The points of one (basis, level), coarsest eps first.
pub fn curve<'a>(points: &'a [Point], basis: &str, level: u8) -> Vec<&'a Point> {
    let mut c: Vec<&Point> = points
        .iter()
        .filter(|p| p.basis == basis && p.level == level)
        .collect();
    c.sort_by(|a, b| b.eps.total_cmp(&a.eps));
    c
}

/// The descending part of a curve (see the module docs).
pub fn descending_part<'a>(curve: &[&'a Point]) -> Vec<&'a Point> {
    let Some(last) = curve.last() else {
        return Vec::new();
    };
    let finest = last.relative_l1_error;
    let start = curve
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.relative_l1_error.total_cmp(&b.1.relative_l1_error))
        .map(|(i, _)| i)
        .unwrap_or(0);
    curve[start..]
        .iter()
        .take_while(|p| p.relative_l1_error > PLATEAU_FACTOR * finest)
        .copied()
        .collect()
}

/// Least-squares slope of `ln y` against `ln x`.
pub fn loglog_slope(xy: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = xy
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// A fitted slope of one basis at one level.
#[derive(Debug, Clone)]
pub struct Slope {
    pub basis: String,
    pub level: u8,
    /// d ln(error) / d ln(x), or None with fewer than two points.
    pub slope: Option<f64>,
    pub points: usize,
    /// x = links (true) or kernel evaluations (false).
    pub against_links: bool,
}

/// Slopes of each basis's descending part at `level`, against links or
/// kernel evaluations.
pub fn slopes(points: &[Point], bases: &[String], level: u8, against_links: bool) -> Vec<Slope> {
    bases
        .iter()
        .map(|b| {
            let c = curve(points, b, level);
            let d = descending_part(&c);
            let xy: Vec<(f64, f64)> = d
                .iter()
                .map(|p| {
                    let x = if against_links {
                        p.links as f64
                    } else {
                        p.kernel_evaluations as f64
                    };
                    (x, p.relative_l1_error)
                })
                .collect();
            Slope {
                basis: b.clone(),
                level,
                slope: loglog_slope(&xy),
                points: d.len(),
                against_links,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let xy: Vec<(f64, f64)> = (1..6)
            .map(|i| (10f64.powi(i), 3.0 * 10f64.powi(-2 * i)))
            .collect();
        assert!((loglog_slope(&xy).unwrap() + 2.0).abs() < 1e-12);
    }

    #[test]
    fn descending_part_stops_at_the_plateau() {
        let mk = |eps: f64, links: u64, err: f64| Point {
            basis: "haar".into(),
            level: 3,
            eps,
            links,
            kernel_evaluations: links,
            relative_l1_error: err,
            floor_l1_error: 0.0,
            seconds: 0.0,
        };
        let pts = [
            mk(1e-1, 10, 0.5),
            mk(1e-2, 20, 0.8),
            mk(1e-3, 40, 0.4),
            mk(1e-4, 80, 0.2),
            mk(1e-5, 160, 0.11),
            mk(0.0, 320, 0.1),
        ];
        let c: Vec<&Point> = pts.iter().collect();
        let d = descending_part(&c);
        assert_eq!(d.iter().map(|p| p.links).collect::<Vec<_>>(), [20, 40, 80]);
    }
}
