//! Figs 12–13: `perpendicular` at about the same number of interactions
//! (8000 in the paper) for Haar, F2 and F3 at h = 1/32.
//!
//! For each basis eps is bisected in log space (10 steps between 1e-9 and
//! 1e-1) for the link count nearest the target; of every eps tried the one
//! whose links are nearest (in ratio) is kept. Each eps tried is the
//! bisection point rounded to 3 significant digits, so the eps reported
//! (`1e-5`, not `9.999999999999997e-6`) is exactly the one solved with. The exact and computed
//! receiver radiosity are then sampled at the `grid × grid` cell centres.

use crate::basis::Basis;
use crate::quad::analytic::{exact_receiver, floor_l1_error, relative_l1_error};
use crate::quad::{QuadWorld, Scene};

use super::convergence::solve;

/// Bisection steps in log eps.
pub const STEPS: usize = 10;

/// One basis at its chosen eps.
#[derive(Debug, Clone)]
pub struct Run {
    pub basis: String,
    pub eps: f64,
    pub links: u64,
    pub kernel_evaluations: u64,
    pub relative_l1_error: f64,
    pub floor_l1_error: f64,
    /// Computed radiosity, `values[j * grid + i]` at `((i+½)/grid, (j+½)/grid)`.
    pub computed: Vec<f64>,
    /// Every (eps, links) tried.
    pub tried: Vec<(f64, u64)>,
}

/// The study's result.
#[derive(Debug, Clone)]
pub struct Study {
    pub config: String,
    pub level: u8,
    pub grid: usize,
    pub target: u64,
    /// Exact radiosity on the grid, same layout as [`Run::computed`].
    pub exact: Vec<f64>,
    pub runs: Vec<Run>,
}

/// Runs the study; `progress` sees each basis when done.
pub fn run(
    config: &str,
    bases: &[Basis],
    target: u64,
    level: u8,
    grid: usize,
    mut progress: impl FnMut(&Run),
) -> Study {
    let scene = Scene::builtin(config).expect("built-in configuration");
    let world = QuadWorld::new(scene.clone(), 0);
    let exact_fn = exact_receiver(config, &scene).expect("analytic configuration");
    let centre = |i: usize| (i as f64 + 0.5) / grid as f64;
    let mut exact = vec![0.0; grid * grid];
    for j in 0..grid {
        for i in 0..grid {
            exact[j * grid + i] = exact_fn([centre(i), centre(j)]);
        }
    }
    let mut runs = Vec::new();
    for basis in bases {
        // links decrease with eps: bisect ln eps.
        let (mut lo, mut hi) = (1e-9f64.ln(), 1e-1f64.ln());
        let mut best: Option<(
            f64,
            crate::hierarchy::HierarchicalSolve<crate::hierarchy::Square>,
        )> = None;
        let mut tried = Vec::new();
        let dist = |l: u64| ((l.max(1) as f64) / target as f64).ln().abs();
        for _ in 0..STEPS {
            let mid = 0.5 * (lo + hi);
            let eps = crate::io::round_sig(mid.exp(), 3);
            let hs = solve(&world, basis, level, eps);
            let links = hs.counters.links;
            tried.push((eps, links));
            if links > target {
                lo = mid;
            } else {
                hi = mid;
            }
            let better = best
                .as_ref()
                .is_none_or(|(_, b)| dist(links) < dist(b.counters.links));
            if better {
                best = Some((eps, hs));
            }
            if links == target {
                break;
            }
        }
        let (eps, hs) = best.expect("at least one step");
        let err = relative_l1_error(|u| hs.solution.eval(0, u), &exact_fn, level);
        let floor = floor_l1_error(basis, &exact_fn, level);
        let mut computed = vec![0.0; grid * grid];
        for j in 0..grid {
            for i in 0..grid {
                computed[j * grid + i] = hs.solution.eval(0, [centre(i), centre(j)]);
            }
        }
        let r = Run {
            basis: basis.name().to_string(),
            eps,
            links: hs.counters.links,
            kernel_evaluations: hs.counters.kernel_evaluations,
            relative_l1_error: err,
            floor_l1_error: floor,
            computed,
            tried,
        };
        progress(&r);
        runs.push(r);
    }
    Study {
        config: config.to_string(),
        level,
        grid,
        target,
        exact,
        runs,
    }
}

