//! The O(n) study's runs, files and notebook entries ([`super::on_growth`]).
//!
//! Files (stem `flatland_on_growth`): `.csv` (every count), `_fits.csv`
//! (fitted exponents), `_levels.csv` (bottom-up significant coefficients per
//! level at the largest n), `.png` (bottom-up: corner and parallel pair per
//! row, one eps per column) and `_top_down.png` (links and leaves of the
//! room and of the parallel scene).

use std::path::Path;
use std::time::Instant;

use super::notebook::Claim;
use super::notebook::Entry;
use super::on_growth::{bottom_up_counts, fit_all, top_down_counts, Fit, GrowthRow, GROWTH_EPS};
use super::projection::{segment_index, CORNER_PAIR};
use crate::basis::Basis;
use crate::flatland::Scene;
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::lines::series_color;
use crate::plot::{panel_grid_plot, Corner, Curve, Panel, PanelGrid, Stroke};

const ROOM: &str = include_str!("../../flatland_scenes/room.json");
const PARALLEL: &str = include_str!("../../flatland_scenes/parallel.json");

/// What the study runs.
#[derive(Debug, Clone)]
pub struct GrowthConfig {
    /// (basis, largest n) per basis; n runs over powers of two from `min_n`.
    pub bases: Vec<(Basis, usize)>,
    pub min_n: usize,
    pub eps: Vec<f64>,
    /// Top-down finest levels L (n = 2^L).
    pub levels: Vec<u8>,
    /// Exponents are fitted over n ≥ this.
    pub fit_from: usize,
}

impl GrowthConfig {
    /// The full study (n = 64 … 4096; m3 and f3 to 2048) or the quick one
    /// (n ≤ 512).
    pub fn new(quick: bool) -> GrowthConfig {
        let b = |s: &str| Basis::from_name(s).expect("known basis");
        let (big, small) = if quick { (512, 512) } else { (4096, 2048) };
        GrowthConfig {
            bases: vec![
                (b("haar"), big),
                (b("m2"), big),
                (b("f2"), big),
                (b("m3"), small),
                (b("f3"), small),
            ],
            min_n: 64,
            eps: GROWTH_EPS.to_vec(),
            levels: if quick {
                (6..=9).collect()
            } else {
                (6..=12).collect()
            },
            fit_from: if quick { 256 } else { 512 },
        }
    }
}

/// Everything the study measured.
#[derive(Debug, Clone)]
pub struct GrowthStudy {
    pub rows: Vec<GrowthRow>,
    pub fits: Vec<Fit>,
    /// (case, basis, eps, n, level, significant) at each basis's largest n.
    pub levels: Vec<(String, String, f64, usize, usize, usize)>,
    pub fit_from: usize,
    /// Wall seconds of the bottom-up counts and of the top-down solves.
    pub bottom_up_seconds: f64,
    pub top_down_seconds: f64,
}

fn scenes() -> anyhow::Result<(Scene, Scene, (usize, usize))> {
    let room = Scene::from_json_str(ROOM, "flatland_scenes/room.json")?;
    let parallel = Scene::from_json_str(PARALLEL, "flatland_scenes/parallel.json")?;
    let idx = |name: &str| {
        segment_index(&room, name).ok_or_else(|| anyhow::anyhow!("the room has no `{name}`"))
    };
    let corner = (idx(CORNER_PAIR.0)?, idx(CORNER_PAIR.1)?);
    Ok((room, parallel, corner))
}

