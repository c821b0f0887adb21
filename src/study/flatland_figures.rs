//! The flatland figures of the notebook (§6–7): Fig 8's interaction
//! patterns, solutions, convergence against a fine dense reference, the
//! bottom-up/top-down comparison and link growth (the O(n) claim).

use std::path::Path;

use super::flatland_solve::{
    compare_study, link_rects, reference_solution, scene_l1, solution_series, write_samples_csv,
    CompareConfig,
};
use super::notebook::Entry;
use crate::basis::Basis;
use crate::flatland::{solve_scene, FlatlandSolve, Options, Projection, Scene};
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::{line_plot, links_plot, LinePlot, LinkRect, LinksPlot, Series};

pub use super::notebook::Claim;

const ROOM: &str = include_str!("../../flatland_scenes/room.json");

fn top_down(scene: &Scene, basis: &str, eps: f64, level: u8) -> anyhow::Result<FlatlandSolve> {
    let mut c = Options::new(Basis::from_name(basis)?);
    c.eps = eps;
    c.max_level = level;
    Ok(solve_scene(scene, &c, u128::MAX)?)
}

/// Least-squares slope of log y against log x.
pub fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (mut num, mut den) = (0.0, 0.0);
    for p in &pts {
        num += (p.0 - mx) * (p.1 - my);
        den += (p.0 - mx).powi(2);
    }
    num / den
}

