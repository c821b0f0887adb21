//! `wavrad figures`: every figure, with CSVs and an index.html.

use std::path::PathBuf;

use clap::Args as ClapArgs;
use wavrad::study::figures::{run_observed, Options, Part, Progress};

use super::progress::{say, step_bar};
use super::{commit, input_error, stage_with};

#[derive(Debug, ClapArgs)]
#[command(after_help = "Examples:\n  \
    wavrad figures --out notebooks_out\n  \
    wavrad figures --quick --out target/ci-figures\n  \
    wavrad figures --only bench --out out/bench")]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "notebooks_out")]
    pub out: PathBuf,
    /// Reduced sizes, for CI (under 2 minutes).
    #[arg(long)]
    pub quick: bool,
    /// Only these parts, comma-separated: basis (Figs 2–4), sparsity (Figs 5–7),
    /// flatland (Fig 8 and the flatland studies), quad (Figs 9–13), time-to-accuracy
    /// (against RenderPark), office (Fig 14),
    /// bench (the benchmarks). index.html then shows only them.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut only = Vec::new();
    for s in &a.only {
        let p = Part::from_name(s.trim()).ok_or_else(|| {
            input_error(format!(
                "--only `{s}`: expected one of {}",
                Part::ALL.map(|p| p.name()).join(", ")
            ))
        })?;
        if !only.contains(&p) {
            only.push(p);
        }
    }
    // `--only` remakes part of the directory: the rest of the last run stays.
    let staged = stage_with(&a.out, !only.is_empty())?;
    let opts = Options {
        quick: a.quick,
        only,
        out_label: Some(a.out.display().to_string()),
    };
    // Each part on a line of its own; the step within it on the bar.
    let bar = step_bar();
    let s = run_observed(staged.path(), &opts, &mut |p| {
        let line = p.line();
        if let Progress::Part { .. } = p {
            bar.suspend(|| say(format!("figures: {line}")));
        }
        bar.set_message(line);
    });
    bar.finish_and_clear();
    let s = s?;
    commit(staged)?;
    say(format!(
        "figures: {} figures, {} claims ({} hold, {} do not), {:.0} s, {}",
        s.figures,
        s.claims,
        s.claims_hold,
        s.claims_fail,
        s.seconds,
        a.out.join("index.html").display()
    ));
    Ok(())
}
