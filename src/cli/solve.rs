//! `wavrad solve`: one hierarchical solve of a quad scene, with stats,
//! samples and a small render.

use std::path::PathBuf;

use clap::Args as ClapArgs;
use wavrad::basis::Basis;
use wavrad::colour::{radiosity_columns, radiosity_header};
use wavrad::hierarchy::{
    project_kernel_observed, HierarchicalSolve, RefineParams, SolveParams, Square,
};
use wavrad::io::{fmt_f64, peak_resident_bytes, write_atomic, write_csv_atomic};
use wavrad::plot::{image_plot, ImagePanel, ImagePlot};
use wavrad::quad::analytic::{exact_receiver, floor_l1_error, relative_l1_error};
use wavrad::quad::{QuadWorld, Scene};

use super::progress::{say, warn, RefineBar};
use super::{
    commit, human_bytes, input_error, memory_budget, parse_basis, parse_nonneg, parse_positive,
    stage,
};

/// Largest accepted `--max-level` (node indices and memory, even for eps > 0).
pub const MAX_LEVEL: u8 = 12;
/// Surfaces shown in render.png at most.
const MAX_PANELS: usize = 36;
/// Largest accepted `--samples`.
pub const MAX_SAMPLES: usize = 4096;

/// Most rows `samples.csv` may have (surfaces × samples²): about 1 GiB of
/// rows held as text while they are written.
pub const MAX_SAMPLE_ROWS: u128 = 1 << 22;

/// Bytes a row of `samples.csv` takes in memory while it is assembled.
const SAMPLE_ROW_BYTES: u128 = 256;