/// Writes `fig12_perpendicular_images.png` (the first two bases) with
/// `fig12_perpendicular_images.csv` (their computed grids), and
/// `fig13_heightfields.png` with `fig13_heightfields.csv` (exact and computed
/// grids of every basis) and `fig13_heightfields_runs.csv` (one row per basis),
/// into `out`.
pub fn write_outputs(out: &std::path::Path, s: &Study) -> anyhow::Result<()> {
    use crate::io::{fmt_f64, write_csv_atomic};
    use crate::plot::{
        heightfield_plot, image_plot, HeightPanel, HeightfieldPlot, ImagePanel, ImagePlot,
    };
    write_csv_atomic(
        &out.join("fig13_heightfields_runs.csv"),
        Some(&[
            "basis",
            "eps",
            "links",
            "kernel_evaluations",
            "relative_l1_error",
            "floor_l1_error",
            "target_links",
            "level",
        ]),
        s.runs.iter().map(|r| {
            vec![
                r.basis.clone(),
                fmt_f64(r.eps),
                r.links.to_string(),
                r.kernel_evaluations.to_string(),
                fmt_f64(r.relative_l1_error),
                fmt_f64(r.floor_l1_error),
                s.target.to_string(),
                s.level.to_string(),
            ]
        }),
    )?;
    let g = s.grid;
    let centre = |i: usize| (i as f64 + 0.5) / g as f64;
    let mut rows = Vec::new();
    for r in &s.runs {
        for j in 0..g {
            for i in 0..g {
                rows.push(vec![
                    r.basis.clone(),
                    fmt_f64(centre(i)),
                    fmt_f64(centre(j)),
                    fmt_f64(s.exact[j * g + i]),
                    fmt_f64(r.computed[j * g + i]),
                ]);
            }
        }
    }
    write_csv_atomic(
        &out.join("fig12_perpendicular_images.csv"),
        Some(&["basis", "u", "v", "computed"]),
        rows.iter()
            .take(2 * g * g)
            .map(|r| vec![r[0].clone(), r[1].clone(), r[2].clone(), r[4].clone()]),
    )?;
    write_csv_atomic(
        &out.join("fig13_heightfields.csv"),
        Some(&["basis", "u", "v", "exact", "computed"]),
        rows,
    )?;
    let h = format!("h = 1/{}", 1u32 << s.level);
    // Fig 12: receiver images, v = 0 (the emitter's edge) at the bottom.
    let panels: Vec<ImagePanel> = s
        .runs
        .iter()
        .take(2)
        .map(|r| {
            let mut img = vec![0.0; g * g];
            for j in 0..g {
                for i in 0..g {
                    img[(g - 1 - j) * g + i] = r.computed[j * g + i];
                }
            }
            ImagePanel {
                label: format!(
                    "{}: {} links, L1 error {:.2}%",
                    r.basis,
                    r.links,
                    100.0 * r.relative_l1_error
                ),
                width: g,
                height: g,
                values: img,
            }
        })
        .collect();
    image_plot(
        &out.join("fig12_perpendicular_images.png"),
        &ImagePlot {
            title: format!("Fig 12: computed receiver radiosity, {} ({h})", s.config),
            subtitle: format!(
                "about {} interactions each; emitter stands on the bottom edge (v = 0); no smoothing",
                s.target
            ),
            panels,
        },
    )?;
    // Fig 13: the exact height field and the error fields on one z range.
    let errs: Vec<Vec<f64>> = s
        .runs
        .iter()
        .map(|r| {
            r.computed
                .iter()
                .zip(&s.exact)
                .map(|(c, e)| c - e)
                .collect()
        })
        .collect();
    let m = errs
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-12);
    let mut hp = vec![HeightPanel {
        label: "exact radiosity".into(),
        nx: g,
        ny: g,
        values: s.exact.clone(),
        z_range: None,
    }];
    for (r, e) in s.runs.iter().zip(errs) {
        hp.push(HeightPanel {
            label: format!(
                "{} error (computed − exact), L1 {:.2}%",
                r.basis,
                100.0 * r.relative_l1_error
            ),
            nx: g,
            ny: g,
            values: e,
            z_range: Some((-m, m)),
        });
    }
    heightfield_plot(
        &out.join("fig13_heightfields.png"),
        &HeightfieldPlot {
            title: format!(
                "Fig 13: {} receiver, exact solution and errors ({h})",
                s.config
            ),
            subtitle: format!(
                "links: {}; error panels share z ∈ ±{:.3}",
                s.runs
                    .iter()
                    .map(|r| format!("{} {}", r.basis, r.links))
                    .collect::<Vec<_>>()
                    .join(", "),
                m
            ),
            panels: hp,
        },
    )?;
    Ok(())
}