/// Runs the study: bottom-up counts of both pairs, then top-down solves.
pub fn run_growth(
    cfg: &GrowthConfig,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<GrowthStudy> {
    let t0 = Instant::now();
    let (room, parallel, corner) = scenes()?;
    let mut rows = Vec::new();
    let mut levels = Vec::new();
    for (case, scene, pair) in [("corner", &room, corner), ("parallel", &parallel, (0, 1))] {
        for (basis, max_n) in &cfg.bases {
            let mut n = cfg.min_n;
            while n <= *max_n {
                progress(format!("O(n) bottom-up: {case} {} n = {n}", basis.name()));
                let c = bottom_up_counts(scene, basis, pair.0, pair.1, n, &cfg.eps);
                for (e, &eps) in cfg.eps.iter().enumerate() {
                    rows.push(GrowthRow {
                        method: "bottom-up",
                        case: case.into(),
                        quantity: "significant",
                        basis: basis.name().into(),
                        eps,
                        n,
                        count: c.significant[e] as u64,
                        total: Some(c.total as u64),
                    });
                    if n == *max_n {
                        for (lv, &k) in c.per_level[e].iter().enumerate() {
                            levels.push((
                                case.to_string(),
                                basis.name().to_string(),
                                eps,
                                n,
                                lv,
                                k,
                            ));
                        }
                    }
                }
                n *= 2;
            }
        }
    }
    let bottom_up_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    for (case, scene, pair) in [("room", &room, corner), ("parallel", &parallel, (0, 1))] {
        for (basis, _) in &cfg.bases {
            for &eps in &cfg.eps {
                for &level in &cfg.levels {
                    progress(format!(
                        "O(n) top-down: {case} {} eps = {eps:e} L = {level}",
                        basis.name()
                    ));
                    let c = top_down_counts(scene, basis, eps, level, pair)?;
                    let n = 1usize << level;
                    let mut push = |quantity: &'static str, count: u64| {
                        rows.push(GrowthRow {
                            method: "top-down",
                            case: case.into(),
                            quantity,
                            basis: basis.name().into(),
                            eps,
                            n,
                            count,
                            total: None,
                        })
                    };
                    push("links", c.links);
                    push("leaves", c.leaves);
                    if case == "room" {
                        push("pair_links", c.pair_links);
                    }
                }
            }
        }
    }
    let top_down_seconds = t1.elapsed().as_secs_f64();
    let fits = fit_all(&rows, cfg.fit_from);
    Ok(GrowthStudy {
        rows,
        fits,
        levels,
        fit_from: cfg.fit_from,
        bottom_up_seconds,
        top_down_seconds,
    })
}

impl GrowthStudy {
    fn fit(&self, method: &str, case: &str, quantity: &str, basis: &str, eps: f64) -> Option<f64> {
        self.fits
            .iter()
            .find(|f| {
                f.method == method
                    && f.case == case
                    && f.quantity == quantity
                    && f.basis == basis
                    && f.eps == eps
            })
            .and_then(|f| f.exponent)
    }