/// Writes the flatland figures into `out`.
pub fn figures(
    out: &Path,
    quick: bool,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<(Vec<Entry>, Vec<Claim>)> {
    let scene = Scene::from_json_str(ROOM, "flatland_scenes/room.json")?;
    let mut entries = Vec::new();
    let mut claims = Vec::new();
    let level: u8 = if quick { 6 } else { 8 };
    let ref_level: u8 = if quick { 8 } else { 10 };

    // Fig 8: two oracle stringencies on the floor ← right-wall pair.
    progress("fig08: oracle patterns".into());
    let (loose, strict) = (1e-3, 1e-6);
    let mut rects: Vec<LinkRect> = Vec::new();
    let mut counts = Vec::new();
    for (slot, eps) in [loose, strict].into_iter().enumerate() {
        let r = top_down(&scene, "haar", eps, 10)?;
        let (all, _) = link_rects(&r);
        let chosen: Vec<LinkRect> = all
            .into_iter()
            .filter(|l| l.recv == 0 && l.src == 1)
            .map(|mut l| {
                l.recv = 2 * slot;
                l.src = 2 * slot + 1;
                l
            })
            .collect();
        counts.push(chosen.len());
        rects.extend(chosen);
    }
    links_plot(
        &out.join("fig08_oracle_patterns.png"),
        &LinksPlot {
            title: "Fig 8: interaction patterns of two oracle stringencies".into(),
            subtitle: format!(
                "Haar, floor ← right wall of the room (they meet at the corner s = 1, t = 0); eps = {loose:e} (left) and {strict:e} (right)"
            ),
            surfaces: vec![
                format!("floor, eps {loose:e}"),
                "right wall".into(),
                format!("floor, eps {strict:e}"),
                "right wall".into(),
            ],
            pairs: vec![(0, 1), (2, 3)],
            links: rects.clone(),
        },
    )?;
    write_csv_atomic(
        &out.join("fig08_oracle_patterns.csv"),
        Some(&["eps", "s0", "s1", "t0", "t1"]),
        rects.iter().map(|l| {
            vec![
                fmt_f64(if l.recv == 0 { loose } else { strict }),
                fmt_f64(l.s0),
                fmt_f64(l.s1),
                fmt_f64(l.t0),
                fmt_f64(l.t1),
            ]
        }),
    )?;
    entries.push(Entry {
        image: "fig08_oracle_patterns.png".into(),
        csv: vec!["fig08_oracle_patterns.csv".into()],
        title: "Fig 8: two oracles and the interaction patterns they generate".into(),
        paper: "A lax oracle lets patches close to the singularity (the shared corner) link, and the \
                interaction pattern separates; a stringent one refines there until patches are very small."
            .into(),
        measured: format!(
            "Haar links of the floor ← right-wall pair at L = 10: {} links at eps = {loose:e}, {} at eps = {strict:e}; \
             the stringent oracle refines geometrically into the corner.",
            counts[0], counts[1]
        ),
        command: "wavrad flatland solve --scene flatland_scenes/room.json --basis haar --eps 1e-6 --max-level 10 --out out/fig08".into(),
    });

    // The reference and the convergence study.
    progress(format!(
        "dense M2 reference at n = {} per wall",
        1u64 << ref_level
    ));
    let reference = reference_solution(&scene, ref_level);
    let eps_list: Vec<f64> = if quick {
        vec![1e-2, 1e-3, 1e-4, 1e-5]
    } else {
        vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 3e-7]
    };
    let mut conv_rows = Vec::new();
    let mut series = Vec::new();
    let mut by_basis: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for basis in ["haar", "m2", "f2", "m3"] {
        progress(format!("convergence: {basis}"));
        let mut pts = Vec::new();
        for &eps in &eps_list {
            let r = top_down(&scene, basis, eps, level)?;
            let err = scene_l1(&scene, &r.solution, &reference, ref_level);
            conv_rows.push(vec![
                basis.to_string(),
                fmt_f64(eps),
                r.counters.links.to_string(),
                r.counters.kernel_evaluations.to_string(),
                r.counters.leaves.to_string(),
                fmt_f64(err),
            ]);
            pts.push((r.counters.links as f64, err));
        }
        series.push(Series::new(basis, pts.clone(), true));
        by_basis.push((basis.to_string(), pts));
    }
    write_csv_atomic(
        &out.join("flatland_convergence.csv"),
        Some(&[
            "basis",
            "eps",
            "links",
            "kernel_evaluations",
            "leaves",
            "relative_l1_error",
        ]),
        conv_rows,
    )?;
    line_plot(
        &out.join("flatland_convergence.png"),
        &LinePlot {
            title: format!("Closed room: top-down error against links (L = {level})"),
            x_label: "links (interactions)".into(),
            y_label: format!("relative L1 error vs dense M2, n = {}", 1u64 << ref_level),
            log_x: true,
            log_y: true,
            series,
            ..LinePlot::default()
        },
    )?;
    // At equal link counts: interpolate haar's error (log-log) at each m2/f2 point.
    let interp = |pts: &[(f64, f64)], x: f64| -> Option<f64> {
        let mut p = pts.to_vec();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p.windows(2).find(|w| w[0].0 <= x && x <= w[1].0).map(|w| {
            let t = (x.ln() - w[0].0.ln()) / (w[1].0.ln() - w[0].0.ln());
            (w[0].1.ln() + t * (w[1].1.ln() - w[0].1.ln())).exp()
        })
    };
    let haar = by_basis[0].1.clone();
    let mut comparisons = Vec::new();
    let mut holds = true;
    for (b, pts) in by_basis.iter().filter(|(b, _)| b == "m2" || b == "f2") {
        for &(x, e) in pts {
            if let Some(h) = interp(&haar, x) {
                comparisons.push(format!("{b} {x:.0} links: {e:.2e} vs Haar {h:.2e}"));
                holds &= e < h;
            }
        }
    }
    claims.push((
        "At equal link counts, M2 and F2 are below Haar (closed room)".into(),
        "higher order bases reach lower error for the same work".into(),
        comparisons.join("; "),
        Some(holds && !comparisons.is_empty()),
    ));
    entries.push(Entry {
        image: "flatland_convergence.png".into(),
        csv: vec!["flatland_convergence.csv".into()],
        title: "Flatland convergence: error against links in the closed room".into(),
        paper: "(flatland analogue of Figs 9–10) the relative L1 error falls as the oracle gets stricter, \
                faster for bases with more vanishing moments."
            .into(),
        measured: format!(
            "eps from {:e} to {:e} at L = {level}; errors against a dense M2 solution with n = {} per wall. {}",
            eps_list[0],
            eps_list[eps_list.len() - 1],
            1u64 << ref_level,
            comparisons.join("; ")
        ),
        command: format!(
            "wavrad figures --only flatland{} --out out/flatland",
            if quick { " --quick" } else { "" }
        ),
    });

    // Solution plot.
    let r = top_down(&scene, "m2", 1e-6, level)?;
    write_samples_csv(&out.join("flatland_room_solution.csv"), &scene, &r.channels)?;
    let err = scene_l1(&scene, &r.solution, &reference, ref_level);
    line_plot(
        &out.join("flatland_room_solution.png"),
        &LinePlot {
            title: "Closed room: radiosity along each wall (M2, eps = 1e-6)".into(),
            x_label: "segment parameter s".into(),
            y_label: "radiosity B (log)".into(),
            log_y: true,
            series: solution_series(&scene, &r.solution),
            notes: vec![format!(
                "{} links; relative L1 error {err:.2e}",
                r.counters.links
            )],
            ..LinePlot::default()
        },
    )?;
    entries.push(Entry {
        image: "flatland_room_solution.png".into(),
        csv: vec!["flatland_room_solution.csv".into()],
        title: "Flatland solution: the closed room".into(),
        paper: "(not a paper figure) the radiosity reconstructed from the M2 basis functions along each wall.".into(),
        measured: format!(
            "{} links, {} leaves, {} Gauss–Seidel iterations; relative L1 error {err:.2e} against the reference.",
            r.counters.links, r.counters.leaves, r.counters.iterations
        ),
        command: format!(
            "wavrad flatland solve --scene flatland_scenes/room.json --basis m2 --eps 1e-6 --max-level {level} --out out/room-m2"
        ),
    });

    // Bottom-up against top-down.
    for basis in ["haar", "m2"] {
        progress(format!("compare: {basis}"));
        let cfg = CompareConfig {
            basis: Basis::from_name(basis)?,
            max_level: if quick { 5 } else { 7 },
            eps: vec![1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6],
            reference_level: ref_level,
        };
        let study = compare_study(&scene, &cfg, progress, Some(&reference))?;
        let stem = format!("flatland_compare_{basis}");
        study.write_as(out, &stem, &scene)?;
        let best = |m: &str| {
            study
                .rows
                .iter()
                .filter(|r| r.method == m)
                .map(|r| {
                    format!(
                        "{}: {} coefficients → {:.2e}",
                        fmt_f64(r.eps),
                        r.coefficients,
                        r.error_vs_reference
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let evals = |m: &str| {
            study
                .rows
                .iter()
                .find(|r| r.method == m)
                .map(|r| r.kernel_evaluations)
                .unwrap_or(0)
        };
        entries.push(Entry {
            image: format!("{stem}.png"),
            csv: vec![format!("{stem}.csv")],
            title: format!("Bottom-up against top-down projection ({basis})"),
            paper: "§6.1 projects the kernel bottom-up (dense matrix, PyramidUp, threshold), which costs \
                    quadratic time; §6.2 replaces it by an oracle that predicts the significant terms."
                .into(),
            measured: format!(
                "At L = {}: bottom-up {}; top-down {}. Bottom-up evaluates the kernel {} times for every eps; \
                 top-down {} times at the loosest eps.",
                cfg.max_level,
                best("bottom-up"),
                best("top-down"),
                evals("bottom-up"),
                evals("top-down")
            ),
            command: format!(
                "wavrad flatland compare --scene flatland_scenes/room.json --basis {basis} --max-level {} --reference-level {ref_level} --out out/compare-{basis}",
                cfg.max_level
            ),
        });
    }

    // Bottom-up against top-down on one matrix (the corner pair).
    let (e, c) = super::projection_figures::notebook(out, &scene, quick, progress)?;
    entries.extend(e);
    claims.extend(c);

    // Link growth: eps over four or more decades with L = 20 not binding.
    progress("link growth".into());
    let growth_eps: Vec<f64> = if quick {
        vec![1e-2, 1e-3, 1e-4, 1e-5]
    } else {
        vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6]
    };
    let mut rows = Vec::new();
    let mut gseries = Vec::new();
    let mut fits = Vec::new();
    for basis in ["haar", "m2"] {
        let mut pts = Vec::new();
        for &eps in &growth_eps {
            let r = top_down(&scene, basis, eps, 20)?;
            rows.push(vec![
                basis.to_string(),
                fmt_f64(eps),
                r.counters.leaves.to_string(),
                r.counters.links.to_string(),
            ]);
            pts.push((r.counters.leaves as f64, r.counters.links as f64));
        }
        let alpha = loglog_slope(&pts);
        let growth = pts.last().map(|p| p.0).unwrap_or(1.0) / pts[0].0;
        fits.push((basis, alpha, growth));
        gseries.push(Series::new(format!("{basis} (α = {alpha:.2})"), pts, true));
    }
    // The absolute-eps asymptote links ∝ leaves², through Haar's first point.
    let reference: Vec<(f64, f64)> = gseries[0]
        .points
        .first()
        .map(|&(x0, y0)| {
            let x1 = gseries
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .fold(x0, f64::max);
            vec![(x0, y0), (x1, y0 * (x1 / x0).powi(2))]
        })
        .unwrap_or_default();
    gseries.push(Series::new(
        "∝ leaves² (absolute-eps asymptote)",
        reference,
        false,
    ));
    write_csv_atomic(
        &out.join("flatland_link_growth.csv"),
        Some(&["basis", "eps", "leaves", "links"]),
        rows,
    )?;
    line_plot(
        &out.join("flatland_link_growth.png"),
        &LinePlot {
            title: "Links against leaves as eps falls (closed room, L = 20)".into(),
            x_label: "leaves".into(),
            y_label: "links".into(),
            log_x: true,
            log_y: true,
            series: gseries,
            notes: fits
                .iter()
                .map(|(b, a, g)| format!("{b}: links ∝ leaves^{a:.2}, leaves grew {g:.0}×"))
                .chain(std::iter::once(
                    "absolute eps: links ~ leaves² expected (see the caption)".to_string(),
                ))
                .collect(),
            ..LinePlot::default()
        },
    )?;
    let reading = fits
        .iter()
        .map(|(b, a, g)| {
            let how = if *a > 2.05 {
                "above 2, over a short range of leaves (pre-asymptotic)"
            } else if *a >= 1.0 {
                "between 1 and the asymptotic 2"
            } else {
                "below 1"
            };
            format!("{b}: α = {a:.2} over a {g:.0}× growth of the leaves, {how}")
        })
        .collect::<Vec<_>>()
        .join("; ");
    claims.push((
        "Under an absolute eps swept over four decades (L = 20), links grow like leaves^α with α → 2 (expected; not the fixed-eps O(n) claim)".into(),
        "(wavrad's derivation, not the paper's) pairs at distance d link at size h(d) ~ (eps·d^(M+1))^(1/(M+2)), so leaves ~ eps^(-1/(M+2)) and links ~ (1/h(1))² ~ leaves²".into(),
        reading.clone(),
        None,
    ));
    entries.push(Entry {
        image: "flatland_link_growth.png".into(),
        csv: vec!["flatland_link_growth.csv".into()],
        title: "Links against leaves as an absolute eps falls (not the O(n) claim)".into(),
        paper: "The O(n) claim (Beylkin et al.; HR) is for a fixed tolerance as n grows: see the O(n) figures below. \
                This sweep moves eps instead, at a fixed geometry. DESIGN's eps is an absolute, brightness-weighted budget \
                δ = ρ·max|B|·∫∫|G − Ĝ| ≤ eps·Φ; a node pair of size h at distance d misfits by ~ h²(h/d)^M G(d), so pairs at \
                distance d link at h(d) ~ (eps·d^(M+1))^(1/(M+2)). The leaves per wall, ∫ dd/h(d), are dominated by d ~ 1: \
                leaves ~ eps^(-1/(M+2)); the links between walls a distance ~1 apart are all pairs of size h(1): \
                ~ (1/h(1))² ~ leaves². So links ~ leaves² is expected here, for every basis."
            .into(),
        measured: format!(
            "{reading}. Where M_M's leaves are dominated by the corner refinement forced to level 20, a short range \
             of leaves gives a fit that is not asymptotic."
        ),
        command: "wavrad flatland solve --scene flatland_scenes/room.json --basis haar --eps 1e-5 --max-level 20 --out out/growth".into(),
    });

    // The O(n) claim at a fixed tolerance, as BCR state it.
    let (e, c) = super::on_growth_figures::notebook(out, quick, progress)?;
    entries.extend(e);
    claims.extend(c);
    let _ = Projection::TopDown;
    Ok((entries, claims))
}
