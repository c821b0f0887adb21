//! The figures of the bottom-up against top-down comparison on one matrix
//! ([`super::projection`]): the two panels in the (s, t) square, the kernel
//! error against retained coefficients, their CSVs, and the notebook entry.
//!
//! Files (stem `flatland_projection`):
//! * `_panels.png/.csv`: top-down links (mean of k over each square) and the
//!   same number of bottom-up coefficients on their supports;
//! * `_error.png/.csv`: ‖K − K̂‖_F/‖K‖_F against retained coefficients;
//! * `_matched.csv`: both errors at each top-down eps, at equal counts.

use std::path::Path;

use super::notebook::Claim;
use super::notebook::Entry;
use super::projection::{error_study, panels, ErrorConfig, ErrorPoint, Method, Panels};
use crate::basis::Basis;
use crate::flatland::Scene;
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::lines::series_color;
use crate::plot::{
    panel_grid_plot, Curve, Panel, PanelGrid, Patch, SquarePanel, SquaresPlot, Stroke,
};
use crate::plot::{squares_plot, Corner};

/// What the figures show.
#[derive(Debug, Clone)]
pub struct ProjectionFigures {
    /// Receiver and source segment.
    pub pair: (usize, usize),
    pub panel_basis: Basis,
    pub panel_n: usize,
    pub panel_eps: f64,
    pub bases: Vec<Basis>,
    pub error_n: usize,
    pub eps: Vec<f64>,
}

impl ProjectionFigures {
    /// The notebook's settings (quick: n = 128 and five eps).
    pub fn notebook(pair: (usize, usize), quick: bool) -> ProjectionFigures {
        let b = |s: &str| Basis::from_name(s).expect("known basis");
        ProjectionFigures {
            pair,
            panel_basis: b("m2"),
            panel_n: 128,
            panel_eps: 1e-4,
            bases: vec![b("haar"), b("m2"), b("f2")],
            error_n: if quick { 128 } else { 256 },
            eps: if quick {
                vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6]
            } else {
                vec![
                    3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7,
                ]
            },
        }
    }
}

/// What was measured, for captions and claims.
#[derive(Debug, Clone)]
pub struct ProjectionSummary {
    pub panels: Panels,
    pub points: Vec<ErrorPoint>,
}

impl ProjectionSummary {
    /// (basis, eps, links, coefficients, top-down error, bottom-up error).
    pub fn matched(&self) -> Vec<(String, f64, usize, usize, f64, f64)> {
        self.points
            .iter()
            .filter(|p| p.method == Method::TopDown)
            .filter_map(|td| {
                let bu = self.points.iter().find(|p| {
                    p.method == Method::BottomUp
                        && p.basis == td.basis
                        && p.eps == td.eps
                        && p.coefficients == td.coefficients
                })?;
                Some((
                    td.basis.clone(),
                    td.eps?,
                    td.links?,
                    td.coefficients,
                    td.error,
                    bu.error,
                ))
            })
            .collect()
    }
}

