//! `wavrad figures`: regenerates the paper's figures with their CSVs and an
//! `index.html` whose captions carry the numbers measured in this run.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;

use super::bench_suite;
use super::bench_table::{bench_section, csv_rows};
use super::notebook::{render_page, ClaimTable, Entry, Page, Section};
use super::scenes::PARALLEL_JSON;
use crate::io::{write_atomic, write_csv_atomic};

/// Elements per segment of the sparsity study (the n = 64).
pub const SPARSITY_N: usize = 64;

/// The parts of the notebook, in page order; `wavrad figures --only PART`
/// makes one of them alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Figs 2–4: the bases.
    Basis,
    /// Figs 5–7: the parallel-segments kernel and its sparsity.
    Sparsity,
    /// Fig 8 and the flatland studies (convergence, bottom-up/top-down, link growth).
    Flatland,
    /// Figs 9–13: the 3D convergence and height-field studies.
    Quad,
    /// Time to accuracy against RenderPark (parallel, perpendicular).
    TimeToAccuracy,
    /// Fig 14: the office (when the renderer is built in).
    Office,
    /// A generated floor through MGF, clustered and rendered.
    LargeScene,
    /// The `wavrad bench` cases, timed in this run.
    Bench,
}

impl Part {
    pub const ALL: [Part; 8] = [
        Part::Basis,
        Part::Sparsity,
        Part::Flatland,
        Part::Quad,
        Part::TimeToAccuracy,
        Part::Office,
        Part::LargeScene,
        Part::Bench,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Part::Basis => "basis",
            Part::Sparsity => "sparsity",
            Part::Flatland => "flatland",
            Part::Quad => "quad",
            Part::TimeToAccuracy => "time-to-accuracy",
            Part::Office => "office",
            Part::LargeScene => "large-scene",
            Part::Bench => "bench",
        }
    }

    pub fn from_name(s: &str) -> Option<Part> {
        Part::ALL.into_iter().find(|p| p.name() == s)
    }

    /// What the part makes, as progress names it.
    pub fn title(self) -> &'static str {
        match self {
            Part::Basis => "Figs 2–4: the bases",
            Part::Sparsity => "Figs 5–7: the parallel-segments kernel and its sparsity",
            Part::Flatland => "Fig 8 and the flatland studies",
            Part::Quad => "Figs 9–13: the 3D studies",
            Part::TimeToAccuracy => "time to accuracy against RenderPark",
            Part::Office => "Fig 14: the office",
            Part::LargeScene => "a generated floor through MGF, clustered",
            Part::Bench => "benchmarks (the `wavrad bench` cases, timed now)",
        }
    }

    /// The short name that prefixes the part's steps.
    pub fn label(self) -> &'static str {
        match self {
            Part::Basis => "Figs 2–4",
            Part::Sparsity => "Figs 5–7",
            Part::Flatland => "Fig 8, flatland",
            Part::Quad => "Figs 9–13",
            Part::TimeToAccuracy => "time to accuracy",
            Part::Office => "Fig 14",
            Part::LargeScene => "large scene",
            Part::Bench => "bench",
        }
    }
}

/// What [`run_observed`] is doing: part `index` (from 1) of the `count`
/// parts being made, and the step within it.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// A part begins.
    Part {
        index: usize,
        count: usize,
        part: Part,
    },
    /// A step within the current part (e.g. one point of a sweep).
    Step {
        index: usize,
        count: usize,
        part: Part,
        detail: String,
    },
}

impl Progress {
    /// One line: `[4/6] Figs 9–13: the 3D studies` for a part,
    /// `[4/6] Figs 9–13: m4 L5 eps=0 (point 38 of 38)` for a step.
    pub fn line(&self) -> String {
        match self {
            Progress::Part { index, count, part } => {
                format!("[{index}/{count}] {}", part.title())
            }
            Progress::Step {
                index,
                count,
                part,
                detail,
            } => format!("[{index}/{count}] {}: {detail}", part.label()),
        }
    }
}

/// What `run_with` makes.
#[derive(Debug, Clone)]
pub struct Options {
    /// Reduced sizes, for CI.
    pub quick: bool,
    /// The parts to make; all of them when empty.
    pub only: Vec<Part>,
    /// The output directory as the user named it, for the page's command line
    /// (`out` itself may be a staging directory; see `crate::outdir`).
    pub out_label: Option<String>,
}

