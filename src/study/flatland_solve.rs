//! Flatland solve outputs and the bottom-up against top-down comparison.
//!
//! `solution.csv` samples the radiosity reconstructed from the basis
//! functions at 64 points per leaf element; `stats.json` records the
//! configuration and the work counters; `links.png` draws every top-down link
//! as a rectangle in the (s, t) square of its surface pair (Fig 8).

use std::path::Path;
use std::time::Instant;

use crate::colour::{radiosity_columns, radiosity_header};
use crate::flatland::{solve_scene, FlatlandSolve, Projection, Scene, SolveConfig};
use crate::hierarchy::{Domain, Interval, NodeKey, Solution};
use crate::io::{fmt_f64, write_atomic, write_csv_atomic};
use crate::plot::{line_plot, links_plot, LinePlot, LinkRect, LinksPlot, Series};

/// Points per leaf element in `solution.csv`.
pub const POINTS_PER_LEAF: usize = 64;

/// The leaves of `surface`, ordered along the parameter.
pub fn leaves_in_order(sol: &Solution<Interval>, surface: usize) -> Vec<NodeKey> {
    let t = &sol.tree;
    let mut keys: Vec<NodeKey> = t
        .surface_nodes(surface)
        .into_iter()
        .filter(|&id| t.nodes[id as usize].first_child.is_none())
        .map(|id| t.nodes[id as usize].key)
        .collect();
    keys.sort_by(|&a, &b| Interval::param_box(a).0[0].total_cmp(&Interval::param_box(b).0[0]));
    keys
}

/// `(segment, s, x, y, radiosity)` samples of a solution.
pub fn samples(scene: &Scene, sol: &Solution<Interval>) -> Vec<(usize, f64, [f64; 2], f64)> {
    let mut out = Vec::new();
    for (i, seg) in scene.segments.iter().enumerate() {
        for key in leaves_in_order(sol, i) {
            let (lo, w) = Interval::param_box(key);
            for k in 0..POINTS_PER_LEAF {
                let s = lo[0] + w * (k as f64 + 0.5) / POINTS_PER_LEAF as f64;
                out.push((i, s, seg.point(s), sol.eval(i, [s, 0.0])));
            }
        }
    }
    out
}

/// The radiosity of each segment as one plot series, named after it: every
/// leaf element's piece is sampled at [`POINTS_PER_LEAF`] points from just
/// inside its left end to just inside its right end, and the pieces are
/// separated by a NaN point, which breaks the drawn curve. The bases are
/// discontinuous between elements, so a jump there shows as a step between
/// two pieces, never as a line drawn across it.
pub fn solution_series(scene: &Scene, sol: &Solution<Interval>) -> Vec<Series> {
    scene
        .segments
        .iter()
        .enumerate()
        .map(|(i, seg)| {
            let mut pts = Vec::new();
            for key in leaves_in_order(sol, i) {
                if !pts.is_empty() {
                    pts.push((f64::NAN, f64::NAN));
                }
                let (lo, w) = Interval::param_box(key);
                let inset = 1e-9;
                for k in 0..POINTS_PER_LEAF {
                    let f = k as f64 / (POINTS_PER_LEAF - 1) as f64;
                    let s = lo[0] + w * (inset + (1.0 - 2.0 * inset) * f);
                    pts.push((s, sol.eval(i, [s, 0.0])));
                }
            }
            Series::new(seg.name.clone(), pts, false)
        })
        .collect()
}

/// Writes [`samples`] as `segment,s,x,y,radiosity`, or for colour solves
/// (one solution per channel, sharing one tree) as
/// `segment,s,x,y,radiosity,r,g,b` with `radiosity` the Rec. 709 luminance.
pub fn write_samples_csv(
    path: &Path,
    scene: &Scene,
    channels: &[Solution<Interval>],
) -> std::io::Result<()> {
    let pts: Vec<_> = channels.iter().map(|sol| samples(scene, sol)).collect();
    let mut header = vec!["segment", "s", "x", "y"];
    header.extend(radiosity_header(channels.len()));
    write_csv_atomic(
        path,
        Some(&header),
        (0..pts[0].len()).map(|k| {
            let (i, s, p, _) = pts[0][k];
            let mut row = vec![
                scene.segments[i].name.clone(),
                fmt_f64(s),
                fmt_f64(p[0]),
                fmt_f64(p[1]),
            ];
            let values: Vec<f64> = pts.iter().map(|c| c[k].3).collect();
            row.extend(radiosity_columns(&values).into_iter().map(fmt_f64));
            row
        }),
    )
}

/// stats.json (DESIGN's fields, plus the configuration).
#[derive(Debug, serde::Serialize)]
pub struct Stats<'a> {
    pub scene: String,
    #[serde(flatten)]
    pub config: &'a SolveConfig,
    pub links: u64,
    pub kernel_evaluations: u64,
    pub visibility_rays: u64,
    pub leaves: u64,
    pub iterations: u64,
    pub refine_passes: u64,
    pub refine_seconds: f64,
    pub solve_seconds: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_coefficients: Option<usize>,
    pub converged: bool,
}

