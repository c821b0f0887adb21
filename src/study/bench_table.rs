//! The benchmark suite of a run as the notebook shows it: `benchmarks.csv`
//! and the page's table.

use super::bench_suite::{fmt_eps, BenchSuite};
use super::notebook::Section;
use crate::io::fmt_f64;

/// `benchmarks.csv`: header and rows.
pub fn csv_rows(suite: &BenchSuite) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let header = vec![
        "name",
        "case",
        "basis",
        "n",
        "eps",
        "max_level",
        "links",
        "repeats",
        "threads",
        "cores",
        "seconds",
        "relative_l1_error",
        "floor_l1_error",
        "target",
        "met",
        "command",
    ];
    let opt = |x: Option<String>| x.unwrap_or_default();
    let rows = suite
        .rows
        .iter()
        .map(|r| {
            vec![
                r.name.clone(),
                r.case.clone(),
                r.basis.clone(),
                opt(r.n.map(|n| n.to_string())),
                opt(r.eps.map(fmt_eps)),
                opt(r.max_level.map(|l| l.to_string())),
                opt(r.links.map(|l| l.to_string())),
                r.repeats.to_string(),
                suite.threads.to_string(),
                suite.cores.to_string(),
                format!("{:.6}", r.seconds),
                opt(r.relative_l1_error.map(crate::io::fmt_f64)),
                opt(r.floor_l1_error.map(crate::io::fmt_f64)),
                r.target.clone(),
                match r.met {
                    Some(true) => "yes",
                    Some(false) => "no",
                    None => "",
                }
                .into(),
                r.command.clone(),
            ]
        })
        .collect();
    (header, rows)
}

/// The benchmarks table of the page, from this run's measurements.
pub fn bench_section(suite: &BenchSuite) -> Section {
    let rows = suite
        .rows
        .iter()
        .map(|r| {
            let mut what = format!("{} {}", r.name, r.case);
            if let Some(l) = r.max_level {
                what.push_str(&format!(", L = {l}"));
            }
            if let Some(e) = r.eps {
                what.push_str(&format!(", eps = {}", fmt_f64(e)));
            }
            vec![
                what,
                r.basis.clone(),
                r.links.map(|l| l.to_string()).unwrap_or_default(),
                r.relative_l1_error
                    .map(|e| format!("{e:.3e}"))
                    .unwrap_or_default(),
                format!("{:.4}", r.seconds),
                r.repeats.to_string(),
                r.target.clone(),
                match r.met {
                    Some(true) => "yes".into(),
                    Some(false) => "no".into(),
                    None => "—".into(),
                },
                r.command.clone(),
            ]
        })
        .collect();
    Section {
        id: "benchmarks".into(),
        title: "Benchmarks (timed in this run)".into(),
        note: format!(
            "Median wall-clock seconds of the `wavrad bench` cases, no I/O, measured by this run with {} rayon \
             threads on a machine with {} cores{}. Targets are the issues' goals; {}",
            suite.threads,
            suite.cores,
            if suite.quick {
                " at reduced sizes (--quick)"
            } else {
                ""
            },
            if suite.quick {
                "reduced cases get no verdict."
            } else {
                "a case that misses its target says no."
            }
        ),
        header: [
            "case",
            "basis",
            "links",
            "relative L1 error",
            "median s",
            "repeats",
            "target",
            "met",
            "command",
        ]
        .map(String::from)
        .to_vec(),
        rows,
        csv: vec!["benchmarks.csv".into()],
    }
}
