//! Figs 9–13 for `wavrad figures`: the convergence studies of `parallel`
//! and the height fields of `perpendicular`, with notebook entries and the
//! paper's claims against the measured numbers.

use std::path::Path;

use super::convergence::{self, curve, Budget, Point, SweepEvent};
use super::heightfield;
use super::notebook::Entry;
use crate::basis::Basis;

pub use super::notebook::Claim;

fn bases(names: &[&str]) -> Vec<Basis> {
    names
        .iter()
        .map(|n| Basis::from_name(n).expect("known basis"))
        .collect()
}

/// Writes Figs 9–13 and their CSVs into `out`; `quick` uses reduced sizes
/// (Haar at levels 2–3, M1–M4 at level 2, height fields at level 3).
pub fn figures(out: &Path, quick: bool) -> anyhow::Result<(Vec<Entry>, Vec<Claim>)> {
    figures_with(out, quick, &mut |_| {})
}

/// [`figures`], telling `progress` which point of the sweeps (basis, level,
/// eps) or which height field is being solved.
pub fn figures_with(
    out: &Path,
    quick: bool,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<(Vec<Entry>, Vec<Claim>)> {
    let (haar_levels, m_level, eps_haar, eps_m): (Vec<u8>, u8, Vec<f64>, Vec<f64>) = if quick {
        (
            vec![2, 3],
            2,
            vec![1e-2, 3e-3, 1e-3, 1e-4, 0.0],
            vec![1e-3, 1e-4, 0.0],
        )
    } else {
        (
            vec![2, 3, 4, 5],
            5,
            convergence::DEFAULT_EPS.to_vec(),
            vec![1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 0.0],
        )
    };
    let budget = Budget {
        // The eps = 0 points of `parallel` are streamed (no stored matrix;
        // M4 at h = 1/32 would need 2 GiB of links, 8.9 GB peak RSS stored):
        // the bytes bound only matters for configurations that bounce.
        bytes: 4 << 30,
        seconds: if quick { 20.0 } else { 120.0 },
    };
    let config = "parallel";
    // Haar at the Fig 10 level runs with the same eps as the others.
    let same_eps = eps_m == eps_haar;
    let fig9_levels: Vec<u8> = haar_levels
        .iter()
        .copied()
        .filter(|&l| same_eps || l != m_level)
        .collect();
    let sweeps: Vec<(Vec<Basis>, Vec<u8>, &[f64])> = vec![
        (bases(&["haar"]), fig9_levels, &eps_haar),
        (
            bases(&["haar"]),
            if same_eps { vec![] } else { vec![m_level] },
            &eps_m,
        ),
        (bases(&["m2", "m3", "m4"]), vec![m_level], &eps_m),
    ];
    let total: usize = sweeps
        .iter()
        .map(|(b, l, e)| convergence::sweep_len(b, l, e))
        .sum();
    let (mut points, mut skipped) = (Vec::new(), Vec::new());
    let mut done = 0;
    for (b, levels, eps) in &sweeps {
        let (p, s) = convergence::sweep_with(config, b, levels, eps, budget, |e| {
            if let SweepEvent::Started { basis, level, eps } = e {
                done += 1;
                progress(format!(
                    "{basis} L{level} eps={} (point {done} of {total})",
                    crate::io::fmt_f64(eps)
                ));
            }
        });
        points.extend(p);
        skipped.extend(s);
    }
    let summary = convergence::write_outputs(out, config, &points, &skipped, Some(m_level))?;
    let h = |l: u8| format!("1/{}", 1u32 << l);
    let join = |v: &[f64]| {
        v.iter()
            .filter(|&&e| e > 0.0)
            .map(|&e| crate::io::fmt_f64(e))
            .collect::<Vec<_>>()
            .join(",")
    };
    let budget_args = format!(
        "--budget-mib {} --budget-seconds {}",
        budget.bytes >> 20,
        budget.seconds
    );
    let cmd_fig9 = format!(
        "wavrad study convergence --config parallel --bases haar --levels {} --eps {} {budget_args} --out out/conv",
        haar_levels
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(","),
        join(&eps_haar)
    );
    let cmd_conv = format!(
        "wavrad study convergence --config parallel --bases haar,m2,m3,m4 --levels {m_level} --eps {} {budget_args} --out out/conv",
        join(&eps_m)
    );
    let mut claims: Vec<Claim> = Vec::new();
    let mut entries = Vec::new();

    // Fig 9: the cheapest point within 10% of the eps = 0 error, per level ≥ 3.
    let mut fig9 = Vec::new();
    let mut fig9_ok = true;
    for &l in haar_levels.iter().filter(|&&l| l >= 3) {
        let c = curve(&points, "haar", l);
        let Some(full) = c.iter().find(|p| p.eps == 0.0) else {
            fig9.push(format!("L{l}: eps = 0 not run"));
            fig9_ok = false;
            continue;
        };
        let best: Option<&&Point> = c
            .iter()
            .filter(|p| p.relative_l1_error <= 1.1 * full.relative_l1_error)
            .min_by_key(|p| p.links);
        if let Some(b) = best {
            let frac = b.links as f64 / full.links as f64;
            fig9_ok &= frac < 0.3;
            fig9.push(format!(
                "h = {}: eps {} gives error {:.4} (eps = 0: {:.4}, +{:.1}%) with {} of {} links ({:.1}%)",
                h(l),
                b.eps,
                b.relative_l1_error,
                full.relative_l1_error,
                100.0 * (b.relative_l1_error / full.relative_l1_error - 1.0),
                b.links,
                full.links,
                100.0 * frac
            ));
        }
    }
    claims.push((
        "Fig 9: final accuracy is reached well before all matrix elements are computed".into(),
        "Haar, h = 1/4 … 1/32: the curves flatten before the full-matrix point".into(),
        format!(
            "within 10% of the eps = 0 error with < 30% of the links: {}",
            fig9.join("; ")
        ),
        (!fig9.is_empty()).then_some(fig9_ok),
    ));
    entries.push(Entry {
        image: "fig09_haar_convergence.png".into(),
        csv: vec!["fig09_haar_convergence.csv".into()],
        title: "Fig 9: Haar convergence (parallel)".into(),
        paper: "Relative L1 error vs interactions for the Haar basis at several grid sizes h; the far point of each line is the full matrix, and the final accuracy is reached well before all matrix elements are computed.".into(),
        measured: fig9.join("; "),
        command: cmd_fig9,
    });

    // Fig 10: eps = 0 against the floor, and slopes.
    let mut f10 = Vec::new();
    let mut f10_ok = true;
    for b in ["haar", "m2", "m3", "m4"] {
        let c = curve(&points, b, m_level);
        if let Some(last) = c.last() {
            let r = last.relative_l1_error / last.floor_l1_error;
            f10_ok &= r <= 1.5 && last.eps == 0.0;
            f10.push(format!(
                "{}: error {:.3e} at eps {}{} vs floor {:.3e} ({:.2}×)",
                convergence::display_name(b),
                last.relative_l1_error,
                last.eps,
                if last.eps == 0.0 {
                    ""
                } else {
                    " (eps = 0 not run: over budget)"
                },
                last.floor_l1_error,
                r
            ));
        }
    }
    claims.push((
        format!(
            "Fig 10: at h = {} every basis's eps = 0 error is within 1.5× of its floor",
            h(m_level)
        ),
        "error falls to the best approximation of each basis".into(),
        f10.join("; "),
        (!f10.is_empty()).then_some(f10_ok),
    ));
    let fmt_slopes = |sl: &[convergence::Slope]| {
        sl.iter()
            .map(|s| {
                let name = convergence::display_name(&s.basis);
                match s.slope {
                    Some(v) => format!("{name} {:.2} ({})", v, convergence::points_text(s.points)),
                    None => format!("{name} – ({})", convergence::points_text(s.points)),
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let sl = &summary.slopes_links;
    let ratios: Option<Vec<f64>> = sl
        .first()
        .and_then(|s| s.slope)
        .and_then(|b0| sl.iter().map(|s| s.slope.map(|v| v / b0)).collect());
    let slope_ok = ratios.as_ref().map(|r| {
        r.iter()
            .enumerate()
            .all(|(i, x)| (x / (i + 1) as f64 - 1.0).abs() <= 0.25)
    });
    let ratio_text = ratios
        .as_ref()
        .map(|r| {
            r.iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(" : ")
        })
        .unwrap_or_else(|| "not every basis has a descending part of ≥ 2 points".into());
    claims.push((
        "Fig 10: fitted slopes of M1…M4 in the ratio 1 : 2 : 3 : 4".into(),
        "\"almost precisely 1 : 2 : 3 : 4\"".into(),
        format!(
            "slopes vs links (descending part: before the error comes within 1.2× of its finest value): {}; ratios {ratio_text} (holds: each within 25%)",
            fmt_slopes(sl)
        ),
        slope_ok,
    ));
    let notes = if summary.notes.is_empty() {
        String::new()
    } else {
        format!(" Caps: {}.", summary.notes.join("; "))
    };
    entries.push(Entry {
        image: "fig10_multiwavelet_convergence.png".into(),
        csv: vec![
            "fig10_multiwavelet_convergence.csv".into(),
            "fig10_multiwavelet_slopes.csv".into(),
        ],
        title: format!(
            "Fig 10: M1 (Haar)–M4 convergence at h = {} (parallel)",
            h(m_level)
        ),
        paper: "Relative L1 error vs interactions for M1…M4 at h = 1/32; the ratio of successive fitted slopes is almost precisely 1 : 2 : 3 : 4.".into(),
        measured: format!(
            "{}. Slopes vs links: {}; ratios {ratio_text}.{notes}",
            f10.join("; "),
            fmt_slopes(sl)
        ),
        command: cmd_conv.clone(),
    });
    let work: Vec<String> = ["haar", "m2", "m3", "m4"]
        .iter()
        .filter_map(|b| {
            curve(&points, b, m_level).last().map(|p| {
                format!(
                    "{}: {:.3e} after {} kernel evaluations",
                    convergence::display_name(b),
                    p.relative_l1_error,
                    p.kernel_evaluations
                )
            })
        })
        .collect();
    entries.push(Entry {
        image: "fig11_error_vs_work.png".into(),
        csv: vec![
            "fig11_error_vs_work.csv".into(),
            "fig11_error_vs_work_slopes.csv".into(),
        ],
        title: "Fig 11: error vs kernel evaluations (parallel)".into(),
        paper: "The data of Fig 10 against kernel evaluations (work); M1 is shifted since it uses a 2-point rule; for sufficient accuracy higher order bases reach lower error for the same work.".into(),
        measured: format!(
            "finest points: {}. Slopes vs kernel evaluations: {}.",
            work.join("; "),
            fmt_slopes(&summary.slopes_work)
        ),
        command: cmd_conv,
    });

    // Figs 12–13.
    let (hf_level, target, grid) = if quick { (3, 500, 32) } else { (5, 8000, 64) };
    let hf_bases = bases(&["haar", "f2", "f3"]);
    progress(format!(
        "height fields, {} at about {target} links",
        hf_bases[0].name()
    ));
    let study = heightfield::run("perpendicular", &hf_bases, target, hf_level, grid, |r| {
        if let Some(next) = hf_bases.iter().skip_while(|b| b.name() != r.basis).nth(1) {
            progress(format!(
                "height fields, {} at about {target} links",
                next.name()
            ));
        }
    });
    heightfield::write_outputs(out, &study)?;
    let runs: Vec<String> = study
        .runs
        .iter()
        .map(|r| {
            format!(
                "{}: eps {}, {} links, relative L1 {:.4} (floor {:.4})",
                r.basis,
                crate::io::fmt_short(r.eps),
                r.links,
                r.relative_l1_error,
                r.floor_l1_error
            )
        })
        .collect();
    let err = |b: &str| {
        study
            .runs
            .iter()
            .find(|r| r.basis == b)
            .map(|r| r.relative_l1_error)
    };
    let hf_ok = match (err("haar"), err("f2"), err("f3")) {
        (Some(h0), Some(f2), Some(f3)) => Some(f2 < h0 && f3 < h0),
        _ => None,
    };
    claims.push((
        format!(
            "Figs 12–13: at about {target} interactions (h = {}), F2 and F3 have smaller error than Haar",
            h(hf_level)
        ),
        "\"the lesser and smoother error for the F2 and F3 bases\"".into(),
        runs.join("; "),
        hf_ok,
    ));
    let cmd_hf = format!(
        "wavrad study heightfield --config perpendicular --bases haar,f2,f3 --interactions {target} --level {hf_level} --grid {grid} --out out/hf"
    );
    entries.push(Entry {
        image: "fig12_perpendicular_images.png".into(),
        csv: vec![
            "fig12_perpendicular_images.csv".into(),
            "fig13_heightfields_runs.csv".into(),
        ],
        title: "Fig 12: perpendicular receiver, Haar and F2".into(),
        paper: "Computed images of the perpendicular emitter and receiver for Haar (left) and F2 (right) with the same work, no post-processing.".into(),
        measured: runs.iter().take(2).cloned().collect::<Vec<_>>().join("; "),
        command: cmd_hf.clone(),
    });
    entries.push(Entry {
        image: "fig13_heightfields.png".into(),
        csv: vec![
            "fig13_heightfields.csv".into(),
            "fig13_heightfields_runs.csv".into(),
        ],
        title: "Fig 13: exact height field and errors (perpendicular)".into(),
        paper: "The exact solution as a height field and the error surfaces of Haar, F2 and F3 at about 8000 interactions: lesser and smoother error for F2 and F3.".into(),
        measured: runs.join("; "),
        command: cmd_hf,
    });
    Ok((entries, claims))
}