/// Link rectangles of a top-down solve, and the surface pairs to show
/// (at most 16, those with the most links, in (receiver, source) order).
pub fn link_rects(r: &FlatlandSolve) -> (Vec<LinkRect>, Vec<(usize, usize)>) {
    let rects: Vec<LinkRect> = r
        .links
        .iter()
        .map(|l| {
            let (a, w) = Interval::param_box(l.recv);
            let (b, v) = Interval::param_box(l.src);
            LinkRect {
                recv: l.recv.surface(),
                src: l.src.surface(),
                s0: a[0],
                s1: a[0] + w,
                t0: b[0],
                t1: b[0] + v,
            }
        })
        .collect();
    let mut counts: std::collections::BTreeMap<(usize, usize), usize> = Default::default();
    for l in &rects {
        *counts.entry((l.recv, l.src)).or_default() += 1;
    }
    let mut pairs: Vec<((usize, usize), usize)> = counts.into_iter().collect();
    pairs.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut chosen: Vec<(usize, usize)> = pairs.into_iter().take(16).map(|p| p.0).collect();
    chosen.sort();
    (rects, chosen)
}

/// Writes solution.csv, stats.json, solution.png and (top-down) links.png.
pub fn write_solve_outputs(
    out: &Path,
    scene_name: &str,
    scene: &Scene,
    config: &SolveConfig,
    r: &FlatlandSolve,
) -> anyhow::Result<()> {
    write_samples_csv(&out.join("solution.csv"), scene, &r.channels)?;
    let c = &r.counters;
    let stats = Stats {
        scene: scene_name.to_string(),
        config,
        links: c.links,
        kernel_evaluations: c.kernel_evaluations,
        visibility_rays: c.visibility_rays,
        leaves: c.leaves,
        iterations: c.iterations,
        refine_passes: c.refine_passes,
        refine_seconds: c.refine_seconds,
        solve_seconds: c.solve_seconds,
        coefficients: r.coefficients.map(|x| x.0),
        total_coefficients: r.coefficients.map(|x| x.1),
        converged: r.converged,
    };
    write_atomic(
        &out.join("stats.json"),
        (serde_json::to_string_pretty(&stats)? + "\n").as_bytes(),
    )?;
    let series = solution_series(scene, &r.solution);
    line_plot(
        &out.join("solution.png"),
        &LinePlot {
            title: format!(
                "Radiosity along each segment ({}, {}, eps = {:e}, L = {})",
                config.basis.name(),
                config.projection.name(),
                config.eps,
                config.max_level
            ),
            x_label: "segment parameter s".into(),
            y_label: "radiosity B".into(),
            series,
            notes: vec![format!("{} links, {} leaves", c.links, c.leaves)],
            ..LinePlot::default()
        },
    )?;
    if config.projection == Projection::TopDown && !r.links.is_empty() {
        let (links, pairs) = link_rects(r);
        links_plot(
            &out.join("links.png"),
            &LinksPlot {
                title: format!(
                    "Top-down links ({}, eps = {:e})",
                    config.basis.name(),
                    config.eps
                ),
                subtitle:
                    "each link is a rectangle in the (s, t) square of its receiver ← source pair"
                        .into(),
                surfaces: scene.segments.iter().map(|s| s.name.clone()).collect(),
                pairs,
                links,
            },
        )?;
    }
    Ok(())
}

/// What `flatland compare` sweeps.
#[derive(Debug, Clone)]
pub struct CompareConfig {
    pub basis: crate::basis::Basis,
    pub max_level: u8,
    pub eps: Vec<f64>,
    pub reference_level: u8,
}

/// One row of compare.csv.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CompareRow {
    pub method: String,
    pub eps: f64,
    /// Retained coefficients (bottom-up) or link coefficients M²·links (top-down).
    pub coefficients: u64,
    pub kernel_evaluations: u64,
    pub seconds: f64,
    pub error_vs_dense: f64,
    pub error_vs_reference: f64,
}

/// The comparison's rows.
#[derive(Debug, Clone)]
pub struct CompareStudy {
    pub basis: String,
    pub max_level: u8,
    pub reference_level: u8,
    pub rows: Vec<CompareRow>,
}

/// The fine dense M2 reference at `level`.
pub fn reference_solution(scene: &Scene, level: u8) -> Solution<Interval> {
    let mut c = SolveConfig::new(crate::basis::Basis::from_name("m2").expect("m2 exists"));
    c.projection = Projection::Dense;
    c.max_level = level;
    c.tol = 1e-10;
    solve_scene(scene, &c, u128::MAX)
        .expect("reference fits")
        .solution
}

/// Relative L1 error of `a` against `b` over every segment.
pub fn scene_l1(scene: &Scene, a: &Solution<Interval>, b: &Solution<Interval>, level: u8) -> f64 {
    let all: Vec<usize> = (0..scene.segments.len()).collect();
    let areas: Vec<f64> = scene.segments.iter().map(|s| s.length()).collect();
    a.relative_l1(b, &all, &areas, level)
}

