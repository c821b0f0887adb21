//! The bottom-up against top-down comparison of `flatland compare`, and the
//! fine dense reference flatland errors are measured against. A solve's own
//! outputs are the library's ([`crate::flatland::stats`]).

use std::path::Path;
use std::time::Instant;

use crate::flatland::{solve_scene, FlatlandSolve, Options, Projection, Scene};
use crate::hierarchy::Solution;
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::{line_plot, LinePlot, Series};

pub use crate::flatland::stats::{
    leaves_in_order, link_rects, solution_series, write_samples_csv, POINTS_PER_LEAF,
};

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
pub fn reference_solution(scene: &Scene, level: u8) -> Solution<crate::hierarchy::Interval> {
    let mut c = Options::new(crate::basis::Basis::from_name("m2").expect("m2 exists"));
    c.projection = Projection::Dense;
    c.max_level = level;
    c.tol = 1e-10;
    solve_scene(scene, &c, u128::MAX)
        .expect("reference fits")
        .solution
}

/// Relative L1 error of `a` against `b` over every segment.
pub fn scene_l1(
    scene: &Scene,
    a: &Solution<crate::hierarchy::Interval>,
    b: &Solution<crate::hierarchy::Interval>,
    level: u8,
) -> f64 {
    let all: Vec<usize> = (0..scene.segments.len()).collect();
    let areas: Vec<f64> = scene.segments.iter().map(|s| s.length()).collect();
    a.relative_l1(b, &all, &areas, level)
}

/// Sweeps eps for bottom-up and top-down at one finest level.
pub fn compare_study(
    scene: &Scene,
    cfg: &CompareConfig,
    progress: &mut dyn FnMut(String),
    reference: Option<&Solution<crate::hierarchy::Interval>>,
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
        let mut c = Options::new(cfg.basis.clone());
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

/// The §6 claim row of the bottom-up/top-down comparison (claim, paper,
/// measured, holds), read back from `flatland_compare_m2.csv` in `out` as
/// the notebook's flatland part wrote it.
pub fn compare_claim(out: &Path) -> super::notebook::Claim {
    let file = "flatland_compare_m2.csv";
    let row = match read_compare(&out.join(file)) {
        Ok(rows) if !rows.is_empty() => {
            let of = |m: &str| -> Vec<&ReadRow> { rows.iter().filter(|r| r.method == m).collect() };
            let (bu, td) = (of("bottom-up"), of("top-down"));
            let bu_max = bu.iter().map(|r| r.kernel_evaluations).max().unwrap_or(0);
            let td_min = td.iter().map(|r| r.kernel_evaluations).min().unwrap_or(0);
            let td_max = td.iter().map(|r| r.kernel_evaluations).max().unwrap_or(0);
            let finest = |v: &[&ReadRow]| {
                v.iter()
                    .min_by(|a, b| a.eps.total_cmp(&b.eps))
                    .map(|r| {
                        format!(
                            "{} coefficients, error {:.2e}, {:.3} s",
                            r.coefficients, r.error, r.seconds
                        )
                    })
                    .unwrap_or_default()
            };
            let eps_min = td.iter().map(|r| r.eps).fold(f64::INFINITY, f64::min);
            (
                format!(
                    "M2, closed room: bottom-up evaluates the kernel {bu_max} times at every eps; top-down \
                     {td_min} (loosest eps) to {td_max} (eps = {}), {:.0}× to {:.0}× fewer. At eps = {}: \
                     bottom-up {}; top-down {} ({file})",
                    fmt_f64(eps_min),
                    bu_max as f64 / td_min.max(1) as f64,
                    bu_max as f64 / td_max.max(1) as f64,
                    fmt_f64(eps_min),
                    finest(&bu),
                    finest(&td)
                ),
                Some(!bu.is_empty() && !td.is_empty() && td_max < bu_max),
            )
        }
        Ok(_) => (format!("{file} has no rows"), None),
        Err(e) => (format!("{file} not read: {e}"), None),
    };
    (
        "§6: the top-down oracle avoids the bottom-up projection's quadratic cost".into(),
        "bottom-up needs every kernel entry (O(n²)); the oracle predicts the significant terms"
            .into(),
        row.0,
        row.1,
    )
}

/// A row of compare.csv as [`compare_claim`] reads it back.
struct ReadRow {
    method: String,
    eps: f64,
    coefficients: u64,
    kernel_evaluations: u64,
    seconds: f64,
    error: f64,
}

fn read_compare(path: &Path) -> anyhow::Result<Vec<ReadRow>> {
    let mut r = csv::Reader::from_path(path)?;
    let h = r.headers()?.clone();
    let col = |name: &str| {
        h.iter()
            .position(|c| c == name)
            .ok_or_else(|| anyhow::anyhow!("no column {name}"))
    };
    let (m, e, c, k, s, err) = (
        col("method")?,
        col("eps")?,
        col("coefficients")?,
        col("kernel_evaluations")?,
        col("seconds")?,
        col("relative_l1_vs_reference")?,
    );
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec?;
        let get = |i: usize| rec.get(i).unwrap_or_default();
        rows.push(ReadRow {
            method: get(m).to_string(),
            eps: get(e).parse()?,
            coefficients: get(c).parse()?,
            kernel_evaluations: get(k).parse()?,
            seconds: get(s).parse()?,
            error: get(err).parse()?,
        });
    }
    Ok(rows)
}