/// Runs both studies and writes every file into `out`.
pub fn write_projection_figures(
    out: &Path,
    scene: &Scene,
    cfg: &ProjectionFigures,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<ProjectionSummary> {
    let (recv, src) = cfg.pair;
    progress(format!(
        "projection panels: {} n = {}",
        cfg.panel_basis.name(),
        cfg.panel_n
    ));
    let p = panels(
        scene,
        &cfg.panel_basis,
        cfg.panel_n,
        cfg.panel_eps,
        recv,
        src,
    )?;
    let names = (
        scene.segments[recv].name.as_str(),
        scene.segments[src].name.as_str(),
    );
    write_panels(out, "flatland_projection_panels", &p, names)?;
    let mut points = Vec::new();
    for basis in &cfg.bases {
        let e = ErrorConfig {
            basis: basis.clone(),
            n: cfg.error_n,
            eps: cfg.eps.clone(),
            recv,
            src,
        };
        points.extend(error_study(scene, &e, progress)?);
    }
    let summary = ProjectionSummary { panels: p, points };
    write_errors(out, "flatland_projection", &summary, cfg.error_n, names)?;
    Ok(summary)
}

fn write_panels(out: &Path, stem: &str, p: &Panels, names: (&str, &str)) -> anyhow::Result<()> {
    // One row per square: method, level, its extent, then the link's mean
    // of k (top-down) or the support's kept count (bottom-up).
    let row = |method: &str, level: u32, sq: [f64; 4], mean: String, kept: String| {
        let mut r = vec![method.to_string(), level.to_string()];
        r.extend(sq.map(fmt_f64));
        r.extend([mean, kept]);
        r
    };
    let mut rows = Vec::new();
    for l in &p.links {
        let sq = [l.s0, l.s1, l.t0, l.t1];
        rows.push(row("top-down", l.level, sq, fmt_f64(l.mean), String::new()));
    }
    for s in &p.supports {
        let sq = [s.s0, s.s1, s.t0, s.t1];
        rows.push(row(
            "bottom-up",
            s.level,
            sq,
            String::new(),
            s.kept.to_string(),
        ));
    }
    write_csv_atomic(
        &out.join(format!("{stem}.csv")),
        Some(&[
            "method",
            "level",
            "s0",
            "s1",
            "t0",
            "t1",
            "mean_kernel",
            "kept_coefficients",
        ]),
        rows,
    )?;
    let max_abs = p.supports.iter().map(|s| s.max_abs).fold(0.0, f64::max);
    let m2 = p.kept / p.links.len().max(1);
    let patch = |[s0, s1, t0, t1]: [f64; 4], value: f64| Patch {
        s0,
        s1,
        t0,
        t1,
        value,
    };
    let td: Vec<Patch> = p
        .links
        .iter()
        .map(|l| patch([l.s0, l.s1, l.t0, l.t1], l.mean))
        .collect();
    let bu: Vec<Patch> = p
        .supports
        .iter()
        .map(|s| patch([s.s0, s.s1, s.t0, s.t1], s.max_abs / max_abs))
        .collect();
    let decades = |v: &[Patch]| {
        let (lo, hi) = v
            .iter()
            .filter(|q| q.value > 0.0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                (a.min(q.value.log10()), b.max(q.value.log10()))
            });
        (lo.is_finite() && hi > lo).then_some((lo, hi))
    };
    let (dtd, dbu) = (decades(&td), decades(&bu));
    let zoom = 8.0;
    let view = (1.0 - 1.0 / zoom, 1.0, 0.0, 1.0 / zoom);
    let td_label = "mean of k = ρ G L over the link's square";
    let bu_label = "largest kept |c| / max|c| on the support (finer on top)";
    let plot = SquaresPlot {
        title: format!(
            "Top-down links against bottom-up coefficients, one kernel ({}, n = {})",
            p.basis, p.n
        ),
        subtitle: format!(
            "{} ← {} of the room; equal counts: {} links × {m2} = {} coefficients on each side",
            names.0,
            names.1,
            p.links.len(),
            p.kept
        ),
        info: Some(format!(
            "top-down eps = {:e} (brightness-weighted oracle); bottom-up keeps the {} largest |c| (|c| ≥ {:.2e}·max|c|): the two eps differ, the counts match",
            p.eps, p.kept, p.threshold
        )),
        panels: vec![
            SquarePanel {
                label: format!("top-down: {} links (--split both)", p.links.len()),
                patches: td.clone(),
                colour_label: td_label.into(),
                view: None,
                decades: dtd,
            },
            SquarePanel {
                label: format!(
                    "bottom-up: {} coefficients on {} supports",
                    p.kept,
                    p.supports.len()
                ),
                patches: bu.clone(),
                colour_label: bu_label.into(),
                view: None,
                decades: dbu,
            },
            SquarePanel {
                label: format!("top-down, the corner ×{zoom}: s ≥ {}, t ≤ {}", view.0, view.3),
                patches: td,
                colour_label: td_label.into(),
                view: Some(view),
                decades: dtd,
            },
            SquarePanel {
                label: format!("bottom-up, the corner ×{zoom}: s ≥ {}, t ≤ {}", view.0, view.3),
                patches: bu,
                colour_label: bu_label.into(),
                view: Some(view),
                decades: dbu,
            },
        ],
        columns: 2,
        footer: vec![
            format!(
                "‖K − K_N‖_F / ‖K‖_F (K_N rebuilt from the N coefficients): top-down {:.3e}, bottom-up {:.3e}.  The walls meet at s = 1, t = 0 (bottom left).",
                p.top_down_error, p.bottom_up_error
            ),
            "Left: each link is one block of K (a leaf of a quadtree over the square). Right: a kept φψ/ψφ/ψψ coefficient lives on the square of its node pair,".into(),
            "so the supports are the quadtree's internal nodes: bottom-up chooses them by size of coefficient, top-down by the oracle.".into(),
            "k is homogeneous of degree −1 in (1 − s, t), so its coefficients do not change from a level to the next: the bottom-up zoom repeats".into(),
            "the whole square, and each level adds the same coefficients (the log n growth of the O(n) study). The oracle's absolute eps is not scale-free.".into(),
        ],
    };
    squares_plot(&out.join(format!("{stem}.png")), &plot)?;
    Ok(())
}

