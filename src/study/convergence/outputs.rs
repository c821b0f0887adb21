//! The outputs of a convergence sweep: the CSVs and plots of Figs 9–11,
//! with the paper's names for the bases (M1 = Haar).

use super::{curve, slopes, Point, Skipped, Slope};

/// What [`write_outputs`] measured, for captions and claims.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Level of Figs 10–11 (the largest level swept).
    pub level: u8,
    pub slopes_links: Vec<Slope>,
    pub slopes_work: Vec<Slope>,
    /// Notes drawn on the figures (skipped points, caps).
    pub notes: Vec<String>,
}

fn note_for(p: &Point, skipped: &[Skipped], finest: bool) -> String {
    if !finest {
        return String::new();
    }
    let s: Vec<&Skipped> = skipped
        .iter()
        .filter(|s| s.basis == p.basis && s.level == p.level)
        .collect();
    match s.first() {
        None => String::new(),
        Some(first) => format!(
            "finest eps run; skipped eps {}: {}",
            s.iter()
                .map(|s| crate::io::fmt_f64(s.eps))
                .collect::<Vec<_>>()
                .join(" "),
            first.reason
        ),
    }
}

/// A basis as the paper names it in Figs 10–11: `haar` is M1, the
/// piecewise-constant multiwavelet ("M1 (Haar)"); `m2` is M2, `f3` F3.
pub fn display_name(basis: &str) -> String {
    if basis == "haar" {
        "M1 (Haar)".into()
    } else {
        basis.to_uppercase()
    }
}