/// Sweeps eps for bottom-up and top-down at one finest level.
pub fn compare_study(
    scene: &Scene,
    cfg: &CompareConfig,
    progress: &mut dyn FnMut(String),
    reference: Option<&Solution<Interval>>,
) -> anyhow::Result<CompareStudy> {
    let owned;
    let reference = match reference {
        Some(r) => r,
        None => {
            progress(format!(
                "dense M2 reference at n = {} per segment…",
                1u64 << cfg.reference_level
            ));
            owned = reference_solution(scene, cfg.reference_level);
            &owned
        }
    };
    let measure_level = cfg.reference_level.max(cfg.max_level);
    let run = |projection: Projection, eps: f64| -> anyhow::Result<(FlatlandSolve, f64)> {
        let mut c = SolveConfig::new(cfg.basis.clone());
        c.projection = projection;
        c.eps = eps;
        c.max_level = cfg.max_level;
        let t = Instant::now();
        let r = solve_scene(scene, &c, u128::MAX)?;
        Ok((r, t.elapsed().as_secs_f64()))
    };
    let (dense, dense_s) = run(Projection::Dense, 0.0)?;
    let m2 = (cfg.basis.m() * cfg.basis.m()) as u64;
    let mut rows = vec![CompareRow {
        method: "dense".into(),
        eps: 0.0,
        coefficients: dense.counters.links * m2,
        kernel_evaluations: dense.counters.kernel_evaluations,
        seconds: dense_s,
        error_vs_dense: 0.0,
        error_vs_reference: scene_l1(scene, &dense.solution, reference, measure_level),
    }];
    for &eps in &cfg.eps {
        progress(format!("eps = {eps:e}"));
        for projection in [Projection::BottomUp, Projection::TopDown] {
            let (r, secs) = run(projection, eps)?;
            let coefficients = match projection {
                Projection::BottomUp => r.coefficients.map(|c| c.0 as u64).unwrap_or(0),
                _ => r.counters.links * m2,
            };
            rows.push(CompareRow {
                method: match projection {
                    Projection::BottomUp => "bottom-up".into(),
                    _ => "top-down".into(),
                },
                eps,
                coefficients,
                kernel_evaluations: r.counters.kernel_evaluations,
                seconds: secs,
                error_vs_dense: scene_l1(scene, &r.solution, &dense.solution, cfg.max_level),
                error_vs_reference: scene_l1(scene, &r.solution, reference, measure_level),
            });
        }
    }
    Ok(CompareStudy {
        basis: cfg.basis.name().to_string(),
        max_level: cfg.max_level,
        reference_level: cfg.reference_level,
        rows,
    })
}

impl CompareStudy {
    /// compare.csv and compare.png (error against the reference vs retained
    /// coefficients, both projections, with the dense solution's error).
    pub fn write(&self, out: &Path, scene: &Scene) -> anyhow::Result<()> {
        self.write_as(out, "compare", scene)
    }

    /// As [`CompareStudy::write`], with file stem `stem`.
    pub fn write_as(&self, out: &Path, stem: &str, _scene: &Scene) -> anyhow::Result<()> {
        write_csv_atomic(
            &out.join(format!("{stem}.csv")),
            Some(&[
                "method",
                "eps",
                "coefficients",
                "kernel_evaluations",
                "seconds",
                "relative_l1_vs_dense",
                "relative_l1_vs_reference",
            ]),
            self.rows.iter().map(|r| {
                vec![
                    r.method.clone(),
                    fmt_f64(r.eps),
                    r.coefficients.to_string(),
                    r.kernel_evaluations.to_string(),
                    format!("{:.6}", r.seconds),
                    fmt_f64(r.error_vs_dense),
                    fmt_f64(r.error_vs_reference),
                ]
            }),
        )?;
        let series_of = |method: &str| -> Vec<(f64, f64)> {
            self.rows
                .iter()
                .filter(|r| r.method == method)
                .map(|r| (r.coefficients as f64, r.error_vs_reference))
                .collect()
        };
        let dense = self.rows.iter().find(|r| r.method == "dense");
        let mut series = vec![
            Series::new(
                "bottom-up (dense → PyramidUp → threshold)",
                series_of("bottom-up"),
                true,
            ),
            Series::new("top-down (oracle)", series_of("top-down"), true),
        ];
        if let Some(d) = dense {
            series.push(Series::new(
                "dense at the same L",
                vec![(d.coefficients as f64, d.error_vs_reference)],
                true,
            ));
        }
        line_plot(
            &out.join(format!("{stem}.png")),
            &LinePlot {
                title: format!(
                    "Bottom-up vs top-down projection ({}, L = {})",
                    self.basis, self.max_level
                ),
                x_label: "retained kernel coefficients".into(),
                y_label: format!(
                    "relative L1 error vs dense M2 at n = {}",
                    1u64 << self.reference_level
                ),
                log_x: true,
                log_y: true,
                series,
                notes: self
                    .rows
                    .iter()
                    .filter(|r| r.method != "dense")
                    .take(0)
                    .map(|r| format!("{} {:e}", r.method, r.eps))
                    .collect(),
                ..LinePlot::default()
            },
        )?;
        Ok(())
    }
}