fn write_errors(
    out: &Path,
    stem: &str,
    s: &ProjectionSummary,
    n: usize,
    names: (&str, &str),
) -> anyhow::Result<()> {
    write_csv_atomic(
        &out.join(format!("{stem}_error.csv")),
        Some(&[
            "basis",
            "method",
            "eps",
            "links",
            "coefficients",
            "relative_frobenius_error",
        ]),
        s.points.iter().map(|p| {
            vec![
                p.basis.clone(),
                p.method.name().into(),
                p.eps.map(fmt_f64).unwrap_or_default(),
                p.links.map(|l| l.to_string()).unwrap_or_default(),
                p.coefficients.to_string(),
                fmt_f64(p.error),
            ]
        }),
    )?;
    let matched = s.matched();
    write_csv_atomic(
        &out.join(format!("{stem}_matched.csv")),
        Some(&[
            "basis",
            "eps",
            "links",
            "coefficients",
            "top_down_error",
            "bottom_up_error",
            "ratio",
        ]),
        matched.iter().map(|m| {
            vec![
                m.0.clone(),
                fmt_f64(m.1),
                m.2.to_string(),
                m.3.to_string(),
                fmt_f64(m.4),
                fmt_f64(m.5),
                fmt_f64(m.4 / m.5),
            ]
        }),
    )?;
    let mut bases: Vec<String> = Vec::new();
    for p in &s.points {
        if !bases.contains(&p.basis) {
            bases.push(p.basis.clone());
        }
    }
    let max_td = s
        .points
        .iter()
        .filter(|p| p.method == Method::TopDown && p.error > 0.0)
        .map(|p| p.coefficients)
        .max()
        .unwrap_or(1);
    let mut curves = Vec::new();
    for (i, b) in bases.iter().enumerate() {
        let colour = series_color(i);
        let mut td: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| &p.basis == b && p.method == Method::TopDown)
            .map(|p| (p.coefficients as f64, p.error))
            .collect();
        td.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut bu: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| {
                &p.basis == b
                    && p.method == Method::BottomUp
                    && p.error > 1e-12
                    && p.coefficients <= 2 * max_td
            })
            .map(|p| (p.coefficients as f64, p.error))
            .collect();
        bu.sort_by(|a, b| a.0.total_cmp(&b.0));
        curves.push(Curve {
            name: format!("{b} top-down (eps sweep)"),
            points: td,
            colour,
            stroke: Stroke::Solid,
            width: 2,
            marker: true,
        });
        curves.push(Curve {
            name: format!("{b} bottom-up (best N)"),
            points: bu,
            colour,
            stroke: Stroke::Dashed,
            width: 2,
            marker: false,
        });
    }
    let plot = PanelGrid {
        title: format!("Kernel error against retained coefficients, n = {n}"),
        subtitle: format!(
            "{} ← {} of the room: ‖K − K_N‖_F / ‖K‖_F, K_N rebuilt from N coefficients, on the {n}·M × {n}·M finest-level matrix",
            names.0, names.1
        ),
        info: Some(
            "top-down: links·M² coefficients of a --split both solve at each eps; bottom-up: the N largest non-standard coefficients"
                .into(),
        ),
        columns: 1,
        panel_size: (980, 660),
        panels: vec![Panel {
            title: String::new(),
            x_label: "retained coefficients N".into(),
            y_label: "relative Frobenius error".into(),
            log_x: true,
            log_y: true,
            curves,
            headroom: 0.0,
            legend: Corner::LowerLeft,
        }],
        footer: vec![
            "Haar and M2 are orthonormal: the top-down matrix is the orthogonal projection of K onto N non-standard functions".into(),
            "(the links' quadtree), and keeping the N largest coefficients is the best N-term choice, so bottom-up ≤ top-down.".into(),
            "F2 is not orthonormal: there the comparison is only measured.".into(),
        ],
    };
    panel_grid_plot(&out.join(format!("{stem}_error.png")), &plot)?;
    Ok(())
}

