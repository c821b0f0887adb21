//! `wavrad figures`: regenerates the paper's figures with their CSVs and an
//! `index.html` whose captions carry the numbers measured in this run.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;

use super::basis::basis_caption;
use super::bench_suite;
use super::notebook::{render_page, ClaimTable, Entry, Page, Section};
use crate::basis::Basis;
use crate::io::{fmt_f64, write_atomic, write_csv_atomic};
use crate::plot::{basis_plot, haar_construction_plot};

/// The built-in parallel scene of Fig 5 (also `flatland_scenes/parallel.json`).
pub const PARALLEL_JSON: &str = include_str!("../../flatland_scenes/parallel.json");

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
    /// Fig 14: the office (when the renderer is built in).
    Office,
    /// The `wavrad bench` cases, timed in this run.
    Bench,
}

impl Part {
    pub const ALL: [Part; 6] = [
        Part::Basis,
        Part::Sparsity,
        Part::Flatland,
        Part::Quad,
        Part::Office,
        Part::Bench,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Part::Basis => "basis",
            Part::Sparsity => "sparsity",
            Part::Flatland => "flatland",
            Part::Quad => "quad",
            Part::Office => "office",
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
            Part::Office => "Fig 14: the office",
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
            Part::Office => "Fig 14",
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
    /// Reduced sizes, for CI (under 2 minutes on 2 cores).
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
    // Under --quick the office is solved at a reduced size (bench_suite::office_size).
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
                basis_figures(out, &mut nb)?;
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
                compare_claim(out, &mut nb);
            }
            Part::Quad => {
                let (entries, claims) = super::quad_figures::figures_with(out, quick, progress)?;
                nb.entries.extend(entries);
                nb.claims.rows.extend(claims);
            }
            Part::Office => {
                // Fig 14: the office with M2, rendered from the basis functions.
                office = Some(office_figure(out, quick, &mut nb, progress)?);
            }
            Part::Bench => {
                let suite = bench_suite::run_suite(
                    quick,
                    office_wanted,
                    office.as_ref().map(|(s, hs)| (*s, hs)),
                    progress,
                )?;
                let (header, rows) = bench_suite::csv_rows(&suite);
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

/// The benchmarks table of the page, from this run's measurements.
fn bench_section(suite: &bench_suite::BenchSuite) -> Section {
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

/// The §6 claim row of the bottom-up/top-down comparison, read back from
/// `flatland_compare_m2.csv` as the flatland part wrote it in this run.
fn compare_claim(out: &Path, nb: &mut Notebook) {
    let file = "flatland_compare_m2.csv";
    let row = match read_compare(&out.join(file)) {
        Ok(rows) if !rows.is_empty() => {
            let of =
                |m: &str| -> Vec<&CompareRow> { rows.iter().filter(|r| r.method == m).collect() };
            let (bu, td) = (of("bottom-up"), of("top-down"));
            let bu_max = bu.iter().map(|r| r.kernel_evaluations).max().unwrap_or(0);
            let td_min = td.iter().map(|r| r.kernel_evaluations).min().unwrap_or(0);
            let td_max = td.iter().map(|r| r.kernel_evaluations).max().unwrap_or(0);
            let finest = |v: &[&CompareRow]| {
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
    nb.claims.rows.push((
        "§6: the top-down oracle avoids the bottom-up projection's quadratic cost".into(),
        "bottom-up needs every kernel entry (O(n²)); the oracle predicts the significant terms"
            .into(),
        row.0,
        row.1,
    ));
}

struct CompareRow {
    method: String,
    eps: f64,
    coefficients: u64,
    kernel_evaluations: u64,
    seconds: f64,
    error: f64,
}

fn read_compare(path: &Path) -> anyhow::Result<Vec<CompareRow>> {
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
        rows.push(CompareRow {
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

/// Fig 14: the office solved with M2 at the office's default eps and level
/// (a reduced level under `quick`), rendered from the basis functions at
/// 800×600 with 4 samples per pixel (400×300 under `quick`):
/// `fig14_office_m2.png` and its stats, `fig14_office_m2.csv`.
fn office_figure(
    out: &Path,
    quick: bool,
    nb: &mut Notebook,
    progress: &mut dyn FnMut(String),
) -> anyhow::Result<(
    f64,
    crate::hierarchy::HierarchicalSolve<crate::hierarchy::Square>,
)> {
    let (level, eps) = bench_suite::office_size(quick);
    let (w, h, spp) = if quick { (400, 300, 4) } else { (800, 600, 4) };
    progress(format!("M2, eps = {}, L = {level}", fmt_f64(eps)));
    let m2 = Basis::from_name("m2")?;
    let (seconds, hs) = bench_suite::office_solve(&m2, eps, level, None)?;
    let scene = crate::quad::Scene::builtin("office")?;
    progress(format!("rendering {w}×{h}, {spp} samples per pixel"));
    let pic = bench_suite::render_png(&scene, &hs.channels, w, h, spp)?;
    write_atomic(&out.join("fig14_office_m2.png"), &pic.png)?;
    let c = hs.counters;
    let stats: Vec<(&str, String)> = vec![
        ("scene", "office".into()),
        ("quads", scene.quads.len().to_string()),
        ("basis", "m2".into()),
        ("eps", fmt_f64(eps)),
        ("max_level", level.to_string()),
        ("links", c.links.to_string()),
        ("leaves", c.leaves.to_string()),
        ("kernel_evaluations", c.kernel_evaluations.to_string()),
        ("visibility_rays", c.visibility_rays.to_string()),
        ("iterations", c.iterations.to_string()),
        ("converged", hs.converged.to_string()),
        ("refine_seconds", format!("{:.3}", c.refine_seconds)),
        ("solve_seconds", format!("{:.3}", c.solve_seconds)),
        ("refine_solve_seconds", format!("{seconds:.3}")),
        ("width", w.to_string()),
        ("height", h.to_string()),
        ("spp", spp.to_string()),
        ("render_seconds", format!("{:.3}", pic.seconds)),
        ("exposure", fmt_f64(pic.exposure)),
        ("camera", pic.camera.clone()),
        ("threads", rayon::current_num_threads().to_string()),
        (
            "cores",
            std::thread::available_parallelism()
                .map_or(1, |n| n.get())
                .to_string(),
        ),
    ];
    write_csv_atomic(
        &out.join("fig14_office_m2.csv"),
        Some(&["key", "value"]),
        stats.iter().map(|(k, v)| vec![k.to_string(), v.clone()]),
    )?;
    nb.entries.push(Entry {
        image: "fig14_office_m2.png".into(),
        csv: vec!["fig14_office_m2.csv".into()],
        title: "Fig 14: the office, M2, rendered from the basis functions".into(),
        paper: "An architectural scene computed with the M2 basis and rendered directly from the basis \
                functions, with no post-processing (no Gouraud smoothing)."
            .into(),
        measured: format!(
            "{} quads; M2 at eps = {}, L = {level}: {} links, {} leaves, refine {:.1} s + solve {:.1} s{}; \
             rendered {w}×{h} with {spp} jittered samples per pixel in {:.2} s, automatic exposure {:.3}, \
             camera {}.",
            scene.quads.len(),
            fmt_f64(eps),
            c.links,
            c.leaves,
            c.refine_seconds,
            c.solve_seconds,
            if hs.converged { "" } else { " (not converged)" },
            pic.seconds,
            pic.exposure,
            pic.camera
        ),
        command: format!(
            "wavrad render --scene office --basis m2 --eps {} --max-level {level} --width {w} --height {h} --spp {spp} --out out/office"
        , fmt_f64(eps)),
    });
    Ok((seconds, hs))
}

/// Samples of φ and ψ on the unit node: `s, phi_1.., psi_1..`.
fn shape_rows(basis: &Basis, samples: usize) -> (Vec<String>, Vec<Vec<String>>) {
    let m = basis.m();
    let mut header = vec!["s".to_string()];
    header.extend((1..=m).map(|j| format!("phi_{j}")));
    header.extend((1..=m).map(|j| format!("psi_{j}")));
    let (mut p, mut q) = (vec![0.0; m], vec![0.0; m]);
    let rows = (0..samples)
        .map(|i| {
            let s = (i as f64 + 0.5) / samples as f64;
            basis.eval_phi(s, &mut p);
            basis.eval_psi(s, &mut q);
            let mut r = vec![fmt_f64(s)];
            r.extend(p.iter().chain(&q).map(|&x| fmt_f64(x)));
            r
        })
        .collect();
    (header, rows)
}

fn write_table(path: &Path, header: &[String], rows: Vec<Vec<String>>) -> anyhow::Result<()> {
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv_atomic(path, Some(&h), rows)?;
    Ok(())
}

fn basis_figures(out: &Path, nb: &mut Notebook) -> anyhow::Result<()> {
    // Fig 2: the Haar construction from 8 boxes.
    haar_construction_plot(&out.join("fig02_haar_construction.png"), 8)?;
    let haar = Basis::from_name("haar")?;
    let mut rows = Vec::new();
    for level in 0..=3u32 {
        for j in 0..(1u32 << level) {
            let w = 0.5f64.powi(level as i32);
            let h = 2f64.powf(level as f64 / 2.0);
            rows.push(vec![
                level.to_string(),
                j.to_string(),
                fmt_f64(j as f64 * w),
                fmt_f64((j + 1) as f64 * w),
                fmt_f64(h),
            ]);
        }
    }
    write_table(
        &out.join("fig02_haar_construction.csv"),
        &["level", "index", "from", "to", "height"].map(String::from),
        rows,
    )?;
    nb.entries.push(Entry {
        image: "fig02_haar_construction.png".into(),
        csv: vec!["fig02_haar_construction.csv".into()],
        title: "Fig 2: the Haar construction".into(),
        paper: "Eight boxes at resolution 8 are turned, by pairwise averaging (h) and differencing (g), \
                into the overall average φ0 and the differences ψ of every level."
            .into(),
        measured: format!(
            "Boxes φ(i,j) = 2^(i/2) on [j/2^i, (j+1)/2^i) for levels 0–3 (heights in the CSV). {}",
            basis_caption(&haar)
        ),
        command: "wavrad basis --basis haar --out out/basis_haar".into(),
    });
    // Figs 3–4 and extras: basis shapes.
    // Page order: Fig 3 (M2) with its extra M3, then Fig 4 (F2) with its extra F3.
    for (fig, name) in [
        ("fig03", "m2"),
        ("fig03", "m3"),
        ("fig04", "f2"),
        ("fig04", "f3"),
    ] {
        let basis = Basis::from_name(name)?;
        let stem = format!("{fig}_{name}_basis");
        basis_plot(
            &out.join(format!("{stem}.png")),
            &basis,
            &basis_caption(&basis),
        )?;
        let (header, rows) = shape_rows(&basis, 400);
        write_table(&out.join(format!("{stem}.csv")), &header, rows)?;
        let paper = match name {
            "m2" => {
                "Fig 3: the M2 construction; the smooth shapes are the first two Legendre \
                     polynomials, and both detail shapes have two vanishing moments."
            }
            "f2" => {
                "Fig 4: the F2 construction; two boxes per node, and two piecewise-constant \
                     detail shapes, both with two vanishing moments."
            }
            "m3" => "(extra) M3: three Legendre polynomials and three details (not in the paper).",
            _ => "(extra) F3: three boxes and three details (not in the paper).",
        };
        nb.entries.push(Entry {
            image: format!("{stem}.png"),
            csv: vec![format!("{stem}.csv")],
            title: match name {
                "m2" => "Fig 3: the M2 basis".to_string(),
                "f2" => "Fig 4: the F2 basis".to_string(),
                _ => format!(
                    "(extra, beside {}) the {} basis",
                    if fig == "fig03" { "Fig 3" } else { "Fig 4" },
                    name.to_uppercase()
                ),
            },
            paper: paper.into(),
            measured: format!(
                "{} Tests check orthonormality (M_M), vanishing moments and S·Dᵀ = I to 1e-12.",
                basis_caption(&basis)
            ),
            command: format!("wavrad basis --basis {name} --out out/basis_{name}"),
        });
    }
    Ok(())
}