    /// The largest fitted exponent of a method (over every case, quantity,
    /// basis and eps), with the curve it belongs to.
    pub fn max_exponent(&self, method: &str) -> Option<(f64, String)> {
        self.fits
            .iter()
            .filter(|f| f.method == method)
            .filter_map(|f| {
                f.exponent.map(|a| {
                    (
                        a,
                        format!(
                            "{} {} {} eps {}",
                            f.case,
                            f.quantity,
                            f.basis,
                            fmt_f64(f.eps)
                        ),
                    )
                })
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// The per-level significant counts of one curve at its largest n.
    pub fn per_level(&self, case: &str, basis: &str, eps: f64) -> Vec<usize> {
        self.levels
            .iter()
            .filter(|l| l.0 == case && l.1 == basis && l.2 == eps)
            .map(|l| l.5)
            .collect()
    }
}

/// Grey reference lines ∝ log n, n and n² through `(n0, y0)`.
fn reference_curves(ns: &[f64], y0: f64) -> Vec<Curve> {
    let n0 = ns[0];
    let grey = plotters::style::RGBColor(120, 120, 120);
    let make = |f: &dyn Fn(f64) -> f64, stroke: Stroke| Curve {
        name: String::new(),
        points: ns.iter().map(|&n| (n, y0 * f(n) / f(n0))).collect(),
        colour: grey,
        stroke,
        width: 1,
        marker: false,
    };
    vec![
        make(&|n: f64| n.ln(), Stroke::Dotted),
        make(&|n: f64| n, Stroke::Dashed),
        make(&|n: f64| n * n, Stroke::Solid),
    ]
}

fn growth_panel(
    s: &GrowthStudy,
    method: &'static str,
    case: &str,
    quantity: &'static str,
    eps: f64,
    title: String,
    y_label: &str,
) -> Panel {
    let mut bases: Vec<String> = Vec::new();
    for r in &s.rows {
        if !bases.contains(&r.basis) {
            bases.push(r.basis.clone());
        }
    }
    let mut curves = Vec::new();
    let mut ns: Vec<f64> = Vec::new();
    let mut first = Vec::new();
    for (i, b) in bases.iter().enumerate() {
        let pts: Vec<(f64, f64)> = s
            .rows
            .iter()
            .filter(|r| {
                r.method == method
                    && r.case == case
                    && r.quantity == quantity
                    && &r.basis == b
                    && r.eps == eps
            })
            .map(|r| (r.n as f64, r.count as f64))
            .collect();
        if pts.is_empty() {
            continue;
        }
        for p in &pts {
            if !ns.contains(&p.0) {
                ns.push(p.0);
            }
        }
        first.push(pts[0].1);
        let alpha = s
            .fit(method, case, quantity, b, eps)
            .map(|a| format!("{a:.2}"))
            .unwrap_or_else(|| "–".into());
        curves.push(Curve {
            name: format!("{b}: α = {alpha}"),
            points: pts,
            colour: series_color(i),
            stroke: Stroke::Solid,
            width: 2,
            marker: true,
        });
    }
    ns.sort_by(|a, b| a.total_cmp(b));
    if !ns.is_empty() {
        let y0 = (first.iter().map(|v| v.max(1.0).ln()).sum::<f64>() / first.len() as f64).exp();
        curves.extend(reference_curves(&ns, y0));
    }
    Panel {
        title,
        x_label: "n (elements per segment)".into(),
        y_label: y_label.into(),
        log_x: true,
        log_y: true,
        curves,
        headroom: 0.45,
        legend: Corner::Auto,
    }
}

/// Writes the CSVs and both PNGs.
pub fn write_growth(out: &Path, s: &GrowthStudy) -> anyhow::Result<()> {
    write_csv_atomic(
        &out.join("flatland_on_growth.csv"),
        Some(&[
            "method", "case", "quantity", "basis", "eps", "n", "count", "total",
        ]),
        s.rows.iter().map(|r| {
            vec![
                r.method.into(),
                r.case.clone(),
                r.quantity.into(),
                r.basis.clone(),
                fmt_f64(r.eps),
                r.n.to_string(),
                r.count.to_string(),
                r.total.map(|t| t.to_string()).unwrap_or_default(),
            ]
        }),
    )?;
    write_csv_atomic(
        &out.join("flatland_on_growth_fits.csv"),
        Some(&[
            "method",
            "case",
            "quantity",
            "basis",
            "eps",
            "fit_from_n",
            "points",
            "exponent",
        ]),
        s.fits.iter().map(|f| {
            vec![
                f.method.into(),
                f.case.clone(),
                f.quantity.into(),
                f.basis.clone(),
                fmt_f64(f.eps),
                f.from.to_string(),
                f.points.to_string(),
                f.exponent.map(fmt_f64).unwrap_or_default(),
            ]
        }),
    )?;
    write_csv_atomic(
        &out.join("flatland_on_growth_levels.csv"),
        Some(&["case", "basis", "eps", "n", "level", "significant"]),
        s.levels.iter().map(|l| {
            vec![
                l.0.clone(),
                l.1.clone(),
                fmt_f64(l.2),
                l.3.to_string(),
                l.4.to_string(),
                l.5.to_string(),
            ]
        }),
    )?;
    let eps: Vec<f64> = GROWTH_EPS
        .iter()
        .copied()
        .filter(|e| s.rows.iter().any(|r| r.eps == *e))
        .collect();
    let refs = "grey: ∝ log n (dotted), ∝ n (dashed), ∝ n² (solid) through the first points";
    let fit = format!(
        "α: least-squares exponent of count ∝ n^α over n ≥ {}",
        s.fit_from
    );
    let mut panels = Vec::new();
    for (case, label) in [
        ("corner", "corner pair floor ← right"),
        ("parallel", "parallel pair"),
    ] {
        for &e in &eps {
            panels.push(growth_panel(
                s,
                "bottom-up",
                case,
                "significant",
                e,
                format!("{label}, |c| > {e:e}·max|c|"),
                "significant coefficients",
            ));
        }
    }
    let bu_max = s.max_exponent("bottom-up");
    panel_grid_plot(
        &out.join("flatland_on_growth.png"),
        &PanelGrid {
            title: "Bottom-up: significant coefficients at a fixed tolerance as n grows".into(),
            subtitle: "non-standard transform of the (n·M)² Galerkin matrix of one pair; BCR: O(n) for a fixed eps".into(),
            info: Some(format!("{refs}; {fit}")),
            columns: eps.len().max(1),
            panel_size: (470, 400),
            panels,
            footer: vec![
                format!(
                    "Largest fitted exponent: {}.",
                    bu_max.map(|(a, w)| format!("{a:.2} ({w})")).unwrap_or_default()
                ),
                "The parallel kernel is smooth: its count stops growing once the finest levels hold nothing above eps. The corner kernel is".into(),
                "homogeneous of degree −1: each level adds about the same number of coefficients near the corner, so the count grows like log n.".into(),
                "BCR's linear growth needs a singularity along the whole diagonal s = t, which no flatland pair has.".into(),
            ],
        },
    )?;
    let mut panels = Vec::new();
    for (case, quantity, label, y) in [
        ("room", "links", "room: all links", "links"),
        ("room", "leaves", "room: leaves", "leaves"),
        ("parallel", "links", "parallel: links", "links"),
        ("parallel", "leaves", "parallel: leaves", "leaves"),
    ] {
        for &e in &eps {
            panels.push(growth_panel(
                s,
                "top-down",
                case,
                quantity,
                e,
                format!("{label}, eps = {e:e}"),
                y,
            ));
        }
    }
    let td_max = s.max_exponent("top-down");
    panel_grid_plot(
        &out.join("flatland_on_growth_top_down.png"),
        &PanelGrid {
            title: "Top-down: links and leaves at a fixed eps as the finest level grows".into(),
            subtitle: "--split both, kernel oracle; n = 2^L elements per segment at the finest level".into(),
            info: Some(format!("{refs}; {fit}")),
            columns: eps.len().max(1),
            panel_size: (470, 360),
            panels,
            footer: vec![
                format!(
                    "Largest fitted exponent: {}.",
                    td_max.map(|(a, w)| format!("{a:.2} ({w})")).unwrap_or_default()
                ),
                "At a fixed eps the oracle stops refining where the kernel is smooth, whatever L allows; only the pairs touching a corner".into(),
                "(forced for M_M while they can carry more than eps·Φ) keep refining, a few links per level: growth like log n, then none.".into(),
            ],
        },
    )?;
    Ok(())
}

/// The notebook entries and the claim row of the fixed-eps O(n) claim.
pub fn notebook(
    out: &Path,
    quick: bool,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<(Vec<Entry>, Vec<Claim>)> {
    let cfg = GrowthConfig::new(quick);
    let s = run_growth(&cfg, progress)?;
    write_growth(out, &s)?;
    let bu = s.max_exponent("bottom-up");
    let td = s.max_exponent("top-down");
    let holds = match (&bu, &td) {
        (Some(b), Some(t)) => b.0 <= 1.0 && t.0 <= 1.0,
        _ => false,
    };
    let summary = |method: &str, case: &str, quantity: &str| {
        let v: Vec<String> = cfg
            .bases
            .iter()
            .map(|(b, _)| {
                let per_eps: Vec<String> = cfg
                    .eps
                    .iter()
                    .map(|&e| {
                        s.fit(method, case, quantity, b.name(), e)
                            .map(|a| format!("{a:.2}"))
                            .unwrap_or_else(|| "–".into())
                    })
                    .collect();
                format!("{} {}", b.name(), per_eps.join("/"))
            })
            .collect();
        v.join(", ")
    };
    let eps_list = cfg
        .eps
        .iter()
        .map(|e| format!("{e:e}"))
        .collect::<Vec<_>>()
        .join("/");
    let largest = |(b, n): &(Basis, usize)| format!("{} {n}", b.name());
    let sizes = cfg.bases.iter().map(largest).collect::<Vec<_>>().join(", ");
    let levels = |case: &str, basis: &str, eps: f64| {
        let v = s.per_level(case, basis, eps);
        v.iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let fmt_max = |m: &Option<(f64, String)>| {
        m.as_ref()
            .map(|(a, w)| format!("{a:.2} ({w})"))
            .unwrap_or_else(|| "none".into())
    };
    let claim = (
        "For a fixed tolerance, significant coefficients and links grow at most linearly in n (Beylkin, Coifman, Rokhlin)".into(),
        "O(n) significant terms for a fixed eps; wavelet radiosity needs O(n) interactions".into(),
        format!(
            "fitted exponents over n ≥ {} at eps {eps_list}: bottom-up corner: {}; bottom-up parallel: {}; top-down room links: {}; top-down parallel links: {}; largest bottom-up {}, largest top-down {}",
            cfg.fit_from,
            summary("bottom-up", "corner", "significant"),
            summary("bottom-up", "parallel", "significant"),
            summary("top-down", "room", "links"),
            summary("top-down", "parallel", "links"),
            fmt_max(&bu),
            fmt_max(&td)
        ),
        Some(holds),
    );
    let command = format!(
        "wavrad study on-growth{} --out out/on-growth",
        if quick { " --quick" } else { "" }
    );
    let mid = cfg.eps.get(1).copied().unwrap_or(cfg.eps[0]);
    let entries = vec![
        Entry {
            image: "flatland_on_growth.png".into(),
            csv: vec![
                "flatland_on_growth.csv".into(),
                "flatland_on_growth_fits.csv".into(),
                "flatland_on_growth_levels.csv".into(),
            ],
            title: "The O(n) claim at a fixed tolerance: bottom-up significant coefficients".into(),
            paper: "Beylkin, Coifman and Rokhlin: for a fixed tolerance the non-standard form of a Calderón–Zygmund \
                    operator has O(n) significant coefficients; §6 builds the O(n) claim of wavelet radiosity on it."
                .into(),
            measured: format!(
                "n = {} … ({sizes}); exponents (eps {eps_list}): corner {}; parallel {}. \
                 Per level at the largest n, eps {mid:e}, corner m2: [{}] and haar: [{}]; parallel m2: [{}]. \
                 The corner kernel (homogeneous of degree −1 at the shared point) adds about the same count per level: log n growth; \
                 the smooth parallel kernel's count stops growing; linear growth would need a singular diagonal. \
                 Bottom-up counts took {:.0} s, the top-down solves {:.0} s.",
                cfg.min_n,
                summary("bottom-up", "corner", "significant"),
                summary("bottom-up", "parallel", "significant"),
                levels("corner", "m2", mid),
                levels("corner", "haar", mid),
                levels("parallel", "m2", mid),
                s.bottom_up_seconds,
                s.top_down_seconds
            ),
            command: command.clone(),
        },
        Entry {
            image: "flatland_on_growth_top_down.png".into(),
            csv: vec![
                "flatland_on_growth.csv".into(),
                "flatland_on_growth_fits.csv".into(),
            ],
            title: "The O(n) claim at a fixed tolerance: top-down links and leaves".into(),
            paper: "Wavelet radiosity and HR: the number of interactions is linear in the number of elements.".into(),
            measured: format!(
                "L = {}…{} at eps {eps_list}; exponents of the room's links: {}; leaves: {}; corner pair's links: {}; parallel links: {}.",
                cfg.levels[0],
                cfg.levels[cfg.levels.len() - 1],
                summary("top-down", "room", "links"),
                summary("top-down", "room", "leaves"),
                summary("top-down", "room", "pair_links"),
                summary("top-down", "parallel", "links"),
            ),
            command,
        },
    ];
    Ok((entries, vec![claim]))
}