/// The notebook entries and the claim row.
pub fn notebook(
    out: &Path,
    scene: &Scene,
    quick: bool,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<(Vec<Entry>, Vec<Claim>)> {
    let (rn, sn) = super::projection::CORNER_PAIR;
    let idx = |name: &str| {
        super::projection::segment_index(scene, name)
            .ok_or_else(|| anyhow::anyhow!("the room has no segment named `{name}`"))
    };
    let pair = (idx(rn)?, idx(sn)?);
    let cfg = ProjectionFigures::notebook(pair, quick);
    let s = write_projection_figures(out, scene, &cfg, progress)?;
    let matched = s.matched();
    let orthonormal = |b: &str| b == "haar" || b == "m2";
    let holds = !matched.is_empty()
        && matched
            .iter()
            .filter(|m| orthonormal(&m.0))
            .all(|m| m.5 <= m.4 * (1.0 + 1e-9));
    let pick = |b: &str| {
        matched
            .iter()
            .filter(|m| m.0 == b)
            .map(|m| {
                format!(
                    "eps {}: N = {} → top-down {:.2e}, bottom-up {:.2e}",
                    fmt_f64(m.1),
                    m.3,
                    m.4,
                    m.5
                )
            })
            .collect::<Vec<_>>()
    };
    let ratio_range = |b: &str| {
        let r: Vec<f64> = matched
            .iter()
            .filter(|m| m.0 == b && m.5 > 0.0)
            .map(|m| m.4 / m.5)
            .collect();
        let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = r.iter().copied().fold(0.0, f64::max);
        format!("{b}: top-down/bottom-up error {lo:.1}–{hi:.1}×")
    };
    let ratios = ["haar", "m2", "f2"]
        .iter()
        .map(|b| ratio_range(b))
        .collect::<Vec<_>>()
        .join("; ");
    let claim = (
        format!(
            "At equal retained coefficients, bottom-up thresholding has a smaller kernel error than top-down (--split both), corner pair {rn} ← {sn}, n = {}",
            cfg.error_n
        ),
        "bottom-up is the yardstick of the oracle's choices (§6): best N-term in an orthonormal basis".into(),
        format!(
            "{ratios} over eps {}…{} (haar and m2 must be ≥ 1; f2 is not orthonormal, reported only)",
            fmt_f64(cfg.eps[0]),
            fmt_f64(cfg.eps[cfg.eps.len() - 1])
        ),
        Some(holds),
    );
    let p = &s.panels;
    let command = format!(
        "wavrad flatland project-pair --scene flatland_scenes/room.json --pair {},{} --n {}{} --out out/project-pair",
        pair.0,
        pair.1,
        cfg.error_n,
        if quick { " --quick" } else { "" }
    );
    let entries = vec![
        Entry {
            image: "flatland_projection_panels.png".into(),
            csv: vec!["flatland_projection_panels.csv".into()],
            title: "Bottom-up against top-down on one matrix: links and kept coefficients".into(),
            paper: "§6.2: the oracle predicts which interactions matter and links them directly; §6.1 (bottom-up) \
                    computes every coefficient and keeps the large ones. Fig 8 shows the top-down patterns."
                .into(),
            measured: format!(
                "{} ← {} ({}, n = {}): top-down at eps = {:e} makes {} links = {} coefficients, error {:.3e}; \
                 the {} largest bottom-up coefficients (|c| ≥ {:.2e}·max) lie on {} supports, error {:.3e}. \
                 Both refine into the shared corner (s = 1, t = 0); the supports of the kept details are the \
                 internal nodes of a quadtree, the links its leaves. The kernel is homogeneous of degree −1 about the \
                 corner, so the bottom-up pattern zoomed ×8 repeats the whole square: every level holds the same \
                 coefficients.",
                rn,
                sn,
                p.basis,
                p.n,
                p.eps,
                p.links.len(),
                p.kept,
                p.top_down_error,
                p.kept,
                p.threshold,
                p.supports.len(),
                p.bottom_up_error
            ),
            command: command.clone(),
        },
        Entry {
            image: "flatland_projection_error.png".into(),
            csv: vec![
                "flatland_projection_error.csv".into(),
                "flatland_projection_matched.csv".into(),
            ],
            title: "Kernel error against retained coefficients: bottom-up and top-down".into(),
            paper: "(the comparison §6 implies) a complete set of --split both links of a pair tiles the (s, t) square \
                    with dyadic squares; the piecewise polynomials on them are spanned by the root φφ and the φψ, ψφ, ψψ \
                    of the internal nodes (M² + 3M²·internal = M²·links), so top-down K̂ is the projection onto \
                    N = links·M² non-standard functions, and bottom-up keeps the N largest: best N-term."
                .into(),
            measured: format!(
                "‖K − K̂‖_F/‖K‖_F at n = {}. {ratios}. haar: {}. m2: {}. f2: {}.",
                cfg.error_n,
                pick("haar").join("; "),
                pick("m2").join("; "),
                pick("f2").join("; ")
            ),
            command,
        },
    ];
    Ok((entries, vec![claim]))
}
