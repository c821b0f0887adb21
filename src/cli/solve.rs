//! `wavrad solve`: one hierarchical solve of a quad scene, with stats,
//! samples and a small render ([`wavrad::quad::solve`]).

use std::path::PathBuf;

use clap::Args as ClapArgs;
use wavrad::quad::ErrorRule;

use super::progress::{say, RefineBar};
use super::quad_args::{warn_budget_cut, Defaults, QuadArgs, LEVEL_TEXT};
use super::{commit, stage, EPS_TEXT};

#[derive(Debug, ClapArgs)]
#[command(
    mut_arg("eps", |a| a.default_value(EPS_TEXT.as_str())),
    mut_arg("max_level", |a| a.default_value(LEVEL_TEXT.as_str())),
    after_help = "Examples:\n  \
    wavrad solve --scene parallel --basis m2 --eps 1e-5 --max-level 5 --out out/parallel\n  \
    wavrad solve --scene cube --basis haar --eps 1e-5 --max-level 6 --out out/cube\n  \
    wavrad solve --scene my_scene.json --basis f2 --out out/mine\n\n\
    Writes DIR/stats.json, DIR/samples.csv (surface,u,v,x,y,z,radiosity at the N×N\n\
    cell centres of every surface; colour scenes add r,g,b and radiosity is the\n\
    Rec. 709 luminance) and DIR/render.png (every surface's radiosity)."
)]
pub struct Args {
    #[command(flatten)]
    pub quad: QuadArgs,
    /// Samples per axis and surface in samples.csv (cell centres); default 64,
    /// or 8 for scenes of more than 16 surfaces.
    #[arg(long)]
    pub samples: Option<usize>,
    /// The receiver's error of parallel and perpendicular against the closed
    /// form: grid (relative L1 and L2 at 251² cell centres, 10–20 ms at any
    /// L), composite (adds the composite rule per finest element and the
    /// basis's floor at L: 4× the work a level, seconds at L = 7), or off.
    #[arg(long, value_enum, default_value_t = ErrorArg::Grid)]
    pub error: ErrorArg,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// `--error`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ErrorArg {
    Grid,
    Composite,
    Off,
}

impl From<ErrorArg> for ErrorRule {
    fn from(a: ErrorArg) -> ErrorRule {
        match a {
            ErrorArg::Grid => ErrorRule::Grid,
            ErrorArg::Composite => ErrorRule::Composite,
            ErrorArg::Off => ErrorRule::Off,
        }
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    // Everything is validated before the output directory is created; every
    // message is one line (clap's own errors add usage lines).
    let mut options = a.quad.options(Defaults::Fixed)?;
    options.samples = a.samples;
    options.error = a.error.into();
    let scene = a.quad.load_scene()?;
    let plan = a.quad.plan(&scene, &options)?;
    let staged = stage(&a.out)?;
    let bar = RefineBar::new();
    let solved = plan.run_observed(&bar);
    bar.finish();
    let c = &solved.result.counters;
    if !solved.result.converged {
        return Err(super::not_converged(options.tol, c.iterations, c.residual));
    }
    if let Some(links) = solved.budget_cut() {
        warn_budget_cut(options.max_links, solved.link_cap, links);
    }
    let t_write = std::time::Instant::now();
    solved.write(staged.path())?;
    commit(staged)?;
    let write_seconds = t_write.elapsed().as_secs_f64();
    let st = &solved.stats;
    let mut error = st
        .grid_l1_error
        .zip(st.grid_l2_error)
        .map(|(l1, l2)| format!(", relative L1 {l1:.3e}, L2 {l2:.3e} (251² grid)"))
        .unwrap_or_default();
    if let Some(e) = st.relative_l1_error {
        error.push_str(&format!(", composite L1 {e:.3e}"));
    }
    let error_seconds = st
        .error_seconds
        .map(|e| format!(", error {e:.3} s"))
        .unwrap_or_default();
    say(format!(
        "solve: {} links{error}; refine + solve {:.3} s{error_seconds}, writing {write_seconds:.3} s \
         -> {} (stats.json, samples.csv, render.png)",
        c.links,
        c.refine_seconds + c.solve_seconds,
        a.out.display(),
    ));
    Ok(())
}