/// What `run_with` wrote.
#[derive(Debug, Clone)]
pub struct Summary {
    pub figures: usize,
    pub seconds: f64,
    /// Rows of the claims table, and how many hold / do not hold.
    pub claims: usize,
    pub claims_hold: usize,
    pub claims_fail: usize,
}

/// Everything written, for the notebook.
struct Notebook {
    entries: Vec<Entry>,
    claims: ClaimTable,
    sections: Vec<Section>,
}

/// Writes every figure into `out` (all parts).
pub fn run(out: &Path, quick: bool) -> anyhow::Result<()> {
    run_with(
        out,
        &Options {
            quick,
            only: Vec::new(),
            out_label: None,
        },
        &mut |_| {},
    )
    .map(|_| ())
}

/// Writes the chosen parts of the notebook into `out`, then `index.html`.
/// `progress` hears what is being made, one line per part and step
/// ([`Progress::line`]).
pub fn run_with(
    out: &Path,
    opts: &Options,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<Summary> {
    run_observed(out, opts, &mut |p| progress(p.line()))
}

/// [`run_with`], telling `progress` each part as it begins and each step
/// within it.
pub fn run_observed(
    out: &Path,
    opts: &Options,
    on: &mut dyn FnMut(Progress),
) -> anyhow::Result<Summary> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let quick = opts.quick;
    let wanted = |p: Part| opts.only.is_empty() || opts.only.contains(&p);
    let t_all = Instant::now();
    let mut nb = Notebook {
        entries: Vec::new(),
        claims: ClaimTable::default(),
        sections: Vec::new(),
    };
    let mut times: Vec<(Part, f64)> = Vec::new();
    let mut bench: Option<bench_suite::BenchSuite> = None;
    // Pages beside index.html, linked near its top.
    let mut links: Vec<super::notebook::PageLink> = Vec::new();
    // Under --quick the office is solved at a reduced size (office::office_size).
    let office_wanted = wanted(Part::Office);
    let mut office: Option<(
        f64,
        crate::hierarchy::HierarchicalSolve<crate::hierarchy::Square>,
    )> = None;
    let parts: Vec<Part> = Part::ALL
        .into_iter()
        .filter(|&p| wanted(p) && (p != Part::Office || office_wanted))
        .collect();
    let count = parts.len();
    for (i, part) in parts.into_iter().enumerate() {
        let t = Instant::now();
        let index = i + 1;
        on(Progress::Part { index, count, part });
        let progress = &mut |detail: String| {
            on(Progress::Step {
                index,
                count,
                part,
                detail,
            })
        };
        match part {
            Part::Basis => {
                nb.entries.extend(super::basis_figures::figures(out)?);
            }
            Part::Sparsity => {
                let n = if quick { 32 } else { SPARSITY_N };
                let s = super::sparsity_figures::figures(out, n)?;
                nb.entries.extend(s.entries);
                nb.sections.push(s.section);
                nb.claims.rows.extend(s.claims);
                progress("the pyramid step by step, and the matrix explorer".into());
                let parallel = crate::flatland::Scene::from_json_str(
                    PARALLEL_JSON,
                    "flatland_scenes/parallel.json",
                )?;
                nb.entries.extend(super::pyramid_figures::notebook_entries(
                    out, &parallel, 16,
                )?);
                let ns: &[usize] = if quick { &[32] } else { &[32, 64] };
                let ex = super::explorer::write_explorer(out, ns)?;
                links.push(super::explorer::notebook_link(&ex));
            }
            Part::Flatland => {
                let (entries, claims) = super::flatland_figures::figures(out, quick, progress)?;
                nb.entries.extend(entries);
                nb.claims.rows.extend(claims);
                nb.claims
                    .rows
                    .push(super::flatland_solve::compare_claim(out));
            }
            Part::Quad => {
                let (entries, claims) = super::quad_figures::figures_with(out, quick, progress)?;
                nb.entries.extend(entries);
                nb.claims.rows.extend(claims);
            }
            Part::TimeToAccuracy => {
                let (entries, claims) = super::time_to_accuracy::notebook(out, quick, progress)?;
                nb.entries.extend(entries);
                nb.claims.rows.extend(claims);
            }
            Part::Office => {
                // Fig 14: the office with M2, rendered from the basis functions.
                let (entry, seconds, hs) = super::office::office_figure(out, quick, progress)?;
                nb.entries.push(entry);
                office = Some((seconds, hs));
            }
            Part::LargeScene => {
                nb.entries
                    .push(super::mgf_floor::figure(out, quick, progress)?);
            }
            Part::Bench => {
                let suite = bench_suite::run_suite(
                    quick,
                    office_wanted,
                    office.as_ref().map(|(s, hs)| (*s, hs)),
                    progress,
                )?;
                let (header, rows) = csv_rows(&suite);
                write_csv_atomic(&out.join("benchmarks.csv"), Some(&header), rows)?;
                bench = Some(suite);
            }
        }
        times.push((part, t.elapsed().as_secs_f64()));
    }
    if let Some(suite) = &bench {
        nb.sections.push(bench_section(suite));
    }
    let seconds = t_all.elapsed().as_secs_f64();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut run_facts = vec![
        (
            "command".to_string(),
            format!(
                "wavrad figures{}{} --out {}",
                if quick { " --quick" } else { "" },
                if opts.only.is_empty() {
                    String::new()
                } else {
                    format!(
                        " --only {}",
                        opts.only
                            .iter()
                            .map(|p| p.name())
                            .collect::<Vec<_>>()
                            .join(",")
                    )
                },
                opts.out_label
                    .clone()
                    .unwrap_or_else(|| out.display().to_string())
            ),
        ),
        (
            "sizes".to_string(),
            if quick {
                "reduced (--quick)".to_string()
            } else {
                "full".to_string()
            },
        ),
        (
            "threads".to_string(),
            format!(
                "{} rayon threads on {cores} cores",
                rayon::current_num_threads()
            ),
        ),
        ("wavrad".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ];
    run_facts.push((
        "seconds".to_string(),
        format!(
            "{seconds:.0} in all ({})",
            times
                .iter()
                .map(|(p, t)| format!("{} {t:.0}", p.name()))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ));
    let page = Page {
        title: "wavrad: the figures of “Wavelet Radiosity” (Gortler, Schröder, Cohen, Hanrahan 1993)"
            .into(),
        intro: "Every figure below was regenerated by `wavrad figures` (cargo run --release -- figures). \
                Numbers in the captions and tables come from this run; each figure's data is in the CSV \
                named after it, beside this page."
            .into(),
        run: run_facts,
        claims: nb.claims.clone(),
        sections: nb.sections,
        entries: nb.entries.clone(),
        links,
    };
    write_atomic(&out.join("index.html"), render_page(&page).as_bytes())?;
    // The claims table as data (the README's table is copied from it).
    write_csv_atomic(
        &out.join("claims.csv"),
        Some(&["claim", "paper", "measured", "holds"]),
        page.claims.rows.iter().map(|(c, p, m, h)| {
            vec![
                c.clone(),
                p.clone(),
                m.clone(),
                match h {
                    Some(true) => "yes".into(),
                    Some(false) => "no".into(),
                    None => "—".into(),
                },
            ]
        }),
    )?;
    // The directory's README lists every file in it (this run's and, under
    // --only, those kept from the last run).
    let mut files: Vec<String> = std::fs::read_dir(out)
        .with_context(|| format!("listing {}", out.display()))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.') && !n.ends_with(".tmp"))
        .collect();
    if !files.iter().any(|f| f == "README.md") {
        files.push("README.md".into());
    }
    files.sort();
    write_atomic(
        &out.join("README.md"),
        super::notebook::render_readme(&page, &files).as_bytes(),
    )?;
    let hold = nb.claims.rows.iter().filter(|r| r.3 == Some(true)).count();
    let fail = nb.claims.rows.iter().filter(|r| r.3 == Some(false)).count();
    Ok(Summary {
        figures: nb.entries.len(),
        seconds: t_all.elapsed().as_secs_f64(),
        claims: nb.claims.rows.len(),
        claims_hold: hold,
        claims_fail: fail,
    })
}