/// The bases of a plot for its title: `M1 (Haar)–M4` for a run of M1…Mk,
/// else their [`display_name`]s joined by commas.
pub fn bases_label(bases: &[String]) -> String {
    let run = bases.len() >= 2
        && bases.iter().enumerate().all(|(i, b)| {
            *b == if i == 0 {
                "haar".to_string()
            } else {
                format!("m{}", i + 1)
            }
        });
    if run {
        format!("M1 (Haar)–M{}", bases.len())
    } else {
        bases
            .iter()
            .map(|b| display_name(b))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// "1 point", "4 points".
pub fn points_text(n: usize) -> String {
    if n == 1 {
        "1 point".into()
    } else {
        format!("{n} points")
    }
}

/// Writes Figs 9–11, each PNG with the CSV of its points named after it
/// (`fig10_multiwavelet_slopes.csv` and `fig11_error_vs_work_slopes.csv`
/// hold the fitted slopes): `fig09_haar_convergence.png`, Haar at every level;
/// `fig10_multiwavelet_convergence.png` and `fig11_error_vs_work.png`, every
/// basis at `level` (the largest level swept when None).
pub fn write_outputs(
    out: &std::path::Path,
    config: &str,
    points: &[Point],
    skipped: &[Skipped],
    level: Option<u8>,
) -> anyhow::Result<Summary> {
    use crate::io::{fmt_f64, write_csv_atomic};
    use crate::plot::{line_plot, LinePlot, Series};
    let mut keys: Vec<(String, u8)> = Vec::new();
    for p in points {
        if !keys.contains(&(p.basis.clone(), p.level)) {
            keys.push((p.basis.clone(), p.level));
        }
    }
    let mut rows = Vec::new();
    for (b, l) in &keys {
        let c = curve(points, b, *l);
        for (i, p) in c.iter().enumerate() {
            rows.push(vec![
                p.basis.clone(),
                p.level.to_string(),
                fmt_f64(p.eps),
                p.links.to_string(),
                p.kernel_evaluations.to_string(),
                fmt_f64(p.relative_l1_error),
                fmt_f64(p.floor_l1_error),
                format!("{:.4}", p.seconds),
                note_for(p, skipped, i + 1 == c.len()),
            ]);
        }
    }
    let level = level.unwrap_or_else(|| points.iter().map(|p| p.level).max().unwrap_or(0));
    // Each figure's CSV: Fig 9 Haar at every level, Figs 10–11 every basis at `level`.
    let level_s = level.to_string();
    for (file, column, value) in [
        ("fig09_haar_convergence.csv", 0, "haar"),
        ("fig10_multiwavelet_convergence.csv", 1, level_s.as_str()),
        ("fig11_error_vs_work.csv", 1, level_s.as_str()),
    ] {
        write_csv_atomic(
            &out.join(file),
            Some(&[
                "basis",
                "level",
                "eps",
                "links",
                "kernel_evaluations",
                "relative_l1_error",
                "floor_l1_error",
                "seconds",
                "note",
            ]),
            rows.iter().filter(|r| r[column] == value).cloned(),
        )?;
    }
    let mut notes: Vec<String> = Vec::new();
    let mut seen = Vec::new();
    for s in skipped {
        if !seen.contains(&(s.basis.clone(), s.level)) {
            seen.push((s.basis.clone(), s.level));
            let n = skipped
                .iter()
                .filter(|t| t.basis == s.basis && t.level == s.level)
                .count();
            notes.push(format!(
                "{} L{}: {n} finest eps not run ({})",
                display_name(&s.basis),
                s.level,
                s.reason
            ));
        }
    }
    let h = |l: u8| format!("h = 1/{}", 1u32 << l);
    // Fig 9: haar at every level.
    let mut haar_levels: Vec<u8> = keys.iter().filter(|k| k.0 == "haar").map(|k| k.1).collect();
    haar_levels.sort_unstable();
    let series9: Vec<Series> = haar_levels
        .iter()
        .map(|&l| {
            Series::new(
                h(l),
                curve(points, "haar", l)
                    .iter()
                    .map(|p| (p.links as f64, p.relative_l1_error))
                    .collect(),
                true,
            )
        })
        .collect();
    let mut notes9: Vec<String> = vec!["last point of each curve: eps = 0 (full matrix)".into()];
    notes9.extend(
        notes
            .iter()
            .filter(|n| n.starts_with(&display_name("haar")))
            .cloned(),
    );
    line_plot(
        &out.join("fig09_haar_convergence.png"),
        &LinePlot {
            title: format!("Fig 9: Haar, relative L1 error vs interactions ({config})"),
            x_label: "interactions (links)".into(),
            y_label: "relative L1 error".into(),
            log_x: true,
            log_y: true,
            series: series9,
            notes: notes9,
            ..LinePlot::default()
        },
    )?;
    // Figs 10–11: every basis at the finest level.
    let bases: Vec<String> = keys
        .iter()
        .filter(|k| k.1 == level)
        .map(|k| k.0.clone())
        .collect();
    let slopes_links = slopes(points, &bases, level, true);
    let slopes_work = slopes(points, &bases, level, false);
    let slope_row = |s: &Slope| {
        vec![
            s.basis.clone(),
            s.level.to_string(),
            if s.against_links {
                "links"
            } else {
                "kernel_evaluations"
            }
            .to_string(),
            s.slope.map(fmt_f64).unwrap_or_default(),
            s.points.to_string(),
        ]
    };
    for (file, sl) in [
        ("fig10_multiwavelet_slopes.csv", &slopes_links),
        ("fig11_error_vs_work_slopes.csv", &slopes_work),
    ] {
        write_csv_atomic(
            &out.join(file),
            Some(&["basis", "level", "against", "slope", "points"]),
            sl.iter().map(slope_row),
        )?;
    }
    for (file, fig, x_label, x_short, sl, links) in [
        (
            "fig10_multiwavelet_convergence.png",
            "Fig 10",
            "interactions (links)",
            "interactions",
            &slopes_links,
            true,
        ),
        (
            "fig11_error_vs_work.png",
            "Fig 11",
            "kernel evaluations",
            "kernel evaluations",
            &slopes_work,
            false,
        ),
    ] {
        let series: Vec<Series> = bases
            .iter()
            .map(|b| {
                Series::new(
                    display_name(b),
                    curve(points, b, level)
                        .iter()
                        .map(|p| {
                            let x = if links {
                                p.links as f64
                            } else {
                                p.kernel_evaluations as f64
                            };
                            (x, p.relative_l1_error)
                        })
                        .collect(),
                    true,
                )
            })
            .collect();
        let mut n: Vec<String> = sl
            .iter()
            .map(|s| match s.slope {
                Some(v) => format!(
                    "{}: slope {:.2} ({})",
                    display_name(&s.basis),
                    v,
                    points_text(s.points)
                ),
                None => format!(
                    "{}: no slope ({})",
                    display_name(&s.basis),
                    points_text(s.points)
                ),
            })
            .collect();
        let base = sl.iter().find_map(|s| s.slope);
        if let Some(b0) = base {
            n.push(format!(
                "slope ratios: {} (paper 1:2:3:4)",
                sl.iter()
                    .map(|s| s
                        .slope
                        .map(|v| format!("{:.2}", v / b0))
                        .unwrap_or("–".into()))
                    .collect::<Vec<_>>()
                    .join(" : ")
            ));
        }
        n.extend(
            notes
                .iter()
                .filter(|t| t.contains(&format!(" L{level}:")))
                .cloned(),
        );
        line_plot(
            &out.join(file),
            &LinePlot {
                title: format!(
                    "{fig}: {}, error vs {x_short}, {} ({config})",
                    bases_label(&bases),
                    h(level)
                ),
                x_label: x_label.into(),
                y_label: "relative L1 error".into(),
                log_x: true,
                log_y: true,
                series,
                notes: n,
                ..LinePlot::default()
            },
        )?;
    }
    Ok(Summary {
        level,
        slopes_links,
        slopes_work,
        notes,
    })
}