#[derive(Debug, ClapArgs)]
#[command(after_help = "Examples:\n  \
    wavrad solve --scene parallel --basis m2 --eps 1e-5 --max-level 5 --out out/parallel\n  \
    wavrad solve --scene cube --basis haar --eps 1e-5 --max-level 6 --out out/cube\n  \
    wavrad solve --scene my_scene.json --basis f2 --out out/mine\n\n\
    Writes DIR/stats.json, DIR/samples.csv (surface,u,v,x,y,z,radiosity at the N×N\n\
    cell centres of every surface; colour scenes add r,g,b and radiosity is the\n\
    Rec. 709 luminance) and DIR/render.png (every surface's radiosity).")]
pub struct Args {
    /// Built-in scene (parallel, perpendicular, cube, office) or a scene file (.json or .obj).
    #[arg(long)]
    pub scene: String,
    /// Basis: haar (= m1 = f1), m2, m3, m4, f2, f3.
    #[arg(long)]
    pub basis: String,
    /// Refinement threshold; 0 links every pair at the finest level (the full matrix).
    #[arg(long, default_value = "1e-4", allow_hyphen_values = true)]
    pub eps: String,
    /// Finest level L (elements of parameter size h = 2^-L).
    #[arg(long, default_value_t = 4)]
    pub max_level: u8,
    /// Samples per axis and surface in samples.csv (cell centres); default 64,
    /// or 8 for scenes of more than 16 surfaces.
    #[arg(long)]
    pub samples: Option<usize>,
    /// Cap on the links (memory): refinement stops cleanly, with a warning.
    #[arg(long)]
    pub max_links: Option<usize>,
    /// Seed of the visibility rays.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Relative tolerance of the iterative solver.
    #[arg(long, default_value = "1e-6", allow_hyphen_values = true)]
    pub tol: String,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// Upper bound of the full matrix's link storage at level L:
/// surfaces² · 4^(2L) · M⁴ · 8 bytes.
pub fn full_matrix_bytes(surfaces: usize, level: u8, m: usize) -> u128 {
    let per = 1u128 << (4 * level as u32);
    (surfaces as u128).pow(2) * per * (m as u128).pow(4) * 8
}

/// Bytes of one 2D link of basis M while refinement runs: its M⁴
/// coefficients and keys, about five times over (the coefficient cache,
/// the last pass's links kept for reuse, the pass's links, the operator's
/// copy and the result).
fn link_bytes(m: usize) -> u128 {
    5 * ((m as u128).pow(4) * 8 + 64)
}

/// The cap on the links of a 3D solve. `--max-links N` is that cap, when
/// N links fit in memory. Without it: no cap when the full matrix at level
/// L fits; an error when it does not and eps = 0 (the full matrix is then
/// certain); otherwise, eps > 0, the links that fit in memory (a note says
/// so, and refinement stops there with a warning if it gets that far).
pub fn link_cap(
    surfaces: usize,
    max_level: u8,
    basis: &Basis,
    eps: f64,
    max_links: Option<usize>,
) -> anyhow::Result<Option<usize>> {
    let m = basis.m();
    let budget = memory_budget();
    if let Some(n) = max_links {
        let need = n as u128 * link_bytes(m);
        if need > budget {
            return Err(input_error(format!(
                "--max-links {n}: {n} links of {} need {}, more than the {} this machine allows",
                basis.name(),
                human_bytes(need),
                human_bytes(budget)
            )));
        }
        return Ok(Some(n));
    }
    let need = full_matrix_bytes(surfaces, max_level, m);
    if need <= budget {
        return Ok(None);
    }
    if eps == 0.0 {
        return Err(input_error(format!(
            "--max-level {max_level} with {} on {surfaces} surfaces: the full matrix (eps = 0) \
             needs up to {} ({surfaces}² · 4^{} · {m}⁴ · 8 bytes), more than the {} this machine allows",
            basis.name(),
            human_bytes(need),
            2 * max_level as u32,
            human_bytes(budget)
        )));
    }
    let cap = (budget / link_bytes(m)).min(usize::MAX as u128) as usize;
    say(format!(
        "note: the full matrix at --max-level {max_level} would not fit in memory; \
         refinement stops at {cap} links if it gets there (--max-links sets the cap)"
    ));
    Ok(Some(cap))
}

/// The `stats.json` fields that `solve` and `render` share: the settings
/// (`max_links` is the cap in force), the solve's work counters, the memory.
pub fn solve_stats(
    scene: &str,
    basis: &Basis,
    params: &RefineParams,
    tol: f64,
    seed: u64,
    hs: &HierarchicalSolve<Square>,
) -> serde_json::Value {
    let memory = hs.memory();
    let c = hs.counters;
    serde_json::json!({
        "scene": scene,
        "basis": basis.name(),
        "eps": params.eps,
        "max_level": params.max_level,
        "seed": seed,
        "tol": tol,
        "links": c.links,
        "kernel_evaluations": c.kernel_evaluations,
        "visibility_rays": c.visibility_rays,
        "leaves": c.leaves,
        "iterations": c.iterations,
        "refine_passes": c.refine_passes,
        "refine_seconds": c.refine_seconds,
        "solve_seconds": c.solve_seconds,
        "converged": hs.converged,
        "channels": hs.channels.len(),
        "max_links": params.max_links,
        "budget_cut": hs.budget_cut,
        "node_bytes": memory.node_bytes,
        "link_bytes": memory.link_bytes,
        "peak_resident_bytes": peak_resident_bytes(),
    })
}

/// The warning when a link cap (`--max-links`, `given`, or the memory's)
/// cut refinement short.
pub fn warn_budget_cut(given: Option<usize>, cap: usize, links: usize) {
    let what = match given {
        Some(n) => format!("--max-links {n}"),
        None => format!("the memory cap of {cap} links"),
    };
    if links > cap {
        warn(format!(
            "{what}: below the {links} links of the unrefined surface pairs, which every solve needs; nothing was refined"
        ));
    } else {
        warn(format!(
            "{what}: refinement stopped at the budget ({links} links); coarser than eps asks"
        ));
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    // Validate everything before creating the output directory; every
    // message is one line (clap's own errors add usage lines).
    let basis = parse_basis(&a.basis).map_err(|e| input_error(format!("--basis: {e}")))?;
    let eps = parse_nonneg(&a.eps).map_err(|e| input_error(format!("--eps: {e}")))?;
    let tol = parse_positive(&a.tol).map_err(|e| input_error(format!("--tol: {e}")))?;
    let scene =
        Scene::by_name_or_path(&a.scene).map_err(|e| input_error(format!("--scene: {e}")))?;
    super::refuse_lossless(&a.scene, scene.lossless_enclosure())?;
    if a.max_level > MAX_LEVEL {
        return Err(input_error(format!(
            "--max-level {}: at most {MAX_LEVEL} is supported",
            a.max_level
        )));
    }
    let samples = a
        .samples
        .unwrap_or(if scene.quads.len() > 16 { 8 } else { 64 });
    if samples == 0 || samples > MAX_SAMPLES {
        return Err(input_error(format!(
            "--samples {samples}: expected 1..={MAX_SAMPLES}",
        )));
    }
    let surfaces = scene.quads.len();
    let rows = surfaces as u128 * (samples as u128).pow(2);
    if rows > MAX_SAMPLE_ROWS {
        let most = ((MAX_SAMPLE_ROWS / surfaces.max(1) as u128) as f64).sqrt() as usize;
        return Err(input_error(format!(
            "--samples {samples}: {surfaces} surfaces × {samples}² = {rows} rows of samples.csv \
             (about {} of text), more than the {MAX_SAMPLE_ROWS} rows wavrad writes; at most \
             --samples {most} for this scene",
            human_bytes(rows * SAMPLE_ROW_BYTES)
        )));
    }
    if a.max_links == Some(0) {
        return Err(input_error("--max-links 0: expected at least 1"));
    }
    let max_links = link_cap(surfaces, a.max_level, &basis, eps, a.max_links)?;
    let name = a.scene.clone();
    let world = QuadWorld::new(scene.clone(), a.seed);
    let params = RefineParams {
        max_links,
        ..RefineParams::new(eps, a.max_level)
    };
    let solve_params = SolveParams {
        tol,
        ..SolveParams::default()
    };
    let staged = stage(&a.out)?;
    let out = staged.path().to_path_buf();
    let bar = RefineBar::new();
    let hs = project_kernel_observed(&world, &basis, &params, &solve_params, &bar);
    bar.finish();
    if !hs.converged {
        return Err(super::not_converged(
            tol,
            hs.counters.iterations,
            hs.counters.residual,
        ));
    }
    if hs.budget_cut {
        warn_budget_cut(a.max_links, max_links.unwrap_or(0), hs.links.len());
    }
    let c = hs.counters;
    let mut stats = solve_stats(&name, &basis, &params, tol, a.seed, &hs);
    if let Some(exact) = exact_receiver(&name, &scene) {
        let err = relative_l1_error(|u| hs.solution.eval(0, u), &exact, a.max_level);
        let floor = floor_l1_error(&basis, &exact, a.max_level);
        stats["relative_l1_error"] = serde_json::json!(err);
        stats["floor_l1_error"] = serde_json::json!(floor);
    }
    // Samples at the N×N cell centres of every surface (v rows, u across).
    let n = samples;
    let centre = |i: usize| (i as f64 + 0.5) / n as f64;
    let mut rows = Vec::with_capacity(surfaces * n * n);
    let mut panels = Vec::with_capacity(surfaces);
    for (s, q) in scene.quads.iter().enumerate() {
        let mut img = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                let p = [centre(i), centre(j)];
                let values: Vec<f64> = hs.channels.iter().map(|sol| sol.eval(s, p)).collect();
                let b = radiosity_columns(&values)[0];
                let x = world.point(s, p);
                let mut row = vec![
                    q.name.clone(),
                    fmt_f64(p[0]),
                    fmt_f64(p[1]),
                    fmt_f64(x[0]),
                    fmt_f64(x[1]),
                    fmt_f64(x[2]),
                ];
                row.extend(radiosity_columns(&values).into_iter().map(fmt_f64));
                rows.push(row);
                // Image row 0 at the top: v = 1.
                img[(n - 1 - j) * n + i] = b;
            }
        }
        panels.push(ImagePanel {
            label: format!("{} (ρ {}, E {})", q.name, q.reflectance, q.emission),
            width: n,
            height: n,
            values: img,
        });
    }
    let mut header = vec!["surface", "u", "v", "x", "y", "z"];
    header.extend(radiosity_header(hs.channels.len()));
    write_csv_atomic(&out.join("samples.csv"), Some(&header), rows)?;
    let mut subtitle = format!(
        "{} basis, eps {}, L {}: {} links; u across, v up",
        basis.name(),
        fmt_f64(eps),
        a.max_level,
        c.links
    );
    if let Some(e) = stats.get("relative_l1_error").and_then(|v| v.as_f64()) {
        subtitle.push_str(&format!("; receiver relative L1 error {e:.3e}"));
    }
    if panels.len() > MAX_PANELS {
        subtitle.push_str(&format!(
            "; first {MAX_PANELS} of {} surfaces (see `wavrad render`)",
            panels.len()
        ));
        panels.truncate(MAX_PANELS);
    }
    image_plot(
        &out.join("render.png"),
        &ImagePlot {
            title: format!("wavrad solve: {name}, radiosity per surface"),
            subtitle,
            panels,
        },
    )?;
    let text = serde_json::to_string_pretty(&stats)? + "\n";
    write_atomic(&out.join("stats.json"), text.as_bytes())?;
    commit(staged)?;
    let error = stats
        .get("relative_l1_error")
        .and_then(|v| v.as_f64())
        .map(|e| format!(", relative L1 error {e:.3e}"))
        .unwrap_or_default();
    say(format!(
        "solve: {} links{error}, {:.3} s -> {} (stats.json, samples.csv, render.png)",
        c.links,
        c.refine_seconds + c.solve_seconds,
        a.out.display(),
    ));
    Ok(())
}
